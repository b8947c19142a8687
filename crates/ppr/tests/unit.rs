//! Unit tests of the PPR law: validation, closed forms, published numbers, insertion, contact.
use hydrofrac_ppr::{PprError, PprLaw, PprParameters, extrinsic_final_opening};

fn seed(phi: f64) -> PprLaw {
    PprLaw::new(PprParameters::extrinsic(phi, phi, 1e6, 1e6, 2.0, 2.0)).unwrap()
}

#[test]
fn negative_fracture_energy_is_a_typed_error() {
    assert!(matches!(
        extrinsic_final_opening(-1.0, 1e6, 2.0),
        Err(PprError::FractureEnergy { field: "phi_n", .. })
    ));
}

#[test]
fn every_invalid_field_is_a_typed_error_naming_field_and_bound() {
    let ok = PprParameters::intrinsic(100.0, 200.0, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2);
    assert!(PprLaw::new(ok).is_ok());
    let cases: Vec<(PprParameters, PprError)> = vec![
        (
            PprParameters { phi_n: 0.0, ..ok },
            PprError::FractureEnergy {
                field: "phi_n",
                value: 0.0,
            },
        ),
        (
            PprParameters { phi_t: -1.0, ..ok },
            PprError::FractureEnergy {
                field: "phi_t",
                value: -1.0,
            },
        ),
        (
            PprParameters {
                sigma_max: 0.0,
                ..ok
            },
            PprError::Strength {
                field: "sigma_max",
                value: 0.0,
            },
        ),
        (
            PprParameters {
                tau_max: f64::INFINITY,
                ..ok
            },
            PprError::Strength {
                field: "tau_max",
                value: f64::INFINITY,
            },
        ),
        (
            PprParameters { alpha: 1.0, ..ok },
            PprError::Shape {
                field: "alpha",
                value: 1.0,
            },
        ),
        (
            PprParameters { beta: 0.5, ..ok },
            PprError::Shape {
                field: "beta",
                value: 0.5,
            },
        ),
        (
            PprParameters {
                lambda_n: 0.6,
                ..ok
            },
            PprError::SlopeIndicator {
                field: "lambda_n",
                value: 0.6,
                upper: 1.0 / 3f64.sqrt(),
            },
        ),
        (
            PprParameters {
                lambda_t: -0.1,
                ..ok
            },
            PprError::SlopeIndicator {
                field: "lambda_t",
                value: -0.1,
                upper: 1.0 / 1.3f64.sqrt(),
            },
        ),
        // One indicator zero, the other not: neither extrinsic nor intrinsic.
        (
            PprParameters {
                lambda_n: 0.0,
                ..ok
            },
            PprError::SlopeIndicator {
                field: "lambda_n",
                value: 0.0,
                upper: 1.0 / 3f64.sqrt(),
            },
        ),
    ];
    for (p, e) in cases {
        assert_eq!(PprLaw::new(p).unwrap_err(), e, "{p:?}");
    }
    // NaN fields are rejected (NaN ≠ NaN, so compare the variant and field).
    let e = PprLaw::new(PprParameters {
        alpha: f64::NAN,
        ..ok
    })
    .unwrap_err();
    assert!(matches!(e, PprError::Shape { field: "alpha", .. }));
    let e = PprLaw::new(PprParameters {
        lambda_t: f64::NAN,
        ..ok
    })
    .unwrap_err();
    assert!(matches!(
        e,
        PprError::SlopeIndicator {
            field: "lambda_t",
            ..
        }
    ));
    // Settings.
    let law = PprLaw::new(ok).unwrap();
    assert!(matches!(
        law.clone().with_contact_penalty(-1.0),
        Err(PprError::Stiffness {
            field: "contact_penalty",
            ..
        })
    ));
    assert!(matches!(
        law.clone().with_secant_cap(1e12, f64::NAN),
        Err(PprError::Stiffness {
            field: "secant_cap_t",
            ..
        })
    ));
    assert!(matches!(
        law.with_strengths(-1.0, 1e6),
        Err(PprError::Strength {
            field: "sigma_max",
            ..
        })
    ));
    // Valid but extreme: δ underflows.
    let e = PprLaw::new(PprParameters::extrinsic(
        1e-300, 1e-300, 1e300, 1e300, 2.0, 2.0,
    ))
    .unwrap_err();
    assert!(matches!(e, PprError::Derived { .. }), "{e:?}");
}

