//! KGD scene builder: typed errors for bad input, thread-count independence, and the shut-in
//! arrest against the analytic arrest reference.
//!
//! Against the universal solution: the default tier checks scene A (4 s, h = 1.6 mm) for w(0),
//! p(0) and the slopes at the bounds (its ℓ is 3–7 % long there); the slow tier
//! (`--features slow-tests`, 6 min) checks the full criterion on the shipped scene A run
//! to 16 s, scene B and the seed's Table 1 (docs/validation/scenes.md has every figure).

use hydrofrac::SceneError;
use hydrofrac::kgd::{KgdError, KgdScene};
use hydrofrac::scene::SceneSpec;

fn scene_a() -> SceneSpec {
    SceneSpec::from_toml_str(include_str!("../scenes/scene_a.toml")).unwrap()
}

#[test]
fn negative_viscosity_names_its_key() {
    let mut s = scene_a();
    s.fluid.viscosity = -1.0;
    match KgdScene::new(&s) {
        Err(KgdError::Scene(SceneError::Parameter { key, .. })) => {
            assert_eq!(key, "fluid.viscosity")
        }
        other => panic!("expected a fluid.viscosity error, got {:?}", other.err()),
    }
}

#[test]
fn zero_rate_without_initial_crack_is_rejected() {
    let mut s = scene_a();
    s.injection.rate = 0.0;
    match KgdScene::new(&s) {
        Err(KgdError::Scene(SceneError::Parameter { key, .. })) => {
            assert_eq!(key, "injection.rate")
        }
        other => panic!("expected an injection.rate error, got {:?}", other.err()),
    }
    let mut s = scene_a();
    s.injection.shut_in_time = 0.0;
    assert!(matches!(
        KgdScene::new(&s),
        Err(KgdError::Unsupported {
            key: "injection.shut_in_time",
            ..
        })
    ));
}

#[test]
fn mesh_that_cannot_hold_the_crack_is_rejected() {
    // ℓ(T) = 99.3 mm for scene A: a 50 mm fracturable zone cannot hold it
    let mut s = scene_a();
    s.mesh.fine_half_length = 0.05;
    match KgdScene::new(&s) {
        Err(KgdError::MeshTooSmall { key, needed, .. }) => {
            assert_eq!(key, "mesh.fine_half_length");
            assert!(needed > 0.099 && needed < 0.13, "needed = {needed}");
        }
        other => panic!("expected MeshTooSmall, got {:?}", other.err()),
    }
    let mut s = scene_a();
    s.mesh.width = 0.5; // < 10 ℓ(T)
    assert!(matches!(
        KgdScene::new(&s),
        Err(KgdError::MeshTooSmall {
            key: "mesh.width",
            ..
        })
    ));
}

fn short_run() -> Vec<(f64, f64, f64)> {
    let mut s = scene_a();
    s.run.end_time = 0.01;
    s.run.outputs = 2;
    let mut scene = KgdScene::new(&s).unwrap();
    scene.run(|_| {}).unwrap();
    scene
        .history
        .iter()
        .map(|h| (h.t, h.inlet_pressure, h.inlet_aperture))
        .collect()
}

#[test]
fn one_and_two_threads_give_identical_histories() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one.install(short_run);
    let b = two.install(short_run);
    assert!(a.len() > 10);
    assert_eq!(a, b, "histories must agree bit for bit");
}

/// Lockstep + rekicked loads remove the period-2 pressure alternation that velocity Verlet's
/// split load kick leaves unconstrained (P_k = −P_{k−1} moves no face): before breakdown, a
/// constant injection into the open slot must raise the inlet pressure at every fluid step
/// (measured: monotone; with the fluid's pressure held directly as the load it alternated by
/// ±10 kPa from the second step on).
#[test]
fn lockstep_pressurisation_is_monotone_before_breakdown() {
    let mut s = scene_a();
    s.run.end_time = 0.004;
    s.run.outputs = 1;
    assert!(s.numerics.lockstep, "scene A runs in lockstep by default");
    let mut scene = KgdScene::new(&s).unwrap();
    scene.run(|_| {}).unwrap();
    let p: Vec<f64> = scene.history.iter().map(|h| h.inlet_pressure).collect();
    assert!(
        p.len() > 15,
        "one sample per step expected, got {}",
        p.len()
    );
    assert_eq!(
        scene.history.last().unwrap().cohesives,
        0,
        "no breakdown yet"
    );
    for k in 3..p.len() {
        assert!(p[k] > p[k - 1], "step {k}: p {} after {}", p[k], p[k - 1]);
    }
    // volume balance of the finite volumes: round-off only
    let worst = scene
        .history
        .iter()
        .map(|h| h.balance.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "fluid balance {worst:e}");
}

#[test]
fn negative_mass_damping_names_its_key() {
    // lockstep with the rekicked loads takes mass damping (its prediction and compliance
    // include it); a negative coefficient is rejected with its key
    let mut s = scene_a();
    assert!(s.numerics.lockstep && s.numerics.mass_damping > 0.0);
    s.numerics.mass_damping = -1.0;
    match KgdScene::new(&s) {
        Err(KgdError::Scene(SceneError::Parameter { key, .. })) => {
            assert_eq!(key, "numerics.mass_damping")
        }
        other => panic!(
            "expected a numerics.mass_damping error, got {:?}",
            other.err()
        ),
    }
}

/// The history's solid volume (∫w over the exported crack path, openings along the path's left
/// normal) against an independent integral straight from the FEM: over every fractured facet,
/// the mean of (x_minus − x_plus)·n at its two ends × its length. Run through the first
/// insertions (scene A breaks down at t ≈ 0.009 s). Both are sums of the same products in a
/// different order, so they must agree to round-off (1e-12 of the largest |V| seen); this
/// checks the face pairing and orientation after insertions. (The volume may be negative
/// right after breakdown: the faces really interpenetrate, see scenes.md.)
#[test]
fn sampled_solid_volume_equals_direct_fem_integral_through_insertions() {
    let mut s = scene_a();
    s.run.end_time = 0.01;
    s.run.outputs = 1;
    let mut scene = KgdScene::new(&s).unwrap();
    let d0 = scene.direct_solid_volume();
    assert!(d0 > 0.0, "the pre-pressurised slot is open");
    scene.run(|_| {}).unwrap();
    let solid = &scene.cycle().solid;
    let fractured = solid.model().mesh().fractured_facets().len();
    assert!(
        solid.model().mesh().num_cohesives() > 0,
        "insertions happened"
    );
    assert_eq!(
        solid.crack_facets().len(),
        fractured,
        "every fractured facet is on the exported branch"
    );
    let (v, _) = scene.sample();
    let d = scene.direct_solid_volume();
    let scale = scene
        .history
        .iter()
        .map(|h| h.solid_volume.abs())
        .fold(d0, f64::max);
    assert!(
        (v.solid_volume - d).abs() <= 1e-12 * scale,
        "sampled {:e} vs direct {:e}",
        v.solid_volume,
        d
    );
}

