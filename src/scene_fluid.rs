//! The fluid of a KGD scene: the lubrication (cubic-law) fluid or the lattice-Boltzmann one,
//! behind one [`FluidModel`] so that the scene, its cycle and its outputs are shared.

use hydrofrac_coupling::lattice::{LatticeError, LatticeFluid};
use hydrofrac_coupling::lubrication::{LubricationAdapterError, LubricationFluid};
use hydrofrac_coupling::{FaceLoads, FluidModel, FluidStep, SolidBoundary};
use thiserror::Error;

/// The fluid model a scene runs (`fluid.model`).
#[derive(Debug, Clone)]
pub enum SceneFluid {
    /// The implicit cubic-law fluid (`hydrofrac-lubrication`), boxed like the lattice.
    Lubrication(Box<LubricationFluid>),
    /// The D2Q9 lattice-Boltzmann fluid (`hydrofrac-lbm`), boxed: it owns the lattice.
    Lattice(Box<LatticeFluid>),
}

/// An error of the scene's fluid.
#[derive(Debug, Error)]
pub enum SceneFluidError {
    /// The lubrication fluid failed.
    #[error(transparent)]
    Lubrication(#[from] LubricationAdapterError),
    /// The lattice fluid failed.
    #[error(transparent)]
    Lattice(#[from] LatticeError),
}

impl SceneFluid {
    /// The lubrication fluid, if this is one.
    pub fn lubrication(&self) -> Option<&LubricationFluid> {
        match self {
            SceneFluid::Lubrication(f) => Some(f),
            SceneFluid::Lattice(_) => None,
        }
    }
    /// The lattice fluid, if this is one.
    pub fn lattice(&self) -> Option<&LatticeFluid> {
        match self {
            SceneFluid::Lattice(f) => Some(f),
            SceneFluid::Lubrication(_) => None,
        }
    }
    /// The lattice fluid, mutably, if this is one.
    pub fn lattice_mut(&mut self) -> Option<&mut LatticeFluid> {
        match self {
            SceneFluid::Lattice(f) => Some(f),
            SceneFluid::Lubrication(_) => None,
        }
    }
}

impl FluidModel for SceneFluid {
    type Error = SceneFluidError;

    fn stable_time_step(&self) -> f64 {
        match self {
            SceneFluid::Lubrication(f) => f.stable_time_step(),
            SceneFluid::Lattice(f) => f.stable_time_step(),
        }
    }

    fn update_geometry(&mut self, b: &SolidBoundary, step: &FluidStep) -> Result<(), Self::Error> {
        match self {
            SceneFluid::Lubrication(f) => Ok(f.update_geometry(b, step)?),
            SceneFluid::Lattice(f) => Ok(f.update_geometry(b, step)?),
        }
    }

    fn advance(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        match self {
            SceneFluid::Lubrication(f) => Ok(f.advance(dt, rate)?),
            SceneFluid::Lattice(f) => Ok(f.advance(dt, rate)?),
        }
    }

    fn advance_without_loads(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        match self {
            SceneFluid::Lubrication(f) => Ok(f.advance_without_loads(dt, rate)?),
            SceneFluid::Lattice(f) => Ok(f.advance_without_loads(dt, rate)?),
        }
    }

    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, Self::Error> {
        match self {
            SceneFluid::Lubrication(f) => Ok(f.loads(b)?),
            SceneFluid::Lattice(f) => Ok(f.loads(b)?),
        }
    }
}
