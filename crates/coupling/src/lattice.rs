//! The lattice-Boltzmann fluid of `hydrofrac-lbm` as a [`crate::FluidModel`] (feature `lbm`).
//!
//! [`LatticeFluid`] runs a D2Q9 He–Luo lattice with partially saturated cells on an
//! axis-aligned *region of interest* ([`Region`], e.g. 2.4 ℓ_max × 3 w_max around the crack,
//! [`Region::around_crack`]). One crack (the one holding the well, else crack 0) is mapped onto
//! two lattice solid objects:
//!
//! * **each face is its own polygon, closed on the solid side.** The upper face (left of the
//!   path) becomes `[A, A', (m₀), U₀ … U_{m−1}, (m_e), B', B, B + D n, A + D n]`, the lower face
//!   the same with `L` and `−D n`. `m₀`, `m_e` are the mid-points of the end stations (inserted
//!   only where the faces do not meet there), `A' = m₀ − 3 d`, `B' = m_e + 3 d` (d the chord
//!   direction of the crack, n its left normal), and `A`, `B`, `A ± D n`, `B ± D n` lie outside
//!   the grid. Both polygons share the chain `A → A' → m₀` (and `m_e → B' → B`) exactly, so the
//!   cells along the intact rock ahead of the tips are covered by both with ε_u + ε_l = 1 and
//!   are inactive: fully solid cells cost nothing. Near the tips the two faces share cells
//!   (the lbm crate's shared-cell weighting B(Σε) applies). The far vertices are frozen while
//!   the tips move less than one cell, so a geometry update only recomputes cells near the
//!   face segments that moved (`update_objects`, both faces at once). With
//!   [`LatticeConfig::geometry_tolerance`] > 0 even that waits until a face vertex has moved
//!   more than the tolerance since the last full update; in between only the wall velocities
//!   are refreshed (`update_object_velocities`), or, with a [`LatticeConfig::tip_zone`], the
//!   vertices near the crack ends follow the faces and the rest hold their place.
//! * **wall velocities** are the face node velocities (lattice units); the frozen vertices
//!   are at rest (they only bound fully solid cells).
//!
//! The lattice carries only the **pressure excursion** δp = p − p_ref around the reference
//! pressure p_ref ([`LatticeConfig::reference_pressure`], σ0 for a KGD scene: see
//! [`reference_pressure_of`]); [`crate::FluidModel::loads`] returns absolute pressures, as the
//! trait requires, and the cycle converts them to the solid's [`PressureReference`].
//!
//! **Units** come from `hydrofrac_lbm::Units` (physical Δx, ν = μ/ρ, ρ and τ fix
//! Δt = (τ − ½) Δx²/(3ν)). [`LatticeConfig::estimate`] checks τ (> ½, BGK), the expected Mach
//! number and the expected δp/p0 against the limits and reports the cost
//! ([`LatticeCost`]: lattice steps per simulated second) **without allocating the lattice**, so
//! a scene can print "about 1e9 steps per simulated second" instead of running for hours;
//! [`LatticeFluid::new`] refuses the same inputs with a typed [`LatticeError`] before the first
//! step. During the run the measured max Mach and max δp/p0 are kept ([`LatticeFluid::monitor`])
//! and a run that passes the hard limits stops with [`LatticeError::Lbm`].
//!
//! **Time.** The lattice step Δt is fixed by τ. [`crate::FluidModel::advance`] keeps a clock
//! and runs as many whole lattice steps as bring it nearest to the requested time (possibly
//! none when the cycle's substeps are shorter than Δt); the volume Q·dt of every call is
//! injected exactly over the steps that run (carried over when none runs).
//!
//! **Injection** is an lbm source spread over the mostly fluid (ε < ½) active cells whose
//! centres lie within [`LatticeConfig::well_radius`] of the well (else the least solid active
//! cell within three cells), re-selected at every call as the faces move and re-set on the
//! lattice only when it changes.
//!
//! **Cavitation** ([`LatticeConfig::cavitation_pressure`]): after every lattice step, cells whose
//! pressure fell below the cavitation pressure are held at it by adding fluid at rest
//! (`hydrofrac_lbm::Lattice::apply_cavitation`) — the vapour-filled lag near a tip that opens
//! faster than the fluid follows; without it the nearly solid cells at a KGD scene's tips fall
//! past the δp/p0 limit.
//!
//! **Loads.** The static opening load must come from the face traction
//! `Lattice::face_forces` (sampled δp and viscous stress along each edge; the momentum exchange
//! carries no static load, hydrofrac-lbm `docs/validation/lbm.md`). Each face segment's force
//! F_k becomes the uniform traction F_k / L_k on that segment, so the total force is conserved
//! segment by segment. The force on the closing edges (ends, extensions: nothing there should
//! be wetted) has no face segment to go to; [`TransferCheck`] reports it, and the force and
//! moment mismatch between everything the lattice computed and what the solid receives, after
//! every call of `advance` ([`LatticeFluid::transfer_check`], worst so far in
//! [`LatticeFluid::worst_transfer`]).
//!
//! **Volume balance** ([`LatticeFluid::balance`]): injected = geometric crack volume change +
//! compressibility storage ΔΣδp/p0 (lattice's own measure, partial cells at full volume) − fluid
//! created in cells that open − cavitation fill + fluid lost in cells that close with no active
//! neighbour + residual.
//!
//! **The band grows with the crack** ([`LatticeConfig::band_margin`] > 0): the lattice then
//! covers only the faces' bounding box and a margin, inside the region; when a face station
//! comes within half the margin of its edge, a larger band takes over the old one's cells bit
//! for bit (`hydrofrac_lbm::Lattice::copy_cells_from`; the cells that join lie ahead of the
//! tips, solid, and bring no fluid). [`LatticeFluid::band`] is the part of the region covered
//! now, [`LatticeFluid::band_growths`] how often it grew.
//!
//! **Smallest fluid fraction** ([`LatticeConfig::min_fluid_fraction`]): cells with less fluid
//! are solid. In a KGD scene the cohesive zone ahead of each tip holds faces within 0.01 cells
//! of each other that rattle; as fluid cells their links pump ≈ 1.7 % of the injected volume
//! out of the books by T, and 0.005 keeps the balance within 0.5 %
//! (docs/validation/lattice.md §6).
//!
//! **Volume-consistent walls** ([`LatticeConfig::wall_volume_correction`], with full geometry
//! updates at every step): the bounce-back links sample the face velocity at a few points, so
//! cell by cell their mass misses the cell's change of fluid area, most where both faces cross
//! one cell at a tip; at every full update each cell gets the difference
//! (`hydrofrac_lbm::Lattice::correct_wall_volume`), booked in [`VolumeBalance::wall_correction`]
//! (docs/validation/lattice.md §8).
//!
//! Not done yet (issue 9): several cracks (only one is a fluid path; other cracks are rock), a
//! half (symmetry-plane) model, a sub-grid correction of the tip flux.
//!
//! ```
//! use hydrofrac_coupling::lattice::*;
//! use hydrofrac_lbm::LbmError;
//! // The seed's Table 1 (water-like fluid, μ = 1.5 mPa·s, net pressure ≈ 1 MPa at 0.1 s):
//! // w(0) ≈ 56 µm, so ten cells across it need Δx = 5.6 µm; τ = 0.6; band 2.4 ℓ × 3 w.
//! let region = Region::around_crack([0.0, 0.0], 0.1, 56e-6);
//! let mut cfg = LatticeConfig::new(region, 5.6e-6, 1.5e-3, 1000.0, 0.6);
//! cfg.expected_max_speed = 0.05; // m/s
//! cfg.expected_max_excursion = 1e6; // Pa
//! // at that Δx the lattice's sound speed is 4.6 m/s: δp/p0 = 46, refused up front
//! assert!(matches!(cfg.estimate(), Err(LatticeError::Lbm(LbmError::PressureExcursion { .. }))));
//! // what a 1 % excursion costs at τ = 0.6: Δx = 82 nm and 6.7e9 steps per simulated second
//! let b = cfg.excursion_budget(0.01).unwrap();
//! assert!(b.steps_per_simulated_second > 1e9 && b.dx < 1e-7);
//! println!("{b}");
//! // BGK at τ = ½ is refused before anything runs
//! cfg.tau = 0.5;
//! assert!(matches!(cfg.estimate(), Err(LatticeError::Lbm(LbmError::Tau { .. }))));
//! ```

use crate::{CrackFaces, FaceLoads, FluidModel, FluidStep, PressureReference, SolidBoundary};
use hydrofrac_lbm::{
    Collision, Config, Lattice, LbmError, Limits, SolidObject, TimeStep, Units, d2q9::P0, kind,
};
use thiserror::Error;