/// Absorbing far-field edges (`numerics.absorbing_boundary`) must not change the near-well
/// response before a wave could cross the domain: at t = 4 ms a P wave (c_p ≈ 3.3 m/s with
/// ρ_s × 4) travels 13 mm ≪ the 0.5 m to the edges, so the inlet pressure and aperture must agree
/// with the clamped run. Tolerance 1e-6 relative: only the explicit scheme's numerical precursor
/// (exponentially small over ~40 elements between the well and the edges) can differ.
#[test]
fn absorbing_edges_leave_the_early_well_response_unchanged() {
    let run = |absorbing: bool| {
        let mut s = scene_a();
        s.run.end_time = 0.004;
        s.run.outputs = 1;
        s.numerics.absorbing_boundary = absorbing;
        let mut scene = KgdScene::new(&s).unwrap();
        scene.run(|_| {}).unwrap();
        scene
            .history
            .iter()
            .map(|h| (h.inlet_pressure, h.inlet_aperture))
            .collect::<Vec<_>>()
    };
    let (fixed, absorbing) = (run(false), run(true));
    assert_eq!(fixed.len(), absorbing.len());
    assert!(fixed.len() > 15);
    for (k, (a, b)) in fixed.iter().zip(&absorbing).enumerate() {
        assert!(
            (a.0 - b.0).abs() <= 1e-6 * a.0.abs(),
            "step {k}: p {} vs {}",
            a.0,
            b.0
        );
        assert!(
            (a.1 - b.1).abs() <= 1e-6 * a.1.abs(),
            "step {k}: w {} vs {}",
            a.1,
            b.1
        );
    }
}

/// Station-centred fluid cells (lumped nodal loads, no pressure mode invisible to the solid)
/// need no pressure stabilisation: with the prediction limiter off (the lockstep prediction is
/// the solid's own next step) scene A runs through breakdown and crack growth, and the fluid
/// balance holds to round-off. (Measured to T = 4 s in docs/validation/scenes.md.)
#[test]
fn station_cells_run_past_breakdown_without_stabilisation() {
    let mut s = scene_a();
    s.numerics.station_cells = true;
    s.numerics.pressure_stabilisation = 0.0;
    s.numerics.prediction_limiter = false;
    s.run.end_time = 0.1;
    s.run.outputs = 2;
    let mut scene = KgdScene::new(&s).unwrap();
    scene.run(|_| {}).unwrap();
    let last = scene.history.last().unwrap();
    assert!(
        last.cohesives > 4,
        "the crack grew: {} cohesives",
        last.cohesives
    );
    let worst = scene
        .history
        .iter()
        .map(|h| h.balance.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "fluid balance {worst:e}");
    assert_finite_inlet(&scene.history);
}

/// After shut-in the fluid redistributes and the crack arrests (hydrofrac-analytic
/// `shut_in_arrest`: K_I = K_Ic, uniform pressure, Sneddon shape, for the fluid volume held).
/// `scenes/shutin_b.toml` (scene B's gel with σ_c = 4.55 kPa) at h = 1.6 mm (ℓ_ch = 11.8 h),
/// shut in at 2 s, run to 4 s.
///
/// Tolerances: at rest there is no flow, so the pressure must be uniform (1 %) and the fluid
/// volume constant (1e-5: the compressibility 2.2e-10 1/Pa × a 1 kPa change is 2e-7). The arrest
/// length carries the extrinsic insertion's excess toughness, which the fem crate's dry Griffith
/// test measures at 1.08–1.26 × K_Ic for ℓ_ch/h = 16…8 (docs/validation/fem.md); at fixed volume
/// ℓ_a ∝ K^(−2/3), so ℓ within 10 % (1.2^(−2/3) = 0.886) and the arrested stress intensity
/// p(0)√(πℓ) within [0.95, 1.25] K_Ic. The original law (ℓ_ch = 4 h) fails both (measured
/// −25 % and 1.63 K_Ic at h = 1.11 mm).
#[test]
fn shut_in_fracture_arrests_at_the_arrest_reference() {
    let mut s = SceneSpec::from_toml_str(include_str!("../scenes/shutin_b.toml")).unwrap();
    s.mesh.h_fine = 1.6e-3;
    s.run.end_time = 4.0;
    s.run.outputs = 8;
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    let c = summary.shut_in.expect("the scene shuts in before its end");
    let t_s = s.injection.shut_in_time;
    assert!(
        c.arrest_time < t_s + 0.6 * (s.run.end_time - t_s),
        "still growing at t = {} s",
        c.arrest_time
    );
    assert!(c.pressure_spread < 1e-2, "spread {}", c.pressure_spread);
    let at_shut = scene
        .history
        .iter()
        .find(|h| h.t > t_s)
        .unwrap()
        .fracture_volume;
    let drift = (c.volume - at_shut).abs() / c.volume;
    assert!(drift < 1e-5, "fluid volume drift after shut-in {drift:e}");
    assert!(
        c.sim[0] > c.length_at_shut_in + 3.0 * scene.element_size(),
        "the crack grew after shut-in: {} → {} m",
        c.length_at_shut_in,
        c.sim[0]
    );
    assert!(
        c.error[0].abs() < 0.10,
        "arrest length error {}",
        c.error[0]
    );
    let k_arrest = c.sim[2] * (std::f64::consts::PI * c.sim[0]).sqrt() / s.fracture_toughness();
    assert!(
        (0.95..1.25).contains(&k_arrest),
        "arrested at K = {k_arrest} K_Ic"
    );
}

/// Scene A (K = 0.347) at h = 1.6 mm against the universal solution at the scene's K, over the
/// 12 outputs in [T/4, T]: the tolerances for the opening (3 %) and pressure (5 %) and
/// for the log–log slopes of ℓ, w(0), p(0) (0.04, 0.04, 0.06 from 2/3, 1/3, −1/3); fluid balance
/// 1e-6 (the finite volumes are conservative: measured ≤ 1e-13). The length is *not* asserted at
/// the 3 %: it is +3.2 … +6.6 % here (docs/validation/scenes.md), the shortfall that
/// keeps the issue open.
#[test]
fn scene_a_opening_pressure_and_slopes_follow_the_universal_solution() {
    let mut s = scene_a();
    s.mesh.h_fine = 1.6e-3;
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    assert!(
        summary.comparisons.len() >= 8,
        "{} outputs",
        summary.comparisons.len()
    );
    for c in &summary.comparisons {
        assert!(
            c.error[1].abs() < 0.03,
            "w(0) at t = {}: {}",
            c.t,
            c.error[1]
        );
        assert!(
            c.error[2].abs() < 0.05,
            "p(0) at t = {}: {}",
            c.t,
            c.error[2]
        );
    }
    assert_slopes_and_balance(&s.name, &summary);
}

