//! Scene files: the parameters of a plane-strain hydraulic-fracture scene, in SI units, read
//! from TOML and validated key by key.
//!
//! ```
//! let spec = hydrofrac::scene::SceneSpec::from_toml_str(include_str!("../scenes/scene_a.toml")).unwrap();
//! assert_eq!(spec.name, "scene_a");
//! assert!((spec.dimensionless_toughness() - 0.3474).abs() < 1e-3);
//! ```

use crate::SceneError;
use serde::{Deserialize, Serialize};

/// The solid: linear elastic, isotropic, plane strain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidSpec {
    /// Young's modulus E (Pa).
    pub young_modulus: f64,
    /// Poisson ratio ν (–), in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ_s (kg/m³).
    pub density: f64,
    /// Mass-scaling factor (≥ 1) applied to ρ_s for the explicit step; 1 = none.
    pub mass_scaling: f64,
    /// In-situ confining stress σ0 (Pa, compression positive) acting normal to the crack plane.
    pub confining_stress: f64,
}

/// The cohesive (PPR) law of the fracture, mode I and II with equal parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CohesiveSpec {
    /// Fracture energy G_c = φn = φt (J/m²).
    pub fracture_energy: f64,
    /// Cohesive strength σ_c = σmax = τmax (Pa).
    pub strength: f64,
    /// PPR shape parameter α = β (> 1).
    pub shape: f64,
}

/// Which fluid model carries the injected fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FluidKind {
    /// The cubic-law (lubrication) fluid of `hydrofrac-lubrication`.
    Lubrication,
    /// The D2Q9 lattice-Boltzmann fluid of `hydrofrac-lbm`.
    Lattice,
}

/// The injected fluid: Newtonian.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Fluid model.
    pub model: FluidKind,
    /// Dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Density ρ_f (kg/m³).
    pub density: f64,
    /// Compressibility c_f (1/Pa).
    pub compressibility: f64,
}

/// The injection schedule at the well.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InjectionSpec {
    /// Total injection rate per unit thickness Q0 (m²/s), split between the two wings.
    pub rate: f64,
    /// Time at which injection stops (shut-in), s; `end_time` or later for none.
    pub shut_in_time: f64,
    /// Half-length of the well's initial traction-free slot (m), ≤ ℓ(T/10)/10.
    pub well_half_length: f64,
}

/// The mesh: a structured rectangle, symmetric about the crack line y = 0, graded outside a fine zone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Domain width along the crack (m), ≥ 10 ℓ(T).
    pub width: f64,
    /// Domain height across the crack (m), ≥ 10 ℓ(T).
    pub height: f64,
    /// Element size in the crack zone (m).
    pub h_fine: f64,
    /// Half-length of the fine zone along the crack (m).
    pub fine_half_length: f64,
    /// Half-height of the fine zone across the crack (m).
    pub fine_half_height: f64,
    /// Geometric grading ratio of element sizes outside the fine zone (≥ 1).
    pub grading: f64,
}

/// Run control and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// End of the simulation T (s), measured from the injection start.
    pub end_time: f64,
    /// Number of output times (evenly spaced in (0, T]).
    pub outputs: usize,
}