/// Errors of the lattice adapter.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LatticeError {
    /// A configuration field outside its admissible range.
    #[error("lattice config: `{field}` = {value} is invalid: {reason}")]
    Config {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The bound it violates.
        reason: &'static str,
    },
    /// Faces that cannot be mapped onto the lattice.
    #[error("crack {crack}: {reason}")]
    Faces {
        /// The crack index.
        crack: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// No active (wetted) lattice cell near the well.
    #[error("no active lattice cell within 3 cells of the well at ({x}, {y}) m")]
    WellNotWetted {
        /// Well x (m).
        x: f64,
        /// Well y (m).
        y: f64,
    },
    /// Called out of order (e.g. `advance` before the first `update_geometry`).
    #[error("{0}")]
    Order(&'static str),
    /// An error of the lattice (τ ≤ ½, Mach or δp/p0 limit, non-finite state, geometry …).
    #[error(transparent)]
    Lbm(#[from] LbmError),
}

/// Largest [`LatticeConfig::geometry_tolerance`] (lattice cells): half a cell.
pub const MAX_GEOMETRY_TOLERANCE: f64 = 0.5;

/// Checks the geometry settings of a [`LatticeConfig`] (also used by scene files before a
/// config exists): [`LatticeConfig::geometry_tolerance`] in [0, [`MAX_GEOMETRY_TOLERANCE`]]
/// cells, [`LatticeConfig::tip_zone`] and [`LatticeConfig::band_margin`] finite and ≥ 0 cells,
/// [`LatticeConfig::min_fluid_fraction`] in [0, ½), no growing band with a gap closure, and no
/// geometry tolerance with [`LatticeConfig::wall_volume_correction`].
/// The error names the field ([`LatticeError::Config`]).
pub fn check_geometry_settings(
    geometry_tolerance: f64,
    tip_zone: f64,
    min_fluid_fraction: f64,
    band_margin: f64,
    gap_closure: bool,
    wall_volume_correction: bool,
) -> Result<(), LatticeError> {
    let cells = |v: f64| v >= 0.0 && v.is_finite();
    // (field, value, admissible, bound)
    let checks = [
        (
            "geometry_tolerance",
            geometry_tolerance,
            (0.0..=MAX_GEOMETRY_TOLERANCE).contains(&geometry_tolerance),
            "must lie in [0, 0.5] cells",
        ),
        (
            "tip_zone",
            tip_zone,
            cells(tip_zone),
            "must be finite and >= 0 cells",
        ),
        (
            "min_fluid_fraction",
            min_fluid_fraction,
            (0.0..0.5).contains(&min_fluid_fraction),
            "must lie in [0, 0.5)",
        ),
        (
            "band_margin",
            band_margin,
            cells(band_margin),
            "must be finite and >= 0 cells",
        ),
        (
            "band_margin",
            band_margin,
            band_margin == 0.0 || !gap_closure,
            "must be 0 with a gap closure (a growing band does not carry closed gaps)",
        ),
        (
            "geometry_tolerance",
            geometry_tolerance,
            geometry_tolerance == 0.0 || !wall_volume_correction,
            "must be 0 with the wall-volume correction (its corrections would come only at \
             the full updates, the tip zone's cells changing in between: scene A's ℓ −9 %)",
        ),
    ];
    match checks.iter().find(|c| !c.2) {
        Some(&(field, value, _, reason)) => Err(LatticeError::Config {
            field,
            value,
            reason,
        }),
        None => Ok(()),
    }
}

/// Axis-aligned region of interest covered by the lattice (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Lower-left corner (m).
    pub origin: [f64; 2],
    /// Extent in x and y (m).
    pub size: [f64; 2],
}

impl Region {
    /// The band 2.4 ℓ_max × 3 w_max centred on `centre`, for a crack along x of half-length
    /// up to `half_length_max` and opening up to `opening_max` (m).
    pub fn around_crack(centre: [f64; 2], half_length_max: f64, opening_max: f64) -> Self {
        let (lx, ly) = (2.4 * half_length_max, 3.0 * opening_max);
        Region {
            origin: [centre[0] - 0.5 * lx, centre[1] - 0.5 * ly],
            size: [lx, ly],
        }
    }
    /// This region with its origin moved up and right by less than one cell `dx` and its far
    /// edges one cell further out, such that `point` lies at the centre of a lattice cell (the
    /// band loses less than a cell at its lower and left edges, which lie far from a crack it
    /// was sized for): a crack along a grid line through `point` then runs along a row of
    /// cell centres, and a thin crack is one row of cells holding both faces instead of two
    /// rows holding one face each. The lattice's error on thin cracks depends on that
    /// alignment (hydrofrac docs/validation/lattice.md). A `dx` that is not finite and > 0
    /// returns the region unchanged (the lattice's own checks then refuse it).
    ///
    /// ```
    /// use hydrofrac_coupling::lattice::Region;
    /// let r = Region::around_crack([0.0, 0.0], 0.1, 5e-3).centred_on_cell([0.0, 0.0], 4e-4);
    /// let c = [-r.origin[0] / 4e-4, -r.origin[1] / 4e-4];
    /// assert!((c[0].fract() - 0.5).abs() < 1e-9 && (c[1].fract() - 0.5).abs() < 1e-9);
    /// ```
    pub fn centred_on_cell(self, point: [f64; 2], dx: f64) -> Self {
        if !(dx > 0.0 && dx.is_finite()) {
            return self;
        }
        // one axis: (new origin, new size) from the point, the origin and the size
        let place = |p: f64, o: f64, s: f64| {
            let k = ((p - o) / dx - 0.5).floor();
            let o_new = p - (k + 0.5) * dx;
            (o_new, s + (o - o_new) + dx)
        };
        let (ox, sx) = place(point[0], self.origin[0], self.size[0]);
        let (oy, sy) = place(point[1], self.origin[1], self.size[1]);
        Region {
            origin: [ox, oy],
            size: [sx, sy],
        }
    }
}

/// The lattice's reference pressure for a pressure reference: σ0 for
/// [`PressureReference::Net`], 0 for [`PressureReference::Absolute`] (then set
/// [`LatticeConfig::reference_pressure`] to the in-situ pressure yourself).
pub fn reference_pressure_of(r: &PressureReference) -> f64 {
    match *r {
        PressureReference::Net { sigma0 } => sigma0,
        PressureReference::Absolute => 0.0,
    }
}

/// Settings of a [`LatticeFluid`] (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeConfig {
    /// Region covered by the lattice.
    pub region: Region,
    /// Cell size Δx (m).
    pub dx: f64,
    /// Dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Fluid density ρ (kg/m³).
    pub density: f64,
    /// Relaxation time τ (> ½; 0.6–1.0 keeps PSM walls within 0.1 cell).
    pub tau: f64,
    /// Fluid collision (BGK by default; TRT allows τ closer to ½).
    pub collision: Collision,
    /// Pressure p_ref (Pa) that δp = 0 on the lattice stands for (σ0 in a KGD scene).
    pub reference_pressure: f64,
    /// Initial absolute pressure of the fluid in the crack (Pa).
    pub initial_pressure: f64,
    /// Largest fluid speed expected in the run (m/s), checked up front against the Mach limit.
    pub expected_max_speed: f64,
    /// Largest |p − p_ref| expected in the run (Pa), checked up front against the δp/p0 limit.
    pub expected_max_excursion: f64,
    /// Warning and hard limits for Mach and δp/p0.
    pub limits: Limits,
    /// Radius (m) around the well within which active cells take the injection.
    pub well_radius: f64,
    /// Traction sample points per cell length along each face segment.
    pub samples_per_cell: f64,
    /// Lattice steps between two checks of Mach and δp/p0 (≥ 1; each check reads every cell).
    pub monitor_every: u64,
    /// Sub-grid closure of gaps narrower than a few cells (the crack tip, a thin early
    /// crack): `hydrofrac_lbm::GapClosure`; `None` (default) leaves them to the partially
    /// saturated cells alone (too permeable below about two cells, hydrofrac-lbm docs).
    pub gap_closure: Option<hydrofrac_lbm::GapClosure>,
    /// Cavitation pressure (absolute, Pa): where the lattice's pressure would fall below it (a
    /// crack tip opening faster than the fluid follows) the cell is held at it by adding fluid
    /// at rest (`hydrofrac_lbm::Lattice::apply_cavitation` after every step), booked as
    /// [`VolumeBalance::cavitated`] — the vapour-filled lag of the lubrication fluid's
    /// `FrontModel::Lag`. `None` (default): no floor.
    pub cavitation_pressure: Option<f64>,
    /// With a cavitation floor: whether the vapour condenses
    /// (`hydrofrac_lbm::Lattice::apply_cavitation_reversible`): a cell that was filled at the
    /// floor gives that fill back once its pressure rises above it (the liquid front has
    /// reached it), so the lag's vapour does not become liquid that inflates the crack (except
    /// what a cell that closes carries to its neighbours); [`VolumeBalance::cavitated`] is then
    /// the floor's net fill, added less given back. `false` (default): the fill stays
    /// (`apply_cavitation`).
    pub condensation: bool,
    /// Whether cells that open take their fluid from their active neighbours
    /// (`hydrofrac_lbm::Config::conserve_opened_mass`; [`VolumeBalance::created`] then 0).
    /// `false` (default): they are created at the neighbours' pressure.
    pub conserve_opened_mass: bool,
    /// Whether a cell that closes with no active neighbour (a sliver at the tip) hands its
    /// fluid to the active cells of the nearest ring of cells that has any (up to
    /// `hydrofrac_lbm::CLOSED_MASS_REACH` cells away), and a closing cell's vapour moves
    /// with its fluid (`hydrofrac_lbm::Config::conserve_closed_mass`;
    /// [`VolumeBalance::lost`] then only what has no active cell that near). `false`
    /// (default): a sliver's fluid is lost, a closing cell's vapour becomes liquid.
    pub conserve_closed_mass: bool,
    /// Whether each cell's mass follows its change of fluid area exactly
    /// (`hydrofrac_lbm::Lattice::correct_wall_volume` after every full geometry update: the
    /// difference between −p0 Δφ and what the cell's bounce-back links added, counted since the
    /// last full update, is added to the cell; [`VolumeBalance::wall_correction`] books it).
    /// The links alone miss the crack's change of area by up to 1 % in the FEM scenes, made as
    /// the tips pass (hydrofrac docs/validation/lattice.md §8). Needs a full geometry update
    /// at every step ([`Self::geometry_tolerance`] = 0, a typed error otherwise).
    /// `false` (default): links only.
    pub wall_volume_correction: bool,
    /// Fewest cells one parallel task of a lattice step takes
    /// (`hydrofrac_lbm::Lattice::set_min_cells_per_task`; default
    /// `hydrofrac_lbm::DEFAULT_MIN_CELLS_PER_TASK`): a crack band smaller than that is stepped
    /// by one task, and its geometry updates and face forces are not split either. Results do
    /// not depend on it.
    pub min_cells_per_task: usize,
    /// Geometry tolerance (lattice cells, in [0, [`MAX_GEOMETRY_TOLERANCE`]]; default 0). While no face vertex has
    /// moved more than this since the last full geometry update (and the crack has the same
    /// stations), a geometry update only sets the new wall velocities
    /// (`hydrofrac_lbm::Lattice::update_object_velocities`): solid fractions, cell kinds and row
    /// plans stay those of the last full update, whose faces lag the true ones by at most the
    /// tolerance, at a fraction of the cost. 0: every update is a full one.
    pub geometry_tolerance: f64,
    /// Tip zone of the geometry tolerance (lattice cells, ≥ 0; default 0): with
    /// [`Self::geometry_tolerance`] > 0, face vertices within this distance of a crack end
    /// station (and the polygons' closing vertices, all at the tips or frozen) follow the
    /// faces at every geometry update, while the others keep the tolerance; cells near the
    /// tip edges that moved are recomputed (`hydrofrac_lbm::Lattice::update_objects`), the
    /// wall velocities everywhere refreshed. The tip's cells then open and close when their
    /// faces do, not at the next full update. 0: no zone (the whole polygon waits for the
    /// tolerance).
    pub tip_zone: f64,
    /// Smallest fluid fraction of an active lattice cell, in [0, ½)
    /// (`hydrofrac_lbm::Config::min_fluid_fraction`; default
    /// `hydrofrac_lbm::DEFAULT_MIN_FLUID_FRACTION`, rounding only): cells with less fluid are
    /// fully solid. 0.005–0.01 keeps the cohesive zone's nearly closed, rattling faces out of
    /// the fluid, whose links otherwise pump ≈ 1.7 % of the injected volume out of a KGD
    /// scene (docs/validation/lattice.md §6, session 10).
    pub min_fluid_fraction: f64,
    /// Band growth (lattice cells, ≥ 0; default 0). 0: the lattice covers the whole
    /// [`Self::region`] from the start. > 0: it covers only the crack's faces' bounding box
    /// grown by this margin (within the region) and grows with the crack: once a face station
    /// comes within half the margin of the band's edge, a larger band (the margin plus a
    /// quarter of the crack's extent beyond the faces) takes the cells of the old one bit for
    /// bit ([`hydrofrac_lbm::Lattice::copy_cells_from`]); the cells that join lie ahead of
    /// the tips, fully solid, so they bring no fluid (any that would is booked in
    /// [`VolumeBalance::created`] / [`VolumeBalance::lost`], and counted in
    /// [`LatticeFluid::band_growths`]). Memory and the geometry's row work follow the crack
    /// instead of the largest region it may reach. Not with [`Self::gap_closure`].
    pub band_margin: f64,
}

