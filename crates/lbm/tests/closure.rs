//! Sub-grid gap closure ([`GapClosure`]).
//!
//! Calibration/validation split: the closure's drag is *derived* per column from the
//! x-invariant (uniform) slot of that column's cross-section. The uniform-slot tests below
//! check that derivation (the column model against the lattice, and that the closed uniform
//! slot carries the cubic-law flux) — they are consistency checks, not validation. The
//! validation is on shapes never used for calibration: a linear taper and a parabolic taper
//! from 10 cells down to below one cell, whose flux and wall load are compared with the
//! cubic-law integral (issue bound 5 %).
mod common;
use common::{bits, cubic_law_slot, in_pool, run_to_steady, slot_walls};
use hydrofrac_lbm::*;

/// Pressure drop per cell of the uniform slots.
const UNIFORM_G: f64 = 1e-6;

/// x-invariant slot: walls at y = a and a + w in a 1-column periodic grid, pressure drop
/// `UNIFORM_G` per cell, closure as given (not yet run).
fn uniform_lattice(tau: f64, a: f64, w: f64, closure: Option<GapClosure>) -> Lattice {
    uniform_lattice_with(tau, a, w, closure, Collision::Bgk)
}

/// The same with the lattice collision `collision`.
fn uniform_lattice_with(
    tau: f64,
    a: f64,
    w: f64,
    closure: Option<GapClosure>,
    collision: Collision,
) -> Lattice {
    let ny = (a + w).ceil() as usize + 3;
    let mut cfg = Config::new(1, ny, tau);
    cfg.pressure_drop_x = UNIFORM_G;
    cfg.gap_closure = closure;
    cfg.collision = collision;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(slot_walls(a, a + w, ny, [0.0; 2], [0.0; 2]).into())
        .unwrap();
    lat
}

/// The uniform slot run to steady state. Returns (measured Q/Q_cl, the closure's record of
/// the gap, set before running).
fn uniform(tau: f64, a: f64, w: f64, closure: Option<GapClosure>) -> (f64, Option<ClosedGap>) {
    uniform_with(tau, a, w, closure, Collision::Bgk)
}

/// The same with the lattice collision `collision`.
fn uniform_with(
    tau: f64,
    a: f64,
    w: f64,
    closure: Option<GapClosure>,
    collision: Collision,
) -> (f64, Option<ClosedGap>) {
    let nu = (tau - 0.5) / 3.0;
    let mut lat = uniform_lattice_with(tau, a, w, closure, collision);
    let gap = lat.closed_gaps().first().copied();
    run_to_steady(&mut lat, 200, 1e-12, 2_000_000).unwrap();
    let q = lat.flux_through_column_face(0);
    let qcl = UNIFORM_G * w * w * w / (12.0 * nu);
    (q / qcl, gap)
}

/// Uniform slots (τ, lower wall a, aperture w): aligned and sub-cell walls, one partial cell
/// holding both faces (w = 0.5 at a = 2.25 / 2.0), two partial half cells (w = 1 at 2.5),
/// and 1.7 … 4.5 cells.
fn uniform_cases() -> Vec<(f64, f64, f64)> {
    let mut v = Vec::new();
    for tau in [0.6, 0.8, 1.0] {
        for (a, w) in [
            (2.25, 0.5),
            (2.0, 0.5),
            (2.5, 1.0),
            (2.3, 1.7),
            (2.0, 3.0),
            (2.6, 4.5),
        ] {
            v.push((tau, a, w));
        }
    }
    v
}

#[test]
fn column_model_predicts_the_unclosed_lattice_flux() {
    // The closure's direct steady solve of the x-invariant column (3n linear equations in
    // the x-odd populations) against the lattice itself time-stepped to a 1e-12 residual
    // without the closure: two independent routes to the same number. Tolerance 1e-6
    // relative (the residual times the slow-mode time constant).
    for (tau, a, w) in uniform_cases() {
        let (measured, _) = uniform(tau, a, w, None);
        let model = uniform_model_only(tau, a, w).open_flux_ratio;
        println!("tau {tau} a {a} w {w}: unclosed Q/Q_cl lattice {measured:.7}, model {model:.7}");
        assert!(
            (measured / model - 1.0).abs() < 1e-6,
            "{measured} vs {model}"
        );
    }
}

