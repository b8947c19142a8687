//! # hydrofrac-ppr — the PPR potential-based cohesive law
//!
//! The Park–Paulino–Roesler potential-based cohesive model (PPR; Park, Paulino & Roesler 2009,
//! JMPS 57:891) in its **intrinsic** and **extrinsic** forms, with the unloading/reloading
//! rules of Park & Paulino (2012, EFM 93:239), a contact penalty, and what an extrinsic
//! (adaptively inserted) cohesive element needs: per-facet strengths, a traction-continuous
//! insertion state and a capped unloading secant.
//!
//! ## The law
//! With x = Δn/δn, y = |Δt|/δt and ⟨a⟩ = max(a, 0) the potential is
//!
//! Ψ(Δn, Δt) = min(φn, φt) + [Γn (1−x)^α (m/α + x)^m + ⟨φn−φt⟩]·[Γt (1−y)^β (n/β + y)^n + ⟨φt−φn⟩]
//!
//! with m = α(α−1)λn²/(1−αλn²), n = β(β−1)λt²/(1−βλt²) (intrinsic). The **extrinsic** law
//! (λn = λt = 0, the seed paper's Eq. 1–3) drops the (m/α + x)^m factors: the traction starts at
//! the strength, Tn(0, 0) = σmax, and only softens; then δn = αφn/σmax, δt = βφt/τmax.
//! The tractions are Tn = ∂Ψ/∂Δn, Tt = ∂Ψ/∂Δt (sign of Δt), the tangent is
//! D = ∂(Tn, Tt)/∂(Δn, Δt) ([`nalgebra::Matrix2`]). Internally Γ (m/α)^m ∈ {−φ, 1} and
//! h = 1 + αx/m are used, which keeps every quantity finite for m → 0 and m → ∞.
//!
//! * **Cut-offs (complete failure).** Tn = 0 once Δn ≥ δn or |Δt| ≥ δ̄t; Tt = 0 once |Δt| ≥ δt
//!   or Δn ≥ δ̄n, where the conjugate widths δ̄ (≤ δ) are where the other mode's factor of Ψ
//!   vanishes (φn ≠ φt). Failure of a mode is recorded in the state and is permanent.
//! * **Contact.** For Δn < 0, Tn = Kc Δn (default Kc = 10 σmax/δn extrinsic, Kn0 intrinsic;
//!   [`PprLaw::with_contact_penalty`]). It stays active after complete failure; the
//!   tangential traction then uses Δn = 0.
//! * **Unloading / reloading** (Park & Paulino 2012). The history (Δn,max, Δt,max) lives in a
//!   small `Copy` [`PprState`] owned by the caller. Below the historical maximum each mode
//!   follows a straight line back towards zero separation; at and beyond it, the envelope.
//!   The line is the 2012 secant to the origin, except that its slope is capped
//!   (see below). [`PprLaw::evaluate`] is pure: it returns the updated state in the response.
//! * **Secant cap (extrinsic).** The 2012 secant Tn(Δn,max)/Δn,max → ∞ as Δn,max → 0, right
//!   after insertion. The slope is capped at Kcap (default 10 σmax/δn and 10 τmax/δt;
//!   [`PprLaw::with_secant_cap`]): a capped line passes through the envelope point with slope
//!   Kcap and keeps a residual traction t0 = T(Δmax) − Kcap Δmax > 0 at zero separation, so the
//!   traction stays continuous and every stiffness stays ≤ [`PprLaw::max_stiffness`].
//! * **Insertion.** [`PprLaw::state_at_insertion`] returns a state whose traction at zero
//!   separation equals the facet traction at insertion (clamped to the strengths): a capped
//!   unloading line with t0 = t_n (resp. |t_t|) is placed as if the facet had already opened,
//!   so the traction rises with slope Kcap back to the envelope and then softens. The part
//!   of φ under the envelope before that point, D1(Δ0) ≤ (σ−t_n)²/(2 Kcap), is not available
//!   to the facet any more.
//!
//! ## Example
//! ```
//! use hydrofrac_ppr::{PprLaw, PprParameters};
//! // Seed Table 1: σ = τ = 1 MPa, α = β = 2, φn = φt = 20 N/m (extrinsic).
//! let law = PprLaw::new(PprParameters::extrinsic(20.0, 20.0, 1e6, 1e6, 2.0, 2.0)).unwrap();
//! assert!((law.delta_n() - 4e-5).abs() < 1e-18); // δ = αφ/σ = 40 µm
//! let fresh = law.initial_state();
//! // Linear softening for α = β = 2: Tn = σ (1 − x) at Δt = 0.
//! let r = law.evaluate(&fresh, 1e-5, 0.0);
//! assert!((r.traction_n - 0.75e6).abs() < 1e-6);
//! // The caller stores r.state; unloading to half the opening follows the secant.
//! let u = law.evaluate(&r.state, 0.5e-5, 0.0);
//! assert!((u.traction_n - 0.375e6).abs() < 1e-6);
//! // Energy: stored (secant triangle) + dissipated = work done along the envelope.
//! let work = 0.5 * (1e6 + 0.75e6) * 1e-5;
//! assert!((r.reversible_energy + r.state.dissipated_energy() - work).abs() < 1e-12);
//! // Complete failure: the traction vanishes, the state says so, contact remains.
//! let f = law.evaluate(&r.state, 5e-5, 0.0);
//! assert!(f.traction_n == 0.0 && f.state.is_failed());
//! let c = law.evaluate(&f.state, -1e-8, 0.0);
//! assert!(c.traction_n < 0.0);
//! ```
//!
//! ## Numerical safety
//! Cut-offs are applied before any power, so no NaN arises for separations 0, exactly δ,
//! beyond δ or negative; NaN separations are treated as 0. For α < 2 (β < 2) the envelope
//! tangent ∝ (1−x)^(α−2) diverges as x → 1⁻; since x ≥ 1 is failure (tangent 0) the
//! largest value is reached at 1 − x = 2⁻⁵³ and is finite (construction rejects parameters
//! for which even that overflows). The divergence is a negative (softening) stiffness, which
//! does not limit an explicit step; [`PprLaw::max_stiffness`] bounds the positive stiffness.
//!
//! ## Energy
//! The response reports the reversible energy (recoverable by unloading each mode along its
//! own line at the current value of the other separation; on the pre-peak branch of the
//! intrinsic law, Ψ itself), the state the dissipated energy. Dissipation is charged when the
//! history grows, in closed form from the pure-mode envelope, scaled by the current coupling
//! factor of the other mode. It is exact on single-mode paths, non-decreasing by construction
//! on every path (increments are ≥ 0), and equals φ at complete failure in a single mode. On
//! non-proportional mixed-mode paths the 2012 rules are not derived from a potential
//! (the unloading tangent is non-symmetric), so stored + dissipated energy need not equal the
//! work done there.

#![warn(missing_docs)]

mod law;
mod mode;
mod params;

pub use law::{PprLaw, PprResponse, PprState};
pub use params::{PprError, PprParameters};

/// Characteristic opening δ = α φ / σ (m) of the extrinsic PPR law
/// (seed Eq. 2, the intrinsic law with λ → 0).
///
/// ```
/// let d = hydrofrac_ppr::extrinsic_final_opening(20.0, 1.0e6, 2.0).unwrap();
/// assert!((d - 4.0e-5).abs() < 1e-18);
/// ```
pub fn extrinsic_final_opening(phi: f64, sigma: f64, alpha: f64) -> Result<f64, PprError> {
    let p = PprParameters::extrinsic(phi, phi, sigma, sigma, alpha, alpha);
    p.validate()?;
    Ok(alpha * phi / sigma)
}
