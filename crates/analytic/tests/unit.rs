//! Unit tests of hydrofrac-analytic: special functions, closed-form elastic pairs, Sneddon,
//! shut-in, channel flows, Dontsov, the M-vertex series and input validation.
use hydrofrac_analytic::special::{beta, gamma, gauss_legendre, hyp2f1, tanh_sinh};
use hydrofrac_analytic::*;
use std::f64::consts::PI;

#[test]
fn zero_modulus_is_rejected() {
    assert!(matches!(
        sneddon_centre_opening(1e6, 1.0, 0.0),
        Err(AnalyticError::NotPositive {
            field: "e_prime",
            ..
        })
    ));
}

#[test]
fn gamma_and_hypergeometric_match_known_values() {
    // Γ(1/2) = √π, Γ(5) = 24, Γ(−1/2) = −2√π: exact values, 1e-13 relative.
    assert!((gamma(0.5) - PI.sqrt()).abs() < 1e-14);
    assert!((gamma(5.0) - 24.0).abs() < 1e-12);
    assert!((gamma(-0.5) + 2.0 * PI.sqrt()).abs() < 1e-13);
    // ₂F₁(1,1;2;z) = −ln(1−z)/z on both sides of the 1−z switch (c−a−b = 0 is integer there,
    // so use ₂F₁(½,1;3/2;z²) = artanh(z)/z instead, c−a−b = 0 too) → use (a,b,c) = (1/3, 1, 1/2+…):
    // ₂F₁(a, b; b; z) = (1−z)^{−a}, c − a − b = −a non-integer.
    for &z in &[0.1, 0.4, 0.6, 0.9, 0.999] {
        let f = hyp2f1(0.3, 1.7, 1.7, z);
        assert!((f - (1.0 - z).powf(-0.3)).abs() < 1e-12 * f, "z = {z}");
    }
    // Gauss sum at z = 1: ₂F₁(a,b;c;1) = Γ(c)Γ(c−a−b)/(Γ(c−a)Γ(c−b)).
    let (a, b, c) = (0.2, 0.3, 1.7);
    let gs = gamma(c) * gamma(c - a - b) / (gamma(c - a) * gamma(c - b));
    assert!((hyp2f1(a, b, c, 1.0) - gs).abs() < 1e-12);
    assert!((beta(0.5, 0.5) - PI).abs() < 1e-13);
}

#[test]
fn quadratures_integrate_singular_and_smooth_functions() {
    // ∫₀¹ x^{−1/3} dx = 3/2 (end-point singularity), tolerance near f64 precision.
    let (v, _) = tanh_sinh(|x| x.powf(-1.0 / 3.0), 0.0, 1.0, 1e-14);
    assert!((v - 1.5).abs() < 1e-12);
    let (x, w) = gauss_legendre(10);
    let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(18)).sum();
    assert!((s - 2.0 / 19.0).abs() < 1e-14);
}

/// Independent elastic pressure: Π(ξ0) = (1/4π) PV∫ f(s)/(ξ0 − s) ds with f = Ω̄′, by
/// singularity subtraction and tanh–sinh on both sides of ξ0.
fn hilbert_pressure(f: &dyn Fn(f64) -> f64, x0: f64) -> f64 {
    // All slopes are odd and bounded at 0 (x ln x → 0).
    let f = |s: f64| if s == 0.0 { 0.0 } else { f(s) };
    let f0 = f(x0);
    let g = |s: f64| (f(s) - f0) / (x0 - s);
    // Split also at 0, where the inlet and Garagash slopes have an x ln|x| kink.
    let mut cuts = vec![-1.0, x0, 1.0];
    if x0 != 0.0 {
        cuts.insert(1, 0.0);
    }
    let mut sum = 0.0;
    for w in cuts.windows(2) {
        sum += tanh_sinh(g, w[0], w[1], 1e-13).0;
    }
    (sum + f0 * ((1.0 + x0) / (1.0 - x0)).ln()) / (4.0 * PI)
}

/// Ω̄′(ξ) of a basis term, written independently of the crate.
type Slope = Box<dyn Fn(f64) -> f64>;

