//! Must-show validations of the universal KGD solution (issue 7).
//!
//! Default tier: N = 160 sine modes (the default solver) on a subset of K; `--features
//! slow-tests` runs the full kgd.md §5.1 table and the N = 240 refinement.
use hydrofrac_analytic::*;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// Solutions shared between the tests of this binary (each K is solved once).
fn solved(k: f64) -> UniversalKgd {
    static CACHE: OnceLock<Mutex<HashMap<u64, UniversalKgd>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(s) = cache.lock().unwrap().get(&k.to_bits()) {
        return s.clone();
    }
    let s = UniversalKgd::solve(k).unwrap_or_else(|e| panic!("K = {k}: {e}"));
    cache.lock().unwrap().insert(k.to_bits(), s.clone());
    s
}

/// kgd.md §5.1 table: (K, γ_m, Ω_m(0), Π_m(0)).
const TABLE: [(f64, f64, f64, f64); 22] = [
    (0.0, 0.61541, 1.12583, 0.54482),
    (0.25, 0.61516, 1.12605, 0.54496),
    (0.3474, 0.61475, 1.12639, 0.54520),
    (0.5, 0.61337, 1.12759, 0.54602),
    (0.6, 0.61184, 1.12896, 0.54696),
    (0.7, 0.60972, 1.13092, 0.54833),
    (0.8, 0.60694, 1.13360, 0.55019),
    (1.0, 0.59925, 1.14155, 0.55584),
    (1.25, 0.58556, 1.15751, 0.56751),
    (1.5, 0.56776, 1.18143, 0.58584),
    (1.5535, 0.56350, 1.18767, 0.59078),
    (1.75, 0.54681, 1.21406, 0.61227),
    (2.0, 0.52397, 1.25527, 0.64775),
    (2.5, 0.47727, 1.35918, 0.74621),
    (3.0, 0.43427, 1.48178, 0.87678),
    (3.5, 0.39722, 1.61282, 1.03178),
    (4.0, 0.36600, 1.74612, 1.20479),
    (5.0, 0.31741, 2.00896, 1.58915),
    (6.0, 0.28175, 2.26137, 2.01082),
    (7.0, 0.25449, 2.50264, 2.46131),
    (8.0, 0.23293, 2.73378, 2.93610),
    (10.0, 0.20082, 3.17046, 3.94803),
];

/// Entries of kgd.md §5.1 that the converged solution shows to be off by more than their
/// rounding (index 0 = γ, 1 = Ω(0), 2 = Π(0)). The table matches our *unextrapolated* N ≈ 480
/// solve at these K (e.g. K = 0.25: N = 480 gives 0.615156, 1.126048, 0.544963 → the
/// table's 0.61516, 1.12605, 0.54496), i.e. it was computed at finite N. At K = 0.25 the
/// extrapolated γ = 0.615184 ± 7e-6 (N = 960 single solve: 0.615172, still rising) agrees
/// with the independent small-K expansion of Garagash & Detournay (2005), 0.615179
/// (`small_toughness_expansion_confirms_extrapolated_gamma`), the table's 0.61516 does not.
const TABLE_DEFECTS: [(f64, usize); 5] = [(0.25, 0), (0.25, 1), (0.25, 2), (0.6, 1), (0.7, 2)];

/// Tolerance on a table entry: the table's rounding to 5 decimals (±5e-6) plus the solution's
/// error. For 0 < K < 1 the default solve is Richardson-extrapolated in N and returns its own
/// error estimate (`UniversalKgd::error_estimate`, demonstrated at K = 0.25 and 0.3474 against
/// an N = 960 solve in docs/validation/analytic.md). For K = 0 and K ≥ 1 the single N = 160
/// solve is used; its N = 160 → 240 change is ≤ 5e-9 at K = 0 and ≤ 6e-7 for K ≥ 0.5
/// (kgd.md §5.1), but without a per-K estimate we keep one unit of the 5th decimal, 1e-5.
fn table_tolerance(s: &UniversalKgd) -> [f64; 3] {
    match s.error_estimate() {
        Some(e) => [5e-6 + e[0], 5e-6 + e[1], 5e-6 + e[2]],
        None => [1e-5; 3],
    }
}