/// Scene A at the seed's lag clock (`scenes/scene_a_seed_lag.toml`: scene A with the fluid's
/// cavitation floor at −8.11 kPa, so that T/t_om = 16.4 at T = 4 s as in the seed's G_c = 1 N/m
/// case, t_om = E′²μ′/|p_cav|³) at the file's h = 1.11 mm against the universal solution at the
/// scene's K: ℓ and w(0) within 3 %, p(0) within 5 % at ≥ 8 of the 12 outputs in [T/4, T], the
/// slopes and the fluid balance ([`assert_scene_follows_universal_solution`]). Measured (session
/// 11): ℓ −0.1 … −0.9 %, w(0) +1.0 … +1.2 %, p(0) +4.1 … +4.6 %, all 12 within (scene A's own
/// −4.2 kPa floor, T/t_om = 2.3: ℓ +3.5 … +7.7 %); 20–30 s.
#[test]
fn scene_a_at_the_seed_lag_clock_follows_the_universal_solution() {
    assert_scene_follows_universal_solution(include_str!("../scenes/scene_a_seed_lag.toml"));
}

/// Runs a shipped scene file and checks the criterion against the universal solution at
/// the scene's K: ℓ and w(0) within 3 %, p(0) within 5 % at ≥ 8 of the outputs in [T/4, T];
/// log–log slopes within 0.04, 0.04, 0.06 of 2/3, 1/3, −1/3; fluid balance 1e-6.
fn assert_scene_follows_universal_solution(text: &str) {
    let s = SceneSpec::from_toml_str(text).unwrap();
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    let within = summary
        .comparisons
        .iter()
        .filter(|c| c.error[0].abs() < 0.03 && c.error[1].abs() < 0.03 && c.error[2].abs() < 0.05)
        .count();
    assert!(
        within >= 8,
        "{}: {within} of {} outputs within 3/3/5 %: {:?}",
        s.name,
        summary.comparisons.len(),
        summary
            .comparisons
            .iter()
            .map(|c| c.error)
            .collect::<Vec<_>>()
    );
    assert_slopes_and_balance(&s.name, &summary);
}

/// The slope and balance bounds: least-squares log–log slopes of ℓ, w(0), p(0) within
/// 0.04, 0.04, 0.06 of 2/3, 1/3, −1/3 (the viscosity-scaled exponents of the universal
/// solution); fluid volume balance 1e-6 (the finite volumes are conservative).
fn assert_slopes_and_balance(name: &str, summary: &hydrofrac::kgd::Summary) {
    let target = [2.0 / 3.0, 1.0 / 3.0, -1.0 / 3.0];
    let bound = [0.04, 0.04, 0.06];
    for i in 0..3 {
        assert!(
            (summary.slopes[i] - target[i]).abs() < bound[i],
            "{name}: slope {i} = {}",
            summary.slopes[i]
        );
    }
    assert!(
        summary.max_balance < 1e-6,
        "{name}: balance {}",
        summary.max_balance
    );
}

/// Scene A run to 16 s (the README's main job until session 8; 2–3 min). Measured: 10 of 12 within.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 2–3 min (feature slow-tests)"
)]
fn scene_a_long_follows_the_universal_solution() {
    assert_scene_follows_universal_solution(include_str!("../scenes/scene_a_long.toml"));
}

/// Scene B at h = 0.47 mm (3–4 min). Measured: 11 of 12 within.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 3–4 min (feature slow-tests)"
)]
fn scene_b_follows_the_universal_solution() {
    assert_scene_follows_universal_solution(include_str!("../scenes/scene_b.toml"));
}

/// The seed's Table 1 at rock scale, G_c = 1 N/m (1 min). Measured: 12 of 12 within.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 1 min (feature slow-tests)"
)]
fn seed_table1_g1_follows_the_universal_solution() {
    assert_scene_follows_universal_solution(include_str!("../scenes/seed_table1_g1.toml"));
}

/// The seed's Table 1 at rock scale, G_c = 20 N/m (1 min). Measured: 12 of 12 within.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 1 min (feature slow-tests)"
)]
fn seed_table1_g20_follows_the_universal_solution() {
    assert_scene_follows_universal_solution(include_str!("../scenes/seed_table1_g20.toml"));
}

/// The seed's Table 1 with `fluid.model = "lattice"` loads and is refused up front with what the
/// lattice would cost (at 10 cells across w(0, T) its outflow breaks the lattice's Mach limit,
/// Ma 0.58, and its pressures the δp/p0 limit many times over). The figure is the lattice
/// excursion budget (lbm.md §1.4: steps per simulated second (τ − ½)δp/(μ C) for δp/p0 = C at
/// τ = 0.6, δp = p(0) at T/4): the seed's Table 1 needs about 1e9 steps per simulated second
/// (kgd.md §6: "about 1e9"), scene A about 3e4 (kgd.md §7.2: 1.84e5 steps for its 4 s at τ = 0.67).
#[test]
fn lattice_scenes_report_their_cost_up_front() {
    use hydrofrac::kgd::lattice_budget;
    use hydrofrac::scene::FluidKind;
    let mut t1 = SceneSpec::from_toml_str(include_str!("../scenes/seed_table1_g1.toml")).unwrap();
    t1.fluid.model = FluidKind::Lattice;
    match KgdScene::new(&t1) {
        Err(KgdError::LatticeTooExpensive { budget, reason, .. }) => {
            assert!(
                ["δp/p0", "Mach", "lattice steps"]
                    .iter()
                    .any(|k| reason.contains(k)),
                "{reason}"
            );
            let n = budget.steps_per_simulated_second;
            assert!((1e8..1e11).contains(&n), "Table 1: {n:e} steps/s");
            assert!(
                budget.dx < 1e-6,
                "Table 1 needs sub-micron cells: {} m",
                budget.dx
            );
        }
        Err(e) => panic!("expected LatticeTooExpensive, got {e}"),
        Ok(_) => panic!("expected LatticeTooExpensive, got a scene"),
    }
    let a = lattice_budget(&scene_a()).unwrap();
    assert!(
        (1e4..1e5).contains(&a.steps_per_simulated_second),
        "scene A: {:e} steps/s",
        a.steps_per_simulated_second
    );
}

/// Every sample's inlet pressure and aperture are finite (no NaN reached the outputs).
fn assert_finite_inlet(history: &[hydrofrac::kgd::Sample]) {
    for x in history {
        assert!(x.inlet_pressure.is_finite() && x.inlet_aperture.is_finite());
    }
}