/// Numerical settings of the coupled run (all optional in a scene file; defaults below).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NumericsSpec {
    /// FEM steps per fluid step (≥ 1): the fluid's macro step is this × the FEM stable step, so
    /// the solid subcycles ⌊ratio⌋ + 1 times (seed Eq. 9). Default 4.
    pub fluid_step_ratio: f64,
    /// Safety factor of the FEM step on its Lanczos stability limit, in (0, 1]. Default 0.8.
    pub fem_safety: f64,
    /// Facets are checked for insertion every this many FEM steps (≥ 1). Default 1.
    pub insertion_check_every: u32,
    /// FEM steps between re-estimates of the stable step after insertions (≥ 1). Default 200.
    pub step_refresh: u64,
    /// Mass-proportional damping c (1/s, ≥ 0) of the solid; 0 = none. Default 0.
    pub mass_damping: f64,
    /// Initial pressure of the fluid in the well slot as a fraction of σ_c (in [0, 1)): the
    /// solid starts in static equilibrium with it, so the slot is open and holds fluid at t = 0.
    /// Default 0.5.
    pub well_prepressure: f64,
    /// Fluid lag: `false` (default) = zero lag, every open cell is wet (the reference's
    /// assumption); `true` = cells whose absolute pressure would fall below
    /// `cavitation_pressure` are held at it and fill progressively.
    pub fluid_lag: bool,
    /// Cavitation (vapour) pressure of the lag zone, absolute (Pa). Default 0.
    pub cavitation_pressure: f64,
    /// Sub-element tip lag (default `false`): zero lag, except that the open cell next to each
    /// tip may not fall below `cavitation_pressure` (it is then held there and partly filled,
    /// the rest counted as lag void). Exclusive with `fluid_lag`.
    pub tip_lag: bool,
    /// Lockstep coupling (default `true`): one fluid solve per FEM step, so the fluid's
    /// compliance (the explicit solid's one-step response Δw = ½Δt²(1/m₊ + 1/m₋)·L·Δp) is exact.
    /// `false`: the fluid steps `fluid_step_ratio` FEM steps and the solid subcycles (Eq. 9),
    /// which is unstable after breakdown in the soft scenes (docs/validation/scenes.md).
    pub lockstep: bool,
    /// Pressure-jump stabilisation factor β ≥ 0 of the fluid (default 1): a conservative flux
    /// α(p_i − p_{i+1}) between open cells, α = β/(4Δt)·(cell volume compliance), which damps the
    /// cell-pressure checkerboard that the FEM's half-and-half facet loads cannot see
    /// (docs/validation/scenes.md). 0 = off.
    pub pressure_stabilisation: f64,
    /// `true`: the stabilisation flux is the fourth difference
    /// α(J_f − ½(J_{f−1} + J_{f+1})) of the pressure jumps J (it vanishes on a linear pressure,
    /// so it adds no conductance to a smooth flow); `false`: the plain jump flux α J_f (an
    /// extra conductance, an equivalent residual aperture (12 μ L α)^{1/3}). Default `false`:
    /// the fourth difference does not yet keep the coupled scenes stable
    /// (docs/validation/scenes.md).
    pub fourth_difference_stabilisation: bool,
    /// `true`: the fluid's cells are centred on the solid's face stations (pressure
    /// where the displacements are, lumped nodal loads, no pressure mode invisible to the
    /// solid; `LubricationFluid::with_station_cells`); `false`: one cell per crack facet with
    /// the facet pressure as load (needs `pressure_stabilisation` > 0). Default `false`: station
    /// cells do not yet keep the coupled scenes stable (docs/validation/scenes.md).
    pub station_cells: bool,
    /// `true` (default): the solid's predicted crack gaps may not shrink below half the current
    /// ones (`FemSolid::with_prediction_limiter`); `false`: the prediction is used as it is
    /// (needed with `station_cells`, docs/validation/scenes.md).
    pub prediction_limiter: bool,
    /// Far-field edges (`left`, `right`, `top`, `bottom`): `false` (default) = fixed (clamped);
    /// `true` = absorbing Lysmer–Kuhlemeyer dashpots (free edges; the initial static solve of the
    /// pre-pressurised well still uses clamped edges), so waves radiated by breakdown and the
    /// dynamic tip are not reflected back onto the crack.
    pub absorbing_boundary: bool,
}

impl Default for NumericsSpec {
    fn default() -> Self {
        Self {
            fluid_step_ratio: 4.0,
            fem_safety: 0.8,
            insertion_check_every: 1,
            step_refresh: 200,
            mass_damping: 0.0,
            well_prepressure: 0.5,
            fluid_lag: false,
            cavitation_pressure: 0.0,
            tip_lag: false,
            lockstep: true,
            pressure_stabilisation: 1.0,
            fourth_difference_stabilisation: false,
            station_cells: false,
            prediction_limiter: true,
            absorbing_boundary: false,
        }
    }
}

/// Collision operator of the lattice fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LatticeCollision {
    /// Single relaxation time (τ > ½; below about 0.51 it is unstable in practice).
    Bgk,
    /// Two relaxation times, τ⁺ = `lattice.tau` and τ⁻ from the magic parameter
    /// Λ = (τ⁺ − ½)(τ⁻ − ½) = `lattice.trt_magic`.
    Trt,
}

