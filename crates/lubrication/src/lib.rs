//! # hydrofrac-lubrication — cubic-law flow in a plane-strain fracture
//!
//! One-dimensional finite volumes along the crack path, mobility w³/(12μ),
//! with the pressure solved implicitly each step.
//!
//! *Skeleton: the workspace issue creates this crate; the coupling/lubrication issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised for non-physical fluid parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LubricationError {
    /// Dynamic viscosity not strictly positive and finite.
    #[error("viscosity = {value} Pa·s must be finite and > 0")]
    Viscosity {
        /// The rejected value.
        value: f64,
    },
}

/// Cubic-law flux per unit depth q = −w³/(12μ) ∂p/∂x (m²/s) of a slot of aperture `w` (m).
///
/// ```
/// let q = hydrofrac_lubrication::cubic_law_flux(1e-3, 1e-3, -12.0).unwrap();
/// assert!((q - 1e-6).abs() < 1e-18);
/// ```
pub fn cubic_law_flux(aperture: f64, viscosity: f64, dp_dx: f64) -> Result<f64, LubricationError> {
    if !(viscosity > 0.0 && viscosity.is_finite()) {
        return Err(LubricationError::Viscosity { value: viscosity });
    }
    Ok(-aperture.powi(3) / (12.0 * viscosity) * dp_dx)
}
