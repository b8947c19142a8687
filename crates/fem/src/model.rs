//! The explicit dynamic model: state, loads, conditions, insertion, energies.

use std::collections::BTreeMap;

use hydrofrac_topo::{FacetId, FacetKind, Mesh, NodeId};
use rayon::prelude::*;

use crate::cohesive::{self, CohesiveLaw};
use crate::element;
use crate::error::{FemError, finite, length, non_negative, positive};
use crate::kernel::{Geometry, Simd, TileKernel, TileRun, append_tile_runs};
use crate::material::ElasticMaterial;
use crate::strength::StrengthField;
use crate::timestep::{LambdaEstimate, lanczos_max};

/// Elements per parallel work unit (fixed, so results never depend on the thread count).
const CHUNK: usize = 2048;

/// Nodes per tile of the fused internal-force kernel. Any tile size gives bit-identical forces
/// (each node sums its element contributions in ascending element order); this one keeps a
/// tile's forces (256 KiB) and displacement window in L2.
const TILE: usize = 16384;

/// Default of [`Model::set_min_items_per_task`] (bulk elements).
pub const DEFAULT_MIN_ITEMS_PER_TASK: usize = 16_384;

/// A cohesive element or an insertion candidate counts as this many bulk elements in
/// [`Model::set_min_items_per_task`] (an estimate, not a measurement: a law with its powers,
/// or two element stresses and a criterion, against one element force of a few ns): by
/// default 1024 of them per task.
const COSTLY_ITEM_WEIGHT: usize = 16;

/// The fused kernel is used while it recomputes at most this many times the element count
/// (elements shared by two tiles are computed by both); beyond, the two-pass kernel is used.
const MAX_TILE_REDUNDANCY: f64 = 1.5;

/// A displacement component.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// x component.
    X,
    /// y component.
    Y,
}

/// Net nodal forces `f_ext − f_int − f_coh`, node by node (the explicit step's right-hand side;
/// the three arrays are the same length, two entries per node).
fn net_nodal_forces<'a>(
    f_ext: &'a [f64],
    f_int: &'a [f64],
    f_coh: &'a [f64],
) -> impl Iterator<Item = [f64; 2]> + 'a {
    debug_assert!(f_int.len() == f_ext.len() && f_coh.len() == f_ext.len());
    f_ext
        .as_chunks::<2>()
        .0
        .iter()
        .zip(f_int.as_chunks::<2>().0)
        .zip(f_coh.as_chunks::<2>().0)
        .map(|((e, i), c)| [e[0] - i[0] - c[0], e[1] - i[1] - c[1]])
}

/// A Dirichlet condition on one degree of freedom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// No condition.
    Free,
    /// Zero velocity (fixed, roller or symmetry component).
    Fixed,
    /// Prescribed velocity (m/s), multiplied by the ramp of [`Model::set_velocity_ramp`].
    Velocity(f64),
}

/// One face of a facet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// The face of the minus element (`facet_elements(f)[0]`).
    Minus,
    /// The face of the plus element (only on cut or cohesive facets).
    Plus,
}

/// The extrinsic insertion criterion, evaluated on the facet traction t = σ̄ n where σ̄ is the
/// mean stress of the two neighbouring elements and n the facet normal (t_n = t·n, t_s = t·τ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InsertionCriterion {
    /// Akantu: √(⟨t_n⟩² + (t_s/β)²) ≥ σ_f.
    Effective {
        /// Shear weight β > 0.
        beta: f64,
    },
    /// The seed paper: t_n ≥ σ_f or |t_s| ≥ τ_f.
    Separate,
}

/// Settings of extrinsic insertion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtrinsicOptions {
    /// The criterion.
    pub criterion: InsertionCriterion,
    /// Facets are checked every `check_every` steps (≥ 1).
    pub check_every: u32,
    /// Per-facet strengths.
    pub strengths: StrengthField,
}

/// Energies (J, per model thickness) at the current time.
///
/// Balance: `kinetic + strain + cohesive_work + damping − external_work − initial = residual`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// ½ vᵀMv with full-step (velocity-Verlet) velocities.
    pub kinetic: f64,
    /// ∫ (σ₀:ε + ½ ε:D:ε) dA t.
    pub strain: f64,
    /// Work done on the cohesive elements, Σ w ½ (Δ′−Δ)·(T′+T) (stored + dissipated).
    pub cohesive_work: f64,
    /// Reversible energy stored in cohesive elements (law bookkeeping).
    pub cohesive_reversible: f64,
    /// Dissipated energy by the laws' own bookkeeping.
    pub cohesive_dissipated: f64,
    /// Energy removed by damping (mass-proportional, absorbing boundaries, kinetic damping).
    pub damping: f64,
    /// Work of external forces and reactions, Σ ½ Δu·(G_n + G_{n+1}).
    pub external_work: f64,
    /// kinetic + strain at the start.
    pub initial: f64,
    /// ½ v_{n+½}ᵀ M v_{n+½} + ½ u_nᵀ K u_{n+1} + f₀·(u_n+u_{n+1})/2: the energy central differences
    /// conserve exactly for an undamped, unloaded, cohesive-free linear model.
    pub staggered: f64,
    /// The balance residual (J).
    pub residual: f64,
}

impl Energies {
    /// |residual| / max(|external_work|, kinetic + strain, initial).
    pub fn relative_residual(&self) -> f64 {
        let scale = self
            .external_work
            .abs()
            .max(self.kinetic + self.strain)
            .max(self.initial.abs());
        if scale > 0.0 {
            self.residual.abs() / scale
        } else {
            0.0
        }
    }
}

/// The stable step of the current model.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeStepInfo {
    /// 2/√λ̂ with λ̂ ≥ λ_max(M⁻¹K) estimated (s): the largest step `step_with` accepts.
    pub limit: f64,
    /// safety × limit (s): the step `step()` takes.
    pub automatic: f64,
    /// The eigenvalue estimate behind it.
    pub estimate: LambdaEstimate,
}

/// Outcome of mass scaling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassScaling {
    /// Elements whose density was increased.
    pub scaled_elements: usize,
    /// (scaled mass − physical mass) / physical mass.
    pub added_mass_fraction: f64,
}

/// Outcome of a relaxation to rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxReport {
    /// Steps taken.
    pub steps: u64,
    /// Final ‖f_ext − f_int − f_coh‖ over free dofs ÷ ‖f_ext‖.
    pub residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

#[derive(Clone, Copy, Debug)]
struct CohesiveSlot<S> {
    nodes: [u32; 4],
    weight: f64,
    states: [S; 2],
    open: [[f64; 2]; 2],
    trac: [[f64; 2]; 2],
}

#[derive(Clone, Copy, Debug)]
struct Candidate {
    facet: FacetId,
    elems: [u32; 2],
    n: [f64; 2],
    t: [f64; 2],
}

/// The explicit dynamic model on a [`Mesh`] with one elastic material and one cohesive law `L`.
///
/// State lives in flat arrays of length 2·nodes (x, y interleaved); see the crate docs.
pub struct Model<L: CohesiveLaw> {
    mesh: Mesh,
    material: ElasticMaterial,
    d: (f64, f64, f64),
    law: L,
    safety: f64,
    check_dt: bool,
    /// fewest elements, cohesive elements or candidates one parallel task takes
    min_items_per_task: usize,
    // nodal
    x0: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    f_int: Vec<f64>,
    f_coh: Vec<f64>,
    f_ext: Vec<f64>,
    f_user: Vec<f64>,
    f0: Vec<f64>,
    g_prev: Vec<f64>,
    /// per-step work arrays of `advance` (half-step velocity, previous displacement, previous
    /// damping force, new external force), kept to avoid four allocations per step
    step_bufs: [Vec<f64>; 4],
    mass: Vec<f64>,
    cons: Vec<Constraint>,
    /// derived from `cons` for the step's passes: per dof whether it is free, and the list of
    /// the constrained dofs (ascending); rebuilt when `cons_index_valid` is false
    cons_free: Vec<bool>,
    cons_list: Vec<u32>,
    cons_index_valid: bool,
    // elements
    conn: Vec<[u32; 3]>,
    geo: Geometry,
    rho_factor: Vec<f64>,
    /// max over the bulk elements of λ_max(M_e⁻¹K_e): fixed by the geometry, the material and
    /// the mass scaling (not by insertions), so computed once (a 6×6 eigen-solve per element)
    bulk_lambda: std::sync::OnceLock<f64>,
    s0: Option<Vec<[f64; 3]>>,
    felem: Vec<[f64; 6]>,
    gptr: Vec<u32>,
    gidx: Vec<u32>,
    // fused kernel: per node tile, ascending runs [start, end) of the elements incident to it,
    // flagged interior where all their nodes lie in the tile (set from `conn` in `build_tiles`,
    // which runs whenever `conn` changes: the kernel's safety rests on it)
    tile_ptr: Vec<u32>,
    tile_runs: Vec<TileRun>,
    tile_elements: usize,
    // cohesive
    coh: Vec<CohesiveSlot<L::State>>,
    laws: Vec<L>,
    // loads
    pressures: BTreeMap<FacetId, f64>,
    tractions: BTreeMap<(FacetId, Side), [f64; 2]>,
    body: [f64; 2],
    mass_damping: f64,
    absorbing_facets: Vec<FacetId>,
    absorb: Vec<(u32, [f64; 3])>,
    velocity_ramp: f64,
    // time and bookkeeping
    last_dt: f64,
    time: f64,
    steps: u64,
    energies: Energies,
    dt_cache: Option<TimeStepInfo>,
    ritz: Option<Vec<f64>>,
    extrinsic: Option<ExtrinsicOptions>,
    candidates: Option<Vec<Candidate>>,
    inserted_total: usize,
    /// A step begun by [`Model::begin_step`] and not yet finished.
    pending: Option<PendingStep<L>>,
}

/// What [`Model::begin_step`] leaves for [`Model::finish_step`]: the step size and the facets
/// the insertion check found at the new displacement (inserted once the bulk forces there are
/// known, as in one undivided step).
#[derive(Debug, Clone)]
struct PendingStep<L: CohesiveLaw> {
    dt: f64,
    insert: Vec<(FacetId, L::State, [f64; 2], L)>,
}

fn dof(node: usize, d: Dof) -> usize {
    2 * node + if d == Dof::X { 0 } else { 1 }
}