/// The closure's record of a uniform slot's gap, without running.
fn uniform_model_only(tau: f64, a: f64, w: f64) -> ClosedGap {
    let lat = uniform_lattice(tau, a, w, Some(GapClosure::default()));
    assert_eq!(lat.closed_gaps().len(), 1);
    lat.closed_gaps()[0]
}

#[test]
fn gap_collision_model_predicts_the_trt_lattice_flux() {
    // The default closure runs the gaps' cells with TRT (Λ = 3/16) on a BGK lattice; its
    // column model's drag-free flux under that collision (`gap_open_flux_ratio`) must be
    // what a lattice running TRT everywhere carries, time-stepped to 1e-12 without the
    // closure (in a uniform slot every active cell is a gap cell). Tolerance 1e-6 as above.
    // Cases: the one-cell gaps BGK cannot close at τ = 0.6 and a 3-row gap.
    let trt = Collision::Trt { magic: 3.0 / 16.0 };
    for (tau, a, w) in [
        (0.6, 2.25, 0.5),
        (0.6, 2.5, 1.0),
        (0.6, 2.3, 1.7),
        (1.0, 2.25, 0.5),
    ] {
        let (measured, _) = uniform_with(tau, a, w, None, trt);
        let gap = uniform_model_only(tau, a, w);
        println!(
            "tau {tau} a {a} w {w}: TRT lattice Q/Q_cl {measured:.7}, gap-collision model {:.7}",
            gap.gap_open_flux_ratio
        );
        assert!((measured / gap.gap_open_flux_ratio - 1.0).abs() < 1e-6);
    }
}

#[test]
fn closure_gives_uniform_slots_the_cubic_law_flux() {
    // Calibration consistency: with the closure the uniform slot carries what the closure
    // predicts (1e-6, as above), and that is the cubic law (1e-9: the root-finder's 1e-13 on
    // ln Q). With the default gap collision (TRT, Λ = 3/16) every one of the 18 slots is
    // reached, the one-cell gaps at τ = 0.6 that BGK makes too tight (Q/Q_cl = 0.57, 0.08)
    // included: under TRT they are too permeable and a positive drag closes them.
    for (tau, a, w) in uniform_cases() {
        let (measured, gap) = uniform(tau, a, w, Some(GapClosure::default()));
        let gap = gap.unwrap();
        println!(
            "tau {tau} a {a} w {w}: closed Q/Q_cl {measured:.9} (model {:.9}), k = {:.4e}, unclosed {:.4}, gap collision alone {:.4}",
            gap.flux_ratio, gap.drag, gap.open_flux_ratio, gap.gap_open_flux_ratio
        );
        assert!((measured / gap.flux_ratio - 1.0).abs() < 1e-6);
        assert!((gap.flux_ratio - 1.0).abs() < 1e-9, "{gap:?}");
        assert!(
            (measured - 1.0).abs() < 1e-6,
            "tau {tau} a {a} w {w}: {measured}"
        );
    }
}

#[test]
fn bgk_gap_collision_cannot_open_a_tight_one_cell_gap() {
    // Why the gap collision is TRT by default: keeping the lattice's BGK collision in the
    // gaps (`gap_trt_magic: None`, the former closure), a partial cell holding both faces at
    // τ = 0.6 carries 0.57 of the cubic law and needs an anti-drag beyond the stability bound
    // (−¼ λ), so it is left alone (k = 0): the flux stays the lattice's own. At τ = 0.8 the
    // same gap is too permeable and the drag closes it.
    let bgk_gaps = GapClosure::default().with_gap_trt_magic(None).unwrap();
    let (r, gap) = uniform(0.6, 2.25, 0.5, Some(bgk_gaps));
    let gap = gap.unwrap();
    println!(
        "BGK gap collision, tau 0.6, w 0.5: Q/Q_cl {r:.4}, k {}",
        gap.drag
    );
    assert_eq!(gap.drag, 0.0);
    assert_eq!(gap.flux_ratio, gap.open_flux_ratio);
    assert_eq!(gap.gap_open_flux_ratio, gap.open_flux_ratio);
    assert!(
        (r / gap.open_flux_ratio - 1.0).abs() < 1e-6 && r < 0.6,
        "{r}"
    );
    let (r, gap) = uniform(0.8, 2.25, 0.5, Some(bgk_gaps));
    assert!(gap.unwrap().drag > 0.0 && (r - 1.0).abs() < 1e-6, "{r}");
}

