//! # hydrofrac-analytic — reference solutions for hydraulic fracturing
//!
//! The independent references every hydrofrac validation compares against:
//!
//! * **Plane-strain KGD** (zero lag, impermeable, Newtonian, total rate Q0 split into two
//!   wings): scalings ([`KgdParams`]), the K-vertex closed form ([`KgdParams::k_vertex`]), the
//!   M-vertex series of Garagash & Detournay 2005 ([`MVertexSeries`]), the **universal
//!   solution for any toughness** solved numerically ([`UniversalKgd`], [`UniversalSolver`],
//!   dimensional wrapper [`KgdSolution`]) and Dontsov's 2017 closed form ([`dontsov()`]).
//! * **Sneddon's** pressurised crack and the **shut-in arrest** ([`sneddon_opening`],
//!   [`sneddon_volume`], [`shut_in_arrest`]).
//! * **Channel flows**: Poiseuille, Couette, the cubic law and slots of varying aperture
//!   ([`cubic_law_flux`], [`slot_flux`], …).
//!
//! ## KGD in one paragraph
//!
//! With E′ = E/(1−ν²), μ′ = 12μ, K′ = (32/π)^{1/2}K_Ic, the toughness
//! K = K′/(E′³μ′Q0)^{1/4} is time-free, so the solution is self-similar at every K:
//! ℓ = γ(K) L_m, w(0) = Ω(0;K) W_m, p(0) = Π(0;K) P_m, with L_m = (E′Q0³t⁴/μ′)^{1/6},
//! W_m = (μ′Q0³t²/E′)^{1/6}, P_m = (μ′E′²/t)^{1/3}. The universal solution solves
//! Ω̄³(−Π′) = ⅔ξΩ̄ + ∫_ξ¹Ω̄ (lubrication), Π = (1/4π)PV∫Ω̄′/(ξ−s) (elasticity),
//! 2γ²∫₀¹Ω̄ = 1 (volume) and Ω̄ → Kγ^{−1/2}(1−ξ)^{1/2} (LEFM tip) by collocation (see
//! [`universal`]). K → 0 gives the M-vertex (γ = 0.61541, Ω(0) = 1.12583, Π(0) = 0.54482),
//! K → ∞ the K-vertex (ℓ = 0.93239 L_k, w(0) = 0.68278 W_k, p = 0.18307 P_k).
//!
//! Solve once per K (≈ 0.1–3 s; memoised per process, so a second solve of the same K costs a
//! clone), then evaluate at any time for free:
//!
//! ```
//! use hydrofrac_analytic::{KgdParams, KgdSolution};
//! // Gel / glycerol scene (kgd.md §7, scene A: K = 0.3474).
//! let k_ic = 139.7; // Pa·√m
//! let p = KgdParams::new(100e3, 0.2, 1.0, k_ic, 2.0e-4).unwrap();
//! let sol = KgdSolution::new(p).unwrap();
//! let at = sol.inlet(4.0).unwrap(); // ℓ, w(0), p(0) at t = 4 s
//! assert!((at.length - 0.0993).abs() < 5e-4);
//! assert!((at.opening - 5.58e-3).abs() < 3e-5);
//! assert!((at.pressure - 1741.0).abs() < 10.0);
//! // A profile point: w(ℓ/2, t).
//! let w_half = sol.opening(0.5 * at.length, 4.0).unwrap();
//! assert!(w_half > 0.75 * at.opening && w_half < 0.85 * at.opening);
//! ```
//!
//! Every function validates its inputs and returns a typed [`AnalyticError`]; nothing panics
//! on user input or prints.

#![warn(missing_docs)]

pub mod channel;
pub mod dontsov;
pub mod error;
pub mod kgd;
pub mod sneddon;
pub mod special;
pub mod universal;

pub use channel::{
    couette_flux, couette_velocity, cubic_law_flux, poiseuille_velocity, slot_flux, slot_flux_fn,
    slot_flux_linear,
};
pub use dontsov::{Dontsov, dontsov};
pub use error::{AnalyticError, Result};
pub use kgd::{
    K_VERTEX_GAMMA, K_VERTEX_OMEGA0, K_VERTEX_PI, KgdParams, KgdSolution, MVertexSeries, Scales,
};
pub use sneddon::{
    ShutIn, shut_in_arrest, sneddon_centre_opening, sneddon_opening, sneddon_stress_intensity,
    sneddon_volume,
};
pub use universal::{
    BasisTerm, DEFAULT_EXTRAPOLATION_MODES, EnergyBalance, ModeExtrapolation, SOLVE_CACHE_LEN,
    SolveReport, UniversalKgd, UniversalOptions, UniversalPoint, UniversalSolver,
    tip_eigen_exponent,
};
