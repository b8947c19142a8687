//! The finite-volume lubrication solver.

// Structure-of-arrays loops index several per-cell arrays by the same cell number.
#![allow(clippy::needless_range_loop)]

use crate::error::{LubricationError, finite, non_negative, positive};
use crate::fluid::{Fluid, inverse_cube_integral};

/// Where fluid is injected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Well {
    /// Symmetric half model: the path starts at the well (station 0 is the symmetry plane, a
    /// no-flow boundary) and cell 0 receives half the total rate, Q/2.
    SymmetryPlane,
    /// Full model: the well sits at interior station `k`; each of the two wings (cells k−1 and k)
    /// receives Q/2.
    Station(usize),
    /// Full model with the well inside cell `k` (e.g. the dual cell of a well node when the cells
    /// are centred on the solid's face stations): the cell receives the whole rate Q, and the
    /// wings are the cells below and above it.
    Cell(usize),
    /// No injection (rates passed to [`LubricationSolver::step`] must then be 0).
    None,
}

/// Condition at one end of the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Boundary {
    /// No flow (a crack tip, or the symmetry plane of a half model).
    Closed,
    /// Prescribed fluid pressure (Pa) at the end station (an outlet; used by slot tests).
    Pressure(f64),
}

/// Which stabilisation flux [`LubricationConfig::pressure_stabilisation`] adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StabilisationKind {
    /// q_f = α_f (p_{f−1} − p_f): an extra conductance, also on smooth pressure fields (an
    /// equivalent residual aperture (12 μ L α)^{1/3}).
    #[default]
    Jump,
    /// q_f = α_f (J_f − ½(J_{f−1} + J_{f+1})), J_g = p_{g−1} − p_g the jump at face g (a
    /// fourth-difference, "hyper-diffusion" flux): it sees the checkerboard twice as strongly
    /// as [`StabilisationKind::Jump`] (J_{f±1} = −J_f) and vanishes on a linear pressure
    /// (O(h³ p''') on smooth fields). Next to a closed cell the missing jump is replaced by the
    /// other neighbour's (q = α(J_f − J_{f±1})); a face with no open neighbour face gets α J_f.
    /// Implicit: the pressure system becomes pentadiagonal (banded elimination, partial
    /// pivoting).
    FourthDifference,
}

/// How the fluid front is modelled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrontModel {
    /// Zero lag (default): every open cell is full of fluid; the front is the crack tip.
    ZeroLag,
    /// Fluid lag: a cell whose pressure would fall below `cavitation_pressure` (Pa) is held at
    /// that pressure and only partly filled; the front lies inside the first partly filled cell.
    Lag {
        /// Pressure of the lag zone (vapour or pore pressure, absolute, Pa).
        cavitation_pressure: f64,
    },
    /// Sub-element tip lag: zero lag everywhere (a newly opened cell is full, its pressure an
    /// unknown) except that the open cell next to a tip (the last open cell before a dry cell
    /// or a closed path end, on the side away from the well) may not fall below
    /// `cavitation_pressure`: there it is held at that pressure and only partly filled, the
    /// unfilled part counted as lag void ([`LubricationSolver::lag_void`]). It refills (turns
    /// wet) once its fluid exceeds its volume at that pressure. The front therefore lies within
    /// one cell of the tip; with the floor never reached the result is the zero-lag one.
    TipLag {
        /// Floor of the tip cell's pressure (absolute, Pa).
        cavitation_pressure: f64,
    },
}

/// Static description of the path and the fluid.
#[derive(Debug, Clone, PartialEq)]
pub struct LubricationConfig {
    /// Arc lengths s₀ < s₁ < … of the crack-face node stations (m). Cell i spans [sᵢ, sᵢ₊₁].
    pub stations: Vec<f64>,
    /// The fluid.
    pub fluid: Fluid,
    /// The well.
    pub well: Well,
    /// Condition at station 0.
    pub start: Boundary,
    /// Condition at the last station.
    pub end: Boundary,
    /// Front model.
    pub front: FrontModel,
    /// Pressure-jump stabilisation factor β ≥ 0 (default 0 = off; 1 is the recommended value
    /// with a compliance). With a station compliance the cell checkerboard p_a = (−1)^a P moves
    /// no station (each station sees the mean of its two cells), so only the cubic-law flux
    /// controls it and near a tip, where w³ → 0, it is nearly free. β > 0 adds a conservative
    /// flux α_f (p_{f−1} − p_f) on every face between two open cells, with
    /// α_f = β/(4Δt) · ½(K_{f−1} + K_f) and K_i the volume compliance of cell i to a uniform
    /// pressure change (m²/Pa): the checkerboard then sees β times the compliance a uniform
    /// pressure sees. α scales as Δt/ρ_s for an explicit solid (→ 0 with the mesh size); it acts
    /// only in steps with a compliance.
    pub pressure_stabilisation: f64,
    /// The form of the stabilisation flux (default [`StabilisationKind::Jump`]).
    pub stabilisation_kind: StabilisationKind,
}

impl LubricationConfig {
    /// A closed path with the given well, zero lag.
    pub fn new(stations: Vec<f64>, fluid: Fluid, well: Well) -> Self {
        Self {
            stations,
            fluid,
            well,
            start: Boundary::Closed,
            end: Boundary::Closed,
            front: FrontModel::ZeroLag,
            pressure_stabilisation: 0.0,
            stabilisation_kind: StabilisationKind::Jump,
        }
    }
}