/// The lattice's max Mach and δp/p0 over the run are below its hard limits (0.3, 0.1).
fn assert_within_lattice_limits(l: &hydrofrac::kgd::LatticeReport) {
    assert!(l.max_mach < 0.3 && l.max_dp_over_p0 < 0.1, "{l:?}");
}

fn scene_a_lattice() -> SceneSpec {
    SceneSpec::from_toml_str(include_str!("../scenes/scene_a_lattice.toml")).unwrap()
}

/// Steps the shipped lattice scene A (its own Δx, band and τ; the FEM at the lattice step)
/// through `steps` cycles and returns the samples after each.
fn lattice_steps(spec: &SceneSpec, steps: usize) -> Vec<hydrofrac::kgd::Sample> {
    let mut scene = KgdScene::new(spec).unwrap();
    (0..steps)
        .map(|_| {
            scene.cycle_mut().step().unwrap();
            scene.sample().0
        })
        .collect()
}

/// The lattice scene builds the band over the fracturable zone at Δx = w(0, T)/10 with the
/// FEM stepping at 2 lattice steps (the lattice subcycling), pressurises the pre-pressurised
/// well through breakdown (the inlet pressure rises from 0.5 σ_c, cohesive elements are
/// inserted within the first 500 FEM steps) and
/// reports, per sample, Mach and δp/p0 below the lattice's hard limits (0.3, 0.1) and finite
/// pressures and openings. (The volume balance over a whole run is measured in
/// docs/validation/lattice.md and asserted by the slow
/// `scene_a_lattice_follows_the_lubrication_run`: 2.4 % of the injected volume at breakdown
/// from the 0.15-cell slot, +0.33 … −0.68 % over [T/4, T].)
#[test]
fn lattice_scene_pressurises_and_breaks_down_within_the_lattice_limits() {
    let spec = scene_a_lattice();
    let scene = KgdScene::new(&spec).unwrap();
    let lf = scene.cycle().fluid.lattice().expect("a lattice scene");
    let dx = lf.units().dx();
    assert!((dx - 0.558e-3).abs() < 0.01e-3, "dx = {dx}");
    let ratio = scene.cycle().config().max_step / lf.units().dt();
    assert!(
        (ratio - 2.0).abs() < 1e-8,
        "the FEM steps at two lattice steps: {ratio}"
    );
    let h = lattice_steps(&spec, 500);
    let p_w = spec.numerics.well_prepressure * spec.cohesive.strength;
    let peak = h.iter().map(|s| s.inlet_pressure).fold(0.0, f64::max);
    assert!(peak > 3.0 * p_w, "pressurised: peak {peak} Pa");
    assert!(h[499].cohesives > 0, "broken down within 500 steps");
    for s in &h {
        assert!(
            s.inlet_pressure.is_finite() && s.inlet_aperture.is_finite() && s.inlet_aperture > 0.0
        );
        assert!(
            s.max_mach < 0.3 && s.max_dp_over_p0 < 0.1,
            "{} {}",
            s.max_mach,
            s.max_dp_over_p0
        );
    }
}

/// Same input, same output: 1 and 2 threads give bit-identical lattice-scene samples.
#[test]
fn lattice_scene_is_identical_with_one_and_two_threads() {
    let spec = scene_a_lattice();
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| lattice_steps(&spec, 60))
    };
    let (a, b) = (run(1), run(2));
    let key = |h: &[hydrofrac::kgd::Sample]| -> Vec<[u64; 4]> {
        h.iter()
            .map(|s| {
                [
                    s.inlet_pressure.to_bits(),
                    s.inlet_aperture.to_bits(),
                    s.max_dp_over_p0.to_bits(),
                    s.kinetic.to_bits(),
                ]
            })
            .collect()
    };
    assert_eq!(key(&a), key(&b));
}

/// The main job's way of running (`KgdScene::run_with_spinning_helper`: in every cycle without
/// an insertion the fluid's substeps run on a second thread beside the rest of the solid's
/// step) gives the state of the plain sequential cycle on one thread bit for bit, through the
/// breakdown and the first insertions (300 cycles of the main job's scene: TRT, the loads of
/// each FEM step's last lattice step).
#[test]
fn overlapped_cycles_on_two_threads_equal_sequential_cycles_on_one() {
    let mut spec =
        SceneSpec::from_toml_str(include_str!("../scenes/scene_a_seed_lag_lattice_fast.toml"))
            .unwrap();
    // ≈ 300 cycles of 3.92e-5 s; the main job's automatic cell size given explicitly (it
    // follows the end time)
    spec.run.end_time = 1.18e-2;
    spec.lattice.cell_size = 5.578e-4;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (sequential, time, cycles) = one.install(|| {
        let mut scene = KgdScene::new(&spec).unwrap();
        let mut cycles = 0;
        while scene.cycle().time() < spec.run.end_time * (1.0 - 1e-12) {
            scene.cycle_mut().step().unwrap();
            cycles += 1;
        }
        (scene.sample().0, scene.cycle().time(), cycles)
    });
    assert!(cycles > 250, "{cycles} cycles");
    assert!(
        sequential.cohesives > 0,
        "broken down within {cycles} cycles"
    );
    let mut scene = KgdScene::new(&spec).unwrap();
    scene.run_with_spinning_helper(|_| {}).unwrap();
    assert_eq!(scene.cycle().time().to_bits(), time.to_bits());
    assert_eq!(scene.sample().0, sequential);
}

/// Stability at the edges of the lattice (issue 9): BGK at τ = 0.505 is refused with a typed
/// error naming `lattice.tau`; TRT at τ = 0.505 either stops with a typed coupling error or
/// runs within the lattice's limits, never a NaN in the history; an injection rate 1e5 × scene
/// A's breaks the Mach or δp/p0 limit and is refused before the first step, with the lattice's
/// cost in the message. Measured for TRT: until session 7 it stopped with a coupling error (the
/// FEM adapter kicked each load change with the solid's stable step, 146 × the step taken at
/// this τ); it now runs 2 ms (3 063 lattice steps, Δx fixed at scene A's) with δp/p0 ≤ 0.001
/// and Mach ≤ 6e-4 — but p0 grows like (τ − ½)⁻², so the first lattice steps put 138 kPa on the
/// 0.15-cell slot and blow the crack open at 1.5 × the Rayleigh speed (a 20-ms run): stable
/// numerically, not a usable scene.
#[test]
fn lattice_edges_are_refused_or_stop_with_typed_errors() {
    let mut s = scene_a_lattice();
    s.lattice.tau = 0.505;
    match KgdScene::new(&s) {
        Err(KgdError::Scene(SceneError::Parameter { key, .. })) => assert_eq!(key, "lattice.tau"),
        other => panic!("expected a lattice.tau error, got {:?}", other.err()),
    }
    s.lattice.collision = hydrofrac::scene::LatticeCollision::Trt;
    s.lattice.max_steps = 1e7; // Δt ∝ τ − ½: 33 times more steps than at τ = 0.666
    s.lattice.cell_size = 0.558e-3; // scene A's (the automatic Δx follows the end time)
    s.run.end_time = 2e-3;
    s.run.outputs = 1;
    let mut scene = KgdScene::new(&s).unwrap();
    match scene.run(|_| {}) {
        Ok(summary) => assert_within_lattice_limits(&summary.lattice.expect("a lattice scene")),
        Err(KgdError::Coupling(_)) => {}
        Err(other) => panic!("expected a run or a typed coupling error, got {other:?}"),
    }
    assert_finite_inlet(&scene.history);
    let mut s = scene_a_lattice();
    s.injection.rate *= 1e5; // the outflow speed grows like √Q: Mach ≈ 1
    s.lattice.cell_size = 0.558e-3;
    match KgdScene::new(&s) {
        Err(e @ KgdError::LatticeTooExpensive { .. }) => {
            let m = e.to_string();
            assert!(m.contains("lattice steps per simulated second"), "{m}");
        }
        other => panic!("expected LatticeTooExpensive, got {:?}", other.err()),
    }
}

