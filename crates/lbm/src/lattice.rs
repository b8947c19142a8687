//! The lattice: storage, boundary conditions, partially saturated cells and the fused kernel.

pub use crate::closure::{ClosedGap, GAP_TRT_MAGIC, GapClosure};
use crate::d2q9::{E, OPP, P0, W, dir_of, feq};
use crate::error::LbmError;
use crate::geometry::SolidObject;
use crate::units::{LimitReport, Limits, check_limits};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Storage precision of the distributions (computation is always f64).
pub trait Real: Copy + Send + Sync + Default + PartialEq + std::fmt::Debug + 'static {
    /// Widen to f64.
    fn to_f64(self) -> f64;
    /// Round from f64.
    fn from_f64(v: f64) -> Self;
    /// Bytes per stored value.
    const BYTES: usize;
}
impl Real for f64 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    const BYTES: usize = 8;
}
impl Real for f32 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    const BYTES: usize = 4;
}

/// Fluid collision operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Collision {
    /// Single relaxation time τ.
    Bgk,
    /// Two relaxation times: τ⁺ = τ sets the viscosity, τ⁻ from the magic parameter
    /// Λ = (τ⁺ − ½)(τ⁻ − ½) (3/16 puts half-way bounce-back walls exactly mid-link for Poiseuille).
    Trt {
        /// Λ > 0.
        magic: f64,
    },
}

/// Weighting B(ε, τ) of the solid operator in partially saturated cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Weighting {
    /// Noble–Torczynski (seed Eq. 7): B = ε(τ − ½)/((1 − ε) + (τ − ½)). Default.
    NobleTorczynski,
    /// B = ε (simpler, known to narrow apertures by 0.4–0.8 cell; kept to demonstrate it).
    SolidFraction,
}

/// Solid collision operator Ω^s in partially saturated cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolidOperator {
    /// Noble–Torczynski: Ω^s_α = \[p_{−α} − p^eq_{−α}(p, u)\] − \[p_α − p^eq_α(p, v_s)\]. Default.
    NobleTorczynski,
    /// Solid frame: Ω^s_α = \[p_{−α} − p^eq_{−α}(p, v_s)\] − \[p_α − p^eq_α(p, v_s)\].
    SolidFrame,
    /// The seed's Eq. (8) as printed: p_{−α} − p_α + p^eq_{−α}(p, v_s) − p^eq_{−α}(p, u).
    /// Wrong for moving walls (the fluid is dragged at −v_s); kept only to demonstrate the error.
    SeedPrinted,
}

/// Boundary condition of one side of the grid.
#[derive(Debug, Clone, PartialEq)]
pub enum Bc {
    /// Periodic (both sides of the axis must be periodic).
    Periodic,
    /// Half-way bounce-back wall moving tangentially with `velocity` (lattice units).
    Wall {
        /// Wall velocity.
        velocity: [f64; 2],
    },
    /// Zou–He velocity: one velocity for the whole side, or one per cell along it.
    Velocity {
        /// Velocities (length 1 or the side's cell count).
        profile: Vec<[f64; 2]>,
    },
    /// Zou–He pressure: lattice pressure deviation δp = p − p0 (zero tangential velocity).
    Pressure {
        /// δp.
        dp: f64,
    },
}

/// A side of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// x = 0.
    West = 0,
    /// x = nx − 1.
    East = 1,
    /// y = 0.
    South = 2,
    /// y = ny − 1.
    North = 3,
}

/// Lattice configuration (lattice units).
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Cells in x.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Relaxation time τ (> ½).
    pub tau: f64,
    /// Fluid collision.
    pub collision: Collision,
    /// PSM weighting.
    pub weighting: Weighting,
    /// PSM solid operator.
    pub operator: SolidOperator,
    /// Boundary conditions, indexed by [`Side`] (west, east, south, north).
    pub sides: [Bc; 4],
    /// Body force density (Guo forcing), lattice units; weighted by the fluid fraction 1 − ε.
    pub body_force: [f64; 2],
    /// Pressure drop δp_in − δp_out across an x-periodic domain (populations crossing the
    /// periodic x boundary gain/lose w_α Δp). Requires periodic west/east.
    pub pressure_drop_x: f64,
    /// Sub-grid closure for under-resolved gaps ([`GapClosure`]); `None` (default): off.
    pub gap_closure: Option<GapClosure>,
    /// Whether a cell that opens (solid → active) takes its fluid from its active neighbours,
    /// as a closing cell hands its fluid to them, so that a geometry update conserves Σδp
    /// exactly ([`GeometryUpdate::mass_created`] then 0). `false` (default): the new cell is
    /// created at its neighbours' mean δp and that fluid is booked as created.
    pub conserve_opened_mass: bool,
    /// Whether a cell that closes (active → solid) with no active neighbour — a sliver at a
    /// crack tip — hands its fluid to the active cells of the nearest ring of cells around it
    /// that has any, up to [`CLOSED_MASS_REACH`] cells away (booked as lost,
    /// [`GeometryUpdate::mass_lost`], only when none is that near), and
    /// whether a closing cell's vapour ([`Lattice::apply_cavitation_reversible`]) moves with
    /// its fluid to the cells that take it instead of turning into liquid. `false` (default):
    /// such a cell's fluid is booked as lost, and the vapour of every closing cell is dropped.
    pub conserve_closed_mass: bool,
    /// Smallest fluid fraction 1 − Σε of an active cell: a cell whose fluid fraction is below
    /// it is fully solid (inactive; its neighbours bounce back from it), in [0, ½).
    /// [`DEFAULT_MIN_FLUID_FRACTION`] (default) only rounds off; a few per cent keep the
    /// unresolved slivers out of the fluid — e.g. the cohesive zone ahead of a crack tip,
    /// where the faces lie within 0.01 cells and rattle: there the bounce-back links carry
    /// the faces' velocity into and out of cells that hold almost no fluid, several times
    /// the gap's change of area (hydrofrac docs/validation/lattice.md §6, session 10).
    pub min_fluid_fraction: f64,
}

/// Default [`Config::min_fluid_fraction`]: 1e-9 (a cell is solid only when its solid
/// fractions sum to 1 up to rounding).
pub const DEFAULT_MIN_FLUID_FRACTION: f64 = 1e-9;

impl Config {
    /// Fully periodic grid with BGK, NT weighting and NT operator.
    pub fn new(nx: usize, ny: usize, tau: f64) -> Self {
        Config {
            nx,
            ny,
            tau,
            collision: Collision::Bgk,
            weighting: Weighting::NobleTorczynski,
            operator: SolidOperator::NobleTorczynski,
            sides: [Bc::Periodic, Bc::Periodic, Bc::Periodic, Bc::Periodic],
            body_force: [0.0, 0.0],
            pressure_drop_x: 0.0,
            gap_closure: None,
            conserve_opened_mass: false,
            conserve_closed_mass: false,
            min_fluid_fraction: DEFAULT_MIN_FLUID_FRACTION,
        }
    }
    /// Sets one side's boundary condition.
    pub fn with_side(mut self, side: Side, bc: Bc) -> Self {
        self.sides[side as usize] = bc;
        self
    }
}

/// How far (cells, Chebyshev distance) a closing sliver cell looks for active cells to take
/// its fluid ([`Config::conserve_closed_mass`]); beyond, its fluid is booked as lost.
pub const CLOSED_MASS_REACH: i64 = 8;

/// Cell classes.
pub mod kind {
    /// No solid.
    pub const FLUID: u8 = 0;
    /// 0 < Σε < 1: partially saturated.
    pub const PARTIAL: u8 = 1;
    /// Σε = 1: inactive, holds no fluid; neighbours bounce back from it with the solid's velocity.
    pub const SOLID: u8 = 2;
}

/// One solid object's share of a partially saturated cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidShare {
    /// Object index.
    pub object: u32,
    /// Solid fraction ε_s of the cell covered by this object.
    pub eps: f64,
    /// Weight B_s.
    pub b: f64,
    /// Solid velocity at the cell (nearest boundary point).
    pub v: [f64; 2],
    /// Edge of the object nearest to the cell centre (force attribution).
    pub edge: u32,
    /// Parameter along `edge` (0 at its first vertex, 1 at its second) of the nearest boundary
    /// point, where `v` is taken ([`Lattice::update_object_velocities`] re-evaluates it there).
    pub t: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Link {
    dir: u8,
    v: [f64; 2],
    target: u32,
    edge: u32,
    /// Edge and parameter of the target object where `v` is taken (the link's crossing point,
    /// else where its line meets the boundary, else the nearest point); unused for side walls.
    at: (u32, f64),
}

const SIDE_TARGET: u32 = 0x8000_0000;
const NO_TARGET: u32 = u32::MAX;
const BOUNCE: usize = usize::MAX;
const UNKNOWN: usize = usize::MAX - 1;

/// How far beyond its mid-point (in link lengths) the line of a bounce-back link is followed
/// to the boundary when the link itself does not cross it ([`near_link_mid`]).
const LINE_REACH: f64 = 2.5;

/// Rank of a crossing at s along a link f → p (s ∈ [0, 1]: on the link), nearest to f first.
fn on_link(s: f64) -> Option<f64> {
    (0.0..=1.0).contains(&s).then_some(s)
}

/// Rank of a crossing at s on the line of a link f → p, within [`LINE_REACH`] link lengths of
/// its mid-point, nearest to the mid-point first.
fn near_link_mid(s: f64) -> Option<f64> {
    let d = (s - 0.5).abs();
    (d <= LINE_REACH).then_some(d)
}
pub(crate) const NONE: u32 = u32::MAX;

/// Columns on either side of a recomputed cell over which an incremental geometry update
/// rebuilds the row plans: one for the neighbours' kinds, two more of margin (the plan of a
/// cell reads the edges within three columns of it, and every moved edge has its cells within
/// two recomputed).
const PLAN_REACH: usize = 3;

/// The rows whose plans an update of the sorted, unique `cells` touches (those within one row
/// of a recomputed cell, rows wrapping with periodic y, and the rows `extra`), ascending, each
/// with the recomputed cells of its source rows (up to three ascending runs of `cells`).
fn plan_rows_to_rebuild<'a>(
    cells: &'a [u32],
    extra: &[usize],
    nx: usize,
    ny: usize,
    per_y: bool,
) -> Vec<(usize, Vec<&'a [u32]>)> {
    // runs of `cells` by row: (row, run)
    let mut runs: Vec<(usize, &[u32])> = Vec::new();
    let mut i = 0;
    while i < cells.len() {
        let y = cells[i] as usize / nx;
        let j = i + cells[i..].partition_point(|&c| c as usize / nx == y);
        runs.push((y, &cells[i..j]));
        i = j;
    }
    // row y + d, wrapped with periodic y, if on the grid
    let wrap = |y: usize, d: i64| -> Option<usize> {
        let yy = y as i64 + d;
        let yy = if per_y { yy.rem_euclid(ny as i64) } else { yy };
        (yy >= 0 && (yy as usize) < ny).then_some(yy as usize)
    };
    let mut rows: Vec<usize> = Vec::with_capacity(3 * runs.len() + extra.len());
    rows.extend(extra.iter().filter(|&&y| y < ny));
    for &(y, _) in &runs {
        rows.extend([-1, 0, 1].into_iter().filter_map(|d| wrap(y, d)));
    }
    rows.sort_unstable();
    rows.dedup();
    rows.into_iter()
        .map(|yy| {
            let mut src: Vec<&[u32]> = Vec::with_capacity(3);
            for &(y, run) in &runs {
                // a source row once, however many of its neighbours wrap onto `yy`
                if [-1, 0, 1].iter().any(|&d| wrap(y, d) == Some(yy)) {
                    src.push(run);
                }
            }
            (yy, src)
        })
        .collect()
}

/// The union of the column ranges [x − PLAN_REACH, x + PLAN_REACH] (clipped to the row) of
/// the cells of the ascending runs `sources`, as sorted, disjoint ranges `x0..x1` into `out`
/// (ranges that overlap or touch are one).
fn merge_column_spans(sources: &[&[u32]], nx: usize, out: &mut Vec<(usize, usize)>) {
    let mut heads = vec![0usize; sources.len()];
    loop {
        // the smallest next column among the runs
        let mut best: Option<(usize, usize)> = None;
        for (k, run) in sources.iter().enumerate() {
            if let Some(&c) = run.get(heads[k]) {
                let x = c as usize % nx;
                if best.is_none_or(|(bx, _)| x < bx) {
                    best = Some((x, k));
                }
            }
        }
        let Some((x, k)) = best else {
            break;
        };
        heads[k] += 1;
        let (a, b) = (x.saturating_sub(PLAN_REACH), (x + PLAN_REACH + 1).min(nx));
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
}

/// Fewest listed cells one parallel task of a geometry update's area pass takes.
const AREA_CELLS_PER_TASK: usize = 64;

/// Most rows one parallel task of a plan rebuild takes (a row's rebuild costs ≈ 1–10 µs).
const PLAN_ROWS_PER_TASK: usize = 4;

/// Default of [`Lattice::set_min_cells_per_task`].
pub const DEFAULT_MIN_CELLS_PER_TASK: usize = 16_384;

#[derive(Debug, Clone, PartialEq)]
struct GenCell {
    x: u32,
    src: [usize; 9],
    jump: [i8; 9],
    psm: (u32, u32),
    links: (u32, u32),
    zh: u8,
    eps: f64,
    source: f64,
    drag: u32,
}

/// Sub-grid drag of one cell of a closed gap ([`GapClosure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DragCell {
    /// Drag coefficient k (lattice units, force per unit relative velocity).
    pub(crate) k: f64,
    /// Mean velocity of the gap's two walls, v̄.
    pub(crate) v: [f64; 2],
    /// (object, edge) of the lower and upper wall; object NONE where unknown.
    pub(crate) walls: [(u32, u32); 2],
    /// Odd-moment relaxation rate ω⁻ of the cell's collision (the gap collision).
    pub(crate) omega_m: f64,
    /// Whether the cell collides with TRT (else BGK at ω = 1/τ).
    pub(crate) trt: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
struct RowPlan {
    runs: Vec<(u32, u32)>,
    cells: Vec<GenCell>,
    psm: Vec<SolidShare>,
    links: Vec<Link>,
    drags: Vec<DragCell>,
    forces: Vec<[f64; 2]>,
    bad: bool,
}

impl RowPlan {
    /// Empties the plan, keeping its buffers.
    fn clear(&mut self) {
        self.runs.clear();
        self.cells.clear();
        self.psm.clear();
        self.links.clear();
        self.drags.clear();
        self.forces.clear();
        self.bad = false;
    }
}

/// Momentum-exchange force on one object (lattice units, per unit depth), split by origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectForce {
    /// From the PSM operator: −(1/c_s²) Σ B_s Σ_α Ω^s_α e_α over partially saturated cells.
    pub psm: [f64; 2],
    /// From bounce-back links into the object's fully solid cells.
    pub link: [f64; 2],
    /// Reaction of the sub-grid gap drag ([`GapClosure`]): the wall shear the under-resolved
    /// gap cells do not carry, half to each of the gap's two walls. Zero without the closure.
    pub drag: [f64; 2],
}
impl ObjectForce {
    /// psm + link + drag.
    pub fn total(&self) -> [f64; 2] {
        [
            self.psm[0] + self.link[0] + self.drag[0],
            self.psm[1] + self.link[1] + self.drag[1],
        ]
    }
}