impl<L: CohesiveLaw> Model<L> {
    /// Builds a model at rest on `mesh` (which may already hold cohesive elements: they start from
    /// the law's initial state) with `material` and the cohesive law `law`.
    ///
    /// Errors: a degenerate element (area ≤ 1e-12 × the squared mean edge length).
    pub fn new(mesh: Mesh, material: ElasticMaterial, law: L) -> Result<Self, FemError> {
        let mut m = Model {
            mesh,
            d: material.d_constants(),
            material,
            law,
            safety: 0.9,
            check_dt: true,
            min_items_per_task: DEFAULT_MIN_ITEMS_PER_TASK,
            x0: vec![],
            u: vec![],
            v: vec![],
            f_int: vec![],
            f_coh: vec![],
            f_ext: vec![],
            f_user: vec![],
            f0: vec![],
            g_prev: vec![],
            step_bufs: Default::default(),
            pending: None,
            mass: vec![],
            cons: vec![],
            cons_free: vec![],
            cons_list: vec![],
            cons_index_valid: false,
            conn: vec![],
            geo: Geometry::default(),
            rho_factor: vec![],
            bulk_lambda: std::sync::OnceLock::new(),
            s0: None,
            felem: vec![],
            gptr: vec![],
            gidx: vec![],
            tile_ptr: vec![],
            tile_runs: vec![],
            tile_elements: 0,
            coh: vec![],
            laws: vec![],
            pressures: BTreeMap::new(),
            tractions: BTreeMap::new(),
            body: [0.0; 2],
            mass_damping: 0.0,
            last_dt: 0.0,
            absorbing_facets: vec![],
            absorb: vec![],
            velocity_ramp: 0.0,
            time: 0.0,
            steps: 0,
            energies: Energies::default(),
            dt_cache: None,
            ritz: None,
            extrinsic: None,
            candidates: None,
            inserted_total: 0,
        };
        let ne = m.mesh.num_elements();
        m.rho_factor = vec![1.0; ne];
        m.build_geometry()?;
        let nn = m.mesh.num_nodes();
        m.u = vec![0.0; 2 * nn];
        m.v = vec![0.0; 2 * nn];
        m.f_user = vec![0.0; 2 * nn];
        m.cons = vec![Constraint::Free; 2 * nn];
        // builds the cohesive slots, at the law's initial state
        m.sync_topology();
        m.laws = vec![m.law.clone(); m.mesh.num_cohesives()];
        m.reset_energies();
        Ok(m)
    }

    fn build_geometry(&mut self) -> Result<(), FemError> {
        let coords = self.mesh.coordinates();
        let elems = self.mesh.elements();
        let ne = elems.len();
        let mut geo = Geometry::with_capacity(ne);
        let t = self.material.thickness();
        for (e, tri) in elems.iter().enumerate() {
            let p = [
                coords[tri[0] as usize],
                coords[tri[1] as usize],
                coords[tri[2] as usize],
            ];
            let (g, area) = element::gradients(p);
            let l2 = [(0, 1), (1, 2), (2, 0)]
                .iter()
                .map(|&(i, j)| (p[i][0] - p[j][0]).powi(2) + (p[i][1] - p[j][1]).powi(2))
                .sum::<f64>()
                / 3.0;
            let min_area = 1e-12 * l2;
            if area <= min_area || !area.is_finite() {
                return Err(FemError::DegenerateElement {
                    element: e,
                    area,
                    min_area,
                });
            }
            geo.push(g, area * t);
        }
        self.geo = geo;
        self.bulk_lambda = std::sync::OnceLock::new();
        Ok(())
    }