fn scene_a_stiff_lattice() -> SceneSpec {
    SceneSpec::from_toml_str(include_str!("../scenes/scene_a_stiff_lattice.toml")).unwrap()
}

/// Issue 9's stiff case, first half: a solid 10 × stiffer at the same K
/// (`scenes/scene_a_stiff_lattice.toml`: E × 10, K_Ic × 10^¾, the same cohesive length, the same
/// mesh and lattice cell) at scene A's τ = 0.666 instead of the file's 0.55. Its pressures are
/// 10^⅔ = 4.6 × scene A's, and the breakdown spike passes the lattice's δp/p0 limit (0.114 >
/// 0.1): the run stops with the typed excursion error before the crack has left the well
/// region (t < 0.02 s; breakdown is at 0.006 s), never with a NaN in the history. 4–5 s.
#[test]
fn stiffer_solid_at_scene_a_tau_stops_on_the_excursion_limit_at_breakdown() {
    let mut s = scene_a_stiff_lattice();
    s.lattice.tau = 0.666;
    let mut scene = KgdScene::new(&s).unwrap();
    match scene.run(|_| {}) {
        Err(e @ KgdError::Coupling(_)) => {
            let m = e.to_string();
            assert!(m.contains("pressure excursion"), "{m}");
        }
        other => panic!("expected the excursion stop, got {other:?}"),
    }
    let last = scene.history.last().expect("samples before the stop");
    assert!(last.t < 0.02, "stopped at {} s", last.t);
    assert_finite_inlet(&scene.history);
}

/// Issue 9's stiff case, second half: the same solid at the file's τ = 0.55 (p0 ∝ (τ − ½)⁻²,
/// 11 × scene A's) runs to T = 1 s: the lattice's Mach and δp/p0 below their limits (max δp/p0
/// 0.042 measured), the subcycling as reported by the run — the FEM's own step (6e-5 s) still
/// above 2 lattice steps, so 2 lattice steps per FEM step and as many FEM steps as cycles —
/// breakdown above 3 × the well's pre-pressure, p(0) within issue 9's 10 % of the universal
/// solution at every output in [T/4, T] (measured −7.6 … −8.8 %) and finite outputs. Its ℓ
/// (+12.7 … +22.4 %: scene A's over-permeable tip, and at T = 1 s a larger share of the crack)
/// is not asserted. 4–5 min.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 4–5 min (feature slow-tests)"
)]
fn stiffer_solid_at_the_same_k_runs_at_a_smaller_tau() {
    let s = scene_a_stiff_lattice();
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    assert_eq!(summary.fluid_substeps, 2);
    assert_eq!(summary.substeps, 0);
    assert_eq!(summary.steps.0, summary.steps.1);
    let l = summary.lattice.expect("a lattice scene");
    assert_within_lattice_limits(&l);
    let p_w = s.numerics.well_prepressure * s.cohesive.strength;
    assert!(
        summary.breakdown.1 > 3.0 * p_w,
        "breakdown {:?}",
        summary.breakdown
    );
    assert!(summary.comparisons.len() >= 6);
    for c in &summary.comparisons {
        assert!(c.error[2].abs() < 0.10, "p(0) at {} s: {}", c.t, c.error[2]);
    }
    assert_finite_inlet(&scene.history);
}

/// Runs the lubrication scene `lub_toml` and the lattice scene `lattice_toml` (the same mesh) and
/// asserts issue 9's criterion at ≥ 8 of the lattice run's outputs in [T/4, T]: ℓ and w(0)
/// within 3 % of the lubrication run (interpolated in time), w(0) within 5 % and p(0) within
/// 10 % of the universal solution, and ℓ within 5 % of it when `universal_length`; then the
/// lattice's limits and finite outputs; with `balance`, the lattice's volume books (held −
/// injected, ÷ injected) within it at every sample in [T/4, T]. Returns the lattice run's
/// summary.
fn assert_lattice_follows_references(
    lub_toml: &str,
    lattice_toml: &str,
    universal_length: bool,
    balance: Option<f64>,
) -> hydrofrac::kgd::Summary {
    let lub = {
        let s = SceneSpec::from_toml_str(lub_toml).unwrap();
        let mut scene = KgdScene::new(&s).unwrap();
        scene.run(|_| {}).unwrap();
        scene.history
    };
    // the lubrication run's ℓ and w(0) at the lattice run's output times (interpolated)
    let lub_t: Vec<f64> = lub.iter().map(|s| s.t).collect();
    let lub_l: Vec<f64> = lub.iter().map(|s| s.half_length).collect();
    let lub_w: Vec<f64> = lub.iter().map(|s| s.inlet_aperture).collect();
    let at = |t: f64, y: &[f64]| {
        hydrofrac::compare::interpolate_at(&lub_t, y, t).expect("t within the lubrication run")
    };
    let s = SceneSpec::from_toml_str(lattice_toml).unwrap();
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    let vs_lub = |c: &hydrofrac::kgd::Comparison| {
        [
            c.sim[0] / at(c.t, &lub_l) - 1.0,
            c.sim[1] / at(c.t, &lub_w) - 1.0,
        ]
    };
    let ok = |c: &hydrofrac::kgd::Comparison| {
        let [l, w] = vs_lub(c);
        (!universal_length || c.error[0].abs() < 0.05)
            && c.error[1].abs() < 0.05
            && c.error[2].abs() < 0.10
            && l.abs() < 0.03
            && w.abs() < 0.03
    };
    let within = summary.comparisons.iter().filter(|c| ok(c)).count();
    assert!(
        within >= 8,
        "{within} of {} outputs (t, errors, vs lubrication): {:?}",
        summary.comparisons.len(),
        summary
            .comparisons
            .iter()
            .map(|c| (c.t, c.error, vs_lub(c)))
            .collect::<Vec<_>>()
    );
    assert_within_lattice_limits(summary.lattice.as_ref().expect("a lattice scene"));
    assert_finite_inlet(&scene.history);
    if let Some(bound) = balance {
        // the lattice's books (held − injected, ÷ injected) at every sample in [T/4, T]
        let t0 = summary.comparisons[0].t - 1e-9;
        let worst = scene
            .history
            .iter()
            .filter(|s| s.t >= t0)
            .map(|s| s.balance.abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= bound,
            "volume balance {worst:.2e} > {bound:.1e} in [T/4, T]"
        );
    }
    summary
}