/// Macroscopic fields (lattice units), row-major (index y·nx + x).
#[derive(Debug, Clone, PartialEq)]
pub struct Fields {
    /// Grid width.
    pub nx: usize,
    /// Grid height.
    pub ny: usize,
    /// Pressure deviation δp (0 in solid cells).
    pub dp: Vec<f64>,
    /// Velocity x; in partial cells the mixed (1 − ΣB)u + ΣB v_s.
    pub ux: Vec<f64>,
    /// Velocity y.
    pub uy: Vec<f64>,
    /// Cell class ([`kind`]).
    pub kind: Vec<u8>,
}

/// Pre-collision state of one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellState {
    /// δp.
    pub dp: f64,
    /// Fluid velocity u (p0 u = Σ e_α p_α + c_s² F/2).
    pub u: [f64; 2],
    /// Deviatoric viscous stress \[σxx, σxy, σyy\] = −(1 − 1/(2τ)) Σ e e f^neq.
    pub stress: [f64; 3],
}

/// What an incremental geometry update did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GeometryUpdate {
    /// Cells whose solid fraction was recomputed.
    pub cells_recomputed: usize,
    /// Cells that became fully solid (their fluid was handed to active neighbours).
    pub cells_closed: usize,
    /// Cells that became active (initialised at neighbour pressure and solid velocity).
    pub cells_opened: usize,
    /// Fluid mass (Σ δp) created by opened cells.
    pub mass_created: f64,
    /// Fluid mass of closed cells that found no active neighbour (lost).
    pub mass_lost: f64,
}

/// What one [`Lattice::correct_wall_volume`] did (Σ δp units, like [`Lattice::total_mass`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallVolumeCorrection {
    /// Net mass added: −p0 × (the cells' change of fluid fraction) − (what their bounce-back
    /// links added), summed over the lattice.
    pub net: f64,
    /// Σ |correction| over the cells.
    pub gross: f64,
    /// The largest |correction| of one cell (a lump here is a local pressure pulse of
    /// 3 × it, relative to p0 = 1/3).
    pub max: f64,
    /// Corrections of solid cells (fully solid, or below [`Config::min_fluid_fraction`]) with
    /// no active neighbour: not applied (no fluid to take them; −p0 × the change of crack
    /// area that holds no fluid).
    pub lost: f64,
}

/// The links' mass and the fluid fractions of [`Lattice::track_wall_volume`].
#[derive(Debug, Clone, Default)]
struct WallVolume {
    /// per cell, the fluid fraction at the last correction
    phi: Vec<f64>,
    /// per cell, its geometric fluid fraction now: 1 − Σε of the objects' areas in it,
    /// whatever its kind (a cell below [`Config::min_fluid_fraction`] is solid but keeps its
    /// fraction here), kept up to date by every recompute of its solid fraction
    geo: Vec<f64>,
    /// per cell, the mass its bounce-back links added since the last correction
    link: Vec<f64>,
    /// per cell with links, the mass they add per step (the links now in the plan)
    rate: Vec<(u32, f64)>,
    /// the step up to which `link` is counted
    step: u64,
}

/// What [`Lattice::copy_cells_from`] carried over (cell counts; fluid in Σ δp units, like
/// [`Lattice::total_mass`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CellCopy {
    /// Cells active in both lattices: populations and vapour copied.
    pub copied: usize,
    /// Cells active in the source but fully solid here: their fluid is not carried.
    pub dropped: usize,
    /// Fluid of the dropped cells (Σ δp).
    pub mass_dropped: f64,
    /// Cells active here but fully solid in the source: left as they were.
    pub unfilled: usize,
}

/// Diagnostics of the current state.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Steps done.
    pub step: u64,
    /// Active (fluid + partial) cells.
    pub active_cells: usize,
    /// Partially saturated cells.
    pub partial_cells: usize,
    /// Mach and δp/p0 check with warnings.
    pub limits: LimitReport,
}

/// The D2Q9 He–Luo lattice with partially saturated cells. `T` is the storage precision.
#[derive(Debug, Clone)]
pub struct Lattice<T: Real = f64> {
    cfg: Config,
    omega: f64,
    omega_m: f64,
    f: Vec<T>,
    g: Vec<T>,
    kind: Vec<u8>,
    owner: Vec<u32>,
    shares: BTreeMap<u32, Vec<SolidShare>>,
    objects: Vec<SolidObject>,
    col_edges: Vec<Vec<Vec<u32>>>,
    sources: BTreeMap<u32, f64>,
    plan: Vec<RowPlan>,
    /// the buffers of row plans replaced by rebuilds (`rebuild_plans`), lent to the next
    spare_rows: Vec<RowPlan>,
    gen_index: Vec<u32>,
    mark: Vec<bool>,
    /// fewest cells (whole rows) one parallel task of `step` takes
    min_cells_per_task: usize,
    step: u64,
    obj_forces: Vec<ObjectForce>,
    edge_forces: Vec<Vec<[f64; 2]>>,
    side_forces: [[f64; 2]; 4],
    drag_cells: BTreeMap<u32, DragCell>,
    gaps: Vec<ClosedGap>,
    /// per cell, the vapour (cavitation fill not yet condensed, Σδp units) of
    /// [`Lattice::apply_cavitation_reversible`]; empty until first used
    vapour: Vec<f64>,
    /// [`Lattice::track_wall_volume`]'s books; `None` until asked for
    wall: Option<Box<WallVolume>>,
    /// per-call cell-state cache of [`Lattice::face_forces`]
    face_cache: FaceCache,
}

/// The cell states [`Lattice::face_forces`] has computed in one call: `slot[c]` indexes
/// `states` (or is `u32::MAX`), reset after each call, so a call costs no allocation or clearing
/// of a grid-sized array once the lattice has been sampled. Behind a mutex so that
/// `face_forces` takes `&self` (and the lattice stays `Sync`); a clone starts empty. Two of
/// them, object k taking cache k mod 2, so that [`Lattice::face_forces_each`] evaluates the two
/// faces of a crack at once.
#[derive(Debug, Default)]
struct FaceCache([std::sync::Mutex<FaceCacheData>; 2]);

#[derive(Debug, Default)]
struct FaceCacheData {
    slot: Vec<u32>,
    states: Vec<(u32, Option<CellState>)>,
}

impl Clone for FaceCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// The cell at offset (dx, dy) from cell c of an nx × ny grid, if on the grid (sides periodic
/// in x, y wrap).
fn grid_offset(
    [nx, ny]: [usize; 2],
    [per_x, per_y]: [bool; 2],
    c: usize,
    dx: i64,
    dy: i64,
) -> Option<usize> {
    let (mut sx, mut sy) = ((c % nx) as i64 + dx, (c / nx) as i64 + dy);
    if per_x {
        sx = sx.rem_euclid(nx as i64);
    }
    if per_y {
        sy = sy.rem_euclid(ny as i64);
    }
    (sx >= 0 && sy >= 0 && sx < nx as i64 && sy < ny as i64)
        .then_some((sy * nx as i64 + sx) as usize)
}

/// Area of `obj` (bounding box `bb`, column edge list `edges` of column x) inside cell (x, y),
/// if any (areas ≤ 1e-12 count as none): the solid fraction one object gives a cell.
fn object_area_in_cell(
    obj: &SolidObject,
    bb: [f64; 4],
    edges: &[u32],
    x: usize,
    y: usize,
) -> Option<f64> {
    let (cx, cy) = (x as f64, y as f64);
    if cx + 1.0 < bb[0] || cx > bb[2] || cy + 1.0 < bb[1] || cy > bb[3] {
        return None;
    }
    let e = obj.cell_area_with(edges, cx, cy);
    (e > 1e-12).then_some(e)
}

/// The mass a bounce-back link adds to its fluid cell per step, 2 w_α c_α·v (moving wall).
#[inline(always)]
fn link_mass(l: &Link) -> f64 {
    let a = l.dir as usize;
    2.0 * W[a] * (E[a][0] as f64 * l.v[0] + E[a][1] as f64 * l.v[1])
}

fn normal(side: usize) -> [i32; 2] {
    [[1, 0], [-1, 0], [0, 1], [0, -1]][side]
}

/// B(ε, τ) for a weighting.
pub fn weight(w: Weighting, eps: f64, tau: f64) -> f64 {
    match w {
        Weighting::NobleTorczynski => eps * (tau - 0.5) / ((1.0 - eps) + (tau - 0.5)),
        Weighting::SolidFraction => eps,
    }
}

impl<T: Real> Lattice<T> {
    /// Builds an empty (all-fluid, at rest, δp = 0) lattice.
    ///
    /// Errors: τ ≤ ½, non-positive sizes, TRT magic ≤ 0, inconsistent periodic sides,
    /// wrong velocity-profile length, non-finite force, pressure drop without periodic x.
    pub fn new(cfg: Config) -> Result<Self, LbmError> {
        if !(cfg.tau.is_finite() && cfg.tau > 0.5) {
            return Err(LbmError::Tau { value: cfg.tau });
        }
        if cfg.nx == 0 || cfg.ny == 0 {
            return Err(LbmError::InvalidParameter {
                name: "nx, ny",
                value: cfg.nx.min(cfg.ny) as f64,
                reason: "grid dimensions must be >= 1",
            });
        }
        if cfg
            .nx
            .checked_mul(cfg.ny)
            .and_then(|n| n.checked_mul(9))
            .is_none_or(|n| n >= u32::MAX as usize)
        {
            return Err(LbmError::InvalidParameter {
                name: "nx * ny",
                value: (cfg.nx as f64) * (cfg.ny as f64),
                reason: "grid too large (9 nx ny must be < 2^32)",
            });
        }
        let omega_m = match cfg.collision {
            Collision::Bgk => 1.0 / cfg.tau,
            Collision::Trt { magic } => {
                if !(magic.is_finite() && magic > 0.0) {
                    return Err(LbmError::InvalidParameter {
                        name: "magic",
                        value: magic,
                        reason: "TRT magic parameter must be finite and > 0",
                    });
                }
                1.0 / (0.5 + magic / (cfg.tau - 0.5))
            }
        };
        for (i, v) in cfg
            .body_force
            .iter()
            .chain([cfg.pressure_drop_x].iter())
            .enumerate()
        {
            if !v.is_finite() {
                return Err(LbmError::InvalidParameter {
                    name: if i < 2 {
                        "body_force"
                    } else {
                        "pressure_drop_x"
                    },
                    value: *v,
                    reason: "must be finite",
                });
            }
        }
        if !(cfg.min_fluid_fraction >= 0.0 && cfg.min_fluid_fraction < 0.5) {
            return Err(LbmError::InvalidParameter {
                name: "min_fluid_fraction",
                value: cfg.min_fluid_fraction,
                reason: "must be in [0, 0.5)",
            });
        }
        let per = |s: usize| matches!(cfg.sides[s], Bc::Periodic);
        if per(0) != per(1) || per(2) != per(3) {
            return Err(LbmError::Boundary {
                reason: "periodic sides must come in pairs (west+east, south+north)",
            });
        }
        if cfg.pressure_drop_x != 0.0 && !per(0) {
            return Err(LbmError::Boundary {
                reason: "pressure_drop_x needs periodic west and east sides",
            });
        }
        for s in 0..4 {
            let len = if s < 2 { cfg.ny } else { cfg.nx };
            match &cfg.sides[s] {
                Bc::Velocity { profile } => {
                    if profile.len() != 1 && profile.len() != len {
                        return Err(LbmError::Boundary {
                            reason: "velocity profile length must be 1 or the side's cell count",
                        });
                    }
                    if profile
                        .iter()
                        .any(|v| !(v[0].is_finite() && v[1].is_finite()))
                    {
                        return Err(LbmError::Boundary {
                            reason: "velocity profile must be finite",
                        });
                    }
                }
                Bc::Pressure { dp } if !dp.is_finite() => {
                    return Err(LbmError::Boundary {
                        reason: "pressure must be finite",
                    });
                }
                Bc::Wall { velocity } if !(velocity[0].is_finite() && velocity[1].is_finite()) => {
                    return Err(LbmError::Boundary {
                        reason: "wall velocity must be finite",
                    });
                }
                _ => {}
            }
        }
        if let Some(g) = &cfg.gap_closure {
            g.validate()?;
        }
        let n = cfg.nx * cfg.ny;
        let mut lat = Lattice {
            omega: 1.0 / cfg.tau,
            omega_m,
            f: vec![T::default(); 9 * n],
            g: vec![T::default(); 9 * n],
            kind: vec![kind::FLUID; n],
            owner: vec![NONE; n],
            shares: BTreeMap::new(),
            objects: Vec::new(),
            col_edges: Vec::new(),
            sources: BTreeMap::new(),
            vapour: Vec::new(),
            wall: None,
            face_cache: FaceCache::default(),
            plan: vec![RowPlan::default(); cfg.ny],
            spare_rows: Vec::new(),
            gen_index: vec![NONE; n],
            mark: Vec::new(),
            min_cells_per_task: DEFAULT_MIN_CELLS_PER_TASK,
            step: 0,
            obj_forces: Vec::new(),
            edge_forces: Vec::new(),
            side_forces: [[0.0; 2]; 4],
            drag_cells: BTreeMap::new(),
            gaps: Vec::new(),
            cfg,
        };
        lat.rebuild_plan_rows(0, lat.cfg.ny);
        Ok(lat)
    }

    /// Configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }
    /// Grid width.
    pub fn nx(&self) -> usize {
        self.cfg.nx
    }
    /// Grid height.
    pub fn ny(&self) -> usize {
        self.cfg.ny
    }
    /// Steps done.
    pub fn time_step(&self) -> u64 {
        self.step
    }
    /// Cell class of (x, y) (see [`kind`]).
    pub fn cell_kind(&self, x: usize, y: usize) -> u8 {
        self.kind[y * self.cfg.nx + x]
    }
    /// Per-object solid shares of a partially saturated cell (empty for fluid and solid cells).
    pub fn shares(&self, x: usize, y: usize) -> &[SolidShare] {
        self.shares
            .get(&((y * self.cfg.nx + x) as u32))
            .map(|v| v.as_slice())
            .unwrap_or(&[])
    }
    /// Total solid fraction Σε of a cell (1 for solid cells).
    pub fn solid_fraction(&self, x: usize, y: usize) -> f64 {
        match self.cell_kind(x, y) {
            kind::SOLID => 1.0,
            _ => self.shares(x, y).iter().map(|s| s.eps).sum(),
        }
    }
    /// The solid objects.
    pub fn objects(&self) -> &[SolidObject] {
        &self.objects
    }
    /// Bytes of distribution storage (both grids).
    pub fn storage_bytes(&self) -> usize {
        2 * self.f.len() * T::BYTES
    }
    /// Numbers of (active, partial) cells.
    pub fn cell_counts(&self) -> (usize, usize) {
        let a = self.kind.iter().filter(|&&k| k != kind::SOLID).count();
        let p = self.kind.iter().filter(|&&k| k == kind::PARTIAL).count();
        (a, p)
    }

    #[inline]
    fn idx(&self, x: usize, y: usize, a: usize) -> usize {
        (y * 9 + a) * self.cfg.nx + x
    }

    /// Sets every active cell to equilibrium at (δp, u) = `init(x, y)` (cell-centre coordinates
    /// are (x + ½, y + ½)).
    pub fn set_equilibrium(&mut self, init: impl Fn(usize, usize) -> (f64, [f64; 2])) {
        for y in 0..self.cfg.ny {
            for x in 0..self.cfg.nx {
                if self.kind[y * self.cfg.nx + x] == kind::SOLID {
                    continue;
                }
                let (dp, u) = init(x, y);
                for a in 0..9 {
                    let i = self.idx(x, y, a);
                    self.f[i] = T::from_f64(feq(a, dp, u[0], u[1]));
                }
            }
        }
    }

