//! Shared helpers of the PPR tests (and of `examples/validation_summary.rs`): parameter
//! strategies, sample points, quadrature and its breakpoints, finite differences.
#![allow(dead_code)]

use hydrofrac_ppr::{PprLaw, PprParameters};
use proptest::prelude::*;

/// Random valid parameter sets spanning the ranges: α, β ∈ [1.05, 20] (with the
/// integer fast paths α = β = 2 and α = 3, β = 4 drawn often), φn/φt ∈ [1e-3, 1e3] (equal
/// energies drawn often), strengths 1e3–1e9 Pa, and for the intrinsic law λ log-uniform in
/// [1e-4, 0.99/√α].
pub fn params() -> impl Strategy<Value = PprParameters> {
    (
        any::<bool>(),
        0u8..5,
        1.05f64..20.0,
        1.05f64..20.0,
        -3.0f64..3.0,
        0.0f64..2.0,
        3.0f64..9.0,
        3.0f64..9.0,
        0.0f64..1.0,
        0.0f64..1.0,
        0u8..4,
    )
        .prop_map(|(intr, shape_kind, a, b, lr, lpt, ls, lt, u1, u2, eq)| {
            let (alpha, beta) = match shape_kind {
                0 => (2.0, 2.0),
                1 => (3.0, 4.0),
                _ => (a, b),
            };
            let phi_t = 10f64.powf(lpt);
            let phi_n = if eq == 0 {
                phi_t
            } else {
                phi_t * 10f64.powf(lr)
            };
            let sigma = 10f64.powf(ls);
            let tau = 10f64.powf(lt);
            if intr {
                let lam = |u: f64, s: f64| {
                    let (lo, hi) = (1e-4f64.ln(), (0.99 / s.sqrt()).ln());
                    (lo + u * (hi - lo)).exp()
                };
                PprParameters::intrinsic(
                    phi_n,
                    phi_t,
                    sigma,
                    tau,
                    alpha,
                    beta,
                    lam(u1, alpha),
                    lam(u2, beta),
                )
            } else {
                PprParameters::extrinsic(phi_n, phi_t, sigma, tau, alpha, beta)
            }
        })
}

/// A law from a valid parameter set (panics only if the strategy produced an invalid set).
pub fn law(p: PprParameters) -> PprLaw {
    PprLaw::new(p).unwrap_or_else(|e| panic!("strategy produced invalid parameters {p:?}: {e}"))
}

/// Tanh-sinh (double-exponential) quadrature of f on [a, b], refined until two levels agree
/// to 1e-15 relative. Handles the integrable endpoint singularities (1 − x)^(α−1), α > 1.
pub fn tanh_sinh<F: Fn(f64) -> f64>(f: F, a: f64, b: f64) -> f64 {
    let r = 0.5 * (b - a);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut prev = f64::NAN;
    let mut h: f64 = 0.5;
    for _ in 0..12 {
        let n = (4.0 / h).ceil() as i64;
        let mut sum = 0.0;
        for k in -n..=n {
            let u = k as f64 * h;
            let s = half_pi * u.sinh();
            // 1 − tanh|s| without cancellation.
            let e = (-2.0 * s.abs()).exp();
            let one_minus = 2.0 * e / (1.0 + e);
            let x = if u >= 0.0 {
                b - r * one_minus
            } else {
                a + r * one_minus
            };
            if x <= a || x >= b {
                continue;
            }
            let c = s.cosh();
            let w = half_pi * u.cosh() / (c * c);
            sum += w * f(x);
        }
        let val = r * h * sum;
        if (val - prev).abs() <= 1e-15 * val.abs() {
            return val;
        }
        prev = val;
        h *= 0.5;
    }
    prev
}

/// Fourth-order central difference of f at x with step h.
pub fn fd5<F: Fn(f64) -> f64>(f: F, x: f64, h: f64) -> f64 {
    (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
}

/// Maps a unit fraction u ∈ [0, 1] log-uniformly onto [lo, hi] (lo > 0).
pub fn log_between(u: f64, lo: f64, hi: f64) -> f64 {
    (lo.ln() + u * (hi.ln() - lo.ln())).exp()
}

/// Point (x, y) in normalised separations inside the doubly-uncut box [0, x̄) × [0, ȳ).
pub fn uncut_point(law: &PprLaw, ux: f64, uy: f64, lo: f64) -> (f64, f64) {
    let xbar = law.conjugate_delta_n() / law.delta_n();
    let ybar = law.conjugate_delta_t() / law.delta_t();
    (
        log_between(ux, lo, 0.97) * xbar,
        log_between(uy, lo, 0.97) * ybar,
    )
}

/// Breakpoints for quadrature of one mode: 0, the intrinsic scales m/α·δ and λδ, decades
/// up to δ (tanh-sinh resolves endpoint behaviour; interior scale changes are put on ends).
pub fn breakpoints(delta: f64, lambda: f64, expo: f64, shape: f64) -> Vec<f64> {
    let mut pts = vec![0.0];
    if lambda > 0.0 {
        let c = (expo / shape).min(lambda);
        let mut x = c;
        pts.push(c * delta);
        if lambda > c {
            pts.push(lambda * delta);
            x = lambda;
        }
        while x * 10.0 < 1.0 {
            x *= 10.0;
            pts.push(x * delta);
        }
    } else {
        pts.push(0.5 * delta);
    }
    pts.push(delta);
    pts
}