impl LatticeConfig {
    /// Defaults: BGK, p_ref = initial pressure = 0, no expected flow (set
    /// `expected_max_speed` and `expected_max_excursion` for a meaningful up-front check),
    /// default limits, well radius one cell, 2 samples per cell, monitor every step.
    pub fn new(region: Region, dx: f64, viscosity: f64, density: f64, tau: f64) -> Self {
        LatticeConfig {
            region,
            dx,
            viscosity,
            density,
            tau,
            collision: Collision::Bgk,
            reference_pressure: 0.0,
            initial_pressure: 0.0,
            expected_max_speed: 0.0,
            expected_max_excursion: 0.0,
            limits: Limits::default(),
            well_radius: dx,
            samples_per_cell: 2.0,
            monitor_every: 1,
            gap_closure: None,
            cavitation_pressure: None,
            condensation: false,
            conserve_opened_mass: false,
            conserve_closed_mass: false,
            wall_volume_correction: false,
            min_cells_per_task: hydrofrac_lbm::DEFAULT_MIN_CELLS_PER_TASK,
            geometry_tolerance: 0.0,
            tip_zone: 0.0,
            min_fluid_fraction: hydrofrac_lbm::DEFAULT_MIN_FLUID_FRACTION,
            band_margin: 0.0,
        }
    }