/// How the lattice's loads reach a FEM step of several lattice steps (`lattice.substeps`; see
/// `hydrofrac_coupling::FluidSubsteps`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeSubsteps {
    /// Loads evaluated at every lattice step and averaged.
    Interpolated,
    /// The loads of the FEM step's last lattice step.
    LastLoads,
}

/// Settings of the lattice-Boltzmann fluid (`fluid.model = "lattice"`; optional section
/// `[lattice]`, defaults below). The lattice covers the band the fracture can reach:
/// `2 × mesh.fine_half_length` along the crack, three times the reference opening w(0, T)
/// across it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LatticeSpec {
    /// Cell size Δx (m); 0 (default) = w(0, T)/10 of the universal solution (kgd notes §7.1:
    /// about 10 cells across the opening at the end of injection).
    pub cell_size: f64,
    /// Relaxation time τ (> ½). Default 0.666 (kgd notes §7.2 for scene A).
    pub tau: f64,
    /// Collision operator. Default BGK.
    pub collision: LatticeCollision,
    /// The TRT magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½) (> 0, with `collision = "trt"`). Default
    /// 3/16 (bounce-back walls mid-link at every τ). A steady TRT flow depends on Λ alone at
    /// fixed dimensionless numbers, so Λ = (τ − ½)² reproduces the walls of BGK at τ with a
    /// larger τ⁺, i.e. a longer lattice step (docs/validation/lattice.md §12).
    pub trt_magic: f64,
    /// Sub-grid closure of gaps narrower than a few cells (`hydrofrac_lbm::GapClosure`).
    /// Default `false`.
    pub gap_closure: bool,
    /// `true`: the closed gaps collide with TRT (Λ = 3/16, the lbm crate's default gap
    /// collision); `false` (default): with the lattice's own collision. In a closed slot whose
    /// faces meet at the tips the TRT gap collision is unstable (δp/p0 passes 0.1 within
    /// 200 steps, walls at rest or moving, docs/validation/lattice.md); the lattice's own is not
    /// there, but neither keeps a coupled KGD scene stable yet (same page).
    pub gap_closure_trt: bool,
    /// Largest number of lattice steps the run may take (> 0); a scene that needs more is
    /// refused before anything is allocated, with its cost. Default 1e6 (scene A's 4 s are
    /// 1.8e5 steps, about 4 minutes on 2 cores).
    pub max_steps: f64,
    /// Lattice steps per FEM step (integer ≥ 1). Default 1: the FEM steps at the lattice
    /// step, both in lockstep (the lattice's artificial compressibility answers a volume
    /// mismatch within one lattice step; docs/validation/lattice.md). n > 1: the FEM takes
    /// steps of n lattice steps and the lattice subcycles n times under the FEM's faces
    /// (interpolated), the FEM seeing the lattice's loads averaged over its step.
    pub lattice_steps_per_fem_step: u32,
    /// With `lattice_steps_per_fem_step` > 1, how the lattice's loads reach the FEM
    /// (`hydrofrac_coupling::FluidSubsteps`): `"interpolated"` (default: evaluated at every
    /// lattice step, the FEM taking their average) or `"last_loads"` (those of the FEM step's
    /// last lattice step only; the faces are interpolated to every lattice step either way).
    pub substeps: LatticeSubsteps,
    /// Geometry tolerance (lattice cells, in [0, ½]). Default 0: the lattice's solid fractions,
    /// cell kinds and row plans are recomputed from the faces at every lattice step. > 0: only
    /// once a face vertex has moved more than this since the last such update (or the crack
    /// grew); in between the wall velocities alone are updated
    /// (`hydrofrac_coupling::lattice::LatticeConfig::geometry_tolerance`).
    pub geometry_tolerance: f64,
    /// Tip zone of the geometry tolerance (lattice cells, ≥ 0). Default 0. > 0 (with
    /// `geometry_tolerance` > 0): face vertices within this distance of a crack end follow the
    /// faces at every lattice step, the others keep the tolerance
    /// (`hydrofrac_coupling::lattice::LatticeConfig::tip_zone`).
    pub tip_zone: f64,
    /// Smallest fluid fraction of an active lattice cell, in [0, 0.5): cells with less fluid
    /// are solid (`hydrofrac_coupling::lattice::LatticeConfig::min_fluid_fraction`). Default
    /// `hydrofrac_lbm::DEFAULT_MIN_FLUID_FRACTION` (1e-9, rounding only).
    pub min_fluid_fraction: f64,
    /// Band growth margin (lattice cells, ≥ 0; default 0: the lattice covers the whole band
    /// 2.4 ℓ(T) × 3 w(0, T) from the start). > 0: it covers the crack's faces grown by this
    /// margin and grows with the crack
    /// (`hydrofrac_coupling::lattice::LatticeConfig::band_margin`).
    pub band_margin: f64,
    /// With `numerics.fluid_lag`: whether the lattice's cavitation fill condenses once the
    /// liquid comes back (`hydrofrac_coupling::lattice::LatticeConfig::condensation`). Default
    /// `false`.
    pub condensation: bool,
    /// Whether lattice cells that open take their fluid from their neighbours
    /// (`hydrofrac_coupling::lattice::LatticeConfig::conserve_opened_mass`). Default `false`.
    pub conserve_opened_mass: bool,
    /// Whether a lattice cell that closes with no active neighbour hands its fluid to the
    /// active cells of the nearest ring of cells that has any (up to eight cells away), and a
    /// closing cell's vapour moves with its fluid
    /// (`hydrofrac_coupling::lattice::LatticeConfig::conserve_closed_mass`). Default `false`.
    pub conserve_closed_mass: bool,
    /// Whether each lattice cell's mass follows its change of fluid area exactly, the
    /// bounce-back links' miss added at every full geometry update
    /// (`hydrofrac_coupling::lattice::LatticeConfig::wall_volume_correction`). Default `false`.
    pub wall_volume_correction: bool,
    /// Whether the lattice is placed so that the crack line (y = 0) and the well (x = 0) lie
    /// at cell centres (`hydrofrac_coupling::lattice::Region::centred_on_cell`): a thin crack
    /// is then one row of cells holding both faces. Default `false`: the band's lower-left
    /// corner at (−ℓ-band/2, −3w/2), wherever that puts the crack.
    pub crack_on_cell_centres: bool,
}