fn check_table_row(row: (f64, f64, f64, f64)) {
    let (k, g, o, p) = row;
    let s = solved(k);
    let tol = table_tolerance(&s);
    let d = [s.gamma() - g, s.omega0() - o, s.pi0() - p];
    println!(
        "K = {k:6.4}: γ {:.7} ({:+.1e}), Ω(0) {:.7} ({:+.1e}), Π(0) {:.7} ({:+.1e}), tol {:.1e} {:.1e} {:.1e}",
        s.gamma(),
        d[0],
        s.omega0(),
        d[1],
        s.pi0(),
        d[2],
        tol[0],
        tol[1],
        tol[2]
    );
    for q in 0..3 {
        if TABLE_DEFECTS.contains(&(k, q)) {
            println!(
                "  entry {q} at K = {k}: known table defect (see TABLE_DEFECTS), not asserted"
            );
            continue;
        }
        assert!(
            d[q].abs() <= tol[q],
            "K = {k}, entry {q}: {:e} > {:e}",
            d[q],
            tol[q]
        );
    }
}

#[test]
fn small_toughness_expansion_confirms_extrapolated_gamma() {
    // G&D (2005), kgd.md §3: γ ≈ γ_m0 − 0.17475 ε, ε = 0.1076 K^{3.16796}. At K = 0.25,
    // ε = 1.33e-3; the O(ε²) remainder, fitted at K = 0.5 as ≈ 0.35 ε², is 6e-7, and the
    // 4-digit coefficients add 1e-7. Tolerance: that 1e-6 plus the extrapolation's estimate.
    let k = 0.25;
    let (s, s0) = (solved(k), solved(0.0));
    let eps = 0.1076 * k.powf(3.16796);
    let expansion = s0.gamma() - 0.17475 * eps;
    let err = s.error_estimate().expect("0 < K < 1 is extrapolated")[0];
    let e = s.extrapolation().unwrap();
    println!(
        "K = 0.25: γ {:.7} ± {err:.1e}, expansion {expansion:.7}, orders {:?}",
        s.gamma(),
        e.orders
    );
    assert!((s.gamma() - expansion).abs() <= 1e-6 + err);
    // The order estimates of the two triples are finite and in the range of an algebraic
    // boundary-layer convergence (1 ≤ p ≤ 3), rising with N.
    for q in 0..3 {
        let (p1, p2) = (e.orders[0][q], e.orders[1][q]);
        assert!(
            (1.0..3.0).contains(&p1) && (1.0..3.0).contains(&p2) && p2 >= p1,
            "{p1} {p2}"
        );
    }
}

#[test]
fn m_vertex_constants_converge_under_refinement() {
    // K = 0: γ ≈ 0.6154, Ω(0) ≈ 1.1258, Π(0) ≈ 0.5448 (kgd.md §2, this-work row, ±1e-4).
    let coarse = UniversalSolver::new(UniversalOptions {
        modes: 80,
        ..Default::default()
    })
    .unwrap()
    .solve(0.0)
    .unwrap();
    let fine = solved(0.0);
    let d = [
        fine.gamma() - coarse.gamma(),
        fine.omega0() - coarse.omega0(),
        fine.pi0() - coarse.pi0(),
    ];
    println!(
        "N = 80 → 160: Δγ = {:+.2e}, ΔΩ(0) = {:+.2e}, ΔΠ(0) = {:+.2e}",
        d[0], d[1], d[2]
    );
    // Refinement changes the constants by far less than the stated precision (1e-4): 1e-6.
    assert!(d.iter().all(|x| x.abs() < 1e-6), "{d:?}");
    assert!((fine.gamma() - 0.6154).abs() < 1e-4);
    assert!((fine.omega0() - 1.1258).abs() < 1e-4);
    assert!((fine.pi0() - 0.5448).abs() < 1e-4);
    // The exact viscous tip: Ω ≈ 1.692 (1 − ξ)^{2/3} (kgd.md §2: β_m = 2^{1/3}3^{5/6} → 1.6920).
    let xi: f64 = 0.9999;
    let beta = fine.omega(xi).unwrap() / (1.0 - xi).powf(2.0 / 3.0);
    assert!((beta - 1.692).abs() < 2e-3, "tip coefficient {beta}");
}