    /// The unit conversion (Δx, ν = μ/ρ, ρ, τ → Δt). Errors: non-positive inputs, τ ≤ ½.
    pub fn units(&self) -> Result<Units, LatticeError> {
        for (field, v) in [("viscosity", self.viscosity), ("density", self.density)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(Units::new(
            self.dx,
            self.viscosity / self.density,
            self.density,
            TimeStep::Tau(self.tau),
        )?)
    }

    /// Grid size (nx, ny) = ⌈size/Δx⌉.
    fn grid(&self) -> Result<(usize, usize), LatticeError> {
        let r = &self.region;
        for (field, v) in [
            ("region.origin[0]", r.origin[0]),
            ("region.origin[1]", r.origin[1]),
        ] {
            if !v.is_finite() {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite",
                });
            }
        }
        for (field, v) in [("region.size[0]", r.size[0]), ("region.size[1]", r.size[1])] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        let n = |l: f64| (l / self.dx).ceil().max(1.0);
        let (nx, ny) = (n(r.size[0]), n(r.size[1]));
        if nx * ny * 9.0 >= u32::MAX as f64 {
            return Err(LatticeError::Config {
                field: "region.size / dx",
                value: nx * ny,
                reason: "grid too large (9 nx ny must be < 2^32)",
            });
        }
        Ok((nx as usize, ny as usize))
    }

    /// The Δx and the lattice steps per simulated second at which
    /// [`Self::expected_max_excursion`] is the fraction `target` of p0 at this τ:
    /// δp/p0 = 3δpΔt²/(ρΔx²) with Δt = (τ − ½)Δx²/(3ν) gives Δx = √(3νμC/δp)/(τ − ½) and
    /// 1/Δt = (τ − ½)δp/(μC). Needs no region (a scene can print it instead of running).
    pub fn excursion_budget(&self, target: f64) -> Result<ExcursionBudget, LatticeError> {
        let units = self.units()?;
        if !(target.is_finite() && target > 0.0) {
            return Err(LatticeError::Config {
                field: "target",
                value: target,
                reason: "must be finite and > 0",
            });
        }
        let dp = self.expected_max_excursion;
        if !(dp.is_finite() && dp > 0.0) {
            return Err(LatticeError::Config {
                field: "expected_max_excursion",
                value: dp,
                reason: "must be finite and > 0 for an excursion budget",
            });
        }
        let (nu, mu, t5) = (units.nu(), self.viscosity, self.tau - 0.5);
        let dx = (3.0 * nu * mu * target / dp).sqrt() / t5;
        let dt = t5 * dx * dx / (3.0 * nu);
        Ok(ExcursionBudget {
            target,
            dx,
            dt,
            steps_per_simulated_second: t5 * dp / (mu * target),
        })
    }

    /// Checks every input that can be checked before the first step — τ > ½, positive Δx, μ, ρ,
    /// the expected Mach number and δp/p0 against the hard limits, the region and the run
    /// settings — and returns the cost, without allocating the lattice.
    pub fn estimate(&self) -> Result<LatticeCost, LatticeError> {
        let units = self.units()?;
        let (nx, ny) = self.grid()?;
        for (field, v) in [
            ("expected_max_speed", self.expected_max_speed),
            ("expected_max_excursion", self.expected_max_excursion),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite and >= 0",
                });
            }
        }
        for (field, v) in [
            ("reference_pressure", self.reference_pressure),
            ("initial_pressure", self.initial_pressure),
        ] {
            if !v.is_finite() {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite",
                });
            }
        }
        for (field, v) in [
            ("well_radius", self.well_radius),
            ("samples_per_cell", self.samples_per_cell),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LatticeError::Config {
                    field,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        if let Some(pc) = self.cavitation_pressure
            && !(pc.is_finite() && pc < self.reference_pressure)
        {
            return Err(LatticeError::Config {
                field: "cavitation_pressure",
                value: pc,
                reason: "must be finite and below the reference pressure",
            });
        }
        if self.monitor_every == 0 {
            return Err(LatticeError::Config {
                field: "monitor_every",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        check_geometry_settings(
            self.geometry_tolerance,
            self.tip_zone,
            self.min_fluid_fraction,
            self.band_margin,
            self.gap_closure.is_some(),
            self.wall_volume_correction,
        )?;
        let excursion = self
            .expected_max_excursion
            .max((self.initial_pressure - self.reference_pressure).abs());
        let report = units.check(self.expected_max_speed, excursion, &self.limits)?;
        let steps = 1.0 / units.dt();
        Ok(LatticeCost {
            dt: units.dt(),
            steps_per_simulated_second: steps,
            nx,
            ny,
            cell_updates_per_simulated_second: steps * (nx * ny) as f64,
            expected: report,
        })
    }
}

/// The resolution and cost at which the expected excursion sits at a target δp/p0, from
/// [`LatticeConfig::excursion_budget`] (hydrofrac kgd notes §7.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcursionBudget {
    /// Target δp/p0.
    pub target: f64,
    /// Cell size Δx = √(3νμC/δp)/(τ − ½) (m).
    pub dx: f64,
    /// Lattice step Δt = (τ − ½)Δx²/(3ν) (s).
    pub dt: f64,
    /// Steps per simulated second (τ − ½)δp/(μC), independent of the geometry.
    pub steps_per_simulated_second: f64,
}

impl std::fmt::Display for ExcursionBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "dp/p0 = {:.1e} needs dx = {:.2e} m, dt = {:.2e} s: about {:.1e} lattice steps per \
             simulated second",
            self.target, self.dx, self.dt, self.steps_per_simulated_second
        )
    }
}

/// What a lattice run costs, from [`LatticeConfig::estimate`].
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeCost {
    /// Lattice step Δt (s).
    pub dt: f64,
    /// Lattice steps per simulated second, 1/Δt.
    pub steps_per_simulated_second: f64,
    /// Grid width (cells).
    pub nx: usize,
    /// Grid height (cells).
    pub ny: usize,
    /// Upper bound of cell updates per simulated second (all nx·ny cells; fully solid cells
    /// are skipped in the run, so the real figure is the active share of this).
    pub cell_updates_per_simulated_second: f64,
    /// The expected Mach number and δp/p0 with their soft-limit warnings.
    pub expected: hydrofrac_lbm::LimitReport,
}

impl std::fmt::Display for LatticeCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "lattice {} x {} cells, dt = {:.3e} s: about {:.1e} lattice steps ({:.1e} cell updates) \
             per simulated second; expected Mach {:.2e}, dp/p0 {:.2e}",
            self.nx,
            self.ny,
            self.dt,
            self.steps_per_simulated_second,
            self.cell_updates_per_simulated_second,
            self.expected.mach,
            self.expected.dp_over_p0
        )
    }
}

/// Largest Mach number and δp/p0 measured so far.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Monitor {
    /// Max Mach number u_lat √3 over the checked states.
    pub max_mach: f64,
    /// Max |δp_lat|/p0 over the checked states.
    pub max_dp_over_p0: f64,
    /// Lattice steps done.
    pub steps: u64,
    /// Active (fluid + partial) cells now.
    pub active_cells: usize,
}

/// Force and moment transfer check of one load evaluation (excursion part, per unit depth).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TransferCheck {
    /// Total force the lattice computed on all edges of both face objects (N/m).
    pub lattice_force: [f64; 2],
    /// Total force the face segments receive (N/m).
    pub solid_force: [f64; 2],
    /// Moment of the lattice forces about the crack centre (N), each edge's force at its
    /// mid-point (a uniform traction per segment).
    pub lattice_moment: f64,
    /// Moment of the segment loads about the same point (N).
    pub solid_moment: f64,
    /// Force on closing edges (ends, extensions), which no face segment receives (N/m).
    pub unassigned_force: [f64; 2],
    /// Force scale Σ|F| over the face segments (N/m), for relative errors.
    pub force_scale: f64,
    /// Moment scale Σ|r × F| (N).
    pub moment_scale: f64,
}

impl TransferCheck {
    /// |F_lattice − F_solid| / force scale (0 when nothing is loaded).
    pub fn relative_force_error(&self) -> f64 {
        let d = (self.lattice_force[0] - self.solid_force[0])
            .hypot(self.lattice_force[1] - self.solid_force[1]);
        if self.force_scale > 0.0 {
            d / self.force_scale
        } else {
            d
        }
    }
    /// |M_lattice − M_solid| / moment scale (0 when nothing is loaded).
    pub fn relative_moment_error(&self) -> f64 {
        let d = (self.lattice_moment - self.solid_moment).abs();
        if self.moment_scale > 0.0 {
            d / self.moment_scale
        } else {
            d
        }
    }
}

/// Volume accounts per unit depth (m²) since the first geometry update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VolumeBalance {
    /// Volume injected at the well.
    pub injected: f64,
    /// Geometric crack area (area between the faces) now.
    pub crack_volume: f64,
    /// Geometric crack area at the first geometry update.
    pub initial_crack_volume: f64,
    /// Compressibility storage: ΔΣδp/p0 over the active cells (× Δx²).
    pub storage: f64,
    /// Fluid created in cells that opened (initialised at their neighbours' δp).
    pub created: f64,
    /// Fluid of cells that closed with no active neighbour.
    pub lost: f64,
    /// |p̃| held by fully solid cells (× Δx²/p0): 0 when the rock holds no fluid.
    pub in_solid_cells: f64,
    /// Fluid added by the cavitation floor ([`LatticeConfig::cavitation_pressure`]): the
    /// volume of the vapour-filled lag, not injected fluid.
    pub cavitated: f64,
    /// Net volume the wall-volume corrections added ([`LatticeConfig::wall_volume_correction`]):
    /// what the links missed of the cells' change of fluid area (part of the lattice's walls,
    /// held in `storage`; reported, not subtracted).
    pub wall_correction: f64,
    /// Σ |correction| (volume) of [`Self::wall_correction`], cell by cell.
    pub wall_correction_gross: f64,
    /// Change of the crack area in solid cells with no active neighbour, booked by the
    /// wall-volume correction (whose part for those cells has no fluid to go to): mostly the
    /// cells below [`LatticeConfig::min_fluid_fraction`] ahead of the fluid front, crack
    /// volume that holds no fluid; part of the crack volume, not of the fluid's. 0 when the
    /// correction is off.
    pub dry: f64,
}

impl VolumeBalance {
    /// injected − (Δ crack volume − dry) − (storage − created − cavitated + lost).
    pub fn residual(&self) -> f64 {
        self.injected
            - (self.crack_volume - self.initial_crack_volume - self.dry)
            - (self.storage - self.created - self.cavitated + self.lost)
    }
}

#[derive(Debug, Clone, Copy)]
struct Frame {
    mid0: [f64; 2],
    mid1: [f64; 2],
    a: [f64; 2],
    a_near: [f64; 2],
    b: [f64; 2],
    b_near: [f64; 2],
    n: [f64; 2],
    far: f64,
}

