//! The coupled plane-strain KGD scene: explicit FEM + extrinsic PPR cohesive insertion along
//! `y = 0` + the implicit cubic-law fluid, built from a [`SceneSpec`].
//!
//! ## Set-up (every choice is in `docs/validation/scenes.md`)
//! * **Solid**: the full plane-strain body (both crack faces), a [`GradedRectangle`] of
//!   `mesh.width × mesh.height` with fine cells `h ≤ mesh.h_fine` along `|x| ≤
//!   mesh.fine_half_length`, all four edges fixed (the domain must be ≥ 10 ℓ(T); the clamped
//!   boundary stiffens the crack: p(0) +3–4 % at T with the edges at 5 ℓ(T), +1 % at 15 ℓ(T),
//!   so the shipped scenes use 30 ℓ(T)). Density ρ_s × `solid.mass_scaling`. The
//!   in-situ stress σ0 enters as an isotropic initial stress (−σ0) and as the fluid's reference
//!   pressure; the fluid loads the faces with the absolute pressure.
//! * **Well**: the crack-line facets whose midpoints lie within `injection.well_half_length`
//!   of x = 0 are cut (a traction-free slot); the solid starts in static equilibrium with the
//!   slot pressurised at `numerics.well_prepressure × σ_c` (+ σ0), and the slot is filled with
//!   fluid at that pressure, so it is open at t = 0 (time origin = injection start).
//! * **Fracture**: only the other crack-line facets may fracture (the KGD path is known),
//!   extrinsically: the PPR law (α = β = `cohesive.shape`, φn = φt = G_c, σmax = τmax = σ_c) is
//!   inserted where the facet traction reaches σ_c (seed criterion: t_n ≥ σ_c or |t_s| ≥ τ_c).
//! * **Fluid**: [`LubricationFluid`] on the crack holding the well, Q0 split into the two wings
//!   at the well, with the explicit solid's compliance: cells on the facets with the pressure-jump
//!   stabilisation (default), or centred on the face stations (`numerics.station_cells`); zero
//!   lag, a cavitating tip cell (`numerics.tip_lag`) or cavitation in every cell
//!   (`numerics.fluid_lag`) at `numerics.cavitation_pressure`. Default (`numerics.lockstep`): one
//!   fluid solve per FEM step with rekicked loads ([`FemSolid::with_rekicked_loads`]); otherwise
//!   the solid subcycles (the fluid step is `numerics.fluid_step_ratio` FEM steps). Either way
//!   the solid hands the fluid its predicted free face positions ([`FemSolid`]).
//! * **Or the lattice** (`fluid.model = "lattice"`, section `[lattice]`): the D2Q9
//!   lattice-Boltzmann fluid ([`LatticeFluid`]) on the band over the fracturable zone, Δx =
//!   w(0, T)/10 by default, carrying p − σ0, with a cavitation floor at
//!   `numerics.cavitation_pressure` when `numerics.fluid_lag`; the FEM steps at
//!   `lattice.lattice_steps_per_fem_step` lattice steps and the lattice subcycles (one: lockstep).
//!   Priced before anything is allocated: a scene above `lattice.max_steps` or beyond the
//!   lattice's Mach or δp/p0 limits is refused with [`KgdError::LatticeTooExpensive`].
//!
//! ## Summary
//! [`Summary`] holds the errors against the universal solution at the outputs in
//! [T_c/4, T_c] (T_c = min(T, shut-in)), the log–log slopes, the last output against the two
//! vertex solutions ([`Summary::vertices`]), the arrested state after a shut-in against the
//! arrest reference ([`Summary::shut_in`], [`ShutInCheck`]), and the quasi-static checks.
//!
//! ## Measured half-lengths (per wing, averaged over the two wings)
//! * `fluid_front`: the far edge of the last wet cell reached from the well (zero lag: the
//!   last open cell);
//! * `cohesive_tip`: the end of the fractured path (the last inserted facet's outer node);
//! * `damaged_front`: the outer end of the farthest facet that is cut or fully failed
//!   (both PPR integration points failed);
//! * `opening_tip` (**the one compared** with the LEFM reference): the opening profile's zero,
//!   located inside an element by extrapolating w^{3/2} linearly through the two outermost
//!   stations with w ≥ 2 % of w(0) — the viscous tip asymptote w ∝ (ℓ − x)^{2/3} of the
//!   reference for K ≲ 1 (kgd.md §2). It falls inside the cohesive zone, where the LEFM tip of
//!   an equivalent crack lies.

