//! Dontsov (2017, Int J Fract 205:221) closed-form approximation of the KGD fracture for zero
//! leak-off (kgd.md §5.2): ℓ and w(0) for any K, within ≈ 0.6 % / 0.8 % of the numerical
//! universal solution. It gives no pressure.

use crate::error::{Result, finite, in_range, non_negative};
use crate::special::{bisect, hyp2f1};
use std::f64::consts::PI;

/// Dontsov's closed-form solution for one K (viscosity scaling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dontsov {
    /// Dimensionless toughness K.
    pub k: f64,
    /// Tip parameter K̂ ∈ [0, 1) solving K̂⁴ = 3K⁴Bŝ.
    pub k_hat: f64,
    /// Tip exponent δ = ⅔ − K̂³/6 of w ∝ (1−ξ)^δ(1+ξ)^λ.
    pub delta: f64,
    /// Inlet exponent λ = 0.588(1 − K̂³) + 0.5K̂³.
    pub lambda: f64,
    /// γ_m = ℓ/L_m.
    pub gamma: f64,
    /// Ω_m(0) = w(0)/W_m.
    pub omega0: f64,
}

fn parts(kh: f64) -> (f64, f64, f64, f64) {
    let kh3 = kh.powi(3);
    let d = (1.0 - kh3) / 3.0;
    let delta = (1.0 + d) / 2.0;
    let lambda = 0.588 * (1.0 - kh3) + 0.5 * kh3;
    let tan_over = if d < 1e-8 { PI } else { (PI * d).tan() / d };
    let c1 = 4.0 * (1.0 - 2.0 * d) * tan_over / (1.0 - d);
    let s_hat = (1.0 - kh3) / (3.0 * c1);
    // B = 2^{1+δ}∫_{1/2}^1 x^λ(1−x)^δ dx = ₂F₁(δ+1, −λ; δ+2; ½)/(δ+1).
    let b = hyp2f1(delta + 1.0, -lambda, delta + 2.0, 0.5) / (delta + 1.0);
    (delta, lambda, b, s_hat)
}

/// Dontsov's closed form for toughness `k` ∈ [0, 1e3].
///
/// # Errors
/// [`crate::AnalyticError::Negative`] / [`crate::AnalyticError::OutOfRange`] for K outside [0, 1e3].
pub fn dontsov(k: f64) -> Result<Dontsov> {
    non_negative("k", k)?;
    in_range("k", k, 0.0, 1e3)?;
    let k4 = k.powi(4);
    let g = |kh: f64| {
        let (_, _, b, s) = parts(kh);
        kh.powi(4) - 3.0 * k4 * b * s
    };
    let kh = if k == 0.0 {
        0.0
    } else {
        bisect(|kh| g(kh) < 0.0, 0.0, 1.0, 200)
    };
    let (delta, lambda, b, s) = parts(kh);
    Ok(Dontsov {
        k,
        k_hat: kh,
        delta,
        lambda,
        gamma: 2.25
            * 2f64.powf(4.0 / 3.0)
            * 3f64.powf(-11.0 / 6.0)
            * b.powf(-0.5)
            * s.powf(1.0 / 6.0),
        omega0: 1.5
            * 2f64.powf(2.0 / 3.0 - lambda)
            * 3f64.powf(-7.0 / 6.0)
            * b.powf(-0.5)
            * s.powf(-1.0 / 6.0),
    })
}

impl Dontsov {
    /// Opening Ω_m(ξ) = Ω_m(0)(1 − |ξ|)^δ(1 + |ξ|)^λ for |ξ| ≤ 1 (0 beyond).
    ///
    /// # Errors
    /// [`crate::AnalyticError::NotFinite`] for non-finite ξ.
    pub fn omega(&self, xi: f64) -> Result<f64> {
        let x = finite("xi", xi)?.abs();
        if x >= 1.0 {
            return Ok(0.0);
        }
        Ok(self.omega0 * (1.0 - x).powf(self.delta) * (1.0 + x).powf(self.lambda))
    }
}