impl Default for LatticeSpec {
    fn default() -> Self {
        Self {
            cell_size: 0.0,
            tau: 0.666,
            collision: LatticeCollision::Bgk,
            trt_magic: hydrofrac_lbm::GAP_TRT_MAGIC,
            gap_closure: false,
            gap_closure_trt: false,
            max_steps: 1e6,
            lattice_steps_per_fem_step: 1,
            substeps: LatticeSubsteps::Interpolated,
            geometry_tolerance: 0.0,
            tip_zone: 0.0,
            min_fluid_fraction: hydrofrac_lbm::DEFAULT_MIN_FLUID_FRACTION,
            band_margin: 0.0,
            condensation: false,
            conserve_opened_mass: false,
            conserve_closed_mass: false,
            wall_volume_correction: false,
            crack_on_cell_centres: false,
        }
    }
}

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Scene name; outputs go to `out/<name>/`.
    pub name: String,
    /// The solid.
    pub solid: SolidSpec,
    /// The cohesive law.
    pub cohesive: CohesiveSpec,
    /// The fluid.
    pub fluid: FluidSpec,
    /// The injection.
    pub injection: InjectionSpec,
    /// The mesh.
    pub mesh: MeshSpec,
    /// Run control.
    pub run: RunSpec,
    /// Numerical settings (optional section `[numerics]`).
    #[serde(default)]
    pub numerics: NumericsSpec,
    /// Lattice settings (optional section `[lattice]`, read when `fluid.model = "lattice"`).
    #[serde(default)]
    pub lattice: LatticeSpec,
}

fn positive(key: &'static str, value: f64) -> Result<(), SceneError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SceneError::Parameter {
            key,
            value,
            bound: "must be finite and > 0",
        })
    }
}

