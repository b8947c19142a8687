//! Shared helpers of the integration tests.
#![allow(dead_code)]

use hydrofrac_lbm::{Lattice, LbmError, Real, SolidObject};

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

/// The two walls of an x-invariant slot in a 1-column periodic grid of height `ny`: the
/// lower object fills y < `a` (moving at `v_lo`), the upper one y > `b` (moving at `v_hi`).
pub fn slot_walls(a: f64, b: f64, ny: usize, v_lo: [f64; 2], v_hi: [f64; 2]) -> [SolidObject; 2] {
    [
        SolidObject::rectangle(-1.0, -1.0, 2.0, a, v_lo).unwrap(),
        SolidObject::rectangle(-1.0, b, 2.0, ny as f64 + 1.0, v_hi).unwrap(),
    ]
}

/// Cubic-law (lubrication) reference of a slot of aperture w(x) between Zou–He pressure
/// nodes at the cell centres 0.5 and nx − 0.5 (δp = `dp` at the inlet, 0 at the outlet):
/// (flux Q = Δp / ∫ 12ν/w³ dx, load of one wall ∫ p dx over [0, nx] with p = Δp on
/// [0, 0.5]), midpoint rule with 20 000 intervals.
pub fn cubic_law_slot(w: &dyn Fn(f64) -> f64, nu: f64, dp: f64, nx: usize) -> (f64, f64) {
    let m = 20_000;
    let (xa, xb) = (0.5, nx as f64 - 0.5);
    let h = (xb - xa) / m as f64;
    let resist: f64 = (0..m)
        .map(|i| 12.0 * nu / w(xa + (i as f64 + 0.5) * h).powi(3) * h)
        .sum();
    let q_cl = dp / resist;
    let mut fy_cl = 0.5 * dp;
    let mut acc = 0.0;
    for i in 0..m {
        let x = xa + (i as f64 + 0.5) * h;
        acc += 12.0 * nu / w(x).powi(3) * h * 0.5;
        let p = dp - q_cl * acc;
        acc += 12.0 * nu / w(x).powi(3) * h * 0.5;
        fy_cl += p * h;
    }
    (q_cl, fy_cl)
}

/// Runs `f` on a rayon pool of `threads` threads.
pub fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Bit patterns of a field, for bit-for-bit comparisons.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The two solids of a crack whose faces are the polylines `upper` and `lower` (points left
/// to right, with their velocities), each closed around the box `[l, r] × [b, t]` outside it:
/// the upper solid along its face then the top corners, the lower one the bottom corners then
/// along its face right to left (both counter-clockwise). Returns `[upper, lower]`.
pub fn crack_solids(
    upper: (Vec<[f64; 2]>, Vec<[f64; 2]>),
    lower: (Vec<[f64; 2]>, Vec<[f64; 2]>),
    [l, r, b, t]: [f64; 4],
) -> [SolidObject; 2] {
    let (mut pu, mut vu) = upper;
    pu.extend([[r, t], [l, t]]);
    vu.extend([[0.0; 2]; 2]);
    let (pl, vl) = lower;
    let mut p = vec![[l, b], [r, b]];
    let mut v = vec![[0.0; 2]; 2];
    p.extend(pl.iter().rev());
    v.extend(vl.iter().rev());
    [
        SolidObject::new(pu, vu).unwrap(),
        SolidObject::new(p, v).unwrap(),
    ]
}
