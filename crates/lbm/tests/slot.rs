//! Slots: static opening load, fluid kept in a closed slot (no leakage), geometric
//! conservation of an opening slot, and the tapered slot against the cubic law.
mod common;
use common::{cubic_law_slot, run_to_steady, slot_walls};
use hydrofrac_lbm::*;

/// Upper and lower rock around a rectangular void [x0, x1] × [y0, y1], split at the
/// mid-plane ym; outside the void the two objects meet along y = ym.
fn closed_slot_objects(
    nx: usize,
    ny: usize,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    vy: f64,
) -> Vec<SolidObject> {
    let ym = 0.5 * (y0 + y1);
    let (l, r, t, b) = (-1.0, nx as f64 + 1.0, ny as f64 + 1.0, -1.0);
    let upper = vec![
        [l, ym],
        [x0, ym],
        [x0, y1],
        [x1, y1],
        [x1, ym],
        [r, ym],
        [r, t],
        [l, t],
    ];
    let lower = vec![
        [l, ym],
        [l, b],
        [r, b],
        [r, ym],
        [x1, ym],
        [x1, y0],
        [x0, y0],
        [x0, ym],
    ];
    vec![
        SolidObject::rigid(upper, [0.0, vy]).unwrap(),
        SolidObject::rigid(lower, [0.0, -vy]).unwrap(),
    ]
}

#[test]
fn pressurised_slot_at_rest_face_traction_carries_p_times_l() {
    // At rest with uniform δp the state is exactly steady; the face traction integrates the
    // sampled pressure, so it must give δp·L to round-off (1e-6 is the bound).
    // The PSM operator alone carries nothing (Ω^s = 0 at rest): the momentum exchange puts the
    // static load on the bounce-back links of the fully solid cells instead.
    let (nx, ny) = (48, 24);
    let (x0, x1, y0, y1) = (8.3, 39.7, 9.25, 14.6);
    let dp = 0.004;
    let mut lat: Lattice = Lattice::new(Config::new(nx, ny, 0.8)).unwrap();
    lat.set_objects(closed_slot_objects(nx, ny, x0, x1, y0, y1, 0.0))
        .unwrap();
    lat.set_equilibrium(|_, _| (dp, [0.0; 2]));
    lat.run(200).unwrap();
    let l = x1 - x0;
    for (k, sign) in [(0usize, 1.0), (1, -1.0)] {
        let ff = lat.face_forces(k, 4.0).unwrap();
        let fy: f64 = ff.iter().map(|f| f[1]).sum();
        let fx: f64 = ff.iter().map(|f| f[0]).sum();
        let rel = (fy - sign * dp * l).abs() / (dp * l);
        let mem = lat.object_forces()[k];
        println!(
            "object {k}: traction fy/(dp L) = {:.9}, fx = {fx:.1e}; MEM psm fy = {:.2e}, link fy/(dp L) = {:.6}",
            fy / (dp * l),
            mem.psm[1],
            mem.link[1] / (dp * l)
        );
        assert!(rel < 1e-6, "object {k}: traction {fy} vs {}", sign * dp * l);
        assert!(fx.abs() < 1e-6 * dp * l);
        assert!(mem.psm[1].abs() < 1e-12 * dp * l, "Ω^s must vanish at rest");
    }
}

#[test]
fn closed_slot_keeps_its_fluid_for_ten_thousand_steps() {
    // A closed slot with sub-cell walls and an initial pressure gradient sloshes for 10^4
    // steps. Fully solid cells are inactive: nothing may enter them (< 1e-6 of the slot's
    // fluid), and the slot's fluid Σδp is conserved to round-off (1e-10 relative over 10^4
    // steps of ~1e3 cells each).
    let (nx, ny) = (48, 24);
    let mut lat: Lattice = Lattice::new(Config::new(nx, ny, 0.7)).unwrap();
    lat.set_objects(closed_slot_objects(nx, ny, 6.4, 41.7, 9.3, 14.8, 0.0))
        .unwrap();
    lat.set_equilibrium(|x, _| (0.002 + 0.002 * (x as f64 / nx as f64), [0.0; 2]));
    let m0 = lat.total_mass();
    lat.run(10_000).unwrap();
    let m1 = lat.total_mass();
    let in_solid = lat.fluid_in_solid_cells();
    println!(
        "slot mass drift {:.2e}, fluid in solid {in_solid:.2e}",
        (m1 - m0) / m0
    );
    assert!(in_solid < 1e-6 * m0);
    assert!(((m1 - m0) / m0).abs() < 1e-10);
}

