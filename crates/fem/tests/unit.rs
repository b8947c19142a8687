//! Unit tests of hydrofrac-fem.
use hydrofrac_fem::{FemError, plane_strain_modulus};

#[test]
fn incompressible_poisson_ratio_is_rejected() {
    assert_eq!(
        plane_strain_modulus(1e9, 0.5),
        Err(FemError::PoissonRatio { value: 0.5 })
    );
}