/// Apertures handed over by the solid, at the end of the coming step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Apertures<'a> {
    /// One opening per station (m); linear along each cell. Negative values count as closed.
    Stations(&'a [f64]),
    /// One opening per cell (m); constant along each cell. Negative values count as closed.
    Cells(&'a [f64]),
    /// One opening per cell, at a node inside the cell (arc length `nodes[i]` ∈ [station i,
    /// station i+1]), varying linearly between neighbouring nodes: the dual cells of a solid's
    /// face stations. Cell volume `apertures[i]` × cell length (lumped, like a lumped-mass
    /// solid's nodal load); face resistance the exact ∫12μ/w³ of the linear profile between the
    /// two nodes (split at the face), so a tip face whose node is closed carries nothing.
    /// Negative values count as closed.
    Nodal {
        /// Opening at each cell's node (m).
        apertures: &'a [f64],
        /// Arc length of each cell's node (m).
        nodes: &'a [f64],
    },
}

/// The solid's geometry for one fluid step.
///
/// `compliance` (optional, m/Pa, same layout as the apertures) tells the fluid how the apertures
/// will respond to a change of its pressure before the solid sees it: Δw = c·Δp̄, with Δp̄ the
/// length-weighted mean pressure change of the cells adjacent to a station (or of the cell).
/// For an explicit solid with lumped masses this is known exactly (c = h²/2 · (1/m₊ + 1/m₋) ·
/// tributary length over a step h); supplying it makes the staggered scheme stable at the
/// solid's own step even with a physically stiff fluid (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry<'a> {
    /// The apertures.
    pub apertures: Apertures<'a>,
    /// Optional aperture compliance to the fluid pressure.
    pub compliance: Option<&'a [f64]>,
}

impl<'a> Geometry<'a> {
    /// Per-station apertures, no compliance.
    pub fn stations(w: &'a [f64]) -> Self {
        Self {
            apertures: Apertures::Stations(w),
            compliance: None,
        }
    }
    /// Per-cell apertures, no compliance.
    pub fn cells(w: &'a [f64]) -> Self {
        Self {
            apertures: Apertures::Cells(w),
            compliance: None,
        }
    }
    /// Per-cell apertures at nodes inside the cells ([`Apertures::Nodal`]), no compliance.
    pub fn nodal(w: &'a [f64], nodes: &'a [f64]) -> Self {
        Self {
            apertures: Apertures::Nodal {
                apertures: w,
                nodes,
            },
            compliance: None,
        }
    }
    /// The same geometry with a compliance.
    pub fn with_compliance(mut self, c: &'a [f64]) -> Self {
        self.compliance = Some(c);
        self
    }
}

/// State of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// Closed: no volume, no fluid, no flow.
    Dry,
    /// Full of fluid; its pressure is an unknown.
    Wet,
    /// Partly filled lag cell held at the cavitation pressure.
    Lag,
}

/// Fluid volume accounts (m² per unit depth, in reference volumes m/ρ₀).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeBalance {
    /// Fluid present at the start (after [`LubricationSolver::fill`]).
    pub initial: f64,
    /// ∫ injection dt delivered to this path (Q/2·t for a half model).
    pub injected: f64,
    /// Net inflow through pressure boundaries.
    pub boundary_inflow: f64,
    /// Σ cell fluid (reference volumes) now.
    pub stored: f64,
    /// Fluid volume at its current density: the crack volume filled by fluid.
    pub fracture_volume: f64,
    /// stored − fracture_volume: the part stored by fluid compression, Σ c_f (p − p_ref) V.
    pub compression: f64,
    /// Fluid left in cells that closed completely with no open neighbour.
    pub trapped: f64,
}

