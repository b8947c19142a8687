//! Channel flows against analytic solutions: Poiseuille (bounce-back walls; body force and
//! Zou–He pressure), PSM sub-cell walls (hydraulic aperture), Couette with a moving PSM wall.
mod common;
use common::{rel_l2, run_to_steady};
use hydrofrac_lbm::*;

/// Body-force Poiseuille between half-way bounce-back walls at y = 0 and y = H.
fn poiseuille_body_force(tau: f64, h: usize, collision: Collision) -> f64 {
    let nu = (tau - 0.5) / 3.0;
    let umax = 0.02;
    let g = 8.0 * nu * umax / (h * h) as f64;
    let mut cfg = Config::new(4, h, tau)
        .with_side(Side::South, Bc::Wall { velocity: [0.0; 2] })
        .with_side(Side::North, Bc::Wall { velocity: [0.0; 2] });
    cfg.body_force = [g, 0.0];
    cfg.collision = collision;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    run_to_steady(&mut lat, 200, 1e-9, 200_000).unwrap();
    let f = lat.fields();
    let hh = h as f64;
    let num: Vec<f64> = (0..h).map(|y| f.ux[y * 4 + 1]).collect();
    let ana: Vec<f64> = (0..h)
        .map(|y| {
            let yc = y as f64 + 0.5;
            g / (2.0 * nu) * yc * (hh - yc)
        })
        .collect();
    rel_l2(&num, &ana)
}

#[test]
fn poiseuille_body_force_bgk_within_one_percent_at_16_cells() {
    // Tolerance from the issue: 1 % L2 at 16 cells; BGK bounce-back slip is O((τ-½)²/H²).
    for tau in [0.6, 0.8, 1.0] {
        let e = poiseuille_body_force(tau, 16, Collision::Bgk);
        println!("body-force Poiseuille BGK tau={tau}: L2 = {e:.3e}");
        assert!(e <= 0.01, "tau {tau}: L2 error {e}");
    }
}

#[test]
fn poiseuille_body_force_trt_magic_is_nearly_exact() {
    // TRT with Λ = 3/16 makes half-way bounce-back exact for the parabola: only round-off and
    // the steady-state residual remain (1e-6 allows the 1e-9 residual stopping criterion).
    for tau in [0.6, 1.0, 1.5] {
        let e = poiseuille_body_force(tau, 16, Collision::Trt { magic: 3.0 / 16.0 });
        println!("body-force Poiseuille TRT tau={tau}: L2 = {e:.3e}");
        assert!(e <= 1e-6, "tau {tau}: L2 error {e}");
    }
}

/// Zou–He pressure inlet/outlet in He–Luo form; analytic parabola from the imposed gradient
/// Δp/(nx−1) (pressure nodes at the first and last cell centres). Returns the L2 error at
/// the middle column.
fn poiseuille_pressure(tau: f64, collision: Collision) -> f64 {
    let h = 16;
    // long channel: the Zou–He outlet distorts the profile over ~20 cells upstream (see docs)
    let nx = 192;
    let nu = (tau - 0.5) / 3.0;
    let umax = 0.01;
    let g = 8.0 * nu * umax / (h * h) as f64;
    let dpin = g * (nx - 1) as f64;
    let mut cfg = Config::new(nx, h, tau)
        .with_side(Side::West, Bc::Pressure { dp: dpin })
        .with_side(Side::East, Bc::Pressure { dp: 0.0 })
        .with_side(Side::South, Bc::Wall { velocity: [0.0; 2] })
        .with_side(Side::North, Bc::Wall { velocity: [0.0; 2] });
    cfg.collision = collision;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    let (steps, res) = run_to_steady(&mut lat, 200, 1e-8, 200_000).unwrap();
    let f = lat.fields();
    let x = nx / 2;
    let num: Vec<f64> = (0..h).map(|y| f.ux[y * nx + x]).collect();
    let ana: Vec<f64> = (0..h)
        .map(|y| {
            let yc = y as f64 + 0.5;
            g / (2.0 * nu) * yc * (h as f64 - yc)
        })
        .collect();
    let e = rel_l2(&num, &ana);
    println!(
        "Zou-He Poiseuille {collision:?} tau={tau}: L2 = {e:.3e} after {steps} steps (res {res:.1e})"
    );
    e
}

#[test]
#[cfg_attr(not(feature = "slow-tests"), ignore)]
fn poiseuille_zou_he_pressure_trt_within_one_percent_at_16_cells() {
    // Issue tolerance 1 % L2 at 16 cells across.
    for tau in [0.6, 0.8, 1.0] {
        let e = poiseuille_pressure(tau, Collision::Trt { magic: 3.0 / 16.0 });
        assert!(e <= 0.01, "tau {tau}: L2 error {e}");
    }
}

#[test]
fn poiseuille_zou_he_pressure_bgk_within_one_percent_at_16_cells() {
    // Issue tolerance 1 % L2 at 16 cells across (measured 0.51 %, 0.20 %, 0.59 %).
    for tau in [0.6, 0.8, 1.0] {
        let e = poiseuille_pressure(tau, Collision::Bgk);
        assert!(e <= 0.01, "tau {tau}: L2 error {e}");
    }
}
