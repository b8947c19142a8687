//! Validation of hydrofrac-lubrication against conservation laws and closed forms.
mod common;

use common::{rigid_slot_error, uniform};
use hydrofrac_lubrication::*;

/// Composite Simpson rule (independent of the solver's exact half-cell integral).
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, m: usize) -> f64 {
    let h = (b - a) / m as f64;
    let mut s = f(a) + f(b);
    for k in 1..m {
        s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn injected_equals_stored_plus_compression_to_round_off() {
    // A KGD-like opening that grows and lengthens with time (cells open at the tips while fluid
    // is injected at the centre). Reference: the conservation law
    //   initial + ∫Q dt = Σ Vᵢ [1 + c_f (pᵢ − p_ref)]
    // with Vᵢ computed here from the prescribed apertures. Tolerance 1e-12 relative: the scheme is
    // conservative by construction, so only round-off (~1e-16 per operation, ~1e3 steps) remains.
    let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 1e6).unwrap();
    let n = 80;
    let st = uniform(n, -1.0, 1.0);
    let mut s =
        LubricationSolver::new(LubricationConfig::new(st.clone(), f, Well::Station(40))).unwrap();
    let shape = |t: f64| -> Vec<f64> {
        let l = 0.2 + 0.6 * t; // half-length
        let w0 = 1e-4 * (1.0 + t);
        st.iter()
            .map(|x| w0 * (1.0 - (x / l).powi(2)).max(0.0).sqrt())
            .collect()
    };
    s.fill(&Geometry::stations(&shape(0.0)), 1e6).unwrap();
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    for k in 1..=1000 {
        let w = shape(k as f64 * dt);
        s.step(dt, 3e-4, &Geometry::stations(&w)).unwrap();
        let b = s.balance();
        let expect: f64 = (0..n)
            .map(|i| {
                let v = (st[i + 1] - st[i]) * 0.5 * (w[i] + w[i + 1]);
                v * (1.0 + f.compressibility() * (s.cell_pressures()[i] - 1e6))
            })
            .sum();
        let supplied = b.initial + b.injected + b.boundary_inflow - b.trapped;
        worst = worst.max((supplied - expect).abs() / expect);
        assert!(b.residual().abs() <= 1e-12 * b.stored);
    }
    assert!(worst < 1e-12, "worst relative balance error {worst:e}");
    // injected volume is Q·t for the full model
    let b = s.balance();
    assert!((b.injected - 3e-4 * 1.0).abs() < 1e-15);
    assert!(b.compression.abs() > 0.0);
}

#[test]
fn steady_flux_through_varying_slot_matches_resistance_integral() {
    // Steady flow between two prescribed pressures through w(x) = w₀(1 + ½ sin πx/L):
    // q = Δp / ∫ 12μ/w³ dx. Piecewise-linear sampling of w makes the discrete resistance exact for
    // the sampled profile (checked against Simpson to 1e-10), and O(h²) for the smooth one
    // (tolerance 2e-3 at 64 cells: the h² constant estimated as |w''/w|·L²/12·3 ≈ 1.2/N²·… ≈ 1e-3).
    let mu = 0.5;
    let f = Fluid::new(mu, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
    let len = 0.3;
    let w0 = 2e-4;
    let wfun = |x: f64| w0 * (1.0 + 0.5 * (std::f64::consts::PI * x / len).sin());
    let n = 64;
    let st = uniform(n, 0.0, len);
    let mut cfg = LubricationConfig::new(st.clone(), f, Well::None);
    let (p_in, p_out) = (2.0e5, 0.5e5);
    cfg.start = Boundary::Pressure(p_in);
    cfg.end = Boundary::Pressure(p_out);
    let mut s = LubricationSolver::new(cfg).unwrap();
    let w: Vec<f64> = st.iter().map(|&x| wfun(x)).collect();
    s.fill(&Geometry::stations(&w), p_out).unwrap();
    for _ in 0..3 {
        s.step(1e9, 0.0, &Geometry::stations(&w)).unwrap();
    }
    let q = s.station_fluxes();
    // resistance of the piecewise-linear profile, by Simpson per cell
    let r_pl: f64 = (0..n)
        .map(|i| {
            let (a, b, x0, x1) = (w[i], w[i + 1], st[i], st[i + 1]);
            simpson(
                |x| 12.0 * mu / (a + (b - a) * (x - x0) / (x1 - x0)).powi(3),
                x0,
                x1,
                400,
            )
        })
        .sum();
    let r_smooth = simpson(|x| 12.0 * mu / wfun(x).powi(3), 0.0, len, 20000);
    let q_pl = (p_in - p_out) / r_pl;
    let q_sm = (p_in - p_out) / r_smooth;
    for qj in &q {
        assert!((qj - q_pl).abs() < 1e-10 * q_pl, "{qj} vs {q_pl}");
    }
    assert!((q[0] - q_sm).abs() < 2e-3 * q_sm, "{} vs {}", q[0], q_sm);
}

#[test]
fn pressurising_rigid_slot_matches_diffusion_series() {
    // Rigid slot, inlet pressure stepped from p₀ to p₁: the cubic law plus compressible storage
    // is the diffusion equation with D = w²/(12 μ c_f). Backward Euler + centred FV: error
    // O(Δt) + O(h²); at 50 cells / 400 steps the measured error is 4.6e-4 of the jump and
    // tests/convergence.rs shows it falls 4× per (h/2, Δt/4) refinement, so 1e-3 (≈ 2× the
    // measured value, well below the 7e-3 error of the next-coarser level) is the tolerance.
    let e = rigid_slot_error(50, 400);
    assert!(e < 1e-3, "error {e}");
}

#[test]
fn closed_and_vanishing_apertures_stay_finite_and_conservative() {
    // w → 0: apertures 1e-30 … 0, cells closing with fluid in them, subnormal openings. Expect
    // finite pressures, dry cells at the reference pressure, and an exact balance.
    let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 0.0).unwrap();
    let n = 20;
    let st = uniform(n, 0.0, 1.0);
    let mut s = LubricationSolver::new(LubricationConfig::new(st, f, Well::SymmetryPlane)).unwrap();
    let mut w = vec![1e-4; n + 1];
    w[10] = 1e-30; // a neck, present from the start (changes of its volume stay below 1e-30 m)
    s.fill(&Geometry::stations(&w), 0.0).unwrap();
    for k in 0..60 {
        // close the far half progressively, then leave a nearly-closed neck
        for (j, wj) in w.iter_mut().enumerate() {
            if j > 15 && k > 5 {
                *wj = 0.0;
            }
            if j == 10 {
                *wj = [1e-30, 1e-31, 5e-324, 0.0][k % 4];
            }
        }
        s.step(1e-3, 1e-7, &Geometry::stations(&w)).unwrap();
        for p in s.cell_pressures() {
            assert!(p.is_finite());
        }
        let b = s.balance();
        assert!(b.residual().abs() <= 1e-12 * b.stored, "{:?}", b);
    }
    assert_eq!(s.cell_states()[19], CellState::Dry);
    assert_eq!(s.cell_pressures()[19], 0.0);
    // Behind the (nearly) closed neck the well side is a rigid closed slot: it can store the
    // injected fluid only by compression, so its volume-weighted mean pressure is
    // ΔM/(c_f V_well side) (linear EOS, exact); 1e-6 covers the neck's leakage
    // (T ∝ (1e-12)³ ≈ 0). The far pocket, squeezed by the closing cells, is pressurised instead.
    let b = s.balance();
    let v = s.cell_volumes();
    let v_left: f64 = v[..10].iter().sum();
    let p_mean: f64 = (0..10).map(|i| v[i] * s.cell_pressures()[i]).sum::<f64>() / v_left;
    let p_expect = b.injected / (WATER_COMPRESSIBILITY * v_left);
    assert!(
        (p_mean - p_expect).abs() < 1e-6 * p_expect,
        "{p_mean} {p_expect}"
    );
    assert!(s.cell_pressures()[12] > 1e3 * p_expect);
}

#[test]
fn lag_front_fills_a_tip_cell_progressively() {
    // An opening far larger than the injected fluid: with a lag model the fluid front advances
    // by filling cells held at the cavitation pressure, and its position x_f obeys the volume
    // balance ∫₀^{x_f} w dx = Q/2·t (rigid, uniform slot: x_f = Q t/(2w) up to compression).
    let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 0.0).unwrap();
    let n = 50;
    let mut cfg = LubricationConfig::new(uniform(n, 0.0, 1.0), f, Well::SymmetryPlane);
    cfg.front = FrontModel::Lag {
        cavitation_pressure: 0.0,
    };
    let mut s = LubricationSolver::new(cfg).unwrap();
    let w = vec![1e-3; n + 1];
    let q = 2e-5;
    let dt = 0.5;
    for _ in 0..20 {
        s.step(dt, q, &Geometry::stations(&w)).unwrap();
        let b = s.balance();
        assert!(b.residual().abs() <= 1e-12 * b.stored);
    }
    let t = 20.0 * dt;
    let xf = s.fronts().1.unwrap();
    let expect = 0.5 * q * t / 1e-3;
    // compression of the wet part (p ≤ a few kPa, c_f p ~ 1e-6) is the only difference
    assert!((xf - expect).abs() < 1e-4 * expect, "{xf} vs {expect}");
    assert!(s.cell_states().contains(&CellState::Lag));
    assert!(s.cell_pressures().iter().all(|p| *p >= 0.0));
}