#[test]
fn basis_pressures_match_independent_hilbert_transform() {
    let c = 5.0 / 6.0 - std::f64::consts::LN_2;
    let slopes: Vec<(BasisTerm, Slope)> = vec![
        (
            BasisTerm::Inlet,
            Box::new(|x: f64| {
                let s = (1.0 - x * x).sqrt();
                // ln((1 − s)/(1 + s)) with 1 − s = x²/(1 + s) (no cancellation near x = 0).
                4.0 * x * (x * x / ((1.0 + s) * (1.0 + s))).ln()
            }),
        ),
        (
            BasisTerm::Power(2.0 / 3.0),
            Box::new(|x: f64| -4.0 / 3.0 * x * (1.0 - x * x).powf(-1.0 / 3.0)),
        ),
        (
            BasisTerm::Power(5.0 / 3.0),
            Box::new(|x: f64| -10.0 / 3.0 * x * (1.0 - x * x).powf(2.0 / 3.0)),
        ),
        (
            BasisTerm::Power(8.0 / 3.0),
            Box::new(|x: f64| -16.0 / 3.0 * x * (1.0 - x * x).powf(5.0 / 3.0)),
        ),
        (
            BasisTerm::Garagash,
            Box::new(move |x: f64| {
                let s = (1.0 - x * x).sqrt();
                -4.0 * x.asin() + x / s * (c - 1.0 + 3.0 * x.abs().ln())
            }),
        ),
        (
            BasisTerm::Mode(7),
            Box::new(|x: f64| {
                let t = x.acos();
                -7.0 * (7.0 * t).cos() / t.sin()
            }),
        ),
    ];
    for (term, slope) in &slopes {
        for &x0 in &[0.0, 0.2, 0.55, 0.8, 0.97] {
            let reference = hilbert_pressure(slope.as_ref(), x0);
            let (_, p) = term.eval(x0).unwrap();
            // The quadrature only sees the slope up to ≈ 1e-16 from the ends, losing
            // ∫₀^{1e-16} ρ^{−1/2} dρ ≈ 2e-8 for the √-singular slopes: 1e-7 is above that and
            // far below any effect on the KGD constants (≥ 1e-6).
            assert!(
                (p - reference).abs() < 1e-7 * (1.0 + reference.abs()),
                "{term:?} at {x0}: closed form {p}, quadrature {reference}"
            );
        }
    }
}

#[test]
fn sneddon_volume_is_integral_of_opening_and_shut_in_is_consistent() {
    let (p, a, e) = (2e6, 0.3, 5e9);
    let (v, _) = tanh_sinh(|x| sneddon_opening(p, a, e, x).unwrap(), -a, a, 1e-14);
    assert!((v - sneddon_volume(p, a, e).unwrap()).abs() < 1e-12 * v);
    // Shut-in: the arrested crack has K_I = K_Ic and holds the volume it was given.
    let k_ic = 3e5;
    let s = shut_in_arrest(v, e, k_ic).unwrap();
    assert!((sneddon_volume(s.pressure, s.length, e).unwrap() - v).abs() < 1e-12 * v);
    assert!((sneddon_stress_intensity(s.pressure, s.length).unwrap() - k_ic).abs() < 1e-9 * k_ic);
    assert!(matches!(
        shut_in_arrest(-1.0, e, k_ic),
        Err(AnalyticError::NotPositive {
            field: "volume",
            ..
        })
    ));
}

#[test]
fn channel_profiles_integrate_to_their_fluxes() {
    let (w, g, mu, u) = (1e-3, -2e3, 1e-3, 0.01);
    let (q, _) = tanh_sinh(|y| poiseuille_velocity(y, w, g, mu).unwrap(), 0.0, w, 1e-14);
    assert!((q - cubic_law_flux(w, g, mu).unwrap()).abs() < 1e-12 * q.abs());
    let (qc, _) = tanh_sinh(|y| couette_velocity(y, w, u).unwrap(), 0.0, w, 1e-14);
    assert!((qc - couette_flux(w, u).unwrap()).abs() < 1e-14);
    // Linear slot: closed form vs piecewise vs function quadrature.
    let (w0, w1, l, dp) = (1e-3, 3e-4, 0.05, 1e3);
    let q1 = slot_flux_linear(w0, w1, l, dp, mu).unwrap();
    let q2 = slot_flux(&[0.0, l], &[w0, w1], dp, mu).unwrap();
    let q3 = slot_flux_fn(|x| w0 + (w1 - w0) * x / l, l, dp, mu, 64).unwrap();
    assert!((q1 - q2).abs() < 1e-13 * q1 && (q1 - q3).abs() < 1e-10 * q1);
    // Uniform slot reduces to the cubic law with dp/dx = −Δp/L.
    let qu = slot_flux_linear(w0, w0, l, dp, mu).unwrap();
    assert!((qu - cubic_law_flux(w0, -dp / l, mu).unwrap()).abs() < 1e-13 * qu);
    assert!(matches!(
        slot_flux(&[0.0], &[w0, w1], dp, mu),
        Err(AnalyticError::LengthMismatch { .. })
    ));
    assert!(slot_flux_fn(|_| -1.0, l, dp, mu, 4).is_err());
}

