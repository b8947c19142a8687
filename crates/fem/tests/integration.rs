//! Validations of hydrofrac-fem against independent references (analytic solutions,
//! conservation laws, eigenvalues of the assembled operator).
#![allow(clippy::needless_range_loop)]
mod common;

use common::{grid, grid_node};
use hydrofrac_fem::*;
use hydrofrac_topo::generate::StructuredRectangle;
use hydrofrac_topo::{FacetKind, Mesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rock() -> ElasticMaterial {
    ElasticMaterial::plane_strain(10e9, 0.25, 2500.0).unwrap()
}
fn spare_law() -> BilinearLaw {
    BilinearLaw::new(1e6, 1e6, 10.0, 0.05).unwrap()
}

/// Horizontal facets whose both nodes lie on grid row j.
fn row_facets(mesh: &Mesh, nx: usize, j: usize) -> Vec<u32> {
    let on_row = |n: u32| (n as usize) / (nx + 1) == j && (n as usize) < mesh.num_nodes();
    (0..mesh.num_facets() as u32)
        .filter(|&f| {
            let [a, b] = mesh.facet_nodes(f);
            on_row(a) && on_row(b)
        })
        .collect()
}

// --------------------------------------------------------------------------- P wave

/// Plane-strain P wave in a strip with rollers on the lateral sides (u_y = 0 on top and bottom),
/// driven by a velocity step at x = 0: the front (mid-height of the velocity step) travels at
/// c_p = √(E(1−ν)/(ρ(1+ν)(1−2ν))). Timing the front between two probes removes the start-up
/// offset; the remaining error is the front's dispersion, O(h/L) ≈ 0.3 % here (1 % bound).
#[test]
fn p_wave_arrival_time_matches_cp() {
    let (nx, ny, lx, ly) = (400, 2, 1.0, 0.005);
    let mut m = Model::new(grid(lx, ly, nx, ny, 0.0, 1.0, 0), rock(), spare_law()).unwrap();
    for i in 0..=nx {
        m.set_constraint(grid_node(nx, i, 0), Dof::Y, Constraint::Fixed)
            .unwrap();
        m.set_constraint(grid_node(nx, i, ny), Dof::Y, Constraint::Fixed)
            .unwrap();
    }
    let v0 = 0.01;
    for j in 0..=ny {
        m.set_constraint(grid_node(nx, 0, j), Dof::X, Constraint::Velocity(v0))
            .unwrap();
    }
    let cp = {
        let (e, nu, rho): (f64, f64, f64) = (10e9, 0.25, 2500.0);
        (e * (1.0 - nu) / (rho * (1.0 + nu) * (1.0 - 2.0 * nu))).sqrt()
    };
    let probes = [
        grid_node(nx, 100, 1) as usize,
        grid_node(nx, 300, 1) as usize,
    ];
    let mut cross = [None, None];
    let mut prev = [0.0, 0.0];
    let mut t_prev = 0.0;
    while m.time() < 0.9 * lx / cp {
        m.step().unwrap();
        for k in 0..2 {
            let v = m.velocity()[2 * probes[k]];
            if cross[k].is_none() && v >= 0.5 * v0 {
                let s = (0.5 * v0 - prev[k]) / (v - prev[k]);
                cross[k] = Some(t_prev + s * (m.time() - t_prev));
            }
            prev[k] = v;
        }
        t_prev = m.time();
    }
    let c = 0.5 / (cross[1].unwrap() - cross[0].unwrap());
    let err = (c / cp - 1.0).abs();
    eprintln!("P wave: measured {c:.2} m/s, c_p {cp:.2} m/s, error {err:.2e}");
    assert!(err < 0.01);
}

// --------------------------------------------------------------------------- energy

fn free_plate(distortion: f64, nx: usize, ny: usize) -> (Model<BilinearLaw>, Vec<[f64; 2]>) {
    let m = Model::new(
        grid(1.0, 0.7, nx, ny, distortion, 1.0, 3),
        rock(),
        spare_law(),
    )
    .unwrap();
    let c = m.mesh().coordinates().to_vec();
    (m, c)
}

/// Undamped, unloaded, 0.9 × the automatic step, smooth initial displacement: K + U is conserved
/// within 0.1 % over 10⁴ steps. Velocity-Verlet's energy K(v_n) + U(u_n) fluctuates by ≈ (ω dt)²/4
/// for a mode ω; the half-wave field on 80 × 56 cells has k h ≈ 0.04 (measured 3e-3 on 32 × 22, ∝ h²: ≈ 5e-4 here).
/// The mesh is undistorted: on a randomly distorted mesh the nodal samples of a smooth function
/// carry O(distortion·kh) rough-mode content whose (ω dt)²/4 ≈ 0.6 error reaches ~1 % — that case
/// is covered by the staggered-energy test below.
#[test]
fn energy_conserved_smooth_field_1e4_steps() {
    let (mut m, c) = free_plate(0.0, 80, 56);
    // rollers on all four sides: the field below meets every boundary condition (u·n = 0, zero
    // tangential traction), so its modal content decays fast; a field that violates a free
    // boundary's traction condition has a 1/k² modal tail whose energy error grows with k_max
    let (lx, ly) = (1.0, 0.7);
    for (i, p) in c.iter().enumerate() {
        if p[0].abs() < 1e-12 || (p[0] - lx).abs() < 1e-12 {
            m.set_constraint(i as u32, Dof::X, Constraint::Fixed)
                .unwrap();
        }
        if p[1].abs() < 1e-12 || (p[1] - ly).abs() < 1e-12 {
            m.set_constraint(i as u32, Dof::Y, Constraint::Fixed)
                .unwrap();
        }
    }
    let pi = std::f64::consts::PI;
    let mut u = vec![0.0; 2 * c.len()];
    for (i, p) in c.iter().enumerate() {
        u[2 * i] = 1e-5 * (pi * p[0] / lx).sin() * (pi * p[1] / ly).cos();
        u[2 * i + 1] = 0.5e-5 * (pi * p[0] / lx).cos() * (pi * p[1] / ly).sin();
    }
    m.set_state(&u, &vec![0.0; u.len()]).unwrap();
    let e0 = m.energies().initial;
    let dt = 0.9 * m.stable_time_step().automatic;
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        m.step_with(dt).unwrap();
        let e = m.energies();
        worst = worst.max(((e.kinetic + e.strain) - e0).abs() / e0);
    }
    eprintln!("smooth field: max |ΔE|/E0 over 1e4 steps = {worst:.2e}");
    assert!(worst < 1e-3);
}