/// Scene A with the lattice fluid to T = 4 s against the lubrication run on the same mesh
/// (`scenes/scene_a.toml`) and the universal solution (docs/validation/lattice.md §6): ℓ and
/// w(0) within 3 % of the lubrication run (interpolated in time), w(0) within 5 % and p(0)
/// within 10 % of the universal solution at ≥ 8 of the outputs in [T/4, T], and issue 9's
/// volume balance, the lattice's books within 0.5 % at every sample in [T/4, T]; the
/// lattice's Mach and δp/p0 below its hard limits, no fluid in fully solid cells, finite
/// outputs. ℓ against the universal solution is not asserted: at T = 4 s the lubrication run
/// on this mesh is itself +3.5 … +7.7 % (the fluid lag's: T/t_om = 2.3, docs/validation.md session 11),
/// and the lattice now follows it. Measured (session 10, `min_fluid_fraction = 0.005`): ℓ
/// +4.0 … +8.0 % (6 of 12 within 5 %), w(0) −1.7 … −2.7 %, p(0) −4.2 … +0.2 % of the universal
/// solution; ℓ +0.1 … +1.7 %, w(0) −0.4 … −0.9 % of the lubrication run; books +0.36 … −0.02 %.
/// (Session 8's ℓ +2.4 … +7.8 %, 8 of 12 within 5 % of the universal solution, came with the
/// lattice losing 0.6 … 1.5 % of the injected fluid through the links of the cohesive zone's
/// nearly closed cells.)
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 5–8 min (feature slow-tests)"
)]
fn scene_a_lattice_follows_the_lubrication_run() {
    assert_lattice_follows_references_with_dry_rock(
        include_str!("../scenes/scene_a.toml"),
        include_str!("../scenes/scene_a_lattice.toml"),
        false,
        Some(0.005),
    );
}

/// Scene A with the lattice fluid at the seed's lag clock (`scenes/scene_a_seed_lag_lattice.toml`:
/// the floor of `scenes/scene_a_seed_lag.toml`, the wall-volume books on the cells' geometric
/// fluid fractions, τ = 0.6; exact geometry; 12–14 min) against all of issue 9's numbers for a
/// scene: ℓ and w(0) within 5 % and p(0) within 10 % of the universal solution, ℓ and w(0)
/// within 3 % of the lubrication run on the same mesh (`scenes/scene_a_seed_lag.toml`), at ≥ 8
/// of the 12 outputs in [T/4, T]; the lattice's books within 0.5 % at every sample in [T/4, T];
/// no fluid in fully solid cells; the limits; finite outputs. Measured (session 12, 810 s on a
/// 2-core AMD VM beside another run): ℓ −1.17 … +0.12 %, w(0) +0.47 … +0.97 %, p(0) −0.91 …
/// +5.65 % of the universal solution; ℓ −0.52 … +0.35 %, w(0) −0.65 … −0.02 % of the lubrication
/// run (12 of 12 within); books −0.002 … +0.008 %; max Mach 4.4e-3, max δp/p0 0.033
/// (docs/validation/lattice.md §9).
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 12–14 min (feature slow-tests)"
)]
fn scene_a_lattice_at_the_seed_lag_clock_meets_the_universal_solution_its_twin_and_the_books() {
    let l = assert_lattice_follows_references_with_dry_rock(
        include_str!("../scenes/scene_a_seed_lag.toml"),
        include_str!("../scenes/scene_a_seed_lag_lattice.toml"),
        true,
        Some(0.005),
    );
    // the books acted: what the links missed of the cells' change of fluid area was added
    assert!(
        l.wall_correction != 0.0 && l.wall_correction.is_finite(),
        "{l:?}"
    );
}

/// [`assert_lattice_follows_references`] with no fluid in fully solid cells; the lattice's
/// report.
fn assert_lattice_follows_references_with_dry_rock(
    lub_toml: &str,
    lattice_toml: &str,
    universal_length: bool,
    balance: Option<f64>,
) -> hydrofrac::kgd::LatticeReport {
    let summary =
        assert_lattice_follows_references(lub_toml, lattice_toml, universal_length, balance);
    let l = summary.lattice.expect("a lattice scene");
    assert!(l.max_in_solid_cells == 0.0, "{l:?}");
    l
}

/// The README's main job up to session 12 (`scenes/scene_a_lattice_fast.toml`: scene A with the
/// lattice, its geometry updated once a face vertex has moved 0.002 cells, except within 8
/// cells of the tips where it follows the faces at every step; the band grows with the crack)
/// against the criterion of `scene_a_lattice_follows_the_lubrication_run`, its volume balance
/// included.
/// Measured (session 10; 221 s with its twin): ℓ +4.3 … +8.0 % (6 of 12 within 5 %), w(0)
/// −1.7 … −2.6 %, p(0) −4.1 … +1.9 % of the universal solution; ℓ +0.1 … +1.7 %, w(0) −0.4 …
/// −0.9 % of the lubrication run (as the job prints them); books +0.36 … +0.02 %; the band grew
/// 5 times.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 2–3 min (feature slow-tests)"
)]
fn former_main_job_scene_follows_the_lubrication_run_and_keeps_the_volume_balance() {
    let l = assert_lattice_follows_references_with_dry_rock(
        include_str!("../scenes/scene_a.toml"),
        include_str!("../scenes/scene_a_lattice_fast.toml"),
        false,
        Some(0.005),
    );
    assert_main_job_mode_acted(&l);
}