/// Seed Table 1 (σ = 1 MPa, α = 2): δ = αφ/σ = 2 µm (φ = 1 N/m) and 40 µm (φ = 20 N/m).
#[test]
fn seed_table_one_final_widths() {
    assert!((seed(1.0).delta_n() - 2e-6).abs() < 1e-20);
    assert!((seed(20.0).delta_n() - 4e-5).abs() < 1e-19);
    assert_eq!(seed(20.0).conjugate_delta_n(), seed(20.0).delta_n());
}

/// For α = β = 2, φn = φt the extrinsic law is Tn = σ(1−x)(1−y)², Tt = τ(1−y)(1−x)² sgn Δt
/// (reference note, §2) — an independent closed form.
#[test]
fn extrinsic_alpha_two_is_linear_softening() {
    let law = PprLaw::new(PprParameters::extrinsic(20.0, 20.0, 1e6, 2e6, 2.0, 2.0)).unwrap();
    let (dn, dt) = (law.delta_n(), law.delta_t());
    for &(x, y) in &[(0.1, 0.2), (0.5, 0.5), (0.9, 0.05), (0.0, 0.3)] {
        let r = law.evaluate(&law.initial_state(), x * dn, -y * dt);
        let tn = 1e6 * (1.0 - x) * (1.0f64 - y).powi(2);
        let tt = -2e6 * (1.0 - y) * (1.0f64 - x).powi(2);
        assert!((r.traction_n - tn).abs() < 1e-9 * 1e6, "{x} {y}");
        assert!((r.traction_t - tt).abs() < 1e-9 * 2e6, "{x} {y}");
    }
}

/// Ψ(0,0) = 0, Ψ(δn,0) = φn, Ψ(0,δt) = φt for all three energy orderings (the Γ convention).
#[test]
fn potential_takes_the_fracture_energies_at_the_final_widths() {
    for (pn, pt) in [(100.0, 200.0), (200.0, 100.0), (150.0, 150.0)] {
        for p in [
            PprParameters::intrinsic(pn, pt, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2),
            PprParameters::extrinsic(pn, pt, 40e6, 30e6, 3.0, 1.3),
        ] {
            let law = PprLaw::new(p).unwrap();
            assert!(law.potential(0.0, 0.0).abs() < 1e-12 * pn);
            assert!((law.potential(law.delta_n(), 0.0) - pn).abs() < 1e-12 * pn);
            assert!((law.potential(0.0, law.delta_t()) - pt).abs() < 1e-12 * pt);
        }
    }
}

/// Park–Paulino GUI set (b): σ = 40 MPa, τ = 30 MPa, φn = 100, φt = 200 N/m, β = 1.3,
/// λt = 0.2. The reference note (§1, (I8)/pitfalls) gives δ̄t = 0.439 δt, computed there with
/// 40-digit arithmetic (independently re-derived here: 0.439230).
#[test]
fn park_paulino_set_b_conjugate_width() {
    let law = PprLaw::new(PprParameters::intrinsic(
        100.0, 200.0, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2,
    ))
    .unwrap();
    let r = law.conjugate_delta_t() / law.delta_t();
    assert!((r - 0.439_230_271_7).abs() < 1e-9, "δ̄t/δt = {r}");
    // Tn vanishes for |Δt| ≥ 0.439 δt.
    let t = law.evaluate(
        &law.initial_state(),
        0.1 * law.delta_n(),
        0.44 * law.delta_t(),
    );
    assert_eq!(t.traction_n, 0.0);
}