impl VolumeBalance {
    /// initial + injected + boundary_inflow − stored − trapped (zero to round-off).
    pub fn residual(&self) -> f64 {
        self.initial + self.injected + self.boundary_inflow - self.stored - self.trapped
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Wet cells after the step.
    pub wet_cells: usize,
    /// Lag cells after the step.
    pub lag_cells: usize,
    /// Active-set passes (1 for zero lag).
    pub iterations: usize,
}

/// The implicit-pressure finite-volume solver (see the crate docs for the equations).
#[derive(Debug, Clone)]
pub struct LubricationSolver {
    cfg: LubricationConfig,
    // per cell (structure of arrays)
    len: Vec<f64>,
    centre: Vec<f64>,
    mass: Vec<f64>,
    pressure: Vec<f64>,
    volume: Vec<f64>,
    state: Vec<CellState>,
    // scratch
    w_st: Vec<f64>,
    w_cell: Vec<f64>,
    trans: Vec<f64>, // face transmissivity, faces 0..=n (0 and n are boundary faces)
    k_lo: Vec<f64>,
    k_di: Vec<f64>,
    k_up: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    r: Vec<f64>,
    x: Vec<f64>,
    new_mass: Vec<f64>,
    /// Fourth-difference stabilisation: α_f per face (0: none) and the pentadiagonal system
    /// (row i holds columns i−2 ..= i+4 after pivoting).
    stab: Vec<f64>,
    band: Vec<[f64; 7]>,
    // accounts
    time: f64,
    initial: f64,
    injected: f64,
    boundary_inflow: f64,
    trapped: f64,
}

impl LubricationSolver {
    /// Validates the configuration; all cells start dry and empty at the reference pressure.
    pub fn new(cfg: LubricationConfig) -> Result<Self, LubricationError> {
        let s = &cfg.stations;
        if s.len() < 2 {
            return Err(LubricationError::Stations { index: 0 });
        }
        for (i, v) in s.iter().enumerate() {
            if !v.is_finite() || (i > 0 && *v <= s[i - 1]) {
                return Err(LubricationError::Stations { index: i });
            }
        }
        if let Well::Station(k) = cfg.well
            && (k == 0 || k + 1 >= s.len())
        {
            return Err(LubricationError::WellStation {
                station: k,
                stations: s.len(),
            });
        }
        if let Well::Cell(k) = cfg.well
            && k + 1 >= s.len()
        {
            return Err(LubricationError::WellStation {
                station: k,
                stations: s.len(),
            });
        }
        for (field, bc) in [("start", cfg.start), ("end", cfg.end)] {
            if let Boundary::Pressure(p) = bc {
                finite(field, p)?;
            }
        }
        if let FrontModel::Lag {
            cavitation_pressure,
        }
        | FrontModel::TipLag {
            cavitation_pressure,
        } = cfg.front
        {
            finite("cavitation_pressure", cavitation_pressure)?;
        }
        non_negative("pressure_stabilisation", cfg.pressure_stabilisation)?;
        let n = s.len() - 1;
        let len: Vec<f64> = (0..n).map(|i| s[i + 1] - s[i]).collect();
        let centre: Vec<f64> = (0..n).map(|i| 0.5 * (s[i + 1] + s[i])).collect();
        let p0 = cfg.fluid.reference_pressure();
        let z = vec![0.0; n];
        Ok(Self {
            len,
            centre,
            mass: z.clone(),
            pressure: vec![p0; n],
            volume: z.clone(),
            state: vec![CellState::Dry; n],
            w_st: vec![0.0; n + 1],
            w_cell: z.clone(),
            trans: vec![0.0; n + 1],
            k_lo: z.clone(),
            k_di: z.clone(),
            k_up: z.clone(),
            a: z.clone(),
            b: z.clone(),
            c: z.clone(),
            r: z.clone(),
            x: z.clone(),
            new_mass: z.clone(),
            stab: vec![0.0; n + 1],
            band: vec![[0.0; 7]; n],
            cfg,
            time: 0.0,
            initial: 0.0,
            injected: 0.0,
            boundary_inflow: 0.0,
            trapped: 0.0,
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.len.len()
    }
    /// The configuration.
    pub fn config(&self) -> &LubricationConfig {
        &self.cfg
    }
    /// Simulated time (s) since creation.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Cell pressures (Pa, absolute as the fluid sees them) — one per face segment.
    pub fn cell_pressures(&self) -> &[f64] {
        &self.pressure
    }
    /// Cell fluid amounts (reference volumes, m²).
    pub fn cell_fluid(&self) -> &[f64] {
        &self.mass
    }
    /// Cell states.
    pub fn cell_states(&self) -> &[CellState] {
        &self.state
    }
    /// Cell centres (arc length, m).
    pub fn cell_centres(&self) -> &[f64] {
        &self.centre
    }
    /// Crack volume of each cell at the last geometry (m²).
    pub fn cell_volumes(&self) -> &[f64] {
        &self.volume
    }
    /// Face transmissivities of the last step, faces 0..=n at the stations (m³/(Pa·s)/m).
    pub fn face_transmissivities(&self) -> &[f64] {
        &self.trans
    }

    /// Pressures interpolated to the stations (Pa): linear between cell centres; at the ends the
    /// boundary pressure when prescribed, else the end cell's pressure.
    pub fn station_pressures(&self) -> Vec<f64> {
        let n = self.cells();
        let mut out = Vec::with_capacity(n + 1);
        out.push(match self.cfg.start {
            Boundary::Pressure(p) => p,
            Boundary::Closed => self.pressure[0],
        });
        for j in 1..n {
            let (xa, xb) = (self.centre[j - 1], self.centre[j]);
            let t = (self.cfg.stations[j] - xa) / (xb - xa);
            out.push(self.pressure[j - 1] + t * (self.pressure[j] - self.pressure[j - 1]));
        }
        out.push(match self.cfg.end {
            Boundary::Pressure(p) => p,
            Boundary::Closed => self.pressure[n - 1],
        });
        out
    }

    /// Fluid flux through each station (m²/s, positive toward increasing arc length) from the last
    /// pressures and transmissivities.
    pub fn station_fluxes(&self) -> Vec<f64> {
        let n = self.cells();
        let mut q = vec![0.0; n + 1];
        for (f, qf) in q.iter_mut().enumerate().take(n).skip(1) {
            *qf = self.trans[f] * (self.pressure[f - 1] - self.pressure[f]);
        }
        if let Boundary::Pressure(p) = self.cfg.start {
            q[0] = self.trans[0] * (p - self.pressure[0]);
        }
        if let Boundary::Pressure(p) = self.cfg.end {
            q[n] = self.trans[n] * (self.pressure[n - 1] - p);
        }
        q
    }

    /// Volume accounts.
    pub fn balance(&self) -> VolumeBalance {
        let f = self.cfg.fluid;
        let mut stored = 0.0;
        let mut vol = 0.0;
        for i in 0..self.cells() {
            stored += self.mass[i];
            vol += match self.state[i] {
                CellState::Dry => 0.0,
                _ => self.mass[i] / f.relative_density(self.pressure[i]),
            };
        }
        VolumeBalance {
            initial: self.initial,
            injected: self.injected,
            boundary_inflow: self.boundary_inflow,
            stored,
            fracture_volume: vol,
            compression: stored - vol,
            trapped: self.trapped,
        }
    }

    /// Unfilled crack volume of the lag cells (m²): Σ over lag cells of V − m/ρ(p). With it the
    /// volume accounts close as Σ V (open cells) = fracture_volume + lag_void.
    pub fn lag_void(&self) -> f64 {
        let f = self.cfg.fluid;
        (0..self.cells())
            .filter(|&i| self.state[i] == CellState::Lag)
            .map(|i| self.volume[i] - self.mass[i] / f.relative_density(self.pressure[i]))
            .sum()
    }

    /// Whether open cell `i` is next to a tip: the cell beyond it (away from the well) is dry
    /// or past a closed path end.
    fn is_tip_cell(&self, i: usize) -> bool {
        let n = self.cells();
        let forward = match self.cfg.well {
            Well::Station(k) | Well::Cell(k) => i >= k,
            _ => true,
        };
        if forward {
            (i + 1 == n && self.cfg.end == Boundary::Closed)
                || (i + 1 < n && self.state[i + 1] == CellState::Dry)
        } else {
            (i == 0 && self.cfg.start == Boundary::Closed)
                || (i > 0 && self.state[i - 1] == CellState::Dry)
        }
    }

    /// Arc lengths of the fluid fronts (m) on the start and end sides of the well: the far edge
    /// of the last full cell reached from the well, plus the filled fraction of a following lag
    /// cell. `None` on a side without fluid, or when there is no well.
    pub fn fronts(&self) -> (Option<f64>, Option<f64>) {
        let n = self.cells();
        let f = self.cfg.fluid;
        let lag_fill = |i: usize| -> f64 {
            let cap = self.volume[i] * f.relative_density(self.pressure[i]);
            if cap > 0.0 {
                (self.mass[i] / cap).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let walk = |cells: &mut dyn Iterator<Item = usize>, forward: bool| -> Option<f64> {
            let mut front = None;
            for i in cells {
                match self.state[i] {
                    CellState::Wet => {
                        front = Some(if forward {
                            self.cfg.stations[i + 1]
                        } else {
                            self.cfg.stations[i]
                        })
                    }
                    CellState::Lag => {
                        let fill = lag_fill(i) * self.len[i];
                        if fill > 0.0 {
                            front = Some(if forward {
                                self.cfg.stations[i] + fill
                            } else {
                                self.cfg.stations[i + 1] - fill
                            });
                        }
                        break;
                    }
                    CellState::Dry => break,
                }
            }
            front
        };
        match self.cfg.well {
            Well::None => (None, None),
            Well::SymmetryPlane => (None, walk(&mut (0..n), true)),
            Well::Station(k) => (walk(&mut (0..k).rev(), false), walk(&mut (k..n), true)),
            Well::Cell(k) => (walk(&mut (0..=k).rev(), false), walk(&mut (k..n), true)),
        }
    }

    /// Fills every open cell of `geometry` with fluid at pressure `p` (Pa) and counts it as the
    /// initial fluid. Cells whose volume is zero stay dry.
    pub fn fill(&mut self, geometry: &Geometry<'_>, p: f64) -> Result<(), LubricationError> {
        finite("fill pressure", p)?;
        self.load_geometry(geometry)?;
        let rho = self.cfg.fluid.relative_density(p);
        if rho <= 0.0 {
            return Err(LubricationError::Decompressed {
                cell: 0,
                pressure: p,
            });
        }
        self.initial -= self.mass.iter().sum::<f64>();
        for i in 0..self.cells() {
            if self.volume[i] > 0.0 {
                self.state[i] = CellState::Wet;
                self.pressure[i] = p;
                self.mass[i] = self.volume[i] * rho;
            } else {
                self.state[i] = CellState::Dry;
                self.mass[i] = 0.0;
            }
        }
        self.initial += self.mass.iter().sum::<f64>();
        Ok(())
    }

    /// Moves the fluid onto a new path (the crack grew or was re-meshed). `carry[i_new]` names the
    /// old cell whose fluid and pressure cell `i_new` takes (`None`: starts dry and empty). Fluid
    /// of old cells not carried is counted as trapped, so the balance stays exact.
    pub fn regrid(
        &mut self,
        stations: Vec<f64>,
        well: Well,
        carry: &[Option<usize>],
    ) -> Result<(), LubricationError> {
        let mut cfg = self.cfg.clone();
        cfg.stations = stations;
        cfg.well = well;
        let mut next = Self::new(cfg)?;
        if carry.len() != next.cells() {
            return Err(LubricationError::Length {
                field: "carry",
                expected: next.cells(),
                got: carry.len(),
            });
        }
        let mut used = vec![false; self.cells()];
        for (i, o) in carry.iter().enumerate() {
            if let Some(o) = *o {
                if o >= self.cells() || used[o] {
                    return Err(LubricationError::Carry { index: i, old: o });
                }
                used[o] = true;
                next.mass[i] = self.mass[o];
                next.pressure[i] = self.pressure[o];
                next.state[i] = self.state[o];
                next.volume[i] = self.volume[o];
            }
        }
        let lost: f64 = (0..self.cells())
            .filter(|&o| !used[o])
            .map(|o| self.mass[o])
            .sum();
        next.time = self.time;
        next.initial = self.initial;
        next.injected = self.injected;
        next.boundary_inflow = self.boundary_inflow;
        next.trapped = self.trapped + lost;
        *self = next;
        Ok(())
    }

    /// Reads the apertures into `w_st`/`w_cell`, cell volumes and face transmissivities.
    fn load_geometry(&mut self, g: &Geometry<'_>) -> Result<(), LubricationError> {
        let n = self.cells();
        let mu12 = 12.0 * self.cfg.fluid.viscosity();
        let check = |field: &'static str, v: &[f64], want: usize| -> Result<(), LubricationError> {
            if v.len() != want {
                return Err(LubricationError::Length {
                    field,
                    expected: want,
                    got: v.len(),
                });
            }
            for (index, &value) in v.iter().enumerate() {
                if !value.is_finite() {
                    return Err(LubricationError::BadGeometry {
                        field,
                        index,
                        value,
                    });
                }
            }
            Ok(())
        };
        // Resistance R_f (Pa·s/m³ · m) of each face's two half cells; T = 1/(12μ ΣR).
        let mut half_lo = vec![0.0; n]; // from station i to centre of cell i
        let mut half_hi = vec![0.0; n]; // from centre of cell i to station i+1
        match g.apertures {
            Apertures::Stations(w) => {
                check("apertures", w, n + 1)?;
                for (d, s) in self.w_st.iter_mut().zip(w) {
                    *d = s.max(0.0);
                }
                for i in 0..n {
                    let (a, b) = (self.w_st[i], self.w_st[i + 1]);
                    let m = 0.5 * (a + b);
                    self.w_cell[i] = m;
                    self.volume[i] = self.len[i] * m;
                    half_lo[i] = inverse_cube_integral(0.5 * self.len[i], a, m);
                    half_hi[i] = inverse_cube_integral(0.5 * self.len[i], m, b);
                }
            }
            Apertures::Cells(w) => {
                check("apertures", w, n)?;
                for i in 0..n {
                    let m = w[i].max(0.0);
                    self.w_cell[i] = m;
                    self.volume[i] = self.len[i] * m;
                    half_lo[i] = inverse_cube_integral(0.5 * self.len[i], m, m);
                    half_hi[i] = half_lo[i];
                }
                // station apertures: mean of the neighbours (reporting only)
                self.w_st[0] = self.w_cell[0];
                self.w_st[n] = self.w_cell[n - 1];
                for j in 1..n {
                    self.w_st[j] = 0.5 * (self.w_cell[j - 1] + self.w_cell[j]);
                }
            }
            Apertures::Nodal {
                apertures: w,
                nodes,
            } => {
                check("apertures", w, n)?;
                check("nodes", nodes, n)?;
                let st = &self.cfg.stations;
                for (i, &x) in nodes.iter().enumerate() {
                    if x < st[i] || x > st[i + 1] {
                        return Err(LubricationError::BadGeometry {
                            field: "nodes (must lie in their cell)",
                            index: i,
                            value: x,
                        });
                    }
                }
                // a pressure boundary needs a face of non-zero length to its node
                let on_start = matches!(self.cfg.start, Boundary::Pressure(_)) && nodes[0] == st[0];
                let on_end = matches!(self.cfg.end, Boundary::Pressure(_)) && nodes[n - 1] == st[n];
                if on_start || on_end {
                    let i = if on_start { 0 } else { n - 1 };
                    return Err(LubricationError::BadGeometry {
                        field: "nodes (not on a path end with a pressure boundary)",
                        index: i,
                        value: nodes[i],
                    });
                }
                for i in 0..n {
                    let m = w[i].max(0.0);
                    self.w_cell[i] = m;
                    self.volume[i] = self.len[i] * m;
                }
                // the opening at each station: linear between the two nodes around it
                self.w_st[0] = self.w_cell[0];
                self.w_st[n] = self.w_cell[n - 1];
                for j in 1..n {
                    let (xa, xb) = (nodes[j - 1], nodes[j]);
                    let (a, b) = (self.w_cell[j - 1], self.w_cell[j]);
                    self.w_st[j] = if xb > xa {
                        a + (b - a) * (st[j] - xa) / (xb - xa)
                    } else {
                        0.5 * (a + b)
                    };
                }
                for i in 0..n {
                    let m = self.w_cell[i];
                    half_lo[i] = inverse_cube_integral(nodes[i] - st[i], self.w_st[i], m);
                    half_hi[i] = inverse_cube_integral(st[i + 1] - nodes[i], m, self.w_st[i + 1]);
                }
            }
        }
        let t = |r: f64| if r.is_finite() { 1.0 / (mu12 * r) } else { 0.0 };
        self.trans[0] = t(half_lo[0]);
        self.trans[n] = t(half_hi[n - 1]);
        for f in 1..n {
            self.trans[f] = t(half_hi[f - 1] + half_lo[f]);
        }
        // compliance → ΔV_i = k_lo Δp_{i−1} + k_di Δp_i + k_up Δp_{i+1}
        self.k_lo.iter_mut().for_each(|v| *v = 0.0);
        self.k_di.iter_mut().for_each(|v| *v = 0.0);
        self.k_up.iter_mut().for_each(|v| *v = 0.0);
        if let Some(c) = g.compliance {
            let stations = matches!(g.apertures, Apertures::Stations(_));
            check("compliance", c, if stations { n + 1 } else { n })?;
            if let Some((index, &value)) = c.iter().enumerate().find(|(_, v)| **v < 0.0) {
                return Err(LubricationError::NegativeCompliance { index, value });
            }
            if stations {
                // Δw_j = c_j Σ_a λ_{j,a} Δp_a over the cells a adjacent to station j
                for i in 0..n {
                    let h = 0.5 * self.len[i];
                    // station i (left of cell i): adjacent cells i−1, i
                    if i > 0 {
                        let tot = self.len[i - 1] + self.len[i];
                        self.k_lo[i] += h * c[i] * self.len[i - 1] / tot;
                        self.k_di[i] += h * c[i] * self.len[i] / tot;
                    } else {
                        self.k_di[i] += h * c[i];
                    }
                    // station i+1: adjacent cells i, i+1
                    if i + 1 < n {
                        let tot = self.len[i] + self.len[i + 1];
                        self.k_di[i] += h * c[i + 1] * self.len[i] / tot;
                        self.k_up[i] += h * c[i + 1] * self.len[i + 1] / tot;
                    } else {
                        self.k_di[i] += h * c[i + 1];
                    }
                }
            } else {
                for i in 0..n {
                    self.k_di[i] = self.len[i] * c[i];
                }
            }
        }
        Ok(())
    }

    /// Index of the nearest non-dry cell to `i`, searching toward the well first.
    fn receiver(&self, i: usize) -> Option<usize> {
        let n = self.cells();
        let toward_lower = match self.cfg.well {
            Well::Station(k) | Well::Cell(k) => i >= k,
            _ => true,
        };
        let lower = (0..i).rev().find(|&j| self.state[j] != CellState::Dry);
        let upper = (i + 1..n).find(|&j| self.state[j] != CellState::Dry);
        if toward_lower {
            lower.or(upper)
        } else {
            upper.or(lower)
        }
    }

    /// Advances the fluid by `dt` (s) with total well rate `total_rate` (m²/s, both wings) and
    /// the solid's apertures at the end of the step; solves the pressures implicitly.
    pub fn step(
        &mut self,
        dt: f64,
        total_rate: f64,
        geometry: &Geometry<'_>,
    ) -> Result<StepReport, LubricationError> {
        positive("dt", dt)?;
        non_negative("total_rate", total_rate)?;
        if self.cfg.well == Well::None && total_rate > 0.0 {
            return Err(LubricationError::Negative {
                field: "total_rate (no well: must be 0)",
                value: -total_rate,
            });
        }
        self.load_geometry(geometry)?;
        let n = self.cells();
        self.add_jump_stabilisation(dt, geometry.compliance.is_some());
        let f = self.cfg.fluid;
        let cf = f.compressibility();
        let pref = f.reference_pressure();
        let (p_dry, lag, tip_only) = match self.cfg.front {
            FrontModel::ZeroLag => (pref, None, false),
            FrontModel::Lag {
                cavitation_pressure,
            } => (cavitation_pressure, Some(cavitation_pressure), false),
            FrontModel::TipLag {
                cavitation_pressure,
            } => (pref, Some(cavitation_pressure), true),
        };
        // sources
        let mut src = vec![0.0; n];
        match self.cfg.well {
            Well::SymmetryPlane => src[0] = 0.5 * total_rate,
            Well::Station(k) => {
                src[k - 1] = 0.5 * total_rate;
                src[k] = 0.5 * total_rate;
            }
            Well::Cell(k) => src[k] = total_rate,
            Well::None => {}
        }
        // states: closing cells hand their fluid to the nearest open cell
        if let Some(i) = (0..n).find(|&i| src[i] > 0.0 && self.volume[i] <= 0.0) {
            return Err(LubricationError::ClosedWell { cell: i });
        }
        let old_state = self.state.clone();
        for i in 0..n {
            self.state[i] = if self.volume[i] > 0.0 {
                match (old_state[i], lag) {
                    (CellState::Dry, Some(_)) if tip_only => CellState::Wet,
                    (CellState::Dry, Some(_)) => CellState::Lag,
                    (CellState::Lag, None) => CellState::Wet,
                    (CellState::Dry, None) => CellState::Wet,
                    (s, _) => s,
                }
            } else {
                CellState::Dry
            };
            if self.state[i] == CellState::Dry {
                self.pressure[i] = p_dry;
            } else if old_state[i] == CellState::Dry {
                // a newly opened cell starts from the fluid pressure around it
                self.pressure[i] = p_dry;
            }
        }
        for i in 0..n {
            if self.state[i] == CellState::Dry && self.mass[i] != 0.0 {
                let m = std::mem::take(&mut self.mass[i]);
                match self.receiver(i) {
                    Some(j) => self.mass[j] += m,
                    None => self.trapped += m,
                }
            }
        }
        if tip_only {
            // a lag cell left behind by a tip that moved on is part of the zero-lag fluid again
            for i in 0..n {
                if self.state[i] == CellState::Lag && !self.is_tip_cell(i) {
                    self.state[i] = CellState::Wet;
                }
            }
        }
        // newly opened wet cells without fluid: start at the neighbour's pressure (initial guess
        // only — the solve sets it).
        let p_old = self.pressure.clone();
        let max_iter = 4 * n + 8;
        let mut iterations = 0;
        loop {
            iterations += 1;
            self.solve(dt, &src, &p_old, p_dry, lag)?;
            // new fluid from the flux side (exactly conservative)
            self.flux_update(dt, &src);
            let Some(pc) = lag else { break };
            let mut changed = false;
            for i in 0..n {
                match self.state[i] {
                    CellState::Wet
                        if self.pressure[i] < pc && (!tip_only || self.is_tip_cell(i)) =>
                    {
                        self.state[i] = CellState::Lag;
                        changed = true;
                    }
                    CellState::Lag => {
                        let cap = (self.volume[i] + self.dv(i, &p_old)) * f.relative_density(pc);
                        if self.new_mass[i] > cap {
                            self.state[i] = CellState::Wet;
                            changed = true;
                        }
                    }
                    _ => {}
                }
            }
            if !changed {
                break;
            }
            if iterations >= max_iter {
                return Err(LubricationError::ActiveSetNotConverged { iterations });
            }
        }
        for i in 0..n {
            if self.state[i] == CellState::Wet && f.relative_density(self.pressure[i]) <= 0.0 {
                return Err(LubricationError::Decompressed {
                    cell: i,
                    pressure: self.pressure[i],
                });
            }
        }
        // commit
        std::mem::swap(&mut self.mass, &mut self.new_mass);
        for i in 0..n {
            // the cell volume the fluid now fills: the apertures after the compliance response
            if self.state[i] != CellState::Dry {
                self.volume[i] += self.dv(i, &p_old);
            }
        }
        let inflow = match self.cfg.start {
            Boundary::Pressure(p) => self.trans[0] * (p - self.pressure[0]),
            Boundary::Closed => 0.0,
        } + match self.cfg.end {
            Boundary::Pressure(p) => self.trans[n] * (p - self.pressure[n - 1]),
            Boundary::Closed => 0.0,
        };
        self.boundary_inflow += dt * inflow;
        self.injected += dt * src.iter().sum::<f64>();
        self.time += dt;
        let _ = cf;
        Ok(StepReport {
            wet_cells: self.state.iter().filter(|s| **s == CellState::Wet).count(),
            lag_cells: self.state.iter().filter(|s| **s == CellState::Lag).count(),
            iterations,
        })
    }

    /// Adds the pressure-jump conductance α_f = β/(4Δt)·½(K_{f−1} + K_f) to the interior faces
    /// between two open cells (see [`LubricationConfig::pressure_stabilisation`]).
    fn add_jump_stabilisation(&mut self, dt: f64, has_compliance: bool) {
        self.stab.iter_mut().for_each(|a| *a = 0.0);
        let beta = self.cfg.pressure_stabilisation;
        if beta <= 0.0 || !has_compliance {
            return;
        }
        let n = self.cells();
        let k = |i: usize| self.k_lo[i] + self.k_di[i] + self.k_up[i];
        let hyper = self.cfg.stabilisation_kind == StabilisationKind::FourthDifference;
        for fc in 1..n {
            if self.volume[fc - 1] > 0.0 && self.volume[fc] > 0.0 {
                let alpha = beta / (4.0 * dt) * 0.5 * (k(fc - 1) + k(fc));
                if hyper {
                    // half: it sees the checkerboard twice as strongly as the jump flux
                    self.stab[fc] = 0.5 * alpha;
                } else {
                    self.trans[fc] += alpha;
                }
            }
        }
    }

    /// The fourth-difference stabilisation flux at face f as weights on the jumps J_g of the
    /// faces g = f−1, f, f+1 (see [`StabilisationKind::FourthDifference`]).
    fn stab_weights(&self, f: usize) -> [f64; 3] {
        let n = self.cells();
        let a = self.stab[f];
        if a == 0.0 {
            return [0.0; 3];
        }
        let lo = f >= 2 && self.stab[f - 1] > 0.0;
        let hi = f + 1 < n && self.stab[f + 1] > 0.0;
        match (lo, hi) {
            (true, true) => [-0.5 * a, a, -0.5 * a],
            (true, false) => [-a, a, 0.0],
            (false, true) => [0.0, a, -a],
            (false, false) => [0.0, a, 0.0],
        }
    }

    /// The fourth-difference stabilisation flux at face f for pressures `p` (m²/s, positive
    /// toward increasing cell index).
    fn stab_flux(&self, f: usize, p: &[f64]) -> f64 {
        let w = self.stab_weights(f);
        let mut q = 0.0;
        for (d, wd) in w.iter().enumerate() {
            if *wd != 0.0 {
                let g = f + d - 1;
                q += wd * (p[g - 1] - p[g]);
            }
        }
        q
    }

    /// Compliance volume change of cell i for the current pressures relative to `p_old`.
    fn dv(&self, i: usize, p_old: &[f64]) -> f64 {
        let n = self.cells();
        let mut v = self.k_di[i] * (self.pressure[i] - p_old[i]);
        if i > 0 {
            v += self.k_lo[i] * (self.pressure[i - 1] - p_old[i - 1]);
        }
        if i + 1 < n {
            v += self.k_up[i] * (self.pressure[i + 1] - p_old[i + 1]);
        }
        v
    }

    /// new_mass = mass + dt (source + net inflow) with the current pressures.
    fn flux_update(&mut self, dt: f64, src: &[f64]) {
        let n = self.cells();
        for i in 0..n {
            self.new_mass[i] = if self.state[i] == CellState::Dry {
                0.0
            } else {
                self.mass[i] + dt * src[i]
            };
        }
        let hyper = self.stab.iter().any(|a| *a != 0.0);
        for fc in 1..n {
            let mut q = self.trans[fc] * (self.pressure[fc - 1] - self.pressure[fc]);
            if hyper {
                q += self.stab_flux(fc, &self.pressure);
            }
            self.new_mass[fc - 1] -= dt * q;
            self.new_mass[fc] += dt * q;
        }
        if let Boundary::Pressure(p) = self.cfg.start {
            self.new_mass[0] += dt * self.trans[0] * (p - self.pressure[0]);
        }
        if let Boundary::Pressure(p) = self.cfg.end {
            self.new_mass[n - 1] += dt * self.trans[n] * (p - self.pressure[n - 1]);
        }
    }

    /// Assembles and solves the tridiagonal system for the pressure increments x = p − p_old.
    fn solve(
        &mut self,
        dt: f64,
        src: &[f64],
        p_old: &[f64],
        p_dry: f64,
        lag: Option<f64>,
    ) -> Result<(), LubricationError> {
        let n = self.cells();
        let f = self.cfg.fluid;
        let cf = f.compressibility();
        for i in 0..n {
            let (a, b, c, r) = match self.state[i] {
                CellState::Dry => (0.0, 1.0, 0.0, p_dry - p_old[i]),
                CellState::Lag => (0.0, 1.0, 0.0, lag.unwrap_or(p_dry) - p_old[i]),
                CellState::Wet => {
                    let g = f.relative_density(p_old[i]);
                    let tl = if i > 0 { self.trans[i] } else { 0.0 };
                    let tu = if i + 1 < n { self.trans[i + 1] } else { 0.0 };
                    let mut diag = g * self.k_di[i] + self.volume[i] * cf + dt * (tl + tu);
                    let mut rhs = dt * src[i] + self.mass[i] - self.volume[i] * g;
                    if i > 0 {
                        rhs += dt * tl * (p_old[i - 1] - p_old[i]);
                    }
                    if i + 1 < n {
                        rhs += dt * tu * (p_old[i + 1] - p_old[i]);
                    }
                    if i == 0
                        && let Boundary::Pressure(p) = self.cfg.start
                    {
                        diag += dt * self.trans[0];
                        rhs += dt * self.trans[0] * (p - p_old[0]);
                    }
                    if i + 1 == n
                        && let Boundary::Pressure(p) = self.cfg.end
                    {
                        diag += dt * self.trans[n];
                        rhs += dt * self.trans[n] * (p - p_old[n - 1]);
                    }
                    (
                        g * self.k_lo[i] - dt * tl,
                        diag,
                        g * self.k_up[i] - dt * tu,
                        rhs,
                    )
                }
            };
            self.a[i] = a;
            self.b[i] = b;
            self.c[i] = c;
            self.r[i] = r;
        }
        if self.stab.iter().any(|a| *a != 0.0) {
            self.solve_banded(dt, p_old);
        } else {
            thomas(&self.a, &mut self.b, &self.c, &mut self.r, &mut self.x);
        }
        for i in 0..n {
            let p = p_old[i] + self.x[i];
            if !p.is_finite() {
                return Err(LubricationError::NonFinite { cell: i });
            }
            self.pressure[i] = p;
        }
        Ok(())
    }
}

impl LubricationSolver {
    /// Adds the fourth-difference fluxes to the tridiagonal rows of the wet cells and solves
    /// the pentadiagonal system for x (banded Gaussian elimination with partial pivoting).
    fn solve_banded(&mut self, dt: f64, p_old: &[f64]) {
        let n = self.cells();
        // band[i][j − i + 2] = A[i][j], j ∈ [i − 2, i + 4]
        for i in 0..n {
            let row = &mut self.band[i];
            *row = [0.0; 7];
            row[1] = self.a[i];
            row[2] = self.b[i];
            row[3] = self.c[i];
        }
        for f in 1..n {
            let w = self.stab_weights(f);
            if w == [0.0; 3] {
                continue;
            }
            // q_f = Σ_d w_d (p_{g−1} − p_g), g = f + d − 1: coefficients on cells f−2 ..= f+1
            let mut coef = [0.0f64; 4];
            for (d, wd) in w.iter().enumerate() {
                if *wd != 0.0 {
                    let g = f + d - 1; // face g between cells g−1 and g
                    coef[g - 1 + 2 - f] += wd;
                    coef[g + 2 - f] -= wd;
                }
            }
            let q_old = self.stab_flux(f, p_old);
            // outflow of cell f−1, inflow of cell f (rows of wet cells only)
            for (cell, sign) in [(f - 1, 1.0), (f, -1.0)] {
                if self.state[cell] != CellState::Wet {
                    continue;
                }
                for (k, ck) in coef.iter().enumerate() {
                    if *ck == 0.0 {
                        continue;
                    }
                    let col = f + k - 2; // k = 0 ↔ cell f − 2
                    self.band[cell][col + 2 - cell] += sign * dt * ck;
                }
                self.r[cell] -= sign * dt * q_old;
            }
        }
        // elimination with partial pivoting among rows k ..= k+2
        for k in 0..n {
            let last = (k + 2).min(n - 1);
            let mut piv = k;
            let mut best = self.band[k][2].abs();
            for i in k + 1..=last {
                let v = self.band[i][k + 2 - i].abs();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            // rows k ..= k+2 hold no columns left of k (eliminated) nor right of k+4, and row i
            // stores column j at j + 2 − i ∈ [0, 6] for those: swap and eliminate over k ..= k+4
            if piv != k {
                for col in k..(k + 5).min(n) {
                    let t = self.band[k][col + 2 - k];
                    self.band[k][col + 2 - k] = self.band[piv][col + 2 - piv];
                    self.band[piv][col + 2 - piv] = t;
                }
                self.r.swap(k, piv);
            }
            let d = self.band[k][2];
            for i in k + 1..=last {
                let m = self.band[i][k + 2 - i] / d;
                if m == 0.0 {
                    continue;
                }
                for col in k..(k + 5).min(n) {
                    self.band[i][col + 2 - i] -= m * self.band[k][col + 2 - k];
                }
                self.r[i] -= m * self.r[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = self.r[k];
            for col in k + 1..(k + 5).min(n) {
                s -= self.band[k][col + 2 - k] * self.x[col];
            }
            self.x[k] = s / self.band[k][2];
        }
    }
}

/// Thomas algorithm for a tridiagonal system a_i x_{i−1} + b_i x_i + c_i x_{i+1} = r_i.
/// `b` and `r` are overwritten. Stable for the diagonally dominant systems assembled here.
pub(crate) fn thomas(a: &[f64], b: &mut [f64], c: &[f64], r: &mut [f64], x: &mut [f64]) {
    let n = b.len();
    for i in 1..n {
        let m = a[i] / b[i - 1];
        b[i] -= m * c[i - 1];
        r[i] -= m * r[i - 1];
    }
    x[n - 1] = r[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = (r[i] - c[i] * x[i + 1]) / b[i];
    }
}