/// Rough (nodal random) initial displacement: the energy central differences conserve exactly,
/// ½ v_{n+½}ᵀMv_{n+½} + ½ u_nᵀK u_{n+1}, shows no drift over 10⁴ steps (round-off only: bound
/// 1e-9 relative, ~10⁴ steps × 1e-16 × the operator's condition).
#[test]
fn staggered_energy_no_drift_rough_field_1e4_steps() {
    let (mut m, c) = free_plate(0.1, 32, 22);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let u: Vec<f64> = (0..2 * c.len())
        .map(|_| 1e-6 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    m.set_state(&u, &vec![0.0; u.len()]).unwrap();
    let dt = 0.9 * m.stable_time_step().automatic;
    m.step_with(dt).unwrap();
    let h0 = m.energies().staggered;
    let mut worst: f64 = 0.0;
    for _ in 1..10_000 {
        m.step_with(dt).unwrap();
        worst = worst.max((m.energies().staggered - h0).abs() / h0);
    }
    eprintln!("rough field: max staggered-energy drift = {worst:.2e}");
    assert!(worst < 1e-9);
}

// --------------------------------------------------------------------------- time step

/// λ_max(M⁻¹K) of the assembled (sprs) stiffness by a dense symmetric eigen-solve (exact to
/// round-off on these small meshes), free dofs only.
fn true_dt<L: CohesiveLaw>(m: &Model<L>) -> f64 {
    let k = m.assemble_stiffness(true);
    let free: Vec<usize> = (0..2 * m.num_nodes())
        .filter(|&i| m.constraints()[i] == Constraint::Free)
        .collect();
    let mut pos = vec![usize::MAX; 2 * m.num_nodes()];
    for (a, &i) in free.iter().enumerate() {
        pos[i] = a;
    }
    let n = free.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
    for (v, (i, j)) in k.iter() {
        if pos[i] != usize::MAX && pos[j] != usize::MAX {
            a[(pos[i], pos[j])] += v / (m.mass()[i / 2] * m.mass()[j / 2]).sqrt();
        }
    }
    let lmax = a.symmetric_eigenvalues().max();
    2.0 / lmax.sqrt()
}

fn dt_case(name: &str, mesh: Mesh, nx: usize, with_cohesive: bool) {
    // σc = 1 MPa, φ = 10 J/m², η = 0.05 → k = σc²/(2φη) = 1e12 Pa/m ≈ 10 E/h: stiff interface
    let law = BilinearLaw::new(1e6, 1e6, 10.0, 0.05).unwrap();
    let mut m = Model::new(mesh, rock(), law).unwrap();
    if with_cohesive {
        let row = row_facets(m.mesh(), nx, 5);
        assert!(!row.is_empty());
        m.insert_cohesives(&row).unwrap();
    }
    let info = m.stable_time_step();
    let exact = true_dt(&m);
    eprintln!(
        "{name:>28} cohesive={with_cohesive}: limit/true = {:.4}, auto/true = {:.4}, ritz residual/θ = {:.1e}, matvecs {}",
        info.limit / exact,
        info.automatic / exact,
        info.estimate.residual / info.estimate.ritz,
        info.estimate.matvecs
    );
    // safe: the accepted limit never exceeds the true limit
    assert!(info.limit <= exact * (1.0 + 1e-12), "{name}: unsafe");
    // tight: the automatic step (safety 0.9) is within 20 % of the true limit
    assert!(info.automatic >= 0.8 * exact, "{name}: too conservative");
}

/// The automatic step is safe and tight on uniform, graded and 20 %-distorted meshes, with and
/// without (stiff, intrinsic) cohesive elements, against the exact λ_max of the assembled K.
#[test]
fn time_step_estimate_is_safe_and_tight() {
    for coh in [false, true] {
        dt_case(
            "uniform 12x10",
            grid(1.0, 1.0, 12, 10, 0.0, 1.0, 0),
            12,
            coh,
        );
        dt_case(
            "graded 12x10 (ratio 1.2)",
            grid(1.0, 1.0, 12, 10, 0.0, 1.2, 0),
            12,
            coh,
        );
        dt_case(
            "20%-distorted 12x10",
            grid(1.0, 1.0, 12, 10, 0.2, 1.0, 5),
            12,
            coh,
        );
    }
}

/// A run 10 % above the true limit diverges; one at the automatic step does not; asking for a
/// step above the limit is a typed error.
#[test]
fn above_true_limit_diverges_automatic_does_not() {
    let make = || {
        let mut m = Model::new(grid(1.0, 1.0, 12, 10, 0.0, 1.0, 0), rock(), spare_law()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let n = 2 * m.num_nodes();
        let u: Vec<f64> = (0..n)
            .map(|_| 1e-6 * (2.0 * rng.random::<f64>() - 1.0))
            .collect();
        m.set_state(&u, &vec![0.0; n]).unwrap();
        m
    };
    let mut m = make();
    let exact = true_dt(&m);
    let lim = m.stable_time_step().limit;
    assert!(matches!(
        m.step_with(1.01 * lim),
        Err(FemError::TimeStepTooLarge { .. })
    ));
    m.set_time_step_check(false);
    let e0 = m.energies().initial;
    let mut diverged = false;
    for _ in 0..400 {
        match m.step_with(1.1 * exact) {
            Err(FemError::NonFiniteState { .. }) => {
                diverged = true;
                break;
            }
            Err(e) => panic!("{e}"),
            Ok(()) => {
                let e = m.energies();
                if e.kinetic + e.strain > 1e6 * e0 {
                    diverged = true;
                    break;
                }
            }
        }
    }
    assert!(diverged, "1.1 × the true limit should diverge");
    let mut m = make();
    m.run(4000).unwrap();
    let e = m.energies();
    assert!(
        e.kinetic + e.strain < 1.01 * e0,
        "automatic step grew the energy"
    );
}

// --------------------------------------------------------------------------- insertion bookkeeping

/// Node duplication copies nodal state and re-lumps masses: total mass, momentum and kinetic
/// energy are unchanged (to round-off, 1e-13 relative).
#[test]
fn insertion_conserves_mass_momentum_and_kinetic_energy() {
    let nx = 10;
    let mut m = Model::new(grid(1.0, 1.0, nx, 10, 0.1, 1.0, 9), rock(), spare_law()).unwrap();
    let n = 2 * m.num_nodes();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let v: Vec<f64> = (0..n).map(|_| rng.random::<f64>() - 0.3).collect();
    m.set_state(&vec![0.0; n], &v).unwrap();
    let sums = |m: &Model<BilinearLaw>| {
        let (mut mt, mut px, mut py, mut k) = (0.0, 0.0, 0.0, 0.0);
        for (i, &mi) in m.mass().iter().enumerate() {
            let (vx, vy) = (m.velocity()[2 * i], m.velocity()[2 * i + 1]);
            mt += mi;
            px += mi * vx;
            py += mi * vy;
            k += 0.5 * mi * (vx * vx + vy * vy);
        }
        [mt, px, py, k]
    };
    let before = sums(&m);
    let row = row_facets(m.mesh(), nx, 4);
    m.insert_cohesives(&row).unwrap();
    assert!(m.num_nodes() > n / 2, "nodes were duplicated");
    let after = sums(&m);
    for k in 0..4 {
        assert!(
            (after[k] - before[k]).abs() <= 1e-13 * before[k].abs(),
            "{k}: {before:?} {after:?}"
        );
    }
    assert!((m.energies().kinetic - before[3]).abs() <= 1e-13 * before[3]);
}

// --------------------------------------------------------------------------- Sneddon

/// Sneddon's pressurised crack: w(x) = (4 p a / E′) √(1 − x²/a²), for a pre-cut crack in a
/// clamped plate 40a wide. Tolerances: 2 % at the centre (≥ 40 elements on the half-crack: T3
/// discretisation ≈ 0.5–1 % plus the finite plate ≈ (a/R)² ≈ 0.25 %); the damped explicit state
/// equals the faer static solution within 0.1 % (relaxed to a force residual of 1e-7).
#[test]
fn sneddon_pressurised_crack_explicit_and_static() {
    let per_half = if cfg!(feature = "slow-tests") {
        80.0
    } else {
        40.0
    };
    let a = 1.0;
    let mesh = StructuredRectangle {
        width: 40.0 * a,
        height: 40.0 * a,
        h_fine: a / per_half,
        fine_half_length: 1.25 * a,
        fine_half_height: 0.25 * a,
        grading: 1.15,
    }
    .build()
    .unwrap();
    let mat = rock();
    let mut m = Model::new(mesh, mat, spare_law()).unwrap();
    let crack: Vec<u32> = m
        .mesh()
        .facet_set("crack_line")
        .unwrap()
        .iter()
        .copied()
        .filter(|&f| {
            let [p, q] = m.mesh().facet_nodes(f);
            let c = m.mesh().coordinates();
            (0.5 * (c[p as usize][0] + c[q as usize][0])).abs() < a
        })
        .collect();
    m.cut_facets(&crack).unwrap();
    for set in ["left", "right", "top", "bottom"] {
        m.constrain_node_set(set, Dof::X, Constraint::Fixed)
            .unwrap();
        m.constrain_node_set(set, Dof::Y, Constraint::Fixed)
            .unwrap();
    }
    let p = 1e6;
    let loads: Vec<(u32, f64)> = crack.iter().map(|&f| (f, p)).collect();
    m.set_facet_pressures(&loads).unwrap();
    let t0 = std::time::Instant::now();
    let us = m.static_solve().unwrap();
    let t_static = t0.elapsed().as_secs_f64();
    // opening at the centre: the two nodes at (0, 0)
    let c = m.mesh().coordinates().to_vec();
    let centre: Vec<usize> = (0..c.len())
        .filter(|&i| c[i][0].abs() < 1e-9 && c[i][1].abs() < 1e-9)
        .collect();
    assert_eq!(centre.len(), 2);
    let open = |u: &[f64]| (u[2 * centre[0] + 1] - u[2 * centre[1] + 1]).abs();
    let e_prime = 10e9 / (1.0 - 0.25 * 0.25);
    let w0 = 4.0 * p * a / e_prime;
    let err_static = (open(&us) / w0 - 1.0).abs();
    eprintln!(
        "Sneddon static: w0 FEM {:.6e} vs analytic {w0:.6e}",
        open(&us)
    );
    // explicit: mass scaling to a uniform element step, then kinetic damping to rest
    let target = {
        let info = m.stable_time_step();
        20.0 * info.limit
    };
    let ms = m.apply_mass_scaling(target).unwrap();
    let t1 = std::time::Instant::now();
    let rep = m.relax(1e-7, 400_000).unwrap();
    let t_explicit = t1.elapsed().as_secs_f64();
    let ue = m.displacement();
    let err_explicit = (open(ue) / w0 - 1.0).abs();
    let diff = (open(ue) / open(&us) - 1.0).abs();
    let nu: f64 = us.iter().map(|x| x * x).sum::<f64>().sqrt();
    let gdiff = us
        .iter()
        .zip(ue)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
        / nu;
    eprintln!(
        "Sneddon a/h = {per_half}: elements {}, static err {err_static:.3e} ({t_static:.2} s), explicit err {err_explicit:.3e}, explicit vs static centre {diff:.2e}, global {gdiff:.2e}, {} steps ({t_explicit:.1} s), mass scaled elements {} (+{:.1} mass)",
        m.mesh().num_elements(),
        rep.steps,
        ms.scaled_elements,
        ms.added_mass_fraction
    );
    assert!(rep.converged);
    assert!(err_static < 0.02);
    assert!(err_explicit < 0.02);
    assert!(diff < 1e-3 && gdiff < 1e-3);
    // the profile too, in the inner half (|x| ≤ a/2) within 3 % (T3 errors grow toward the tip:
    // −3.4 % at x = 0.8a with a/h = 40)
    for (i, p0) in c.iter().enumerate() {
        if p0[1].abs() >= 1e-9 || p0[0].abs() > 0.5 * a {
            continue;
        }
        if let Some(j) =
            (0..c.len()).find(|&j| j != i && (c[j][0] - p0[0]).abs() < 1e-9 && c[j][1].abs() < 1e-9)
        {
            let w = (us[2 * i + 1] - us[2 * j + 1]).abs();
            let wx = w0 * (1.0 - p0[0] * p0[0] / (a * a)).sqrt();
            assert!((w / wx - 1.0).abs() < 0.03, "x = {}: {w} vs {wx}", p0[0]);
        }
    }
    let _ = FacetKind::Cut;
}

// --------------------------------------------------------------------------- PPR

#[cfg(feature = "ppr")]
mod ppr {
    use super::*;
    use hydrofrac_ppr::{PprLaw, PprParameters};

    /// Mode I: a strip pulled apart at constant velocity breaks along its crack line (all facets
    /// at once: uniform stress). Dissipated work of the fully broken surface = φn × width within
    /// 1 % (trapezoid work of the cohesive tractions, independent of the law's bookkeeping); the
    /// energy residual < 0.5 % of the external work.
    #[test]
    fn mode_i_ppr_dissipates_phi_n_times_length() {
        let (w, h) = (0.05, 0.1);
        let mesh = StructuredRectangle {
            width: w,
            height: h,
            h_fine: 0.005,
            fine_half_length: w,
            fine_half_height: h,
            grading: 1.2,
        }
        .build()
        .unwrap();
        let phi = 50.0;
        let law = PprLaw::new(PprParameters::extrinsic(phi, phi, 5e6, 5e6, 3.0, 3.0)).unwrap();
        let mut m = Model::new(mesh, rock(), law).unwrap();
        let line: Vec<u32> = m.mesh().facet_set("crack_line").unwrap().to_vec();
        let mut mesh_fix = vec![];
        for f in 0..m.mesh().num_facets() as u32 {
            if !line.contains(&f) {
                mesh_fix.push(f);
            }
        }
        m.set_facets_may_fracture(&mesh_fix, false).unwrap();
        let v0 = 0.05;
        m.constrain_node_set("top", Dof::Y, Constraint::Velocity(v0))
            .unwrap();
        m.constrain_node_set("bottom", Dof::Y, Constraint::Velocity(-v0))
            .unwrap();
        // lateral rollers: uniaxial strain, so the stress is uniform along the crack line
        m.constrain_node_set("left", Dof::X, Constraint::Fixed)
            .unwrap();
        m.constrain_node_set("right", Dof::X, Constraint::Fixed)
            .unwrap();
        m.set_velocity_ramp(2e-4).unwrap();
        m.enable_extrinsic(ExtrinsicOptions {
            criterion: InsertionCriterion::Separate,
            check_every: 1,
            strengths: StrengthField::Uniform,
        })
        .unwrap();
        let mut first_step = None;
        for _ in 0..20_000 {
            m.step().unwrap();
            if first_step.is_none() && m.inserted_cohesives() > 0 {
                first_step = Some(m.inserted_cohesives());
            }
            let nc = m.mesh().num_cohesives();
            if nc > 0
                && (0..nc).all(|c| {
                    let s = m.cohesive_states(c).unwrap();
                    m.cohesive_laws()[c].is_failed(&s[0]) && m.cohesive_laws()[c].is_failed(&s[1])
                })
            {
                break;
            }
        }
        let e = m.energies();
        let expect = phi * w;
        let err = (e.cohesive_work - expect).abs() / expect;
        let res = e.residual.abs() / e.external_work;
        eprintln!(
            "mode I: {} cohesives ({} in the first insertion step), W_coh = {:.4} J vs φL = {expect:.4} J (err {err:.2e}), law-dissipated {:.4} J, residual/W_ext = {res:.2e}, steps {}",
            m.mesh().num_cohesives(),
            first_step.unwrap_or(0),
            e.cohesive_work,
            e.cohesive_dissipated,
            m.steps()
        );
        assert_eq!(m.mesh().num_cohesives(), line.len());
        assert_eq!(
            first_step,
            Some(line.len()),
            "the whole row inserts at once (cascade)"
        );
        assert!(err < 0.01);
        assert!(res < 5e-3);
    }

    /// Stiff and extreme: E = 200 GPa, h = 1e-4 m, intrinsic PPR (σmax = 100 MPa, φn = 100 N/m,
    /// λ = 1e-3) on a row of facets, pulled to failure at the automatic step: no blow-up (energy
    /// residual < 1 % of the external work, every energy finite).
    #[test]
    fn stiff_intrinsic_ppr_is_stable_at_automatic_step() {
        let nx = 10;
        let mat = ElasticMaterial::plane_strain(200e9, 0.3, 7800.0).unwrap();
        let law = PprLaw::new(PprParameters::intrinsic(
            100.0, 100.0, 100e6, 100e6, 3.0, 3.0, 1e-3, 1e-3,
        ))
        .unwrap();
        let mut m = Model::new(grid(1e-3, 1e-3, nx, 10, 0.0, 1.0, 0), mat, law).unwrap();
        let row = row_facets(m.mesh(), nx, 5);
        m.insert_cohesives(&row).unwrap();
        for i in 0..=nx {
            m.set_constraint(grid_node(nx, i, 0), Dof::Y, Constraint::Fixed)
                .unwrap();
            m.set_constraint(grid_node(nx, i, 10), Dof::Y, Constraint::Velocity(2.0))
                .unwrap();
        }
        m.set_velocity_ramp(1e-7).unwrap();
        let info = m.stable_time_step();
        for _ in 0..3000 {
            m.step().unwrap();
        }
        let e = m.energies();
        let res = e.residual.abs() / e.external_work;
        eprintln!(
            "stiff intrinsic: dt = {:.3e} s, t = {:.3e} s, W_ext {:.3e}, W_coh {:.3e}, residual/W_ext {res:.2e}",
            info.automatic,
            m.time(),
            e.external_work,
            e.cohesive_work
        );
        assert!(e.kinetic.is_finite() && e.strain.is_finite() && e.cohesive_work.is_finite());
        assert!(res < 1e-2);
    }
}

// --------------------------------------------------------------------------- determinism

/// The same run in a 1-thread and a 2-thread rayon pool is bit-identical (element forces are
/// computed independently, nodal sums gathered in a fixed element order, reductions serial),
/// including extrinsic insertion with a Weibull strength field.
#[test]
fn serial_equals_parallel_bit_for_bit() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let nx = 60;
            let mut m =
                Model::new(grid(0.6, 0.4, nx, 40, 0.15, 1.0, 21), rock(), spare_law()).unwrap();
            assert!(m.mesh().num_elements() > 4000);
            // the finest split (one chunk, cohesive element or candidate per task): the default
            // would run this small model's loops as single tasks
            m.set_min_items_per_task(1);
            for i in 0..=nx {
                m.set_constraint(grid_node(nx, i, 0), Dof::Y, Constraint::Fixed)
                    .unwrap();
                m.set_constraint(grid_node(nx, i, 40), Dof::Y, Constraint::Velocity(0.5))
                    .unwrap();
            }
            m.enable_extrinsic(ExtrinsicOptions {
                criterion: InsertionCriterion::Effective { beta: 1.0 },
                check_every: 1,
                strengths: StrengthField::Weibull {
                    modulus: 6.0,
                    seed: 3,
                },
            })
            .unwrap();
            for _ in 0..300 {
                m.step().unwrap();
            }
            (
                m.displacement().to_vec(),
                m.energies(),
                m.inserted_cohesives(),
            )
        })
    };
    let (u1, e1, c1) = run(1);
    let (u2, e2, c2) = run(2);
    eprintln!("serial==parallel: {} cohesives inserted", c1);
    assert!(c1 > 0, "the test should exercise insertion");
    assert_eq!(c1, c2);
    assert_eq!(u1.len(), u2.len());
    assert!(u1.iter().zip(&u2).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(e1, e2);
}