fn at_least(
    key: &'static str,
    value: f64,
    min: f64,
    bound: &'static str,
) -> Result<(), SceneError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(SceneError::Parameter { key, value, bound })
    }
}

impl SceneSpec {
    /// Parses and validates a scene from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, SceneError> {
        let spec: SceneSpec = toml::from_str(text).map_err(|e| SceneError::Toml {
            message: e.to_string(),
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// Reads, parses and validates a scene file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// The effective parameters as TOML (what `out/<scene>/scene.toml` holds).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value against its physical bound, naming the first key out of range.
    pub fn validate(&self) -> Result<(), SceneError> {
        let s = &self.solid;
        positive("solid.young_modulus", s.young_modulus)?;
        if !(s.poisson_ratio > -1.0 && s.poisson_ratio < 0.5) {
            return Err(SceneError::Parameter {
                key: "solid.poisson_ratio",
                value: s.poisson_ratio,
                bound: "must lie in (-1, 0.5)",
            });
        }
        positive("solid.density", s.density)?;
        at_least(
            "solid.mass_scaling",
            s.mass_scaling,
            1.0,
            "must be finite and >= 1",
        )?;
        at_least(
            "solid.confining_stress",
            s.confining_stress,
            0.0,
            "must be finite and >= 0",
        )?;
        positive("cohesive.fracture_energy", self.cohesive.fracture_energy)?;
        positive("cohesive.strength", self.cohesive.strength)?;
        if !(self.cohesive.shape.is_finite() && self.cohesive.shape > 1.0) {
            return Err(SceneError::Parameter {
                key: "cohesive.shape",
                value: self.cohesive.shape,
                bound: "must be > 1",
            });
        }
        positive("fluid.viscosity", self.fluid.viscosity)?;
        positive("fluid.density", self.fluid.density)?;
        at_least(
            "fluid.compressibility",
            self.fluid.compressibility,
            0.0,
            "must be finite and >= 0",
        )?;
        positive("injection.rate", self.injection.rate)?;
        at_least(
            "injection.shut_in_time",
            self.injection.shut_in_time,
            0.0,
            "must be finite and >= 0",
        )?;
        positive(
            "injection.well_half_length",
            self.injection.well_half_length,
        )?;
        let m = &self.mesh;
        positive("mesh.width", m.width)?;
        positive("mesh.height", m.height)?;
        positive("mesh.h_fine", m.h_fine)?;
        positive("mesh.fine_half_length", m.fine_half_length)?;
        positive("mesh.fine_half_height", m.fine_half_height)?;
        at_least("mesh.grading", m.grading, 1.0, "must be finite and >= 1")?;
        if m.fine_half_length > 0.5 * m.width {
            return Err(SceneError::Parameter {
                key: "mesh.fine_half_length",
                value: m.fine_half_length,
                bound: "must be <= mesh.width / 2",
            });
        }
        if self.injection.well_half_length < m.h_fine {
            return Err(SceneError::Parameter {
                key: "injection.well_half_length",
                value: self.injection.well_half_length,
                bound: "must span at least one element (>= mesh.h_fine)",
            });
        }
        let n = &self.numerics;
        at_least(
            "numerics.fluid_step_ratio",
            n.fluid_step_ratio,
            1.0,
            "must be finite and >= 1",
        )?;
        if !(n.fem_safety > 0.0 && n.fem_safety <= 1.0) {
            return Err(SceneError::Parameter {
                key: "numerics.fem_safety",
                value: n.fem_safety,
                bound: "must lie in (0, 1]",
            });
        }
        if n.insertion_check_every == 0 {
            return Err(SceneError::Parameter {
                key: "numerics.insertion_check_every",
                value: 0.0,
                bound: "must be >= 1",
            });
        }
        if n.step_refresh == 0 {
            return Err(SceneError::Parameter {
                key: "numerics.step_refresh",
                value: 0.0,
                bound: "must be >= 1",
            });
        }
        at_least(
            "numerics.mass_damping",
            n.mass_damping,
            0.0,
            "must be finite and >= 0",
        )?;
        at_least(
            "numerics.pressure_stabilisation",
            n.pressure_stabilisation,
            0.0,
            "must be finite and >= 0",
        )?;
        if n.tip_lag && n.fluid_lag {
            return Err(SceneError::Parameter {
                key: "numerics.tip_lag",
                value: 1.0,
                bound: "must be false when numerics.fluid_lag is true",
            });
        }
        if !(n.well_prepressure >= 0.0 && n.well_prepressure < 1.0) {
            return Err(SceneError::Parameter {
                key: "numerics.well_prepressure",
                value: n.well_prepressure,
                bound: "must lie in [0, 1)",
            });
        }
        positive("run.end_time", self.run.end_time)?;
        if self.run.outputs == 0 {
            return Err(SceneError::Parameter {
                key: "run.outputs",
                value: 0.0,
                bound: "must be >= 1",
            });
        }
        let l = &self.lattice;
        at_least(
            "lattice.cell_size",
            l.cell_size,
            0.0,
            "must be finite and >= 0 (0: automatic)",
        )?;
        if !(l.tau.is_finite() && l.tau > 0.5) {
            return Err(SceneError::Parameter {
                key: "lattice.tau",
                value: l.tau,
                bound: "must be finite and > 0.5",
            });
        }
        if l.collision == LatticeCollision::Bgk && l.tau < 0.51 {
            return Err(SceneError::Parameter {
                key: "lattice.tau",
                value: l.tau,
                bound: "BGK needs tau >= 0.51 (closer to 0.5 it is unstable in practice); \
                        set lattice.collision = \"trt\" for smaller tau",
            });
        }
        if !(l.trt_magic.is_finite() && l.trt_magic > 0.0) {
            return Err(SceneError::Parameter {
                key: "lattice.trt_magic",
                value: l.trt_magic,
                bound: "must be finite and > 0",
            });
        }
        positive("lattice.max_steps", l.max_steps)?;
        if l.lattice_steps_per_fem_step == 0 {
            return Err(SceneError::Parameter {
                key: "lattice.lattice_steps_per_fem_step",
                value: 0.0,
                bound: "must be >= 1",
            });
        }
        // the lattice adapter's own bounds, under this file's key
        if let Err(hydrofrac_coupling::lattice::LatticeError::Config {
            field,
            value,
            reason,
        }) = hydrofrac_coupling::lattice::check_geometry_settings(
            l.geometry_tolerance,
            l.tip_zone,
            l.min_fluid_fraction,
            l.band_margin,
            l.gap_closure,
            l.wall_volume_correction,
        ) {
            let key = match field {
                "geometry_tolerance" => "lattice.geometry_tolerance",
                "tip_zone" => "lattice.tip_zone",
                "min_fluid_fraction" => "lattice.min_fluid_fraction",
                "band_margin" => "lattice.band_margin",
                _ => "lattice",
            };
            return Err(SceneError::Parameter {
                key,
                value,
                bound: reason,
            });
        }
        Ok(())
    }

    /// Plane-strain modulus E′ = E/(1 − ν²) (Pa).
    pub fn plane_strain_modulus(&self) -> f64 {
        self.solid.young_modulus / (1.0 - self.solid.poisson_ratio.powi(2))
    }

    /// Fracture toughness K_Ic = (G_c E′)^{1/2} (Pa·m^{1/2}).
    pub fn fracture_toughness(&self) -> f64 {
        (self.cohesive.fracture_energy * self.plane_strain_modulus()).sqrt()
    }

    /// Cohesive length ℓ_ch = E′G_c/σ_c² (m).
    pub fn cohesive_length(&self) -> f64 {
        self.plane_strain_modulus() * self.cohesive.fracture_energy / self.cohesive.strength.powi(2)
    }

    /// Dimensionless toughness K = K′/(E′³ μ′ Q0)^{1/4}, K′ = (32/π)^{1/2} K_Ic, μ′ = 12μ (`kgd.md` §1).
    pub fn dimensionless_toughness(&self) -> f64 {
        let k_prime = (32.0 / std::f64::consts::PI).sqrt() * self.fracture_toughness();
        k_prime
            / (self.plane_strain_modulus().powi(3)
                * 12.0
                * self.fluid.viscosity
                * self.injection.rate)
                .powf(0.25)
    }
}
