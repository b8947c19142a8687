//! # hydrofrac-lubrication — cubic-law flow in a plane-strain fracture
//!
//! One-dimensional finite volumes along the crack path, mobility w³/(12μ), with the pressure
//! solved **implicitly** each step (a tridiagonal system, Thomas algorithm), designed to be
//! staggered with an explicit solid: the solid hands over the apertures at the end of the step
//! (and optionally their compliance to the pressure), the fluid returns one pressure per face
//! segment (cell) and, interpolated, per station.
//!
//! ## Equations
//!
//! Stations s₀ < … < s_N are the crack-face node stations; cell i = [sᵢ, sᵢ₊₁] has length Lᵢ.
//! The fluid in a cell is kept as a *reference volume* Mᵢ = mass/ρ₀ with the linear equation of
//! state ρ/ρ₀ = 1 + c_f (p − p_ref) (c_f physical, e.g. water 4.5e-10 1/Pa,
//! [`WATER_COMPRESSIBILITY`]). Backward Euler in p gives, per wet cell,
//!
//! ```text
//! Mᵢⁿ⁺¹ = Mᵢⁿ + Δt [ Sᵢ + T_{i−½}(p_{i−1} − pᵢ) + T_{i+½}(p_{i+1} − pᵢ) ]ⁿ⁺¹,
//! Mᵢⁿ⁺¹ = Vᵢⁿ⁺¹ [1 + c_f (pᵢⁿ⁺¹ − p_ref)]          (linearised about pⁿ when a compliance is given)
//! ```
//!
//! with Vᵢ = Lᵢ (wᵢ + wᵢ₊₁)/2 (stations) or Lᵢ wᵢ (cells). The face transmissivity is the exact
//! series resistance of the two half cells, T = 1 / (12μ ∫ dx/w³), with ∫₀ᵈ dx/w³ = d(a+b)/(2a²b²)
//! for an aperture linear from a to b — exact for piecewise-linear (or constant) apertures, and
//! zero across a closed station, which makes w → 0 harmless. The new fluid is updated from the
//! fluxes, so Σ M changes by exactly Δt·(injection + boundary inflow): the scheme is conservative
//! to round-off. Injection: a half model ([`Well::SymmetryPlane`]) receives Q/2 in cell 0; a full
//! model ([`Well::Station`]) puts Q/2 in each wing.
//!
//! **Front.** Zero lag by default: every open cell is wet and the front is the crack tip. With
//! [`FrontModel::Lag`], cells whose pressure would fall below a cavitation pressure are held at
//! it and fill progressively (an active-set iteration); the front is inside the first partly
//! filled cell. Cells with zero volume are dry (no fluid, no flow); fluid of a cell that closes is
//! handed to the nearest open cell (or counted as trapped), so the balance stays exact.
//!
//! **Staggering with an explicit solid.** An explicit solid fed a pressure computed from its
//! current apertures sees the fluid as a spring of stiffness ~ 1/(c_f w) per unit length, far
//! stiffer than the rock for water (the staggered loop then diverges unless the solid's step
//! shrinks by orders of magnitude). The cure used here is exact for lumped-mass explicit solids:
//! the solid also hands its *compliance* c (Δw = c Δp̄ over the coming step, known from its
//! lumped masses), the fluid solves the pressure for which the aperture the solid will reach
//! holds the fluid, and the loop is stable at the solid's own step (see the `staggered_*` tests
//! and `docs/validation/lubrication.md`).
//!
//! ## Example: a rigid slot filled by a well
//!
//! ```
//! use hydrofrac_lubrication::*;
//! let stations: Vec<f64> = (0..=20).map(|i| i as f64 * 0.01).collect();
//! let fluid = Fluid::new(1.0, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap();
//! let mut s = LubricationSolver::new(LubricationConfig::new(stations, fluid, Well::SymmetryPlane)).unwrap();
//! let w = vec![1e-3; 21];
//! s.fill(&Geometry::stations(&w), 0.0).unwrap();
//! for _ in 0..10 {
//!     s.step(1e-3, 2e-6, &Geometry::stations(&w)).unwrap();
//! }
//! let b = s.balance();
//! // injected (Q/2 · t) = stored increase, to round-off
//! assert!((b.stored - b.initial - b.injected).abs() < 1e-12 * b.stored);
//! // a rigid slot can only store injected fluid by compression: p rises by ΔM/(c_f V)
//! let p = s.cell_pressures()[10];
//! assert!((p - b.injected / (GLYCEROL_COMPRESSIBILITY * b.fracture_volume)).abs() < 1e-3 * p);
//! ```

#![warn(missing_docs)]

mod error;
mod fluid;
mod solver;

pub use error::LubricationError;
pub use fluid::{Fluid, GLYCEROL_COMPRESSIBILITY, WATER_COMPRESSIBILITY, cubic_law_flux};
pub use solver::{
    Apertures, Boundary, CellState, FrontModel, Geometry, LubricationConfig, LubricationSolver,
    StabilisationKind, StepReport, VolumeBalance, Well,
};