    /// Adds an injection source: total volume rate `rate` (lattice cells² per step, per unit
    /// depth) spread equally over `cells`. Each step adds p0·rate/|cells| of fluid (Σδp) at rest
    /// in each cell. Sources accumulate.
    pub fn add_source(&mut self, cells: &[(usize, usize)], rate: f64) -> Result<(), LbmError> {
        if !rate.is_finite() {
            return Err(LbmError::InvalidParameter {
                name: "rate",
                value: rate,
                reason: "must be finite",
            });
        }
        if cells.is_empty() {
            return Err(LbmError::InvalidParameter {
                name: "cells",
                value: 0.0,
                reason: "a source needs at least one cell",
            });
        }
        for &(x, y) in cells {
            if x >= self.cfg.nx || y >= self.cfg.ny {
                return Err(LbmError::CellOutOfRange {
                    x,
                    y,
                    nx: self.cfg.nx,
                    ny: self.cfg.ny,
                });
            }
        }
        let share = rate / cells.len() as f64;
        let mut rows = Vec::new();
        for &(x, y) in cells {
            *self
                .sources
                .entry((y * self.cfg.nx + x) as u32)
                .or_insert(0.0) += share;
            rows.push(y);
        }
        for y in rows {
            self.rebuild_plan_rows(y, y + 1);
        }
        Ok(())
    }

    /// Cavitation floor: raises the stored (post-collision) δp = Σ_α p_α of every active cell
    /// that fell below `dp_min` (lattice units, < 0) back to `dp_min` by adding fluid at rest,
    /// p_α += w_α (dp_min − δp) (Σ w_α e_α = 0: the total momentum is unchanged), and returns
    /// the fluid added, Σ Δδp (the volume of the vapour-filled lag in units of p0·cells, like
    /// [`Lattice::total_mass`]). This is the lattice form of a fluid lag at the cavitation
    /// pressure: near a crack tip that opens faster than the viscous fluid can follow, the
    /// pressure may not fall below the vapour pressure, and the cells the fluid cannot reach
    /// fill with vapour instead.
    ///
    /// Errors: `dp_min` not finite.
    pub fn apply_cavitation(&mut self, dp_min: f64) -> Result<f64, LbmError> {
        Ok(self.cavitation_pass(dp_min, false)?.0)
    }

    /// Cavitation with condensation: the floor of [`Lattice::apply_cavitation`] (fluid at rest
    /// added to every active cell below `dp_min`), with what each cell received booked as its
    /// *vapour*; and a cell that holds vapour while its δp stands above `dp_min` (the liquid
    /// has come back) gives it up, p_α −= w_α r with r = min(vapour, δp − dp_min), so that the
    /// vapour of the lag never turns into liquid. Returns (fluid added, fluid removed) of this
    /// call, both ≥ 0 in the units of [`Lattice::total_mass`]; [`Lattice::vapour`] is their
    /// running difference, less the vapour of cells that became fully solid: a closing cell
    /// hands its fluid to its neighbours ([`Lattice::update_objects`]), where its vapour stays
    /// as liquid (so it is not returned as removed).
    ///
    /// Errors: `dp_min` not finite.
    pub fn apply_cavitation_reversible(&mut self, dp_min: f64) -> Result<(f64, f64), LbmError> {
        self.cavitation_pass(dp_min, true)
    }

    /// One pass of the cavitation floor (with condensation and its vapour books when
    /// `condense`): (fluid added, fluid removed).
    fn cavitation_pass(&mut self, dp_min: f64, condense: bool) -> Result<(f64, f64), LbmError> {
        if !dp_min.is_finite() {
            return Err(LbmError::InvalidParameter {
                name: "dp_min",
                value: dp_min,
                reason: "must be finite",
            });
        }
        let nx = self.cfg.nx;
        let n = nx * self.cfg.ny;
        if condense && self.vapour.len() != n {
            self.vapour = vec![0.0; n];
        }
        let (mut added, mut removed) = (0.0, 0.0);
        for y in 0..self.cfg.ny {
            for x in 0..nx {
                let c = y * nx + x;
                if self.kind[c] == kind::SOLID {
                    if condense {
                        // its fluid went to its neighbours when it closed: liquid now
                        self.vapour[c] = 0.0;
                    }
                    continue;
                }
                let dp: f64 = (0..9).map(|a| self.f[self.idx(x, y, a)].to_f64()).sum();
                let d = if dp < dp_min {
                    added += dp_min - dp;
                    dp_min - dp
                } else if condense && self.vapour[c] > 0.0 && dp > dp_min {
                    let r = self.vapour[c].min(dp - dp_min);
                    removed += r;
                    -r
                } else {
                    continue;
                };
                if condense {
                    self.vapour[c] += d;
                }
                self.add_at_rest(x, y, d);
            }
        }
        Ok((added, removed))
    }

    /// The vapour now held ([`Lattice::apply_cavitation_reversible`]; Σδp units, 0 when never
    /// used).
    pub fn vapour(&self) -> f64 {
        self.vapour.iter().sum()
    }

    /// Removes all sources.
    pub fn clear_sources(&mut self) {
        let rows: Vec<usize> = self
            .sources
            .keys()
            .map(|&c| c as usize / self.cfg.nx)
            .collect();
        self.sources.clear();
        for y in rows {
            self.rebuild_plan_rows(y, y + 1);
        }
    }

    // ------------------------------------------------------------------ geometry

    fn build_col_edges(&self, obj: &SolidObject) -> Vec<Vec<u32>> {
        let mut cols = vec![Vec::new(); self.cfg.nx];
        Self::fill_col_edges(self.cfg.nx, obj, &mut cols);
        cols
    }

    /// The edges of `obj` crossing each column, into `cols` (nx lists, cleared first; their
    /// buffers are reused).
    fn fill_col_edges(nx: usize, obj: &SolidObject, cols: &mut [Vec<u32>]) {
        cols.iter_mut().for_each(Vec::clear);
        for k in 0..obj.edge_count() {
            let (a, b) = obj.edge(k);
            let lo = a[0].min(b[0]).floor().max(0.0);
            let hi = a[0].max(b[0]).floor().min(nx as f64 - 1.0);
            if hi < 0.0 || lo > nx as f64 - 1.0 || lo > hi {
                continue;
            }
            for c in (lo as usize)..=(hi as usize) {
                cols[c].push(k as u32);
            }
        }
    }

    fn nearest_edge(&self, o: usize, p: [f64; 2], x: usize, reach: usize) -> (usize, f64) {
        let cols = &self.col_edges[o];
        let lo = x.saturating_sub(reach);
        let hi = (x + reach).min(self.cfg.nx - 1);
        let obj = &self.objects[o];
        // nearest edge among those in the nearby columns, ties to the lowest edge index
        // (the same choice as a search over the sorted, de-duplicated candidates), no allocation
        let mut best: Option<(usize, f64, f64)> = None;
        for c in lo..=hi {
            for &k in &cols[c] {
                let k = k as usize;
                if let Some(r) = obj.nearest_on_edges(p, std::iter::once(k))
                    && best.is_none_or(|b| r.2 < b.2 || (r.2 == b.2 && k < b.0))
                {
                    best = Some(r);
                }
            }
        }
        let r = best
            .filter(|r| r.2 <= reach as f64)
            .or_else(|| obj.nearest_on_edges(p, 0..obj.edge_count()));
        r.map(|(k, t, _)| (k, t)).unwrap_or((0, 0.0))
    }

    /// The crossing f + s·(p − f) with the boundary of object `o` of smallest `rank(s)`
    /// ([`on_link`]: the segment f → p, nearest to `f`; [`near_link_mid`]: its line, nearest to
    /// the mid-point; `None`: not a candidate), ties to the lowest edge index: (edge, parameter
    /// t on the edge); edges searched in columns `c0..=c1`. `None` when no edge qualifies.
    fn link_crossing(
        &self,
        o: usize,
        f: [f64; 2],
        p: [f64; 2],
        c0: usize,
        c1: usize,
        rank: impl Fn(f64) -> Option<f64>,
    ) -> Option<(usize, f64)> {
        let obj = &self.objects[o];
        let cols = &self.col_edges[o];
        let (dx, dy) = (p[0] - f[0], p[1] - f[1]);
        let mut best: Option<(usize, f64, f64)> = None;
        for c in c0..=c1.min(self.cfg.nx - 1) {
            for &k in &cols[c] {
                let k = k as usize;
                let (a, b) = obj.edge(k);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let den = dx * ey - dy * ex;
                if den == 0.0 {
                    continue;
                }
                let (wx, wy) = (a[0] - f[0], a[1] - f[1]);
                // f + s·d = a + t·e
                let s = (wx * ey - wy * ex) / den;
                let t = (wx * dy - wy * dx) / den;
                if !(0.0..=1.0).contains(&t) {
                    continue;
                }
                let Some(r) = rank(s) else {
                    continue;
                };
                if best.is_none_or(|bb| r < bb.2 || (r == bb.2 && k < bb.0)) {
                    best = Some((k, t, r));
                }
            }
        }
        best.map(|(k, t, _)| (k, t))
    }

    /// Replaces all solid objects and recomputes the solid fractions of every cell.
    pub fn set_objects(&mut self, objects: Vec<SolidObject>) -> Result<GeometryUpdate, LbmError> {
        self.wall_flush();
        let r = self.set_objects_inner(objects);
        self.wall_rates();
        r
    }

    fn set_objects_inner(&mut self, objects: Vec<SolidObject>) -> Result<GeometryUpdate, LbmError> {
        self.objects = objects;
        self.col_edges = self
            .objects
            .iter()
            .map(|o| self.build_col_edges(o))
            .collect();
        self.obj_forces = vec![ObjectForce::default(); self.objects.len()];
        self.edge_forces = self
            .objects
            .iter()
            .map(|o| vec![[0.0; 2]; o.edge_count()])
            .collect();
        let n = self.cfg.nx * self.cfg.ny;
        let all: Vec<u32> = (0..n as u32).collect();
        Ok(self.recompute_cells(&all, true))
    }

    /// Copies the fluid state of `other` into this lattice, `other`'s cell (x, y) becoming
    /// cell (x + offset\[0\], y + offset\[1\]) here: the populations and the vapour of every
    /// cell active in both, and the step count. This is how a band of cells grows with a crack
    /// (hydrofrac-coupling's `LatticeConfig::band_margin`): a larger lattice over the same
    /// cells, its objects set first ([`Self::set_objects`], the same polygons shifted by the
    /// offset), then the state copied — bit for bit, so that a cell active in both lattices
    /// steps exactly as it would have. Sources are not copied (set them again). When both
    /// keep wall-volume books ([`Self::track_wall_volume`]; start them here before the copy),
    /// the copied cells take `other`'s: their fluid fractions at its last correction and the
    /// links' mass since.
    ///
    /// ```
    /// use hydrofrac_lbm::{Config, Lattice, SolidObject};
    /// // a wall along the bottom two rows (it reaches past both grids)
    /// let wall = || SolidObject::rectangle(-1.0, -1.0, 99.0, 2.0, [0.0; 2]).unwrap();
    /// let mut small: Lattice = Lattice::new(Config::new(8, 6, 0.8)).unwrap();
    /// small.set_objects(vec![wall()]).unwrap();
    /// small.set_equilibrium(|x, y| (1e-3 * (x + y) as f64, [0.0; 2]));
    /// let mut big: Lattice = Lattice::new(Config::new(12, 6, 0.8)).unwrap();
    /// big.set_objects(vec![wall()]).unwrap();
    /// let copy = big.copy_cells_from(&small, [4, 0]).unwrap();
    /// assert_eq!((copy.copied, copy.dropped), (8 * 4, 0));
    /// assert_eq!(big.cell_state(7, 3).unwrap().dp, small.cell_state(3, 3).unwrap().dp);
    /// ```
    ///
    /// Errors: `other` does not fit at `offset`; `other` holds closed gaps or drag cells
    /// ([`Config::gap_closure`]), which are not carried.
    pub fn copy_cells_from(
        &mut self,
        other: &Lattice<T>,
        offset: [usize; 2],
    ) -> Result<CellCopy, LbmError> {
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let (onx, ony) = (other.cfg.nx, other.cfg.ny);
        if offset[0] + onx > nx || offset[1] + ony > ny {
            return Err(LbmError::InvalidParameter {
                name: "offset",
                value: offset[0].max(offset[1]) as f64,
                reason: "the source lattice must fit inside this one at the offset",
            });
        }
        if !other.gaps.is_empty() || !other.drag_cells.is_empty() {
            return Err(LbmError::InvalidParameter {
                name: "gap_closure",
                value: other.gaps.len() as f64,
                reason: "closed gaps and drag cells are not carried by copy_cells_from",
            });
        }
        let vapour = other.vapour.len() == onx * ony;
        if vapour && self.vapour.len() != nx * ny {
            self.vapour = vec![0.0; nx * ny];
        }
        let mut out = CellCopy::default();
        for y in 0..ony {
            for x in 0..onx {
                let (xs, ys) = (x + offset[0], y + offset[1]);
                let (src, dst) = (y * onx + x, ys * nx + xs);
                match (
                    other.kind[src] != kind::SOLID,
                    self.kind[dst] != kind::SOLID,
                ) {
                    (true, true) => {
                        for a in 0..9 {
                            let v = other.f[other.idx(x, y, a)];
                            let i = self.idx(xs, ys, a);
                            self.f[i] = v;
                        }
                        if vapour {
                            self.vapour[dst] = other.vapour[src];
                        }
                        out.copied += 1;
                    }
                    (true, false) => {
                        out.dropped += 1;
                        out.mass_dropped += (0..9)
                            .map(|a| other.f[other.idx(x, y, a)].to_f64())
                            .sum::<f64>();
                    }
                    (false, true) => out.unfilled += 1,
                    (false, false) => {}
                }
            }
        }
        self.step = other.step;
        if let Some(w) = self.wall.as_mut() {
            if let Some(ow) = other.wall.as_ref() {
                // the wall-volume books of the copied cells, with the links' mass not yet
                // counted
                let n = (other.step - ow.step) as f64;
                let mut link = ow.link.clone();
                for &(c, r) in &ow.rate {
                    link[c as usize] += r * n;
                }
                for y in 0..ony {
                    for x in 0..onx {
                        let (src, dst) = (y * onx + x, (y + offset[1]) * nx + x + offset[0]);
                        w.phi[dst] = ow.phi[src];
                        w.link[dst] = link[src];
                    }
                }
            }
            w.step = self.step;
        }
        Ok(out)
    }

    /// Adds one object (full recompute of the solid fractions).
    pub fn add_object(&mut self, obj: SolidObject) -> Result<usize, LbmError> {
        let mut objs = self.objects.clone();
        objs.push(obj);
        self.set_objects(objs)?;
        Ok(self.objects.len() - 1)
    }

    /// Moves object `k` to a new shape (same vertex count or not) and recomputes the solid
    /// fractions only for cells within 2 cells of the bounding boxes of its edges that moved
    /// (all edges when the vertex count changes); elsewhere the solid velocities are
    /// re-evaluated in place (as [`Self::update_object_velocities`]; with the sub-grid gap
    /// closure on, an edge whose end velocities changed counts as moved). Cells that become
    /// fully solid hand their fluid to their active neighbours; cells that open are
    /// initialised at the mean pressure of their active neighbours and the solid velocity.
    /// Valid while far-field cells do not change side (moves below ~1 cell per call). See
    /// [`Self::update_objects`] to move several objects at once (one plan rebuild).
    pub fn update_object(
        &mut self,
        k: usize,
        obj: SolidObject,
    ) -> Result<GeometryUpdate, LbmError> {
        self.update_objects(vec![(k, obj)])
    }

