//! The validated law, its history state and its response.

use crate::mode::{Mode, Pow, bisect};
use crate::params::{PprError, PprParameters};
use nalgebra::Matrix2;

/// `a` if `c`, else `b` (the compiler chooses branch or select).
#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

/// Energy ∫₀^d (t0 + k s) ds under the unloading line through (dmax, a) with slope k,
/// t0 = a − k dmax its traction at zero separation.
#[inline(always)]
fn line_energy(a: f64, k: f64, dmax: f64, d: f64) -> f64 {
    let t0 = a - k * dmax;
    t0 * d + 0.5 * k * d * d
}

/// Default extrinsic contact penalty and secant cap, as multiples of σmax/δn (τmax/δt).
/// 10 σ/δ follows wjin33/oofem-2.4 (`intmatpprexcz.C`).
pub const DEFAULT_STIFFNESS_FACTOR: f64 = 10.0;

/// History of one cohesive integration point (caller-owned, `Copy`).
///
/// `PprState::default()` is the zero-history state of any law. Only [`PprLaw::evaluate`] and
/// [`PprLaw::state_at_insertion`] produce other values; nothing is mutated behind the caller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PprState {
    /// Historical maximum normal separation Δn,max (0: no history / pre-peak).
    dn_max: f64,
    /// Pure-mode normal traction on the unloading line at Δn,max.
    an: f64,
    /// Slope of the normal unloading line.
    kn: f64,
    /// Pure-mode dissipation function D1 at Δn,max.
    d1n: f64,
    /// Historical maximum |Δt|.
    dt_max: f64,
    /// Pure-mode tangential traction magnitude at Δt,max.
    at: f64,
    /// Slope of the tangential unloading line.
    kt: f64,
    /// Pure-mode dissipation function D1 at Δt,max.
    d1t: f64,
    /// Dissipated energy (J/m²).
    dissipated: f64,
    /// Sign used for Tt at exactly Δt = 0 (0 unless set at insertion).
    shear_sign: f64,
    failed_n: bool,
    failed_t: bool,
}

impl PprState {
    /// `true` once both tractions are permanently zero (complete failure; contact remains).
    pub fn is_failed(&self) -> bool {
        self.failed_n && self.failed_t
    }
    /// `true` once the normal traction is permanently zero (Δn ≥ δn or |Δt| ≥ δ̄t reached).
    pub fn is_failed_normal(&self) -> bool {
        self.failed_n
    }
    /// `true` once the tangential traction is permanently zero (|Δt| ≥ δt or Δn ≥ δ̄n reached).
    pub fn is_failed_tangential(&self) -> bool {
        self.failed_t
    }
    /// Energy dissipated so far (J/m²), non-decreasing along any sequence of accepted states.
    pub fn dissipated_energy(&self) -> f64 {
        self.dissipated
    }
    /// Historical maximum normal separation Δn,max (m); 0 before any recorded history.
    pub fn max_normal_separation(&self) -> f64 {
        self.dn_max
    }
    /// Historical maximum tangential separation Δt,max = max |Δt| (m).
    pub fn max_tangential_separation(&self) -> f64 {
        self.dt_max
    }
}

/// Result of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PprResponse {
    /// Normal traction Tn (Pa), > 0 resists opening, < 0 contact.
    pub traction_n: f64,
    /// Tangential traction Tt (Pa), with the sign of Δt.
    pub traction_t: f64,
    /// Tangent ∂(Tn, Tt)/∂(Δn, Δt) (Pa/m), at the history of the *input* state.
    pub tangent: Matrix2<f64>,
    /// Updated history (store it only for an accepted step).
    pub state: PprState,
    /// Reversible (stored) energy at this separation (J/m²), contact included.
    pub reversible_energy: f64,
}

/// A validated PPR law with its derived constants, contact penalty and secant cap.
#[derive(Clone, Debug)]
pub struct PprLaw {
    p: PprParameters,
    n: Mode,
    t: Mode,
    kc: f64,
    contact_override: Option<f64>,
    cap_override: Option<(f64, f64)>,
    /// Extrinsic with α = β = 2: [`PprLaw::evaluate`] takes the specialised quadratic path.
    quad: bool,
}

