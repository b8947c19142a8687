//! Unit tests of the PPR law.
use hydrofrac_ppr::{PprError, extrinsic_final_opening};

#[test]
fn negative_fracture_energy_is_a_typed_error() {
    assert!(matches!(
        extrinsic_final_opening(-1.0, 1e6, 2.0),
        Err(PprError::FractureEnergy { field: "phi_n", .. })
    ));
}
