//! Staggering the implicit lubrication fluid with an explicit toy solid (built here).
//!
//! Toy solid: one opening wⱼ per station with a local spring (stiffness k_s per unit length,
//! w = w₀ + p/k_s at rest), stepped either quasi-statically (wⱼⁿ⁺¹ = w₀ + p̄ⱼⁿ/k_s) or
//! dynamically by central differences with lumped masses and mass-proportional damping
//! (dynamic relaxation). The fluid is injected at the symmetry plane and leaves at a prescribed
//! outlet pressure, so the coupled problem has a steady state with a closed form:
//! q = Q/2 = −(w³/12μ) dp/dx and dp = k_s dw give w(x)⁴ = w(L)⁴ + 48 μ q (L − x)/k_s.
use hydrofrac_lubrication::*;

const MU: f64 = 0.1;
const KS: f64 = 1.0e6; // ≈ E'/ℓ for a gel crack (E' ≈ 1e5 Pa, ℓ ≈ 0.1 m)
const W0: f64 = 2e-3;
const Q: f64 = 2e-4;
const L: f64 = 0.1;

struct Toy {
    solver: LubricationSolver,
    trib: Vec<f64>,
    n: usize,
}

fn toy(n: usize) -> Toy {
    let st: Vec<f64> = (0..=n).map(|i| L * i as f64 / n as f64).collect();
    let fluid = Fluid::new(MU, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
    let mut cfg = LubricationConfig::new(st, fluid, Well::SymmetryPlane);
    cfg.end = Boundary::Pressure(0.0);
    let mut solver = LubricationSolver::new(cfg).unwrap();
    solver
        .fill(&Geometry::stations(&vec![W0; n + 1]), 0.0)
        .unwrap();
    let h = L / n as f64;
    let mut trib = vec![h; n + 1];
    trib[0] = 0.5 * h;
    trib[n] = 0.5 * h;
    Toy { solver, trib, n }
}

/// Length-weighted mean of the adjacent cell pressures at each station (the station's load).
fn station_load(p: &[f64], n: usize) -> Vec<f64> {
    (0..=n)
        .map(|j| match j {
            0 => p[0],
            j if j == n => p[n - 1],
            j => 0.5 * (p[j - 1] + p[j]),
        })
        .collect()
}

fn steady_reference(x: f64) -> f64 {
    (W0.powi(4) + 48.0 * MU * 0.5 * Q * (L - x) / KS).powf(0.25)
}

fn max_rel_error(w: &[f64], n: usize) -> f64 {
    (0..=n)
        .map(|j| {
            let x = L * j as f64 / n as f64;
            ((w[j] - steady_reference(x)) / steady_reference(x)).abs()
        })
        .fold(0.0, f64::max)
}

/// Dynamic explicit toy solid; returns the final openings or the first failure.
fn run_dynamic(
    n: usize,
    courant: f64,
    with_compliance: bool,
    steps: usize,
) -> Result<Vec<f64>, String> {
    let mut t = toy(n);
    let rho_h = 25.0; // ρ_s · depth (kg/m²): mass per unit length of a station
    let omega = (KS / rho_h).sqrt();
    let dt = courant * 2.0 / omega; // the solid's own explicit step, Courant factor `courant`
    let zeta = 0.5 * omega; // mass-proportional damping rate (dynamic relaxation)
    let a = 1.0 + 0.5 * zeta * dt;
    let mut w_prev = vec![W0; n + 1];
    let mut w = vec![W0; n + 1];
    let mut p = vec![0.0; n];
    for _ in 0..steps {
        // explicit solid step with the current pressure (per unit length: ρh ẅ = p̄ − k_s (w − w₀))
        let pl = station_load(&p, n);
        let w_next: Vec<f64> = (0..=n)
            .map(|j| {
                let acc = (pl[j] - KS * (w[j] - W0)) / rho_h;
                (2.0 * w[j] - (1.0 - 0.5 * zeta * dt) * w_prev[j] + dt * dt * acc) / a
            })
            .collect();
        w_prev = std::mem::replace(&mut w, w_next);
        // the fluid solves for the pressure the solid will carry at its next step
        let pred: Vec<f64> = (0..=n)
            .map(|j| {
                let acc = (pl[j] - KS * (w[j] - W0)) / rho_h;
                (2.0 * w[j] - (1.0 - 0.5 * zeta * dt) * w_prev[j] + dt * dt * acc) / a
            })
            .collect();
        let comp: Vec<f64> = t.trib.iter().map(|_| dt * dt / (rho_h * a)).collect();
        let g = Geometry::stations(&pred);
        let g = if with_compliance {
            g.with_compliance(&comp)
        } else {
            Geometry::stations(&w)
        };
        t.solver.step(dt, Q, &g).map_err(|e| e.to_string())?;
        p.copy_from_slice(t.solver.cell_pressures());
        if w.iter().any(|v| !v.is_finite() || v.abs() > 1.0) || p.iter().any(|v| v.abs() > 1e9) {
            return Err("diverged".into());
        }
        let b = t.solver.balance();
        let scale = b.stored + b.injected + b.boundary_inflow.abs();
        assert!(b.residual().abs() <= 1e-12 * scale, "{:?} {:?}", b, &p[..3]);
    }
    let _ = t.n;
    Ok(w)
}

#[test]
fn staggered_dynamic_solid_is_stable_at_its_own_step_and_reaches_steady_state() {
    // At Courant 0.9 of the solid alone (the step an explicit FEM uses) the staggered loop with the
    // solid's compliance handed to the fluid is stable and converges to the coupled steady state.
    // Tolerance 2 %: the discrete station loads (p̄ = mean of adjacent cells) and the cell
    // resistances are O(h²) accurate; at 40 cells the closed form is met to 0.91 % (measured),
    // the same discrete steady state the quasi-static loop reaches.
    let w = run_dynamic(40, 0.9, true, 2000).expect("stable");
    let e = max_rel_error(&w, 40);
    println!("dynamic staggered steady error {e:.3e}");
    assert!(e < 2e-2, "steady error {e}");
}

#[test]
fn staggered_dynamic_solid_without_compliance_diverges_at_the_same_step() {
    // The same loop with the fluid seeing only the current apertures: the glycerol-filled crack is
    // a spring 1/(c_f w) ≈ 2e12 Pa/m per unit length, ~2e6 × k_s, so the solid's step would have
    // to shrink ~1500×: at Courant 0.9 it must fail (an error or divergence) quickly.
    assert!(run_dynamic(40, 0.9, false, 200).is_err());
}

#[test]
fn staggered_quasi_static_solid_converges_with_compliance_and_diverges_without() {
    // Quasi-static explicit solid w = w₀ + p̄ⁿ/k_s. With compliance c = 1/k_s the fluid solves
    // the coupled pressure directly; without it each pass amplifies errors by ≈ 1/(k_s c_f w) ≫ 1.
    for with in [true, false] {
        let n = 40;
        let mut t = toy(n);
        let mut p = vec![0.0; n];
        let dt = 1e-2;
        let mut result = Ok(());
        for _ in 0..2000 {
            let w: Vec<f64> = station_load(&p, n).iter().map(|pl| W0 + pl / KS).collect();
            let c = vec![1.0 / KS; n + 1];
            let g = Geometry::stations(&w);
            let g = if with { g.with_compliance(&c) } else { g };
            if let Err(e) = t.solver.step(dt, Q, &g) {
                result = Err(e);
                break;
            }
            p.copy_from_slice(t.solver.cell_pressures());
            if p.iter().any(|v| !v.is_finite() || v.abs() > 1e9) {
                result = Err(LubricationError::NonFinite { cell: 0 });
                break;
            }
        }
        if with {
            assert!(result.is_ok());
            let w: Vec<f64> = station_load(&p, n).iter().map(|pl| W0 + pl / KS).collect();
            let e = max_rel_error(&w, n);
            println!("quasi-static staggered steady error {e:.3e}");
            assert!(e < 2e-2, "quasi-static steady error {e}");
        } else {
            assert!(result.is_err());
        }
    }
}

/// Lockstep run of an undamped explicit toy solid on a closed path with pinned tips (stations 0
/// and n keep w = 0 and compliance 0, like a shared FEM tip node), injected at the centre.
/// Returns the largest cell-pressure checkerboard amplitude seen, max |p_i − ½(p_{i−1} + p_{i+1})|
/// over interior cells, divided by the largest station load |p̄| seen (the part the solid feels).
fn checkerboard_ratio(beta: f64, steps: usize) -> f64 {
    checkerboard_ratio_with(beta, StabilisationKind::Jump, steps)
}

/// [`checkerboard_ratio`] with the given stabilisation flux.
fn checkerboard_ratio_with(beta: f64, kind: StabilisationKind, steps: usize) -> f64 {
    let n = 40;
    let st: Vec<f64> = (0..=n)
        .map(|i| -L + 2.0 * L * i as f64 / n as f64)
        .collect();
    let fluid = Fluid::new(MU, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
    let mut cfg = LubricationConfig::new(st.clone(), fluid, Well::Station(n / 2));
    cfg.pressure_stabilisation = beta;
    cfg.stabilisation_kind = kind;
    let mut solver = LubricationSolver::new(cfg).unwrap();
    // a thin lens (w ∝ √(1 − x²/L²)): the tip cells are nearly closed, so w³ there is tiny
    let w0: Vec<f64> = st
        .iter()
        .map(|x| 0.1 * W0 * (1.0 - (x / L).powi(2)).max(0.0).sqrt())
        .collect();
    solver.fill(&Geometry::stations(&w0), 0.0).unwrap();
    let rho_h = 25.0;
    let dt = 0.9 * 2.0 / (KS / rho_h).sqrt();
    let c_free = dt * dt / rho_h; // Δw_j = Δt²/(ρh) · Δp̄_j for this solid
    let mut comp = vec![c_free; n + 1];
    comp[0] = 0.0;
    comp[n] = 0.0;
    let (mut w_prev, mut w) = (w0.clone(), w0.clone());
    let mut p = vec![0.0; n];
    let (mut cb, mut load) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        // free prediction with the current pressure, then the fluid solve with the compliance
        let pbar = station_load(&p, n);
        let mut w_free = vec![0.0; n + 1];
        for j in 1..n {
            w_free[j] = 2.0 * w[j] - w_prev[j] + c_free * (pbar[j] - KS * (w[j] - w0[j]));
        }
        let g = Geometry::stations(&w_free).with_compliance(&comp);
        if solver.step(dt, 2.0 * Q, &g).is_err() {
            return f64::INFINITY; // the coupled loop broke down (e.g. the well closed)
        }
        let p_new = solver.cell_pressures().to_vec();
        let pbar_new = station_load(&p_new, n);
        let mut w_next = vec![0.0; n + 1];
        for j in 1..n {
            w_next[j] = w_free[j] + c_free * (pbar_new[j] - pbar[j]);
        }
        w_prev = std::mem::replace(&mut w, w_next);
        p = p_new;
        for v in &pbar_new[1..n] {
            load = load.max(v.abs());
        }
        for i in 1..n - 1 {
            cb = cb.max((p[i] - 0.5 * (p[i - 1] + p[i + 1])).abs());
        }
        assert!(solver.balance().residual().abs() < 1e-12 * (solver.balance().stored + 1e-12));
    }
    cb / load
}

#[test]
fn cell_checkerboard_grows_without_pressure_jump_stabilisation() {
    // The alternating cell pressure moves no station (each sees the mean of its two cells), so
    // only w³ damps it: with thin tip cells it exceeds the load the solid feels (ratio > 1)
    // within 50 steps and breaks the coupled loop (ClosedWell → ∞) by 200.
    assert!(checkerboard_ratio(0.0, 50) > 1.0);
    assert!(checkerboard_ratio(0.0, 200).is_infinite());
}

#[test]
fn pressure_jump_stabilisation_damps_the_cell_checkerboard() {
    // β = 1 gives the checkerboard the compliance of a uniform pressure: the run stays finite
    // for 800 steps and the second difference of the cell pressures stays below 10 % of the
    // station load (a smooth pressure on 40 cells has a second difference of O(h²p''), a few %
    // of p here because of the near-tip gradient); the bound falls as the run goes on.
    let early = checkerboard_ratio(1.0, 50);
    let late = checkerboard_ratio(1.0, 800);
    assert!(early < 0.1, "{early}");
    assert!(late.is_finite() && late < early, "{late} vs {early}");
}

#[test]
fn fourth_difference_stabilisation_damps_the_cell_checkerboard() {
    // The fourth-difference flux sees the checkerboard as strongly as the jump flux (same β)
    // but vanishes on a linear pressure, so next to the pinned tips (one-sided second
    // differences) it acts less: without stabilisation the ratio exceeds 1 by 50 steps and the
    // loop breaks by 200; with it the run stays finite for 800 steps and the checkerboard
    // decays to below 10 % of the station load (measured 0.18 at 50 steps, 0.058 at 800).
    let early = checkerboard_ratio_with(1.0, StabilisationKind::FourthDifference, 50);
    let late = checkerboard_ratio_with(1.0, StabilisationKind::FourthDifference, 800);
    assert!(early < 1.0, "{early}");
    assert!(
        late.is_finite() && late < 0.1 && late < early,
        "{late} vs {early}"
    );
}

#[test]
fn well_cell_injects_the_whole_rate_into_its_cell_and_conserves_fluid() {
    // Well::Cell(k): the whole rate enters cell k; a symmetric lens stays symmetric (both
    // wings get half) and the balance closes to round-off.
    let n = 21;
    let st: Vec<f64> = (0..=n)
        .map(|i| -L + 2.0 * L * i as f64 / n as f64)
        .collect();
    let fluid = Fluid::new(MU, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
    let cfg = LubricationConfig::new(st.clone(), fluid, Well::Cell(n / 2));
    let mut solver = LubricationSolver::new(cfg).unwrap();
    let w: Vec<f64> = (0..n)
        .map(|i| {
            let x = 0.5 * (st[i] + st[i + 1]);
            W0 * (1.0 - (x / L).powi(2)).max(0.0).sqrt()
        })
        .collect();
    solver.fill(&Geometry::cells(&w), 0.0).unwrap();
    for _ in 0..50 {
        solver.step(1e-3, Q, &Geometry::cells(&w)).unwrap();
    }
    let b = solver.balance();
    assert!(b.residual().abs() < 1e-12 * b.stored, "{:?}", b);
    assert!((b.injected - 50.0 * 1e-3 * Q).abs() < 1e-15 + 1e-12 * b.injected);
    let p = solver.cell_pressures();
    for i in 0..n {
        let j = n - 1 - i;
        assert!(
            (p[i] - p[j]).abs() <= 1e-9 * p[n / 2].abs(),
            "{i}: {} vs {}",
            p[i],
            p[j]
        );
    }
    assert!(LubricationSolver::new(LubricationConfig::new(st, fluid, Well::Cell(n))).is_err());
}