/// Initial stiffness against the papers' form (I7) with the papers' Γ:
/// Kn0 = −(Γn/δn²)(m/α)^(m−1)(α+m)[Γt(n/β)^n + ⟨φt−φn⟩], and against the traction slope.
#[test]
fn initial_stiffness_matches_the_papers_formula() {
    let p = PprParameters::intrinsic(100.0, 200.0, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2);
    let law = PprLaw::new(p).unwrap();
    let (m, n, a, b) = (law.m(), law.n(), p.alpha, p.beta);
    let kn0 = -(law.gamma_n() / law.delta_n().powi(2))
        * (m / a).powf(m - 1.0)
        * (a + m)
        * (law.gamma_t() * (n / b).powf(n) + (p.phi_t - p.phi_n).max(0.0));
    let (k, _) = law.initial_stiffness().unwrap();
    assert!((k - kn0).abs() < 1e-10 * kn0, "{k} vs {kn0}");
    let r = law.evaluate(&law.initial_state(), 0.0, 0.0);
    assert!((r.tangent[(0, 0)] - kn0).abs() < 1e-10 * kn0);
    assert_eq!(law.contact_penalty(), k); // (I9) default contact penalty
    assert!(law.max_stiffness().0 >= k);
}

/// λ → 0: the intrinsic law tends to the extrinsic one with error O(λ) (reference note §2).
#[test]
fn intrinsic_tends_to_extrinsic_linearly_in_lambda() {
    let ext = PprLaw::new(PprParameters::extrinsic(100.0, 200.0, 40e6, 30e6, 3.0, 2.5)).unwrap();
    // Tn of a fresh law at one fixed separation (the extrinsic law's 0.3 δn, 0.2 δt).
    let (dn, dt) = (0.3 * ext.delta_n(), 0.2 * ext.delta_t());
    let tn = |law: &PprLaw| law.evaluate(&law.initial_state(), dn, dt).traction_n;
    let te = tn(&ext);
    let mut errs = vec![];
    for lam in [1e-2, 1e-3, 1e-4, 1e-5] {
        let law = PprLaw::new(PprParameters::intrinsic(
            100.0, 200.0, 40e6, 30e6, 3.0, 2.5, lam, lam,
        ))
        .unwrap();
        errs.push((tn(&law) - te).abs() / te);
    }
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (5.0..20.0).contains(&ratio),
            "error ratio per decade {ratio} ({errs:?})"
        );
    }
    assert!(errs[3] < 1e-3, "{errs:?}");
}

/// Right after insertion the unloading slope is the cap (not σ/Δmax → ∞) and within
/// `max_stiffness`; with the cap removed it is the 2012 secant.
#[test]
fn secant_cap_bounds_the_stiffness_after_insertion() {
    let law = seed(1.0);
    let (kn, _) = law.max_stiffness();
    let (cap, _) = law.secant_cap();
    assert_eq!(cap, 10.0 * 1e6 / law.delta_n());
    let s = law
        .evaluate(&law.initial_state(), 1e-12 * law.delta_n(), 0.0)
        .state;
    let u = law.evaluate(&s, 0.5e-12 * law.delta_n(), 0.0);
    assert_eq!(u.tangent[(0, 0)], cap);
    assert!(u.tangent[(0, 0)] <= kn);
    let raw = seed(1.0)
        .with_secant_cap(f64::INFINITY, f64::INFINITY)
        .unwrap();
    let env = raw.evaluate(&raw.initial_state(), 1e-12 * raw.delta_n(), 0.0);
    let u = raw.evaluate(&env.state, 0.5e-12 * raw.delta_n(), 0.0);
    let secant = env.traction_n / (1e-12 * raw.delta_n());
    assert!((u.tangent[(0, 0)] - secant).abs() < 1e-9 * secant);
}