#[test]
fn opening_slot_pressure_drop_matches_volume_change() {
    // Walls of a closed (x-periodic) slot move apart at v each for T steps, then stop; after
    // the acoustic transient δp/(ρ0 c_s²) = δp/p0 must equal −ΔV/V (linearised mass
    // conservation) within 1 % of ΔV/V. ΔV/V = 1 % here. PSM counts partial cells with their
    // full compressible volume, so the measured ratio is ≈ −ΔV/(V + ~2 cells): 300 cells
    // across keep that below 1 % (0.9 % measured; 1.0 % at 200, 1.4 % at 100).
    let ny = 330;
    let (a0, h0) = (14.3, 300.0);
    let v = 3e-4;
    let steps = 5000u64;
    let mut lat: Lattice = Lattice::new(Config::new(1, ny, 0.8)).unwrap();
    let objs = |a: f64, b: f64, vv: f64| slot_walls(a, b, ny, [0.0, -vv], [0.0, vv]);
    lat.set_objects(objs(a0, a0 + h0, v).into()).unwrap();
    let mut opened = 0;
    for k in 1..=steps {
        let s = v * k as f64;
        let vv = if k == steps { 0.0 } else { v };
        let [lo, hi] = objs(a0 - s, a0 + h0 + s, vv);
        opened += lat.update_object(0, lo).unwrap().cells_opened;
        opened += lat.update_object(1, hi).unwrap().cells_opened;
        lat.step().unwrap();
    }
    // let the pressure waves decay with the walls at rest
    lat.run(2_000).unwrap();
    let f = lat.fields();
    let (mut s, mut n) = (0.0, 0.0);
    for y in 0..ny {
        if f.kind[y] == kind::FLUID {
            s += f.dp[y];
            n += 1.0;
        }
    }
    let dp_over_p0 = s / n / (1.0 / 3.0);
    let dv_over_v = 2.0 * v * steps as f64 / h0;
    let rel = (dp_over_p0 + dv_over_v).abs() / dv_over_v;
    println!(
        "opening slot: dp/p0 = {dp_over_p0:.5e}, -dV/V = {:.5e}, rel {rel:.3}, opened {opened}",
        -dv_over_v
    );
    assert!(opened >= 2, "walls should cross cell faces");
    assert!(rel < 0.01, "dp/p0 {dp_over_p0} vs {}", -dv_over_v);
}

/// Tapered slot between two PSM walls, aperture w(x) linear from w0 at x = 0 to w1 at nx,
/// Zou–He pressure at both ends. Returns (Q/Q_cubic, F_upper/F_cubic).
fn tapered(w0: f64, w1: f64, nx: usize, tau: f64, collision: Collision) -> (f64, f64) {
    let ny = (w0.ceil() as usize) + 6;
    let yc = ny as f64 / 2.0;
    let w = |x: f64| w0 + (w1 - w0) * x / nx as f64;
    let nu = (tau - 0.5) / 3.0;
    let dp = 0.002;
    let mut cfg = Config::new(nx, ny, tau)
        .with_side(Side::West, Bc::Pressure { dp })
        .with_side(Side::East, Bc::Pressure { dp: 0.0 });
    cfg.collision = collision;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    let (l, r) = (-1.0, nx as f64 + 1.0);
    let top = ny as f64 + 2.0;
    lat.set_objects(vec![
        SolidObject::rigid(
            vec![
                [l, yc + w(l) / 2.0],
                [r, yc + w(r) / 2.0],
                [r, top],
                [l, top],
            ],
            [0.0; 2],
        )
        .unwrap(),
        SolidObject::rigid(
            vec![
                [l, yc - w(l) / 2.0],
                [l, -2.0],
                [r, -2.0],
                [r, yc - w(r) / 2.0],
            ],
            [0.0; 2],
        )
        .unwrap(),
    ])
    .unwrap();
    run_to_steady(&mut lat, 500, 1e-8, 400_000).unwrap();
    let (q_cl, fy_cl) = cubic_law_slot(&w, nu, dp, nx);
    let q = lat.flux_through_column_face(nx / 2);
    let fy: f64 = lat.face_forces(0, 2.0).unwrap().iter().map(|f| f[1]).sum();
    (q / q_cl, fy / fy_cl)
}