/// Length (cells) and inlet aperture of the tapered slots.
const TAPER_NX: usize = 160;
const TAPER_W0: f64 = 10.0;

/// Slot of length `TAPER_NX` between two PSM walls symmetric about y = yc with aperture
/// w(x) ≤ `TAPER_W0` (polyline sampled at every cell face), Zou–He pressure ends. Returns
/// (Q/Q_cl, F_upper/F_cl, steps).
fn taper(
    w: &dyn Fn(f64) -> f64,
    tau: f64,
    yc_off: f64,
    closure: Option<GapClosure>,
) -> (f64, f64, u64) {
    let nx = TAPER_NX;
    let ny = (TAPER_W0.ceil() as usize) + 6;
    let yc = ny as f64 / 2.0 + yc_off;
    let nu = (tau - 0.5) / 3.0;
    let dp = 0.002;
    let mut cfg = Config::new(nx, ny, tau)
        .with_side(Side::West, Bc::Pressure { dp })
        .with_side(Side::East, Bc::Pressure { dp: 0.0 });
    cfg.gap_closure = closure;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    let (l, r) = (-1.0, nx as f64 + 1.0);
    let top = ny as f64 + 2.0;
    let xs: Vec<f64> = (0..=nx + 2).map(|i| l + i as f64).collect();
    let mut upper: Vec<[f64; 2]> = xs.iter().map(|&x| [x, yc + w(x) / 2.0]).collect();
    upper.extend([[r, top], [l, top]]);
    let mut lower: Vec<[f64; 2]> = xs.iter().rev().map(|&x| [x, yc - w(x) / 2.0]).collect();
    lower.extend([[l, -2.0], [r, -2.0]]);
    lat.set_objects(vec![
        SolidObject::rigid(upper, [0.0; 2]).unwrap(),
        SolidObject::rigid(lower, [0.0; 2]).unwrap(),
    ])
    .unwrap();
    let (steps, res) = run_to_steady(&mut lat, 500, 1e-8, 150_000).unwrap();
    if res >= 1e-8 {
        println!("  (not steady: residual {res:.1e} after {steps} steps)");
    }
    let (q_cl, fy_cl) = cubic_law_slot(w, nu, dp, nx);
    let q = lat.flux_through_column_face(nx / 2);
    let fy: f64 = lat.face_forces(0, 2.0).unwrap().iter().map(|f| f[1]).sum();
    (q / q_cl, fy / fy_cl, steps)
}

/// Linear taper w0 = 10 → w1 over L = 160 cells.
fn linear(w1: f64) -> impl Fn(f64) -> f64 {
    let l = TAPER_NX as f64;
    move |x: f64| TAPER_W0 + (w1 - TAPER_W0) * x / l
}

/// Parabolic taper w1 + (10 − w1)(1 − x/L)², L = 160: flat at the narrow end, so a long
/// stretch near w1 (a shape not used in any calibration).
fn parabolic(w1: f64) -> impl Fn(f64) -> f64 {
    let l = TAPER_NX as f64;
    move |x: f64| w1 + (TAPER_W0 - w1) * (1.0 - x / l).powi(2)
}