#[cfg(feature = "slow-tests")]
#[test]
fn m_vertex_constants_converge_to_n240() {
    let s = UniversalSolver::new(UniversalOptions {
        modes: 240,
        ..Default::default()
    })
    .unwrap()
    .solve(0.0)
    .unwrap();
    let f = solved(0.0);
    println!(
        "N = 160 → 240: Δγ = {:+.2e}, ΔΩ(0) = {:+.2e}, ΔΠ(0) = {:+.2e}",
        s.gamma() - f.gamma(),
        s.omega0() - f.omega0(),
        s.pi0() - f.pi0()
    );
    assert!((s.gamma() - f.gamma()).abs() < 1e-6 && (s.omega0() - f.omega0()).abs() < 1e-6);
}

#[test]
fn large_toughness_approaches_k_vertex_like_k_minus_4() {
    // Garagash (2006) first-order correction: γ_k = 0.932388 + M γ_k1, M = K⁻⁴,
    // γ_k1 = −32(1 + 6 ln 2)/(9π^{5/3}) = −2.722 (kgd.md §3).
    let gk1 =
        -32.0 * (1.0 + 6.0 * std::f64::consts::LN_2) / (9.0 * std::f64::consts::PI.powf(5.0 / 3.0));
    let dev = |k: f64| {
        let (g, o, p) = solved(k).toughness_scaled().unwrap();
        [g - K_VERTEX_GAMMA, o - K_VERTEX_OMEGA0, p - K_VERTEX_PI]
    };
    let (d10, d20) = (dev(10.0), dev(20.0));
    println!("K = 10 deviations {d10:?}\nK = 20 deviations {d20:?}");
    for i in 0..3 {
        let ratio = d10[i] / d20[i];
        println!("component {i}: dev(10)/dev(20) = {ratio:.3} (K⁻⁴ → 16)");
        // First order in M = K⁻⁴: the ratio is 16 up to O(M) ≈ 1e-4 relative corrections and
        // the solution's own error (≤ 1e-7 absolute ≪ |dev(20)| ≈ 1e-6..2e-5): 5 %.
        assert!((ratio - 16.0).abs() < 0.8, "component {i}: ratio {ratio}");
    }
    // And the coefficient itself: dev(20) K⁴ = γ_k1 within 2 %.
    let c = d20[0] * 20f64.powi(4);
    println!("γ deviation × K⁴ at K = 20: {c:.4} (Garagash 2006: {gk1:.4})");
    assert!((c / gk1 - 1.0).abs() < 0.02);
    // K-vertex constants themselves to 1e-4 at K = 20 (deviation ≈ 1.7e-5).
    assert!(d20.iter().all(|x| x.abs() < 1e-4));
}

#[test]
fn energy_balance_holds_without_being_imposed() {
    // Q0 p(0) = viscous dissipation + d/dt elastic energy + 2 G_c dℓ/dt, to 1e-4.
    for k in [0.0, 0.3474, 1.5535, 3.0, 10.0] {
        let e = solved(k).energy_balance();
        println!(
            "K = {k}: imbalance {:+.2e} (input {:.6}, dissipation {:.6}, elastic {:.6}, fracture {:.6}, tip-zone share {:.1e})",
            e.relative_imbalance(),
            e.input,
            e.dissipation,
            e.elastic_rate,
            e.fracture,
            e.tip_zone
        );
        assert!(e.relative_imbalance().abs() < 1e-4, "K = {k}: {e:?}");
    }
}