/// The README's main job since session 13 (`scenes/scene_a_seed_lag_lattice_fast.toml`: the
/// geometry tolerance, tip zone, growing band and links-only books of the former main job, with
/// the floor of `scenes/scene_a_seed_lag.toml` and τ = 0.6, since session 17 TRT at τ⁺ = 0.65
/// with BGK 0.6's magic parameter; 3–7 min) against all of issue 9's
/// numbers for a scene, as
/// `scene_a_lattice_at_the_seed_lag_clock_meets_the_universal_solution_its_twin_and_the_books`.
/// Measured (session 12, 757 s on a 2-core AMD VM beside another run; the same bits in session 13
/// in 364 s, in session 14 in 305 s): ℓ −1.22 … +0.01 %, w(0)
/// +0.44 … +1.31 %, p(0) −0.92 … +5.90 % of the universal solution; ℓ −0.87 … +0.34 %, w(0)
/// −0.58 … +0.22 % of the lubrication run (12 of 12 within); books −0.28 … +0.27 %; the band
/// grew 5 times (docs/validation/lattice.md §9). Session 16 (the reference by faer's QR moves
/// the automatic Δx at round-off; the main job, 302 s): ℓ −1.21 … +0.00 %, w(0) +0.43 … +1.27 %,
/// p(0) −0.85 … +6.17 %; ℓ −0.86 … +0.35 %, w(0) −0.59 … +0.19 % of the lubrication run; books
/// −0.26 … +0.28 %. Session 17 (TRT at τ⁺ = 0.65 with Λ = 0.01, the loads of each FEM step's
/// last lattice step; the main job 154 s on a clean checkout): ℓ −0.74 … +0.12 %, w(0) +0.57 …
/// +0.95 %, p(0) −1.13 … +5.36 %; ℓ −0.18 … +0.43 %, w(0) −0.45 … −0.13 % of the lubrication run;
/// books +0.17 … +0.39 % (docs/validation/lattice.md §12); this test 183 s.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 3–7 min (feature slow-tests)"
)]
fn main_job_at_the_seed_lag_clock_meets_the_universal_solution_its_twin_and_the_books() {
    let l = assert_lattice_follows_references_with_dry_rock(
        include_str!("../scenes/scene_a_seed_lag.toml"),
        include_str!("../scenes/scene_a_seed_lag_lattice_fast.toml"),
        true,
        Some(0.005),
    );
    assert_main_job_mode_acted(&l);
}

/// The main job's mode acted: the tolerance and the tip zone both, and the band grew with the
/// crack to the whole grid.
fn assert_main_job_mode_acted(l: &hydrofrac::kgd::LatticeReport) {
    assert!(l.tip_geometry_updates > 0, "{l:?}");
    assert!(l.geometry_updates.0 < l.tip_geometry_updates, "{l:?}");
    assert!(l.band.1 > 0 && l.band.0 == l.grid, "{l:?}");
}

/// Scene A long with the lattice fluid (`scenes/scene_a_long_lattice.toml`, T = 16 s, exact
/// geometry with the wall-volume books; about 40 minutes with its lubrication twin) against
/// issue 9's criterion: ℓ and w(0) within 5 % and p(0) within 10 % of the universal solution,
/// and ℓ and w(0) within 3 % of the lubrication run on the same mesh (`scenes/scene_a_long.toml`,
/// interpolated in time), at ≥ 8 of the outputs in [T/4, T]; the lattice's books within 0.5 %
/// at every sample in [T/4, T]; the lattice's limits; no fluid in fully solid cells; finite
/// outputs. Measured (session 12, the lattice scene alone 2113 s, beside other runs): all 12 within —
/// ℓ +0.34 … +2.10 %, w(0) −0.29 … +0.25 %, p(0) −0.65 … +4.21 %; ℓ −1.11 … −1.67 %, w(0)
/// +0.84 … +1.12 % of the lubrication run; books +0.016 … +0.030 % (session 7, the links alone:
/// the same accuracy, books −2.9 … −4.3 %).
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 35–45 min (feature slow-tests)"
)]
fn scene_a_long_lattice_follows_the_universal_solution_and_the_lubrication_run() {
    assert_lattice_follows_references_with_dry_rock(
        include_str!("../scenes/scene_a_long.toml"),
        include_str!("../scenes/scene_a_long_lattice.toml"),
        true,
        Some(0.005),
    );
}

/// The lattice shut-in scene (`scenes/shutin_b_lattice.toml`, 4–5 min) shows the seed's pressure
/// history: the well pressurises above its pre-pressure and breaks down (the pressure peak
/// before the crack grows past the well); the crack then propagates and, after shut-in, arrests
/// by the reference of `shut_in_fracture_arrests_at_the_arrest_reference` (its tolerances and
/// their reasons: ℓ within 10 % of the arrest reference, K = p(0)√(πℓ) in [0.95, 1.25] K_Ic,
/// pressure uniform along the crack — here to 5 %, the lattice's δp carrying its own
/// compressibility and tip cells); within the limits, never a NaN. Measured (session 7, the
/// scene's tip bookkeeping and cell-centred crack): breakdown 18.9 kPa at 0.015 s, ℓ −2.0 % of
/// the arrest reference, K = 1.12 K_Ic, spread 0.0 % (session 6: 19.0 kPa, −1.1 %, 1.12, 1.1 %).
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 4–5 min (feature slow-tests)"
)]
fn lattice_shut_in_pressurises_breaks_down_propagates_and_arrests() {
    let s = SceneSpec::from_toml_str(include_str!("../scenes/shutin_b_lattice.toml")).unwrap();
    let mut scene = KgdScene::new(&s).unwrap();
    let summary = scene.run(|_| {}).unwrap();
    let p_w = s.numerics.well_prepressure * s.cohesive.strength;
    assert!(
        summary.breakdown.1 > 3.0 * p_w,
        "breakdown {:?}",
        summary.breakdown
    );
    let c = summary.shut_in.expect("the scene shuts in before its end");
    assert!(c.sim[0] > c.length_at_shut_in + 3.0 * scene.element_size());
    assert!(
        c.error[0].abs() < 0.10,
        "arrest length error {}",
        c.error[0]
    );
    let k_arrest = c.sim[2] * (std::f64::consts::PI * c.sim[0]).sqrt() / s.fracture_toughness();
    assert!(
        (0.95..1.25).contains(&k_arrest),
        "arrested at K = {k_arrest} K_Ic"
    );
    assert!(c.pressure_spread < 0.05, "spread {}", c.pressure_spread);
    let l = summary.lattice.expect("a lattice scene");
    assert_within_lattice_limits(&l);
    assert_finite_inlet(&scene.history);
}

/// Scene B with the lattice fluid (`scenes/scene_b_lattice.toml`, 9–12 min with its lubrication
/// twin) against issue 9's criterion: ℓ and w(0) within 5 % and p(0) within 10 % of the universal
/// solution at ≥ 8 of the outputs in [T/4, T], and ℓ and w(0) within 3 % of the lubrication run
/// on the same mesh (`scenes/scene_b.toml`, interpolated in time) at those outputs; the lattice's
/// volume books within 0.5 % at every sample in [T/4, T]; the lattice's limits; finite outputs.
/// Measured (session 10, `min_fluid_fraction = 0.01`): all 12 within, ℓ +1.5 … +3.2 %, w(0)
/// −0.7 … −1.0 %, p(0) −2.9 … +1.9 %; against the lubrication run ℓ −0.4 … +0.0 %, w(0) −0.9 …
/// −1.4 %; books −0.30 … −0.38 %.
#[test]
#[cfg_attr(
    not(feature = "slow-tests"),
    ignore = "slow: 9–12 min (feature slow-tests)"
)]
fn scene_b_lattice_follows_the_universal_solution_and_the_lubrication_run() {
    assert_lattice_follows_references(
        include_str!("../scenes/scene_b.toml"),
        include_str!("../scenes/scene_b_lattice.toml"),
        true,
        Some(0.005),
    );
}

