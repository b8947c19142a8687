//! Measures the largest errors of the property tests' checks over many random parameter sets
//! (the same strategy as `tests/properties.rs`), for `docs/validation/ppr.md`.
//!
//! `cargo run -p hydrofrac-ppr --release --example validation_summary [cases]`
#[path = "../tests/common/mod.rs"]
mod common;

use common::{breakpoints, fd5, params, tanh_sinh, uncut_point};
use hydrofrac_ppr::PprLaw;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, TestRng, TestRunner};

fn main() {
    let cases: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(Config::default().rng_algorithm),
    );
    let strat = params();
    let (mut grad, mut energy, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    let t0 = std::time::Instant::now();
    let mut u = 0.123f64;
    let mut next = || {
        u = (u * 9301.0 + 0.49297).fract();
        u
    };
    for _ in 0..cases {
        let p = strat.new_tree(&mut runner).unwrap().current();
        let law = PprLaw::new(p).unwrap();
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        let (xb, yb) = (law.conjugate_delta_n() / dn0, law.conjugate_delta_t() / dt0);
        // Gradient of Ψ.
        let (x, y) = uncut_point(&law, next(), next(), 1e-5);
        let r = law.evaluate(&law.initial_state(), x * dn0, y * dt0);
        let hn = 1e-2 * x.min(1.0 - x).min(xb - x) / p.alpha * dn0;
        let ht = 1e-2 * y.min(1.0 - y).min(yb - y) / p.beta * dt0;
        grad = grad
            .max(
                (r.traction_n - fd5(|d| law.potential(d, y * dt0), x * dn0, hn)).abs()
                    / p.sigma_max,
            )
            .max(
                (r.traction_t - fd5(|d| law.potential(x * dn0, d), y * dt0, ht)).abs() / p.tau_max,
            );
        // Energy integral (normal mode), split as in the test.
        let pts = breakpoints(dn0, p.lambda_n, law.m(), p.alpha);
        let fresh = law.initial_state();
        let w: f64 = pts
            .windows(2)
            .map(|s| tanh_sinh(|d| law.evaluate(&fresh, d, 0.0).traction_n, s[0], s[1]))
            .sum();
        energy = energy.max((w - p.phi_n).abs() / p.phi_n);
        let tp = law.evaluate(&fresh, p.lambda_n * dn0, 0.0).traction_n;
        peak = peak.max((tp - p.sigma_max).abs() / p.sigma_max);
    }
    println!(
        "cases {cases}: max |T − dΨ/dΔ| / strength = {grad:.2e}; max |∫Tn − φn| / φn = {energy:.2e}; max |Tpeak − σ| / σ = {peak:.2e}; {:.2} s",
        t0.elapsed().as_secs_f64()
    );
}
