//! Unit tests of hydrofrac-lbm.
use hydrofrac_lbm::{LbmError, lattice_viscosity};

#[test]
fn tau_one_half_is_rejected() {
    assert_eq!(lattice_viscosity(0.5), Err(LbmError::Tau { value: 0.5 }));
}