/// A slot that opens cell by cell from the well (symmetry plane) faster than the injection fills
/// it: the newly opened tip cell sucks hard under zero lag.
fn run_opening_slot(front: FrontModel, rate: f64) -> (LubricationSolver, Vec<f64>) {
    let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 1e5).unwrap();
    let n = 40;
    let mut cfg = LubricationConfig::new(uniform(n, 0.0, 1.0), f, Well::SymmetryPlane);
    cfg.front = front;
    let mut s = LubricationSolver::new(cfg).unwrap();
    let dt = 0.05;
    let mut lag_void = Vec::new();
    for k in 1..=30 {
        // stations 0..=k+1 open with 1 mm, the rest closed
        let w: Vec<f64> = (0..=n).map(|j| if j <= k { 1e-3 } else { 0.0 }).collect();
        s.step(dt, rate, &Geometry::stations(&w)).unwrap();
        let b = s.balance();
        // conservative by construction: only round-off remains (1e-12 relative, ~30 steps)
        assert!(b.residual().abs() <= 1e-12 * b.stored.max(1e-30), "{b:?}");
        // volume accounts: Σ V(open) = fluid volume + lag void. Wet cells fill their volume only
        // to the linearisation of ρ(p) about the old pressure, O((c_f Δp)²); the suction steps
        // reach Δp ~ 1e6 Pa: (4.5e-10·1e6)² ≈ 2e-7 relative, hence 1e-6.
        let v_open: f64 = s.cell_volumes().iter().sum();
        assert!(
            (v_open - b.fracture_volume - s.lag_void()).abs() <= 1e-6 * v_open,
            "{v_open} {} {}",
            b.fracture_volume,
            s.lag_void()
        );
        lag_void.push(s.lag_void());
    }
    (s, lag_void)
}