/// Runs the closed taper `shape` (slot centred on a cell face, `yc_off` = 0, or on a cell
/// row, ½) and asserts the bounds: flux and upper-wall load within 5 % of the
/// cubic-law integral Δp / ∫12μ/w³ dx and of ∫p dx.
fn assert_closed_taper_follows_cubic_law(
    name: &str,
    shape: &dyn Fn(f64) -> f64,
    tau: f64,
    yc_off: f64,
) {
    let t = std::time::Instant::now();
    let (q, f, steps) = taper(shape, tau, yc_off, Some(GapClosure::default()));
    println!(
        "closed {name} +{yc_off} tau {tau}: Q/Q_cl = {q:.4}, F/F_cl = {f:.4} ({steps} steps, {:.2} s)",
        t.elapsed().as_secs_f64()
    );
    assert!((q - 1.0).abs() < 0.05, "{name} tau {tau}: flux ratio {q}");
    assert!((f - 1.0).abs() < 0.05, "{name} tau {tau}: load ratio {f}");
}

#[test]
fn tapered_slot_to_below_one_cell_follows_cubic_law_with_closure() {
    // Validation (not calibration): the linear taper of `slot.rs` down to 2 and ¼ cell,
    // slot centred on a cell face. Issue bound: flux and upper-wall load within 5 % of the
    // cubic-law integral Δp / ∫12μ/w³ dx and of ∫p dx. Unclosed, the same runs give
    // Q/Q_cl = 1.06 … 11.7 (docs/validation/lbm.md).
    for tau in [0.6, 0.8, 1.0] {
        for w1 in [2.0, 0.25] {
            let name = format!("linear taper 10->{w1}");
            assert_closed_taper_follows_cubic_law(&name, &linear(w1), tau, 0.0);
        }
    }
}

#[test]
fn parabolic_taper_follows_cubic_law_with_closure() {
    // Second validation shape: parabolic taper to one cell (unclosed Q/Q_cl = 1.85 at
    // τ = 0.6). Same 5 % bounds.
    for tau in [0.6, 0.8, 1.0] {
        assert_closed_taper_follows_cubic_law("parabolic taper 10->1", &parabolic(1.0), tau, 0.0);
    }
}

#[test]
fn row_centred_tapers_at_tau_0_6_follow_cubic_law_with_closure() {
    // The crack tip centred on a cell row at τ = 0.6: below one cell both faces share one
    // partial cell, which a BGK lattice makes far too tight (unclosed Q/Q_cl = 0.30 / 0.50 /
    // 0.66 for these three tapers; with drag alone on BGK gaps 0.29 / 0.47 / 0.57, since no
    // stable anti-drag opens them). The default gap collision (TRT, Λ = 3/16, in the gap
    // cells only; the lattice stays BGK) makes them too permeable instead, and the drag
    // closes them. Same 5 % bounds, same cubic-law reference.
    let tau = 0.6;
    assert_closed_taper_follows_cubic_law("linear taper 10->0.5", &linear(0.5), tau, 0.5);
    assert_closed_taper_follows_cubic_law("parabolic taper 10->1", &parabolic(1.0), tau, 0.5);
    assert_closed_taper_follows_cubic_law("linear taper 10->0.25", &linear(0.25), tau, 0.5);
}

#[test]
fn closure_drag_balances_momentum_exactly() {
    // Periodic 1.4-cell slot (two partial cells) driven by a pressure jump Δp at the seam:
    // per step the jump injects Δp·(N − 1/3) of x-momentum (N active rows, derivation in
    // psm.rs). With the closure the walls take it through Ω^s, links *and* the drag's
    // reaction; the total must match to round-off and the steady residual (1e-8), and the
    // drag must carry a real share of it (it is what fixes the flux).
    let (tau, dp) = (0.8, 1e-5);
    let ny = 8;
    let mut cfg = Config::new(1, ny, tau);
    cfg.pressure_drop_x = dp;
    cfg.gap_closure = Some(GapClosure::default());
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(slot_walls(3.3, 4.7, ny, [0.0; 2], [0.0; 2]).into())
        .unwrap();
    assert!(lat.closed_gaps()[0].drag > 0.0);
    run_to_steady(&mut lat, 500, 1e-13, 2_000_000).unwrap();
    let n = (0..ny)
        .filter(|&y| lat.cell_kind(0, y) != kind::SOLID)
        .count() as f64;
    let fx: f64 = lat.object_forces().iter().map(|f| f.total()[0]).sum();
    let fd: f64 = lat.object_forces().iter().map(|f| f.drag[0]).sum();
    let expect = dp * (n - 1.0 / 3.0);
    let rel = (fx - expect).abs() / expect;
    println!(
        "closure momentum balance: rel err {rel:.2e}, drag share {:.3}",
        fd / fx
    );
    assert!(rel < 1e-8, "{fx} vs {expect}");
    assert!(fd / fx > 0.1, "drag share {}", fd / fx);
    // the two walls share the drag reaction equally
    let f = lat.object_forces();
    assert!((f[0].drag[0] - f[1].drag[0]).abs() < 1e-15 * fd.abs().max(1e-300));
}

