//! Shared helpers of the integration tests.
#![allow(dead_code)]

use hydrofrac_lbm::{Lattice, LbmError, Real};

/// Runs until the max change of the x-velocity field over `every` steps, relative to its
/// max, is below `tol` (a steady-state residual), or `max_steps` is reached.
/// Returns (steps, final residual).
pub fn run_to_steady<T: Real>(
    lat: &mut Lattice<T>,
    every: u64,
    tol: f64,
    max_steps: u64,
) -> Result<(u64, f64), LbmError> {
    let mut prev = lat.fields();
    let mut steps = 0;
    let mut res = f64::INFINITY;
    while steps < max_steps {
        lat.run(every)?;
        steps += every;
        let f = lat.fields();
        let umax =
            f.ux.iter()
                .chain(f.uy.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-300);
        let dmax = f.dp.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        let mut r: f64 = 0.0;
        for c in 0..f.ux.len() {
            r = r.max((f.ux[c] - prev.ux[c]).abs() / umax);
            r = r.max((f.uy[c] - prev.uy[c]).abs() / umax);
            r = r.max((f.dp[c] - prev.dp[c]).abs() / dmax.max(umax));
        }
        res = r;
        prev = f;
        if r < tol {
            break;
        }
    }
    Ok((steps, res))
}

/// Relative L2 difference sqrt(Σ(a−b)²/Σb²).
pub fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}