    /// Rebuilds everything that depends on the node set / connectivity.
    fn sync_topology(&mut self) {
        let nn = self.mesh.num_nodes();
        self.x0 = self
            .mesh
            .coordinates()
            .iter()
            .flat_map(|c| [c[0], c[1]])
            .collect();
        self.conn = self.mesh.elements().to_vec();
        // gather CSR: node -> element*3+local, ascending element order
        let mut count = vec![0u32; nn + 1];
        for tri in &self.conn {
            for &n in tri {
                count[n as usize + 1] += 1;
            }
        }
        for i in 0..nn {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut idx = vec![0u32; 3 * self.conn.len()];
        for (e, tri) in self.conn.iter().enumerate() {
            for (k, &n) in tri.iter().enumerate() {
                let p = &mut fill[n as usize];
                idx[*p as usize] = (6 * e + 2 * k) as u32;
                *p += 1;
            }
        }
        self.gptr = count;
        self.gidx = idx;
        self.build_tiles();
        // lumped mass
        let rho = self.material.density();
        let mut mass = vec![0.0; nn];
        for (e, tri) in self.conn.iter().enumerate() {
            let me = rho * self.rho_factor[e] * self.geo.at(e) / 3.0;
            for &n in tri {
                mass[n as usize] += me;
            }
        }
        self.mass = mass;
        // arrays that grow with new nodes
        for a in [
            &mut self.f_int,
            &mut self.f_coh,
            &mut self.f_ext,
            &mut self.f_user,
            &mut self.g_prev,
        ] {
            a.resize(2 * nn, 0.0);
        }
        // initial-stress nodal force
        self.f0 = vec![0.0; 2 * nn];
        if let Some(s0) = &self.s0 {
            for (e, tri) in self.conn.iter().enumerate() {
                let f = element::force(&self.geo.grad(e), s0[e], self.geo.at(e));
                for (k, &n) in tri.iter().enumerate() {
                    self.f0[2 * n as usize] += f[2 * k];
                    self.f0[2 * n as usize + 1] += f[2 * k + 1];
                }
            }
        }
        // cohesive slots
        let w = 0.5 * self.material.thickness();
        let coords = self.mesh.coordinates();
        let old = std::mem::take(&mut self.coh);
        let st0 = self.law.initial_state();
        self.coh = self
            .mesh
            .cohesives()
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let nodes = [c.minus[0], c.minus[1], c.plus[0], c.plus[1]];
                let a = coords[nodes[0] as usize];
                let b = coords[nodes[1] as usize];
                let l0 = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                match old.get(i) {
                    Some(s) => CohesiveSlot {
                        nodes,
                        weight: w * l0,
                        ..*s
                    },
                    None => CohesiveSlot {
                        nodes,
                        weight: w * l0,
                        states: [st0; 2],
                        open: [[0.0; 2]; 2],
                        trac: [[0.0; 2]; 2],
                    },
                }
            })
            .collect();
        self.rebuild_absorbing();
        self.candidates = None;
        self.dt_cache = None;
    }

    /// Element runs of the fused kernel (see [`TILE`]); left empty (two-pass kernel) when the
    /// node numbering is so scattered that tiles would recompute too many elements.
    fn build_tiles(&mut self) {
        let nn = self.gptr.len() - 1;
        let ntiles = nn.div_ceil(TILE);
        let mut ptr = Vec::with_capacity(ntiles + 1);
        let mut runs: Vec<TileRun> = vec![];
        let mut total = 0usize;
        let mut els: Vec<u32> = vec![];
        ptr.push(0u32);
        let limit = (MAX_TILE_REDUNDANCY * self.conn.len() as f64) as usize;
        for t in 0..ntiles {
            let (n0, n1) = (t * TILE, ((t + 1) * TILE).min(nn));
            els.clear();
            els.extend(
                self.gidx[self.gptr[n0] as usize..self.gptr[n1] as usize]
                    .iter()
                    .map(|&k| k / 6),
            );
            els.sort_unstable();
            els.dedup();
            total += els.len();
            if total > limit || runs.len() > u32::MAX as usize / 2 {
                self.tile_ptr.clear();
                self.tile_runs.clear();
                self.tile_elements = 0;
                return;
            }
            append_tile_runs(&mut runs, &els, &self.conn, n0..n1);
            ptr.push(runs.len() as u32);
        }
        self.tile_ptr = ptr;
        self.tile_runs = runs;
        self.tile_elements = total;
    }

    /// Reference length l, unit tangent t (from the first to the second of
    /// [`Mesh::facet_nodes`]) and normal n = (t_y, −t_x) of facet `f`.
    fn facet_frame(&self, f: FacetId) -> (f64, [f64; 2], [f64; 2]) {
        let [a, b] = self.mesh.facet_nodes(f);
        let pa = self.mesh.coordinates()[a as usize];
        let pb = self.mesh.coordinates()[b as usize];
        let d = [pb[0] - pa[0], pb[1] - pa[1]];
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let t = [d[0] / l, d[1] / l];
        (l, t, [t[1], -t[0]])
    }

    fn rebuild_absorbing(&mut self) {
        let mut acc: BTreeMap<u32, [f64; 3]> = BTreeMap::new();
        let rho = self.material.density();
        let (cp, cs) = (self.material.p_wave_speed(), self.material.s_wave_speed());
        let th = self.material.thickness();
        for &f in &self.absorbing_facets {
            let [a, b] = self.mesh.facet_nodes(f);
            let (l, t, n) = self.facet_frame(f);
            let c = 0.5 * l * th * rho;
            let m = [
                c * (cp * n[0] * n[0] + cs * t[0] * t[0]),
                c * (cp * n[1] * n[1] + cs * t[1] * t[1]),
                c * (cp * n[0] * n[1] + cs * t[0] * t[1]),
            ];
            for node in [a, b] {
                let e = acc.entry(node).or_insert([0.0; 3]);
                for k in 0..3 {
                    e[k] += m[k];
                }
            }
        }
        self.absorb = acc.into_iter().collect();
    }

    // ------------------------------------------------------------------ accessors

    /// The mesh (topology changes through the model only).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    /// The material.
    pub fn material(&self) -> &ElasticMaterial {
        &self.material
    }
    /// Number of nodes (grows with insertion).
    pub fn num_nodes(&self) -> usize {
        self.mass.len()
    }
    /// Displacements u (m), x/y interleaved, length 2·nodes.
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }
    /// Velocities (m/s) at the current time.
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }
    /// Lumped nodal masses (kg per model thickness), length nodes.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
    /// Bulk internal force at the current state (N), length 2·nodes.
    pub fn internal_force(&self) -> &[f64] {
        &self.f_int
    }
    /// Cohesive internal force (N), length 2·nodes.
    pub fn cohesive_force(&self) -> &[f64] {
        &self.f_coh
    }
    /// External force at the current time (N), length 2·nodes.
    pub fn external_force(&self) -> &[f64] {
        &self.f_ext
    }
    /// Element stresses (σxx, σyy, σxy) (Pa) at the current state, initial stress included.
    pub fn element_stresses(&self) -> Vec<[f64; 3]> {
        let mut s = vec![[0.0; 3]; self.conn.len()];
        self.stresses_into(&mut s);
        s
    }
    /// Model time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The energies at the current time.
    pub fn energies(&self) -> Energies {
        // the laws' own bookkeeping is evaluated when asked for (it is not part of the
        // balance residual, and every cohesive point costs a law evaluation)
        let mut e = self.energies;
        let (mut rev, mut dis) = (0.0, 0.0);
        for (cidx, s) in self.coh.iter().enumerate() {
            for q in 0..2 {
                let r = self.laws[cidx].evaluate(&s.states[q], s.open[q][0], s.open[q][1]);
                rev += s.weight * r.reversible_energy;
                dis += s.weight * self.laws[cidx].dissipated_energy(&s.states[q]);
            }
        }
        e.cohesive_reversible = rev;
        e.cohesive_dissipated = dis;
        e
    }
    /// The Dirichlet condition of every dof.
    pub fn constraints(&self) -> &[Constraint] {
        &self.cons
    }
    /// Cohesive elements inserted extrinsically so far.
    pub fn inserted_cohesives(&self) -> usize {
        self.inserted_total
    }
    /// The cohesive law of each cohesive element (by cohesive id).
    pub fn cohesive_laws(&self) -> &[L] {
        &self.laws
    }
    /// The histories of the two integration points of cohesive element `c`.
    pub fn cohesive_states(&self, c: usize) -> Option<[L::State; 2]> {
        self.coh.get(c).map(|s| s.states)
    }
    /// Separations [(Δn, Δt); 2] (m) at the two integration points of cohesive element `c`.
    pub fn cohesive_separations(&self, c: usize) -> Option<[[f64; 2]; 2]> {
        self.coh.get(c).map(|s| s.open)
    }
    /// Tractions [(Tn, Tt); 2] (Pa) at the two integration points of cohesive element `c`.
    pub fn cohesive_tractions(&self, c: usize) -> Option<[[f64; 2]; 2]> {
        self.coh.get(c).map(|s| s.trac)
    }

    // ------------------------------------------------------------------ conditions and loads

    fn check_node(&self, node: usize) -> Result<(), FemError> {
        if node < self.num_nodes() {
            Ok(())
        } else {
            Err(FemError::IndexOutOfRange {
                what: "node",
                index: node,
                count: self.num_nodes(),
            })
        }
    }
    fn check_facet(&self, f: FacetId) -> Result<(), FemError> {
        if (f as usize) < self.mesh.num_facets() {
            Ok(())
        } else {
            Err(FemError::IndexOutOfRange {
                what: "facet",
                index: f as usize,
                count: self.mesh.num_facets(),
            })
        }
    }

    /// Sets the Dirichlet condition of one dof (copied to nodes duplicated from it later).
    pub fn set_constraint(&mut self, node: NodeId, d: Dof, c: Constraint) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        self.check_node(node as usize)?;
        if let Constraint::Velocity(v) = c {
            finite("velocity", v)?;
        }
        self.cons[dof(node as usize, d)] = c;
        self.cons_index_valid = false;
        self.dt_cache = None;
        Ok(())
    }

    /// Sets the condition of one dof on every node of a named node set (e.g. `"left"`).
    pub fn constrain_node_set(
        &mut self,
        name: &str,
        d: Dof,
        c: Constraint,
    ) -> Result<usize, FemError> {
        let nodes: Vec<NodeId> = self
            .mesh
            .node_set(name)
            .ok_or_else(|| FemError::Topology(format!("no node set named `{name}`")))?
            .to_vec();
        for &n in &nodes {
            self.set_constraint(n, d, c)?;
        }
        Ok(nodes.len())
    }

    /// Prescribed velocities reach their value linearly over `ramp_time` (s; 0 = at once).
    pub fn set_velocity_ramp(&mut self, ramp_time: f64) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        self.velocity_ramp = non_negative("ramp_time", ramp_time)?;
        Ok(())
    }

    /// Sets the nodal force (N) on `node` (a user load, kept until changed).
    pub fn set_nodal_force(&mut self, node: NodeId, f: [f64; 2]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        self.check_node(node as usize)?;
        finite("force_x", f[0])?;
        finite("force_y", f[1])?;
        self.f_user[2 * node as usize] = f[0];
        self.f_user[2 * node as usize + 1] = f[1];
        self.refresh_external();
        Ok(())
    }

    /// Replaces every nodal force by `list` (node, force in N; a node listed twice gets the
    /// sum), refreshing the external force once. All entries are checked before any is set.
    pub fn set_nodal_forces(&mut self, list: &[(NodeId, [f64; 2])]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        for &(node, f) in list {
            self.check_node(node as usize)?;
            finite("force_x", f[0])?;
            finite("force_y", f[1])?;
        }
        self.f_user.iter_mut().for_each(|x| *x = 0.0);
        for &(node, f) in list {
            self.f_user[2 * node as usize] += f[0];
            self.f_user[2 * node as usize + 1] += f[1];
        }
        self.refresh_external();
        Ok(())
    }

    /// Removes every nodal force.
    pub fn clear_nodal_forces(&mut self) {
        self.f_user.iter_mut().for_each(|x| *x = 0.0);
        self.refresh_external();
    }

    /// Sets a pressure p (Pa, positive pushes the face into its element) on a facet: on both faces of
    /// a cut or cohesive facet (a crack: this is how fluid pressure arrives), on the one face of a
    /// boundary facet. An uncut interior facet is an error. Replaces an earlier pressure there.
    pub fn set_facet_pressure(&mut self, f: FacetId, p: f64) -> Result<(), FemError> {
        self.set_facet_pressures(&[(f, p)])
    }

    /// Sets many facet pressures at once (see [`Model::set_facet_pressure`]); atomic on error.
    pub fn set_facet_pressures(&mut self, list: &[(FacetId, f64)]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        for &(f, p) in list {
            self.check_facet(f)?;
            finite("pressure", p)?;
            if self.mesh.facet_kind(f) == FacetKind::Interior {
                return Err(FemError::FacetNotLoadable { facet: f });
            }
        }
        for &(f, p) in list {
            self.pressures.insert(f, p);
        }
        self.refresh_external();
        Ok(())
    }

    /// Removes every facet pressure.
    pub fn clear_facet_pressures(&mut self) {
        self.pressures.clear();
        self.refresh_external();
    }

    /// Sets a traction vector t (Pa, global axes) on one face of a facet (force t·L·thickness,
    /// half to each node). `Side::Plus` needs a cut or cohesive facet.
    pub fn set_facet_traction(
        &mut self,
        f: FacetId,
        side: Side,
        t: [f64; 2],
    ) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        self.check_facet(f)?;
        finite("traction_x", t[0])?;
        finite("traction_y", t[1])?;
        let kind = self.mesh.facet_kind(f);
        let ok = match side {
            Side::Minus => kind != FacetKind::Interior,
            Side::Plus => matches!(kind, FacetKind::Cut | FacetKind::Cohesive(_)),
        };
        if !ok {
            return Err(FemError::FacetNotLoadable { facet: f });
        }
        self.tractions.insert((f, side), t);
        self.refresh_external();
        Ok(())
    }

    /// Removes every facet traction.
    pub fn clear_facet_tractions(&mut self) {
        self.tractions.clear();
        self.refresh_external();
    }

    /// Body acceleration g (m/s²), e.g. gravity: nodal force m_i g.
    pub fn set_body_acceleration(&mut self, g: [f64; 2]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        finite("g_x", g[0])?;
        finite("g_y", g[1])?;
        self.body = g;
        self.refresh_external();
        Ok(())
    }

    /// A uniform initial (in-situ) stress σ₀ = (σxx, σyy, σxy) (Pa, tension positive) in every
    /// element: σ = σ₀ + D ε. Resets the energy origin.
    pub fn set_initial_stress(&mut self, s0: [f64; 3]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        for (k, &s) in s0.iter().enumerate() {
            finite(["sigma0_xx", "sigma0_yy", "sigma0_xy"][k], s)?;
        }
        self.s0 = Some(vec![s0; self.conn.len()]);
        self.sync_topology();
        self.reset_energies();
        Ok(())
    }

    /// Adds, on every boundary facet, the traction σ₀ n that keeps the initial stress in
    /// equilibrium (the far-field confinement of a reservoir). Call after `set_initial_stress`.
    pub fn balance_initial_stress_on_boundary(&mut self) -> Result<(), FemError> {
        let Some(s0) = self.s0.clone() else {
            return Ok(());
        };
        for f in self.mesh.boundary_facets() {
            let e = match self.mesh.facet_elements(f)[0] {
                Some(e) => e as usize,
                None => continue,
            };
            let (_, _, n) = self.facet_frame(f);
            let s = s0[e];
            let t = [s[0] * n[0] + s[2] * n[1], s[2] * n[0] + s[1] * n[1]];
            self.tractions.insert((f, Side::Minus), t);
        }
        self.refresh_external();
        self.reset_energies();
        Ok(())
    }

    /// Mass-proportional damping C = c M (c in 1/s; critical for a mode ω at c = 2ω).
    pub fn set_mass_damping(&mut self, c: f64) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        self.mass_damping = non_negative("mass_damping", c)?;
        Ok(())
    }

    /// The mass-proportional damping coefficient c (1/s) of [`Model::set_mass_damping`].
    pub fn mass_damping(&self) -> f64 {
        self.mass_damping
    }

    /// The size of the last step taken (s; 0 before the first step).
    pub fn last_time_step(&self) -> f64 {
        self.last_dt
    }

    /// Re-applies the closing half-kick of the last step with the external loads set since it
    /// ended: on every free dof (absorbing-boundary nodes excepted),
    /// v += (Δt/2)(f_ext − `f_before`)/m ÷ (1 + cΔt/2), with `f_before` the nodal external
    /// forces ([`Model::external_force`]) read before the new loads were set, Δt = `dt` (the
    /// step size of the leapfrog: the last step's, or at a start the coming step's) and c the
    /// mass damping.
    ///
    /// Velocity Verlet kicks each step with half the old and half the new load, so a load
    /// L_n set between steps n − 1 and n acts on the positions as ½(L_{n−1} + L_n):
    /// x_{n+1} − 2x_n + x_{n−1} = Δt² M⁻¹(F(x_n) + ½L_{n−1} + ½L_n). After this call the step
    /// is the leapfrog of the new load, x_{n+1} − 2x_n + x_{n−1} = Δt² M⁻¹(F(x_n) + L_n)
    /// (undamped), which is what a partner that solves for L_n from the end-of-step positions
    /// (an implicit fluid) assumes. The kinetic-energy change is booked as external work, so
    /// the energy balance stays closed.
    ///
    /// Errors: `f_before` not of length 2 × nodes ([`FemError::Length`]); `dt` negative or not
    /// finite.
    pub fn rekick_load_change(&mut self, f_before: &[f64], dt: f64) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        non_negative("dt", dt)?;
        let n = 2 * self.num_nodes();
        length("f_before", f_before.len(), n)?;
        let h = 0.5 * dt;
        let denom = 1.0 + h * self.mass_damping;
        let mut absorbing: Vec<usize> = self.absorb.iter().map(|&(a, _)| a as usize).collect();
        absorbing.sort_unstable();
        self.refresh_constraint_index();
        let mut dk = 0.0;
        for i in 0..n {
            let df = self.f_ext[i] - f_before[i];
            // only the loaded dofs change (the crack faces): the rest is a no-op
            if df == 0.0 || !self.cons_free[i] || absorbing.binary_search(&(i / 2)).is_ok() {
                continue;
            }
            let m = self.mass[i / 2];
            let v0 = self.v[i];
            self.v[i] = v0 + h * df / (m * denom);
            dk += 0.5 * m * (self.v[i] * self.v[i] - v0 * v0);
            if let Some(g) = self.g_prev.get_mut(i) {
                *g += df;
            }
        }
        let e = &mut self.energies;
        e.external_work += dk;
        e.kinetic += dk;
        Ok(())
    }

    /// Makes boundary facets absorbing (Lysmer–Kuhlemeyer dashpots: traction −ρ c_p v_n n − ρ c_s v_t t).
    pub fn set_absorbing_boundary(&mut self, facets: &[FacetId]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        for &f in facets {
            self.check_facet(f)?;
            if self.mesh.facet_kind(f) != FacetKind::Boundary {
                return Err(FemError::FacetNotLoadable { facet: f });
            }
        }
        self.absorbing_facets = facets.to_vec();
        self.rebuild_absorbing();
        Ok(())
    }

    /// Fewest bulk elements one parallel task of the element loops takes (default
    /// [`DEFAULT_MIN_ITEMS_PER_TASK`]; 0 is taken as 1); the loops over cohesive elements and
    /// insertion candidates take 1/16 of it (each counted as 16 bulk elements). A loop over
    /// fewer items is one task: the worker that meets it runs it inline instead of waking
    /// another thread for a few microseconds of work. Results do not depend on it (every item
    /// is computed on its own and gathered in a fixed order); 1 gives the finest split, which
    /// the determinism tests use.
    pub fn set_min_items_per_task(&mut self, n: usize) {
        self.min_items_per_task = n.max(1);
    }

    /// Fewest [`CHUNK`]s of bulk elements one parallel task takes.
    fn min_chunks_per_task(&self) -> usize {
        self.min_items_per_task.div_ceil(CHUNK)
    }

    /// Fewest cohesive elements or insertion candidates one parallel task takes.
    fn min_costly_items_per_task(&self) -> usize {
        (self.min_items_per_task / COSTLY_ITEM_WEIGHT).max(1)
    }

    /// Safety factor of the automatic step (in (0, 1]; default 0.9).
    pub fn safety_factor(&self) -> f64 {
        self.safety
    }

    /// Sets the safety factor of the automatic step (in (0, 1]; default 0.9).
    pub fn set_safety_factor(&mut self, s: f64) -> Result<(), FemError> {
        if !(s > 0.0 && s <= 1.0) {
            return Err(FemError::OutOfRange {
                field: "safety",
                value: s,
                min: 0.0,
                max: 1.0,
            });
        }
        self.safety = s;
        self.dt_cache = None;
        Ok(())
    }

    /// Turns the `step_with` stability check off (verification of instability only).
    pub fn set_time_step_check(&mut self, on: bool) {
        self.check_dt = on;
    }

    /// Sets the displacement and velocity (initial conditions); resets the energy origin.
    pub fn set_state(&mut self, u: &[f64], v: &[f64]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        let n = 2 * self.num_nodes();
        length("u", u.len(), n)?;
        length("v", v.len(), n)?;
        for (&a, &b) in u.iter().zip(v) {
            finite("u", a)?;
            finite("v", b)?;
        }
        self.u.copy_from_slice(u);
        self.v.copy_from_slice(v);
        self.reset_energies();
        Ok(())
    }

    /// Allows or forbids fracture of each listed facet (e.g. to restrict insertion to a path).
    pub fn set_facets_may_fracture(
        &mut self,
        facets: &[FacetId],
        may: bool,
    ) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        for &f in facets {
            self.check_facet(f)?;
        }
        for &f in facets {
            self.mesh
                .set_facet_may_fracture(f, may)
                .map_err(|e| FemError::Topology(e.to_string()))?;
        }
        self.candidates = None;
        Ok(())
    }

    /// Enables extrinsic insertion.
    pub fn enable_extrinsic(&mut self, opts: ExtrinsicOptions) -> Result<(), FemError> {
        if opts.check_every == 0 {
            return Err(FemError::OutOfRange {
                field: "check_every",
                value: 0.0,
                min: 1.0,
                max: u32::MAX as f64,
            });
        }
        if let InsertionCriterion::Effective { beta } = opts.criterion {
            positive("beta", beta)?;
        }
        opts.strengths.validate()?;
        self.extrinsic = Some(opts);
        self.candidates = None;
        self.compute_bulk_forces();
        Ok(())
    }

    /// Inserts cohesive elements at `facets` now, starting from the law's initial (zero) history
    /// (intrinsic use). Nodal state is copied to new nodes and masses re-lumped.
    pub fn insert_cohesives(&mut self, facets: &[FacetId]) -> Result<usize, FemError> {
        self.no_step_in_progress()?;
        let st = self.law.initial_state();
        let list: Vec<(FacetId, L::State, [f64; 2], L)> = facets
            .iter()
            .map(|&f| (f, st, [0.0, 0.0], self.law.clone()))
            .collect();
        let (k, _) = self.do_insert(list)?;
        self.compute_cohesive_forces();
        self.reset_energies();
        Ok(k)
    }

    /// Cuts `facets` (traction-free pre-notch) with nodal state copied to new nodes.
    pub fn cut_facets(&mut self, facets: &[FacetId]) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        let mut sorted = facets.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        let mut new_nodes = vec![];
        for f in sorted {
            let r = self
                .mesh
                .cut_facet(f)
                .map_err(|e| FemError::Topology(e.to_string()))?;
            new_nodes.extend(r.new_nodes.iter().map(|n| (n.node, n.parent)));
        }
        self.after_insertion(&new_nodes);
        self.refresh_external();
        self.reset_energies();
        Ok(())
    }

    fn do_insert(
        &mut self,
        list: Vec<(FacetId, L::State, [f64; 2], L)>,
    ) -> Result<(usize, Vec<(NodeId, NodeId)>), FemError> {
        if list.is_empty() {
            return Ok((0, vec![]));
        }
        let mut list = list;
        list.sort_by_key(|x| x.0);
        let facets: Vec<FacetId> = list.iter().map(|x| x.0).collect();
        let before = self.mesh.num_cohesives();
        let records = self
            .mesh
            .insert_cohesives(&facets)
            .map_err(|e| FemError::Topology(e.to_string()))?;
        let mut new_nodes = vec![];
        for r in &records {
            new_nodes.extend(r.new_nodes.iter().map(|n| (n.node, n.parent)));
        }
        self.after_insertion(&new_nodes);
        // laws and states of the new cohesive elements (cohesive ids ascend with the facets)
        let by_facet: BTreeMap<FacetId, usize> =
            list.iter().enumerate().map(|(i, x)| (x.0, i)).collect();
        for c in before..self.mesh.num_cohesives() {
            let f = self.mesh.cohesives()[c].facet;
            let Some(&i) = by_facet.get(&f) else {
                self.laws.push(self.law.clone());
                continue;
            };
            let (_, st, tr, ref law) = list[i];
            self.laws.push(law.clone());
            let slot = &mut self.coh[c];
            slot.states = [st; 2];
            slot.open = [[0.0; 2]; 2];
            slot.trac = [tr; 2];
        }
        self.refresh_external();
        Ok((self.mesh.num_cohesives() - before, new_nodes))
    }

    /// Copies nodal state to new nodes, re-lumps masses, re-gathers forces.
    fn after_insertion(&mut self, new_nodes: &[(NodeId, NodeId)]) {
        let nn = self.mesh.num_nodes();
        self.u.resize(2 * nn, 0.0);
        self.v.resize(2 * nn, 0.0);
        self.cons.resize(2 * nn, Constraint::Free);
        for &(n, p) in new_nodes {
            let (n, p) = (n as usize, p as usize);
            for k in 0..2 {
                self.u[2 * n + k] = self.u[2 * p + k];
                self.v[2 * n + k] = self.v[2 * p + k];
                self.cons[2 * n + k] = self.cons[2 * p + k];
            }
        }
        self.cons_index_valid = false;
        if let Some(r) = self.ritz.as_mut() {
            r.resize(2 * nn, 0.0);
            for &(n, p) in new_nodes {
                for k in 0..2 {
                    r[2 * n as usize + k] = r[2 * p as usize + k];
                }
            }
        }
        self.sync_topology();
        // new nodes copied their parent's u: the recomputed element forces equal the old ones
        self.compute_bulk_forces();
    }

    // ------------------------------------------------------------------ forces

    /// Recomputes the bulk internal force at the current displacement — the hot loop of every
    /// step, exposed for benchmarking. Uses the fused tile kernel (each node tile computes the
    /// forces of its incident elements and sums them per node in ascending element order) when
    /// the node numbering is banded enough, else the two-pass kernel; both give bit-identical
    /// forces for any thread count.
    pub fn update_internal_force(&mut self) {
        self.compute_bulk_forces();
    }

    /// The same update through the two-pass kernel (per-element force buffer, then a parallel
    /// node-wise gather over the node→(element, local) CSR) — the reference design, kept for
    /// comparison and as the fallback; bit-identical to [`Model::update_internal_force`].
    pub fn update_internal_force_two_pass(&mut self) {
        self.bulk_forces_two_pass();
    }

    /// Whether [`Model::update_internal_force`] runs the fused tile kernel (false: two-pass).
    pub fn uses_fused_internal_force(&self) -> bool {
        !self.tile_ptr.is_empty()
    }

    /// Element evaluations per fused update ÷ element count (≥ 1: elements incident to two node
    /// tiles are computed by both); 1 for the two-pass kernel.
    pub fn internal_force_redundancy(&self) -> f64 {
        if self.uses_fused_internal_force() && !self.conn.is_empty() {
            self.tile_elements as f64 / self.conn.len() as f64
        } else {
            1.0
        }
    }

    /// Compulsory memory traffic of one [`Model::update_internal_force`] (bytes), counting each
    /// array once. Fused kernel: per element connectivity 12, gradients 48, area·thickness 8
    /// (+ initial stress 24 if set); per node displacement read 16, force write 16; per tile run
    /// 12. Two-pass kernel: see [`Model::internal_force_bytes_two_pass`].
    pub fn internal_force_bytes(&self) -> f64 {
        if !self.uses_fused_internal_force() {
            return self.internal_force_bytes_two_pass();
        }
        let ne = self.conn.len() as f64;
        let nn = self.num_nodes() as f64;
        let per_e = 12.0 + 48.0 + 8.0 + if self.s0.is_some() { 24.0 } else { 0.0 };
        ne * per_e + nn * 32.0 + size_of::<TileRun>() as f64 * self.tile_runs.len() as f64
    }

    /// Compulsory traffic of the two-pass kernel ([`Model::update_internal_force_two_pass`]):
    /// per element connectivity 12, gradients 48, area 8, element-force write 48 and read 48,
    /// gather indices 12 (+ initial stress 24 if set); per node displacement read 16, force
    /// write 16, gather pointer 4.
    pub fn internal_force_bytes_two_pass(&self) -> f64 {
        let ne = self.conn.len() as f64;
        let nn = self.num_nodes() as f64;
        let per_e = 12.0 + 48.0 + 8.0 + 96.0 + 12.0 + if self.s0.is_some() { 24.0 } else { 0.0 };
        ne * per_e + nn * (16.0 + 16.0 + 4.0)
    }

    /// The element kernels of this mesh and material at the displacement `u` (flat, x/y
    /// interleaved) with the initial stress `s0`.
    fn kernel<'a>(&'a self, u: &'a [f64], s0: Option<&'a [[f64; 3]]>) -> TileKernel<'a> {
        TileKernel {
            d: self.d,
            u: u.as_chunks::<2>().0,
            conn: &self.conn,
            geo: &self.geo,
            s0,
        }
    }

    /// Bulk internal force into `f_int` (fused kernel where available).
    fn compute_bulk_forces(&mut self) {
        if !self.uses_fused_internal_force() {
            self.bulk_forces_two_pass();
            return;
        }
        let mut f = std::mem::take(&mut self.f_int);
        let k = self.kernel(&self.u, self.s0.as_deref());
        let tile_ptr = &self.tile_ptr;
        let runs = &self.tile_runs;
        f.par_chunks_mut(2 * TILE).enumerate().for_each(|(t, ft)| {
            let ft = ft.as_chunks_mut::<2>().0;
            ft.fill([0.0; 2]);
            let runs = &runs[tile_ptr[t] as usize..tile_ptr[t + 1] as usize];
            // SAFETY: `build_tiles` flagged the interior runs from `self.conn`, which has not
            // changed since (it changes only in `sync_topology`, which rebuilds the tiles).
            unsafe { k.run_tile(runs, (t * TILE) as u32, ft, Simd::Avx512) };
        });
        self.f_int = f;
    }

    /// The two-pass kernel on `f_int` at the current displacement (see [`Model::two_pass`]).
    fn bulk_forces_two_pass(&mut self) {
        let mut fe = std::mem::take(&mut self.felem);
        let mut f = std::mem::take(&mut self.f_int);
        fe.resize(self.conn.len(), [0.0; 6]);
        self.two_pass(&self.kernel(&self.u, self.s0.as_deref()), &mut fe, &mut f);
        (self.felem, self.f_int) = (fe, f);
    }

    /// Two-pass kernel: the element forces of `k` into the per-element buffer `fe` in
    /// parallel, then a parallel per-node gather into `f` in fixed element order.
    fn two_pass(&self, k: &TileKernel<'_>, fe: &mut [[f64; 6]], f: &mut [f64]) {
        fe.par_chunks_mut(CHUNK)
            .enumerate()
            .with_min_len(self.min_chunks_per_task())
            .for_each(|(c, fc)| {
                for (i, out) in fc.iter_mut().enumerate() {
                    *out = k.force(c * CHUNK + i);
                }
            });
        gather(&self.gptr, &self.gidx, fe, f, self.min_chunks_per_task());
    }

    /// Element stresses at the current displacement into `out` (one per element), in parallel.
    fn stresses_into(&self, out: &mut [[f64; 3]]) {
        let k = self.kernel(&self.u, self.s0.as_deref());
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .with_min_len(self.min_chunks_per_task())
            .for_each(|(c, sc)| {
                for (i, s) in sc.iter_mut().enumerate() {
                    *s = k.stress(c * CHUNK + i);
                }
            });
    }

    /// Cohesive forces into `f_coh`, updating histories, separations, tractions and the work.
    fn compute_cohesive_forces(&mut self) -> f64 {
        self.f_coh.iter_mut().for_each(|x| *x = 0.0);
        if self.coh.is_empty() {
            return 0.0;
        }
        let min_len = self.min_costly_items_per_task();
        let x0 = &self.x0;
        let u = &self.u;
        let laws = &self.laws;
        let out: Vec<([[f64; 2]; 4], f64)> = self
            .coh
            .par_iter_mut()
            .enumerate()
            .with_min_len(min_len)
            .map(|(c, slot)| {
                let mut xc = [[0.0; 2]; 4];
                let mut uc = [[0.0; 2]; 4];
                for (k, &n) in slot.nodes.iter().enumerate() {
                    let n = n as usize;
                    uc[k] = [u[2 * n], u[2 * n + 1]];
                    xc[k] = [x0[2 * n] + uc[k][0], x0[2 * n + 1] + uc[k][1]];
                }
                let mut f = [[0.0; 2]; 4];
                let Some((t, n)) = cohesive::frame(&xc) else {
                    return (f, 0.0);
                };
                let mut work = 0.0;
                for q in 0..2 {
                    let (dn, dt) = cohesive::separations(&uc, t, n, q);
                    let r = laws[c].evaluate(&slot.states[q], dn, dt);
                    let (tn, tt) = (r.traction_n, r.traction_t);
                    work += slot.weight
                        * 0.5
                        * ((dn - slot.open[q][0]) * (tn + slot.trac[q][0])
                            + (dt - slot.open[q][1]) * (tt + slot.trac[q][1]));
                    slot.states[q] = r.state;
                    slot.open[q] = [dn, dt];
                    slot.trac[q] = [tn, tt];
                    cohesive::add_forces(&mut f, t, n, q, slot.weight, tn, tt);
                }
                (f, work)
            })
            .collect();
        let mut work = 0.0;
        for (slot, (f, w)) in self.coh.iter().zip(&out) {
            for (k, &n) in slot.nodes.iter().enumerate() {
                self.f_coh[2 * n as usize] += f[k][0];
                self.f_coh[2 * n as usize + 1] += f[k][1];
            }
            work += w;
        }
        work
    }

    /// The two faces (element-CCW node order) of a facet: minus then plus where they exist.
    fn faces(&self, f: FacetId) -> [Option<[NodeId; 2]>; 2] {
        let els = self.mesh.facet_elements(f);
        let kind = self.mesh.facet_kind(f);
        let mut out = [None, None];
        for s in 0..2 {
            if s == 1 && !matches!(kind, FacetKind::Cut | FacetKind::Cohesive(_)) {
                continue;
            }
            if let Some(e) = els[s] {
                let fs = self.mesh.element_facets(e);
                let en = self.mesh.element_nodes(e);
                if let Some(k) = fs.iter().position(|&x| x == f) {
                    out[s] = Some([en[k], en[(k + 1) % 3]]);
                }
            }
        }
        out
    }

    fn refresh_external(&mut self) {
        let nn = self.num_nodes();
        self.f_ext.resize(2 * nn, 0.0);
        self.f_ext.copy_from_slice(&self.f_user[..2 * nn]);
        if self.body != [0.0, 0.0] {
            for i in 0..nn {
                self.f_ext[2 * i] += self.mass[i] * self.body[0];
                self.f_ext[2 * i + 1] += self.mass[i] * self.body[1];
            }
        }
        let th = self.material.thickness();
        let coords = self.mesh.coordinates();
        let add = |fe: &mut [f64], face: [NodeId; 2], force: [f64; 2]| {
            for n in face {
                fe[2 * n as usize] += force[0];
                fe[2 * n as usize + 1] += force[1];
            }
        };
        for (&f, &p) in &self.pressures {
            for face in self.faces(f).into_iter().flatten() {
                let pa = coords[face[0] as usize];
                let pb = coords[face[1] as usize];
                // outward normal × length = (dy, −dx) for a CCW edge; force −p n L / 2 per node
                let force = [
                    -0.5 * p * th * (pb[1] - pa[1]),
                    0.5 * p * th * (pb[0] - pa[0]),
                ];
                add(&mut self.f_ext, face, force);
            }
        }
        for (&(f, side), &t) in &self.tractions {
            let idx = if side == Side::Minus { 0 } else { 1 };
            if let Some(face) = self.faces(f)[idx] {
                let pa = coords[face[0] as usize];
                let pb = coords[face[1] as usize];
                let l = ((pb[0] - pa[0]).powi(2) + (pb[1] - pa[1]).powi(2)).sqrt();
                add(
                    &mut self.f_ext,
                    face,
                    [0.5 * l * th * t[0], 0.5 * l * th * t[1]],
                );
            }
        }
    }

    fn ramp(&self, t: f64) -> f64 {
        if self.velocity_ramp > 0.0 {
            (t / self.velocity_ramp).min(1.0)
        } else {
            1.0
        }
    }

    /// Recomputes all forces at the current state and sets the energy origin to the current state.
    pub fn reset_energies(&mut self) {
        self.compute_bulk_forces();
        let _ = self.compute_cohesive_forces();
        self.refresh_external();
        let k = self.kinetic();
        let s = self.strain_energy();
        // reactions at the start: G = f_ext + r where r balances constrained dofs
        let nn = self.num_nodes();
        self.g_prev.resize(2 * nn, 0.0);
        for i in 0..2 * nn {
            let f = self.f_ext[i] - self.f_int[i] - self.f_coh[i];
            self.g_prev[i] = match self.cons[i] {
                Constraint::Free => self.f_ext[i],
                _ => self.f_ext[i] - f,
            };
        }
        self.energies = Energies {
            kinetic: k,
            strain: s,
            initial: k + s,
            staggered: k + s,
            ..Energies::default()
        };
    }

    fn kinetic(&self) -> f64 {
        let mut k = 0.0;
        for (i, &m) in self.mass.iter().enumerate() {
            k += 0.5 * m * (self.v[2 * i] * self.v[2 * i] + self.v[2 * i + 1] * self.v[2 * i + 1]);
        }
        k
    }

    fn strain_energy(&self) -> f64 {
        let mut s = 0.0;
        for i in 0..self.u.len() {
            s += 0.5 * self.u[i] * (self.f_int[i] + self.f0[i]);
        }
        s
    }

    // ------------------------------------------------------------------ time stepping

    /// The stable step (recomputed lazily after topology, mass or constraint changes).
    pub fn stable_time_step(&mut self) -> TimeStepInfo {
        if let Some(t) = &self.dt_cache {
            return t.clone();
        }
        let est = self.estimate_lambda();
        let limit = if est.lambda > 0.0 {
            2.0 / est.lambda.sqrt()
        } else {
            f64::INFINITY
        };
        let info = TimeStepInfo {
            limit,
            automatic: self.safety * limit,
            estimate: est,
        };
        self.dt_cache = Some(info.clone());
        info
    }

    /// Element-wise upper bound of λ_max(M⁻¹K) (bulk: max over elements of λ_max(K_e)/m_e;
    /// cohesive: Σ over a node's cohesive elements of (4/3) L₀ t k_max / m_node).
    pub fn lambda_upper_bound(&self) -> f64 {
        let rho = self.material.density();
        let bulk = *self.bulk_lambda.get_or_init(|| {
            (0..self.conn.len())
                .into_par_iter()
                .map(|e| self.element_lambda(e, rho * self.rho_factor[e]))
                .reduce(|| 0.0, f64::max)
        });
        let mut per_node = vec![0.0; self.num_nodes()];
        for (c, s) in self.coh.iter().enumerate() {
            let (kn, kt) = self.laws[c].max_stiffness();
            let b = (4.0 / 3.0) * 2.0 * s.weight * kn.max(kt);
            for &n in &s.nodes {
                per_node[n as usize] += b;
            }
        }
        let coh = per_node
            .iter()
            .zip(&self.mass)
            .map(|(b, m)| b / m)
            .fold(0.0, f64::max);
        bulk + coh
    }

    /// λ_max(M_e⁻¹K_e) of element `e` at the density `density` (lumped mass ρ A t / 3 per node).
    fn element_lambda(&self, e: usize, density: f64) -> f64 {
        let at = self.geo.at(e);
        let k = element::stiffness(&self.geo.grad(e), self.d, at);
        element::max_eigenvalue6(&k) * 3.0 / (density * at)
    }

    fn estimate_lambda(&mut self) -> LambdaEstimate {
        let n = 2 * self.num_nodes();
        let scale: Vec<f64> = (0..n)
            .map(|i| match self.cons[i] {
                Constraint::Free => 1.0 / self.mass[i / 2].sqrt(),
                _ => 0.0,
            })
            .collect();
        let upper = self.lambda_upper_bound();
        let start = self.ritz.take();
        let (m, cycles) = if start.is_some() { (24, 6) } else { (48, 10) };
        let mut xs = vec![0.0; n];
        let mut ys = vec![0.0; n];
        let mut fe = vec![[0.0; 6]; self.conn.len()];
        let est = {
            let this = &*self;
            let op = |x: &[f64], y: &mut [f64]| {
                for i in 0..n {
                    xs[i] = x[i] * scale[i];
                }
                this.apply_stiffness_into(&xs, &mut ys, &mut fe);
                for i in 0..n {
                    y[i] = ys[i] * scale[i];
                }
            };
            let start_masked: Option<Vec<f64>> = start.map(|s| {
                s.iter()
                    .zip(&scale)
                    .map(|(a, b)| if *b > 0.0 { *a } else { 0.0 })
                    .collect()
            });
            let start_rand: Option<Vec<f64>> = if start_masked.is_none() {
                use rand::{Rng, SeedableRng};
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5EED_1A2C);
                Some(
                    scale
                        .iter()
                        .map(|&b| {
                            let r = rng.random::<f64>() - 0.5;
                            if b > 0.0 { r } else { 0.0 }
                        })
                        .collect(),
                )
            } else {
                None
            };
            let s = start_masked.as_deref().or(start_rand.as_deref());
            lanczos_max(n, op, s, upper, m, 2e-3, cycles)
        };
        self.ritz = Some(est.ritz_vector.clone());
        est
    }

    /// The frame (t, n) of cohesive slot `s` in the current configuration (the x axis where it
    /// is degenerate), in which its stiffness bound acts.
    fn cohesive_bound_frame(&self, s: &CohesiveSlot<L::State>) -> ([f64; 2], [f64; 2]) {
        let xc = s.nodes.map(|n| {
            let n = n as usize;
            [
                self.x0[2 * n] + self.u[2 * n],
                self.x0[2 * n + 1] + self.u[2 * n + 1],
            ]
        });
        cohesive::frame(&xc).unwrap_or(([1.0, 0.0], [0.0, -1.0]))
    }

    /// Nodal forces `[minus0, minus1, plus0, plus1]` of cohesive element `c` at its stiffness
    /// bound (kn Δn, kt Δt with (kn, kt) = `max_stiffness()`) for the nodal displacements `uc`,
    /// in the frame `(t, n)`.
    fn cohesive_bound_forces(
        &self,
        c: usize,
        (t, n): ([f64; 2], [f64; 2]),
        uc: &[[f64; 2]; 4],
    ) -> [[f64; 2]; 4] {
        let (kn, kt) = self.laws[c].max_stiffness();
        let w = self.coh[c].weight;
        let mut f = [[0.0; 2]; 4];
        for q in 0..2 {
            let (dn, dt) = cohesive::separations(uc, t, n, q);
            cohesive::add_forces(&mut f, t, n, q, w, kn * dn, kt * dt);
        }
        f
    }

    /// y = (K_bulk + K_coh) x with the cohesive stiffness at its bound `max_stiffness()` in the
    /// current frame; `fe` is an element buffer.
    fn apply_stiffness_into(&self, x: &[f64], y: &mut [f64], fe: &mut [[f64; 6]]) {
        self.two_pass(&self.kernel(x, None), fe, y);
        for (c, s) in self.coh.iter().enumerate() {
            let uc = s.nodes.map(|n| [x[2 * n as usize], x[2 * n as usize + 1]]);
            let f = self.cohesive_bound_forces(c, self.cohesive_bound_frame(s), &uc);
            for (k, &n) in s.nodes.iter().enumerate() {
                y[2 * n as usize] += f[k][0];
                y[2 * n as usize + 1] += f[k][1];
            }
        }
    }

    /// y = K x (bulk plus cohesive stiffness at its bound), for verification.
    pub fn apply_stiffness(&self, x: &[f64], y: &mut [f64]) -> Result<(), FemError> {
        let n = 2 * self.num_nodes();
        if x.len() != n || y.len() != n {
            return Err(FemError::Length {
                field: "x/y",
                len: x.len().min(y.len()),
                expected: n,
            });
        }
        let mut fe = vec![[0.0; 6]; self.conn.len()];
        self.apply_stiffness_into(x, y, &mut fe);
        Ok(())
    }

    /// One step at the automatic stable step.
    pub fn step(&mut self) -> Result<f64, FemError> {
        self.no_step_in_progress()?;
        let dt = self.stable_time_step().automatic;
        self.advance(dt)?;
        Ok(dt)
    }

    /// `n` steps at the automatic step (re-estimated after topology changes).
    pub fn run(&mut self, n: u64) -> Result<(), FemError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// One step of size `dt`; error if it exceeds the stable limit (unless the check is off).
    pub fn step_with(&mut self, dt: f64) -> Result<(), FemError> {
        self.check_step(dt)?;
        self.advance(dt)
    }

    /// The checks of [`Model::step_with`] (no step in progress, `dt` positive and, unless the
    /// check is off, within the stable limit).
    fn check_step(&mut self, dt: f64) -> Result<(), FemError> {
        self.no_step_in_progress()?;
        positive("dt", dt)?;
        if self.check_dt {
            let lim = self.stable_time_step().limit;
            if dt > lim {
                return Err(FemError::TimeStepTooLarge { dt, limit: lim });
            }
        }
        Ok(())
    }

    /// The first part of [`Model::step_with`]: the half-step velocity, the displacement at
    /// t + dt and the clock, and the insertion check at that displacement. Returns whether
    /// [`Model::finish_step`] will insert cohesive elements (change the mesh's topology).
    ///
    /// Until [`Model::finish_step`], [`Model::displacement`] and [`Model::time`] are those of
    /// the end of the step, the velocities still those of its start; the forces and energies are
    /// computed by the finish. `begin_step` then `finish_step` give the same bits as
    /// `step_with`, so a caller can work with the new displacement (e.g. move a fluid's walls)
    /// while another thread finishes the step. Between the two calls only read the model: the
    /// methods that change loads, conditions, state, topology or masses return
    /// [`FemError::StepInProgress`] (the `clear_*` methods, which return nothing, are not
    /// guarded: call them between steps).
    ///
    /// Errors: those of [`Model::step_with`]; [`FemError::StepInProgress`] if a begun step was
    /// not finished.
    pub fn begin_step(&mut self, dt: f64) -> Result<bool, FemError> {
        self.check_step(dt)?;
        self.begin_advance(dt);
        Ok(self.pending.as_ref().is_some_and(|p| !p.insert.is_empty()))
    }

    /// The rest of a step begun by [`Model::begin_step`]: bulk forces at the new displacement,
    /// insertions, cohesive forces, full-step velocity and the energy books.
    ///
    /// Errors: [`FemError::NoStepInProgress`] without a begun step; else those of
    /// [`Model::step_with`].
    pub fn finish_step(&mut self) -> Result<(), FemError> {
        self.finish_advance()
    }

    /// Whether a step begun by [`Model::begin_step`] awaits [`Model::finish_step`].
    pub fn step_in_progress(&self) -> bool {
        self.pending.is_some()
    }

    /// [`FemError::StepInProgress`] while a begun step awaits [`Model::finish_step`]: the
    /// guard of the steps and of every method that changes loads, conditions, state, topology
    /// or masses.
    fn no_step_in_progress(&self) -> Result<(), FemError> {
        if self.step_in_progress() {
            return Err(FemError::StepInProgress);
        }
        Ok(())
    }

    /// Rebuilds the constrained-dof index (`cons_free`, `cons_list`) if `cons` changed.
    fn refresh_constraint_index(&mut self) {
        if self.cons_index_valid && self.cons_free.len() == self.cons.len() {
            return;
        }
        self.cons_free.clear();
        self.cons_free
            .extend(self.cons.iter().map(|&c| c == Constraint::Free));
        self.cons_list.clear();
        self.cons_list.extend(
            self.cons_free
                .iter()
                .enumerate()
                .filter(|&(_, &free)| !free)
                .map(|(i, _)| i as u32),
        );
        self.cons_index_valid = true;
    }

    fn advance(&mut self, dt: f64) -> Result<(), FemError> {
        self.begin_advance(dt);
        self.finish_advance()
    }

    /// Parts 1–2 of a step and the insertion check (see [`Model::begin_step`]).
    fn begin_advance(&mut self, dt: f64) {
        let nn = self.num_nodes();
        let c = self.mass_damping;
        let h = 0.5 * dt;
        let t_half = self.time + h;
        let ramp_half = self.ramp(t_half);
        self.refresh_constraint_index();
        // 1–2. half-step velocity v_{n+1/2} = v_n + dt/2 (F_n/m − c v_n − C_abs v_n / m), the
        //    damping force C v_n of the damping work's first half (½ Δu · C v_n) and the
        //    displacement u_{n+1} = u_n + dt v_{n+1/2}, in one pass over the nodes (u_n kept for
        //    the books); the dashpots and the constrained dofs (short lists) after it, their
        //    displacements taken again from u_n with their final v_{n+1/2} (the same bits as a
        //    displacement pass after the overrides)
        let [mut vh, mut u_prev, mut damp_force_prev, g_new] = std::mem::take(&mut self.step_bufs);
        // (every entry of the three is written below: no clearing)
        vh.resize(2 * nn, 0.0);
        damp_force_prev.resize(2 * nn, 0.0);
        u_prev.resize(2 * nn, 0.0);
        debug_assert_eq!(self.u.len(), 2 * nn);
        // (loops over slices, node by node: no bounds checks or reloads, same expressions)
        let net = net_nodal_forces(&self.f_ext, &self.f_int, &self.f_coh);
        let disp = self
            .u
            .as_chunks_mut::<2>()
            .0
            .iter_mut()
            .zip(u_prev.as_chunks_mut::<2>().0);
        for (((((vh, d), (u, up)), v), fi), &m) in vh
            .as_chunks_mut::<2>()
            .0
            .iter_mut()
            .zip(damp_force_prev.as_chunks_mut::<2>().0)
            .zip(disp)
            .zip(self.v.as_chunks::<2>().0)
            .zip(net)
            .zip(&self.mass[..nn])
        {
            for k in 0..2 {
                vh[k] = v[k] + h * (fi[k] / m - c * v[k]);
                d[k] = c * m * v[k];
                up[k] = u[k];
                u[k] += dt * vh[k];
            }
        }
        for &(n, cm) in &self.absorb {
            let n = n as usize;
            let m = self.mass[n];
            let (vx, vy) = (self.v[2 * n], self.v[2 * n + 1]);
            vh[2 * n] -= h * (cm[0] * vx + cm[2] * vy) / m;
            vh[2 * n + 1] -= h * (cm[2] * vx + cm[1] * vy) / m;
            damp_force_prev[2 * n] += cm[0] * vx + cm[2] * vy;
            damp_force_prev[2 * n + 1] += cm[2] * vx + cm[1] * vy;
            for i in [2 * n, 2 * n + 1] {
                self.u[i] = u_prev[i] + dt * vh[i];
            }
        }
        for &i in &self.cons_list {
            let i = i as usize;
            match self.cons[i] {
                Constraint::Free => continue,
                Constraint::Fixed => vh[i] = 0.0,
                Constraint::Velocity(v) => vh[i] = v * ramp_half,
            }
            self.u[i] = u_prev[i] + dt * vh[i];
        }
        self.time += dt;
        self.last_dt = dt;
        self.steps += 1;
        // the insertion check at u_{n+1} (it reads the displacement, not the forces)
        let insert = match self.extrinsic {
            Some(opts) if self.steps.is_multiple_of(opts.check_every as u64) => {
                self.insertion_candidates(&opts)
            }
            _ => vec![],
        };
        self.step_bufs = [vh, u_prev, damp_force_prev, g_new];
        self.pending = Some(PendingStep { dt, insert });
    }

    /// Parts 3–5 of a step begun by [`Model::begin_advance`] (see [`Model::finish_step`]).
    fn finish_advance(&mut self) -> Result<(), FemError> {
        let Some(PendingStep { dt, insert }) = self.pending.take() else {
            return Err(FemError::NoStepInProgress);
        };
        let c = self.mass_damping;
        let h = 0.5 * dt;
        let [mut vh, mut u_prev, mut damp_force_prev, mut g_new] =
            std::mem::take(&mut self.step_bufs);
        // 3. forces at u_{n+1}, insertion
        self.compute_bulk_forces();
        let mut new_nodes = vec![];
        if !insert.is_empty() {
            let (k, nodes) = self.do_insert(insert)?;
            self.inserted_total += k;
            new_nodes = nodes;
        }
        let nn = self.num_nodes();
        if !new_nodes.is_empty() {
            // new nodes copied their parent's state: extend the step's buffers the same way
            vh.resize(2 * nn, 0.0);
            u_prev.resize(2 * nn, 0.0);
            damp_force_prev.resize(2 * nn, 0.0);
            for &(n, p) in &new_nodes {
                let (n, p) = (n as usize, p as usize);
                for k in 0..2 {
                    vh[2 * n + k] = vh[2 * p + k];
                    u_prev[2 * n + k] = u_prev[2 * p + k];
                }
            }
        }
        self.refresh_constraint_index();
        let coh_work = self.compute_cohesive_forces();
        self.refresh_external();
        // 4. full-step velocity
        let ramp_full = self.ramp(self.time);
        self.v.resize(2 * nn, 0.0);
        let denom = 1.0 + h * c;
        g_new.clear();
        g_new.extend_from_slice(&self.f_ext[..2 * nn]);
        let net = net_nodal_forces(&self.f_ext, &self.f_int, &self.f_coh);
        for (((v, vh), fi), &m) in self.v[..2 * nn]
            .as_chunks_mut::<2>()
            .0
            .iter_mut()
            .zip(vh.as_chunks::<2>().0)
            .zip(net)
            .zip(&self.mass[..nn])
        {
            for k in 0..2 {
                v[k] = (vh[k] + h * fi[k] / m) / denom;
            }
        }
        for &(n, cm) in &self.absorb {
            let n = n as usize;
            let m = self.mass[n];
            // (m(1 + c h) I + h C) v = m vh + h F
            let a11 = m * denom + h * cm[0];
            let a22 = m * denom + h * cm[1];
            let a12 = h * cm[2];
            let fx = self.f_ext[2 * n] - self.f_int[2 * n] - self.f_coh[2 * n];
            let fy = self.f_ext[2 * n + 1] - self.f_int[2 * n + 1] - self.f_coh[2 * n + 1];
            let bx = m * vh[2 * n] + h * fx;
            let by = m * vh[2 * n + 1] + h * fy;
            let det = a11 * a22 - a12 * a12;
            self.v[2 * n] = (a22 * bx - a12 * by) / det;
            self.v[2 * n + 1] = (a11 * by - a12 * bx) / det;
        }
        for &i in &self.cons_list {
            let i = i as usize;
            let presc = match self.cons[i] {
                Constraint::Free => continue,
                Constraint::Fixed => 0.0,
                Constraint::Velocity(v) => v * ramp_full,
            };
            self.v[i] = presc;
            let m = self.mass[i / 2];
            let fi = self.f_ext[i] - self.f_int[i] - self.f_coh[i];
            // reaction from m (v − vh) = h (F + r)
            let r = m * (presc - vh[i]) / h - fi;
            g_new[i] = self.f_ext[i] + r;
        }
        // 5. energies: the step's works and the kinetic and strain energies in one pass over
        //    the nodes (each sum in ascending dof order, as separate loops would take them)
        let mut w_ext = 0.0;
        let mut w_damp = 0.0;
        let mut stag_k = 0.0;
        let mut stag_u = 0.0;
        let mut kin = 0.0;
        let mut strain = 0.0;
        {
            let n2 = 2 * nn;
            // the previous external force of nodes added by this step's insertions is zero
            self.g_prev.resize(n2, 0.0);
            let (u, v, free, mass) = (
                &self.u[..n2],
                &self.v[..n2],
                &self.cons_free[..n2],
                &self.mass[..nn],
            );
            let (f_int, f0, g_prev) = (&self.f_int[..n2], &self.f0[..n2], &self.g_prev[..n2]);
            let (u_prev, g_new, vh, dfp) = (
                &u_prev[..n2],
                &g_new[..n2],
                &vh[..n2],
                &damp_force_prev[..n2],
            );
            for (n, &m) in mass.iter().enumerate() {
                for i in [2 * n, 2 * n + 1] {
                    let du = u[i] - u_prev[i];
                    w_ext += 0.5 * du * (g_prev[i] + g_new[i]);
                    let fd = if free[i] { c * m * v[i] } else { 0.0 };
                    let fd0 = if free[i] { dfp[i] } else { 0.0 };
                    w_damp += 0.5 * du * (fd0 + fd);
                    stag_k += 0.5 * m * vh[i] * vh[i];
                    stag_u +=
                        0.5 * u_prev[i] * (f_int[i] - f0[i]) + 0.5 * f0[i] * (u_prev[i] + u[i]);
                    strain += 0.5 * u[i] * (f_int[i] + f0[i]);
                }
                kin += 0.5 * m * (v[2 * n] * v[2 * n] + v[2 * n + 1] * v[2 * n + 1]);
            }
        }
        for &(n, cm) in &self.absorb {
            let n = n as usize;
            let (vx, vy) = (self.v[2 * n], self.v[2 * n + 1]);
            let fx = cm[0] * vx + cm[2] * vy;
            let fy = cm[2] * vx + cm[1] * vy;
            if self.cons_free[2 * n] {
                w_damp += 0.5 * (self.u[2 * n] - u_prev[2 * n]) * fx;
            }
            if self.cons_free[2 * n + 1] {
                w_damp += 0.5 * (self.u[2 * n + 1] - u_prev[2 * n + 1]) * fy;
            }
        }
        std::mem::swap(&mut self.g_prev, &mut g_new);
        self.step_bufs = [vh, u_prev, damp_force_prev, g_new];
        let e = &mut self.energies;
        e.external_work += w_ext;
        e.damping += w_damp;
        e.cohesive_work += coh_work;
        e.staggered = stag_k + stag_u;
        e.kinetic = kin;
        e.strain = strain;
        e.residual =
            e.kinetic + e.strain + e.cohesive_work + e.damping - e.external_work - e.initial;
        if !(kin.is_finite() && strain.is_finite()) {
            return Err(FemError::NonFiniteState {
                step: self.steps,
                time: self.time,
            });
        }
        Ok(())
    }

    fn insertion_candidates(
        &mut self,
        opts: &ExtrinsicOptions,
    ) -> Vec<(FacetId, L::State, [f64; 2], L)> {
        if self.candidates.is_none() {
            let mut v = vec![];
            for f in 0..self.mesh.num_facets() as FacetId {
                if self.mesh.facet_kind(f) != FacetKind::Interior
                    || !self.mesh.facet_may_fracture(f)
                {
                    continue;
                }
                let els = self.mesh.facet_elements(f);
                let (Some(a), Some(b)) = (els[0], els[1]) else {
                    continue;
                };
                let (_, t, n) = self.facet_frame(f);
                v.push(Candidate {
                    facet: f,
                    elems: [a, b],
                    n,
                    t,
                });
            }
            self.candidates = Some(v);
        }
        // the element stresses next to the candidate facets only (the same per-element
        // evaluation as `element_stresses`, so the same bits; the rest of the mesh is not read)
        let kern = self.kernel(&self.u, self.s0.as_deref());
        let cands = self.candidates.as_deref().unwrap_or(&[]);
        let law = &self.law;
        let (s_nom, t_nom) = law.strengths();
        let hits: Vec<(FacetId, f64, f64)> = cands
            .par_iter()
            .with_min_len(self.min_costly_items_per_task())
            .filter_map(|c| {
                let sa = kern.stress(c.elems[0] as usize);
                let sb = kern.stress(c.elems[1] as usize);
                let s = [
                    0.5 * (sa[0] + sb[0]),
                    0.5 * (sa[1] + sb[1]),
                    0.5 * (sa[2] + sb[2]),
                ];
                let tr = [s[0] * c.n[0] + s[2] * c.n[1], s[2] * c.n[0] + s[1] * c.n[1]];
                let tn = tr[0] * c.n[0] + tr[1] * c.n[1];
                let ts = tr[0] * c.t[0] + tr[1] * c.t[1];
                let x = opts.strengths.factor(c.facet);
                let (sf, tf) = (s_nom * x, t_nom * x);
                let hit = match opts.criterion {
                    InsertionCriterion::Effective { beta } => {
                        let tnp = tn.max(0.0);
                        (tnp * tnp + (ts / beta).powi(2)).sqrt() >= sf
                    }
                    InsertionCriterion::Separate => tn >= sf || ts.abs() >= tf,
                };
                hit.then_some((c.facet, tn, ts))
            })
            .collect();
        let uniform = matches!(opts.strengths, StrengthField::Uniform);
        hits.into_iter()
            .map(|(f, tn, ts)| {
                let l = if uniform {
                    self.law.clone()
                } else {
                    let x = opts.strengths.factor(f);
                    self.law
                        .with_strengths(s_nom * x, t_nom * x)
                        .unwrap_or_else(|_| self.law.clone())
                };
                let st = l.insertion_state(tn, ts);
                (f, st, [tn, ts], l)
            })
            .collect()
    }

    /// Scales element densities so that every element's own stable step reaches `target_dt`
    /// (ρ_e ← ρ_e (target/Δt_e)², Δt_e = 2/√λ_max(M_e⁻¹K_e)); report the added mass. Use the
    /// kinetic/strain ratio of [`Model::energies`] to confirm the run stays quasi-static.
    pub fn apply_mass_scaling(&mut self, target_dt: f64) -> Result<MassScaling, FemError> {
        self.no_step_in_progress()?;
        positive("target_dt", target_dt)?;
        let rho = self.material.density();
        let (mut base, mut scaled, mut count) = (0.0, 0.0, 0);
        for e in 0..self.conn.len() {
            let dte = 2.0 / self.element_lambda(e, rho).sqrt();
            let f = if dte < target_dt {
                (target_dt / dte).powi(2)
            } else {
                1.0
            };
            if f > 1.0 {
                count += 1;
            }
            self.rho_factor[e] = f;
            base += rho * self.geo.at(e);
            scaled += rho * f * self.geo.at(e);
        }
        self.bulk_lambda = std::sync::OnceLock::new();
        self.sync_topology();
        self.refresh_external();
        Ok(MassScaling {
            scaled_elements: count,
            added_mass_fraction: (scaled - base) / base,
        })
    }

    /// Residual ‖f_ext − f_int − f_coh‖ on free dofs ÷ ‖f_ext‖ (or the absolute norm if no load).
    pub fn force_residual(&self) -> f64 {
        let (mut r, mut f) = (0.0, 0.0);
        for i in 0..self.u.len() {
            if self.cons[i] == Constraint::Free {
                let x = self.f_ext[i] - self.f_int[i] - self.f_coh[i];
                r += x * x;
                f += self.f_ext[i] * self.f_ext[i];
            }
        }
        if f > 0.0 { (r / f).sqrt() } else { r.sqrt() }
    }

    /// Dynamic relaxation by kinetic damping: steps at the automatic step and zeroes all
    /// velocities whenever the kinetic energy passes a peak (the removed energy is booked as
    /// damping), until [`Model::force_residual`] ≤ `tol` or `max_steps`.
    pub fn relax(&mut self, tol: f64, max_steps: u64) -> Result<RelaxReport, FemError> {
        positive("tol", tol)?;
        let mut prev_k = 0.0;
        let mut steps = 0;
        while steps < max_steps {
            self.step()?;
            steps += 1;
            let k = self.energies.kinetic;
            if k < prev_k {
                for i in 0..self.v.len() {
                    if self.cons[i] == Constraint::Free {
                        self.v[i] = 0.0;
                    }
                }
                self.energies.damping += k;
                self.energies.kinetic = 0.0;
                self.energies.residual -= k;
                prev_k = 0.0;
                if self.force_residual() <= tol {
                    return Ok(RelaxReport {
                        steps,
                        residual: self.force_residual(),
                        converged: true,
                    });
                }
            } else {
                prev_k = k;
            }
        }
        let r = self.force_residual();
        Ok(RelaxReport {
            steps,
            residual: r,
            converged: r <= tol,
        })
    }
}