/// Closed wedge-shaped void (aperture 3 → 0.4 cell over x ∈ [6, 42]) between two rock
/// objects that meet along y = 6 outside it, walls moving apart at ±v.
fn wedge(dy: f64, v: f64) -> Vec<SolidObject> {
    let (nx, ny, ym) = (48.0, 12.0, 6.0);
    let (x0, x1) = (6.0, 42.0);
    let w = |x: f64| 3.0 + (0.4 - 3.0) * (x - x0) / (x1 - x0) + 2.0 * dy;
    let xs: Vec<f64> = (0..=36).map(|i| x0 + i as f64).collect();
    let mut upper = vec![[-1.0, ym], [x0, ym]];
    upper.extend(xs.iter().map(|&x| [x, ym + w(x) / 2.0]));
    upper.extend([
        [x1, ym],
        [nx + 1.0, ym],
        [nx + 1.0, ny + 1.0],
        [-1.0, ny + 1.0],
    ]);
    let mut lower = vec![
        [-1.0, ym],
        [-1.0, -1.0],
        [nx + 1.0, -1.0],
        [nx + 1.0, ym],
        [x1, ym],
    ];
    lower.extend(xs.iter().rev().map(|&x| [x, ym - w(x) / 2.0]));
    lower.push([x0, ym]);
    vec![
        SolidObject::rigid(upper, [0.0, v]).unwrap(),
        SolidObject::rigid(lower, [0.0, -v]).unwrap(),
    ]
}

fn wedge_lattice(tau: f64) -> Lattice {
    let mut cfg = Config::new(48, 12, tau);
    cfg.gap_closure = Some(GapClosure::default());
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(wedge(0.0, 0.0)).unwrap();
    lat.set_equilibrium(|x, _| (0.002 + 0.002 * (x as f64 / 48.0), [0.0; 2]));
    lat
}

#[test]
fn closure_conserves_the_fluid_of_a_closed_wedge() {
    // A closed wedge sloshing for 5000 steps with the closure active in every column: the
    // drag's Guo source has zero mass, so Σδp is conserved to round-off (1e-10 relative, as
    // the unclosed closed slot) and nothing enters the solid cells (< 1e-6).
    for tau in [0.6, 1.0] {
        let mut lat = wedge_lattice(tau);
        let with_drag = lat.closed_gaps().iter().filter(|g| g.drag != 0.0).count();
        assert!(with_drag >= 30, "{with_drag} columns with drag");
        let m0 = lat.total_mass();
        lat.run(5000).unwrap();
        let m1 = lat.total_mass();
        println!("wedge tau {tau}: mass drift {:.2e}", (m1 - m0) / m0);
        assert!(((m1 - m0) / m0).abs() < 1e-10);
        assert!(lat.fluid_in_solid_cells() < 1e-6 * m0);
    }
}

