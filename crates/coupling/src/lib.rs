//! # hydrofrac-coupling — the solid–fluid coupling cycle
//!
//! Small traits for a solid model ([`SolidModel`]: gives its crack faces, takes face tractions)
//! and a fluid model ([`FluidModel`]: takes the faces and their motion, returns face tractions),
//! and the staggered [`CouplingCycle`] between them with subcycling (seed §4, Eq. 9): the side
//! with the smaller stable step takes n = ⌊Δt_large/Δt_small⌋ + 1 substeps per step of the other;
//! while it does, the other side's boundary data are interpolated and its own loads reach the
//! other side impulse-averaged. Also: the [`InjectionSchedule`] Q(t) and the
//! [`PressureReference`] (absolute pressure when the solid carries σ0 as initial stress, net
//! pressure p − σ0 otherwise).
//!
//! The exchanged data are plain: [`SolidBoundary`] holds per crack the two faces as
//! [`FacePolyline`]s (node ids, positions, velocities and, for explicit solids, inverse lumped
//! masses), paired station by station — topo's crack-face polylines map onto it one-to-one.
//! [`FaceLoads`] holds one traction vector (Pa, on the solid) per face segment.
//!
//! ## Adapters (cargo features)
//! * `lubrication`: `lubrication::LubricationFluid` makes the cubic-law fluid of
//!   hydrofrac-lubrication a [`FluidModel`] (one crack: the one holding the well).
//! * `fem`: `fem::FemSolid` makes the explicit FEM of hydrofrac-fem a [`SolidModel`]: the
//!   crack holding the well from topo's `cracks()` as paired face polylines with inverse lumped
//!   masses, facet pressures back, and a free-motion prediction of the faces over the coming
//!   fluid step ([`SolidModel::predicted_boundary`]).
//! * `lbm`: `lattice::LatticeFluid` makes the D2Q9 lattice-Boltzmann fluid of hydrofrac-lbm a
//!   [`FluidModel`]: the two crack faces as separate solid objects of a band-limited lattice,
//!   with up-front cost and Mach/δp limit checks and force/moment transfer checks.
//!
//! ## Example: a spring-mass "solid" and a fluid reservoir
//!
//! ```
//! use hydrofrac_coupling::*;
//! // Solid: one face node on a spring; fluid: a pressure proportional to its opening.
//! struct Spring { x: f64, v: f64, f: f64 }
//! impl SolidModel for Spring {
//!     type Error = CouplingError;
//!     fn stable_time_step(&self) -> f64 { 1e-3 }
//!     fn boundary(&self) -> SolidBoundary {
//!         let face = |y: f64, v: f64| FacePolyline {
//!             node_ids: vec![0, 1], positions: vec![[0.0, y], [1.0, y]],
//!             velocities: vec![[0.0, v]; 2], inverse_masses: vec![],
//!         };
//!         SolidBoundary { time: 0.0, cracks: vec![CrackFaces {
//!             upper: face(self.x, self.v), lower: face(0.0, 0.0), well_station: None }],
//!             well: Well::default() }
//!     }
//!     fn apply_loads(&mut self, l: &FaceLoads) -> Result<(), CouplingError> {
//!         self.f = l.cracks[0].upper[0][1]; Ok(())
//!     }
//!     fn advance(&mut self, dt: f64) -> Result<(), CouplingError> {
//!         self.v += dt * (self.f - 100.0 * self.x); self.x += dt * self.v; Ok(())
//!     }
//! }
//! struct Reservoir { p: f64 }
//! impl FluidModel for Reservoir {
//!     type Error = CouplingError;
//!     fn stable_time_step(&self) -> f64 { 1e-2 }
//!     fn update_geometry(&mut self, _b: &SolidBoundary, _s: &FluidStep) -> Result<(), CouplingError> { Ok(()) }
//!     fn advance(&mut self, _dt: f64, _q: f64) -> Result<(), CouplingError> { Ok(()) }
//!     fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, CouplingError> {
//!         let mut l = FaceLoads::zeros_like(b);
//!         l.cracks[0].upper[0] = [0.0, self.p]; Ok(l)
//!     }
//! }
//! let cfg = CycleConfig { max_step: 1.0, schedule: InjectionSchedule::constant(0.0).unwrap(),
//!     pressure_reference: PressureReference::Absolute, load_interpolation: LoadInterpolation::Hold,
//!     fluid_substeps: FluidSubsteps::Interpolated };
//! let mut c = CouplingCycle::new(Spring { x: 0.0, v: 0.0, f: 0.0 }, Reservoir { p: 1.0 }, cfg).unwrap();
//! let r = c.step().unwrap();
//! assert_eq!(r.subcycling, Subcycling::Solid(11)); // ⌊1e-2/1e-3⌋ + 1
//! // impulse delivered = p · length · Δt
//! assert!((r.impulse_to_solid[1] - 1.0 * 1.0 * 1e-2).abs() < 1e-15);
//! ```

