//! Unit tests of hydrofrac-coupling.
use hydrofrac_coupling::{CouplingError, substeps};

#[test]
fn zero_step_is_rejected() {
    assert!(matches!(
        substeps(1e-6, 0.0),
        Err(CouplingError::TimeStep {
            field: "dt_small",
            ..
        })
    ));
}
