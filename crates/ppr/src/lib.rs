//! # hydrofrac-ppr — the PPR potential-based cohesive law
//!
//! The Park–Paulino–Roesler (2009) potential-based cohesive model, in its intrinsic
//! and extrinsic forms, with the unloading/reloading rules of Park & Paulino (2012).
//!
//! *Skeleton: the workspace issue creates this crate; the PPR issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised for non-physical cohesive parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PprError {
    /// A fracture energy is not strictly positive and finite.
    #[error("fracture energy `{field}` = {value} J/m² must be finite and > 0")]
    FractureEnergy {
        /// Name of the field (`phi_n` or `phi_t`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Characteristic opening δ = α φ / σ (m) of the extrinsic PPR law
/// (seed Eq. 2, the intrinsic law with λ → 0).
///
/// ```
/// let d = hydrofrac_ppr::extrinsic_final_opening(20.0, 1.0e6, 2.0).unwrap();
/// assert!((d - 4.0e-5).abs() < 1e-18);
/// ```
pub fn extrinsic_final_opening(phi: f64, sigma: f64, alpha: f64) -> Result<f64, PprError> {
    if !(phi.is_finite() && phi > 0.0) {
        return Err(PprError::FractureEnergy {
            field: "phi_n",
            value: phi,
        });
    }
    Ok(alpha * phi / sigma)
}