/// f[node] = Σ over the node's (element, local) entries of the element force, in ascending
/// element order (the same order a serial scatter uses, so the result is bit-identical to it);
/// at least `min_chunks` chunks of nodes per parallel task.
fn gather(gptr: &[u32], gidx: &[u32], fe: &[[f64; 6]], f: &mut [f64], min_chunks: usize) {
    let flat = fe.as_flattened();
    f.par_chunks_mut(2 * CHUNK)
        .enumerate()
        .with_min_len(min_chunks)
        .for_each(|(c, fc)| {
            for (i, out) in fc.chunks_mut(2).enumerate() {
                let n = c * CHUNK + i;
                let (mut fx, mut fy) = (0.0, 0.0);
                for &k in &gidx[gptr[n] as usize..gptr[n + 1] as usize] {
                    let k = k as usize;
                    fx += flat[k];
                    fy += flat[k + 1];
                }
                out[0] = fx;
                out[1] = fy;
            }
        });
}

impl<L: CohesiveLaw> Model<L> {
    /// Assembles the global stiffness K (bulk, plus cohesive elements at their stiffness bound when
    /// `with_cohesive`) as a symmetric `sprs` CSR matrix of size 2·nodes (no constraints applied).
    pub fn assemble_stiffness(&self, with_cohesive: bool) -> sprs::CsMat<f64> {
        let n = 2 * self.num_nodes();
        let mut tri =
            sprs::TriMat::with_capacity((n, n), 36 * self.conn.len() + 64 * self.coh.len());
        for (e, c) in self.conn.iter().enumerate() {
            let k = element::stiffness(&self.geo.grad(e), self.d, self.geo.at(e));
            let dofs = [
                2 * c[0] as usize,
                2 * c[0] as usize + 1,
                2 * c[1] as usize,
                2 * c[1] as usize + 1,
                2 * c[2] as usize,
                2 * c[2] as usize + 1,
            ];
            for a in 0..6 {
                for b in 0..6 {
                    tri.add_triplet(dofs[a], dofs[b], k[a][b]);
                }
            }
        }
        if with_cohesive {
            for (c, s) in self.coh.iter().enumerate() {
                let frame = self.cohesive_bound_frame(s);
                // column j of the 8×8 matrix = forces of a unit displacement of local dof j
                for j in 0..8 {
                    let mut uc = [[0.0; 2]; 4];
                    uc[j / 2][j % 2] = 1.0;
                    let f = self.cohesive_bound_forces(c, frame, &uc);
                    let col = 2 * s.nodes[j / 2] as usize + j % 2;
                    for i in 0..8 {
                        if f[i / 2][i % 2] != 0.0 {
                            tri.add_triplet(
                                2 * s.nodes[i / 2] as usize + i % 2,
                                col,
                                f[i / 2][i % 2],
                            );
                        }
                    }
                }
            }
        }
        tri.to_csr()
    }