/// A failed crack under compression closes with the penalty: Tn = Kc Δn, Dnn = Kc.
#[test]
fn contact_penalty_stays_active_after_complete_failure() {
    let law = seed(20.0).with_contact_penalty(5e13).unwrap();
    let s = law
        .evaluate(&law.initial_state(), 2.0 * law.delta_n(), 0.0)
        .state;
    assert!(s.is_failed());
    assert!((s.dissipated_energy() - 20.0).abs() < 1e-12);
    let c = law.evaluate(&s, -1e-9, 3e-5);
    assert_eq!(c.traction_n, -5e13 * 1e-9);
    assert_eq!(c.tangent[(0, 0)], 5e13);
    assert_eq!(c.traction_t, 0.0);
    assert!((c.reversible_energy - 0.5 * 5e13 * 1e-18).abs() < 1e-20);
}

/// Per-facet strengths keep φ and rescale δ = αφ/σ.
#[test]
fn per_instance_strengths_keep_the_fracture_energy() {
    let law = seed(20.0);
    let f = law.with_strengths(2e6, 0.5e6).unwrap();
    assert!((f.delta_n() - 0.5 * law.delta_n()).abs() < 1e-20);
    assert!((f.delta_t() - 2.0 * law.delta_t()).abs() < 1e-19);
    assert_eq!(f.parameters().phi_n, 20.0);
    let r = f.evaluate(&f.initial_state(), 0.0, 0.0);
    assert!((r.traction_n - 2e6).abs() < 1e-9 * 2e6);
    // Explicitly set contact penalties survive; default caps follow the new strength.
    let g = law
        .clone()
        .with_contact_penalty(1e13)
        .unwrap()
        .with_strengths(2e6, 1e6)
        .unwrap();
    assert_eq!(g.contact_penalty(), 1e13);
    assert_eq!(g.secant_cap().0, 10.0 * 2e6 / g.delta_n());
}

/// α < 2: the envelope tangent grows like (1−x)^(α−2) towards x = 1 but stays finite; at and
/// beyond x = 1 the mode has failed and the tangent is exactly 0.
#[test]
fn shape_below_two_tangent_is_finite_up_to_the_final_width() {
    let law = PprLaw::new(PprParameters::extrinsic(1.0, 1.0, 1e6, 1e6, 1.05, 1.05)).unwrap();
    let d = law.delta_n();
    let near = law.evaluate(&law.initial_state(), d * (1.0 - f64::EPSILON), 0.0);
    assert!(near.tangent[(0, 0)].is_finite() && near.tangent[(0, 0)] < 0.0);
    let at = law.evaluate(&law.initial_state(), d, 0.0);
    assert_eq!((at.traction_n, at.tangent[(0, 0)]), (0.0, 0.0));
    assert!(at.state.is_failed());
}

/// NaN separations are treated as 0, never propagated.
#[test]
fn nan_separations_do_not_propagate() {
    let law = seed(1.0);
    let r = law.evaluate(&law.initial_state(), f64::NAN, f64::NAN);
    assert_eq!(r.traction_n, 1e6);
    assert_eq!(r.traction_t, 0.0);
    assert!(r.reversible_energy.is_finite() && r.state.dissipated_energy() == 0.0);
}

/// Shear-triggered insertion with zero normal traction: Tn(0,0) = 0, and the normal traction
/// rises with the cap slope to the envelope; the part of φn before that is the documented
/// D1(Δ0) ≤ σ²/(2 Kcap).
#[test]
fn insertion_below_the_strength_forgoes_a_bounded_energy() {
    let law = seed(20.0);
    let s = law.state_at_insertion(0.0, 0.7e6);
    let r = law.evaluate(&s, 0.0, 0.0);
    assert_eq!(r.traction_n, 0.0);
    assert!((r.traction_t - 0.7e6).abs() < 1e-9 * 1e6);
    let f = law.evaluate(&s, 2.0 * law.delta_n(), 0.0).state;
    let lost = 20.0 - f.dissipated_energy();
    let bound = 1e6 * 1e6 / (2.0 * law.secant_cap().0);
    assert!(lost > 0.0 && lost <= bound, "lost {lost} bound {bound}");
}
