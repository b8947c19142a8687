//! # hydrofrac-coupling — the solid–fluid coupling cycle
//!
//! Traits for a solid model and a fluid model, and the cycle between them with
//! subcycling (seed Eq. 9). The FEM, lattice and lubrication models are reached only
//! through the optional cargo features `fem`, `lbm` and `lubrication`.
//!
//! *Skeleton: the workspace issue creates this crate; the coupling issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised while setting up or running a coupling cycle.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CouplingError {
    /// A time step that is not strictly positive and finite.
    #[error("{field} = {value} s must be finite and > 0")]
    TimeStep {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Substeps n = ⌊Δt_large/Δt_small⌋ + 1 the fast side takes per step of the slow side (seed Eq. 9).
///
/// ```
/// assert_eq!(hydrofrac_coupling::substeps(1e-6, 3e-7).unwrap(), 4);
/// ```
pub fn substeps(dt_large: f64, dt_small: f64) -> Result<u64, CouplingError> {
    for (field, value) in [("dt_large", dt_large), ("dt_small", dt_small)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(CouplingError::TimeStep { field, value });
        }
    }
    Ok((dt_large / dt_small).floor() as u64 + 1)
}