#[test]
fn tip_lag_holds_the_tip_cell_at_the_floor_and_conserves_fluid() {
    // Opening 1 mm × 25 mm per 0.05 s = 5e-4 m²/s of new volume per wing ≫ Q/2 = 5e-6 m²/s:
    // zero lag needs deep suction at the tip; the tip lag floor (p_ref − 1 kPa) must hold
    // there, only the tip cell may be partly filled, and the void must be > 0.
    let pc = 1e5 - 1e3;
    let (zl, _) = run_opening_slot(FrontModel::ZeroLag, 1e-5);
    assert!(zl.cell_pressures().iter().any(|p| *p < pc)); // the floor is reached
    let (s, void) = run_opening_slot(
        FrontModel::TipLag {
            cavitation_pressure: pc,
        },
        1e-5,
    );
    let st = s.cell_states();
    let last_open = st.iter().rposition(|c| *c != CellState::Dry).unwrap();
    for (i, c) in st.iter().enumerate() {
        if *c == CellState::Lag {
            assert_eq!(i, last_open, "only the tip cell may lag");
        }
        if i == last_open {
            // the floor binds only at the tip cell (interior wet cells follow zero lag)
            assert!(s.cell_pressures()[i] >= pc - 1e-9 * pc, "cell {i}");
        }
    }
    assert!(void.iter().any(|v| *v > 0.0));
}