/// The lattice-Boltzmann fluid behind [`FluidModel`].
#[derive(Debug, Clone)]
pub struct LatticeFluid {
    cfg: LatticeConfig,
    units: Units,
    cost: LatticeCost,
    lattice: Option<Lattice>,
    frame: Option<Frame>,
    crack: usize,
    stations: usize,
    /// first polygon edge of the face segments, (upper, lower)
    offsets: [usize; 2],
    /// the faces now on the lattice (physical)
    faces: Option<CrackFaces>,
    /// per face segment force (N/m) of the excursion, upper then lower
    seg_forces: [Vec<[f64; 2]>; 2],
    check: TransferCheck,
    worst: (f64, f64),
    clock: f64,
    time: f64,
    pending_volume: f64,
    monitor: Monitor,
    injected: f64,
    mass0: f64,
    created: f64,
    lost: f64,
    cavitated: f64,
    v0: f64,
    since_check: u64,
    well: [f64; 2],
    /// the source now on the lattice (cells, lattice rate): re-set only when it changes (each
    /// change rebuilds the kernel plan of the source rows)
    source: Option<(Vec<(usize, usize)>, f64)>,
    /// the two face polygons at the last full geometry update (see [`FullShape`])
    last_full: Option<FullShape>,
    /// geometry updates: (full, velocity only)
    updates: (u64, u64),
    /// geometry updates of the tip zone alone ([`LatticeConfig::tip_zone`])
    tip_updates: u64,
    /// the cells of the region the lattice covers: (offset, size) in region cells
    band: ([usize; 2], [usize; 2]),
    /// times the band grew ([`LatticeConfig::band_margin`])
    band_growths: u64,
    /// wall-volume corrections (net, gross; Σδp units) of [`LatticeConfig::wall_volume_correction`]
    wall: (f64, f64),
    /// the wall-volume corrections of cells with no fluid to take them (Σδp units)
    dry: f64,
}

/// Vertices of the two face polygons at a full geometry update (lattice units) and their first
/// face edges.
type FullShape = ([Vec<[f64; 2]>; 2], [usize; 2]);

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn add_s(a: [f64; 2], b: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] + s * b[0], a[1] + s * b[1]]
}
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Area between the faces of a crack (m², per depth): shoelace of upper forward, lower back.
pub fn crack_area(c: &CrackFaces) -> f64 {
    let mut pts: Vec<[f64; 2]> = c.upper.positions.clone();
    pts.extend(c.lower.positions.iter().rev().copied());
    let n = pts.len();
    let mut s = 0.0;
    for i in 0..n {
        s += cross(pts[i], pts[(i + 1) % n]);
    }
    // upper on the left of the path: upper forward then lower back is clockwise
    -0.5 * s
}

impl LatticeFluid {
    /// Checks the configuration ([`LatticeConfig::estimate`]: τ, Mach, δp/p0, sizes) and
    /// allocates the lattice; the crack is mapped at the first
    /// [`FluidModel::update_geometry`].
    pub fn new(cfg: LatticeConfig) -> Result<Self, LatticeError> {
        let cost = cfg.estimate()?;
        let units = cfg.units()?;
        // a growing band starts at the first geometry update, around the faces (one cell
        // until then)
        let size = if cfg.band_margin > 0.0 {
            [1, 1]
        } else {
            [cost.nx, cost.ny]
        };
        let lattice = Self::new_lattice(&cfg, size)?;
        Ok(LatticeFluid {
            cfg,
            units,
            cost,
            lattice: Some(lattice),
            frame: None,
            crack: 0,
            stations: 0,
            offsets: [0, 0],
            faces: None,
            seg_forces: [vec![], vec![]],
            check: TransferCheck::default(),
            worst: (0.0, 0.0),
            clock: 0.0,
            time: 0.0,
            pending_volume: 0.0,
            monitor: Monitor::default(),
            injected: 0.0,
            mass0: 0.0,
            created: 0.0,
            lost: 0.0,
            dry: 0.0,
            cavitated: 0.0,
            v0: 0.0,
            since_check: 0,
            well: [0.0; 2],
            source: None,
            last_full: None,
            updates: (0, 0),
            tip_updates: 0,
            band: ([0, 0], size),
            band_growths: 0,
            wall: (0.0, 0.0),
        })
    }

    /// An empty lattice of `size` cells with the configuration's collision and bookkeeping.
    fn new_lattice(cfg: &LatticeConfig, size: [usize; 2]) -> Result<Lattice, LatticeError> {
        let mut lc = Config::new(size[0], size[1], cfg.tau);
        lc.collision = cfg.collision;
        lc.gap_closure = cfg.gap_closure;
        lc.conserve_opened_mass = cfg.conserve_opened_mass;
        lc.conserve_closed_mass = cfg.conserve_closed_mass;
        lc.min_fluid_fraction = cfg.min_fluid_fraction;
        // the crack never reaches the grid sides (fully solid there); walls at rest
        for s in 0..4 {
            lc.sides[s] = hydrofrac_lbm::Bc::Wall {
                velocity: [0.0, 0.0],
            };
        }
        let mut lattice = Lattice::new(lc)?;
        lattice.set_min_cells_per_task(cfg.min_cells_per_task);
        Ok(lattice)
    }

    /// The part of the region the lattice covers now (m): all of it unless the band grows
    /// with the crack ([`LatticeConfig::band_margin`]).
    pub fn band(&self) -> Region {
        let (o, n) = self.band;
        let (r, dx) = (self.cfg.region.origin, self.cfg.dx);
        Region {
            origin: [r[0] + o[0] as f64 * dx, r[1] + o[1] as f64 * dx],
            size: [n[0] as f64 * dx, n[1] as f64 * dx],
        }
    }

    /// Times the band grew with the crack ([`LatticeConfig::band_margin`]).
    pub fn band_growths(&self) -> u64 {
        self.band_growths
    }

    /// With a growing band ([`LatticeConfig::band_margin`] > 0): the band the faces of `c`
    /// need, or `None` while the current one holds them with half the margin to spare.
    fn band_needed(&self, c: &CrackFaces) -> Option<([usize; 2], [usize; 2])> {
        let m = self.cfg.band_margin;
        if m <= 0.0 {
            return None;
        }
        let (r, dx) = (self.cfg.region.origin, self.cfg.dx);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in c.upper.positions.iter().chain(&c.lower.positions) {
            for i in 0..2 {
                let q = (p[i] - r[i]) / dx;
                lo[i] = lo[i].min(q);
                hi[i] = hi[i].max(q);
            }
        }
        let full = [self.cost.nx, self.cost.ny];
        let (o, n) = self.band;
        let grown = self.faces.is_some();
        let holds = (0..2).all(|i| {
            (o[i] == 0 || lo[i] - 0.5 * m >= o[i] as f64)
                && (o[i] + n[i] == full[i] || hi[i] + 0.5 * m <= (o[i] + n[i]) as f64)
        });
        if grown && holds {
            return None;
        }
        let mut off = [0; 2];
        let mut size = [0; 2];
        for i in 0..2 {
            let g = m + 0.25 * (hi[i] - lo[i]);
            let a = ((lo[i] - g).floor().max(0.0) as usize).min(full[i] - 1);
            let b = ((hi[i] + g).ceil().max(0.0) as usize).clamp(a + 1, full[i]);
            // a band never shrinks
            let (a, b) = if grown {
                (a.min(o[i]), b.max(o[i] + n[i]))
            } else {
                (a, b)
            };
            off[i] = a;
            size[i] = b - a;
        }
        Some((off, size))
    }