// --------------------------------------------------------------------------- far field, mass scaling

/// A right-travelling Gaussian P pulse u_x = A exp(−((x−x₀)/w)²), v_x = −c_p ∂u_x/∂x in a strip
/// with lateral rollers (a 1-D plane-strain P wave, normal incidence) hits the edge x = L, which
/// is either fixed or absorbing (Lysmer dashpot ρ c_p per unit area). Returns the fraction of
/// the initial energy K + U left in the strip after the pulse has had time to come back to the
/// middle, and the energy booked as absorbed.
fn pulse_reflection(nx: usize, absorbing: bool) -> (f64, f64) {
    let (ny, lx) = (2, 1.0);
    let ly = 2.0 * lx / nx as f64;
    let mut m = Model::new(grid(lx, ly, nx, ny, 0.0, 1.0, 0), rock(), spare_law()).unwrap();
    for i in 0..=nx {
        for j in [0, ny] {
            m.set_constraint(grid_node(nx, i, j), Dof::Y, Constraint::Fixed)
                .unwrap();
        }
    }
    let right: Vec<u32> = m
        .mesh()
        .boundary_facets()
        .into_iter()
        .filter(|&f| {
            let [a, b] = m.mesh().facet_nodes(f);
            let c = m.mesh().coordinates();
            c[a as usize][0] == lx && c[b as usize][0] == lx
        })
        .collect();
    assert_eq!(right.len(), ny);
    if absorbing {
        m.set_absorbing_boundary(&right).unwrap();
    } else {
        for j in 0..=ny {
            m.set_constraint(grid_node(nx, nx, j), Dof::X, Constraint::Fixed)
                .unwrap();
        }
    }
    let cp = rock().p_wave_speed();
    let (a, x0, w) = (1e-6, 0.4 * lx, 0.05 * lx);
    let n = m.num_nodes();
    let (mut u, mut v) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    for (i, p) in m.mesh().coordinates().iter().enumerate() {
        let s = (p[0] - x0) / w;
        let g = a * (-s * s).exp();
        u[2 * i] = g;
        v[2 * i] = -cp * g * (-2.0 * s / w);
    }
    m.set_state(&u, &v).unwrap();
    let e0 = m.energies().kinetic + m.energies().strain;
    // the front reaches x = L at (L − x₀ − 3w)/c_p; wait until a reflection is back at x ≈ L/2
    while m.time() < (2.0 * lx - x0 - 0.5 * lx) / cp {
        m.step().unwrap();
    }
    let e = m.energies();
    ((e.kinetic + e.strain) / e0, e.damping / e0)
}