    /// Static equilibrium K u = f_ext − f₀ at the current loads, by faer's sparse Cholesky on the
    /// free dofs; constrained dofs keep their current displacement (no cohesive stiffness: cut
    /// facets are traction free). Returns the full displacement vector.
    pub fn static_solve(&self) -> Result<Vec<f64>, FemError> {
        use faer::linalg::solvers::Solve;
        use faer::sparse::{SparseColMat, Triplet};
        let n = 2 * self.num_nodes();
        let k = self.assemble_stiffness(false);
        let mut map = vec![usize::MAX; n];
        let mut nf = 0;
        for i in 0..n {
            if self.cons[i] == Constraint::Free {
                map[i] = nf;
                nf += 1;
            }
        }
        let mut rhs = faer::Mat::<f64>::zeros(nf, 1);
        for i in 0..n {
            if map[i] != usize::MAX {
                rhs[(map[i], 0)] += self.f_ext[i] - self.f0[i];
            }
        }
        let mut trip = Vec::with_capacity(k.nnz());
        for (v, (i, j)) in k.iter() {
            match (map[i], map[j]) {
                (usize::MAX, _) => {}
                (a, usize::MAX) => rhs[(a, 0)] -= v * self.u[j],
                (a, b) => {
                    if a >= b {
                        trip.push(Triplet::new(a, b, *v));
                    }
                }
            }
        }
        let mat =
            SparseColMat::<usize, f64>::try_new_from_triplets(nf, nf, &trip).map_err(|e| {
                FemError::StaticSolve {
                    reason: format!("{e:?}"),
                }
            })?;
        let llt = mat
            .sp_cholesky(faer::Side::Lower)
            .map_err(|e| FemError::StaticSolve {
                reason: format!("{e:?} (rigid-body modes not constrained?)"),
            })?;
        let sol = llt.solve(&rhs);
        let mut u = self.u.clone();
        for i in 0..n {
            if map[i] != usize::MAX {
                u[i] = sol[(map[i], 0)];
            }
        }
        Ok(u)
    }
}