    /// Moves the lattice onto the band `(off, size)` (region cells, containing the current
    /// one): the same objects shifted, the cells' fluid copied, the lattice-unit state of
    /// this adapter shifted; the cells that join are booked as created or lost (none are
    /// active in a band that holds the faces with its margin).
    fn regrid(&mut self, off: [usize; 2], size: [usize; 2]) -> Result<(), LatticeError> {
        let mut lat = Self::new_lattice(&self.cfg, size)?;
        let first = self.faces.is_none();
        if !first {
            let old = self.lattice.take().expect("lattice present");
            let d = [self.band.0[0] - off[0], self.band.0[1] - off[1]];
            let sh = |p: [f64; 2]| [p[0] + d[0] as f64, p[1] + d[1] as f64];
            let objects = old
                .objects()
                .iter()
                .map(|o| {
                    self.face_object(
                        o.vertices().iter().map(|&p| sh(p)).collect(),
                        o.velocities().to_vec(),
                    )
                })
                .collect::<Result<Vec<_>, _>>()?;
            let upd = lat.set_objects(objects)?;
            self.created += upd.mass_created;
            if self.cfg.wall_volume_correction {
                lat.track_wall_volume();
            }
            let copy = lat.copy_cells_from(&old, d)?;
            self.lost += copy.mass_dropped;
            if let Some(f) = self.frame.as_mut() {
                for p in [
                    &mut f.mid0,
                    &mut f.mid1,
                    &mut f.a,
                    &mut f.a_near,
                    &mut f.b,
                    &mut f.b_near,
                ] {
                    *p = sh(*p);
                }
            }
            if let Some((v, _)) = self.last_full.as_mut() {
                for p in v.iter_mut().flatten() {
                    *p = sh(*p);
                }
            }
            self.source = None;
            self.band_growths += 1;
        }
        self.lattice = Some(lat);
        self.band = (off, size);
        Ok(())
    }
    /// The unit conversion.
    pub fn units(&self) -> &Units {
        &self.units
    }
    /// The cost estimate of the configuration.
    pub fn cost(&self) -> &LatticeCost {
        &self.cost
    }
    /// The configuration.
    pub fn config(&self) -> &LatticeConfig {
        &self.cfg
    }
    /// The lattice (lattice units; cell (i, j) covers the band's origin + Δx·\[i, i+1\] × \[j, j+1\],
    /// [`Self::band`]: the region's origin unless the band grows with the crack).
    pub fn lattice(&self) -> &Lattice {
        self.lattice.as_ref().expect("lattice present")
    }
    /// Max Mach and δp/p0 measured so far.
    pub fn monitor(&self) -> Monitor {
        self.monitor
    }
    /// Force/moment transfer check of the latest load evaluation.
    pub fn transfer_check(&self) -> TransferCheck {
        self.check
    }
    /// Worst (relative force error, relative moment error) over all evaluations so far.
    pub fn worst_transfer(&self) -> (f64, f64) {
        self.worst
    }
    /// Per-segment forces (N/m, excursion part δp only) of the latest evaluation: (upper, lower).
    pub fn segment_forces(&self) -> (&[[f64; 2]], &[[f64; 2]]) {
        (&self.seg_forces[0], &self.seg_forces[1])
    }
    /// Fluid time (s): the lattice clock, a whole number of lattice steps.
    pub fn lattice_time(&self) -> f64 {
        self.clock
    }
    /// Physical position (m) → lattice coordinates.
    pub fn to_lattice(&self, p: [f64; 2]) -> [f64; 2] {
        let (o, b) = (self.cfg.region.origin, self.band.0);
        [
            (p[0] - o[0]) / self.cfg.dx - b[0] as f64,
            (p[1] - o[1]) / self.cfg.dx - b[1] as f64,
        ]
    }
    /// Absolute pressure (Pa) of the lattice cell that holds the physical point `p`; `None`
    /// where that cell is fully solid or outside the grid (no fluid there). Before the first
    /// geometry update the lattice is all fluid at rest at the reference pressure, also where a
    /// growing band ([`LatticeConfig::band_margin`]) has no cells yet.
    pub fn pressure_at(&self, p: [f64; 2]) -> Option<f64> {
        let lat = self.lattice.as_ref()?;
        if self.faces.is_none() {
            let r = self.cfg.region;
            let inside = (0..2).all(|i| p[i] >= r.origin[i] && p[i] < r.origin[i] + r.size[i]);
            return inside.then_some(self.cfg.reference_pressure);
        }
        let q = self.to_lattice(p);
        if !(q[0] >= 0.0 && q[1] >= 0.0) {
            return None;
        }
        let (x, y) = (q[0].floor() as usize, q[1].floor() as usize);
        let c = lat.cell_state(x, y)?;
        Some(self.cfg.reference_pressure + self.units.pressure_to_physical(c.dp))
    }

    /// Mean absolute pressure (Pa) over the active cells.
    pub fn mean_pressure(&self) -> f64 {
        let lat = self.lattice();
        let (nx, ny) = (lat.nx(), lat.ny());
        let (mut s, mut n) = (0.0, 0usize);
        for y in 0..ny {
            for x in 0..nx {
                if let Some(c) = lat.cell_state(x, y) {
                    s += c.dp;
                    n += 1;
                }
            }
        }
        let dp = if n > 0 { s / n as f64 } else { 0.0 };
        self.cfg.reference_pressure + self.units.pressure_to_physical(dp)
    }
    /// Geometry updates so far: (full, velocity only; see [`LatticeConfig::geometry_tolerance`]).
    pub fn geometry_updates(&self) -> (u64, u64) {
        self.updates
    }

    /// Geometry updates that moved only the tip zone's vertices
    /// ([`LatticeConfig::tip_zone`]); not counted in [`Self::geometry_updates`].
    pub fn tip_updates(&self) -> u64 {
        self.tip_updates
    }

    /// With a tip zone ([`LatticeConfig::tip_zone`] > 0), the two polygons to hand the lattice
    /// when every face vertex outside the zone lies within the tolerance of where the lattice
    /// holds it (max norm): those keep the lattice's positions, the others take `up`'s and
    /// `lo`'s, and all vertices the new velocities. `None` (a full update is due) when a
    /// vertex outside the zone moved more, the vertex counts or face edges changed, or there
    /// is no zone.
    fn hold_outside_tip_zone(
        &self,
        up: &SolidObject,
        lo: &SolidObject,
    ) -> Result<Option<[SolidObject; 2]>, LatticeError> {
        let (tol, zone) = (self.cfg.geometry_tolerance, self.cfg.tip_zone);
        let Some((_, offsets)) = self.last_full.as_ref().filter(|_| tol > 0.0 && zone > 0.0) else {
            return Ok(None);
        };
        if *offsets != self.offsets {
            return Ok(None);
        }
        let m = self.stations;
        let [held_up, held_lo] = self.lattice().objects() else {
            return Ok(None);
        };
        // one face: `None` when a vertex outside the zone moved more than the tolerance
        let hold = |now: &SolidObject, then: &SolidObject, off: usize| {
            let (vn, vt) = (now.vertices(), then.vertices());
            if vn.len() != vt.len() || m < 2 || off + m > vn.len() {
                return Ok(None);
            }
            // station k is vertex off + k (`off` the first face edge, from station 0)
            let (s0, s1) = (vn[off], vn[off + m - 1]);
            let mut vs = vn.to_vec();
            for i in off..off + m {
                let (p, q) = (vn[i], vt[i]);
                if norm(sub(p, s0)) <= zone || norm(sub(p, s1)) <= zone {
                    continue;
                }
                if (p[0] - q[0]).abs() > tol || (p[1] - q[1]).abs() > tol {
                    return Ok(None);
                }
                vs[i] = q;
            }
            self.face_object(vs, now.velocities().to_vec()).map(Some)
        };
        let (Some(hu), Some(hl)) = (
            hold(up, held_up, self.offsets[0])?,
            hold(lo, held_lo, self.offsets[1])?,
        ) else {
            return Ok(None);
        };
        Ok(Some([hu, hl]))
    }

    /// Counts a full geometry update to the face polygons `up`, `lo` and, with a tolerance,
    /// keeps their vertices and face edges for [`Self::within_tolerance`].
    fn record_full_update(&mut self, up: &SolidObject, lo: &SolidObject) {
        if self.cfg.geometry_tolerance > 0.0 {
            self.last_full = Some((
                [up.vertices().to_vec(), lo.vertices().to_vec()],
                self.offsets,
            ));
        }
        self.updates.0 += 1;
    }