    /// Sets new vertex velocities of object `k` without moving it: the solid velocity of every
    /// partially saturated cell and every bounce-back link the object owns is re-evaluated at
    /// the boundary point it was taken at by the last geometry update (`SolidShare::t`, the
    /// link's crossing point), without recomputing solid fractions, kinds or row plans. After
    /// [`Self::update_object`] with a shape that differs from the current one only in its
    /// velocities, the lattice is the same as after this call (same bits), at a fraction of
    /// the cost; a caller that holds the shape while its true boundary moves by less than a
    /// tolerance uses it between full updates.
    ///
    /// Errors ([`LbmError::Geometry`]): no object `k`, a velocity count other than the
    /// object's vertex count, non-finite velocities, or an active sub-grid gap closure (its
    /// drag takes the wall velocities at its own calibration; use [`Self::update_object`]).
    pub fn update_object_velocities(
        &mut self,
        k: usize,
        velocities: &[[f64; 2]],
    ) -> Result<(), LbmError> {
        self.wall_flush();
        let r = self.update_object_velocities_inner(k, velocities);
        self.wall_rates();
        r
    }

    fn update_object_velocities_inner(
        &mut self,
        k: usize,
        velocities: &[[f64; 2]],
    ) -> Result<(), LbmError> {
        let err = |reason| LbmError::Geometry { object: k, reason };
        let Some(obj) = self.objects.get_mut(k) else {
            return Err(err("no such object"));
        };
        if !self.drag_cells.is_empty() || !self.gaps.is_empty() {
            return Err(err("velocity-only updates need the gap closure off"));
        }
        obj.set_velocities(velocities)
            .map_err(|_| err("one finite velocity per vertex is required"))?;
        self.refresh_velocities(&[k]);
        Ok(())
    }

    /// Re-evaluates the solid velocity of every share and bounce-back link of the objects `ks`
    /// at the boundary point it was taken at (`SolidShare::t`, the link's crossing point), in
    /// the cell shares and in their copies in the row plans alike (one pass for all of them:
    /// each value depends on its own object only).
    fn refresh_velocities(&mut self, ks: &[usize]) {
        let objects = &self.objects;
        let listed = |o: u32| ks.contains(&(o as usize));
        let refresh = |sh: &mut [SolidShare]| {
            for s in sh.iter_mut().filter(|s| listed(s.object)) {
                s.v = objects[s.object as usize].velocity_on_edge(s.edge as usize, s.t);
            }
        };
        for sh in self.shares.values_mut() {
            refresh(sh);
        }
        for row in &mut self.plan {
            refresh(&mut row.psm);
            for l in row.links.iter_mut().filter(|l| listed(l.target)) {
                l.v = objects[l.target as usize].velocity_on_edge(l.at.0 as usize, l.at.1);
            }
        }
    }

    /// Moves several objects at once: like [`Self::update_object`] for each, but the cells
    /// near all moved edges are recomputed together and every touched row plan is rebuilt
    /// once, over the columns near the recomputed cells only (whole rows with periodic x
    /// sides): the plans are those a rebuild from scratch gives. An object listed twice takes
    /// its last shape.
    pub fn update_objects(
        &mut self,
        moves: Vec<(usize, SolidObject)>,
    ) -> Result<GeometryUpdate, LbmError> {
        self.wall_flush();
        let r = self.update_objects_inner(moves);
        self.wall_rates();
        r
    }

