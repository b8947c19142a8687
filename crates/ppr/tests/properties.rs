//! Property tests of the PPR law over random valid parameter sets (see `common::params`).
//!
//! Each property compares the law with an independent reference: the potential Ψ (gradient),
//! the tractions themselves (tangent), the fracture energies φ (quadrature), the strengths
//! (peaks), symmetry, the defining equations of the cut-offs, the envelope (reloading), and
//! the work done along a path (energy balance).
mod common;

use common::{breakpoints, fd5, law, params, tanh_sinh, uncut_point};
use hydrofrac_ppr::PprState;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// Local length scale (normalised) for finite differences at x: distance to 0, 1, x̄, the
/// history maximum `hist` (if > x), divided by the shape exponent (derivatives of u^α scale
/// like α/u).
fn local_scale(x: f64, xbar: f64, hist: f64, shape: f64) -> f64 {
    let mut l = x.min(1.0 - x).min((xbar - x).abs());
    if hist > x {
        l = l.min(hist - x);
    }
    l / shape.max(1.0)
}

/// Failing cases are kept in `proptest-regressions/properties.txt` (crate directory).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/properties.txt",
        ))),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(1024))]

    /// |T − ∂Ψ/∂Δ| ≤ 1e-6 σmax (τmax), ∂Ψ/∂Δ by a 4th-order central difference of `potential`.
    /// The step is 1 % of the local length scale: truncation ≈ (0.01)^4 · 4 relative, rounding
    /// ≈ 1e-16 · 2 min(φ) / h; both are ≤ 1e-8 σ, far inside the 1e-6 σ bound of the issue.
    #[test]
    fn tractions_are_the_central_difference_gradient_of_the_potential(
        p in params(), ux in 0.0..1.0f64, uy in 0.0..1.0f64, neg in any::<bool>()
    ) {
        let law = law(p);
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        let (x, y) = uncut_point(&law, ux, uy, 1e-5);
        let sg = if neg { -1.0 } else { 1.0 };
        let (dn, dt) = (x * dn0, sg * y * dt0);
        let r = law.evaluate(&law.initial_state(), dn, dt);
        let hn = 1e-2 * local_scale(x, law.conjugate_delta_n() / dn0, 0.0, p.alpha) * dn0;
        let ht = 1e-2 * local_scale(y, law.conjugate_delta_t() / dt0, 0.0, p.beta) * dt0;
        let fdn = fd5(|d| law.potential(d, dt), dn, hn);
        let fdt = fd5(|d| law.potential(dn, d), dt, ht);
        prop_assert!((r.traction_n - fdn).abs() <= 1e-6 * p.sigma_max,
            "Tn = {} vs dΨ/dΔn = {} at x = {x}, y = {y}", r.traction_n, fdn);
        prop_assert!((r.traction_t - fdt).abs() <= 1e-6 * p.tau_max,
            "Tt = {} vs dΨ/dΔt = {} at x = {x}, y = {y}", r.traction_t, fdt);
    }

    /// D = ∂T/∂Δ (4th-order central differences of the tractions at the same input history),
    /// on the envelope and on the unloading lines. Tolerance per entry:
    /// 1e-6 |D_ij| + 1e-7 S_i / L_j with S the strength and L the local length of the step
    /// direction (5-point truncation ≈ 4e-8 S/L for a pole at distance L, rounding ≈ 2e-14 S/L).
    #[test]
    fn tangent_equals_the_derivative_of_the_tractions(
        p in params(), ux in 0.0..1.0f64, uy in 0.0..1.0f64, neg in any::<bool>(),
        unload in any::<bool>(), fx in 0.05..0.95f64, fy in 0.05..0.95f64
    ) {
        let law = law(p);
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        let (xh, yh) = uncut_point(&law, ux, uy, 1e-3);
        let sg = if neg { -1.0 } else { 1.0 };
        let (st, x, y) = if unload {
            let s = law.evaluate(&law.initial_state(), xh * dn0, sg * yh * dt0).state;
            (s, fx * xh, fy * yh)
        } else {
            (law.initial_state(), xh, yh)
        };
        let (histx, histy) = (st.max_normal_separation() / dn0, st.max_tangential_separation() / dt0);
        let ln = local_scale(x, law.conjugate_delta_n() / dn0, histx, p.alpha) * dn0;
        let lt = local_scale(y, law.conjugate_delta_t() / dt0, histy, p.beta) * dt0;
        let (dn, dt) = (x * dn0, sg * y * dt0);
        let r = law.evaluate(&st, dn, dt);
        let tr = |a: f64, b: f64| { let q = law.evaluate(&st, a, b); [q.traction_n, q.traction_t] };
        let col_n = [fd5(|d| tr(d, dt)[0], dn, 1e-2 * ln), fd5(|d| tr(d, dt)[1], dn, 1e-2 * ln)];
        let col_t = [fd5(|d| tr(dn, d)[0], dt, 1e-2 * lt), fd5(|d| tr(dn, d)[1], dt, 1e-2 * lt)];
        let s = [p.sigma_max, p.tau_max];
        for i in 0..2 {
            for (j, (fd, l)) in [(col_n[i], ln), (col_t[i], lt)].into_iter().enumerate() {
                let d = r.tangent[(i, j)];
                let tol = 1e-6 * d.abs() + 1e-7 * s[i] / l;
                prop_assert!((d - fd).abs() <= tol,
                    "D[{i}{j}] = {d} vs FD {fd} (tol {tol}) at x = {x}, y = {y}, unload = {unload}");
            }
        }
    }

    /// Peak Tn = σmax at Δn = λn δn (intrinsic) or Tn(0⁺, 0) = σmax (extrinsic), and no
    /// sampled traction exceeds the strength; likewise Tt and τmax at Δn = 0.
    #[test]
    fn peak_tractions_equal_the_strengths(p in params()) {
        let law = law(p);
        let fresh = law.initial_state();
        let (ln, lt) = (p.lambda_n * law.delta_n(), p.lambda_t * law.delta_t());
        let tn_peak = law.evaluate(&fresh, ln, 0.0).traction_n;
        let tt_peak = law.evaluate(&fresh, 0.0, if law.is_intrinsic() { lt } else { 1e-14 * law.delta_t() }).traction_t;
        prop_assert!((tn_peak - p.sigma_max).abs() <= 1e-10 * p.sigma_max, "Tn peak {tn_peak} vs σ {}", p.sigma_max);
        prop_assert!((tt_peak - p.tau_max).abs() <= 1e-10 * p.tau_max, "Tt peak {tt_peak} vs τ {}", p.tau_max);
        for k in 0..=2000 {
            let f = k as f64 / 2000.0;
            let f = f * f; // refine near 0, where the intrinsic peaks sit
            let tn = law.evaluate(&fresh, f * law.delta_n(), 0.0).traction_n;
            let tt = law.evaluate(&fresh, 0.0, f * law.delta_t()).traction_t;
            prop_assert!(tn <= p.sigma_max * (1.0 + 1e-12), "Tn {tn} > σ at f = {f}");
            prop_assert!(tt <= p.tau_max * (1.0 + 1e-12), "Tt {tt} > τ at f = {f}");
        }
        if law.is_intrinsic() {
            for e in [1.0 - 1e-3, 1.0 + 1e-3] {
                prop_assert!(law.evaluate(&fresh, e * ln, 0.0).traction_n < tn_peak);
                prop_assert!(law.evaluate(&fresh, 0.0, e * lt).traction_t < tt_peak);
            }
        }
    }

    /// Tt(Δn, −Δt) = −Tt(Δn, Δt) exactly, Tn and the diagonal of D even, the off-diagonal odd,
    /// on the envelope and with history, anywhere (also beyond the cut-offs).
    #[test]
    fn shear_traction_is_odd_in_the_tangential_separation(
        p in params(), x in -0.5..1.5f64, y in 1e-6..1.5f64, hx in 0.0..1.2f64, hy in 0.0..1.2f64,
        hneg in any::<bool>()
    ) {
        let law = law(p);
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        for st in [law.initial_state(),
                   law.evaluate(&law.initial_state(), hx * dn0, if hneg { -hy } else { hy } * dt0).state] {
            let a = law.evaluate(&st, x * dn0, y * dt0);
            let b = law.evaluate(&st, x * dn0, -y * dt0);
            prop_assert_eq!(a.traction_t, -b.traction_t);
            prop_assert_eq!(a.traction_n, b.traction_n);
            prop_assert_eq!(a.tangent[(0, 0)], b.tangent[(0, 0)]);
            prop_assert_eq!(a.tangent[(1, 1)], b.tangent[(1, 1)]);
            prop_assert_eq!(a.tangent[(0, 1)], -b.tangent[(0, 1)]);
            prop_assert_eq!(a.tangent[(1, 0)], -b.tangent[(1, 0)]);
            prop_assert_eq!(a.reversible_energy, b.reversible_energy);
        }
    }

    /// Tn = 0 once Δn ≥ δn or |Δt| ≥ δ̄t; Tt = 0 once |Δt| ≥ δt or Δn ≥ δ̄n; non-zero (with
    /// the right sign) strictly inside; reported in the state and permanent. The conjugate
    /// widths are checked against their definition: the other mode's factor of Ψ vanishes,
    /// so Ψ(δ̄n, Δt) = Ψ(Δn, δ̄t) = min(φn, φt) for every other separation.
    #[test]
    fn failure_cut_offs_hold_including_the_conjugate_widths(
        p in params(), rx in 0u8..3, ry in 0u8..3, ux in 0.0..1.0f64, uy in 0.0..1.0f64,
        neg in any::<bool>(), other in 0.0..1.0f64
    ) {
        let law = law(p);
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        let (xb, yb) = (law.conjugate_delta_n() / dn0, law.conjugate_delta_t() / dt0);
        let pick = |r: u8, u: f64, bar: f64| match r {
            0 => u * bar,
            1 => bar + u * (1.0 - bar),
            _ => 1.0 + u,
        };
        let (x, y) = (pick(rx, ux, xb), pick(ry, uy, yb));
        let (dn, dt) = (x * dn0, if neg { -y } else { y } * dt0);
        let r = law.evaluate(&law.initial_state(), dn, dt);
        let cut_n = dn >= dn0 || dt.abs() >= law.conjugate_delta_t();
        let cut_t = dt.abs() >= dt0 || dn >= law.conjugate_delta_n();
        if cut_n {
            prop_assert!(r.traction_n == 0.0 && r.tangent[(0, 0)] == 0.0 && r.tangent[(0, 1)] == 0.0,
                "Tn = {} not cut at x = {x}, y = {y}", r.traction_n);
            prop_assert!(r.state.is_failed_normal());
        } else {
            prop_assert!(dn == 0.0 && law.is_intrinsic() || r.traction_n > 0.0,
                "Tn = {} ≤ 0 inside at x = {x}, y = {y}", r.traction_n);
            prop_assert!(!r.state.is_failed_normal());
        }
        if cut_t {
            prop_assert!(r.traction_t == 0.0 && r.tangent[(1, 1)] == 0.0 && r.tangent[(1, 0)] == 0.0,
                "Tt = {} not cut at x = {x}, y = {y}", r.traction_t);
            prop_assert!(r.state.is_failed_tangential());
        } else if dt != 0.0 {
            prop_assert!(r.traction_t * dt > 0.0, "Tt = {} has the wrong sign inside at x = {x}, y = {y}", r.traction_t);
            prop_assert!(!r.state.is_failed_tangential());
        }
        prop_assert_eq!(r.state.is_failed(), cut_n && cut_t);
        // Permanence: back at a small separation the failed traction stays zero.
        let back = law.evaluate(&r.state, 0.01 * xb * dn0, 0.01 * yb * dt0);
        if cut_n { prop_assert_eq!(back.traction_n, 0.0); }
        if cut_t { prop_assert_eq!(back.traction_t, 0.0); }
        // Definition of the conjugate widths.
        let phimin = p.phi_n.min(p.phi_t);
        if p.phi_n > p.phi_t {
            let psi = law.potential(law.conjugate_delta_n(), other * dt0);
            prop_assert!((psi - phimin).abs() <= 1e-9 * p.phi_n, "Ψ(δ̄n, ·) = {psi} ≠ {phimin}");
        }
        if p.phi_t > p.phi_n {
            let psi = law.potential(other * dn0, law.conjugate_delta_t());
            prop_assert!((psi - phimin).abs() <= 1e-9 * p.phi_t, "Ψ(·, δ̄t) = {psi} ≠ {phimin}");
        }
    }

    /// load → unload → partial reload → the traction at the historical maximum equals the
    /// envelope there (rel. 1e-12), and beyond it the law is the envelope; the unloading
    /// traction is the 2012 secant (or the capped line) through the envelope point.
    #[test]
    fn reloading_returns_to_the_envelope_at_the_historical_maximum(
        p in params(), kind in 0u8..3, ux in 0.0..1.0f64, uy in 0.0..1.0f64,
        f1 in 0.02..0.98f64, f2 in 0.0..1.0f64, neg in any::<bool>()
    ) {
        let law = law(p);
        let (gn, gt) = law.history_gates();
        // History point past the gates, ≤ 0.9 of the uncut limits so 1.05× stays uncut; a
        // single-mode path only meets its own final width.
        let xb = if kind == 0 { law.delta_n() } else { law.conjugate_delta_n() };
        let yb = if kind == 1 { law.delta_t() } else { law.conjugate_delta_t() };
        prop_assume!(gn < 0.9 * xb && gt < 0.9 * yb);
        // Strictly past the gate: the history is recorded only for Δ > gate.
        let hn = if kind == 1 { 0.0 } else { gn + (0.01 + 0.99 * ux) * (0.9 * xb - gn) };
        let ht = if kind == 0 { 0.0 } else {
            (gt + (0.01 + 0.99 * uy) * (0.9 * yb - gt)) * if neg { -1.0 } else { 1.0 }
        };
        let fresh = law.initial_state();
        let env = law.evaluate(&fresh, hn, ht);
        let s1 = env.state;
        let un = law.evaluate(&s1, f1 * hn, f1 * ht);
        let f2 = f1 + f2 * (1.0 - f1) * 0.99;
        let s3 = law.evaluate(&un.state, f2 * hn, f2 * ht).state;
        let back = law.evaluate(&s3, hn, ht);
        let close = |a: f64, b: f64, s: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-13 * s;
        prop_assert!(close(back.traction_n, env.traction_n, p.sigma_max), "Tn {} vs envelope {}", back.traction_n, env.traction_n);
        prop_assert!(close(back.traction_t, env.traction_t, p.tau_max), "Tt {} vs envelope {}", back.traction_t, env.traction_t);
        let beyond = law.evaluate(&s3, 1.05 * hn, 1.05 * ht);
        let beyond_fresh = law.evaluate(&fresh, 1.05 * hn, 1.05 * ht);
        prop_assert_eq!(beyond.traction_n, beyond_fresh.traction_n);
        prop_assert_eq!(beyond.traction_t, beyond_fresh.traction_t);
        // Single-mode unloading: 2012 secant to the origin unless the secant exceeds the cap.
        if kind == 0 && hn > 0.0 {
            let t = env.traction_n;
            let (cap, _) = law.secant_cap();
            let expect = if t / hn <= cap { f1 * t } else { t - cap * (1.0 - f1) * hn };
            prop_assert!(close(un.traction_n, expect, p.sigma_max), "unloading Tn {} vs {}", un.traction_n, expect);
        }
        if kind == 1 && ht != 0.0 {
            let t = env.traction_t;
            let (_, cap) = law.secant_cap();
            let expect = if t / ht <= cap { f1 * t } else { t - cap * (1.0 - f1) * ht };
            prop_assert!(close(un.traction_t, expect, p.tau_max), "unloading Tt {} vs {}", un.traction_t, expect);
        }
    }

    /// On single-mode and proportional mixed-mode paths with arbitrary loading/unloading
    /// (a random walk of the amplitude) the dissipated energy never decreases and stays ≤ φn + φt.
    #[test]
    fn dissipated_energy_never_decreases_on_proportional_paths(
        p in params(), kind in 0u8..3, theta in 0.0..std::f64::consts::FRAC_PI_2, neg in any::<bool>(),
        walk in proptest::collection::vec(0.0..1.3f64, 1..40)
    ) {
        let law = law(p);
        let (c, s) = match kind { 0 => (1.0, 0.0), 1 => (0.0, 1.0), _ => (theta.cos(), theta.sin()) };
        let sg = if neg { -1.0 } else { 1.0 };
        let mut st = law.initial_state();
        let mut d_prev = 0.0;
        for a in walk {
            let r = law.evaluate(&st, a * c * law.delta_n(), sg * a * s * law.delta_t());
            let d = r.state.dissipated_energy();
            prop_assert!(d >= d_prev, "dissipation decreased {d_prev} → {d}");
            prop_assert!(d <= (p.phi_n + p.phi_t) * (1.0 + 1e-12));
            prop_assert!(r.reversible_energy >= 0.0);
            d_prev = d;
            st = r.state;
        }
    }

    /// Every output is finite for separations 0, ±δ, ±δ̄, exactly at the history, far beyond,
    /// tiny, huge and NaN, from fresh and from path-generated states; the positive diagonal
    /// stiffness never exceeds `max_stiffness`.
    #[test]
    fn every_output_is_finite_for_every_input(
        p in params(), walk in proptest::collection::vec((-1.5..1.5f64, -1.5..1.5f64), 0..6)
    ) {
        let law = law(p);
        let (dn0, dt0) = (law.delta_n(), law.delta_t());
        let mut states = vec![law.initial_state(), law.state_at_insertion(0.3 * p.sigma_max, -0.2 * p.tau_max)];
        let mut st = law.initial_state();
        for (a, b) in &walk {
            st = law.evaluate(&st, a * dn0, b * dt0).state;
            states.push(st);
        }
        let specials = [0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, f64::NAN, 0.5, 1.0 - 1e-16, 2.0];
        let (kn, kt) = law.max_stiffness();
        prop_assert!(kn.is_finite() && kt.is_finite() && kn > 0.0 && kt > 0.0);
        for st in &states {
            let mut seps: Vec<(f64, f64)> = Vec::new();
            for &a in &specials {
                for &b in &specials {
                    seps.push((a * dn0, b * dt0));
                }
            }
            seps.push((law.conjugate_delta_n(), law.conjugate_delta_t()));
            seps.push((st.max_normal_separation(), st.max_tangential_separation()));
            for (a, b) in seps {
                let r = law.evaluate(st, a, b);
                let all = [r.traction_n, r.traction_t, r.tangent[(0, 0)], r.tangent[(0, 1)],
                    r.tangent[(1, 0)], r.tangent[(1, 1)], r.reversible_energy, r.state.dissipated_energy(),
                    r.state.max_normal_separation(), r.state.max_tangential_separation()];
                prop_assert!(all.iter().all(|v| v.is_finite()), "non-finite output {all:?} at ({a}, {b})");
                prop_assert!(r.tangent[(0, 0)] <= kn * (1.0 + 1e-12), "Dnn {} > bound {kn}", r.tangent[(0, 0)]);
                prop_assert!(r.tangent[(1, 1)] <= kt * (1.0 + 1e-12), "Dtt {} > bound {kt}", r.tangent[(1, 1)]);
                prop_assert!(law.potential(a, b).is_finite());
            }
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// ∫₀^δn Tn(Δn, 0) dΔn = φn and ∫₀^δt Tt(0, Δt) dΔt = φt to 1e-8 relative, by tanh-sinh
    /// quadrature of the tractions (≈ 1e-14 accurate on these integrands).
    #[test]
    fn fracture_energy_equals_the_area_under_the_traction(p in params()) {
        let law = law(p);
        let fresh = law.initial_state();
        let integrate = |pts: Vec<f64>, f: &dyn Fn(f64) -> f64| {
            pts.windows(2).map(|w| tanh_sinh(f, w[0], w[1])).sum::<f64>()
        };
        let wn = integrate(breakpoints(law.delta_n(), p.lambda_n, law.m(), p.alpha),
            &|d| law.evaluate(&fresh, d, 0.0).traction_n);
        let wt = integrate(breakpoints(law.delta_t(), p.lambda_t, law.n(), p.beta),
            &|d| law.evaluate(&fresh, 0.0, d).traction_t);
        prop_assert!((wn - p.phi_n).abs() <= 1e-8 * p.phi_n, "∫Tn = {wn} vs φn = {}", p.phi_n);
        prop_assert!((wt - p.phi_t).abs() <= 1e-8 * p.phi_t, "∫Tt = {wt} vs φt = {}", p.phi_t);
    }

    /// Single-mode paths (random loading/unloading walk, ending at complete failure): the work
    /// ∫T dΔ along the path (tanh-sinh per step, split at the history maximum and the gate)
    /// equals stored + dissipated energy to 1e-9 φ at every step, and the dissipated energy at
    /// complete failure equals φ.
    #[test]
    fn single_mode_work_equals_stored_plus_dissipated(
        p in params(), tangential in any::<bool>(), neg in any::<bool>(),
        walk in proptest::collection::vec(0.0..0.999f64, 1..10)
    ) {
        let law = law(p);
        let (delta, phi, gate) = if tangential {
            (law.delta_t(), p.phi_t, law.history_gates().1)
        } else {
            (law.delta_n(), p.phi_n, law.history_gates().0)
        };
        let sg = if tangential && neg { -1.0 } else { 1.0 };
        let sep = |a: f64| if tangential { (0.0, sg * a) } else { (a, 0.0) };
        let trac = |st: &PprState, a: f64| {
            let (dn, dt) = sep(a);
            let r = law.evaluate(st, dn, dt);
            if tangential { sg * r.traction_t } else { r.traction_n }
        };
        let mut st = law.initial_state();
        let mut work = 0.0;
        let mut prev = 0.0;
        let mut amps: Vec<f64> = walk.iter().map(|a| a * delta).collect();
        amps.push(1.0 * delta);
        for a in amps {
            let hist = if tangential { st.max_tangential_separation() } else { st.max_normal_separation() };
            let mut pts = vec![prev, a];
            for extra in [hist, gate, p.lambda_n.max(p.lambda_t) * delta] {
                if extra > prev.min(a) && extra < prev.max(a) { pts.push(extra); }
            }
            pts.sort_by(|x, y| x.partial_cmp(y).unwrap());
            let mut w = 0.0;
            for win in pts.windows(2) {
                if win[1] > win[0] { w += tanh_sinh(|d| trac(&st, d), win[0], win[1]); }
            }
            work += if a >= prev { w } else { -w };
            let (dn, dt) = sep(a);
            let r = law.evaluate(&st, dn, dt);
            st = r.state;
            let stored = r.reversible_energy + st.dissipated_energy();
            prop_assert!((work - stored).abs() <= 1e-9 * phi, "work {work} vs stored + dissipated {stored}");
            prev = a;
        }
        prop_assert!(st.is_failed());
        prop_assert!((st.dissipated_energy() - phi).abs() <= 1e-12 * phi);
    }

    /// Insertion: Tn(0, 0) and Tt(0, 0) equal the facet traction (clamped to the strengths);
    /// along a fine opening path the traction has no jump (each step change is bounded by the
    /// steepest slope on the path, max(cap, σ(α−1)/δn · max(1, 0.5^(α−2))), times the step)
    /// and joins the fresh envelope beyond the insertion ramp.
    #[test]
    fn insertion_state_continues_the_facet_traction(
        p in params(), un in -0.5..1.5f64, ut in -1.5..1.5f64
    ) {
        let law = law(p);
        prop_assume!(!law.is_intrinsic());
        let (tn, tt) = (un * p.sigma_max, ut * p.tau_max);
        let st = law.state_at_insertion(tn, tt);
        let r = law.evaluate(&st, 0.0, 0.0);
        let tn_exp = tn.clamp(0.0, p.sigma_max);
        let tt_exp = tt.clamp(-p.tau_max, p.tau_max);
        prop_assert!((r.traction_n - tn_exp).abs() <= 1e-9 * p.sigma_max, "Tn(0) {} vs {tn_exp}", r.traction_n);
        prop_assert!((r.traction_t - tt_exp).abs() <= 1e-9 * p.tau_max, "Tt(0) {} vs {tt_exp}", r.traction_t);
        // Pure opening path: continuous, then on the envelope.
        let (capn, _) = law.secant_cap();
        let slope = capn.max(p.sigma_max * (p.alpha - 1.0) / law.delta_n() * 0.5f64.powf(p.alpha - 2.0).max(1.0));
        let steps = 4000;
        let mut s = st;
        let mut last = r.traction_n;
        let h = 0.5 * law.delta_n() / steps as f64;
        for k in 1..=steps {
            let d = k as f64 * h;
            let q = law.evaluate(&s, d, 0.0);
            prop_assert!((q.traction_n - last).abs() <= slope * h * (1.0 + 1e-9) + 1e-9 * p.sigma_max,
                "jump {} → {} at Δn = {d}", last, q.traction_n);
            last = q.traction_n;
            s = q.state;
        }
        let fresh = law.evaluate(&law.initial_state(), 0.5 * law.delta_n(), 0.0).traction_n;
        prop_assert!((last - fresh).abs() <= 1e-12 * p.sigma_max);
    }
}
