//! Per-facet strength fields for extrinsic insertion.

use crate::error::{FemError, positive};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Weibull};

/// How each facet's strengths (σ_f, τ_f) derive from the law's nominal strengths (σ, τ).
///
/// Every random field multiplies both strengths of a facet by the same factor X_f, drawn from a
/// ChaCha8 generator seeded with `seed + facet·0x9E37_79B9_7F4A_7C15` (wrapping) — a facet's value
/// does not depend on the order facets are visited nor on the thread count. Factors are floored
/// at 1e-6 so a strength is never zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StrengthField {
    /// Every facet has the law's strengths.
    Uniform,
    /// X_f uniform in [1 − half_width, 1 + half_width], half_width ∈ [0, 1).
    UniformRandom {
        /// Relative half-width of the distribution.
        half_width: f64,
        /// Seed.
        seed: u64,
    },
    /// X_f Weibull with unit scale and shape (modulus) m > 0: P(X ≤ x) = 1 − exp(−x^m).
    Weibull {
        /// Weibull modulus m.
        modulus: f64,
        /// Seed.
        seed: u64,
    },
}

impl StrengthField {
    /// Validates the parameters.
    pub fn validate(&self) -> Result<(), FemError> {
        match *self {
            StrengthField::Uniform => Ok(()),
            StrengthField::UniformRandom { half_width, .. } => {
                if half_width.is_finite() && (0.0..1.0).contains(&half_width) {
                    Ok(())
                } else {
                    Err(FemError::OutOfRange {
                        field: "half_width",
                        value: half_width,
                        min: 0.0,
                        max: 1.0,
                    })
                }
            }
            StrengthField::Weibull { modulus, .. } => positive("modulus", modulus).map(|_| ()),
        }
    }

    /// The strength factor X_f of facet `facet`.
    pub fn factor(&self, facet: u32) -> f64 {
        let seeded = |seed: u64| {
            ChaCha8Rng::seed_from_u64(
                seed.wrapping_add((facet as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            )
        };
        let x = match *self {
            StrengthField::Uniform => 1.0,
            StrengthField::UniformRandom { half_width, seed } => {
                let u: f64 = seeded(seed).random::<f64>();
                1.0 + half_width * (2.0 * u - 1.0)
            }
            StrengthField::Weibull { modulus, seed } => match Weibull::new(1.0, modulus) {
                Ok(w) => w.sample(&mut seeded(seed)),
                Err(_) => 1.0,
            },
        };
        x.max(1e-6)
    }
}
