//! # hydrofrac-lbm — D2Q9 incompressible lattice Boltzmann with partially saturated cells
//!
//! The He–Luo incompressible D2Q9 model in pressure distributions, with
//! Noble–Torczynski partially saturated cells for moving walls.
//!
//! *Skeleton: the workspace issue creates this crate; the LBM issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised for unstable or non-physical lattice parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LbmError {
    /// Relaxation time at or below the stability limit 1/2.
    #[error("tau = {value} must be > 0.5")]
    Tau {
        /// The rejected value.
        value: f64,
    },
}

/// Lattice kinematic viscosity ν = c_s² (τ − ½) = (τ − ½)/3 for a relaxation time τ.
///
/// ```
/// assert!((hydrofrac_lbm::lattice_viscosity(0.8).unwrap() - 0.1).abs() < 1e-15);
/// ```
pub fn lattice_viscosity(tau: f64) -> Result<f64, LbmError> {
    if !(tau > 0.5 && tau.is_finite()) {
        return Err(LbmError::Tau { value: tau });
    }
    Ok((tau - 0.5) / 3.0)
}