#[test]
fn dontsov_reproduces_his_vertex_constants() {
    // kgd.md §5.2: at K = 0 the closed form gives 0.6159 and 1.1265 (Dontsov's vertex file).
    let d = dontsov(0.0).unwrap();
    assert!(
        (d.gamma - 0.6159).abs() < 5e-5 && (d.omega0 - 1.1265).abs() < 5e-5,
        "{d:?}"
    );
    // Large K: the closed form tends to the K-vertex (γ_m K^{2/3} → 0.9324).
    let d = dontsov(50.0).unwrap();
    assert!(
        (d.gamma * 50f64.powf(2.0 / 3.0) - K_VERTEX_GAMMA).abs() < 1e-3,
        "{d:?}"
    );
    assert!(dontsov(-1.0).is_err());
}

#[test]
fn m_vertex_series_matches_its_published_values() {
    // kgd.md §2: the 7-term series gives Ω(0) = 1.1233, Π(0) = 0.5443 (γ = 0.61524).
    let m = MVertexSeries::new();
    assert!((m.omega(0.0).unwrap() - 1.1233).abs() < 1e-4);
    assert!((m.pi(0.0).unwrap() - 0.5443).abs() < 1e-4);
    assert!(m.pi(1.0).is_err());
}

#[test]
fn k_vertex_constants_follow_from_sneddon_and_lefm() {
    // K = p√(πℓ)·… : uniform p with K_I = K_Ic and volume Q0 t (kgd.md §3 derivation).
    let p = KgdParams::new(5e9, 0.2, 1e-3, 1e6, 1e-4).unwrap();
    let t = 10.0;
    let kv = p.k_vertex(t).unwrap();
    let k_ic = p.k_ic();
    assert!((kv.pressure * (PI * kv.length).sqrt() - k_ic).abs() < 1e-9 * k_ic);
    let v = sneddon_volume(kv.pressure, kv.length, p.e_prime).unwrap();
    assert!((v - p.q0 * t).abs() < 1e-9 * v);
    let w0 = sneddon_centre_opening(kv.pressure, kv.length, p.e_prime).unwrap();
    assert!((w0 - kv.opening).abs() < 1e-9 * w0);
}

#[test]
fn kgd_params_scalings_and_errors() {
    // kgd.md §6: E = 5 GPa, ν = 0.2, μ = 1.5e-3, Q0 = 7.6e-5, G_c = 1 → K = 0.3474.
    let p = KgdParams::from_fracture_energy(5e9, 0.2, 1.5e-3, 1.0, 7.6e-5).unwrap();
    assert!((p.toughness() - 0.3474).abs() < 1e-4);
    let p20 = KgdParams::from_fracture_energy(5e9, 0.2, 1.5e-3, 20.0, 7.6e-5).unwrap();
    assert!((p20.toughness() - 1.5535).abs() < 1e-4);
    // L_k/L_m = K^{−2/3} (kgd.md §1 conversions).
    let (m, k) = (
        p20.viscosity_scales(2.0).unwrap(),
        p20.toughness_scales(2.0).unwrap(),
    );
    let kk = p20.toughness();
    assert!((k.length / m.length - kk.powf(-2.0 / 3.0)).abs() < 1e-12);
    assert!((k.opening / m.opening - kk.powf(2.0 / 3.0)).abs() < 1e-12);
    assert!((k.pressure / m.pressure - kk.powf(4.0 / 3.0)).abs() < 1e-12);
    assert!(matches!(
        KgdParams::new(5e9, 0.5, 1e-3, 1.0, 1e-4),
        Err(AnalyticError::OutOfRange {
            field: "poisson",
            ..
        })
    ));
    assert!(matches!(
        p.viscosity_scales(0.0),
        Err(AnalyticError::NotPositive { field: "t", .. })
    ));
    assert!(UniversalKgd::solve(f64::NAN).is_err());
    assert!(UniversalKgd::solve(-1.0).is_err());
    assert!(
        UniversalSolver::new(UniversalOptions {
            modes: 2,
            ..Default::default()
        })
        .is_err()
    );
}

#[test]
fn tip_eigen_exponent_matches_garagash_detournay() {
    // kgd.md §3 quotes h = 0.13867 for the small-toughness correction (1 − ξ²)^h.
    assert!((tip_eigen_exponent() - 0.13867).abs() < 1e-5);
}

/// The memoised solve (two threads asking for the same K at once, then a third call) returns
/// the very solution a fresh solve computes: γ, Ω(0), Π(0) and the profile bit for bit.
#[test]
fn memoised_solve_equals_a_fresh_solve_on_any_thread() {
    let k = 2.75;
    let fresh = UniversalKgd::solve_uncached(k).unwrap();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| UniversalKgd::solve(k).unwrap());
        let b = s.spawn(|| UniversalKgd::solve(k).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let c = UniversalKgd::solve(k).unwrap();
    let bits = |s: &UniversalKgd| {
        let p = s.point(0.5).unwrap();
        [s.gamma(), s.omega0(), s.pi0(), p.omega, p.pi].map(f64::to_bits)
    };
    for s in [&a, &b, &c] {
        assert_eq!(bits(s), bits(&fresh));
    }
}
