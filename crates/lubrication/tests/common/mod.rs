//! Shared by the integration and convergence tests.
#![allow(dead_code)]
use hydrofrac_lubrication::*;

/// n + 1 equally spaced stations on [a, b].
pub fn uniform(n: usize, a: f64, b: f64) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// Series solution of ∂p/∂t = D ∂²p/∂x² on [0, L], p(0,t) = p₁, ∂p/∂x(L) = 0, p(x,0) = p₀.
pub fn slot_series(x: f64, t: f64, d: f64, l: f64, p0: f64, p1: f64) -> f64 {
    let mut s = 0.0;
    for k in 0..200 {
        let m = (2 * k + 1) as f64 * std::f64::consts::PI / (2.0 * l);
        s += 2.0 / (m * l) * (m * x).sin() * (-(m * m) * d * t).exp();
    }
    p1 + (p0 - p1) * s
}

/// Max pressure error (relative to p₁ − p₀) of the pressurising rigid slot at D t/L² = 0.1.
pub fn rigid_slot_error(n: usize, steps: usize) -> f64 {
    let (mu, cf, w, l) = (1e-3, WATER_COMPRESSIBILITY, 1e-4, 1.0);
    let d = w * w / (12.0 * mu * cf);
    let t_end = 0.1 * l * l / d;
    let f = Fluid::new(mu, cf, 0.0).unwrap();
    let mut cfg = LubricationConfig::new(uniform(n, 0.0, l), f, Well::None);
    let (p0, p1) = (1e5, 1e6);
    cfg.start = Boundary::Pressure(p1);
    let mut s = LubricationSolver::new(cfg).unwrap();
    let ws = vec![w; n + 1];
    s.fill(&Geometry::stations(&ws), p0).unwrap();
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        s.step(dt, 0.0, &Geometry::stations(&ws)).unwrap();
    }
    let mut err: f64 = 0.0;
    for (x, p) in s.cell_centres().iter().zip(s.cell_pressures()) {
        err = err.max((p - slot_series(*x, t_end, d, l, p0, p1)).abs() / (p1 - p0));
    }
    // the boundary inflow must equal the stored increase (conservation) on the way
    let b = s.balance();
    assert!(b.residual().abs() < 1e-12 * b.stored);
    err
}
