//! # hydrofrac — hydraulic-fracturing scenes
//!
//! The root package of the workspace: it composes the library crates
//! (`hydrofrac-topo`, `-ppr`, `-fem`, `-lbm`, `-lubrication`, `-coupling`,
//! `-analytic`) into whole scenes — scene files, builders, output writers and the
//! comparison with reference solutions. The libraries themselves never depend on it.

#![warn(missing_docs)]

use std::path::PathBuf;
use thiserror::Error;

pub mod compare;
pub mod kgd;
pub mod output;
pub mod scene;

/// Errors raised while loading a scene or writing its outputs.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A scene parameter outside its admissible range.
    #[error("scene key `{key}` = {value}: {bound}")]
    Parameter {
        /// The TOML key of the parameter.
        key: &'static str,
        /// The rejected value.
        value: f64,
        /// The bound it violates.
        bound: &'static str,
    },
    /// An output file could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plotting {path}: {message}")]
    Plot {
        /// The file being written.
        path: PathBuf,
        /// What the plotting backend reported.
        message: String,
    },
    /// A scene file that is not valid TOML or misses or misnames a key.
    #[error("scene file: {message}")]
    Toml {
        /// The parser's message, which names the key and the line.
        message: String,
    },
    /// A row or field whose length does not match its table or mesh.
    #[error("table has {columns} columns (or entries) but {values} values were given")]
    Table {
        /// Expected length.
        columns: usize,
        /// Given length.
        values: usize,
    },
}

/// Material and injection parameters of a plane-strain (KGD) scene, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KgdParameters {
    /// Young's modulus E (Pa).
    pub young_modulus: f64,
    /// Poisson ratio ν (–).
    pub poisson_ratio: f64,
    /// Fracture energy G_c (J/m²).
    pub fracture_energy: f64,
    /// Fluid dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Total injection rate per unit thickness Q0 (m²/s), split between the two wings.
    pub injection_rate: f64,
}

impl KgdParameters {
    /// Scene A of `kgd.md` §7.2: a 100 kPa gel driven by glycerol, K = 0.347
    /// (the dimensionless toughness of the seed's 1 N/m case).
    pub fn scene_a() -> Self {
        Self {
            young_modulus: 100e3,
            poisson_ratio: 0.2,
            fracture_energy: 0.187,
            viscosity: 1.0,
            injection_rate: 2.0e-4,
        }
    }

    /// Checks every field, naming the first one out of range.
    pub fn validate(&self) -> Result<(), SceneError> {
        let positive = [
            ("young_modulus", self.young_modulus),
            ("fracture_energy", self.fracture_energy),
            ("viscosity", self.viscosity),
            ("injection_rate", self.injection_rate),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(SceneError::Parameter {
                    key,
                    value,
                    bound: "must be finite and > 0",
                });
            }
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(SceneError::Parameter {
                key: "poisson_ratio",
                value: self.poisson_ratio,
                bound: "must lie in (-1, 0.5)",
            });
        }
        Ok(())
    }

    /// Dimensionless toughness K = K′/(E′³ μ′ Q0)^{1/4}, with E′ = E/(1−ν²), μ′ = 12μ,
    /// K′ = (32/π)^{1/2} K_Ic and K_Ic = (G_c E′)^{1/2} (`kgd.md` §1).
    ///
    /// ```
    /// let k = hydrofrac::KgdParameters::scene_a().dimensionless_toughness();
    /// assert!((k - 0.3474).abs() < 1e-3);
    /// ```
    pub fn dimensionless_toughness(&self) -> f64 {
        let e_prime = self.young_modulus / (1.0 - self.poisson_ratio * self.poisson_ratio);
        let k_ic = (self.fracture_energy * e_prime).sqrt();
        let k_prime = (32.0 / std::f64::consts::PI).sqrt() * k_ic;
        k_prime / (e_prime.powi(3) * 12.0 * self.viscosity * self.injection_rate).powf(0.25)
    }
}