    fn update_objects_inner(
        &mut self,
        moves: Vec<(usize, SolidObject)>,
    ) -> Result<GeometryUpdate, LbmError> {
        if let Some(&(k, _)) = moves.iter().find(|m| m.0 >= self.objects.len()) {
            return Err(LbmError::Geometry {
                object: k,
                reason: "no such object",
            });
        }
        let (nx, ny) = (self.cfg.nx as i64, self.cfg.ny as i64);
        let mut mark = std::mem::take(&mut self.mark);
        mark.clear();
        mark.resize((nx * ny) as usize, false);
        let mut cells: Vec<u32> = Vec::new();
        let mut mark_edge = |a: [f64; 2], b: [f64; 2], cells: &mut Vec<u32>| {
            let x0 = (a[0].min(b[0]).floor() as i64 - 2).max(0);
            let x1 = (a[0].max(b[0]).floor() as i64 + 2).min(nx - 1);
            let y0 = (a[1].min(b[1]).floor() as i64 - 2).max(0);
            let y1 = (a[1].max(b[1]).floor() as i64 + 2).min(ny - 1);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = (y * nx + x) as usize;
                    if !mark[c] {
                        mark[c] = true;
                        cells.push(c as u32);
                    }
                }
            }
        };
        // without the gap closure the velocities of cells near edges that kept their end
        // points are refreshed in place below (`refresh_velocities`: the same values a
        // recompute gives them); with it their drag was calibrated on the old velocities, so
        // a changed velocity makes the edge count as moved
        let in_place = self.cfg.gap_closure.is_none();
        let mut moved = Vec::with_capacity(moves.len());
        for (k, obj) in moves {
            let old = &self.objects[k];
            let same_n = old.edge_count() == obj.edge_count();
            for o in [old, &obj] {
                for e in 0..o.edge_count() {
                    // an edge whose end points (and, with the gap closure, end velocities) did
                    // not change leaves the solid fraction of every cell near it unchanged
                    if same_n && {
                        let n = o.edge_count();
                        let (i, j) = (e, (e + 1) % n);
                        old.vertices()[i] == obj.vertices()[i]
                            && old.vertices()[j] == obj.vertices()[j]
                            && (in_place
                                || (old.velocities()[i] == obj.velocities()[i]
                                    && old.velocities()[j] == obj.velocities()[j]))
                    } {
                        continue;
                    }
                    let (a, b) = o.edge(e);
                    mark_edge(a, b, &mut cells);
                }
            }
            Self::fill_col_edges(self.cfg.nx, &obj, &mut self.col_edges[k]);
            let ef = &mut self.edge_forces[k];
            ef.clear();
            ef.resize(obj.edge_count(), [0.0; 2]);
            self.objects[k] = obj;
            moved.push(k);
        }
        cells.sort_unstable();
        let upd = self.recompute_cells(&cells, false);
        self.mark = mark;
        if in_place {
            moved.sort_unstable();
            moved.dedup();
            self.refresh_velocities(&moved);
        }
        Ok(upd)
    }

    fn recompute_cells(&mut self, cells: &[u32], full: bool) -> GeometryUpdate {
        let nx = self.cfg.nx;
        let tau = self.cfg.tau;
        // per cell list of (object, eps): each object's areas in its cells, in parallel over
        // the objects and their rows or cells (a cell's area reads only the object; rayon's
        // collect keeps the sequential order)
        let task = self.small_task_len();
        let per_object: Vec<Vec<(u32, u32, f64)>> = (0..self.objects.len())
            .into_par_iter()
            .with_min_len(task)
            .with_max_len(task)
            .map(|o| {
                let obj = &self.objects[o];
                let bb = obj.bbox();
                let cols = &self.col_edges[o];
                let area = |c: u32| {
                    let x = c as usize % nx;
                    object_area_in_cell(obj, bb, &cols[x], x, c as usize / nx)
                        .map(|e| (c, o as u32, e))
                };
                if full {
                    let x0 = (bb[0].floor().max(0.0) as usize).min(nx - 1);
                    let x1 = (bb[2].floor().max(0.0) as usize).min(nx - 1);
                    let y0 = (bb[1].floor().max(0.0) as usize).min(self.cfg.ny - 1);
                    let y1 = (bb[3].floor().max(0.0) as usize).min(self.cfg.ny - 1);
                    (y0..y1 + 1)
                        .into_par_iter()
                        .with_min_len(task)
                        .flat_map_iter(|y| (x0..=x1).filter_map(move |x| area((y * nx + x) as u32)))
                        .collect()
                } else {
                    cells
                        .par_iter()
                        .with_min_len(AREA_CELLS_PER_TASK.max(task))
                        .filter_map(|&c| area(c))
                        .collect()
                }
            })
            .collect();
        let mut acc: Vec<(u32, u32, f64)> = per_object.into_iter().flatten().collect();
        acc.sort_by_key(|t| (t.0, t.1));
        // old state of the cells
        let old_active: Vec<bool> = self.kind.iter().map(|&k| k != kind::SOLID).collect();
        let mut upd = GeometryUpdate {
            cells_recomputed: cells.len(),
            ..Default::default()
        };
        // new kind, owner and the range of the cell's shares in `flat`
        let mut newk: Vec<(u32, u8, u32, (usize, usize))> = Vec::with_capacity(cells.len());
        let mut flat: Vec<SolidShare> = Vec::new();
        let mut list: Vec<(u32, f64)> = Vec::new();
        let mut ai = 0;
        for &c in cells {
            while ai < acc.len() && acc[ai].0 < c {
                ai += 1;
            }
            list.clear();
            while ai < acc.len() && acc[ai].0 == c {
                list.push((acc[ai].1, acc[ai].2));
                ai += 1;
            }
            let tot: f64 = list.iter().map(|t| t.1).sum();
            if tot > 1.0 {
                for t in &mut list {
                    t.1 /= tot;
                }
            }
            let tot = tot.min(1.0);
            if let Some(w) = self.wall.as_mut() {
                w.geo[c as usize] = 1.0 - tot;
            }
            if tot >= 1.0 - self.cfg.min_fluid_fraction {
                let own = list
                    .iter()
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|t| t.0)
                    .unwrap_or(0);
                newk.push((c, kind::SOLID, own, (0, 0)));
            } else if list.is_empty() {
                newk.push((c, kind::FLUID, NONE, (0, 0)));
            } else {
                let (x, y) = (c as usize % nx, c as usize / nx);
                let p = [x as f64 + 0.5, y as f64 + 0.5];
                // B depends on the cell's fluid fraction 1 − Σε (seed Eq. 7 with ε the cell's
                // solid fraction): B_total = B(Σε), split among the objects in proportion to
                // their ε_s. With one object this is B(ε_s); with two faces in one cell
                // (crack tip) B(ε_1) + B(ε_2) < B(ε_1 + ε_2) would count the other face's
                // solid as fluid and make the cell far too permeable.
                let b_tot = weight(self.cfg.weighting, tot, tau);
                let start = flat.len();
                flat.extend(list.iter().map(|&(o, e)| {
                    let (edge, t) = self.nearest_edge(o as usize, p, x, 2);
                    SolidShare {
                        object: o,
                        eps: e,
                        b: if list.len() == 1 {
                            b_tot
                        } else {
                            b_tot * e / tot
                        },
                        v: self.objects[o as usize].velocity_on_edge(edge, t),
                        edge: edge as u32,
                        t,
                    }
                }));
                newk.push((c, kind::PARTIAL, NONE, (start, flat.len())));
            }
        }
        // apply
        let mut closed = Vec::new();
        let mut opened = Vec::new();
        for (c, k, own, (s0, s1)) in newk {
            let ci = c as usize;
            let was = old_active[ci];
            self.kind[ci] = k;
            self.owner[ci] = own;
            let sh = &flat[s0..s1];
            if sh.is_empty() {
                self.shares.remove(&c);
            } else if let Some(v) = self.shares.get_mut(&c) {
                // the cell's list is reused (no allocation)
                v.clear();
                v.extend_from_slice(sh);
            } else {
                self.shares.insert(c, sh.to_vec());
            }
            if was && k == kind::SOLID {
                closed.push(ci);
            } else if !was && k != kind::SOLID {
                opened.push(ci);
            }
        }
        let ny = self.cfg.ny;
        let per_x = matches!(self.cfg.sides[0], Bc::Periodic);
        let per_y = matches!(self.cfg.sides[2], Bc::Periodic);
        let offset =
            move |c: usize, dx: i64, dy: i64| grid_offset([nx, ny], [per_x, per_y], c, dx, dy);
        // the eight neighbours of c, in the lattice's direction order
        let nbrs = |c: usize| -> Vec<usize> {
            E.iter()
                .skip(1)
                .filter_map(|e| offset(c, e[0] as i64, e[1] as i64))
                .collect()
        };
        // the cells at Chebyshev distance r from c
        let ring = |c: usize, r: i64| {
            (-r..=r)
                .flat_map(move |dy| (-r..=r).map(move |dx| (dx, dy)))
                .filter(move |&(dx, dy)| dx.abs().max(dy.abs()) == r)
                .filter_map(move |(dx, dy)| offset(c, dx, dy))
        };
        // closed cells: hand their mass to new active neighbours
        for &c in &closed {
            let (x, y) = (c % nx, c / nx);
            let m: f64 = (0..9).map(|a| self.f[self.idx(x, y, a)].to_f64()).sum();
            let mut act: Vec<usize> = nbrs(c)
                .into_iter()
                .filter(|&n| self.kind[n] != kind::SOLID)
                .collect();
            if act.is_empty() && self.cfg.conserve_closed_mass {
                // a sliver: the active cells of the nearest ring around it that has any
                for r in 2..=CLOSED_MASS_REACH {
                    act = ring(c, r)
                        .filter(|&n| self.kind[n] != kind::SOLID)
                        .collect();
                    if !act.is_empty() {
                        break;
                    }
                }
            }
            if act.is_empty() {
                upd.mass_lost += m;
            } else {
                let share = m / act.len() as f64;
                let vapour = if self.cfg.conserve_closed_mass && self.vapour.len() == nx * ny {
                    std::mem::take(&mut self.vapour[c]) / act.len() as f64
                } else {
                    0.0
                };
                for &n in &act {
                    self.add_at_rest(n % nx, n / nx, share);
                    if vapour != 0.0 {
                        self.vapour[n] += vapour;
                    }
                }
            }
            // both buffers: the step writes active cells only, so a stale copy in the other
            // buffer would come back at the next swap (never read as fluid — neighbours
            // bounce back from solid cells — but counted by `fluid_in_solid_cells`)
            for a in 0..9 {
                let i = self.idx(x, y, a);
                self.f[i] = T::default();
                self.g[i] = T::default();
            }
        }
        // opened cells: neighbour pressure, solid velocity
        for &c in &opened {
            let (x, y) = (c % nx, c / nx);
            let act: Vec<usize> = nbrs(c).into_iter().filter(|&n| old_active[n]).collect();
            let dp = if act.is_empty() {
                0.0
            } else {
                act.iter()
                    .map(|&n| {
                        (0..9)
                            .map(|a| self.f[self.idx(n % nx, n / nx, a)].to_f64())
                            .sum::<f64>()
                    })
                    .sum::<f64>()
                    / act.len() as f64
            };
            let v = self
                .shares
                .get(&(c as u32))
                .and_then(|s| s.iter().max_by(|a, b| a.eps.total_cmp(&b.eps)))
                .map(|s| s.v)
                .unwrap_or([0.0; 2]);
            for a in 0..9 {
                let i = self.idx(x, y, a);
                self.f[i] = T::from_f64(feq(a, dp, v[0], v[1]));
            }
            let givers: Vec<usize> = if self.cfg.conserve_opened_mass {
                act.iter()
                    .copied()
                    .filter(|&n| self.kind[n] != kind::SOLID)
                    .collect()
            } else {
                Vec::new()
            };
            if !givers.is_empty() {
                // the (still active) neighbours give the new cell's fluid, at rest
                // (Σ w_α e_α = 0)
                let share = dp / givers.len() as f64;
                for &n in &givers {
                    self.add_at_rest(n % nx, n / nx, -share);
                }
            } else {
                upd.mass_created += dp;
            }
        }
        upd.cells_closed = closed.len();
        upd.cells_opened = opened.len();
        // sub-grid gap closure of the columns whose cells changed
        let drag_rows = if self.cfg.gap_closure.is_some() {
            let mut cols: Vec<usize> = if full {
                (0..nx).collect()
            } else {
                cells.iter().map(|&c| c as usize % nx).collect()
            };
            cols.sort_unstable();
            cols.dedup();
            self.update_gaps(&cols)
        } else {
            Vec::new()
        };
        // rebuild plan rows
        if full {
            self.rebuild_plan_rows(0, ny);
        } else {
            // the plan of a cell depends on the kinds of its neighbours and on the objects'
            // edges near it, which changed only within the recomputed cells (they reach 2
            // cells beyond every moved edge): rows within one of a recomputed cell are
            // rebuilt, over the columns within PLAN_REACH of that row's recomputed cells
            // (whole rows with periodic x sides, and where the sub-grid closure's drag changed),
            // in ascending row order
            let jobs: Vec<(usize, Vec<(usize, usize)>)> =
                plan_rows_to_rebuild(cells, &drag_rows, nx, ny, per_y)
                    .into_iter()
                    .map(|(yy, sources)| {
                        let mut merged = Vec::new();
                        if per_x || drag_rows.contains(&yy) {
                            merged.push((0, nx));
                        } else {
                            merge_column_spans(&sources, nx, &mut merged);
                        }
                        (yy, merged)
                    })
                    .collect();
            self.rebuild_plans(&jobs);
        }
        upd
    }

    /// Gaps seen by the sub-grid closure ([`GapClosure`]), ordered by column then row: every
    /// vertical run of active cells bounded by solid cells whose aperture is below
    /// `off_above`, with its drag. Empty when the closure is off.
    pub fn closed_gaps(&self) -> &[ClosedGap] {
        &self.gaps
    }

    /// Recomputes the gap closure of columns `cols` (sorted, unique); returns the rows whose
    /// drag cells changed (their plans must be rebuilt).
    fn update_gaps(&mut self, cols: &[usize]) -> Vec<usize> {
        let Some(cl) = self.cfg.gap_closure else {
            return Vec::new();
        };
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let params = crate::closure::Params {
            omega: self.omega,
            omega_m: self.omega_m,
            trt: matches!(self.cfg.collision, Collision::Trt { .. }),
            op: self.cfg.operator,
        };
        // the collision of the gaps' cells (TRT with the closure's magic, or the lattice's)
        let gap_params = match cl.gap_trt_magic {
            Some(m) => crate::closure::Params {
                omega_m: 1.0 / (0.5 + m / (self.cfg.tau - 0.5)),
                trt: true,
                ..params
            },
            None => params,
        };
        let gap_collision_differs = gap_params != params;
        let nu = (self.cfg.tau - 0.5) / 3.0;
        let mut rows = Vec::new();
        let in_cols = |x: usize| cols.binary_search(&x).is_ok();
        self.gaps.retain(|g| !in_cols(g.x));
        let old: Vec<u32> = self
            .drag_cells
            .keys()
            .copied()
            .filter(|&c| in_cols(c as usize % nx))
            .collect();
        for c in old {
            self.drag_cells.remove(&c);
            rows.push(c as usize / nx);
        }
        let mut new_gaps = Vec::new();
        for &x in cols {
            let mut y = 0;
            while y < ny {
                if self.kind[y * nx + x] == kind::SOLID {
                    y += 1;
                    continue;
                }
                let y0 = y;
                while y < ny && self.kind[y * nx + x] != kind::SOLID {
                    y += 1;
                }
                let y1 = y;
                if y0 == 0 || y1 >= ny {
                    continue; // not bounded by solid cells on both ends
                }
                let w: f64 = (y0..y1).map(|yy| 1.0 - self.solid_fraction(x, yy)).sum();
                if w >= cl.off_above {
                    continue;
                }
                let crow: Vec<crate::closure::ColumnRow> = (y0..y1)
                    .map(|yy| crate::closure::ColumnRow {
                        eps: self.solid_fraction(x, yy),
                        shares: self
                            .shares(x, yy)
                            .iter()
                            .map(|s| SolidShare { v: [0.0; 2], ..*s })
                            .collect(),
                    })
                    .collect();
                let (k, r0, rg, r1) =
                    crate::closure::calibrate(&crow, w, params, gap_params, nu, &cl);
                new_gaps.push(ClosedGap {
                    x,
                    y0,
                    y1,
                    aperture: w,
                    drag: k,
                    open_flux_ratio: r0,
                    gap_open_flux_ratio: rg,
                    flux_ratio: r1,
                });
                if k == 0.0 && !gap_collision_differs {
                    continue;
                }
                // the two walls: owners of the solid cells below and above, nearest edges
                let wall = |ys: usize, py: f64| -> ((u32, u32), [f64; 2]) {
                    let o = self.owner[ys * nx + x];
                    if (o as usize) < self.objects.len() {
                        let (e, t) = self.nearest_edge(o as usize, [x as f64 + 0.5, py], x, 2);
                        (
                            (o, e as u32),
                            self.objects[o as usize].velocity_on_edge(e, t),
                        )
                    } else {
                        ((NONE, 0), [0.0; 2])
                    }
                };
                let (lo, vl) = wall(y0 - 1, y0 as f64);
                let (hi, vh) = wall(y1, y1 as f64);
                let d = DragCell {
                    k,
                    v: [0.5 * (vl[0] + vh[0]), 0.5 * (vl[1] + vh[1])],
                    walls: [lo, hi],
                    omega_m: gap_params.omega_m,
                    trt: gap_params.trt,
                };
                for yy in y0..y1 {
                    self.drag_cells.insert((yy * nx + x) as u32, d);
                    rows.push(yy);
                }
            }
        }
        self.gaps.extend(new_gaps);
        self.gaps.sort_by_key(|g| (g.x, g.y0));
        rows
    }

    // ------------------------------------------------------------------ plan

    fn rebuild_plan_rows(&mut self, y0: usize, y1: usize) {
        let nx = self.cfg.nx;
        let jobs: Vec<(usize, Vec<(usize, usize)>)> =
            (y0..y1).map(|y| (y, vec![(0, nx)])).collect();
        self.rebuild_plans(&jobs);
    }

    /// The plan of row `y` built afresh into `row` (its contents replaced, its buffers reused).
    fn build_row(&self, y: usize, row: &mut RowPlan) {
        self.build_row_spans(y, &RowPlan::default(), &[(0, self.cfg.nx)], row);
    }

    /// Rebuilds the plans of rows `jobs[i].0` (distinct) in the columns of `jobs[i].1` only
    /// ([`Self::build_row_spans`] with each row's current plan), the rows on the current rayon
    /// pool in parallel: a row's plan reads the cells' kinds and the objects, never another
    /// row's plan, so the plans are those of rebuilding the rows one by one. The replaced
    /// plans lend their buffers to the next rebuilds.
    fn rebuild_plans(&mut self, jobs: &[(usize, Vec<(usize, usize)>)]) {
        let nx = self.cfg.nx;
        let mut rows: Vec<RowPlan> = (0..jobs.len())
            .map(|_| self.spare_rows.pop().unwrap_or_default())
            .collect();
        {
            let t = self.small_task_len();
            let this = &*self;
            rows.par_iter_mut()
                .zip(jobs)
                .with_min_len(t)
                .with_max_len(PLAN_ROWS_PER_TASK.max(t))
                .for_each(|(row, (y, spans))| this.build_row_spans(*y, &this.plan[*y], spans, row));
        }
        for (row, &(y, _)) in rows.into_iter().zip(jobs) {
            for (i, gc) in row.cells.iter().enumerate() {
                self.gen_index[y * nx + gc.x as usize] = i as u32;
            }
            let old = std::mem::replace(&mut self.plan[y], row);
            self.spare_rows.push(old);
        }
    }

    /// The plan of row `y` into `row` (its contents replaced, its buffers reused): the general
    /// cells in the columns of `spans` (sorted, disjoint ranges `x0..x1`) built afresh, those
    /// outside taken from `old` (shares, links, drag), whose plans depend only on the kinds of
    /// their neighbours and on the objects' edges near them; the row's runs of plain fluid
    /// (the active cells that are not general) follow from the cells' kinds. With one span over
    /// the whole row this is a rebuild from scratch; with fewer columns, the same plan bit for
    /// bit as long as nothing outside the spans changed within one cell of them (checked
    /// against whole-row rebuilds in the tests).
    fn build_row_spans(
        &self,
        y: usize,
        old: &RowPlan,
        spans: &[(usize, usize)],
        row: &mut RowPlan,
    ) {
        let nx = self.cfg.nx;
        row.clear();
        let keep = |gc: &GenCell, row: &mut RowPlan| {
            let mut g = gc.clone();
            let (p0, p1) = (gc.psm.0 as usize, gc.psm.1 as usize);
            g.psm.0 = row.psm.len() as u32;
            row.psm.extend_from_slice(&old.psm[p0..p1]);
            g.psm.1 = row.psm.len() as u32;
            let (l0, l1) = (gc.links.0 as usize, gc.links.1 as usize);
            g.links.0 = row.links.len() as u32;
            row.links.extend_from_slice(&old.links[l0..l1]);
            g.links.1 = row.links.len() as u32;
            if gc.drag != NONE {
                g.drag = row.drags.len() as u32;
                row.drags.push(old.drags[gc.drag as usize]);
            }
            row.cells.push(g);
        };
        let mut i = 0;
        for &(x0, x1) in spans {
            let (x0, x1) = (x0.min(nx), x1.min(nx));
            while i < old.cells.len() && (old.cells[i].x as usize) < x0 {
                keep(&old.cells[i], row);
                i += 1;
            }
            for x in x0..x1 {
                // solid cells cost nothing (most of a crack band)
                if self.kind[y * nx + x] != kind::SOLID && self.is_general(y, x) {
                    self.push_general_cell(y, x, row);
                }
            }
            while i < old.cells.len() && (old.cells[i].x as usize) < x1 {
                i += 1;
            }
        }
        for gc in &old.cells[i..] {
            keep(gc, row);
        }
        let mut run_start: Option<usize> = None;
        let mut next = row.cells.iter().map(|g| g.x as usize).peekable();
        for x in 0..nx {
            let general = next.peek() == Some(&x);
            if general {
                next.next();
            }
            if self.kind[y * nx + x] == kind::SOLID || general {
                if let Some(s) = run_start.take() {
                    row.runs.push((s as u32, x as u32));
                }
            } else if run_start.is_none() {
                run_start = Some(x);
            }
        }
        if let Some(s) = run_start.take() {
            row.runs.push((s as u32, nx as u32));
        }
        row.forces
            .resize(row.psm.len() + row.links.len() + row.drags.len(), [0.0; 2]);
    }

    /// Whether active cell (x, y) takes the general (cell-by-cell) update: not plain fluid,
    /// on the grid's west or east column, a source or drag cell, on a non-periodic south or
    /// north row, or with a solid neighbour it pulls from.
    fn is_general(&self, y: usize, x: usize) -> bool {
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let per_y = matches!(self.cfg.sides[2], Bc::Periodic);
        let c = y * nx + x;
        if self.kind[c] != kind::FLUID
            || x == 0
            || x == nx - 1
            || (!self.sources.is_empty() && self.sources.contains_key(&(c as u32)))
            || (!self.drag_cells.is_empty() && self.drag_cells.contains_key(&(c as u32)))
            || (!per_y && (y == 0 || y == ny - 1))
            || ny == 1
        {
            return true;
        }
        E.iter().skip(1).any(|e| {
            let sx = x as i64 - e[0] as i64;
            let sy = (y as i64 - e[1] as i64).rem_euclid(ny as i64);
            self.kind[sy as usize * nx + sx as usize] == kind::SOLID
        })
    }

    /// Appends the plan of the general cell (x, y) to `row`: its pull sources, shares, links
    /// (with their wall velocities and crossing points), Zou–He side, source and drag.
    fn push_general_cell(&self, y: usize, x: usize, row: &mut RowPlan) {
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let per_x = matches!(self.cfg.sides[0], Bc::Periodic);
        let per_y = matches!(self.cfg.sides[2], Bc::Periodic);
        let c = y * nx + x;
        // general cell
        let mut gc = GenCell {
            x: x as u32,
            src: [0; 9],
            jump: [0; 9],
            psm: (row.psm.len() as u32, 0),
            links: (row.links.len() as u32, 0),
            zh: 0,
            eps: 0.0,
            source: self.sources.get(&(c as u32)).copied().unwrap_or(0.0),
            drag: NONE,
        };
        if let Some(d) = self.drag_cells.get(&(c as u32)) {
            gc.drag = row.drags.len() as u32;
            row.drags.push(*d);
        }
        if let Some(sh) = self.shares.get(&(c as u32)) {
            row.psm.extend_from_slice(sh);
            gc.eps = sh.iter().map(|s| s.eps).sum();
        }
        gc.psm.1 = row.psm.len() as u32;
        let mut zh_side: Option<usize> = None;
        for a in 1..9 {
            let e = E[a];
            let mut sx = x as i64 - e[0] as i64;
            let mut sy = y as i64 - e[1] as i64;
            let out_x = if sx < 0 {
                Some(0)
            } else if sx >= nx as i64 {
                Some(1)
            } else {
                None
            };
            let out_y = if sy < 0 {
                Some(2)
            } else if sy >= ny as i64 {
                Some(3)
            } else {
                None
            };
            // walls take precedence, except for a diagonal that also leaves through a
            // Zou–He side (corner): Zou–He sets it, so that the corner keeps its p and u
            let is_zh =
                |s: usize| matches!(self.cfg.sides[s], Bc::Pressure { .. } | Bc::Velocity { .. });
            let corner_zh = [out_y, out_x].into_iter().flatten().any(is_zh);
            let wall = [out_y, out_x]
                .into_iter()
                .flatten()
                .find(|&s| matches!(self.cfg.sides[s], Bc::Wall { .. }))
                .filter(|_| !corner_zh);
            if let Some(s) = wall {
                let v = match self.cfg.sides[s] {
                    Bc::Wall { velocity } => velocity,
                    _ => [0.0; 2],
                };
                row.links.push(Link {
                    dir: a as u8,
                    v,
                    target: SIDE_TARGET | s as u32,
                    edge: 0,
                    at: (0, 0.0),
                });
                gc.src[a] = BOUNCE;
                continue;
            }
            let mut unknown = None;
            if let Some(s) = out_y {
                if matches!(self.cfg.sides[s], Bc::Wall { .. }) {
                    // corner diagonal (wall + Zou–He): handled by the Zou–He side below
                } else if per_y {
                    sy = sy.rem_euclid(ny as i64);
                } else {
                    unknown = Some(s);
                }
            }
            if let Some(s) = out_x {
                if per_x {
                    sx = sx.rem_euclid(nx as i64);
                    gc.jump[a] = if s == 0 { 1 } else { -1 };
                } else if unknown.is_none() {
                    unknown = Some(s);
                }
            }
            if let Some(s) = unknown {
                gc.src[a] = UNKNOWN;
                if zh_side.is_none() {
                    zh_side = Some(s);
                }
                continue;
            }
            let sc = sy as usize * nx + sx as usize;
            if self.kind[sc] == kind::SOLID {
                let own = self.owner[sc];
                let (v, edge, at) = if (own as usize) < self.objects.len() {
                    let p = [sx as f64 + 0.5, sy as f64 + 0.5];
                    let (edge, t) = self.nearest_edge(own as usize, p, sx as usize, 2);
                    // wall velocity where the link (fluid centre → solid centre) crosses
                    // the boundary (so a wall with a velocity gradient moves the fluid at
                    // the right station); the force stays booked to the nearest edge; a
                    // link that wraps a periodic side keeps the nearest-point velocity
                    let wrapped = out_x.is_some() || out_y.is_some();
                    let f = [x as f64 + 0.5, y as f64 + 0.5];
                    // a link of a sliver cell (its centre inside the solid too) does not
                    // cross the boundary: then the wall velocity where the link's line
                    // meets it (the nearest point to the solid centre lies towards the
                    // faster part of a steep face: the links' mass flux exceeded the
                    // boundary's by ≈ 1 % of the swept volume at pointed crack tips)
                    let (c0, c1) = (x.min(sx as usize), x.max(sx as usize));
                    let cross = if wrapped {
                        None
                    } else {
                        let o = own as usize;
                        self.link_crossing(o, f, p, c0, c1, on_link).or_else(|| {
                            let (w0, w1) = (c0.saturating_sub(2), c1 + 2);
                            self.link_crossing(o, f, p, w0, w1, near_link_mid)
                        })
                    };
                    let (ke, te) = cross.unwrap_or((edge, t));
                    (
                        self.objects[own as usize].velocity_on_edge(ke, te),
                        edge as u32,
                        (ke as u32, te),
                    )
                } else {
                    ([0.0; 2], 0, (0, 0.0))
                };
                row.links.push(Link {
                    dir: a as u8,
                    v,
                    target: if (own as usize) < self.objects.len() {
                        own
                    } else {
                        NO_TARGET
                    },
                    edge,
                    at,
                });
                gc.src[a] = BOUNCE;
            } else {
                gc.src[a] = (sy as usize * 9 + a) * nx + sx as usize;
            }
        }
        gc.src[0] = (y * 9) * nx + x;
        gc.zh = zh_side.map(|s| s as u8 + 1).unwrap_or(0);
        gc.links.1 = row.links.len() as u32;
        row.cells.push(gc);
    }

    // ------------------------------------------------------------------ kernel

    fn ctx(&self) -> Ctx<'_, T> {
        Ctx::new(&self.f, &self.cfg, self.omega, self.omega_m)
    }

    /// Advances one time step (fused pull stream + collide, rows in parallel on the current
    /// rayon pool; results do not depend on the thread count), then sums the wall forces.
    ///
    /// Errors: [`LbmError::NonFinite`] with the first bad cell (lowest row, then column) if a
    /// non-finite value appeared in this step. The state is then left as computed.
    pub fn step(&mut self) -> Result<(), LbmError> {
        let nx = self.cfg.nx;
        {
            // Field-wise borrows (not `self.ctx()`), so `self.g` and `self.plan` stay mutable.
            let ctx = Ctx::new(&self.f, &self.cfg, self.omega, self.omega_m);
            self.g
                .par_chunks_mut(9 * nx)
                .zip(self.plan.par_iter_mut())
                .enumerate()
                .with_min_len(self.min_cells_per_task.div_ceil(nx))
                .for_each(|(y, (d, p))| ctx.row(y, d, p));
        }
        std::mem::swap(&mut self.f, &mut self.g);
        self.step += 1;
        if let Some(y) = self.plan.iter().position(|p| p.bad) {
            for p in &mut self.plan {
                p.bad = false;
            }
            let x = (0..nx)
                .find(|&x| {
                    self.kind[y * nx + x] != kind::SOLID
                        && (0..9).any(|a| !self.f[self.idx(x, y, a)].to_f64().is_finite())
                })
                .unwrap_or(0);
            return Err(LbmError::NonFinite {
                x,
                y,
                step: self.step,
            });
        }
        self.reduce_forces();
        Ok(())
    }

    /// Rows whose plan (the per-row list of general cells, shares and links the step follows)
    /// differs from one built afresh from the current cells and objects: empty unless an
    /// incremental geometry update left a plan stale. A check for tests, not needed in use.
    #[doc(hidden)]
    pub fn stale_plan_rows(&self) -> Vec<usize> {
        let mut fresh = RowPlan::default();
        (0..self.cfg.ny)
            .filter(|&y| {
                self.build_row(y, &mut fresh);
                let p = &self.plan[y];
                // `bad` and `forces` are the step's outputs, not the plan
                (
                    &p.runs,
                    &p.cells,
                    &p.psm,
                    &p.links,
                    &p.drags,
                    p.forces.len(),
                ) != (
                    &fresh.runs,
                    &fresh.cells,
                    &fresh.psm,
                    &fresh.links,
                    &fresh.drags,
                    fresh.forces.len(),
                ) || p
                    .cells
                    .iter()
                    .enumerate()
                    .any(|(i, g)| self.gen_index[y * self.cfg.nx + g.x as usize] != i as u32)
            })
            .collect()
    }

    /// Fewest items one parallel task of the geometry updates and face forces takes: 1 when
    /// the grid has at least [`Lattice::set_min_cells_per_task`] cells (split them), else
    /// `usize::MAX` (one task: a small lattice is not worth splitting, least of all on a pool
    /// whose threads are busy elsewhere). Results do not depend on it.
    fn small_task_len(&self) -> usize {
        if self.cfg.nx * self.cfg.ny >= self.min_cells_per_task {
            1
        } else {
            usize::MAX
        }
    }

    /// Fewest cells (whole rows) one parallel task of [`Self::step`] takes (default
    /// [`DEFAULT_MIN_CELLS_PER_TASK`]; 0 is taken as 1). A smaller grid — a crack band of a
    /// few hundred by a few tens of cells — is stepped by one task, run inline by the worker
    /// that meets it instead of waking another thread for a few microseconds of work; its
    /// geometry updates and [`Lattice::face_forces_each`] are then not split either. Results
    /// do not depend on it (the rows are independent); 1 gives one row per task, which the
    /// determinism tests use.
    pub fn set_min_cells_per_task(&mut self, n: usize) {
        self.min_cells_per_task = n.max(1);
    }

    /// Runs `n` steps, stopping at the first error.
    pub fn run(&mut self, n: u64) -> Result<(), LbmError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    fn reduce_forces(&mut self) {
        for f in &mut self.obj_forces {
            *f = ObjectForce::default();
        }
        for e in &mut self.edge_forces {
            for v in e.iter_mut() {
                *v = [0.0; 2];
            }
        }
        self.side_forces = [[0.0; 2]; 4];
        let nobj = self.objects.len();
        for p in &self.plan {
            let np = p.psm.len();
            for (i, s) in p.psm.iter().enumerate() {
                let f = p.forces[i];
                let o = s.object as usize;
                self.obj_forces[o].psm[0] += f[0];
                self.obj_forces[o].psm[1] += f[1];
                let e = &mut self.edge_forces[o][s.edge as usize];
                e[0] += f[0];
                e[1] += f[1];
            }
            for (i, l) in p.links.iter().enumerate() {
                let f = p.forces[np + i];
                if l.target & SIDE_TARGET != 0 && l.target != NO_TARGET {
                    let s = (l.target & !SIDE_TARGET) as usize;
                    self.side_forces[s][0] += f[0];
                    self.side_forces[s][1] += f[1];
                } else if (l.target as usize) < nobj {
                    let o = l.target as usize;
                    self.obj_forces[o].link[0] += f[0];
                    self.obj_forces[o].link[1] += f[1];
                    let e = &mut self.edge_forces[o][l.edge as usize];
                    e[0] += f[0];
                    e[1] += f[1];
                }
            }
            let nl = p.links.len();
            for (i, d) in p.drags.iter().enumerate() {
                let f = p.forces[np + nl + i];
                let n = d.walls.iter().filter(|w| (w.0 as usize) < nobj).count();
                let share = 1.0 / n.max(1) as f64;
                for &(o, e) in &d.walls {
                    if (o as usize) >= nobj {
                        continue;
                    }
                    let (o, e) = (o as usize, e as usize);
                    self.obj_forces[o].drag[0] += share * f[0];
                    self.obj_forces[o].drag[1] += share * f[1];
                    let ef = &mut self.edge_forces[o][e];
                    ef[0] += share * f[0];
                    ef[1] += share * f[1];
                }
            }
        }
    }

    /// Momentum-exchange force on each object in the last step (lattice units, per depth).
    pub fn object_forces(&self) -> &[ObjectForce] {
        &self.obj_forces
    }
    /// Momentum-exchange force of the last step on each edge of object `k` (PSM shares and
    /// links attributed to the edge nearest to the cell centre).
    pub fn edge_forces(&self, k: usize) -> &[[f64; 2]] {
        &self.edge_forces[k]
    }
    /// Force of the last step on each bounce-back grid side (indexed by [`Side`]).
    pub fn side_forces(&self) -> [[f64; 2]; 4] {
        self.side_forces
    }

    // ------------------------------------------------------------------ diagnostics

    /// The populations of active cell (x, y) after streaming, and its solid fraction Σε (the
    /// general cell's, as summed from its shares; 0 for plain fluid, which has none).
    fn gather_with_eps(&self, x: usize, y: usize) -> Option<([f64; 9], f64)> {
        let c = y * self.cfg.nx + x;
        if self.kind[c] == kind::SOLID {
            return None;
        }
        let ctx = self.ctx();
        let gi = self.gen_index[c];
        let p = &self.plan[y];
        if gi != NONE && (gi as usize) < p.cells.len() && p.cells[gi as usize].x as usize == x {
            let gc = &p.cells[gi as usize];
            let mut q = [0.0; 9];
            ctx.gather_general(
                y,
                gc,
                &p.links[gc.links.0 as usize..gc.links.1 as usize],
                &mut q,
                None,
            );
            Some((q, gc.eps))
        } else {
            let mut q = [0.0; 9];
            for (a, qa) in q.iter_mut().enumerate() {
                let sx = x as i64 - E[a][0] as i64;
                let sy = (y as i64 - E[a][1] as i64).rem_euclid(self.cfg.ny as i64) as usize;
                *qa = self.f[self.idx(sx as usize, sy, a)].to_f64();
            }
            Some((q, self.solid_fraction(x, y)))
        }
    }

    /// Pre-collision state of cell (x, y); `None` for solid cells or out of range.
    pub fn cell_state(&self, x: usize, y: usize) -> Option<CellState> {
        if x >= self.cfg.nx || y >= self.cfg.ny {
            return None;
        }
        let (q, eps) = self.gather_with_eps(x, y)?;
        let fx = self.cfg.body_force[0] * (1.0 - eps);
        let fy = self.cfg.body_force[1] * (1.0 - eps);
        let dp: f64 = q.iter().sum();
        let (mut jx, mut jy) = (0.0, 0.0);
        for a in 0..9 {
            jx += E[a][0] as f64 * q[a];
            jy += E[a][1] as f64 * q[a];
        }
        let mut ux = 3.0 * jx + 0.5 * fx;
        let uy = 3.0 * jy + 0.5 * fy;
        if let Some(d) = self.drag_cells.get(&((y * self.cfg.nx + x) as u32)) {
            ux = (ux + 0.5 * d.k * d.v[0]) / (1.0 + 0.5 * d.k);
        }
        let mut pi = [0.0; 3];
        for a in 0..9 {
            let n = 3.0 * (q[a] - feq(a, dp, ux, uy));
            let (ex, ey) = (E[a][0] as f64, E[a][1] as f64);
            pi[0] += ex * ex * n;
            pi[1] += ex * ey * n;
            pi[2] += ey * ey * n;
        }
        let k = -(1.0 - 0.5 * self.omega);
        Some(CellState {
            dp,
            u: [ux, uy],
            stress: [k * pi[0], k * pi[1], k * pi[2]],
        })
    }

    /// Macroscopic fields of the whole grid.
    pub fn fields(&self) -> Fields {
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let n = nx * ny;
        let mut fl = Fields {
            nx,
            ny,
            dp: vec![0.0; n],
            ux: vec![0.0; n],
            uy: vec![0.0; n],
            kind: self.kind.clone(),
        };
        for y in 0..ny {
            for x in 0..nx {
                if let Some(s) = self.cell_state(x, y) {
                    let c = y * nx + x;
                    let sh = self.shares(x, y);
                    let bt: f64 = sh.iter().map(|s| s.b).sum();
                    let mut u = [(1.0 - bt) * s.u[0], (1.0 - bt) * s.u[1]];
                    for s in sh {
                        u[0] += s.b * s.v[0];
                        u[1] += s.b * s.v[1];
                    }
                    fl.dp[c] = s.dp;
                    fl.ux[c] = u[0];
                    fl.uy[c] = u[1];
                }
            }
        }
        fl
    }

    /// Starts the wall-volume books of [`Self::correct_wall_volume`]: from now on the mass
    /// the bounce-back links add to each cell is counted, and each cell's fluid fraction is
    /// remembered. Costs nothing per step (the links' rates change only with the geometry);
    /// each geometry update then walks the cells with links once.
    pub fn track_wall_volume(&mut self) {
        let phi = self.geometric_fluid_fractions();
        let n = phi.len();
        self.wall = Some(Box::new(WallVolume {
            geo: phi.clone(),
            phi,
            link: vec![0.0; n],
            rate: Vec::new(),
            step: self.step,
        }));
        self.wall_rates();
    }

    /// Volume-consistent moving walls (a geometric conservation law for the cells the faces
    /// cross). The bounce-back links of a moving wall add 2 w_α ρ0 c_α·v to the cell per step;
    /// summed over a flat wall that is exactly the volume the wall sweeps, but where a wall
    /// crosses a cell obliquely, near a crack tip or where two walls share a cell, the links
    /// sample the wall velocity at a few points and their sum differs from the cell's change
    /// of fluid area. This sets, for every cell since the last call (or
    /// [`Self::track_wall_volume`]), the mass its walls gave it to exactly −p0 Δφ (φ its
    /// geometric fluid fraction 1 − Σε, p0 = 1/3): the difference from what its links added is
    /// added to the cell at rest (p_α += w_α m), or, for a solid cell, shared among its active
    /// neighbours. φ is geometric also in cells below [`Config::min_fluid_fraction`], which are
    /// solid to the fluid: a face sweeping such a cell sends its links' mass to the neighbour it
    /// bounces back into, and the books follow the swept area continuously, so a cell that
    /// crosses the threshold takes no lump of −p0 × the threshold when it opens (or closes).
    /// The links keep the momentum exchange; the mass then follows the geometry.
    /// Call it where the fluid fractions are up to date everywhere (after a full geometry
    /// update), not between partial ones.
    ///
    /// Errors ([`LbmError::InvalidParameter`]): the books were not started.
    pub fn correct_wall_volume(&mut self) -> Result<WallVolumeCorrection, LbmError> {
        if self.wall.is_none() {
            return Err(LbmError::InvalidParameter {
                name: "wall volume",
                value: 0.0,
                reason: "call track_wall_volume first",
            });
        }
        self.wall_flush();
        let mut w = self.wall.take().expect("checked above");
        let phi = w.geo.clone();
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let per = [0, 2].map(|side| matches!(self.cfg.sides[side], Bc::Periodic));
        let mut out = WallVolumeCorrection::default();
        for c in 0..nx * ny {
            let m = -P0 * (phi[c] - w.phi[c]) - w.link[c];
            w.link[c] = 0.0;
            if m == 0.0 {
                continue;
            }
            out.net += m;
            out.gross += m.abs();
            out.max = out.max.max(m.abs());
            let (x, y) = (c % nx, c / nx);
            if self.kind[c] != kind::SOLID {
                self.add_at_rest(x, y, m);
                continue;
            }
            let act: Vec<usize> = E
                .iter()
                .skip(1)
                .filter_map(|e| grid_offset([nx, ny], per, c, e[0] as i64, e[1] as i64))
                .filter(|&n| self.kind[n] != kind::SOLID)
                .collect();
            if act.is_empty() {
                out.lost += m;
                continue;
            }
            for &n in &act {
                self.add_at_rest(n % nx, n / nx, m / act.len() as f64);
            }
        }
        w.phi = phi;
        self.wall = Some(w);
        Ok(out)
    }

    /// p_α += w_α m in cell (x, y): mass m added at rest (Σ w_α c_α = 0).
    fn add_at_rest(&mut self, x: usize, y: usize, m: f64) {
        for a in 0..9 {
            let i = self.idx(x, y, a);
            self.f[i] = T::from_f64(self.f[i].to_f64() + W[a] * m);
        }
    }

    /// Geometric fluid fraction 1 − min(1, Σε) of every cell, whatever its kind: for a solid
    /// cell the objects' areas in it are evaluated (it may lie below
    /// [`Config::min_fluid_fraction`]).
    fn geometric_fluid_fractions(&self) -> Vec<f64> {
        let nx = self.cfg.nx;
        (0..nx * self.cfg.ny)
            .map(|c| match self.kind[c] {
                kind::FLUID => 1.0,
                kind::PARTIAL => (1.0 - self.solid_fraction(c % nx, c / nx)).clamp(0.0, 1.0),
                _ => {
                    let tot: f64 = self
                        .objects
                        .iter()
                        .zip(&self.col_edges)
                        .filter_map(|(obj, cols)| {
                            object_area_in_cell(obj, obj.bbox(), &cols[c % nx], c % nx, c / nx)
                        })
                        .sum();
                    1.0 - tot.min(1.0)
                }
            })
            .collect()
    }

    /// Counts the links' mass up to now ([`Self::track_wall_volume`]).
    fn wall_flush(&mut self) {
        let step = self.step;
        if let Some(w) = self.wall.as_mut() {
            let n = (step - w.step) as f64;
            if n > 0.0 {
                for &(c, r) in &w.rate {
                    w.link[c as usize] += r * n;
                }
            }
            w.step = step;
        }
    }

    /// The links' mass per step per cell, from the plan ([`Self::track_wall_volume`]).
    fn wall_rates(&mut self) {
        if self.wall.is_none() {
            return;
        }
        let nx = self.cfg.nx;
        let mut rate = Vec::new();
        for (y, row) in self.plan.iter().enumerate() {
            for gc in &row.cells {
                let ls = &row.links[gc.links.0 as usize..gc.links.1 as usize];
                if ls.is_empty() {
                    continue;
                }
                let r: f64 = ls.iter().map(link_mass).sum();
                rate.push(((y * nx + gc.x as usize) as u32, r));
            }
        }
        if let Some(w) = self.wall.as_mut() {
            w.rate = rate;
        }
    }

    /// Total fluid mass Σ δp over active cells (stored post-collision populations).
    pub fn total_mass(&self) -> f64 {
        let nx = self.cfg.nx;
        let mut s = 0.0;
        for y in 0..self.cfg.ny {
            for x in 0..nx {
                if self.kind[y * nx + x] != kind::SOLID {
                    for a in 0..9 {
                        s += self.f[self.idx(x, y, a)].to_f64();
                    }
                }
            }
        }
        s
    }

    /// Σ|p̃_α| stored in fully solid cells. Solid cells are inactive and hold no fluid, so this
    /// stays 0 (the check that the rock does not fill up, reference notes §0.4).
    pub fn fluid_in_solid_cells(&self) -> f64 {
        let nx = self.cfg.nx;
        let mut s = 0.0;
        for y in 0..self.cfg.ny {
            for x in 0..nx {
                if self.kind[y * nx + x] == kind::SOLID {
                    for a in 0..9 {
                        s += self.f[self.idx(x, y, a)].to_f64().abs();
                    }
                }
            }
        }
        s
    }

    /// Volume flux (lattice units, per depth) through the face between columns x and x+1
    /// (x = nx − 1: the periodic seam), counted from the populations that stream across it.
    pub fn flux_through_column_face(&self, x: usize) -> f64 {
        let (nx, ny) = (self.cfg.nx, self.cfg.ny);
        let per_y = matches!(self.cfg.sides[2], Bc::Periodic);
        let x1 = (x + 1) % nx;
        let mut s = 0.0;
        for y in 0..ny {
            for a in [1usize, 5, 8, 3, 6, 7] {
                let ex = E[a][0];
                let (from_x, to_x) = if ex > 0 { (x, x1) } else { (x1, x) };
                let to_y = y as i64 + E[a][1] as i64;
                let to_y = if per_y {
                    to_y.rem_euclid(ny as i64)
                } else {
                    to_y
                };
                if to_y < 0 || to_y >= ny as i64 {
                    continue;
                }
                let (cf, ct) = (y * nx + from_x, to_y as usize * nx + to_x);
                if self.kind[cf] == kind::SOLID || self.kind[ct] == kind::SOLID {
                    continue;
                }
                let mut q = self.f[self.idx(from_x, y, a)].to_f64();
                if x == nx - 1 && ex > 0 {
                    // Both directions counted in the frame of column 0: a population that
                    // crosses the seam eastwards gains w_α Δp on arrival; one that crosses
                    // westwards leaves column 0 with its own value (adding the jump to both
                    // would count w_α Δp twice per pair of directions).
                    q += W[a] * self.cfg.pressure_drop_x;
                }
                s += ex as f64 * q;
            }
        }
        3.0 * s
    }

    /// Whether object `o` contains `p` (a point inside the grid's x-range): even–odd rule
    /// with a vertical ray, which only meets the edges listed for the point's column.
    fn object_contains(&self, o: usize, p: [f64; 2]) -> bool {
        let nx = self.cfg.nx;
        if !(p[0] >= 0.0 && p[0] < nx as f64) {
            return self.objects[o].contains(p);
        }
        let obj = &self.objects[o];
        let mut inside = false;
        for &k in &self.col_edges[o][p[0] as usize] {
            let (a, b) = obj.edge(k as usize);
            if (a[0] > p[0]) != (b[0] > p[0]) {
                let y = a[1] + (p[0] - a[0]) * (b[1] - a[1]) / (b[0] - a[0]);
                if p[1] < y {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// [`Lattice::face_forces`] of every object, in object order, the objects on the current
    /// rayon pool in parallel (the same values as one call per object, whatever the thread
    /// count).
    ///
    /// Errors: those of [`Lattice::face_forces`].
    pub fn face_forces_each(&self, samples_per_cell: f64) -> Result<Vec<Vec<[f64; 2]>>, LbmError> {
        let task = self.small_task_len();
        (0..self.objects.len())
            .into_par_iter()
            .with_min_len(task)
            .with_max_len(task)
            .map(|k| self.face_forces(k, samples_per_cell))
            .collect()
    }

    /// Face traction per edge of object `k`: ∫ (−δp n + σ'·n) ds along each edge, with δp and
    /// the viscous stress σ' interpolated (bilinear over active cells, renormalised) at
    /// `samples_per_cell` points per cell length; n points from the solid into the fluid.
    /// Edges with no active cell nearby (not wetted) get zero.
    pub fn face_forces(&self, k: usize, samples_per_cell: f64) -> Result<Vec<[f64; 2]>, LbmError> {
        if k >= self.objects.len() {
            return Err(LbmError::Geometry {
                object: k,
                reason: "no such object",
            });
        }
        if !(samples_per_cell.is_finite() && samples_per_cell > 0.0) {
            return Err(LbmError::InvalidParameter {
                name: "samples_per_cell",
                value: samples_per_cell,
                reason: "must be finite and > 0",
            });
        }
        let obj = &self.objects[k];
        let (nx, ny) = (self.cfg.nx as i64, self.cfg.ny as i64);
        // a poisoned lock only means an earlier call panicked mid-way: its slots are reset
        // below before use
        let mut guard = self.face_cache.0[k % 2]
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let cache = &mut *guard;
        let n = (nx * ny) as usize;
        if cache.slot.len() != n {
            cache.slot.clear();
            cache.slot.resize(n, u32::MAX);
        }
        for &(c, _) in &cache.states {
            cache.slot[c as usize] = u32::MAX;
        }
        cache.states.clear();
        let mut out = vec![[0.0; 2]; obj.edge_count()];
        for (e, o) in out.iter_mut().enumerate() {
            let (a, b) = obj.edge(e);
            let (n, len) = obj.edge_normal(e);
            if len == 0.0 {
                continue;
            }
            let m = (len * samples_per_cell).ceil().max(1.0) as usize;
            let ds = len / m as f64;
            // only the samples that can lie in the region: t ∈ [lo, hi] from the edge's
            // crossings of the grid box (one sample of margin; the test below stays exact), so
            // the long closing edges far outside the grid cost nothing
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for (p0, d, top) in [
                (a[0], b[0] - a[0], nx as f64),
                (a[1], b[1] - a[1], ny as f64),
            ] {
                if d == 0.0 {
                    if p0 < 0.0 || p0 > top {
                        hi = -1.0;
                    }
                } else {
                    let (t0, t1) = ((0.0 - p0) / d, (top - p0) / d);
                    lo = lo.max(t0.min(t1));
                    hi = hi.min(t0.max(t1));
                }
            }
            if hi < lo {
                continue;
            }
            let mf = m as f64;
            let i_lo = ((lo * mf - 0.5).floor() - 1.0).max(0.0) as usize;
            let i_hi = (((hi * mf - 0.5).ceil() + 1.0).max(0.0) as usize).min(m - 1);
            for i in i_lo..=i_hi {
                let t = (i as f64 + 0.5) / m as f64;
                let px = a[0] + t * (b[0] - a[0]);
                let py = a[1] + t * (b[1] - a[1]);
                if px < 0.0 || py < 0.0 || px > nx as f64 || py > ny as f64 {
                    continue; // outside the region of interest
                }
                // wetted only if a point 1e-3 cell off the face on the fluid side lies in no object
                let probe = [px + 1e-3 * n[0], py + 1e-3 * n[1]];
                if (0..self.objects.len()).any(|o| self.object_contains(o, probe)) {
                    continue;
                }
                let gx = px - 0.5;
                let gy = py - 0.5;
                let (i0, j0) = (gx.floor() as i64, gy.floor() as i64);
                let (fx, fy) = (gx - i0 as f64, gy - j0 as f64);
                let add =
                    |ci: i64, cj: i64, w: f64, acc: &mut [f64; 5], cache: &mut FaceCacheData| {
                        if ci < 0 || cj < 0 || ci >= nx || cj >= ny || w <= 0.0 {
                            return;
                        }
                        let c = (cj * nx + ci) as usize;
                        let mut i = cache.slot[c];
                        if i == u32::MAX {
                            let st = self.cell_state(ci as usize, cj as usize);
                            i = cache.states.len() as u32;
                            cache.states.push((c as u32, st));
                            cache.slot[c] = i;
                        }
                        if let Some(s) = cache.states[i as usize].1 {
                            acc[4] += w;
                            acc[0] += w * s.dp;
                            acc[1] += w * s.stress[0];
                            acc[2] += w * s.stress[1];
                            acc[3] += w * s.stress[2];
                        }
                    };
                let mut acc = [0.0; 5];
                add(i0, j0, (1.0 - fx) * (1.0 - fy), &mut acc, cache);
                add(i0 + 1, j0, fx * (1.0 - fy), &mut acc, cache);
                add(i0, j0 + 1, (1.0 - fx) * fy, &mut acc, cache);
                add(i0 + 1, j0 + 1, fx * fy, &mut acc, cache);
                if acc[4] < 1e-9 {
                    // fall back to the active cells of the 3x3 block around the point
                    acc = [0.0; 5];
                    let (ci, cj) = (px.floor() as i64, py.floor() as i64);
                    for dj in -1..=1 {
                        for di in -1..=1 {
                            add(ci + di, cj + dj, 1.0, &mut acc, cache);
                        }
                    }
                }
                let wsum = acc[4];
                if wsum < 1e-9 {
                    continue;
                }
                let dp = acc[0] / wsum;
                let (sxx, sxy, syy) = (acc[1] / wsum, acc[2] / wsum, acc[3] / wsum);
                o[0] += (-dp * n[0] + sxx * n[0] + sxy * n[1]) * ds;
                o[1] += (-dp * n[1] + sxy * n[0] + syy * n[1]) * ds;
            }
        }
        Ok(out)
    }

    /// Mach number, pressure excursion and warnings of the current state.
    pub fn summary(&self, limits: &Limits) -> Result<RunSummary, LbmError> {
        let f = self.fields();
        let mut umax: f64 = 0.0;
        let mut dmax: f64 = 0.0;
        for c in 0..f.dp.len() {
            if f.kind[c] == kind::SOLID {
                continue;
            }
            let u = (f.ux[c] * f.ux[c] + f.uy[c] * f.uy[c]).sqrt();
            umax = if u.is_nan() { f64::NAN } else { umax.max(u) };
            dmax = if f.dp[c].is_nan() {
                f64::NAN
            } else {
                dmax.max(f.dp[c].abs())
            };
        }
        let limits = check_limits(umax * 3f64.sqrt(), dmax / P0, self.cfg.tau, limits)?;
        let (a, p) = self.cell_counts();
        Ok(RunSummary {
            step: self.step,
            active_cells: a,
            partial_cells: p,
            limits,
        })
    }
}

struct Ctx<'a, T: Real> {
    src: &'a [T],
    nx: usize,
    ny: usize,
    omega: f64,
    omega_m: f64,
    trt: bool,
    force: [f64; 2],
    has_force: bool,
    dpx: f64,
    sides: &'a [Bc; 4],
    op: SolidOperator,
}

impl<'a, T: Real> Ctx<'a, T> {
    /// The read-only kernel context from the source distributions and the configuration.
    fn new(src: &'a [T], cfg: &'a Config, omega: f64, omega_m: f64) -> Self {
        Ctx {
            src,
            nx: cfg.nx,
            ny: cfg.ny,
            omega,
            omega_m,
            trt: matches!(cfg.collision, Collision::Trt { .. }),
            force: cfg.body_force,
            has_force: cfg.body_force != [0.0, 0.0],
            dpx: cfg.pressure_drop_x,
            sides: &cfg.sides,
            op: cfg.operator,
        }
    }
}

#[inline(always)]
fn collide_fluid(
    f: &[f64; 9],
    ux: f64,
    uy: f64,
    dp: f64,
    om: f64,
    om_m: f64,
    trt: bool,
) -> ([f64; 9], [f64; 9]) {
    // returns (feq, Ω_fluid) with Ω_fluid the relaxation increment to subtract
    let base = dp - 0.5 * (ux * ux + uy * uy);
    let w1 = 1.0 / 9.0;
    let w5 = 1.0 / 36.0;
    let u5 = ux + uy;
    let u6 = uy - ux;
    let fe = [
        4.0 / 9.0 * base,
        w1 * (base + ux + 1.5 * ux * ux),
        w1 * (base + uy + 1.5 * uy * uy),
        w1 * (base - ux + 1.5 * ux * ux),
        w1 * (base - uy + 1.5 * uy * uy),
        w5 * (base + u5 + 1.5 * u5 * u5),
        w5 * (base + u6 + 1.5 * u6 * u6),
        w5 * (base - u5 + 1.5 * u5 * u5),
        w5 * (base - u6 + 1.5 * u6 * u6),
    ];
    let mut om_f = [0.0; 9];
    if trt {
        let n: [f64; 9] = std::array::from_fn(|a| f[a] - fe[a]);
        for a in 0..9 {
            let b = OPP[a];
            om_f[a] = om * 0.5 * (n[a] + n[b]) + om_m * 0.5 * (n[a] - n[b]);
        }
    } else {
        for a in 0..9 {
            om_f[a] = om * (f[a] - fe[a]);
        }
    }
    (fe, om_f)
}

#[inline(always)]
fn guo(ux: f64, uy: f64, fx: f64, fy: f64, om: f64, om_m: f64, out: &mut [f64; 9]) {
    let mut s = [0.0; 9];
    for a in 0..9 {
        let (ex, ey) = (E[a][0] as f64, E[a][1] as f64);
        let eu = ex * ux + ey * uy;
        let ef = ex * fx + ey * fy;
        s[a] = W[a] * ((ex - ux) * fx + (ey - uy) * fy + 3.0 * eu * ef);
    }
    for a in 0..9 {
        let b = OPP[a];
        out[a] += (1.0 - 0.5 * om) * 0.5 * (s[a] + s[b]) + (1.0 - 0.5 * om_m) * 0.5 * (s[a] - s[b]);
    }
}

/// Collision of a general (non-fast-path) cell from its gathered populations `q`: fluid
/// collision weighted by 1 − ΣB, the solid operator of each share (its momentum-exchange
/// force written to `psm_forces`), Guo forcing with the body force weighted by the fluid
/// fraction 1 − ε plus the gap drag F_d = −k (u − v̄) if `drag` = Some((k, v̄)), with u
/// taken semi-implicitly, u = (u* + k v̄/2)/(1 + k/2), u* = 3 j + F_body/2. Returns the
/// post-collision populations (without sources), u, and the drag's reaction on the walls
/// −F_d (1 − ΣB ω_o/2) (the momentum the drag takes from the fluid). Shared by the kernel and the gap closure's column model, so that the closure is
/// calibrated on exactly the operator that runs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn collide_general(
    q: &[f64; 9],
    eps: f64,
    psm: &[SolidShare],
    body: [f64; 2],
    has_force: bool,
    drag: Option<(f64, [f64; 2])>,
    om: f64,
    om_m: f64,
    trt: bool,
    op: SolidOperator,
    psm_forces: &mut [[f64; 2]],
) -> ([f64; 9], [f64; 2], [f64; 2]) {
    let dp: f64 = q.iter().sum();
    let jx = q[1] - q[3] + q[5] - q[6] - q[7] + q[8];
    let jy = q[2] - q[4] + q[5] + q[6] - q[7] - q[8];
    let wf = 1.0 - eps;
    let (mut fx, fy) = (body[0] * wf, body[1] * wf);
    let mut ux = 3.0 * jx + 0.5 * fx;
    let uy = 3.0 * jy + 0.5 * fy;
    let mut react = [0.0; 2];
    if let Some((k, v)) = drag {
        // along the gap (x) only: the friction the cubic law needs acts on the gap flux
        let s = 1.0 / (1.0 + 0.5 * k);
        ux = (ux + 0.5 * k * v[0]) * s;
        let dx = -k * (ux - v[0]);
        fx += dx;
        react = [-dx, 0.0];
    }
    let (fe, omf) = collide_fluid(q, ux, uy, dp, om, om_m, trt);
    let bt: f64 = psm.iter().map(|s| s.b).sum();
    // momentum the force actually gives the fluid: the Guo term adds (1 − ω_o/2) F and the
    // fluid collision, weighted by 1 − ΣB, relaxes the F/2 in u: F (1 − ΣB ω_o/2), ω_o the
    // rate of the odd moments (the part the solid operator takes is in its own force)
    react[0] *= 1.0 - 0.5 * bt * if trt { om_m } else { om };
    let mut post: [f64; 9] = std::array::from_fn(|a| q[a] - (1.0 - bt) * omf[a]);
    for (k, s) in psm.iter().enumerate() {
        let mut om_s = [0.0; 9];
        for a in 0..9 {
            let b = OPP[a];
            om_s[a] = match op {
                SolidOperator::NobleTorczynski => {
                    (q[b] - fe[b]) - (q[a] - feq(a, dp, s.v[0], s.v[1]))
                }
                SolidOperator::SolidFrame => {
                    (q[b] - feq(b, dp, s.v[0], s.v[1])) - (q[a] - feq(a, dp, s.v[0], s.v[1]))
                }
                SolidOperator::SeedPrinted => q[b] - q[a] + feq(b, dp, s.v[0], s.v[1]) - fe[b],
            };
        }
        let (mut mx, mut my) = (0.0, 0.0);
        for a in 0..9 {
            post[a] += s.b * om_s[a];
            mx += E[a][0] as f64 * om_s[a];
            my += E[a][1] as f64 * om_s[a];
        }
        psm_forces[k] = [-3.0 * s.b * mx, -3.0 * s.b * my];
    }
    if has_force || drag.is_some() {
        guo(ux, uy, fx, fy, om, om_m, &mut post);
    }
    (post, [ux, uy], react)
}

impl<T: Real> Ctx<'_, T> {
    fn row(&self, y: usize, drow: &mut [T], p: &mut RowPlan) {
        let mut bad = false;
        #[cfg(target_arch = "x86_64")]
        let wide = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let wide = false;
        for &(x0, x1) in &p.runs {
            let (x0, x1) = (x0 as usize, x1 as usize);
            bad |= if wide {
                self.runs_wide(y, x0, x1, drow)
            } else {
                self.runs_base(y, x0, x1, drow)
            };
        }
        let RowPlan {
            cells,
            psm,
            links,
            drags,
            forces,
            ..
        } = p;
        let np = psm.len();
        for gc in cells.iter() {
            let ok = self.general(
                y,
                gc,
                &psm[gc.psm.0 as usize..gc.psm.1 as usize],
                &links[gc.links.0 as usize..gc.links.1 as usize],
                drags,
                drow,
                forces,
                np,
            );
            bad |= !ok;
        }
        p.bad = bad;
    }

    /// Plain-fluid run with the build's baseline instruction set.
    #[inline(always)]
    fn runs_base(&self, y: usize, x0: usize, x1: usize, drow: &mut [T]) -> bool {
        match (self.has_force, self.trt) {
            (false, false) => self.fast_run::<false, false>(y, x0, x1, drow),
            (true, false) => self.fast_run::<true, false>(y, x0, x1, drow),
            (false, true) => self.fast_run::<false, true>(y, x0, x1, drow),
            (true, true) => self.fast_run::<true, true>(y, x0, x1, drow),
        }
    }

    /// Plain-fluid run compiled for AVX2 (4 f64 lanes instead of SSE2's 2). Only the
    /// instruction set differs: Rust never contracts a·b + c into an FMA, so every operation
    /// and its rounding is the same as in [`Self::runs_base`] and results are bit-identical.
    #[cfg(target_arch = "x86_64")]
    fn runs_wide(&self, y: usize, x0: usize, x1: usize, drow: &mut [T]) -> bool {
        #[target_feature(enable = "avx2")]
        fn go<T: Real>(c: &Ctx<'_, T>, y: usize, x0: usize, x1: usize, drow: &mut [T]) -> bool {
            c.runs_base(y, x0, x1, drow)
        }
        // SAFETY: only called after `is_x86_feature_detected!("avx2")` returned true.
        unsafe { go(self, y, x0, x1, drow) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    fn runs_wide(&self, y: usize, x0: usize, x1: usize, drow: &mut [T]) -> bool {
        self.runs_base(y, x0, x1, drow)
    }

    /// Plain-fluid run \[x0, x1) of row y: fused pull stream + collide. Every direction is
    /// one contiguous source slice (the row above/below, shifted by −e_x) and one contiguous
    /// destination slice, all of the run's length, so the loop has no index arithmetic, no
    /// bounds checks and no branches; the only cross-cell state is an OR of "non-finite"
    /// flags (an integer reduction), which leaves LLVM free to vectorise. The per-cell
    /// floating-point operations and their order are those of [`collide_fluid`].
    /// Returns `true` if a non-finite value was written.
    #[inline(always)]
    fn fast_run<const FORCE: bool, const TRT: bool>(
        &self,
        y: usize,
        x0: usize,
        x1: usize,
        drow: &mut [T],
    ) -> bool {
        let nx = self.nx;
        let ny = self.ny;
        let n = x1 - x0;
        let src = |a: usize| -> &[T] {
            let ys = (y as i64 - E[a][1] as i64).rem_euclid(ny as i64) as usize;
            let st = ((ys * 9 + a) * nx + x0) as i64 - E[a][0] as i64;
            &self.src[st as usize..st as usize + n]
        };
        let (s0, s1, s2, s3, s4, s5, s6, s7, s8) = (
            src(0),
            src(1),
            src(2),
            src(3),
            src(4),
            src(5),
            src(6),
            src(7),
            src(8),
        );
        let mut it = drow.chunks_exact_mut(nx);
        let mut nd = || -> &mut [T] { &mut it.next().expect("row has 9 direction blocks")[x0..x1] };
        let (d0, d1, d2, d3, d4, d5, d6, d7, d8) =
            (nd(), nd(), nd(), nd(), nd(), nd(), nd(), nd(), nd());
        let (om, om_m) = (self.omega, self.omega_m);
        let (fx, fy) = (self.force[0], self.force[1]);
        let mut bad = false;
        // all 18 slices have length n: the compiler drops every bounds check in the loop
        let (s0, s1, s2, s3, s4, s5, s6, s7, s8) = (
            &s0[..n],
            &s1[..n],
            &s2[..n],
            &s3[..n],
            &s4[..n],
            &s5[..n],
            &s6[..n],
            &s7[..n],
            &s8[..n],
        );
        let (d0, d1, d2, d3, d4, d5, d6, d7, d8) = (
            &mut d0[..n],
            &mut d1[..n],
            &mut d2[..n],
            &mut d3[..n],
            &mut d4[..n],
            &mut d5[..n],
            &mut d6[..n],
            &mut d7[..n],
            &mut d8[..n],
        );
        for i in 0..n {
            let f = [
                s0[i].to_f64(),
                s1[i].to_f64(),
                s2[i].to_f64(),
                s3[i].to_f64(),
                s4[i].to_f64(),
                s5[i].to_f64(),
                s6[i].to_f64(),
                s7[i].to_f64(),
                s8[i].to_f64(),
            ];
            let dp = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
            let jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
            let jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
            let (ux, uy) = if FORCE {
                (3.0 * jx + 0.5 * fx, 3.0 * jy + 0.5 * fy)
            } else {
                (3.0 * jx, 3.0 * jy)
            };
            let (_, omf) = collide_fluid(&f, ux, uy, dp, om, om_m, TRT);
            let mut post: [f64; 9] = std::array::from_fn(|a| f[a] - omf[a]);
            if FORCE {
                guo(ux, uy, fx, fy, om, om_m, &mut post);
            }
            // a non-finite output makes this sum non-finite; OR-ing booleans is an integer
            // reduction (an f64 running sum would serialise the loop)
            let sum = post[0]
                + post[1]
                + post[2]
                + post[3]
                + post[4]
                + post[5]
                + post[6]
                + post[7]
                + post[8];
            bad |= !sum.is_finite();
            d0[i] = T::from_f64(post[0]);
            d1[i] = T::from_f64(post[1]);
            d2[i] = T::from_f64(post[2]);
            d3[i] = T::from_f64(post[3]);
            d4[i] = T::from_f64(post[4]);
            d5[i] = T::from_f64(post[5]);
            d6[i] = T::from_f64(post[6]);
            d7[i] = T::from_f64(post[7]);
            d8[i] = T::from_f64(post[8]);
        }
        bad
    }

    /// Gathers the pre-collision populations of a general cell; writes link forces if asked.
    fn gather_general(
        &self,
        y: usize,
        gc: &GenCell,
        links: &[Link],
        q: &mut [f64; 9],
        mut lf: Option<&mut [[f64; 2]]>,
    ) {
        let nx = self.nx;
        let x = gc.x as usize;
        let own = |a: usize| self.src[(y * 9 + a) * nx + x].to_f64();
        let mut unknown = 0u16;
        for a in 0..9 {
            let s = gc.src[a];
            if s == UNKNOWN {
                unknown |= 1 << a;
            } else if s != BOUNCE {
                q[a] = self.src[s].to_f64() + gc.jump[a] as f64 * W[a] * self.dpx;
            }
        }
        for (k, l) in links.iter().enumerate() {
            let a = l.dir as usize;
            let (ex, ey) = (E[a][0] as f64, E[a][1] as f64);
            let qs = own(OPP[a]);
            q[a] = qs + link_mass(l);
            if let Some(lf) = lf.as_deref_mut() {
                let m = -3.0 * (qs + q[a]);
                lf[k] = [m * ex, m * ey];
            }
        }
        if gc.zh != 0 {
            let side = gc.zh as usize - 1;
            let nv = normal(side);
            let (mut sp, mut so) = (0.0, 0.0);
            for a in 0..9 {
                let en = E[a][0] * nv[0] + E[a][1] * nv[1];
                if en == 0 {
                    sp += q[a];
                } else if en < 0 {
                    so += q[a];
                }
            }
            let (u, un) = match &self.sides[side] {
                Bc::Pressure { dp } => {
                    let un = 3.0 * (dp - sp - 2.0 * so);
                    ([un * nv[0] as f64, un * nv[1] as f64], un)
                }
                Bc::Velocity { profile } => {
                    let along = if side < 2 { y } else { x };
                    let u = if profile.len() == 1 {
                        profile[0]
                    } else {
                        profile[along]
                    };
                    (u, u[0] * nv[0] as f64 + u[1] * nv[1] as f64)
                }
                _ => ([0.0; 2], 0.0),
            };
            for a in 1..9 {
                if unknown & (1 << a) == 0 {
                    continue;
                }
                let en = E[a][0] * nv[0] + E[a][1] * nv[1];
                if en != 1 {
                    continue;
                }
                let t = [E[a][0] - nv[0], E[a][1] - nv[1]];
                if t == [0, 0] {
                    q[a] = q[OPP[a]] + 2.0 / 9.0 * un;
                } else {
                    let ut = u[0] * t[0] as f64 + u[1] * t[1] as f64;
                    let tp = dir_of(t[0], t[1]);
                    let tm = dir_of(-t[0], -t[1]);
                    q[a] = q[OPP[a]] + un / 18.0 + ut / 6.0 - 0.5 * (q[tp] - q[tm]);
                }
                unknown &= !(1 << a);
            }
        }
        if unknown != 0 {
            for a in 1..9 {
                if unknown & (1 << a) != 0 {
                    q[a] = own(OPP[a]);
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn general(
        &self,
        y: usize,
        gc: &GenCell,
        psm: &[SolidShare],
        links: &[Link],
        drags: &[DragCell],
        drow: &mut [T],
        forces: &mut [[f64; 2]],
        np: usize,
    ) -> bool {
        let nx = self.nx;
        let x = gc.x as usize;
        let mut q = [0.0; 9];
        // link force slots start at np + links.0 (row-level link index)
        let l0 = np + gc.links.0 as usize;
        self.gather_general(
            y,
            gc,
            links,
            &mut q,
            Some(&mut forces[l0..l0 + links.len()]),
        );
        let (drag, om_m, trt) = if gc.drag != NONE {
            let d = &drags[gc.drag as usize];
            (Some((d.k, d.v)), d.omega_m, d.trt)
        } else {
            (None, self.omega_m, self.trt)
        };
        let (mut post, u, react) = collide_general(
            &q,
            gc.eps,
            psm,
            self.force,
            self.has_force,
            drag,
            self.omega,
            om_m,
            trt,
            self.op,
            &mut forces[gc.psm.0 as usize..gc.psm.1 as usize],
        );
        let (ux, uy) = (u[0], u[1]);
        if gc.drag != NONE {
            // drag slots follow the psm and link slots of the row
            forces[forces.len() - drags.len() + gc.drag as usize] = react;
        }
        if gc.source != 0.0 {
            for a in 0..9 {
                post[a] += W[a] * P0 * gc.source;
            }
        }
        let mut sum = 0.0;
        for a in 0..9 {
            drow[a * nx + x] = T::from_f64(post[a]);
            sum += post[a];
        }
        sum.is_finite() && ux.is_finite() && uy.is_finite()
    }
}