/// Lysmer's dashpot is exact for a normally incident P wave in the continuum; on the lumped
/// mesh the reflection coefficient grows with (k h)² (the discrete impedance of the last node
/// differs from ρ c_p at finite k h), so the reflected energy must be small and shrink under
/// refinement. Bounds: < 1 % of the energy at w/h = 10 (measured ≈ 2e-4; 1 % is the "few
/// percent" of the requirement with a margin for the (k h)² term, and still fails by ~100× for a
/// fixed edge, which keeps ≈ 100 %); halving h must cut the reflection at least 2× (the (k h)²
/// law predicts 4×). The energy that left the strip must be booked as absorbing-boundary
/// damping (balance within 1 %: Verlet's O((ω Δt)²) energy error plus the dashpot's explicit lag).
#[test]
fn absorbing_boundary_reflects_a_few_percent_fixed_edge_reflects_all() {
    let (r_fixed, d_fixed) = pulse_reflection(200, false);
    let (r_coarse, d_coarse) = pulse_reflection(200, true);
    let (r_fine, d_fine) = pulse_reflection(400, true);
    eprintln!(
        "P pulse at an edge: fixed edge keeps {r_fixed:.4} of the energy; absorbing edge keeps \
         {r_coarse:.2e} (w/h = 10) and {r_fine:.2e} (w/h = 20); absorbed {d_coarse:.4} / {d_fine:.4}"
    );
    assert!(
        r_fixed > 0.98 && d_fixed == 0.0,
        "fixed edge must reflect the pulse"
    );
    assert!(r_coarse < 0.01, "absorbing edge reflects {r_coarse}");
    assert!(
        r_fine < 0.5 * r_coarse,
        "no (k h)² convergence: {r_fine} vs {r_coarse}"
    );
    assert!((r_coarse + d_coarse - 1.0).abs() < 0.01);
    assert!((r_fine + d_fine - 1.0).abs() < 0.01);
}

