//! # hydrofrac-lbm — D2Q9 incompressible lattice Boltzmann with partially saturated cells
//!
//! The fluid solver of hydrofrac: the He–Luo incompressible D2Q9 model written in pressure
//! distributions p_α = c_s² f_α (seed paper Eqs. 4–6), with Noble–Torczynski partially
//! saturated cells (PSM) for moving crack faces. Everything inside [`Lattice`] is in lattice
//! units (Δx = Δt = ρ0 = 1, c_s² = 1/3, p0 = 1/3); [`Units`] converts from and to SI.
//!
//! ## Model
//! Per cell, with δp = Σ_α p̃_α (the stored deviations p̃_α = p_α − w_α p0) and
//! p0 u = Σ_α e_α p̃_α + c_s² F/2:
//!
//! p_α(x + e_α, t + 1) = p_α − (1 − ΣB_s) Ω^f_α + Σ_s B_s Ω^s_α + S_α,
//!
//! * equilibrium p^eq_α = w_α \[p + p0 (3 e·u + 4.5 (e·u)² − 1.5 u²)\] (velocity divided by the
//!   constant p0, which removes the O(δρ) compressibility error);
//! * Ω^f: BGK (1/τ)(p_α − p^eq_α) or TRT ([`Collision`]); ν = c_s² (τ − ½);
//! * B_s = ε_s(τ − ½)/((1 − ε_s) + (τ − ½)) (seed Eq. 7) per object s sharing the cell;
//! * Ω^s_α = \[p_{−α} − p^eq_{−α}(p, u)\] − \[p_α − p^eq_α(p, v_s)\] — Noble–Torczynski, with the
//!   solid equilibrium in direction **+α** (the seed's printed Eq. 8 has −α, which drags the
//!   fluid against a moving wall; it is kept as [`SolidOperator::SeedPrinted`] only to show it);
//! * S_α: Guo forcing with F weighted by the fluid fraction 1 − Σε_s; injection sources add
//!   w_α p0 Q_c.
//!
//! **Deep solid cells are inactive.** A cell with Σε = 1 holds no fluid; its neighbours bounce
//! back from it (half-way, with the solid's velocity: p_α = p*_{−α} + 2 w_α ρ0 e_α·v_s). The
//! NT operator applied in fully covered cells would make the rock a Darcy medium (k = ν/2),
//! so a pressurised crack would leak. The rule is continuous as ε → 1: a PSM cell at B → 1
//! reflects its non-equilibrium part, and its wall sits at the cell face like the bounce-back
//! that replaces it. When a cell closes (ε reaches 1) its fluid Σp̃ is handed to its active
//! neighbours; a cell that opens starts at the mean pressure of its active neighbours and the
//! solid's velocity ([`GeometryUpdate`] reports both).
//!
//! **Forces.** Momentum exchange per object and per edge ([`Lattice::object_forces`],
//! [`Lattice::edge_forces`]): the PSM part F = −(1/c_s²) Σ B_s Σ_α Ω^s_α e_α plus the
//! bounce-back links. In a resting partial cell Ω^s = 0, so the static load lands on the
//! links behind the partial cells — or nowhere where there are none (thin ligaments, the tip).
//! A coupling must use the **face traction** [`Lattice::face_forces`] (sampled δp and viscous
//! stress along each edge), which carries δp·L exactly at rest.
//!
//! **Under-resolved gaps (opt-in).** A slot spanned by one to three partial cells is far more
//! permeable than the cubic law (×1.6 at one cell, ×3.6 at half a cell on a taper at τ = 0.8):
//! the lattice cannot hold the parabola, so it misses most of the wall friction. With
//! `Config::gap_closure = Some(GapClosure::default())` every *gap* — a vertical run of active
//! cells in one column, bounded by solid cells, of aperture w = Σ(1 − ε) below 8 cells — gets
//! a Darcy drag along the gap F = −k (u_x − v̄_x) e_x (v̄: mean wall velocity; semi-implicit
//! Guo forcing, mass-free; its reaction goes to the two walls, [`ObjectForce::drag`]). k is
//! *derived*, not fitted: it is the value for which the x-invariant slot with that column's
//! cross-section carries the cubic-law flux G w³/(12μ), found from the exact steady state of
//! that slot under this very kernel (a 3n × 3n linear solve of the x-odd populations; see
//! [`GapClosure`]). The gap cells collide with TRT (Λ = 3/16, same viscosity) whatever the
//! lattice's collision, so that every under-resolved gap is too permeable and k > 0 closes it
//! (BGK at τ = 0.6 makes one-cell gaps too *tight*, which no stable drag can open).
//! Calibrated on uniform slots only, it brings linear and parabolic tapers from 10 cells
//! down to ¼ cell, centred on a cell face or a cell row, within 5 % of the cubic-law flux
//! and wall load at τ = 0.6–1 (`docs/validation/lbm.md`).
//! [`Lattice::closed_gaps`] lists the gaps, their k and the flux ratios with and without it.
//!
//! ## Example: Poiseuille flow between two sub-cell PSM walls
//! ```
//! use hydrofrac_lbm::*;
//! let (tau, h, a) = (0.8, 8.0, 2.25);
//! let nu = lattice_viscosity(tau).unwrap();
//! let g = 1e-5; // pressure drop per cell along x
//! let mut cfg = Config::new(1, 14, tau); // one x-periodic column: an x-invariant slot
//! cfg.pressure_drop_x = g;
//! let mut lat: Lattice = Lattice::new(cfg).unwrap();
//! lat.set_objects(vec![
//!     SolidObject::rectangle(-1.0, -1.0, 2.0, a, [0.0; 2]).unwrap(),
//!     SolidObject::rectangle(-1.0, a + h, 2.0, 15.0, [0.0; 2]).unwrap(),
//! ]).unwrap();
//! lat.run(6000).unwrap();
//! // cubic law Q = G w³ / (12 μ): hydraulic aperture within 0.1 cell of the geometric one
//! let q = lat.flux_through_column_face(0);
//! let w = (12.0 * nu * q / g).cbrt();
//! assert!((w - h).abs() < 0.1, "w = {w}");
//! // steady state: the walls take the momentum the pressure drop puts in
//! let fx: f64 = lat.object_forces().iter().map(|f| f.total()[0]).sum();
//! assert!(fx > 0.0);
//! ```
//!
//! ## Performance
//! Two grids, structure of arrays within each row (layout `\[y\]\[α\]\[x\]`), fused pull stream–collide;
//! rows run in parallel with rayon and every reduction is summed in row order, so results do
//! not depend on the thread count. Each row is split into runs of plain fluid cells and
//! special cells: a run is updated by a branch-free loop over contiguous, shifted row
//! slices (one per direction, no index arithmetic or bounds checks), which LLVM vectorises;
//! on x86_64 it is dispatched at run time to an AVX2 build of the same code (no FMA
//! contraction, so results are bit-identical to the baseline build). Partial cells, cells
//! next to solids and boundary cells go through a general path with precomputed links.
//! Storage may be `f32` (`Lattice<f32>`), computation is always f64.
//!
//! **Shared cells.** When several objects cut one cell, the weight is taken from the cell's
//! total solid fraction, B_total = B(Σε_s), and split in proportion to ε_s (with one object
//! this is B(ε_s)); summing per-object B(ε_s) would count the other face's solid as fluid.
#![warn(missing_docs)]
// Direction loops index several D2Q9 tables (E, W, OPP) at once; iterators would obscure them.
#![allow(clippy::needless_range_loop)]