impl PprLaw {
    /// Validates the parameters and derives δ, δ̄, Γ, m, n, gates and default penalties.
    pub fn new(p: PprParameters) -> Result<PprLaw, PprError> {
        Self::build(p, None, None)
    }

    fn build(
        p: PprParameters,
        contact_override: Option<f64>,
        cap_override: Option<(f64, f64)>,
    ) -> Result<PprLaw, PprError> {
        p.validate()?;
        let n_larger = p.phi_n >= p.phi_t;
        let n = Mode::new(p.phi_n, p.phi_t, p.sigma_max, p.alpha, p.lambda_n, n_larger);
        let t = Mode::new(p.phi_t, p.phi_n, p.tau_max, p.beta, p.lambda_t, !n_larger);
        let check = |quantity: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(PprError::Derived { quantity, value })
            }
        };
        if n.intrinsic {
            check("m", n.expo)?;
            check("n", t.expo)?;
        }
        check("delta_n", n.delta)?;
        check("delta_t", t.delta)?;
        check("conjugate_delta_n", n.conj)?;
        check("conjugate_delta_t", t.conj)?;
        // Largest envelope-tangent magnitude: φ coef1 / δ² times u^(α−2) at u = 2^-53.
        for (q, m) in [
            ("normal stiffness scale", &n),
            ("tangential stiffness scale", &t),
        ] {
            let umin = f64::EPSILON * 0.5;
            let pu = if m.shape < 2.0 {
                umin.powf(m.shape - 2.0)
            } else {
                1.0
            };
            let h = if m.intrinsic {
                (1.0 + m.a_over_m).powf((m.expo - 2.0).abs())
            } else {
                1.0
            };
            check(
                q,
                m.phi * m.coef1 * m.shape * pu * h * m.inv_delta * m.inv_delta,
            )?;
        }
        let mut law = PprLaw {
            p,
            n,
            t,
            kc: 0.0,
            contact_override,
            cap_override,
            quad: !n.intrinsic && n.pow == Pow::Two && t.pow == Pow::Two,
        };
        let (capn, capt) = cap_override.unwrap_or(if n.intrinsic {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                DEFAULT_STIFFNESS_FACTOR * p.sigma_max / n.delta,
                DEFAULT_STIFFNESS_FACTOR * p.tau_max / t.delta,
            )
        });
        law.n.cap = capn;
        law.t.cap = capt;
        law.kc = match contact_override {
            Some(k) => k,
            // (I9): Kc = Dnn(0, 0) = Kn0, the initial stiffness (2012 UEL).
            None if n.intrinsic => law.n.initial_stiffness(),
            None => DEFAULT_STIFFNESS_FACTOR * p.sigma_max / n.delta,
        };
        check("contact_penalty", law.kc)?;
        Ok(law)
    }

    /// Per-instance strengths (a facet's own σ, τ), δ rescaled so φ is kept.
    /// A contact penalty or secant cap set explicitly is kept; defaults are recomputed.
    pub fn with_strengths(&self, sigma_max: f64, tau_max: f64) -> Result<PprLaw, PprError> {
        let p = PprParameters {
            sigma_max,
            tau_max,
            ..self.p
        };
        Self::build(p, self.contact_override, self.cap_override)
    }

    /// Sets the contact penalty Kc (Pa/m, finite and > 0) used for Δn < 0.
    pub fn with_contact_penalty(self, stiffness: f64) -> Result<PprLaw, PprError> {
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(PprError::Stiffness {
                field: "contact_penalty",
                value: stiffness,
            });
        }
        Self::build(self.p, Some(stiffness), self.cap_override)
    }

    /// Sets the caps on the unloading-line slopes (Pa/m, > 0; `f64::INFINITY` = pure 2012 secant).
    pub fn with_secant_cap(self, normal: f64, tangential: f64) -> Result<PprLaw, PprError> {
        for (field, value) in [("secant_cap_n", normal), ("secant_cap_t", tangential)] {
            if value.is_nan() || value <= 0.0 {
                return Err(PprError::Stiffness { field, value });
            }
        }
        Self::build(self.p, self.contact_override, Some((normal, tangential)))
    }

    /// The validated parameters.
    pub fn parameters(&self) -> &PprParameters {
        &self.p
    }
    /// `true` for the intrinsic law (λ > 0).
    pub fn is_intrinsic(&self) -> bool {
        self.n.intrinsic
    }
    /// Final normal opening width δn (m).
    pub fn delta_n(&self) -> f64 {
        self.n.delta
    }
    /// Final tangential width δt (m).
    pub fn delta_t(&self) -> f64 {
        self.t.delta
    }
    /// Conjugate normal width δ̄n (m): Tt = 0 once Δn ≥ δ̄n. Equals δn unless φn > φt.
    pub fn conjugate_delta_n(&self) -> f64 {
        self.n.conj
    }
    /// Conjugate tangential width δ̄t (m): Tn = 0 once |Δt| ≥ δ̄t. Equals δt unless φt > φn.
    pub fn conjugate_delta_t(&self) -> f64 {
        self.t.conj
    }
    /// Exponent m (0 for the extrinsic law).
    pub fn m(&self) -> f64 {
        self.n.expo
    }
    /// Exponent n (0 for the extrinsic law).
    pub fn n(&self) -> f64 {
        self.t.expo
    }
    /// Energy constant Γn of the papers (intrinsic: Γ̂n (α/m)^m, which may under/overflow for
    /// extreme m — the law itself never uses it; extrinsic: −φn or 1).
    pub fn gamma_n(&self) -> f64 {
        self.n.gamma()
    }
    /// Energy constant Γt of the papers (see [`PprLaw::gamma_n`]).
    pub fn gamma_t(&self) -> f64 {
        self.t.gamma()
    }
    /// Initial stiffnesses (Kn0, Kt0) = (Dnn(0,0), Dtt(0,0)) of the intrinsic law (Pa/m);
    /// `None` for the extrinsic law, which has no elastic branch.
    pub fn initial_stiffness(&self) -> Option<(f64, f64)> {
        self.n
            .intrinsic
            .then(|| (self.n.initial_stiffness(), self.t.initial_stiffness()))
    }
    /// History gates (m): Δmax is recorded only beyond them (λδ intrinsic, moved outward
    /// where the pre-peak curve lies below the peak secant; 0 extrinsic).
    pub fn history_gates(&self) -> (f64, f64) {
        (self.n.gate, self.t.gate)
    }
    /// Contact penalty Kc (Pa/m).
    pub fn contact_penalty(&self) -> f64 {
        self.kc
    }
    /// Caps on the unloading-line slopes (Pa/m); infinite = 2012 secant.
    pub fn secant_cap(&self) -> (f64, f64) {
        (self.n.cap, self.t.cap)
    }

    /// Upper bound of the positive secant/tangent stiffness (kn, kt) in Pa/m that
    /// [`PprLaw::evaluate`] can produce: contact penalty, unloading lines (≤ cap, and ≤ σ/gate
    /// for the intrinsic law), and the intrinsic pre-peak envelope. Use for explicit steps.
    pub fn max_stiffness(&self) -> (f64, f64) {
        let line = |m: &Mode| {
            if m.gate > 0.0 {
                m.cap.min(m.strength / m.gate)
            } else {
                m.cap
            }
        };
        let kn = self
            .kc
            .max(line(&self.n))
            .max(self.n.envelope_stiffness_bound());
        let kt = line(&self.t).max(self.t.envelope_stiffness_bound());
        (kn, kt)
    }

    /// Zero history (intrinsic use, or an extrinsic facet inserted at its strength).
    pub fn initial_state(&self) -> PprState {
        PprState::default()
    }

    /// Extrinsic insertion: a state whose traction at zero separation continues the facet
    /// traction (t_n, t_t) at insertion, clamped to 0 ≤ t_n ≤ σmax and |t_t| ≤ τmax.
    ///
    /// A mode whose traction is below its strength gets a capped unloading line with residual
    /// traction t0 = t_n (resp. |t_t|, with the sign of t_t used at Δt = 0): the traction then
    /// rises with slope Kcap to the envelope and softens along it. Compressive t_n is carried
    /// by the contact penalty (Tn(0, 0) = 0). For the intrinsic law, or an infinite cap,
    /// this returns [`PprLaw::initial_state`] (the intrinsic law starts at zero traction).
    pub fn state_at_insertion(&self, t_n: f64, t_t: f64) -> PprState {
        let mut s = PprState::default();
        if self.n.intrinsic {
            return s;
        }
        let ramp = |m: &Mode, t0: f64| -> Option<(f64, f64, f64, f64)> {
            if t0.is_nan() || t0 >= m.strength || !m.cap.is_finite() {
                return None;
            }
            let d = bisect(|d| m.pure_traction(d) - m.cap * d - t0, 0.0, m.delta);
            if d <= 0.0 {
                return None;
            }
            let a = t0 + m.cap * d;
            Some((d, a, m.cap, m.d1(d, a, t0)))
        };
        let t0n = if t_n.is_nan() {
            0.0
        } else {
            t_n.clamp(0.0, self.p.sigma_max)
        };
        if let Some((d, a, k, d1)) = ramp(&self.n, t0n) {
            (s.dn_max, s.an, s.kn, s.d1n) = (d, a, k, d1);
        }
        let t0t = if t_t.is_nan() {
            0.0
        } else {
            t_t.abs().min(self.p.tau_max)
        };
        if let Some((d, a, k, d1)) = ramp(&self.t, t0t) {
            (s.dt_max, s.at, s.kt, s.d1t) = (d, a, k, d1);
        }
        // Sign of Tt at exactly Δt = 0: that of the facet shear traction.
        s.shear_sign = if t_t > 0.0 {
            1.0
        } else if t_t < 0.0 {
            -1.0
        } else {
            0.0
        };
        s
    }

    /// Envelope potential Ψ(Δn, Δt) (J/m²) of the fresh law, plus the contact energy
    /// ½ Kc Δn² for Δn < 0. Separations are clamped to [0, δ]; beyond the cut-offs the
    /// value is the formula's, not a potential of the cut tractions.
    pub fn potential(&self, delta_n: f64, delta_t: f64) -> f64 {
        let dn = if delta_n.is_nan() { 0.0 } else { delta_n };
        let dt = if delta_t.is_nan() { 0.0 } else { delta_t };
        let x = (dn.max(0.0) * self.n.inv_delta).min(1.0);
        let y = (dt.abs() * self.t.inv_delta).min(1.0);
        let (qn, qt) = (self.n.q(x), self.t.q(y));
        let gn = if x < 1.0 { self.n.g_all(x).0 } else { 0.0 };
        let gt = if y < 1.0 { self.t.g_all(y).0 } else { 0.0 };
        // Cancellation-free forms of min(φn,φt) + A·B.
        let psi = if self.p.phi_n >= self.p.phi_t {
            self.p.phi_t * qt + self.p.phi_n * qn * gt
        } else {
            self.p.phi_n * qn + self.p.phi_t * qt * gn
        };
        psi + self.contact_energy(dn)
    }

    /// Contact energy ½ Kc Δn² for Δn < 0 (capped at f64::MAX), else 0.
    #[inline(always)]
    fn contact_energy(&self, dn: f64) -> f64 {
        if dn < 0.0 {
            (0.5 * self.kc * dn * dn).min(f64::MAX)
        } else {
            0.0
        }
    }

    /// Pure: evaluates at separations (Δn, Δt) given the history; returns the updated
    /// history in the response (the caller decides to store it).
    ///
    /// Extrinsic laws with α = β = 2 (the seed's) take a specialised path: the mode
    /// functions are polynomials ((1 − x)², −2(1 − x), 2), no `powf`/`ln`/`exp` is called,
    /// the per-point decisions (loading/unloading, history growth, sign of Δt) are short
    /// selects, and the result is bit-identical to the general path.
    #[inline]
    pub fn evaluate(&self, state: &PprState, delta_n: f64, delta_t: f64) -> PprResponse {
        if self.quad {
            self.evaluate_quad(state, delta_n, delta_t)
        } else {
            self.evaluate_general(state, delta_n, delta_t)
        }
    }

    /// General path (any α, β, intrinsic or extrinsic).
    #[inline(never)]
    fn evaluate_general(&self, state: &PprState, delta_n: f64, delta_t: f64) -> PprResponse {
        let (n, t) = (&self.n, &self.t);
        let st = state;
        let dn = if delta_n.is_nan() { 0.0 } else { delta_n };
        let dt = if delta_t.is_nan() { 0.0 } else { delta_t };
        let adt = dt.abs();
        let sgn = if dt > 0.0 {
            1.0
        } else if dt < 0.0 {
            -1.0
        } else {
            st.shear_sign
        };
        let dnp = dn.max(0.0);
        let failed_n = st.failed_n || dnp >= n.delta || adt >= t.conj;
        let failed_t = st.failed_t || adt >= t.delta || dnp >= n.conj;
        let x = dnp * n.inv_delta;
        let y = adt * t.inv_delta;
        let (gn, gn1, gn2) = if x < 1.0 { n.g_all(x) } else { (0.0, 0.0, 0.0) };
        let (gt, gt1, gt2) = if y < 1.0 { t.g_all(y) } else { (0.0, 0.0, 0.0) };
        let (a, a1, a2) = n.factor(gn, gn1, gn2);
        let (b, b1, b2) = t.factor(gt, gt1, gt2);
        // Coupling factors B(y)/B(0), A(x)/A(0) ∈ [0, 1] inside the uncut region.
        let b_ratio = b * t.inv_at_zero;
        let a_ratio = a * n.inv_at_zero;

        // Normal traction.
        let (mut tn, mut dnn, mut dnt) = (0.0, 0.0, 0.0);
        if dn < 0.0 {
            tn = (self.kc * dn).max(-f64::MAX);
            dnn = self.kc;
        } else if !failed_n {
            if st.dn_max > 0.0 && dnp < st.dn_max {
                let l = st.an - st.kn * (st.dn_max - dnp);
                tn = l * b_ratio;
                dnn = st.kn * b_ratio;
                dnt = l * b1 * t.inv_at_zero * sgn;
            } else {
                tn = a1 * b;
                dnn = a2 * b;
                dnt = a1 * b1 * sgn;
            }
        }
        // Tangential traction (Δn clamped to ≥ 0).
        let (mut tt, mut dtt, mut dtn) = (0.0, 0.0, 0.0);
        if !failed_t {
            if st.dt_max > 0.0 && adt < st.dt_max {
                let l = st.at - st.kt * (st.dt_max - adt);
                tt = sgn * l * a_ratio;
                dtt = st.kt * a_ratio;
                if dn > 0.0 {
                    dtn = sgn * l * a1 * n.inv_at_zero;
                }
            } else {
                tt = a * b1 * sgn;
                dtt = a * b2;
                if dn > 0.0 {
                    dtn = a1 * b1 * sgn;
                }
            }
        }

        // History update and dissipation.
        let mut s = *st;
        let bw = b_ratio.clamp(0.0, 1.0);
        let aw = a_ratio.clamp(0.0, 1.0);
        if !failed_n && dnp > st.dn_max && dnp > n.gate {
            // Pure-mode envelope traction at the new maximum, reusing g′(x).
            let (an, kn, t0) = n.line_from(-n.phi * gn1 * n.inv_delta, dnp);
            let d1 = (n.phi * n.q_from(x, gn) - 0.5 * (an + t0) * dnp).max(st.d1n);
            s.dissipated += bw * (d1 - st.d1n);
            (s.dn_max, s.an, s.kn, s.d1n) = (dnp, an, kn, d1);
        }
        if failed_n && !st.failed_n {
            s.dissipated += bw * (n.phi - st.d1n).max(0.0);
            s.failed_n = true;
            s.d1n = n.phi;
        }
        if !failed_t && adt > st.dt_max && adt > t.gate {
            let (at, kt, t0) = t.line_from(-t.phi * gt1 * t.inv_delta, adt);
            let d1 = (t.phi * t.q_from(y, gt) - 0.5 * (at + t0) * adt).max(st.d1t);
            s.dissipated += aw * (d1 - st.d1t);
            (s.dt_max, s.at, s.kt, s.d1t) = (adt, at, kt, d1);
        }
        if failed_t && !st.failed_t {
            s.dissipated += aw * (t.phi - st.d1t).max(0.0);
            s.failed_t = true;
            s.d1t = t.phi;
        }

        // Reversible energy at the updated history.
        let mut e = self.contact_energy(dn);
        if !s.failed_n && !s.failed_t && s.dn_max == 0.0 && s.dt_max == 0.0 {
            if dnp > 0.0 || adt > 0.0 {
                e += self.potential(dnp, adt);
            }
        } else {
            if !s.failed_n && dnp > 0.0 {
                e += bw
                    * if s.dn_max > 0.0 {
                        line_energy(s.an, s.kn, s.dn_max, dnp)
                    } else {
                        n.phi * n.q(x)
                    };
            }
            if !s.failed_t && adt > 0.0 {
                e += aw
                    * if s.dt_max > 0.0 {
                        line_energy(s.at, s.kt, s.dt_max, adt)
                    } else {
                        t.phi * t.q(y)
                    };
            }
        }

        PprResponse {
            traction_n: tn,
            traction_t: tt,
            tangent: Matrix2::new(dnn, dnt, dtn, dtt),
            state: s,
            reversible_energy: e,
        }
    }

    /// Extrinsic α = β = 2: g = u², g′ = −2u, g″ = 2 (u = 1 − x). Same arithmetic, in the same
    /// order, as [`PprLaw::evaluate_general`] (so bit-identical), with the data-dependent
    /// decisions written as selects between two cheap candidates. Forcing them branch-free
    /// (bit masks hidden from LLVM) removed the mispredictions a simulator counts but was
    /// slower on the real CPU (GPR↔XMM traffic), so the compiler chooses. Rare events (first
    /// failure of a mode, reversible energy without history) keep ordinary branches.
    #[inline(always)]
    fn evaluate_quad(&self, state: &PprState, delta_n: f64, delta_t: f64) -> PprResponse {
        let (n, t) = (&self.n, &self.t);
        let st = state;
        let dn = if delta_n.is_nan() { 0.0 } else { delta_n };
        let dt = if delta_t.is_nan() { 0.0 } else { delta_t };
        let adt = dt.abs();
        // ±1 with the sign of Δt; the stored sign at Δt = ±0.
        let sgn = sel(adt > 0.0, 1.0f64.copysign(dt), st.shear_sign);
        let dnp = dn.max(0.0);
        let failed_n = st.failed_n | (dnp >= n.delta) | (adt >= t.conj);
        let failed_t = st.failed_t | (adt >= t.delta) | (dnp >= n.conj);
        let x = dnp * n.inv_delta;
        let y = adt * t.inv_delta;
        let (inn, int) = (x < 1.0, y < 1.0);
        let (un, ut) = (1.0 - x, 1.0 - y);
        let gn = if inn { un * un } else { 0.0 };
        let gn1 = if inn { -2.0 * un } else { 0.0 };
        let gn2 = if inn { 2.0 } else { 0.0 };
        let gt = if int { ut * ut } else { 0.0 };
        let gt1 = if int { -2.0 * ut } else { 0.0 };
        let gt2 = if int { 2.0 } else { 0.0 };
        let (a, a1, a2) = n.factor(gn, gn1, gn2);
        let (b, b1, b2) = t.factor(gt, gt1, gt2);
        let b_ratio = b * t.inv_at_zero;
        let a_ratio = a * n.inv_at_zero;

        // Normal traction: unloading line or envelope (select), then failure, then contact.
        let unl_n = (st.dn_max > 0.0) & (dnp < st.dn_max);
        let ln = st.an - st.kn * (st.dn_max - dnp);
        let mut tn = sel(unl_n, ln * b_ratio, a1 * b);
        let mut dnn = sel(unl_n, st.kn * b_ratio, a2 * b);
        let mut dnt = sel(unl_n, ln * b1 * t.inv_at_zero * sgn, a1 * b1 * sgn);
        if failed_n {
            (tn, dnn, dnt) = (0.0, 0.0, 0.0);
        }
        if dn < 0.0 {
            (tn, dnn, dnt) = ((self.kc * dn).max(-f64::MAX), self.kc, 0.0);
        }
        // Tangential traction (Δn clamped to ≥ 0).
        let unl_t = (st.dt_max > 0.0) & (adt < st.dt_max);
        let lt = st.at - st.kt * (st.dt_max - adt);
        let mut tt = sel(unl_t, sgn * lt * a_ratio, a * b1 * sgn);
        let mut dtt = sel(unl_t, st.kt * a_ratio, a * b2);
        let mut dtn = sel(unl_t, sgn * lt * a1 * n.inv_at_zero, a1 * b1 * sgn);
        if dn <= 0.0 {
            dtn = 0.0;
        }
        if failed_t {
            (tt, dtt, dtn) = (0.0, 0.0, 0.0);
        }

        // History update and dissipation (candidate lines always computed, then selected).
        let mut s = *st;
        let bw = b_ratio.clamp(0.0, 1.0);
        let aw = a_ratio.clamp(0.0, 1.0);
        let grow_n = !failed_n & (dnp > st.dn_max) & (dnp > n.gate);
        {
            let (an, kn, t0) = n.line_from(-n.phi * gn1 * n.inv_delta, dnp);
            let q = sel(gn <= 0.5, 1.0 - gn, x * (2.0 - x));
            let d1 = (n.phi * q - 0.5 * (an + t0) * dnp).max(st.d1n);
            s.dissipated = sel(grow_n, s.dissipated + bw * (d1 - st.d1n), s.dissipated);
            s.dn_max = sel(grow_n, dnp, st.dn_max);
            s.an = sel(grow_n, an, st.an);
            s.kn = sel(grow_n, kn, st.kn);
            s.d1n = sel(grow_n, d1, st.d1n);
        }
        if failed_n && !st.failed_n {
            s.dissipated += bw * (n.phi - st.d1n).max(0.0);
            s.failed_n = true;
            s.d1n = n.phi;
        }
        let grow_t = !failed_t & (adt > st.dt_max) & (adt > t.gate);
        {
            let (at, kt, t0) = t.line_from(-t.phi * gt1 * t.inv_delta, adt);
            let q = sel(gt <= 0.5, 1.0 - gt, y * (2.0 - y));
            let d1 = (t.phi * q - 0.5 * (at + t0) * adt).max(st.d1t);
            s.dissipated = sel(grow_t, s.dissipated + aw * (d1 - st.d1t), s.dissipated);
            s.dt_max = sel(grow_t, adt, st.dt_max);
            s.at = sel(grow_t, at, st.at);
            s.kt = sel(grow_t, kt, st.kt);
            s.d1t = sel(grow_t, d1, st.d1t);
        }
        if failed_t && !st.failed_t {
            s.dissipated += aw * (t.phi - st.d1t).max(0.0);
            s.failed_t = true;
            s.d1t = t.phi;
        }

        // Reversible energy at the updated history (as in the general path).
        let mut e = self.contact_energy(dn);
        if !s.failed_n && !s.failed_t && s.dn_max == 0.0 && s.dt_max == 0.0 {
            // Without history (gate 0: only at Δn ≤ 0, Δt = 0, where this adds nothing).
            if dnp > 0.0 || adt > 0.0 {
                e += self.potential(dnp, adt);
            }
        } else {
            let en = if s.dn_max > 0.0 {
                line_energy(s.an, s.kn, s.dn_max, dnp)
            } else {
                n.phi * if x >= 1.0 { 1.0 } else { x * (2.0 - x) }
            };
            if !s.failed_n && dnp > 0.0 {
                e += bw * en;
            }
            let et = if s.dt_max > 0.0 {
                line_energy(s.at, s.kt, s.dt_max, adt)
            } else {
                t.phi * if y >= 1.0 { 1.0 } else { y * (2.0 - y) }
            };
            if !s.failed_t && adt > 0.0 {
                e += aw * et;
            }
        }

        PprResponse {
            traction_n: tn,
            traction_t: tt,
            tangent: Matrix2::new(dnn, dnt, dtn, dtt),
            state: s,
            reversible_energy: e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bits(r: &PprResponse) -> Vec<u64> {
        let s = &r.state;
        let mut v: Vec<u64> = [r.traction_n, r.traction_t, r.reversible_energy]
            .iter()
            .chain(r.tangent.iter())
            .chain(&[
                s.dn_max,
                s.an,
                s.kn,
                s.d1n,
                s.dt_max,
                s.at,
                s.kt,
                s.d1t,
                s.dissipated,
                s.shear_sign,
            ])
            .map(|v| v.to_bits())
            .collect();
        v.extend([s.failed_n as u64, s.failed_t as u64]);
        v
    }

    /// The specialised α = β = 2 path reproduces the general path bit for bit, over
    /// loading, unloading, reloading, contact, sign changes, cut-offs (also the conjugate
    /// widths for φn ≠ φt), insertion states, default, infinite and tiny secant caps.
    #[test]
    fn quadratic_path_is_bit_identical_to_general_path() {
        let mut laws = Vec::new();
        for (pn, pt) in [(20.0, 20.0), (100.0, 1.0), (1.0, 100.0), (1.0, 20.0)] {
            let l = PprLaw::new(PprParameters::extrinsic(pn, pt, 1e6, 3e6, 2.0, 2.0)).unwrap();
            laws.push(
                l.clone()
                    .with_secant_cap(f64::INFINITY, f64::INFINITY)
                    .unwrap(),
            );
            laws.push(l.clone().with_secant_cap(1e3, 1e3).unwrap());
            laws.push(l);
        }
        let mut count = 0usize;
        for law in &laws {
            assert!(law.quad);
            let mut general = law.clone();
            general.quad = false;
            let (d, e) = (law.delta_n(), law.delta_t());
            let fr = [
                -1.0,
                -1e-3,
                -0.0,
                0.0,
                1e-12,
                1e-3,
                0.05,
                0.2,
                0.29,
                0.3,
                0.5,
                0.7,
                0.99,
                1.0,
                1.5,
                f64::NAN,
            ];
            let mut states = vec![
                law.initial_state(),
                law.state_at_insertion(0.5e6, -0.2e6),
                law.state_at_insertion(0.1e6, 0.3e6),
            ];
            // Histories from a few loading steps of both laws (they must agree too).
            for &(hx, hy) in &[(0.1, 0.0), (0.0, -0.2), (0.3, 0.1), (0.6, 0.5), (1.2, 0.0)] {
                let s0 = states[0];
                let r = law.evaluate(&s0, hx * d, hy * e);
                assert_eq!(bits(&r), bits(&general.evaluate(&s0, hx * d, hy * e)));
                states.push(r.state);
            }
            for st in &states {
                for &fx in &fr {
                    for &fy in &fr {
                        for (dn, dt) in [
                            (fx * d, fy * e),
                            (fx * d, fy * law.conjugate_delta_t()),
                            (fx * law.conjugate_delta_n(), fy * e),
                        ] {
                            let (q, g) = (law.evaluate(st, dn, dt), general.evaluate(st, dn, dt));
                            assert_eq!(bits(&q), bits(&g), "dn = {dn:e}, dt = {dt:e}, {st:?}");
                            count += 1;
                        }
                    }
                }
            }
        }
        assert!(count > 10_000);
    }
}