/// The FEM adapter's loads (`hydrofrac_coupling::fem::FemSolid`, rekicked as in scene A):
/// segment tractions that follow face-node forces replace them — the external force equals
/// that of the tractions applied alone — and a rekicked load change kicks the face nodes with
/// the half step last *taken*, Δv = (h/2) ΔF / (m (1 + c h/2)), not with the solid's stable step
/// (the lattice scenes step the solid at 2 Δt_lattice, 4.4 × below it).
#[test]
fn segment_tractions_replace_face_node_forces_and_rekicks_use_the_step_taken() {
    use hydrofrac_coupling::{FaceLoads, SolidModel};
    let s = scene_a();
    let mut mixed = KgdScene::new(&s).unwrap().into_solid();
    let mut alone = KgdScene::new(&s).unwrap().into_solid();
    let b = mixed.boundary();
    let m = b.cracks[0].upper.len();
    let mut nodal = FaceLoads::zeros_like(&b);
    nodal.cracks[0].upper_nodal = vec![[0.0, 50.0]; m];
    nodal.cracks[0].lower_nodal = vec![[0.0, -50.0]; m];
    let mut seg = FaceLoads::zeros_like(&b);
    let nseg = seg.cracks[0].upper.len();
    for k in 0..nseg {
        let nu = b.cracks[0].upper.segment_left_normal(k);
        let nl = b.cracks[0].lower.segment_left_normal(k);
        seg.cracks[0].upper[k] = [2e3 * nu[0], 2e3 * nu[1]];
        seg.cracks[0].lower[k] = [-2e3 * nl[0], -2e3 * nl[1]];
    }
    mixed.apply_loads(&nodal).unwrap();
    mixed.apply_loads(&seg).unwrap();
    alone.apply_loads(&seg).unwrap();
    let (fm, fa) = (
        mixed.model().external_force(),
        alone.model().external_force(),
    );
    assert!(fa.iter().any(|&f| f != 0.0));
    let worst = fm
        .iter()
        .zip(fa)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst == 0.0, "face-node forces left: {worst:e} N");
    // a step well below the stable one, then a load change
    let h = 0.05 * alone.stable_time_step();
    alone.advance(h).unwrap();
    let v0 = alone.model().velocity().to_vec();
    let f0 = alone.model().external_force().to_vec();
    let cl = &mut seg.cracks[0];
    for t in cl.upper.iter_mut().chain(cl.lower.iter_mut()) {
        *t = [2.0 * t[0], 2.0 * t[1]];
    }
    alone.apply_loads(&seg).unwrap();
    let model = alone.model();
    let (v1, f1) = (model.velocity(), model.external_force());
    let c = model.mass_damping();
    let i = (0..f1.len())
        .max_by(|&a, &b| (f1[a] - f0[a]).abs().total_cmp(&(f1[b] - f0[b]).abs()))
        .unwrap();
    let kick = (v1[i] - v0[i]) * model.mass()[i / 2] * (1.0 + 0.5 * c * h) / (f1[i] - f0[i]);
    assert!(
        (kick / (0.5 * h) - 1.0).abs() < 1e-9,
        "half-kick {kick:e} s for a step of {h:e} s"
    );
}

/// With a required step (`FemSolid::with_required_step`, as the lattice scenes set it to their
/// FEM step), the re-estimates after insertions come from the element-wise bound whenever it
/// certifies that step: the same motion bit for bit as a solid whose every re-estimate is a
/// Lanczos one (the estimate never touches the state; a required step just below the initial
/// Lanczos step, which the bound cannot certify, gives that solid), a stable step between the
/// required one and the Lanczos estimate, no Lanczos re-estimate; bad input is a typed error.
#[test]
fn a_required_step_the_element_bound_certifies_skips_lanczos_and_keeps_the_motion() {
    use hydrofrac_coupling::{FaceLoads, SolidModel};
    let s = scene_a();
    let h = 2.6e-5; // the FEM step of the lattice scenes (2 lattice steps at τ = 0.6)
    let lanczos = KgdScene::new(&s).unwrap().into_solid();
    let lanczos0 = lanczos.stable_time_step();
    let mut lanczos = lanczos.with_required_step(0.99 * lanczos0).unwrap();
    let mut bound = KgdScene::new(&s)
        .unwrap()
        .into_solid()
        .with_required_step(h)
        .unwrap();
    // the crack's faces pressed apart at the breakdown pressure: the tips insert
    let press = |b: &hydrofrac_coupling::SolidBoundary| {
        let mut seg = FaceLoads::zeros_like(b);
        let c = &mut seg.cracks[0];
        for k in 0..c.upper.len() {
            let nu = b.cracks[0].upper.segment_left_normal(k);
            let nl = b.cracks[0].lower.segment_left_normal(k);
            c.upper[k] = [25e3 * nu[0], 25e3 * nu[1]];
            c.lower[k] = [-25e3 * nl[0], -25e3 * nl[1]];
        }
        seg
    };
    let n0 = bound.model().mesh().num_cohesives();
    for solid in [&mut lanczos, &mut bound] {
        for _ in 0..400 {
            solid.apply_loads(&press(&solid.boundary())).unwrap();
            solid.advance(h).unwrap();
        }
    }
    assert!(bound.model().mesh().num_cohesives() > n0, "no insertion");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(lanczos.model().displacement()),
        bits(bound.model().displacement())
    );
    // the bound could not certify 0.99 of the Lanczos step: every re-estimate by Lanczos
    assert!(lanczos.step_estimates() > 1 && lanczos.bound_certified_estimates() == 0);
    assert!(bound.step_estimates() == 1 && bound.bound_certified_estimates() > 0);
    let (dl, db) = (lanczos.stable_time_step(), bound.stable_time_step());
    assert!(h <= db && db <= dl, "{h:e} ≤ {db:e} ≤ {dl:e}");
    for (solid, bad) in [(lanczos, 0.0), (bound, f64::NAN)] {
        assert!(matches!(
            solid.with_required_step(bad),
            Err(hydrofrac_coupling::fem::FemAdapterError::Fem(
                hydrofrac_fem::FemError::NonPositive {
                    field: "required_step",
                    ..
                }
            ))
        ));
    }
}
