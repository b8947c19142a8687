//! Input parameters of the PPR law and their validation errors.

use thiserror::Error;

/// Errors raised for non-physical cohesive parameters or settings.
///
/// Every variant names the offending field and the bound it violates.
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
    /// A cohesive strength is not strictly positive and finite.
    #[error("cohesive strength `{field}` = {value} Pa must be finite and > 0")]
    Strength {
        /// Name of the field (`sigma_max` or `tau_max`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A shape parameter is not finite or not > 1 (for ≤ 1 the traction does not vanish at δ).
    #[error("shape parameter `{field}` = {value} must be finite and > 1")]
    Shape {
        /// Name of the field (`alpha` or `beta`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A slope indicator is outside its admissible range.
    ///
    /// Both indicators are 0 (extrinsic law) or both lie in the open interval
    /// (0, `upper`) with `upper` = 1/√α for λn and 1/√β for λt (intrinsic law, m, n > 0).
    #[error(
        "slope indicator `{field}` = {value} must be 0 (extrinsic, with the other also 0) or in (0, {upper}) (intrinsic)"
    )]
    SlopeIndicator {
        /// Name of the field (`lambda_n` or `lambda_t`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The exclusive upper bound 1/√α (resp. 1/√β).
        upper: f64,
    },
    /// A penalty or cap stiffness is not strictly positive (and not NaN).
    #[error("stiffness `{field}` = {value} Pa/m must be > 0 and not NaN")]
    Stiffness {
        /// Name of the setting (`contact_penalty`, `secant_cap_n`, `secant_cap_t`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// Valid inputs whose derived constant over- or underflows f64 (e.g. φ = 1e300 with σ = 1e-300).
    #[error(
        "derived quantity `{quantity}` = {value} is not a finite positive f64 for these (extreme) parameters"
    )]
    Derived {
        /// Name of the derived quantity (`delta_n`, `delta_t`, `m`, `n`, …).
        quantity: &'static str,
        /// The computed value.
        value: f64,
    },
}

/// Parameters of the PPR cohesive law (SI units).
///
/// `lambda_n = lambda_t = 0` selects the extrinsic law (seed Eq. 1–3: strength reached at zero
/// separation, δ = αφ/σ); both in (0, 1/√α) resp. (0, 1/√β) select the intrinsic law
/// (Park, Paulino & Roesler 2009). Validation happens in [`crate::PprLaw::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PprParameters {
    /// Normal (mode-I) fracture energy φn (J/m²).
    pub phi_n: f64,
    /// Tangential (mode-II) fracture energy φt (J/m²).
    pub phi_t: f64,
    /// Normal cohesive strength σmax (Pa).
    pub sigma_max: f64,
    /// Tangential cohesive strength τmax (Pa).
    pub tau_max: f64,
    /// Normal shape parameter α (> 1).
    pub alpha: f64,
    /// Tangential shape parameter β (> 1).
    pub beta: f64,
    /// Normal initial-slope indicator λn (peak at Δn = λn δn); 0 ⇒ extrinsic.
    pub lambda_n: f64,
    /// Tangential initial-slope indicator λt (peak at |Δt| = λt δt); 0 ⇒ extrinsic.
    pub lambda_t: f64,
}

impl PprParameters {
    /// Extrinsic parameter set (λn = λt = 0), the seed's law.
    pub fn extrinsic(
        phi_n: f64,
        phi_t: f64,
        sigma_max: f64,
        tau_max: f64,
        alpha: f64,
        beta: f64,
    ) -> Self {
        Self {
            phi_n,
            phi_t,
            sigma_max,
            tau_max,
            alpha,
            beta,
            lambda_n: 0.0,
            lambda_t: 0.0,
        }
    }

    /// Intrinsic parameter set with initial-slope indicators λn, λt.
    #[allow(clippy::too_many_arguments)]
    pub fn intrinsic(
        phi_n: f64,
        phi_t: f64,
        sigma_max: f64,
        tau_max: f64,
        alpha: f64,
        beta: f64,
        lambda_n: f64,
        lambda_t: f64,
    ) -> Self {
        Self {
            lambda_n,
            lambda_t,
            ..Self::extrinsic(phi_n, phi_t, sigma_max, tau_max, alpha, beta)
        }
    }

    /// `true` when the slope indicators select the intrinsic law (not validated).
    pub fn is_intrinsic(&self) -> bool {
        self.lambda_n != 0.0 || self.lambda_t != 0.0
    }

    /// Checks every field; returns the first violation as a typed error.
    pub fn validate(&self) -> Result<(), PprError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        for (field, value) in [("phi_n", self.phi_n), ("phi_t", self.phi_t)] {
            if !pos(value) {
                return Err(PprError::FractureEnergy { field, value });
            }
        }
        for (field, value) in [("sigma_max", self.sigma_max), ("tau_max", self.tau_max)] {
            if !pos(value) {
                return Err(PprError::Strength { field, value });
            }
        }
        for (field, value) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(value.is_finite() && value > 1.0) {
                return Err(PprError::Shape { field, value });
            }
        }
        let intrinsic = self.is_intrinsic();
        for (field, value, shape) in [
            ("lambda_n", self.lambda_n, self.alpha),
            ("lambda_t", self.lambda_t, self.beta),
        ] {
            let upper = 1.0 / shape.sqrt();
            let ok = if intrinsic {
                value.is_finite() && value > 0.0 && value < upper && shape * value * value < 1.0
            } else {
                value == 0.0
            };
            if !ok {
                return Err(PprError::SlopeIndicator {
                    field,
                    value,
                    upper,
                });
            }
        }
        Ok(())
    }
}