    /// Whether the face polygons `up`, `lo` (lattice units) have the vertex counts and face
    /// edges of the last full update and no vertex moved more than the tolerance since (max
    /// norm).
    fn within_tolerance(&self, up: &SolidObject, lo: &SolidObject) -> bool {
        let tol = self.cfg.geometry_tolerance;
        let Some((last, offsets)) = self.last_full.as_ref().filter(|_| tol > 0.0) else {
            return false;
        };
        *offsets == self.offsets
            && [up, lo].iter().zip(last).all(|(now, then)| {
                now.vertices().len() == then.len()
                    && now
                        .vertices()
                        .iter()
                        .zip(then)
                        .all(|(a, b)| (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol)
            })
    }

    /// Volume accounts since the first geometry update.
    pub fn balance(&self) -> VolumeBalance {
        let lat = self.lattice();
        let dx2 = self.cfg.dx * self.cfg.dx;
        let v = self.faces.as_ref().map(crack_area).unwrap_or(self.v0);
        VolumeBalance {
            injected: self.injected,
            crack_volume: v,
            initial_crack_volume: self.v0,
            storage: (lat.total_mass() - self.mass0) / P0 * dx2,
            created: self.created / P0 * dx2,
            lost: self.lost / P0 * dx2,
            in_solid_cells: lat.fluid_in_solid_cells() / P0 * dx2,
            cavitated: self.cavitated / P0 * dx2,
            wall_correction: self.wall.0 / P0 * dx2,
            wall_correction_gross: self.wall.1 / P0 * dx2,
            dry: -self.dry / P0 * dx2,
        }
    }

    /// Sets [`LatticeConfig::min_cells_per_task`] of this fluid and its lattice (kept when the
    /// band grows): the fewest cells one parallel task of a lattice step takes, and whether the
    /// geometry updates and face forces split across threads at all (only on a lattice of at
    /// least that many cells). Results do not depend on it.
    pub fn set_min_cells_per_task(&mut self, n: usize) {
        self.cfg.min_cells_per_task = n.max(1);
        if let Some(l) = self.lattice.as_mut() {
            l.set_min_cells_per_task(n);
        }
    }

    fn lat_mut(&mut self) -> &mut Lattice {
        self.lattice.as_mut().expect("lattice present")
    }

    fn frame_for(&self, c: &CrackFaces, ci: usize) -> Result<Frame, LatticeError> {
        let m = c.upper.len();
        let l = |p: [f64; 2]| self.to_lattice(p);
        let mid = |k: usize| {
            let (u, w) = (l(c.upper.positions[k]), l(c.lower.positions[k]));
            [0.5 * (u[0] + w[0]), 0.5 * (u[1] + w[1])]
        };
        let (mid0, mid1) = (mid(0), mid(m - 1));
        let ch = sub(mid1, mid0);
        let len = norm(ch);
        if len.is_nan() || len <= 1e-9 {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "the crack's end stations coincide (zero chord)",
            });
        }
        let d = [ch[0] / len, ch[1] / len];
        let n = [-d[1], d[0]];
        // beyond the whole region, so that a growing band keeps the same far vertices
        let far = 2.0 * (self.cost.nx + self.cost.ny) as f64 + 8.0;
        Ok(Frame {
            mid0,
            mid1,
            a: add_s(mid0, d, -far),
            a_near: add_s(mid0, d, -3.0),
            b: add_s(mid1, d, far),
            b_near: add_s(mid1, d, 3.0),
            n,
            far,
        })
    }

    /// The polygon of one face (lattice units) and the index of its first face edge.
    fn polygon(
        &self,
        fr: &Frame,
        c: &CrackFaces,
        upper: bool,
    ) -> Result<(SolidObject, usize), LatticeError> {
        let (face, other) = if upper {
            (&c.upper, &c.lower)
        } else {
            (&c.lower, &c.upper)
        };
        let m = face.len();
        let cu = self.units.velocity_scale();
        let lv = |v: [f64; 2]| [v[0] / cu, v[1] / cu];
        let mut vs: Vec<[f64; 2]> = Vec::with_capacity(m + 8);
        let mut vel: Vec<[f64; 2]> = Vec::with_capacity(m + 8);
        vs.push(fr.a);
        vel.push([0.0; 2]);
        vs.push(fr.a_near);
        vel.push([0.0; 2]);
        let p0 = self.to_lattice(face.positions[0]);
        let q0 = self.to_lattice(other.positions[0]);
        let mid_v = |k: usize| {
            let (a, b) = (face.velocities[k], other.velocities[k]);
            lv([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
        };
        if norm(sub(p0, q0)) > 1e-12 {
            vs.push(fr.mid0);
            vel.push(mid_v(0));
        }
        let off = vs.len() - 1; // edge from the last closing vertex to station 0 precedes
        for k in 0..m {
            vs.push(self.to_lattice(face.positions[k]));
            vel.push(lv(face.velocities[k]));
        }
        let pe = self.to_lattice(face.positions[m - 1]);
        let qe = self.to_lattice(other.positions[m - 1]);
        if norm(sub(pe, qe)) > 1e-12 {
            vs.push(fr.mid1);
            vel.push(mid_v(m - 1));
        }
        let s = if upper { fr.far } else { -fr.far };
        vs.push(fr.b_near);
        vel.push([0.0; 2]);
        vs.push(fr.b);
        vel.push([0.0; 2]);
        vs.push(add_s(fr.b, fr.n, s));
        vel.push([0.0; 2]);
        vs.push(add_s(fr.a, fr.n, s));
        vel.push([0.0; 2]);
        let obj = self.face_object(vs, vel)?;
        // edge `off` joins the vertex before station 0 to station 0; face segment k is edge off+1+k
        Ok((obj, off + 1))
    }

    /// A face polygon (lattice units) as a lattice object; its geometry errors name the crack.
    fn face_object(
        &self,
        vertices: Vec<[f64; 2]>,
        velocities: Vec<[f64; 2]>,
    ) -> Result<SolidObject, LatticeError> {
        SolidObject::new(vertices, velocities).map_err(|e| match e {
            LbmError::Geometry { reason, .. } => LatticeError::Faces {
                crack: self.crack,
                reason,
            },
            e => e.into(),
        })
    }

    fn select_crack(b: &SolidBoundary) -> Result<(usize, &CrackFaces), LatticeError> {
        let ci = b
            .cracks
            .iter()
            .position(|c| c.well_station.is_some())
            .unwrap_or(0);
        let c = b.cracks.get(ci).ok_or(LatticeError::Faces {
            crack: 0,
            reason: "no crack",
        })?;
        let m = c.upper.len();
        if m < 2
            || c.lower.len() != m
            || c.upper.velocities.len() != m
            || c.lower.velocities.len() != m
        {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "faces must pair station by station (>= 2 stations, one velocity each)",
            });
        }
        if c.upper
            .positions
            .iter()
            .chain(&c.lower.positions)
            .chain(&c.upper.velocities)
            .chain(&c.lower.velocities)
            .any(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "face positions and velocities must be finite",
            });
        }
        Ok((ci, c))
    }

    /// Evaluates the face forces on the current lattice geometry and the transfer check.
    fn evaluate_forces(&mut self) -> Result<(), LatticeError> {
        let Some(c) = self.faces.clone() else {
            return Ok(());
        };
        let fs = self.units.force_scale();
        let dx = self.cfg.dx;
        let org = self.band().origin;
        let centre = {
            let m = c.upper.len();
            let a = c.upper.positions[0];
            let b = c.lower.positions[m - 1];
            [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
        };
        let mut chk = TransferCheck::default();
        let nseg = self.stations - 1;
        // both faces' forces at once (on two threads if the pool has them), then the books in
        // face order
        let all = self.lattice().face_forces_each(self.cfg.samples_per_cell)?;
        for (k, face) in [&c.upper, &c.lower].into_iter().enumerate() {
            let lat = self.lattice();
            let ff = &all[k];
            let obj = &lat.objects()[k];
            let off = self.offsets[k];
            let mut seg = vec![[0.0; 2]; nseg];
            for (e, f) in ff.iter().enumerate() {
                let fp = [f[0] * fs, f[1] * fs];
                let (a, b) = obj.edge(e);
                let r = [
                    org[0] + 0.5 * (a[0] + b[0]) * dx - centre[0],
                    org[1] + 0.5 * (a[1] + b[1]) * dx - centre[1],
                ];
                chk.lattice_force[0] += fp[0];
                chk.lattice_force[1] += fp[1];
                chk.lattice_moment += cross(r, fp);
                if e >= off && e < off + nseg {
                    seg[e - off] = fp;
                } else {
                    chk.unassigned_force[0] += fp[0];
                    chk.unassigned_force[1] += fp[1];
                }
            }
            for (j, fj) in seg.iter().enumerate() {
                let (a, b) = (face.positions[j], face.positions[j + 1]);
                let r = [
                    0.5 * (a[0] + b[0]) - centre[0],
                    0.5 * (a[1] + b[1]) - centre[1],
                ];
                chk.solid_force[0] += fj[0];
                chk.solid_force[1] += fj[1];
                chk.solid_moment += cross(r, *fj);
                chk.force_scale += norm(*fj);
                chk.moment_scale += cross(r, *fj).abs();
            }
            self.seg_forces[k] = seg;
        }
        self.worst.0 = self.worst.0.max(chk.relative_force_error());
        self.worst.1 = self.worst.1.max(chk.relative_moment_error());
        self.check = chk;
        Ok(())
    }

    fn check_limits(&mut self) -> Result<(), LatticeError> {
        let limits = self.cfg.limits;
        let lat = self.lattice();
        let s = lat.summary(&Limits {
            mach_max: f64::INFINITY,
            dp_max: f64::INFINITY,
            ..limits
        });
        let s = s?;
        self.monitor.max_mach = self.monitor.max_mach.max(s.limits.mach);
        self.monitor.max_dp_over_p0 = self.monitor.max_dp_over_p0.max(s.limits.dp_over_p0);
        self.monitor.active_cells = s.active_cells;
        self.monitor.steps = s.step;
        hydrofrac_lbm::check_limits(s.limits.mach, s.limits.dp_over_p0, self.cfg.tau, &limits)?;
        Ok(())
    }

    fn select_well_cells(&self, well: [f64; 2]) -> Result<Vec<(usize, usize)>, LatticeError> {
        let lat = self.lattice();
        let p = self.to_lattice(well);
        let r = self.cfg.well_radius / self.cfg.dx;
        let reach = r.max(3.0).ceil() as i64 + 1;
        let (nx, ny) = (lat.nx() as i64, lat.ny() as i64);
        let (cx, cy) = (p[0].floor() as i64, p[1].floor() as i64);
        let mut inside = Vec::new();
        // fallback: the least solid active cell within three cells (then the nearest)
        let mut nearest: Option<((f64, f64), (usize, usize))> = None;
        for y in (cy - reach).max(0)..=(cy + reach).min(ny - 1) {
            for x in (cx - reach).max(0)..=(cx + reach).min(nx - 1) {
                if lat.cell_kind(x as usize, y as usize) == kind::SOLID {
                    continue;
                }
                let eps = lat.solid_fraction(x as usize, y as usize);
                let d = (x as f64 + 0.5 - p[0]).hypot(y as f64 + 0.5 - p[1]);
                // a source in a nearly solid cell compresses a sliver of fluid: mostly-fluid
                // cells only (ε < ½)
                if d <= r && eps < 0.5 {
                    inside.push((x as usize, y as usize));
                }
                let key = (eps, d);
                if d <= 3.0 && nearest.is_none_or(|n| key < n.0) {
                    nearest = Some((key, (x as usize, y as usize)));
                }
            }
        }
        if inside.is_empty() {
            match nearest {
                Some((_, c)) => inside.push(c),
                None => {
                    return Err(LatticeError::WellNotWetted {
                        x: well[0],
                        y: well[1],
                    });
                }
            }
        }
        Ok(inside)
    }

    /// [`FluidModel::advance`], the face forces evaluated at the end if `forces`
    /// ([`FluidModel::advance_without_loads`] otherwise).
    fn advance_and_evaluate(
        &mut self,
        dt: f64,
        rate: f64,
        forces: bool,
    ) -> Result<(), LatticeError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(LatticeError::Config {
                field: "dt",
                value: dt,
                reason: "must be finite and >= 0",
            });
        }
        if !rate.is_finite() {
            return Err(LatticeError::Config {
                field: "rate",
                value: rate,
                reason: "must be finite",
            });
        }
        if self.faces.is_none() {
            return Err(LatticeError::Order("advance before update_geometry"));
        }
        let well = self.well;
        self.time += dt;
        self.pending_volume += rate * dt;
        let h = self.units.dt();
        let n = ((self.time - self.clock) / h + 0.5).floor().max(0.0) as u64;
        if n == 0 {
            return Ok(());
        }
        let cells = self.select_well_cells(well)?;
        let q_lat = self
            .units
            .volume_rate_to_lattice(self.pending_volume / (n as f64 * h));
        self.injected += self.pending_volume;
        self.pending_volume = 0.0;
        if self
            .source
            .as_ref()
            .is_none_or(|(c, q)| *c != cells || *q != q_lat)
        {
            let lat = self.lat_mut();
            lat.clear_sources();
            if q_lat != 0.0 {
                lat.add_source(&cells, q_lat)?;
            }
            self.source = Some((cells, q_lat));
        }
        let floor = self.cfg.cavitation_pressure.map(|pc| {
            self.units
                .pressure_to_lattice(pc - self.cfg.reference_pressure)
        });
        for _ in 0..n {
            self.lat_mut().step()?;
            if let Some(dp_min) = floor {
                if self.cfg.condensation {
                    let (added, removed) = self.lat_mut().apply_cavitation_reversible(dp_min)?;
                    self.cavitated += added - removed;
                } else {
                    let added = self.lat_mut().apply_cavitation(dp_min)?;
                    self.cavitated += added;
                }
            }
            self.since_check += 1;
            if self.since_check >= self.cfg.monitor_every {
                self.since_check = 0;
                self.check_limits()?;
            }
        }
        self.clock += n as f64 * h;
        if forces {
            self.evaluate_forces()?;
        }
        Ok(())
    }
}