#[test]
fn tapered_slot_flux_and_wall_load_follow_cubic_law() {
    // Aperture 10 → 4 cells (slope 0.0375): lubrication holds to O(slope²); the PSM wall
    // offset (≤ 0.1 cell, τ-dependent) on the narrow end sets the error. Issue bound 5 % for
    // flux and wall load. Narrower ends are measured (not passed) in the next test.
    for tau in [0.6, 0.8] {
        let (qr, fr) = tapered(10.0, 4.0, 160, tau, Collision::Bgk);
        println!("taper 10->4 tau {tau}: Q/Q_cl = {qr:.4}, F/F_cl = {fr:.4}");
        assert!((qr - 1.0).abs() < 0.05, "flux ratio {qr}");
        assert!((fr - 1.0).abs() < 0.05, "load ratio {fr}");
    }
}

#[test]
#[cfg_attr(not(feature = "slow-tests"), ignore)]
fn tapered_slot_below_one_cell_is_measured() {
    // Aperture 10 → w1 ≤ 2 cells (the crack tip), PSM alone (no `GapClosure`; with it the
    // 5 % bounds are met: tests/closure.rs). The 5 % flux bound is NOT met here;
    // this test pins the documented behaviour (docs/validation/lbm.md) so that a change shows:
    // PSM over-predicts the flux of gaps of a few cells (the τ-dependent wall offset, ≈ +0.02
    // … +0.07 cell at τ = 0.8 … 1, is amplified by w³) and sub-cell gaps (each face in its
    // own partial cell) are far more permeable than w³/12. Measured at τ = 0.8:
    // Q/Q_cl = 1.165 (w1 = 2), 1.591 (1), 3.635 (0.5); F/F_cl = 0.984, 0.965, 0.935.
    // Bands: ±5 % of the measured ratios; the wall load (set by the pressure, not the
    // flux) within 7 % of the cubic-law load down to half a cell.
    for (w1, lo, hi) in [(2.0, 1.10, 1.23), (1.0, 1.51, 1.67), (0.5, 3.45, 3.82)] {
        let (qr, fr) = tapered(10.0, w1, 160, 0.8, Collision::Bgk);
        println!("taper 10->{w1}: Q/Q_cl = {qr:.4}, F/F_cl = {fr:.4}");
        assert!(
            qr > lo && qr < hi,
            "w1 {w1}: flux ratio {qr} outside [{lo}, {hi}]"
        );
        assert!((fr - 1.0).abs() < 0.07, "w1 {w1}: load ratio {fr}");
    }
}