/// Mass scaling by ρ_e ← ρ_e (target/Δt_e)²: on a uniform mesh every element gets the same
/// factor f, so M⁻¹K scales by 1/f and the global stable step must scale by exactly √f (to the
/// Lanczos tolerance, 1e-3); the reported added mass must equal the change of the lumped nodal
/// masses (round-off, 1e-12); on a graded mesh only the small elements are scaled, and the new
/// global limit must still be ≥ the target (the element-by-element bound λ_max ≤ maxₑ λₑ).
/// A slow pull of the scaled bar then reports its kinetic/strain energy ratio, which must stay
/// below 5 % (the usual quasi-static guideline) when the pull ramps up over ≫ the first period.
#[test]
fn mass_scaling_reports_added_mass_and_scales_the_step_by_sqrt_factor() {
    let total = |m: &Model<BilinearLaw>| m.mass().iter().sum::<f64>();
    // uniform mesh: one factor for all
    let mut m = Model::new(grid(1.0, 0.5, 20, 10, 0.0, 1.0, 0), rock(), spare_law()).unwrap();
    let (dt0, m0) = (m.stable_time_step().limit, total(&m));
    let target = 1.5 * dt0;
    let s = m.apply_mass_scaling(target).unwrap();
    let (dt1, m1) = (m.stable_time_step().limit, total(&m));
    let f = 1.0 + s.added_mass_fraction;
    eprintln!(
        "mass scaling, uniform: {} of {} elements scaled, added mass {:.4}, dt {:.4e} -> {:.4e} \
         (ratio {:.5}, sqrt(factor) {:.5}, target {:.4e})",
        s.scaled_elements,
        m.mesh().num_elements(),
        s.added_mass_fraction,
        dt0,
        dt1,
        dt1 / dt0,
        f.sqrt(),
        target
    );
    assert_eq!(s.scaled_elements, m.mesh().num_elements());
    assert!((m1 / m0 - f).abs() < 1e-12);
    assert!((dt1 / dt0 / f.sqrt() - 1.0).abs() < 1e-3);
    assert!(dt1 >= target * (1.0 - 1e-3));
    // graded mesh: partial scaling
    let mut g = Model::new(grid(1.0, 0.5, 24, 10, 0.1, 1.15, 5), rock(), spare_law()).unwrap();
    let (dt0, m0) = (g.stable_time_step().limit, total(&g));
    let target = 2.0 * dt0;
    let s = g.apply_mass_scaling(target).unwrap();
    let (dt1, m1) = (g.stable_time_step().limit, total(&g));
    eprintln!(
        "mass scaling, graded: {} of {} elements scaled, added mass {:.4}, dt {:.4e} -> {:.4e} \
         (target {:.4e})",
        s.scaled_elements,
        g.mesh().num_elements(),
        s.added_mass_fraction,
        dt0,
        dt1,
        target
    );
    assert!(s.scaled_elements > 0 && s.scaled_elements < g.mesh().num_elements());
    assert!((m1 / m0 - 1.0 - s.added_mass_fraction).abs() < 1e-12);
    assert!(dt1 >= target * (1.0 - 1e-3));
    // quasi-static pull of the scaled bar: x = 0 fixed (roller), x = 1 pulled at V after a ramp
    // of 20 first-mode periods (T₁ = 4L/c_p for a bar fixed at one end, scaled by √(1+added))
    let nx = 24;
    for j in 0..=10 {
        g.set_constraint(grid_node(nx, 0, j), Dof::X, Constraint::Fixed)
            .unwrap();
        g.set_constraint(grid_node(nx, nx, j), Dof::X, Constraint::Velocity(1e-3))
            .unwrap();
    }
    g.set_constraint(grid_node(nx, 0, 0), Dof::Y, Constraint::Fixed)
        .unwrap();
    let t1 = 4.0 * 1.0 / rock().p_wave_speed() * (1.0 + s.added_mass_fraction).sqrt();
    g.set_velocity_ramp(20.0 * t1).unwrap();
    while g.time() < 30.0 * t1 {
        g.step().unwrap();
    }
    let e = g.energies();
    let ratio = e.kinetic / e.strain;
    eprintln!("mass-scaled quasi-static pull: kinetic/strain = {ratio:.2e}");
    assert!(e.strain > 0.0 && ratio < 0.05);
}
