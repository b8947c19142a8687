//! # hydrofrac-fem — explicit dynamics on linear triangles with cohesive elements
//!
//! Plane-strain (or plane-stress) linear elasticity on T3 elements, lumped mass,
//! central-difference time integration, and extrinsic 4-node cohesive elements
//! inserted through `hydrofrac-topo`.
//!
//! *Skeleton: the workspace issue creates this crate; the FEM issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised for non-physical materials, broken meshes or unstable steps.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FemError {
    /// Poisson ratio outside (-1, 0.5).
    #[error("poisson_ratio = {value} must lie in (-1, 0.5)")]
    PoissonRatio {
        /// The rejected value.
        value: f64,
    },
}

/// Plane-strain modulus E′ = E / (1 − ν²) (Pa).
///
/// ```
/// let e = hydrofrac_fem::plane_strain_modulus(5e9, 0.2).unwrap();
/// assert!((e - 5e9 / 0.96).abs() < 1e-3);
/// ```
pub fn plane_strain_modulus(young: f64, poisson: f64) -> Result<f64, FemError> {
    if !(poisson > -1.0 && poisson < 0.5) {
        return Err(FemError::PoissonRatio { value: poisson });
    }
    Ok(young / (1.0 - poisson * poisson))
}