/// The two faces of a lens-shaped crack along y = `ym` at (lattice) step `k`: opening
/// w(x) = w0 √(1 − ((x − xc)/L)²) with w0 and L growing in time (the tips cross cells), face
/// stations every 2 cells, velocities the chord to the next step's positions.
fn lens_faces(nx: usize, ny: usize, k: u64) -> [SolidObject; 2] {
    let ym = ny as f64 / 2.0 + 0.5;
    let ((xs, w), (_, w1)) = (
        lens_stations(nx, k as f64),
        lens_stations(nx, k as f64 + 1.0),
    );
    let (l, r, t, b) = (xs[0], *xs.last().unwrap(), ny as f64 + 1.0, -1.0);
    let face = |sign: f64| -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let p: Vec<[f64; 2]> = xs
            .iter()
            .zip(&w)
            .map(|(&x, &wi)| [x, ym + sign * wi / 2.0])
            .collect();
        let v: Vec<[f64; 2]> = w
            .iter()
            .zip(&w1)
            .map(|(a, b)| [0.0, sign * (b - a) / 2.0])
            .collect();
        (p, v)
    };
    common::crack_solids(face(1.0), face(-1.0), [l, r, b, t])
}

/// Face stations x (every 2 cells, from −1 to past the grid) and openings w of the lens of
/// [`lens_faces`] at step k.
fn lens_stations(nx: usize, k: f64) -> (Vec<f64>, Vec<f64>) {
    let xc = nx as f64 / 2.0;
    let (w0, l) = (0.2 + 2e-3 * k, 14.0 + 0.02 * k);
    let xs: Vec<f64> = (0..=nx / 2 + 1).map(|i| -1.0 + 2.0 * i as f64).collect();
    let w: Vec<f64> = xs
        .iter()
        .map(|x| w0 * (1.0 - ((x - xc) / l).powi(2)).max(0.0).sqrt())
        .collect();
    (xs, w)
}

/// Area of the lens of [`lens_faces`] at step k (cells²): the polygon between its two
/// piecewise-linear faces, Σ (w_i + w_{i+1})/2 Δx, independent of the lattice.
fn lens_area(nx: usize, k: u64) -> f64 {
    let (xs, w) = lens_stations(nx, k as f64);
    (1..xs.len())
        .map(|i| 0.5 * (w[i - 1] + w[i]) * (xs[i] - xs[i - 1]))
        .sum()
}

/// Σ fluid fraction of the lattice (1 − Σε over the active cells).
fn fluid_area(lat: &Lattice) -> f64 {
    let mut s = 0.0;
    for y in 0..lat.ny() {
        for x in 0..lat.nx() {
            if lat.cell_kind(x, y) != kind::SOLID {
                s += 1.0 - lat.solid_fraction(x, y);
            }
        }
    }
    s
}

/// A lens-shaped crack that opens and lengthens (its tips cross 12 columns, its faces cross
/// rows, both faces share the cells near the tips), its faces moved every step. Its bounce-back
/// links do not carry the crack's change of fluid area: they sample the face velocity at a few
/// points of faces whose opening varies steeply near the tips, and here they miss 0.8 % of it
/// (asserted > 0.1 %; in the FEM scenes 0.6–1.4 % of the injected volume, hydrofrac
/// docs/validation/lattice.md §8). With the wall-volume books ([`Lattice::correct_wall_volume`]
/// after every update; corrections Σ|m|/p0 = 2.3 % of the change of area) the lattice's mass
/// change is −p0 times its change of fluid area to round-off (1e-9 of it, measured 1e-14), and
/// the state stays finite.
#[test]
fn wall_volume_books_make_the_mass_follow_the_fluid_area_of_an_opening_crack() {
    let (nx, ny, steps) = (64, 20, 600u64);
    let run = |correct: bool| {
        let mut cfg = Config::new(nx, ny, 0.8);
        cfg.conserve_opened_mass = true;
        cfg.conserve_closed_mass = true;
        let mut lat: Lattice = Lattice::new(cfg).unwrap();
        lat.set_objects(lens_faces(nx, ny, 0).into()).unwrap();
        if correct {
            lat.track_wall_volume();
        }
        let (m0, a0) = (lat.total_mass(), fluid_area(&lat));
        let (mut lost, mut gross) = (0.0, 0.0);
        for k in 0..steps {
            let [u, l] = lens_faces(nx, ny, k);
            let up = lat.update_objects(vec![(0, u), (1, l)]).unwrap();
            lost += up.mass_lost - up.mass_created;
            if correct {
                let c = lat.correct_wall_volume().unwrap();
                lost += c.lost;
                gross += c.gross;
            }
            lat.step().unwrap();
        }
        let [u, l] = lens_faces(nx, ny, steps);
        lost += lat.update_objects(vec![(0, u), (1, l)]).unwrap().mass_lost;
        if correct {
            let c = lat.correct_wall_volume().unwrap();
            lost += c.lost;
        }
        let dm = lat.total_mass() - m0 + lost;
        let da = fluid_area(&lat) - a0;
        let finite = lat.fields().dp.iter().all(|p| p.is_finite());
        (dm, da, gross, finite)
    };
    let (dm, da, _, finite) = run(false);
    assert!(finite);
    let plain = (dm / (1.0 / 3.0) + da).abs() / da;
    let (dm, da, gross, finite) = run(true);
    let booked = (dm / (1.0 / 3.0) + da).abs() / da;
    println!(
        "lens crack: area +{da:.3} cells², links alone off by {plain:.3e}, with the books {booked:.3e} (corrections Σ|m| / p0 = {:.3})",
        gross * 3.0
    );
    assert!(da > 20.0, "the crack must open: {da}");
    assert!(
        plain > 1e-3,
        "the links alone should miss the area: {plain:.3e}"
    );
    assert!(gross > 0.0);
    assert!(
        booked < 1e-9,
        "mass change vs −p0 Δ(fluid area): {booked:.3e}"
    );
    assert!(finite);
}

