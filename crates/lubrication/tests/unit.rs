//! Unit tests of hydrofrac-lubrication.
use hydrofrac_lubrication::{LubricationError, cubic_law_flux};

#[test]
fn negative_viscosity_is_rejected() {
    assert_eq!(
        cubic_law_flux(1e-3, -1.0, 1.0),
        Err(LubricationError::Viscosity { value: -1.0 })
    );
}
