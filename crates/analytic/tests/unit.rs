//! Unit tests of hydrofrac-analytic.
use hydrofrac_analytic::{AnalyticError, sneddon_centre_opening};

#[test]
fn zero_modulus_is_rejected() {
    assert!(matches!(
        sneddon_centre_opening(1e6, 1.0, 0.0),
        Err(AnalyticError::NotPositive {
            field: "e_prime",
            ..
        })
    ));
}