use crate::SceneError;
use crate::compare::{log_log_slope, relative_errors};
use crate::output::{CsvTable, LinePlot, Series, SeriesStyle, VtkField, write_text, write_vtk};
use crate::scene::{FluidKind, LatticeCollision, LatticeSubsteps, SceneSpec};
use crate::scene_fluid::SceneFluid;
use hydrofrac_analytic::{KgdParams, KgdSolution, shut_in_arrest};
use hydrofrac_coupling::fem::{FemAdapterError, FemSolid};
use hydrofrac_coupling::lattice::{LatticeConfig, LatticeFluid, Region};
use hydrofrac_coupling::lubrication::{LubricationAdapterError, LubricationFluid};
use hydrofrac_coupling::{
    CouplingCycle, CouplingError, CycleConfig, FluidSubsteps, InjectionSchedule, LoadInterpolation,
    PressureReference, SolidModel, Subcycling,
};
use hydrofrac_fem::{
    Constraint, Dof, ExtrinsicOptions, FemError, InsertionCriterion, Model, StrengthField,
};
use hydrofrac_lubrication::{Fluid, FrontModel, StabilisationKind};
use hydrofrac_ppr::{PprLaw, PprParameters};
use hydrofrac_topo::generate::GradedRectangle;
use hydrofrac_topo::{FacetId, FacetKind, TopoError};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// Errors of building or running a KGD scene.
#[derive(Debug, Error)]
pub enum KgdError {
    /// A bad scene value (names the key).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The mesh cannot hold the crack the scene will grow (names the key and what is needed).
    #[error("scene key `{key}` = {value} m cannot hold the crack: needs >= {needed} m ({why})")]
    MeshTooSmall {
        /// The mesh key.
        key: &'static str,
        /// Its value (m).
        value: f64,
        /// The smallest admissible value (m).
        needed: f64,
        /// Why.
        why: &'static str,
    },
    /// `fluid.model = "lattice"` at a cost above `lattice.max_steps` (or at pressures the
    /// lattice cannot hold at the configured cell size): refused before anything is allocated;
    /// the message says what a lattice run of this scene would cost ([`lattice_budget`]).
    #[error(
        "scene key `fluid.model` = \"lattice\": {reason}; at this scene's pressures a lattice \
         run needs: {budget} (refused before the first step; `lattice.max_steps` = {limit:.1e})"
    )]
    LatticeTooExpensive {
        /// Why the configured lattice was refused.
        reason: String,
        /// The lattice cost of the scene ([`lattice_budget`]).
        budget: hydrofrac_coupling::lattice::ExcursionBudget,
        /// The scene's step limit `lattice.max_steps`.
        limit: f64,
    },
    /// The lattice fluid could not be built or estimated.
    #[error("lattice: {0}")]
    Lattice(#[from] hydrofrac_coupling::lattice::LatticeError),
    /// A scene this builder does not run.
    #[error("scene key `{key}`: {reason}")]
    Unsupported {
        /// The key.
        key: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The threads of [`KgdScene::run_with_spinning_helper`] could not be started.
    #[error("thread pool: {0}")]
    ThreadPool(String),
    /// Mesh generation failed.
    #[error("mesh: {0}")]
    Mesh(#[from] TopoError),
    /// The FEM model rejected a setting.
    #[error("solid: {0}")]
    Fem(#[from] FemError),
    /// The FEM adapter failed.
    #[error("solid adapter: {0}")]
    FemAdapter(#[from] FemAdapterError),
    /// The fluid adapter failed.
    #[error("fluid: {0}")]
    Fluid(#[from] LubricationAdapterError),
    /// The coupling cycle failed.
    #[error("coupling: {0}")]
    Coupling(#[from] CouplingError),
    /// The reference solution failed.
    #[error("reference solution: {0}")]
    Analytic(#[from] hydrofrac_analytic::AnalyticError),
    /// The cohesive law rejected its parameters.
    #[error("cohesive law: {0}")]
    Cohesive(String),
}

/// One sample of the scene's history (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time since injection start (s).
    pub t: f64,
    /// Net fluid pressure at the well, p − σ0 (Pa).
    pub inlet_pressure: f64,
    /// Opening at the well (m).
    pub inlet_aperture: f64,
    /// The compared half-length: the opening profile's tip (m).
    pub half_length: f64,
    /// Fluid front (m).
    pub fluid_front: f64,
    /// Fully damaged front (m).
    pub damaged_front: f64,
    /// Cohesive tip (m).
    pub cohesive_tip: f64,
    /// Injected volume ∫Q dt (m²).
    pub injected: f64,
    /// Fluid volume in the fracture, fluid's account (m²).
    pub fracture_volume: f64,
    /// Opening integral ∫w dx of the solid's faces (m²).
    pub solid_volume: f64,
    /// Fluid balance residual (stored − initial − injected − inflow + trapped) ÷ injected.
    pub balance: f64,
    /// Kinetic energy (J/m).
    pub kinetic: f64,
    /// Strain energy (J/m).
    pub strain: f64,
    /// Cohesive dissipation (J/m).
    pub dissipated: f64,
    /// External work (J/m).
    pub external_work: f64,
    /// Energy balance residual (J/m).
    pub energy_residual: f64,
    /// Cohesive elements inserted.
    pub cohesives: usize,
    /// Lattice fluid: largest Mach number so far (NaN for the lubrication fluid).
    pub max_mach: f64,
    /// Lattice fluid: largest |δp|/p0 so far (NaN for the lubrication fluid).
    pub max_dp_over_p0: f64,
    /// Lattice fluid: volume its weak compressibility stores, ΔΣδp/p0 Δx² (m²; NaN otherwise).
    pub lattice_storage: f64,
    /// Lattice fluid: volume of the vapour-filled lag added by the cavitation floor (m²; NaN
    /// otherwise).
    pub cavitated: f64,
    /// Lattice fluid: fluid held by fully solid cells (m²; 0 when the rock holds none; NaN
    /// otherwise).
    pub in_solid_cells: f64,
    /// Lattice fluid: fluid created in cells that opened, initialised at their neighbours'
    /// pressure (m²; NaN otherwise).
    pub created: f64,
    /// Lattice fluid: fluid of cells that closed with no active neighbour to take it (m²; NaN
    /// otherwise).
    pub lost: f64,
    /// Lattice fluid: net volume the wall-volume corrections added (`lattice.wall_volume_correction`;
    /// what the bounce-back links missed of the cells' change of fluid area; part of the
    /// storage, not subtracted; m², 0 when off; NaN otherwise).
    pub wall_correction: f64,
    /// Lattice fluid: change of the crack area that holds no fluid (solid cells with no
    /// active neighbour, mostly below `lattice.min_fluid_fraction` ahead of the fluid front),
    /// booked by the wall-volume correction (m², 0 when off; NaN otherwise).
    pub dry: f64,
}

/// Opening and pressure along the crack at one time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    /// Time (s).
    pub t: f64,
    /// Station x (reference, m).
    pub x: Vec<f64>,
    /// Opening (m).
    pub opening: Vec<f64>,
    /// Net pressure at the stations (Pa).
    pub pressure: Vec<f64>,
}

/// Errors against the reference at one output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Time (s).
    pub t: f64,
    /// Simulated ℓ, w(0), p(0).
    pub sim: [f64; 3],
    /// Reference ℓ, w(0), p(0).
    pub reference: [f64; 3],
    /// Relative errors.
    pub error: [f64; 3],
}

/// The state after shut-in against the arrest reference ([`shut_in_arrest`]: uniform pressure,
/// Sneddon shape, K_I = K_Ic, for the fluid volume in the fracture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShutInCheck {
    /// Shut-in time (s).
    pub shut_in_time: f64,
    /// Simulated ℓ at shut-in (m).
    pub length_at_shut_in: f64,
    /// Fluid volume in the fracture at the end (m², both wings): the arrest reference's volume.
    pub volume: f64,
    /// Reference arrested ℓ, w(0), p(0) (m, m, Pa).
    pub reference: [f64; 3],
    /// Simulated ℓ, w(0), p(0) at the end of the run.
    pub sim: [f64; 3],
    /// Relative errors of `sim` against `reference`.
    pub error: [f64; 3],
    /// Time (s) after which ℓ stayed within one fine element of its final value.
    pub arrest_time: f64,
    /// Largest relative spread of the net pressure along the open crack at the end,
    /// (max − min)/p(0) over the stations with fluid (0 for a uniform pressure; NaN when no
    /// output profile holds an open, wet station).
    pub pressure_spread: f64,
}

/// The lattice fluid's checks over a run (`fluid.model = "lattice"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeReport {
    /// Cell size Δx (m).
    pub dx: f64,
    /// Lattice step Δt (s).
    pub dt: f64,
    /// Relaxation time τ.
    pub tau: f64,
    /// Grid size (cells).
    pub grid: (usize, usize),
    /// Largest Mach number over the run.
    pub max_mach: f64,
    /// Largest |δp|/p0 over the run.
    pub max_dp_over_p0: f64,
    /// At the end, ÷ injected volume: the weakly compressible lattice's storage ΔΣδp/p0 Δx².
    pub storage: f64,
    /// At the end, ÷ injected volume: the vapour-filled lag added by the cavitation floor.
    pub cavitated: f64,
    /// At the end, ÷ injected volume: the net wall-volume correction
    /// (`lattice.wall_volume_correction`; 0 when off).
    pub wall_correction: f64,
    /// At the end, ÷ injected volume: the change of the crack area that holds no fluid,
    /// booked by the wall-volume correction (0 when off).
    pub dry: f64,
    /// Largest fluid in fully solid cells ÷ injected volume over the run.
    pub max_in_solid_cells: f64,
    /// Worst relative force and moment mismatch between the lattice's face forces and the
    /// loads handed to the solid.
    pub worst_transfer: (f64, f64),
    /// Geometry updates of the lattice: (full, wall velocities only; `lattice.geometry_tolerance`).
    pub geometry_updates: (u64, u64),
    /// Geometry updates of the tip zone alone (`lattice.tip_zone`).
    pub tip_geometry_updates: u64,
    /// The cells the lattice covered at the end (the whole grid unless `lattice.band_margin`
    /// > 0) and how often that band grew.
    pub band: ((usize, usize), u64),
}

/// What a finished run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Comparisons at the output times in [T_c/4, T_c], T_c = min(T, shut-in).
    pub comparisons: Vec<Comparison>,
    /// Least-squares log–log slopes of ℓ, w(0), p(0) over those times.
    pub slopes: [f64; 3],
    /// Largest |fluid balance residual| ÷ injected over the run.
    pub max_balance: f64,
    /// Largest |solid ∫w − fluid volume| ÷ fluid volume over the compared times.
    pub max_volume_gap: f64,
    /// Breakdown: time (s) and net inlet pressure (Pa) at the pressure peak before the crack
    /// first grew past the well.
    pub breakdown: (f64, f64),
    /// Largest kinetic/strain energy ratio over the compared times.
    pub max_kinetic_ratio: f64,
    /// ℓ(T)/c_s ÷ T (quasi-static: ≪ 1).
    pub wave_time_ratio: f64,
    /// Largest tip speed over the compared times ÷ Rayleigh speed.
    pub tip_speed_ratio: f64,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// FEM steps and fluid steps.
    pub steps: (u64, u64),
    /// Solid substeps per fluid step (last cycle that subcycled the solid; 0 if none did).
    pub substeps: u64,
    /// Fluid substeps per solid step (last cycle that subcycled the fluid, e.g. a lattice
    /// scene with `lattice.lattice_steps_per_fem_step` > 1; 0 if none did).
    pub fluid_substeps: u64,
    /// Bulk elements of the mesh.
    pub elements: usize,
    /// Fine element size along the crack (m).
    pub h: f64,
    /// The arrest after shut-in (scenes that shut in before their end time).
    pub shut_in: Option<ShutInCheck>,
    /// The lattice's own checks (lattice scenes only).
    pub lattice: Option<LatticeReport>,
    /// The last comparison against the two vertex solutions instead of the universal one:
    /// (t, relative errors of ℓ, w(0), p(0) against the M vertex (K = 0), against the K vertex
    /// (M = 0)) — how far the scene is from either limit.
    pub vertices: Option<(f64, [f64; 3], [f64; 3])>,
}

/// A KGD scene ready to run.
pub struct KgdScene {
    /// The scene.
    pub spec: SceneSpec,
    /// The universal reference at the scene's K.
    pub reference: KgdSolution,
    cycle: CouplingCycle<FemSolid<PprLaw>, SceneFluid>,
    sigma0: f64,
    h: f64,
    elements: usize,
    /// The history (one sample per fluid step, thinned to at most ~2000).
    pub history: Vec<Sample>,
    /// The profiles at the output times.
    pub profiles: Vec<Profile>,
    vtk: Vec<(f64, VtkSnapshot)>,
    fluid_steps: u64,
    last_sub: u64,
    last_fluid_sub: u64,
    wall_s: f64,
    step_log: Option<std::io::BufWriter<std::fs::File>>,
}

#[derive(Debug, Clone)]
struct VtkSnapshot {
    points: Vec<[f64; 2]>,
    triangles: Vec<[u32; 3]>,
    lines: Vec<[u32; 2]>,
    displacement: Vec<[f64; 2]>,
    syy: Vec<f64>,
}

impl KgdScene {
    /// Builds the scene (mesh, solid, fluid, reference). Errors name the offending key.
    pub fn new(spec: &SceneSpec) -> Result<Self, KgdError> {
        spec.validate()?;
        let reference = universal_reference(spec)?;
        // a lattice scene is priced before anything is allocated
        let lattice_cfg = if spec.fluid.model == FluidKind::Lattice {
            Some(lattice_config(spec, &reference)?)
        } else {
            None
        };
        let s = &spec.solid;
        let e_prime = spec.plane_strain_modulus();
        let k_ic = spec.fracture_toughness();
        let q0 = spec.injection.rate;
        // the crack must fit: the longest it gets is ℓ at shut-in, or the arrest length after
        let t_end = spec.run.end_time;
        let t_inj = spec.injection.shut_in_time.min(t_end);
        if t_inj <= 0.0 {
            return Err(KgdError::Unsupported {
                key: "injection.shut_in_time",
                reason: "no injection before shut-in and no initial crack to drive: nothing to run",
            });
        }
        let mut l_max = reference.length(t_inj)?;
        if spec.injection.shut_in_time < t_end {
            let arrest = shut_in_arrest(q0 * t_inj, e_prime, k_ic)?;
            l_max = l_max.max(arrest.length);
        }
        let needed = 1.15 * l_max;
        if spec.mesh.fine_half_length < needed {
            return Err(KgdError::MeshTooSmall {
                key: "mesh.fine_half_length",
                value: spec.mesh.fine_half_length,
                needed,
                why: "the fine, fracturable zone must exceed the largest half-length by 15 %",
            });
        }
        for (key, value) in [
            ("mesh.width", spec.mesh.width),
            ("mesh.height", spec.mesh.height),
        ] {
            if value < 10.0 * l_max {
                return Err(KgdError::MeshTooSmall {
                    key,
                    value,
                    needed: 10.0 * l_max,
                    why: "the domain must be >= 10 times the largest half-length",
                });
            }
        }
        let mesh = GradedRectangle {
            width: spec.mesh.width,
            height: spec.mesh.height,
            h_fine: spec.mesh.h_fine,
            fine_half_length: spec.mesh.fine_half_length,
            fine_half_height: spec.mesh.fine_half_height,
            grading: spec.mesh.grading,
        }
        .build()?;
        let crack_line: Vec<FacetId> = mesh
            .facet_set("crack_line")
            .map(|s| s.to_vec())
            .unwrap_or_default();
        let coords = mesh.coordinates().to_vec();
        let mid_x = |f: FacetId| {
            let [a, b] = mesh.facet_nodes(f);
            0.5 * (coords[a as usize][0] + coords[b as usize][0])
        };
        let h = crack_line
            .first()
            .map(|&f| mesh.facet_length(f))
            .unwrap_or(spec.mesh.h_fine);
        let well: Vec<FacetId> = crack_line
            .iter()
            .copied()
            .filter(|&f| mid_x(f).abs() < spec.injection.well_half_length)
            .collect();
        if well.len() < 2 {
            return Err(KgdError::MeshTooSmall {
                key: "injection.well_half_length",
                value: spec.injection.well_half_length,
                needed: 0.5 * h,
                why: "the well slot must contain at least one crack-line facet per side",
            });
        }
        let well_node = (0..mesh.num_nodes() as u32)
            .find(|&n| {
                let c = coords[n as usize];
                c[0].abs() < 1e-9 * h && c[1].abs() < 1e-9 * h
            })
            .ok_or(KgdError::Unsupported {
                key: "mesh",
                reason: "no mesh node at the well (x = 0, y = 0)",
            })?;
        let fracturable: Vec<FacetId> = crack_line
            .iter()
            .copied()
            .filter(|f| !well.contains(f))
            .collect();
        let others: Vec<FacetId> = (0..mesh.num_facets() as FacetId)
            .filter(|&f| mesh.facet_kind(f) == FacetKind::Interior && !crack_line.contains(&f))
            .collect();
        let elements = mesh.num_elements();
        let material = hydrofrac_fem::ElasticMaterial::plane_strain(
            s.young_modulus,
            s.poisson_ratio,
            s.density * s.mass_scaling,
        )?;
        let c = &spec.cohesive;
        let law = PprLaw::new(PprParameters::extrinsic(
            c.fracture_energy,
            c.fracture_energy,
            c.strength,
            c.strength,
            c.shape,
            c.shape,
        ))
        .map_err(|e| KgdError::Cohesive(e.to_string()))?;
        let mut model = Model::new(mesh, material, law)?;
        let sigma0 = s.confining_stress;
        if sigma0 > 0.0 {
            model.set_initial_stress([-sigma0, -sigma0, 0.0])?;
        }
        for set in ["left", "right", "top", "bottom"] {
            model.constrain_node_set(set, Dof::X, Constraint::Fixed)?;
            model.constrain_node_set(set, Dof::Y, Constraint::Fixed)?;
        }
        model.set_facets_may_fracture(&others, false)?;
        model.set_facets_may_fracture(&fracturable, true)?;
        model.cut_facets(&well)?;
        model.set_mass_damping(spec.numerics.mass_damping)?;
        model.set_safety_factor(spec.numerics.fem_safety)?;
        // pre-pressurised, open well in static equilibrium
        let p_w = spec.numerics.well_prepressure * c.strength;
        let crack_now: Vec<FacetId> = model.mesh().fractured_facets().to_vec();
        if p_w > 0.0 {
            let list: Vec<(FacetId, f64)> = crack_now.iter().map(|&f| (f, p_w + sigma0)).collect();
            model.set_facet_pressures(&list)?;
            let u = model.static_solve()?;
            let v = vec![0.0; u.len()];
            model.set_state(&u, &v)?;
        }
        if spec.numerics.absorbing_boundary {
            // free the far-field edges and put Lysmer dashpots on them (after the static solve,
            // which needs the clamped edges to remove the rigid-body modes)
            let mut edge: Vec<FacetId> = Vec::new();
            for set in ["left", "right", "top", "bottom"] {
                model.constrain_node_set(set, Dof::X, Constraint::Free)?;
                model.constrain_node_set(set, Dof::Y, Constraint::Free)?;
                if let Some(fs) = model.mesh().facet_set(set) {
                    edge.extend_from_slice(fs);
                }
            }
            edge.sort_unstable();
            edge.dedup();
            model.set_absorbing_boundary(&edge)?;
        }
        model.enable_extrinsic(ExtrinsicOptions {
            criterion: InsertionCriterion::Separate,
            check_every: spec.numerics.insertion_check_every,
            strengths: StrengthField::Uniform,
        })?;
        let solid = FemSolid::new(model, well_node, spec.numerics.step_refresh)?;
        // lockstep: the prediction covers one step, exact for the bulk with 2 rings
        let solid = solid.with_prediction_limiter(spec.numerics.prediction_limiter);
        let solid = if spec.numerics.lockstep {
            solid.with_prediction_depth(2).with_rekicked_loads()
        } else {
            solid
        };
        let dt_solid = solid.stable_time_step();
        let schedule = if spec.injection.shut_in_time < t_end {
            InjectionSchedule::constant_then_shut_in(q0, spec.injection.shut_in_time)?
        } else {
            InjectionSchedule::constant(q0)?
        };
        let (fluid, max_step, lockstep) = match lattice_cfg {
            None => {
                let (fluid, max_step) = lubrication_fluid(spec, dt_solid, p_w)?;
                (
                    SceneFluid::Lubrication(Box::new(fluid)),
                    max_step,
                    spec.numerics.lockstep,
                )
            }
            Some(mut lc) => {
                lc.initial_pressure = p_w + sigma0;
                let fluid = LatticeFluid::new(lc)?;
                // the FEM steps at n lattice steps (n = 1: lockstep), far below its own limit:
                // the lattice's artificial compressibility cannot wait for a held-load subcycle
                // of many lattice steps (docs/validation/lattice.md)
                let n = spec.lattice.lattice_steps_per_fem_step;
                // the macro step n Δt_lat (1 − 1e-9), so that the
                // cycle's ⌊Δt/Δt_lat⌋ + 1 substeps are n, each running one lattice step (the
                // lattice keeps its own clock and runs the whole steps nearest to it)
                let dt = fluid.units().dt();
                let (max_step, lockstep) = if n == 1 {
                    (dt, true)
                } else {
                    (f64::from(n) * dt * (1.0 - 1e-9), false)
                };
                (SceneFluid::Lattice(Box::new(fluid)), max_step, lockstep)
            }
        };
        // the lattice's clock sets the FEM step, far below the FEM's limit: the cheap
        // element-wise bound certifies it after insertions (no Lanczos estimate)
        let solid = match fluid {
            SceneFluid::Lattice(_) => solid.with_required_step(max_step)?,
            SceneFluid::Lubrication(_) => solid,
        };
        let cfg = CycleConfig {
            max_step,
            schedule,
            pressure_reference: PressureReference::Absolute,
            load_interpolation: LoadInterpolation::Hold,
            fluid_substeps: match (&fluid, spec.lattice.substeps) {
                (SceneFluid::Lubrication(_), _) | (_, LatticeSubsteps::Interpolated) => {
                    FluidSubsteps::Interpolated
                }
                (_, LatticeSubsteps::LastLoads) => FluidSubsteps::LastLoads,
            },
        };
        let cycle = CouplingCycle::new(solid, fluid, cfg)?.with_lockstep(lockstep);
        Ok(Self {
            spec: spec.clone(),
            reference,
            cycle,
            sigma0,
            h,
            elements,
            history: vec![],
            profiles: vec![],
            vtk: vec![],
            fluid_steps: 0,
            last_sub: 0,
            last_fluid_sub: 0,
            wall_s: 0.0,
            step_log: None,
        })
    }

    /// Writes a per-step diagnostic CSV to `path` during [`KgdScene::run`] (columns in its
    /// header): step size, station counts (solid, fluid), the largest nodal speed and where it
    /// is, the sampled and the directly integrated solid volume, and at the two outermost
    /// non-tip stations of the fluid's path the inverse masses the fluid used, the model's
    /// inverse masses at the same nodes after the step, and the outermost cells' net pressures.
    /// Lubrication scenes only: the rows read the lubrication fluid's internals, so a lattice
    /// scene's file holds the header alone.
    pub fn set_step_log(&mut self, path: &Path) -> Result<(), KgdError> {
        let io = |source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(io)?;
        }
        let f = std::fs::File::create(path).map_err(io)?;
        let mut w = std::io::BufWriter::new(f);
        use std::io::Write;
        writeln!(
            w,
            "step,t_s,dt_s,solid_stations,fluid_stations,cohesives,vmax_m_s,vmax_x_m,vmax_y_m,kinetic_j,solid_volume_m2,direct_volume_m2,fluid_volume_m2,invm_fluid_lo,invm_model_lo,invm_fluid_hi,invm_model_hi,p_cell0_pa,p_cell1_pa,p_cell_n2_pa,p_cell_n1_pa,w_lo_m,w_hi_m"
        )
        .map_err(io)?;
        self.step_log = Some(w);
        Ok(())
    }

    /// ∫w dx from the FEM displacements directly: over every fractured facet (cut or
    /// cohesive), the mean of its two end openings (x_minus − x_plus)·n (n the reference left
    /// normal of the minus side's node order, the minus element lying on the left) × length.
    pub fn direct_solid_volume(&self) -> f64 {
        let model = self.cycle.solid.model();
        let mesh = model.mesh();
        let x0 = mesh.coordinates();
        let u = model.displacement();
        let pos = |n: u32| {
            let n = n as usize;
            [x0[n][0] + u[2 * n], x0[n][1] + u[2 * n + 1]]
        };
        let mut vol = 0.0;
        for &f in mesh.fractured_facets() {
            let m = mesh.facet_nodes(f);
            let Some(p) = mesh.facet_nodes_plus(f) else {
                continue;
            };
            let (a, b) = (x0[m[0] as usize], x0[m[1] as usize]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l = (dx * dx + dy * dy).sqrt();
            if l <= 0.0 {
                continue;
            }
            let n = [-dy / l, dx / l];
            let mut o = 0.0;
            for i in 0..2 {
                let (xm, xp) = (pos(m[i]), pos(p[i]));
                o += 0.5 * ((xm[0] - xp[0]) * n[0] + (xm[1] - xp[1]) * n[1]);
            }
            vol += o * l;
        }
        vol
    }

    fn log_step(&mut self, dt: f64, pre: &hydrofrac_coupling::SolidBoundary) {
        if self.step_log.is_none() {
            return;
        }
        let model = self.cycle.solid.model();
        let (v, x0, u, mass) = (
            model.velocity(),
            model.mesh().coordinates(),
            model.displacement(),
            model.mass(),
        );
        let (mut vmax, mut at) = (0.0f64, [0.0; 2]);
        for n in 0..model.num_nodes() {
            let s = (v[2 * n].powi(2) + v[2 * n + 1].powi(2)).sqrt();
            if s > vmax {
                vmax = s;
                at = [x0[n][0] + u[2 * n], x0[n][1] + u[2 * n + 1]];
            }
        }
        let b = self.cycle.solid.boundary();
        let ns = b.cracks.first().map(|c| c.upper.len()).unwrap_or(0);
        // the per-step log reads the lubrication fluid's internals
        let Some(fl) = self.cycle.fluid.lubrication() else {
            return;
        };
        let (nf, pc, fv) = fl
            .solver()
            .map(|sv| {
                let p = sv.cell_pressures();
                let n = p.len();
                let g = |i: usize| p.get(i).map(|x| x - self.sigma0).unwrap_or(f64::NAN);
                (
                    sv.config().stations.len(),
                    [g(0), g(1), g(n.saturating_sub(2)), g(n.saturating_sub(1))],
                    sv.balance().fracture_volume,
                )
            })
            .unwrap_or((0, [f64::NAN; 4], f64::NAN));
        let im = fl.inverse_masses();
        let ap = fl.apertures();
        let model_im = |k: usize| {
            pre.cracks
                .first()
                .filter(|c| c.upper.len() == im.len() && k < im.len())
                .map(|c| 1.0 / mass[c.upper.node_ids[k]] + 1.0 / mass[c.lower.node_ids[k]])
                .unwrap_or(f64::NAN)
        };
        let hi = im.len().saturating_sub(2);
        let get = |a: &[f64], k: usize| a.get(k).copied().unwrap_or(f64::NAN);
        let (smp, _) = self.sample();
        let direct = self.direct_solid_volume();
        let line = format!(
            "{},{:.9e},{:.6e},{},{},{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            model.steps(),
            self.cycle.time(),
            dt,
            ns,
            nf,
            model.mesh().num_cohesives(),
            vmax,
            at[0],
            at[1],
            smp.kinetic,
            smp.solid_volume,
            direct,
            fv,
            get(im, 1),
            model_im(1),
            get(im, hi),
            model_im(hi),
            pc[0],
            pc[1],
            pc[2],
            pc[3],
            get(ap, 1),
            get(ap, hi),
        );
        if let Some(w) = self.step_log.as_mut() {
            use std::io::Write;
            // a diagnostic: a failed write stops the log, not the run
            if writeln!(w, "{line}").is_err() {
                self.step_log = None;
            }
        }
    }

    /// The solid alone (e.g. to drive it with prescribed pressures).
    pub fn into_solid(self) -> FemSolid<PprLaw> {
        self.cycle.solid
    }

    /// Fine element size along the crack (m).
    pub fn element_size(&self) -> f64 {
        self.h
    }
    /// Number of bulk elements.
    pub fn elements(&self) -> usize {
        self.elements
    }
    /// The coupling cycle.
    pub fn cycle(&self) -> &CouplingCycle<FemSolid<PprLaw>, SceneFluid> {
        &self.cycle
    }

    /// The coupling cycle, mutable (benches, diagnostics): stepping it directly advances the
    /// scene without recording history, profiles or outputs.
    pub fn cycle_mut(&mut self) -> &mut CouplingCycle<FemSolid<PprLaw>, SceneFluid> {
        &mut self.cycle
    }

    /// Measures the current state.
    pub fn sample(&self) -> (Sample, Profile) {
        let solid = &self.cycle.solid;
        let b = solid.boundary();
        let mut smp = Sample {
            t: self.cycle.time(),
            injected: self.cycle.injected(),
            ..Sample::default()
        };
        let model = solid.model();
        let e = model.energies();
        smp.kinetic = e.kinetic;
        smp.strain = e.strain;
        smp.dissipated = e.cohesive_dissipated;
        smp.external_work = e.external_work;
        smp.energy_residual = e.residual;
        smp.cohesives = model.mesh().num_cohesives();
        let mut prof = Profile {
            t: smp.t,
            ..Profile::default()
        };
        let (Some(c), Some(ws)) = (b.cracks.first(), solid.well_station()) else {
            return (smp, prof);
        };
        let x0 = model.mesh().coordinates();
        let m = c.upper.len();
        let xs: Vec<f64> = c.upper.node_ids.iter().map(|&n| x0[n][0]).collect();
        // opening along the path's left normal, ±y (the path runs along ±x)
        let dir = if xs[m - 1] >= xs[0] { 1.0 } else { -1.0 };
        let w: Vec<f64> = (0..m)
            .map(|k| dir * (c.upper.positions[k][1] - c.lower.positions[k][1]))
            .collect();
        let (p, inlet, front) = match &self.cycle.fluid {
            SceneFluid::Lubrication(f) => {
                let Some(sv) = f.solver() else {
                    return (smp, prof);
                };
                self.lubrication_pressures(sv, &xs, ws, &mut smp)
            }
            SceneFluid::Lattice(f) => self.lattice_pressures(f, c, &xs, ws, &mut smp),
        };
        smp.inlet_pressure = inlet;
        smp.inlet_aperture = w[ws];
        // the two wings: stations ws → 0 and ws → m−1
        let wings: [Vec<usize>; 2] = [(0..=ws).rev().collect(), (ws..m).collect()];
        let w_min = 0.02 * w[ws].max(0.0);
        let mut tip = [0.0; 2];
        let mut coh = [0.0; 2];
        let mut dmg = [0.0; 2];
        let mesh = model.mesh();
        let facets = solid.crack_facets();
        for (side, idx) in wings.iter().enumerate() {
            let last = *idx.last().unwrap_or(&ws);
            coh[side] = (xs[last] - xs[ws]).abs();
            // opening tip: the two outermost stations with w ≥ 2 % w(0)
            let open: Vec<usize> = idx.iter().copied().filter(|&k| w[k] >= w_min).collect();
            let mut t = 0.0;
            if let Some(&k1) = open.last() {
                let pos = open.len() - 1;
                t = (xs[k1] - xs[ws]).abs();
                if pos >= 1 {
                    let k0 = open[pos - 1];
                    let (x0a, x1a) = ((xs[k0] - xs[ws]).abs(), (xs[k1] - xs[ws]).abs());
                    let (a, bb) = (w[k0].powf(1.5), w[k1].powf(1.5));
                    if a > bb {
                        let z = x1a + bb * (x1a - x0a) / (a - bb);
                        // the zero lies in the next element at most (the next station is < w_min)
                        let next = idx
                            .iter()
                            .position(|&k| k == k1)
                            .and_then(|i| idx.get(i + 1))
                            .map(|&k| (xs[k] - xs[ws]).abs())
                            .unwrap_or(x1a);
                        t = z.min(next).max(x1a);
                    }
                }
            }
            tip[side] = t;
            // damaged front: outermost facet cut or fully failed
            for pair in idx.windows(2) {
                let seg = pair[0].min(pair[1]);
                let f = facets[seg];
                let failed = match mesh.facet_kind(f) {
                    FacetKind::Cut => true,
                    FacetKind::Cohesive(cid) => model
                        .cohesive_states(cid as usize)
                        .is_some_and(|st| st.iter().all(|s| s.is_failed())),
                    _ => false,
                };
                if failed {
                    dmg[side] = (xs[pair[1]] - xs[ws]).abs();
                }
            }
        }
        smp.half_length = 0.5 * (tip[0] + tip[1]);
        smp.cohesive_tip = 0.5 * (coh[0] + coh[1]);
        smp.damaged_front = 0.5 * (dmg[0] + dmg[1]);
        smp.fluid_front = 0.5 * (front[0] + front[1]);
        let mut vol = 0.0;
        for k in 0..m - 1 {
            vol += 0.5 * (w[k] + w[k + 1]) * (xs[k + 1] - xs[k]).abs();
        }
        smp.solid_volume = vol;
        prof.x = xs;
        prof.opening = w;
        prof.pressure = p;
        (smp, prof)
    }

    /// Net pressures of the lubrication fluid at the solid's stations `xs` (NaN where it
    /// has none), the net inlet pressure and the two wings' fluid fronts; fills the fluid's
    /// volume accounts of `smp`.
    fn lubrication_pressures(
        &self,
        sv: &hydrofrac_lubrication::LubricationSolver,
        xs: &[f64],
        ws: usize,
        smp: &mut Sample,
    ) -> (Vec<f64>, f64, [f64; 2]) {
        // the fluid's stations may lag the solid's by the facets inserted since its last step:
        // place them by arc length from the well (the path is straight and fixed, y = 0)
        let st = &sv.config().stations;
        let (kw, cell_well) = match sv.config().well {
            hydrofrac_lubrication::Well::Station(k) => (k, false),
            hydrofrac_lubrication::Well::Cell(k) => (k, true),
            _ => (0, false),
        };
        // the fluid's pressure nodes (arc lengths) and values: the cell boundaries with the
        // interpolated station pressures, or, with station-centred cells, the cell centres
        let (nodes, vals): (&[f64], Vec<f64>) = if cell_well {
            (sv.cell_centres(), sv.cell_pressures().to_vec())
        } else {
            (st, sv.station_pressures())
        };
        let rel: Vec<f64> = nodes.iter().map(|s| s - nodes[kw]).collect();
        let p: Vec<f64> = xs
            .iter()
            .map(|&x| {
                let d = x - xs[ws];
                match rel.iter().position(|&r| r >= d - 1e-12 * self.h) {
                    Some(0) if (rel[0] - d).abs() > 1e-9 * self.h => f64::NAN,
                    Some(i) if (rel[i] - d).abs() <= 1e-9 * self.h => vals[i] - self.sigma0,
                    Some(i) => {
                        let th = (d - rel[i - 1]) / (rel[i] - rel[i - 1]);
                        vals[i - 1] + th * (vals[i] - vals[i - 1]) - self.sigma0
                    }
                    None => f64::NAN,
                }
            })
            .collect();
        // fluid front from the solver's arc lengths
        let (f0, f1) = sv.fronts();
        let front = [
            f0.map(|s| nodes[kw] - s).unwrap_or(0.0),
            f1.map(|s| s - nodes[kw]).unwrap_or(0.0),
        ];
        let bal = sv.balance();
        smp.fracture_volume = bal.fracture_volume;
        smp.balance = if bal.injected > 0.0 {
            (bal.stored + bal.trapped - bal.initial - bal.injected - bal.boundary_inflow)
                / bal.injected
        } else {
            0.0
        };
        for v in [
            &mut smp.max_mach,
            &mut smp.max_dp_over_p0,
            &mut smp.lattice_storage,
            &mut smp.cavitated,
            &mut smp.in_solid_cells,
            &mut smp.created,
            &mut smp.lost,
            &mut smp.wall_correction,
            &mut smp.dry,
        ] {
            *v = f64::NAN;
        }
        (p, vals[kw] - self.sigma0, front)
    }

    /// Net pressures of the lattice at the mid-points of the solid's stations (NaN where the
    /// cell there is solid), the net inlet pressure (at the well station) and the two wings'
    /// fluid fronts (the outermost station whose cell holds liquid, i.e. lies above the
    /// cavitation floor); fills the lattice's volume accounts and limits of `smp`.
    fn lattice_pressures(
        &self,
        lf: &LatticeFluid,
        c: &hydrofrac_coupling::CrackFaces,
        xs: &[f64],
        ws: usize,
        smp: &mut Sample,
    ) -> (Vec<f64>, f64, [f64; 2]) {
        let m = xs.len();
        let p: Vec<f64> = (0..m)
            .map(|k| {
                let (u, l) = (c.upper.positions[k], c.lower.positions[k]);
                lf.pressure_at([0.5 * (u[0] + l[0]), 0.5 * (u[1] + l[1])])
                    .map_or(f64::NAN, |p| p - self.sigma0)
            })
            .collect();
        let floor = lf.config().cavitation_pressure;
        let wet = |k: usize| {
            p[k].is_finite()
                && floor.is_none_or(|pc| p[k] + self.sigma0 - pc > 0.05 * (self.sigma0 - pc).abs())
        };
        let mut front = [0.0; 2];
        for (side, idx) in [(0..=ws).rev().collect::<Vec<_>>(), (ws..m).collect()]
            .iter()
            .enumerate()
        {
            for &k in idx {
                if !wet(k) {
                    break;
                }
                front[side] = (xs[k] - xs[ws]).abs();
            }
        }
        let bal = lf.balance();
        smp.fracture_volume = bal.crack_volume;
        smp.balance = if bal.injected > 0.0 {
            -bal.residual() / bal.injected
        } else {
            0.0
        };
        let mon = lf.monitor();
        smp.max_mach = mon.max_mach;
        smp.max_dp_over_p0 = mon.max_dp_over_p0;
        smp.lattice_storage = bal.storage;
        smp.cavitated = bal.cavitated;
        smp.in_solid_cells = bal.in_solid_cells;
        smp.created = bal.created;
        smp.lost = bal.lost;
        smp.wall_correction = bal.wall_correction;
        smp.dry = bal.dry;
        let inlet = p[ws];
        (p, inlet, front)
    }

    fn snapshot(&self) -> VtkSnapshot {
        let model = self.cycle.solid.model();
        let mesh = model.mesh();
        let u = model.displacement();
        let stresses = model.element_stresses();
        let lines: Vec<[u32; 2]> = mesh
            .cohesives()
            .iter()
            .map(|c| [c.minus[0], c.minus[1]])
            .collect();
        let mut syy: Vec<f64> = stresses.iter().map(|s| s[1]).collect();
        syy.extend(std::iter::repeat_n(0.0, lines.len()));
        VtkSnapshot {
            points: mesh.coordinates().to_vec(),
            triangles: mesh.elements().to_vec(),
            lines,
            displacement: (0..model.num_nodes())
                .map(|n| [u[2 * n], u[2 * n + 1]])
                .collect(),
            syy,
        }
    }

    /// Runs to `run.end_time`, calling `progress(t)` after every fluid step; keeps the history,
    /// the profiles and VTK snapshots at the output times. The run executes on a worker of the
    /// current rayon pool (the calling thread waits for it), hence `progress: Send`.
    pub fn run(&mut self, progress: impl FnMut(f64) + Send) -> Result<Summary, KgdError> {
        // the whole run on a worker of the current rayon pool: the solid's and the lattice's
        // parallel loops then start on a worker, so a loop too small to split (one force tile,
        // a short lattice band) runs inline instead of being handed from the calling thread to
        // the pool and back at every step (same results: the loops' partition never changes
        // their arithmetic)
        rayon::scope(|_| self.run_on_pool(progress))
    }

    /// [`KgdScene::run`] on a rayon pool of its own with two threads, the second kept
    /// spinning for work between cycles: each coupling cycle hands the fluid's substeps to it
    /// while the calling thread finishes the solid's step
    /// ([`hydrofrac_coupling::CouplingCycle::step_overlapped`]), and a thread asleep between
    /// cycles takes tens of µs to wake on a cycle of about a millisecond. For a machine with a
    /// core to spare for the whole run: the helper busy-waits throughout, yielding its core to
    /// the operating system whenever it finds no work. The same results as [`KgdScene::run`]
    /// (bit for bit).
    ///
    /// Errors: those of [`KgdScene::run`]; [`KgdError::ThreadPool`] if the pool's threads
    /// cannot be started.
    pub fn run_with_spinning_helper(
        &mut self,
        progress: impl FnMut(f64) + Send,
    ) -> Result<Summary, KgdError> {
        // with a thread to take them, the lattice's steps, geometry updates and face forces
        // split (a crack band of 431 × 31 cells is below the default task size)
        if let Some(l) = self.cycle.fluid.lattice_mut() {
            l.set_min_cells_per_task(HELPER_MIN_CELLS_PER_TASK);
        }
        with_spinning_helper(|| self.run_on_pool(progress))?
    }

    fn run_on_pool(&mut self, mut progress: impl FnMut(f64)) -> Result<Summary, KgdError> {
        let start = std::time::Instant::now();
        let t_end = self.spec.run.end_time;
        let n_out = self.spec.run.outputs;
        let outs: Vec<f64> = (1..=n_out)
            .map(|i| t_end * i as f64 / n_out as f64)
            .collect();
        let mut next_out = 0;
        let hist_dt = t_end / 2000.0;
        let mut next_hist = 0.0;
        let (s0, _) = self.sample();
        self.history.push(s0);
        while self.cycle.time() < t_end * (1.0 - 1e-12) {
            let pre = if self.step_log.is_some() {
                Some(self.cycle.solid.boundary())
            } else {
                None
            };
            let r = self.cycle.step_overlapped()?;
            if let Some(pre) = pre {
                self.log_step(r.dt, &pre);
            }
            self.fluid_steps += 1;
            match r.subcycling {
                Subcycling::Solid(n) => self.last_sub = n,
                Subcycling::Fluid(n) => self.last_fluid_sub = n,
            }
            let t = self.cycle.time();
            let out_now = next_out < outs.len() && t >= outs[next_out] * (1.0 - 1e-12);
            if t >= next_hist || out_now {
                let (smp, prof) = self.sample();
                if !(smp.inlet_pressure.is_finite() && smp.inlet_aperture.is_finite()) {
                    return Err(KgdError::Fem(FemError::NonFiniteState {
                        step: self.cycle.solid.model().steps(),
                        time: t,
                    }));
                }
                self.history.push(smp);
                next_hist = t + hist_dt;
                if out_now {
                    self.profiles.push(prof);
                    self.vtk.push((t, self.snapshot()));
                    while next_out < outs.len() && t >= outs[next_out] * (1.0 - 1e-12) {
                        next_out += 1;
                    }
                }
            }
            progress(t);
        }
        self.wall_s = start.elapsed().as_secs_f64();
        self.summary()
    }

    /// The comparison with the universal solution and the checks, from the recorded history.
    pub fn summary(&self) -> Result<Summary, KgdError> {
        let t_end = self.spec.run.end_time;
        let t_cmp_end = t_end.min(self.spec.injection.shut_in_time);
        let prof_times: Vec<f64> = self.profiles.iter().map(|p| p.t).collect();
        let mut comparisons = vec![];
        for &tp in &prof_times {
            if tp < 0.25 * t_cmp_end * (1.0 - 1e-9) || tp > t_cmp_end * (1.0 + 1e-9) {
                continue;
            }
            let Some(s) = self.history.iter().find(|s| s.t == tp) else {
                continue;
            };
            let r = self.reference.inlet(s.t)?;
            let sim = [s.half_length, s.inlet_aperture, s.inlet_pressure];
            let reference = [r.length, r.opening, r.pressure];
            let error = relative_errors(&sim, &reference);
            comparisons.push(Comparison {
                t: s.t,
                sim,
                reference,
                error,
            });
        }
        let ts: Vec<f64> = comparisons.iter().map(|c| c.t).collect();
        let slope = |i: usize| {
            let y: Vec<f64> = comparisons.iter().map(|c| c.sim[i]).collect();
            log_log_slope(&ts, &y).unwrap_or(f64::NAN)
        };
        let slopes = [slope(0), slope(1), slope(2)];
        let max_balance = self
            .history
            .iter()
            .map(|s| s.balance.abs())
            .fold(0.0, f64::max);
        let max_volume_gap = self
            .history
            .iter()
            .filter(|s| ts.contains(&s.t))
            .map(|s| ((s.solid_volume - s.fracture_volume) / s.fracture_volume).abs())
            .fold(0.0, f64::max);
        // breakdown: pressure peak before the first cohesive element opened beyond the well
        let first_growth = self
            .history
            .iter()
            .position(|s| s.cohesives > 0 && s.cohesive_tip > s.damaged_front + 0.5 * self.h)
            .unwrap_or(self.history.len());
        let bd = self.history[..(first_growth + 20).min(self.history.len())]
            .iter()
            .fold((0.0, f64::MIN), |a, s| {
                if s.inlet_pressure > a.1 {
                    (s.t, s.inlet_pressure)
                } else {
                    a
                }
            });
        let max_kinetic_ratio = self
            .history
            .iter()
            .filter(|s| s.t >= 0.25 * t_end && s.strain > 0.0)
            .map(|s| s.kinetic / s.strain)
            .fold(0.0, f64::max);
        let mat = self.cycle.solid.model().material();
        let cs = mat.s_wave_speed();
        let nu = mat.poisson();
        let c_r = cs * (0.862 + 1.14 * nu) / (1.0 + nu);
        let l_end = self.history.last().map(|s| s.half_length).unwrap_or(0.0);
        let wave_time_ratio = l_end / cs / t_end;
        let mut tip_speed: f64 = 0.0;
        let late: Vec<&Sample> = self
            .history
            .iter()
            .filter(|s| s.t >= 0.25 * t_end)
            .collect();
        for pair in late.windows(40).step_by(40) {
            let (a, b) = (pair[0], pair[pair.len() - 1]);
            if b.t > a.t {
                tip_speed = tip_speed.max((b.cohesive_tip - a.cohesive_tip) / (b.t - a.t));
            }
        }
        let shut_in = self.shut_in_check()?;
        let vertices = match comparisons.last() {
            Some(c) => {
                let par = self.reference.params();
                let (m, k) = (par.m_vertex(c.t)?, par.k_vertex(c.t)?);
                let err = |v: hydrofrac_analytic::Scales| {
                    relative_errors(&c.sim, &[v.length, v.opening, v.pressure])
                };
                Some((c.t, err(m), err(k)))
            }
            None => None,
        };
        let lattice = self.cycle.fluid.lattice().map(|lf| {
            let u = lf.units();
            let last = self.history.last();
            let per_injected = |v: f64| match last {
                Some(s) if s.injected > 0.0 => v / s.injected,
                _ => f64::NAN,
            };
            let mon = lf.monitor();
            LatticeReport {
                dx: u.dx(),
                dt: u.dt(),
                tau: u.tau(),
                grid: (lf.cost().nx, lf.cost().ny),
                max_mach: mon.max_mach,
                max_dp_over_p0: mon.max_dp_over_p0,
                storage: per_injected(last.map_or(f64::NAN, |s| s.lattice_storage)),
                cavitated: per_injected(last.map_or(f64::NAN, |s| s.cavitated)),
                wall_correction: per_injected(last.map_or(f64::NAN, |s| s.wall_correction)),
                dry: per_injected(last.map_or(f64::NAN, |s| s.dry)),
                max_in_solid_cells: self
                    .history
                    .iter()
                    .filter(|s| s.injected > 0.0)
                    .map(|s| s.in_solid_cells.abs() / s.injected)
                    .fold(0.0, f64::max),
                worst_transfer: lf.worst_transfer(),
                geometry_updates: lf.geometry_updates(),
                tip_geometry_updates: lf.tip_updates(),
                band: ((lf.lattice().nx(), lf.lattice().ny()), lf.band_growths()),
            }
        });
        Ok(Summary {
            lattice,
            shut_in,
            vertices,
            comparisons,
            slopes,
            max_balance,
            max_volume_gap,
            breakdown: bd,
            max_kinetic_ratio,
            wave_time_ratio,
            tip_speed_ratio: tip_speed / c_r,
            wall_s: self.wall_s,
            steps: (self.cycle.solid.model().steps(), self.fluid_steps),
            substeps: self.last_sub,
            fluid_substeps: self.last_fluid_sub,
            elements: self.elements,
            h: self.h,
        })
    }

    /// The arrested state against the arrest reference, if the scene shut in before its end.
    fn shut_in_check(&self) -> Result<Option<ShutInCheck>, KgdError> {
        let t_s = self.spec.injection.shut_in_time;
        let (Some(last), true) = (self.history.last(), t_s < self.spec.run.end_time) else {
            return Ok(None);
        };
        if last.t <= t_s || last.fracture_volume <= 0.0 {
            return Ok(None);
        }
        let length_at_shut_in = self
            .history
            .iter()
            .rev()
            .find(|s| s.t <= t_s)
            .map_or(0.0, |s| s.half_length);
        let arrest = shut_in_arrest(
            last.fracture_volume,
            self.spec.plane_strain_modulus(),
            self.spec.fracture_toughness(),
        )?;
        let reference = [arrest.length, arrest.centre_opening, arrest.pressure];
        let sim = [last.half_length, last.inlet_aperture, last.inlet_pressure];
        let error = relative_errors(&sim, &reference);
        let arrest_time = self
            .history
            .iter()
            .rev()
            .find(|s| (last.half_length - s.half_length).abs() > self.h)
            .map_or(t_s, |s| s.t.max(t_s));
        let pressure_spread = self.profiles.last().map_or(f64::NAN, |pr| {
            let open: Vec<f64> = pr
                .pressure
                .iter()
                .zip(&pr.opening)
                .filter(|(p, w)| p.is_finite() && **w > 0.02 * last.inlet_aperture)
                .map(|(p, _)| *p)
                .collect();
            if open.is_empty() {
                return f64::NAN;
            }
            let (lo, hi) = open
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &p| {
                    (a.0.min(p), a.1.max(p))
                });
            (hi - lo) / last.inlet_pressure.abs()
        });
        Ok(Some(ShutInCheck {
            shut_in_time: t_s,
            length_at_shut_in,
            volume: last.fracture_volume,
            reference,
            sim,
            error,
            arrest_time,
            pressure_spread,
        }))
    }

    /// Writes `scene.toml`, `history.csv`, `profiles.csv`, VTK files and SVG plots to `dir`.
    /// The `ref_*` columns hold the universal solution while injecting and, after a shut-in,
    /// the arrest state of [`Summary::shut_in`] (uniform pressure, Sneddon opening).
    pub fn write_outputs(&self, dir: &Path, summary: &Summary) -> Result<(), KgdError> {
        std::fs::create_dir_all(dir).map_err(|source| SceneError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let k = self.spec.dimensionless_toughness();
        let derived = format!(
            "\n# derived\n# K = {k:.4}\n# cohesive length E'G_c/sigma_c^2 = {:.4e} m\n# fine element h = {:.4e} m, {} bulk elements\n# density used = {:.4e} kg/m3 (mass scaling {})\n# FEM steps {}, fluid steps {}, solid substeps per fluid step {}\n",
            self.spec.cohesive_length(),
            self.h,
            self.elements,
            self.spec.solid.density * self.spec.solid.mass_scaling,
            self.spec.solid.mass_scaling,
            summary.steps.0,
            summary.steps.1,
            summary.substeps
        );
        write_text(
            &dir.join("scene.toml"),
            &(self.spec.to_toml_string() + &derived),
        )?;
        let mut h = CsvTable::new([
            "t_s",
            "inlet_pressure_pa",
            "inlet_aperture_m",
            "half_length_m",
            "fluid_front_m",
            "damaged_front_m",
            "cohesive_tip_m",
            "injected_volume_m2",
            "fracture_volume_m2",
            "solid_volume_m2",
            "fluid_balance_rel",
            "kinetic_j",
            "strain_j",
            "cohesive_dissipated_j",
            "external_work_j",
            "energy_residual_j",
            "cohesive_elements",
            "ref_half_length_m",
            "ref_inlet_aperture_m",
            "ref_inlet_pressure_pa",
            "max_mach",
            "max_dp_over_p0",
            "lattice_storage_m2",
            "cavitated_m2",
            "in_solid_cells_m2",
            "created_m2",
            "lost_m2",
            "wall_correction_m2",
            "dry_m2",
        ]);
        // reference columns: the universal solution while injecting, the arrest state
        // (ℓ_a, w(0), p; uniform pressure, Sneddon opening) after shut-in — the state the
        // fracture tends to, not a transient
        let arrest_at = |t: f64| {
            summary
                .shut_in
                .filter(|c| t > c.shut_in_time)
                .map(|c| c.reference)
        };
        for s in &self.history {
            let r = if let Some(r) = arrest_at(s.t) {
                r
            } else if s.t > 0.0 {
                let r = self.reference.inlet(s.t)?;
                [r.length, r.opening, r.pressure]
            } else {
                [0.0; 3]
            };
            h.push(vec![
                s.t,
                s.inlet_pressure,
                s.inlet_aperture,
                s.half_length,
                s.fluid_front,
                s.damaged_front,
                s.cohesive_tip,
                s.injected,
                s.fracture_volume,
                s.solid_volume,
                s.balance,
                s.kinetic,
                s.strain,
                s.dissipated,
                s.external_work,
                s.energy_residual,
                s.cohesives as f64,
                r[0],
                r[1],
                r[2],
                s.max_mach,
                s.max_dp_over_p0,
                s.lattice_storage,
                s.cavitated,
                s.in_solid_cells,
                s.created,
                s.lost,
                s.wall_correction,
                s.dry,
            ])?;
        }
        h.write(&dir.join("history.csv"))?;
        let mut p = CsvTable::new([
            "t_s",
            "x_m",
            "opening_m",
            "pressure_pa",
            "ref_opening_m",
            "ref_pressure_pa",
        ]);
        for pr in &self.profiles {
            let after = arrest_at(pr.t);
            let l = match after {
                Some(r) => r[0],
                None => self.reference.length(pr.t)?,
            };
            for i in 0..pr.x.len() {
                let x = pr.x[i];
                let inside = x.abs() < 0.999 * l;
                let (wr, prf) = match after {
                    Some(r) if inside => (r[1] * (1.0 - (x / l).powi(2)).sqrt(), r[2]),
                    Some(_) => (0.0, f64::NAN),
                    None => (
                        self.reference.opening(x, pr.t)?,
                        if inside {
                            self.reference.pressure(x, pr.t)?
                        } else {
                            f64::NAN
                        },
                    ),
                };
                p.push(vec![pr.t, x, pr.opening[i], pr.pressure[i], wr, prf])?;
            }
        }
        p.write(&dir.join("profiles.csv"))?;
        for (i, (t, v)) in self.vtk.iter().enumerate() {
            write_vtk(
                &dir.join(format!("state_{i:03}.vtk")),
                &v.points,
                &v.triangles,
                &v.lines,
                &[
                    VtkField::PointVector("displacement", &v.displacement),
                    VtkField::CellScalar("stress_yy", &v.syy),
                ],
            )?;
            let _ = t;
        }
        self.write_plots(dir)?;
        Ok(())
    }

    /// SVG plots laid out like the seed's Fig. 2–3: inlet pressure, inlet aperture and
    /// half-length against time, opening and pressure profiles; universal solution as lines.
    pub fn write_plots(&self, dir: &Path) -> Result<(), KgdError> {
        let t_end = self.spec.run.end_time;
        let t_ref: Vec<f64> = (1..=200).map(|i| t_end * i as f64 / 200.0).collect();
        let hist = |f: fn(&Sample) -> f64, scale: f64| -> Vec<(f64, f64)> {
            self.history
                .iter()
                .step_by((self.history.len() / 300).max(1))
                .map(|s| (s.t, f(s) * scale))
                .collect()
        };
        let refs = |i: usize, scale: f64| -> Result<Vec<(f64, f64)>, KgdError> {
            let t_inj = self.spec.injection.shut_in_time;
            let mut v = vec![];
            for &t in t_ref.iter().filter(|&&t| t <= t_inj) {
                let r = self.reference.inlet(t)?;
                v.push((t, [r.length, r.opening, r.pressure][i] * scale));
            }
            Ok(v)
        };
        let series = |label: &str, points: Vec<(f64, f64)>, style| Series {
            label: label.into(),
            points,
            style,
        };
        let name = &self.spec.name;
        let plots = [
            (
                "pressure",
                "inlet net pressure p(0) [Pa]",
                vec![
                    series(
                        "simulation",
                        hist(|s| s.inlet_pressure, 1.0),
                        SeriesStyle::Points,
                    ),
                    series("universal KGD", refs(2, 1.0)?, SeriesStyle::Line),
                ],
            ),
            (
                "aperture",
                "inlet aperture w(0) [mm]",
                vec![
                    series(
                        "simulation",
                        hist(|s| s.inlet_aperture, 1e3),
                        SeriesStyle::Points,
                    ),
                    series("universal KGD", refs(1, 1e3)?, SeriesStyle::Line),
                ],
            ),
            (
                "length",
                "half-length [mm]",
                vec![
                    series(
                        "opening tip (compared)",
                        hist(|s| s.half_length, 1e3),
                        SeriesStyle::Points,
                    ),
                    series(
                        "cohesive tip",
                        hist(|s| s.cohesive_tip, 1e3),
                        SeriesStyle::Points,
                    ),
                    series(
                        "fully damaged front",
                        hist(|s| s.damaged_front, 1e3),
                        SeriesStyle::Points,
                    ),
                    series("universal KGD", refs(0, 1e3)?, SeriesStyle::Line),
                ],
            ),
        ];
        for (file, ylabel, s) in plots {
            LinePlot {
                title: format!("{name}: {file}"),
                x_label: "t [s]".into(),
                y_label: ylabel.into(),
                log_log: false,
                series: s,
            }
            .write_svg(&dir.join(format!("{file}.svg")))?;
        }
        // profiles at up to four times
        let pick: Vec<&Profile> = {
            let n = self.profiles.len();
            let idx = [n / 4, n / 2, 3 * n / 4, n.saturating_sub(1)];
            let mut v: Vec<&Profile> = vec![];
            for i in idx {
                if let Some(p) = self.profiles.get(i)
                    && !v.iter().any(|q| q.t == p.t)
                {
                    v.push(p);
                }
            }
            v
        };
        let mut ws = vec![];
        let mut ps = vec![];
        for pr in &pick {
            let mut order: Vec<usize> = (0..pr.x.len()).collect();
            order.sort_by(|a, b| pr.x[*a].total_cmp(&pr.x[*b]));
            ws.push(series(
                &format!("t = {:.3} s", pr.t),
                order
                    .iter()
                    .map(|&i| (pr.x[i] * 1e3, pr.opening[i] * 1e3))
                    .collect(),
                SeriesStyle::Points,
            ));
            ps.push(series(
                &format!("t = {:.3} s", pr.t),
                order
                    .iter()
                    .filter(|&&i| pr.pressure[i].is_finite())
                    .map(|&i| (pr.x[i] * 1e3, pr.pressure[i]))
                    .collect(),
                SeriesStyle::Points,
            ));
            let l = self.reference.length(pr.t)?;
            let mut rw = vec![];
            let mut rp = vec![];
            for j in 0..=200 {
                let x = -l + 2.0 * l * j as f64 / 200.0;
                rw.push((x * 1e3, self.reference.opening(x, pr.t)? * 1e3));
                if x.abs() < 0.98 * l {
                    rp.push((x * 1e3, self.reference.pressure(x, pr.t)?));
                }
            }
            ws.push(series(
                &format!("universal, t = {:.3} s", pr.t),
                rw,
                SeriesStyle::Line,
            ));
            ps.push(series(
                &format!("universal, t = {:.3} s", pr.t),
                rp,
                SeriesStyle::Line,
            ));
        }
        if !pick.is_empty() {
            LinePlot {
                title: format!("{name}: opening profiles"),
                x_label: "x [mm]".into(),
                y_label: "opening w [mm]".into(),
                log_log: false,
                series: ws,
            }
            .write_svg(&dir.join("opening_profiles.svg"))?;
            LinePlot {
                title: format!("{name}: pressure profiles"),
                x_label: "x [mm]".into(),
                y_label: "net pressure [Pa]".into(),
                log_log: false,
                series: ps,
            }
            .write_svg(&dir.join("pressure_profiles.svg"))?;
        }
        Ok(())
    }
}

/// The universal KGD solution at the scene's K (its solid, fluid viscosity, toughness and rate).
fn universal_reference(spec: &SceneSpec) -> Result<KgdSolution, KgdError> {
    let params = KgdParams::new(
        spec.solid.young_modulus,
        spec.solid.poisson_ratio,
        spec.fluid.viscosity,
        spec.fracture_toughness(),
        spec.injection.rate,
    )?;
    Ok(KgdSolution::new(params)?)
}

/// Relative pressure excursion δp/p0 the lattice is asked to hold in [`lattice_budget`] (1 %,
/// lbm.md §1.4: the weakly compressible lattice stores δp/p0 of the volume).
pub const LATTICE_EXCURSION_TARGET: f64 = 0.01;

/// Lattice relaxation time of [`lattice_budget`] (τ = 0.6, the low end of the accurate range).
pub const LATTICE_TAU: f64 = 0.6;

/// What a D2Q9 lattice run of the scene would cost, up front and without allocating: the cell
/// size Δx, step Δt and lattice steps per simulated second at which a lattice at τ =
/// [`LATTICE_TAU`] holds the scene's inlet net pressure at T/4 (from the universal solution) as
/// an excursion δp/p0 = [`LATTICE_EXCURSION_TARGET`] (lbm.md §1.4, kgd.md §7.2). For the seed's
/// Table 1 this is about 1e9 steps per simulated second.
///
/// # Errors
/// A bad scene value, or a failed reference or lattice estimate.
pub fn lattice_budget(
    spec: &SceneSpec,
) -> Result<hydrofrac_coupling::lattice::ExcursionBudget, KgdError> {
    spec.validate()?;
    excursion_budget(spec, &universal_reference(spec)?)
}

/// [`lattice_budget`] on an already solved reference.
fn excursion_budget(
    spec: &SceneSpec,
    reference: &KgdSolution,
) -> Result<hydrofrac_coupling::lattice::ExcursionBudget, KgdError> {
    let t_end = spec.run.end_time.min(spec.injection.shut_in_time);
    let at_end = reference.inlet(t_end)?;
    let at_quarter = reference.inlet(0.25 * t_end)?;
    let region = Region::around_crack([0.0, 0.0], at_end.length, at_end.opening);
    // Δx is set by the budget; the value here only sizes the (unallocated) grid
    let mut cfg = LatticeConfig::new(
        region,
        at_end.opening / 10.0,
        spec.fluid.viscosity,
        spec.fluid.density,
        LATTICE_TAU,
    );
    cfg.expected_max_excursion = at_quarter.pressure.abs();
    Ok(cfg.excursion_budget(LATTICE_EXCURSION_TARGET)?)
}

/// The lubrication fluid of a scene and its macro step (`numerics.fluid_step_ratio` FEM steps).
fn lubrication_fluid(
    spec: &SceneSpec,
    dt_solid: f64,
    p_w: f64,
) -> Result<(LubricationFluid, f64), KgdError> {
    let sigma0 = spec.solid.confining_stress;
    let fluid = Fluid::new(spec.fluid.viscosity, spec.fluid.compressibility, sigma0)
        .map_err(|e| KgdError::Fluid(e.into()))?;
    let max_step = spec.numerics.fluid_step_ratio * dt_solid;
    let front = if spec.numerics.fluid_lag {
        FrontModel::Lag {
            cavitation_pressure: spec.numerics.cavitation_pressure,
        }
    } else if spec.numerics.tip_lag {
        FrontModel::TipLag {
            cavitation_pressure: spec.numerics.cavitation_pressure,
        }
    } else {
        FrontModel::ZeroLag
    };
    let fluid = LubricationFluid::new(fluid, front, max_step, false)?
        .with_station_cells(spec.numerics.station_cells)
        .with_pressure_stabilisation(spec.numerics.pressure_stabilisation)
        .with_stabilisation_kind(if spec.numerics.fourth_difference_stabilisation {
            StabilisationKind::FourthDifference
        } else {
            StabilisationKind::Jump
        })
        .fill_initial_crack(p_w + sigma0);
    Ok((fluid, max_step))
}

/// The lattice of a `fluid.model = "lattice"` scene, priced before anything is allocated.
///
/// The band covers the fracturable zone along the crack (2 × `mesh.fine_half_length`) and
/// three times the largest reference opening across it; Δx = `lattice.cell_size` or w(0, T)/10;
/// the reference pressure is σ0 (the lattice carries only p − σ0); the cavitation floor is
/// `numerics.cavitation_pressure` when `numerics.fluid_lag` is set. The expected excursion is
/// the reference inlet pressure at T/4 and the expected speed 1.5 × the mean well outflow
/// speed Q0/(2 w(0)) at T/4 (the parabola's peak), checked against the lattice's hard limits.
///
/// # Errors
/// [`KgdError::LatticeTooExpensive`] with [`lattice_budget`] when the run needs more than
/// `lattice.max_steps` steps or its expected excursion or Mach number breaks the lattice's
/// hard limits at this Δx; other lattice errors as [`KgdError::Lattice`].
fn lattice_config(spec: &SceneSpec, reference: &KgdSolution) -> Result<LatticeConfig, KgdError> {
    use hydrofrac_coupling::lattice::LatticeError;
    use hydrofrac_lbm::LbmError;
    let t_end = spec.run.end_time;
    let t_inj = spec.injection.shut_in_time.min(t_end);
    let at_end = reference.inlet(t_inj)?;
    let at_quarter = reference.inlet(0.25 * t_inj)?;
    let mut w_max = at_end.opening;
    if spec.injection.shut_in_time < t_end {
        let arrest = shut_in_arrest(
            spec.injection.rate * t_inj,
            spec.plane_strain_modulus(),
            spec.fracture_toughness(),
        )?;
        w_max = w_max.max(arrest.centre_opening);
    }
    let l = &spec.lattice;
    let dx = if l.cell_size > 0.0 {
        l.cell_size
    } else {
        at_end.opening / 10.0
    };
    let region = Region::around_crack([0.0, 0.0], spec.mesh.fine_half_length / 1.2, w_max);
    let region = if l.crack_on_cell_centres {
        region.centred_on_cell([0.0, 0.0], dx)
    } else {
        region
    };
    let mut cfg = LatticeConfig::new(region, dx, spec.fluid.viscosity, spec.fluid.density, l.tau);
    cfg.collision = match l.collision {
        LatticeCollision::Bgk => hydrofrac_lbm::Collision::Bgk,
        LatticeCollision::Trt => hydrofrac_lbm::Collision::Trt { magic: l.trt_magic },
    };
    let sigma0 = spec.solid.confining_stress;
    cfg.reference_pressure = sigma0;
    cfg.initial_pressure = sigma0 + spec.numerics.well_prepressure * spec.cohesive.strength;
    cfg.expected_max_excursion = at_quarter.pressure.abs();
    cfg.expected_max_speed = 1.5 * spec.injection.rate / (2.0 * at_quarter.opening);
    cfg.well_radius = 1.5 * dx;
    cfg.monitor_every = 10;
    cfg.geometry_tolerance = l.geometry_tolerance;
    cfg.tip_zone = l.tip_zone;
    cfg.min_fluid_fraction = l.min_fluid_fraction;
    cfg.band_margin = l.band_margin;
    cfg.condensation = l.condensation;
    cfg.conserve_opened_mass = l.conserve_opened_mass;
    cfg.conserve_closed_mass = l.conserve_closed_mass;
    cfg.wall_volume_correction = l.wall_volume_correction;
    cfg.gap_closure = l.gap_closure.then(|| hydrofrac_lbm::GapClosure {
        gap_trt_magic: l.gap_closure_trt.then_some(hydrofrac_lbm::GAP_TRT_MAGIC),
        ..hydrofrac_lbm::GapClosure::default()
    });
    cfg.cavitation_pressure = spec
        .numerics
        .fluid_lag
        .then_some(spec.numerics.cavitation_pressure);
    let refuse = |reason: String| -> Result<LatticeConfig, KgdError> {
        Err(KgdError::LatticeTooExpensive {
            reason,
            budget: excursion_budget(spec, reference)?,
            limit: l.max_steps,
        })
    };
    match cfg.estimate() {
        Ok(cost) => {
            let steps = t_end / cost.dt;
            if steps > l.max_steps {
                return refuse(format!(
                    "{steps:.1e} lattice steps of {:.2e} s at dx = {dx:.2e} m, tau = {} exceed \
                     lattice.max_steps",
                    cost.dt, l.tau
                ));
            }
        }
        Err(LatticeError::Lbm(
            e @ (LbmError::PressureExcursion { .. } | LbmError::Mach { .. }),
        )) => {
            return refuse(format!("at dx = {dx:.2e} m, tau = {}: {e}", l.tau));
        }
        Err(e) => return Err(e.into()),
    }
    Ok(cfg)
}

/// ℓ, w(0), p(0) against their references as table cells: mm, mm, Pa and relative errors.
fn table_cells(sim: &[f64; 3], reference: &[f64; 3], error: &[f64; 3]) -> String {
    format!(
        "{:.2} | {:.2} | {:+.2} % | {:.3} | {:.3} | {:+.2} % | {:.0} | {:.0} | {:+.2} %",
        sim[0] * 1e3,
        reference[0] * 1e3,
        100.0 * error[0],
        sim[1] * 1e3,
        reference[1] * 1e3,
        100.0 * error[1],
        sim[2],
        reference[2],
        100.0 * error[2]
    )
}

/// Formats the comparison table of a summary (Markdown).
pub fn summary_table(s: &Summary) -> String {
    let mut out = String::from(
        "| t [s] | ℓ [mm] | ℓ_ref | err ℓ | w0 [mm] | w0_ref | err w0 | p0 [Pa] | p0_ref | err p0 |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in &s.comparisons {
        out.push_str(&format!(
            "| {:.3} | {} |\n",
            c.t,
            table_cells(&c.sim, &c.reference, &c.error)
        ));
    }
    out.push_str(&format!(
        "\nslopes: ℓ {:.4} (2/3), w0 {:.4} (1/3), p0 {:.4} (−1/3); max fluid balance {:.2e}; max |∫w − V_fluid|/V {:.2e}\n\
         breakdown t = {:.4} s, p = {:.0} Pa; max kinetic/strain {:.2e}; ℓ/c_s ÷ T {:.2e}; tip speed/c_R {:.2e}\n\
         h = {:.3e} m, {} elements, FEM steps {}, fluid steps {}, solid substeps {}, fluid substeps {}; wall {:.1} s\n",
        s.slopes[0],
        s.slopes[1],
        s.slopes[2],
        s.max_balance,
        s.max_volume_gap,
        s.breakdown.0,
        s.breakdown.1,
        s.max_kinetic_ratio,
        s.wave_time_ratio,
        s.tip_speed_ratio,
        s.h,
        s.elements,
        s.steps.0,
        s.steps.1,
        s.substeps,
        s.fluid_substeps,
        s.wall_s
    ));
    if let Some((t, m, k)) = &s.vertices {
        out.push_str(&format!(
            "at t = {t:.3} s against the vertices: M (K = 0) ℓ {:+.2} %, w0 {:+.2} %, p0 {:+.2} %; \
             K (M = 0) ℓ {:+.2} %, w0 {:+.2} %, p0 {:+.2} %\n",
            100.0 * m[0],
            100.0 * m[1],
            100.0 * m[2],
            100.0 * k[0],
            100.0 * k[1],
            100.0 * k[2]
        ));
    }
    if let Some(c) = &s.shut_in {
        out.push_str(&format!(
            "shut-in at {:.3} s (ℓ = {:.2} mm), arrest reference for V = {:.4e} m² (same columns):\n\
             | end | {} |\n\
             arrested (ℓ within h of its final value) from t = {:.3} s; pressure spread along the \
             crack {:.1} % of p0\n",
            c.shut_in_time,
            c.length_at_shut_in * 1e3,
            c.volume,
            table_cells(&c.sim, &c.reference, &c.error),
            c.arrest_time,
            100.0 * c.pressure_spread,
        ));
    }
    if let Some(l) = &s.lattice {
        out.push_str(&format!(
            "lattice {} x {} cells, dx = {:.3e} m, dt = {:.3e} s, tau = {}: max Mach {:.2e}, \
             max |dp|/p0 {:.3}; at the end ÷ injected: storage {:+.2e}, cavitated (lag) {:.2e}, \
             wall-volume correction {:+.2e} (dry {:+.2e}); max fluid in solid cells ÷ injected {:.1e}; worst transfer force {:.1e}, moment {:.1e}; \
             geometry updates {} full, {} tip zone, {} velocity only{}\n",
            l.grid.0,
            l.grid.1,
            l.dx,
            l.dt,
            l.tau,
            l.max_mach,
            l.max_dp_over_p0,
            l.storage,
            l.cavitated,
            l.wall_correction,
            l.dry,
            l.max_in_solid_cells,
            l.worst_transfer.0,
            l.worst_transfer.1,
            l.geometry_updates.0,
            l.tip_geometry_updates,
            l.geometry_updates.1,
            if l.band.1 > 0 {
                format!(
                    "; band grown {} times with the crack, {} x {} cells at the end",
                    l.band.1, l.band.0.0, l.band.0.1
                )
            } else {
                String::new()
            }
        ));
    }
    out
}

/// Fewest lattice cells per parallel task in [`KgdScene::run_with_spinning_helper`] (a lattice
/// of at least this many cells also splits its geometry updates and face forces; the default,
/// `hydrofrac_lbm::DEFAULT_MIN_CELLS_PER_TASK`, suits a pool whose threads sleep).
pub const HELPER_MIN_CELLS_PER_TASK: usize = 2048;

/// Runs `op` on a rayon pool of its own with two threads, the second kept spinning for work
/// while `op` runs (it takes the jobs `op`'s thread offers, such as the fluid's substeps of
/// [`hydrofrac_coupling::CouplingCycle::step_overlapped`], without the tens of µs a sleeping
/// thread takes to wake). The helper busy-waits until `op` returns or unwinds, yielding its
/// core to the operating system whenever it finds no work: for a machine with a core to spare.
///
/// Errors: [`KgdError::ThreadPool`] if the pool's threads cannot be started.
pub fn with_spinning_helper<R: Send>(op: impl FnOnce() -> R + Send) -> Result<R, KgdError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .thread_name(|i| format!("hydrofrac-scene-{i}"))
        .build()
        .map_err(|e| KgdError::ThreadPool(e.to_string()))?;
    let done = AtomicBool::new(false);
    let done = &done;
    Ok(pool.scope(|s| {
        // the helper: takes the jobs `op`'s thread offers (it steals from that thread's queue,
        // where this job came first, so `op`'s thread never takes this loop itself)
        s.spawn(move |_| {
            while !done.load(Ordering::Acquire) {
                if let Some(rayon::Yield::Idle) | None = rayon::yield_now() {
                    std::thread::yield_now();
                }
            }
        });
        // the helper stops when `op` returns, or unwinds
        struct Stop<'a>(&'a AtomicBool);
        impl Drop for Stop<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        let _stop = Stop(done);
        op()
    }))
}