#![warn(missing_docs)]

mod cycle;
mod faces;
#[cfg(feature = "fem")]
pub mod fem;
#[cfg(feature = "lbm")]
pub mod lattice;
#[cfg(feature = "lubrication")]
pub mod lubrication;
mod schedule;

pub use cycle::{
    CouplingCycle, CycleConfig, CycleReport, FluidSubsteps, LoadInterpolation, Subcycling,
};
pub use faces::{
    CrackFaces, CrackLoads, FaceLoads, FacePolyline, PressureReference, SolidBoundary, Well,
};
pub use schedule::{InjectionSchedule, Interpolation};

use thiserror::Error;

/// Errors raised while setting up or running a coupling cycle.
#[derive(Debug, Error)]
pub enum CouplingError {
    /// A time step that is not strictly positive and finite.
    #[error("{field} = {value} s must be finite and > 0")]
    TimeStep {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A bad injection schedule point.
    #[error("schedule point {index}: {reason}")]
    Schedule {
        /// Index of the point.
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// Faces of a crack that are not paired station by station, or inconsistent arrays.
    #[error("crack {crack}: {reason}")]
    Faces {
        /// Index of the crack.
        crack: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// The fluid's loads changed shape between substeps (cannot be averaged).
    #[error("fluid loads changed shape between substeps")]
    LoadShape,
    /// An error of the solid model.
    #[error("solid model: {0}")]
    Solid(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// An error of the fluid model.
    #[error("fluid model: {0}")]
    Fluid(#[source] Box<dyn std::error::Error + Send + Sync>),
}

/// A solid that exposes its crack faces and takes face tractions (e.g. an explicit FEM).
pub trait SolidModel {
    /// The model's error type.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Largest stable step (s) of the solid alone (e.g. the explicit critical step × safety).
    fn stable_time_step(&self) -> f64;
    /// The crack faces and the well now.
    fn boundary(&self) -> SolidBoundary;
    /// Sets the face tractions (on the faces of the last [`SolidModel::boundary`]) held during
    /// the following [`SolidModel::advance`] calls.
    fn apply_loads(&mut self, loads: &FaceLoads) -> Result<(), Self::Error>;
    /// Advances the solid by `dt` (s).
    fn advance(&mut self, dt: f64) -> Result<(), Self::Error>;
    /// Advances by `dt` (s) in two parts, so that a fluid can step on the new faces while the
    /// solid finishes: returns `true` if the step is left unfinished, with
    /// [`SolidModel::boundary`] already giving the faces at t + dt — shape, node ids, positions,
    /// inverse masses and time final; the velocities may still be those of the start — and the
    /// caller then calls [`SolidModel::finish_advance`] before anything else but `boundary`;
    /// `false` if the step is complete (as [`SolidModel::advance`]). The two parts must give
    /// the same state as `advance`. Default: `advance`, `false`.
    fn begin_advance(&mut self, dt: f64) -> Result<bool, Self::Error> {
        self.advance(dt)?;
        Ok(false)
    }
    /// Finishes a step that [`SolidModel::begin_advance`] left unfinished (default: nothing
    /// to do, as the default `begin_advance` never leaves one).
    fn finish_advance(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
    /// The faces as the solid predicts them after `n` substeps of `h` (s) under the loads it
    /// holds now (its *free* motion: no load change from the fluid). The fluid adds its own load
    /// change through [`FluidStep::response_time2`]. Default: linear extrapolation x + n h v,
    /// which ignores the solid's acceleration over the step; an explicit solid should override it
    /// with its integrator's own prediction (the FEM adapter does).
    fn predicted_boundary(&self, h: f64, n: u64) -> SolidBoundary {
        self.boundary().extrapolate(h * n as f64)
    }
    /// Response time² (s²) of the solid to a load change held with weights `theta[k]` over the
    /// `theta.len()` substeps of `h`: a face node of inverse mass m⁻¹ moves by
    /// `response_time2 · m⁻¹ · δF`. Default h² Σₖ θₖ (n − k) (symplectic Euler: the kick of
    /// substep k acts on the positions of substeps k … n−1); velocity Verlet gives
    /// h² Σₖ θₖ (n − k − ½).
    fn response_time2(&self, h: f64, theta: &[f64]) -> f64 {
        let n = theta.len();
        h * h
            * theta
                .iter()
                .enumerate()
                .map(|(k, th)| th * (n - k) as f64)
                .sum::<f64>()
    }
}

/// A fluid that takes the crack faces and their motion and returns face tractions.
pub trait FluidModel {
    /// The model's error type.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Largest stable step (s) of the fluid alone (an accuracy limit for implicit fluids).
    fn stable_time_step(&self) -> f64;
    /// Takes the faces as they will be at the end of the coming step.
    fn update_geometry(
        &mut self,
        boundary: &SolidBoundary,
        step: &FluidStep,
    ) -> Result<(), Self::Error>;
    /// Advances the fluid by `dt` (s) with total well rate `rate` (m²/s, both wings).
    fn advance(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error>;
    /// [`FluidModel::advance`] when the caller will not ask for [`FluidModel::loads`] before
    /// the next `advance`: a fluid may skip evaluating them (the lattice's face forces are
    /// a sampling pass over the faces' cells). Default: `advance`.
    fn advance_without_loads(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        self.advance(dt, rate)
    }
    /// Tractions on the faces of `boundary` (absolute pressure), acting on the solid.
    fn loads(&self, boundary: &SolidBoundary) -> Result<FaceLoads, Self::Error>;
}

/// What the cycle tells a fluid about its coming step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidStep {
    /// Length of the coming fluid step (s).
    pub dt: f64,
    /// Solid response time² (s²): a load change δF applied by the fluid at this step moves a
    /// face node of inverse mass m⁻¹ by `response_time2 · m⁻¹ · δF` by the end of the solid's
    /// substeps over the same interval (h² Σₖ θₖ (n − k) for n explicit substeps of h with load
    /// weights θₖ). 0 when the solid has already moved (fluid subcycling): the fluid's loads reach
    /// it only at its next step.
    pub response_time2: f64,
}

/// Substeps n = ⌊Δt_large/Δt_small⌋ + 1 the fast side takes per step of the slow side (seed Eq. 9).
///
/// ```
/// assert_eq!(hydrofrac_coupling::substeps(1e-6, 3e-7).unwrap(), 4);
/// ```
pub fn substeps(dt_large: f64, dt_small: f64) -> Result<u64, CouplingError> {
    for (field, value) in [("dt_large", dt_large), ("dt_small", dt_small)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(CouplingError::TimeStep { field, value });
        }
    }
    let n = (dt_large / dt_small).floor() + 1.0;
    if n > u64::MAX as f64 {
        return Err(CouplingError::TimeStep {
            field: "dt_small (ratio overflows)",
            value: dt_small,
        });
    }
    Ok(n as u64)
}