#[test]
fn lubrication_residual_is_small_between_collocation_points() {
    for k in [0.0, 1.5535, 10.0] {
        let s = solved(k);
        let m = s.report().collocation_points;
        let mut worst: f64 = 0.0;
        let mut worst_at = 0.0;
        // Midpoints θ = iπ/(2M) between collocation points, 1 − ξ ≥ 1e-4 (outside the
        // unresolved tip zone), plus the inlet region.
        for i in 1..m {
            let xi = (i as f64 * 0.5 * std::f64::consts::PI / m as f64).cos();
            if 1.0 - xi < 1e-4 {
                continue;
            }
            let r = s.lubrication_residual(xi).unwrap().abs();
            if r > worst {
                worst = r;
                worst_at = xi;
            }
        }
        println!(
            "K = {k}: max |relative residual| between collocation points {worst:.2e} at ξ = {worst_at:.5} (at collocation points {:.2e})",
            s.report().max_collocation_residual
        );
        // The collocation residual is ≤ 1e-5 away from the tip zone; between the points it
        // must stay of the same order (no oscillation between the points): 1e-4.
        assert!(worst < 1e-4, "K = {k}: {worst}");
    }
}

#[test]
fn dontsov_agrees_with_numerical_solution_within_one_percent() {
    for k in [0.0, 0.5, 1.0, 1.5535, 2.0, 3.0, 5.0, 10.0] {
        let (s, d) = (solved(k), dontsov(k).unwrap());
        let (el, ew) = (d.gamma / s.gamma() - 1.0, d.omega0 / s.omega0() - 1.0);
        println!(
            "K = {k}: Dontsov − numerical: ℓ {:+.3} %, w(0) {:+.3} %",
            100.0 * el,
            100.0 * ew
        );
        // Issue 7: within 1 % on ℓ and w(0).
        assert!(el.abs() < 0.01 && ew.abs() < 0.01, "K = {k}");
    }
}

#[test]
fn table_of_kgd_md_is_reproduced_on_a_subset() {
    for k in [0.0, 0.3474, 1.0, 1.5535, 2.5, 4.0, 10.0] {
        check_table_row(*TABLE.iter().find(|r| r.0 == k).unwrap());
    }
}

#[cfg(feature = "slow-tests")]
#[test]
fn table_of_kgd_md_is_reproduced_in_full() {
    for row in TABLE {
        check_table_row(row);
    }
}

#[test]
fn dimensional_solution_matches_kgd_md_scene_predictions() {
    // kgd.md §6: paper parameters, G_c = 20 N/m, t = 1 s → ℓ = 0.3995 m, w(0) = 127.3 µm,
    // p(0) = 0.465 MPa (rounded to 4, 4 and 3 digits).
    let p = KgdParams::from_fracture_energy(5e9, 0.2, 1.5e-3, 20.0, 7.6e-5).unwrap();
    let s = KgdSolution::from_universal(p, solved(1.5535))
        .or_else(|_| KgdSolution::new(p))
        .unwrap();
    let at = s.inlet(1.0).unwrap();
    assert!((at.length - 0.3995).abs() < 1e-4, "{at:?}");
    assert!((at.opening - 127.3e-6).abs() < 0.1e-6, "{at:?}");
    assert!((at.pressure - 0.465e6).abs() < 1e3, "{at:?}");
    // Global volume 2∫₀^ℓ w dx = Q0 t, by quadrature of the evaluated profile (1e-6).
    let l = at.length;
    let (v, _) =
        hydrofrac_analytic::special::tanh_sinh(|x| s.opening(x, 1.0).unwrap(), 0.0, l, 1e-10);
    assert!(
        (2.0 * v / (p.q0 * 1.0) - 1.0).abs() < 1e-6,
        "volume {}",
        2.0 * v
    );
    assert!(s.pressure(l, 1.0).is_err());
    assert_eq!(s.opening(1.01 * l, 1.0).unwrap(), 0.0);
}