#[test]
fn closure_is_deterministic_and_incremental_updates_match_a_rebuild() {
    // Moving the walls with update_object must give the same gaps and drags as a full
    // set_objects (the closure is recomputed for the touched columns), and the run must be
    // bit-identical with 1 and 2 threads.
    let mut a = wedge_lattice(0.8);
    let mut b = a.clone();
    let new = wedge(0.35, 0.002);
    a.update_object(0, new[0].clone()).unwrap();
    a.update_object(1, new[1].clone()).unwrap();
    b.set_objects(new).unwrap();
    assert_eq!(a.closed_gaps(), b.closed_gaps());
    let run = |lat: &Lattice, threads: usize| {
        in_pool(threads, || {
            let mut l = lat.clone();
            l.run(300).unwrap();
            (l.fields(), l.object_forces().to_vec())
        })
    };
    let (fa, oa) = run(&a, 1);
    let (fb, ob) = run(&b, 1);
    let (f2, o2) = run(&a, 2);
    assert_eq!(bits(&fa.ux), bits(&fb.ux));
    assert_eq!(bits(&fa.dp), bits(&fb.dp));
    assert_eq!(oa, ob);
    assert_eq!(bits(&fa.ux), bits(&f2.ux));
    assert_eq!(bits(&fa.dp), bits(&f2.dp));
    assert_eq!(oa, o2);
}

#[test]
fn bad_closure_settings_are_typed_errors() {
    assert!(matches!(
        GapClosure::new(0.0, 8.0),
        Err(LbmError::InvalidParameter {
            name: "gap_closure.full_below",
            ..
        })
    ));
    assert!(matches!(
        GapClosure::new(6.0, 5.0),
        Err(LbmError::InvalidParameter {
            name: "gap_closure.off_above",
            ..
        })
    ));
    let mut cfg = Config::new(4, 4, 0.8);
    cfg.gap_closure = Some(GapClosure {
        full_below: f64::NAN,
        ..GapClosure::default()
    });
    assert!(Lattice::<f64>::new(cfg).is_err());
    for m in [0.0, -0.1, f64::INFINITY, f64::NAN] {
        assert!(matches!(
            GapClosure::default().with_gap_trt_magic(Some(m)),
            Err(LbmError::InvalidParameter {
                name: "gap_closure.gap_trt_magic",
                ..
            })
        ));
    }
    assert!(GapClosure::default().with_gap_trt_magic(None).is_ok());
}

#[test]
#[cfg_attr(not(feature = "slow-tests"), ignore)]
fn taper_table_with_and_without_closure() {
    // The table of docs/validation/lbm.md: linear and parabolic tapers, slot centred on a
    // cell face (yc + 0) or on a cell row (yc + ½: near the tip both faces share cells),
    // τ = 0.6, 0.8, 1.0, tips w1 = 2, 1, ½, ¼, unclosed and closed (default closure: TRT
    // gap collision on the BGK lattice), with wall time. Asserted: the 5 % bounds on flux
    // and wall load for every closed case.
    for tau in [0.6, 0.8, 1.0] {
        for w1 in [2.0, 1.0, 0.5, 0.25] {
            for (name, off) in [
                ("linear", 0.0),
                ("linear", 0.5),
                ("parabolic", 0.0),
                ("parabolic", 0.5),
            ] {
                let f: Box<dyn Fn(f64) -> f64> = if name == "linear" {
                    Box::new(linear(w1))
                } else {
                    Box::new(parabolic(w1))
                };
                let t0 = std::time::Instant::now();
                let (q0, f0, s0) = taper(&*f, tau, off, None);
                let t1 = std::time::Instant::now();
                let (q1, f1, s1) = taper(&*f, tau, off, Some(GapClosure::default()));
                let t2 = std::time::Instant::now();
                println!(
                    "| {name} | +{off} | {w1} | {tau} | {q0:.3} | {f0:.3} | {q1:.3} | {f1:.3} | {:.1} / {:.1} s ({s0} / {s1} steps) |",
                    (t1 - t0).as_secs_f64(),
                    (t2 - t1).as_secs_f64()
                );
                assert!(
                    (q1 - 1.0).abs() < 0.05,
                    "{name} +{off} w1 {w1} tau {tau}: Q {q1}"
                );
                assert!(
                    (f1 - 1.0).abs() < 0.05,
                    "{name} +{off} w1 {w1} tau {tau}: F {f1}"
                );
            }
        }
    }
}
