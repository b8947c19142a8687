//! # hydrofrac-analytic — reference solutions for hydraulic fracturing
//!
//! Plane-strain KGD across the viscosity–toughness range, Sneddon's pressurised
//! crack, shut-in arrest and channel flows: the independent references every
//! hydrofrac validation compares against.
//!
//! *Skeleton: the workspace issue creates this crate; the analytic issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised for non-physical inputs.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalyticError {
    /// A parameter that must be strictly positive and finite is not.
    #[error("{field} = {value} must be finite and > 0")]
    NotPositive {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Opening (m) at the centre of Sneddon's crack of half-length `a` (m) under pressure `p` (Pa):
/// w(0) = 4 p a / E′ with E′ the plane-strain modulus (Pa).
///
/// ```
/// let w = hydrofrac_analytic::sneddon_centre_opening(1e6, 1.0, 4e9).unwrap();
/// assert!((w - 1e-3).abs() < 1e-15);
/// ```
pub fn sneddon_centre_opening(p: f64, a: f64, e_prime: f64) -> Result<f64, AnalyticError> {
    for (field, value) in [("half_length", a), ("e_prime", e_prime)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(AnalyticError::NotPositive { field, value });
        }
    }
    Ok(4.0 * p * a / e_prime)
}