#[test]
fn tip_lag_equals_zero_lag_when_the_floor_is_never_reached() {
    // Slow opening with a floor far below any pressure reached: bit-for-bit the zero-lag run.
    let (zl, _) = run_opening_slot(FrontModel::ZeroLag, 1e-2);
    let pmin = zl
        .cell_pressures()
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let (tl, void) = run_opening_slot(
        FrontModel::TipLag {
            cavitation_pressure: pmin - 1e9,
        },
        1e-2,
    );
    assert_eq!(zl.cell_pressures(), tl.cell_pressures());
    assert_eq!(zl.cell_fluid(), tl.cell_fluid());
    assert!(void.iter().all(|v| *v == 0.0));
    assert!(!tl.cell_states().contains(&CellState::Lag));
}

#[test]
fn nodal_apertures_give_the_exact_resistance_of_the_linear_profile_between_nodes() {
    // Apertures::Nodal (the dual cells of a solid's face stations): the opening is linear
    // between neighbouring nodes, placed off-centre in their cells (30 % of the cell), and
    // constant from a path end to its end node. Steady flow between two prescribed pressures
    // must then carry exactly q = Δp / ∫12μ/w³ of that profile (Simpson, 400 intervals per
    // piece, converged to 1e-12 for these smooth pieces), at every face, to 1e-10.
    let mu = 0.5;
    let f = Fluid::new(mu, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
    let len = 0.3;
    let w0 = 2e-4;
    let wfun = |x: f64| w0 * (1.0 + 0.5 * (std::f64::consts::PI * x / len).sin());
    let n = 48;
    let st = uniform(n, 0.0, len);
    let nodes: Vec<f64> = (0..n).map(|i| st[i] + 0.3 * (st[i + 1] - st[i])).collect();
    let w: Vec<f64> = nodes.iter().map(|&x| wfun(x)).collect();
    let mut cfg = LubricationConfig::new(st.clone(), f, Well::None);
    let (p_in, p_out) = (2.0e5, 0.5e5);
    cfg.start = Boundary::Pressure(p_in);
    cfg.end = Boundary::Pressure(p_out);
    let mut s = LubricationSolver::new(cfg).unwrap();
    s.fill(&Geometry::nodal(&w, &nodes), p_out).unwrap();
    for _ in 0..3 {
        s.step(1e9, 0.0, &Geometry::nodal(&w, &nodes)).unwrap();
    }
    let lin = |a: f64, b: f64, x0: f64, x1: f64| {
        simpson(
            |x| 12.0 * mu / (a + (b - a) * (x - x0) / (x1 - x0)).powi(3),
            x0,
            x1,
            400,
        )
    };
    let mut r = 12.0 * mu * (nodes[0] - st[0]) / w[0].powi(3)
        + 12.0 * mu * (st[n] - nodes[n - 1]) / w[n - 1].powi(3);
    for k in 0..n - 1 {
        r += lin(w[k], w[k + 1], nodes[k], nodes[k + 1]);
    }
    let q_ref = (p_in - p_out) / r;
    for qj in s.station_fluxes() {
        assert!((qj - q_ref).abs() < 1e-10 * q_ref, "{qj} vs {q_ref}");
    }
    // the volume is lumped: w at the node × cell length
    let v: f64 = s.cell_volumes().iter().sum();
    let v_ref: f64 = (0..n).map(|i| w[i] * (st[i + 1] - st[i])).sum();
    assert!((v - v_ref).abs() < 1e-14 * v_ref);
    // a node outside its cell, or on a pressure end, is a typed error
    let mut bad = nodes.clone();
    bad[3] = st[5];
    assert!(matches!(
        s.step(1.0, 0.0, &Geometry::nodal(&w, &bad)),
        Err(LubricationError::BadGeometry { index: 3, .. })
    ));
    bad.clone_from(&nodes);
    bad[0] = 0.0;
    assert!(matches!(
        s.step(1.0, 0.0, &Geometry::nodal(&w, &bad)),
        Err(LubricationError::BadGeometry { index: 0, .. })
    ));
}