impl FluidModel for LatticeFluid {
    type Error = LatticeError;

    /// One lattice step Δt = (τ − ½)Δx²/(3ν).
    fn stable_time_step(&self) -> f64 {
        self.units.dt()
    }

    fn update_geometry(&mut self, b: &SolidBoundary, _step: &FluidStep) -> Result<(), Self::Error> {
        let (ci, c) = Self::select_crack(b)?;
        let c = c.clone();
        let first = self.faces.is_none();
        if !first && ci != self.crack {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "the well moved to another crack",
            });
        }
        self.crack = ci;
        self.well = b.well.position;
        if let Some((off, size)) = self.band_needed(&c) {
            self.regrid(off, size)?;
        }
        // keep the far frame while the crack's ends move less than one cell
        let fresh = self.frame_for(&c, ci)?;
        let frame = match self.frame {
            Some(f)
                if norm(sub(f.mid0, fresh.mid0)) < 1.0
                    && norm(sub(f.mid1, fresh.mid1)) < 1.0
                    && norm(sub(f.n, fresh.n)) < 1e-3 =>
            {
                Frame {
                    mid0: fresh.mid0,
                    mid1: fresh.mid1,
                    ..f
                }
            }
            _ => fresh,
        };
        let (up, ou) = self.polygon(&frame, &c, true)?;
        let (lo, ol) = self.polygon(&frame, &c, false)?;
        self.frame = Some(frame);
        self.offsets = [ou, ol];
        self.stations = c.upper.len();
        if first {
            let dp0 = self
                .units
                .pressure_to_lattice(self.cfg.initial_pressure - self.cfg.reference_pressure);
            self.record_full_update(&up, &lo);
            let track = self.cfg.wall_volume_correction;
            let lat = self.lat_mut();
            lat.set_objects(vec![up, lo])?;
            lat.set_equilibrium(|_, _| (dp0, [0.0, 0.0]));
            if track {
                lat.track_wall_volume();
            }
            self.mass0 = self.lattice().total_mass();
            self.v0 = crack_area(&c);
            self.faces = Some(c);
            self.check_limits()?;
            self.evaluate_forces()?;
        } else {
            let mut full = false;
            let [mu, ml] = if let Some([hu, hl]) = self.hold_outside_tip_zone(&up, &lo)? {
                // the faces outside the tip zone moved less than the tolerance: the tip zone's
                // vertices move, the rest keep their cells; new wall velocities everywhere
                self.tip_updates += 1;
                [hu, hl]
            } else if self.within_tolerance(&up, &lo) {
                // the faces moved less than the tolerance since the last full update: new wall
                // velocities only (same stations, so the segment forces still fit)
                let lat = self.lat_mut();
                lat.update_object_velocities(0, up.velocities())?;
                lat.update_object_velocities(1, lo.velocities())?;
                self.updates.1 += 1;
                self.faces = Some(c);
                return Ok(());
            } else {
                self.record_full_update(&up, &lo);
                full = true;
                [up, lo]
            };
            let upd = self.lat_mut().update_objects(vec![(0, mu), (1, ml)])?;
            self.created += upd.mass_created;
            self.lost += upd.mass_lost;
            if full && self.cfg.wall_volume_correction {
                // every cell's fluid fraction is now current: its mass follows it
                let c = self.lat_mut().correct_wall_volume()?;
                self.wall.0 += c.net;
                self.wall.1 += c.gross;
                self.dry += c.lost;
            }
            self.faces = Some(c);
            // the crack grew or shrank: the per-segment forces of the last step belong to the
            // old faces; evaluate them on the new ones so that `loads` matches the geometry
            let nseg = self.stations.saturating_sub(1);
            if self.seg_forces.iter().any(|f| f.len() != nseg) {
                self.evaluate_forces()?;
            }
        }
        Ok(())
    }

    fn advance(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        self.advance_and_evaluate(dt, rate, true)
    }

    /// Skips the face forces' evaluation: the loads keep those of the last `advance` (or of
    /// a geometry update that changed the faces' stations).
    fn advance_without_loads(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        self.advance_and_evaluate(dt, rate, false)
    }

    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, Self::Error> {
        let mut out = FaceLoads::zeros_like(b);
        if self.faces.is_none() {
            return Ok(out);
        }
        let ci = self.crack;
        let (Some(c), Some(l)) = (b.cracks.get(ci), out.cracks.get_mut(ci)) else {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "the boundary lacks the lattice's crack",
            });
        };
        let nseg = self.stations.saturating_sub(1);
        if l.upper.len() != nseg
            || l.lower.len() != nseg
            || self.seg_forces.iter().any(|f| f.len() != nseg)
        {
            return Err(LatticeError::Faces {
                crack: ci,
                reason: "faces changed since the last geometry update",
            });
        }
        let p_ref = self.cfg.reference_pressure;
        for (k, (face, dst)) in [(&c.upper, &mut l.upper), (&c.lower, &mut l.lower)]
            .into_iter()
            .enumerate()
        {
            let sign = if k == 0 { 1.0 } else { -1.0 };
            for (j, dj) in dst.iter_mut().enumerate() {
                let len = norm(sub(face.positions[j + 1], face.positions[j]));
                let n = face.segment_left_normal(j);
                let f = self.seg_forces[k][j];
                let t = if len > 0.0 {
                    [f[0] / len, f[1] / len]
                } else {
                    [0.0; 2]
                };
                *dj = [t[0] + sign * p_ref * n[0], t[1] + sign * p_ref * n[1]];
            }
        }
        Ok(out)
    }
}