/// With the scenes' threshold (a cell with less than 0.5 % fluid is solid to the fluid,
/// `min_fluid_fraction = 0.005`), the books follow the geometric area: the lattice's mass
/// change is −p0 times the change of the lens's polygon area (trapezoids of its face stations,
/// [`lens_area`], computed without the lattice) to round-off, although the active cells alone
/// miss the slivers below the threshold at the tips (books that count only the active cells'
/// fluid, as before session 12, follow their area instead and miss the polygon's change by
/// 2.0e-5 of it here).
#[test]
fn wall_volume_books_follow_the_polygon_area_across_the_fluid_threshold() {
    let (nx, ny, steps, thr) = (64, 20, 600u64, 0.005);
    let mut cfg = Config::new(nx, ny, 0.8);
    cfg.conserve_opened_mass = true;
    cfg.conserve_closed_mass = true;
    cfg.min_fluid_fraction = thr;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(lens_faces(nx, ny, 0).into()).unwrap();
    lat.track_wall_volume();
    let m0 = lat.total_mass();
    let (mut lost, mut max, mut opened) = (0.0, 0.0f64, 0);
    for k in 0..=steps {
        let [u, l] = lens_faces(nx, ny, k);
        let up = lat.update_objects(vec![(0, u), (1, l)]).unwrap();
        opened += up.cells_opened;
        let c = lat.correct_wall_volume().unwrap();
        lost += up.mass_lost - up.mass_created + c.lost;
        max = max.max(c.max);
        if k < steps {
            lat.step().unwrap();
        }
    }
    let dm = lat.total_mass() - m0 + lost;
    let da = lens_area(nx, steps) - lens_area(nx, 0);
    let cells = fluid_area(&lat) - lens_area(nx, steps);
    let booked = (dm / (1.0 / 3.0) + da).abs() / da;
    println!(
        "lens crack at threshold {thr}: polygon area +{da:.3} cells², active cells' area {cells:+.3e} from it, mass vs −p0 Δ(area) {booked:.3e}, largest correction of a cell {max:.3e}, {opened} cells opened"
    );
    assert!(
        da > 20.0 && opened > 10,
        "the crack must open: {da}, {opened}"
    );
    assert!(
        cells < -1e-4,
        "the threshold must hide some area: {cells:.3e}"
    );
    assert!(
        booked < 1e-9,
        "mass change vs −p0 Δ(polygon area): {booked:.3e}"
    );
    assert!(lat.fields().dp.iter().all(|p| p.is_finite()));
}