mod closure;
pub mod d2q9;
mod error;
pub mod geometry;
pub mod lattice;
pub mod units;

pub use error::LbmError;
pub use geometry::SolidObject;
pub use lattice::{
    Bc, CLOSED_MASS_REACH, CellCopy, CellState, ClosedGap, Collision, Config,
    DEFAULT_MIN_CELLS_PER_TASK, DEFAULT_MIN_FLUID_FRACTION, Fields, GAP_TRT_MAGIC, GapClosure,
    GeometryUpdate, Lattice, ObjectForce, Real, RunSummary, Side, SolidOperator, SolidShare,
    WallVolumeCorrection, Weighting, kind, weight,
};
pub use units::{LimitReport, Limits, TimeStep, Units, Warning, check_limits};

/// Lattice kinematic viscosity ν = c_s² (τ − ½) = (τ − ½)/3 for a relaxation time τ.
///
/// ```
/// assert!((hydrofrac_lbm::lattice_viscosity(0.8).unwrap() - 0.1).abs() < 1e-15);
/// ```
pub fn lattice_viscosity(tau: f64) -> Result<f64, LbmError> {
    if !(tau > 0.5 && tau.is_finite()) {
        return Err(LbmError::Tau { value: tau });
    }
    Ok((tau - 0.5) / 3.0)
}
