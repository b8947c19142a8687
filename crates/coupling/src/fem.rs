//! The explicit FEM of hydrofrac-fem as a [`SolidModel`] (feature `fem`).
//!
//! [`FemSolid`] wraps a [`hydrofrac_fem::Model`] and exports **one crack**: the topo crack branch
//! (from [`hydrofrac_topo::Mesh::cracks`]) that holds the well node, as two paired
//! [`FacePolyline`]s (node ids, deformed positions x₀ + u, velocities and inverse lumped masses)
//! ordered along the crack, with the path's left face as `upper`. Cut facets (the well slot) and
//! cohesive facets belong to the same branch, so the fluid path grows with every insertion.
//!
//! * **Loads.** The fluid's segment tractions become one facet pressure per crack facet,
//!   p = ½ (t₊ − t₋)·n (n the facet's reference left normal along the path; exact for a
//!   fluid, whose traction is normal and equal on both faces), applied by [`hydrofrac_fem::Model::set_facet_pressures`]
//!   as consistent nodal forces (half per end node). Tangential tractions are dropped (a
//!   lubrication fluid exerts none); [`FemSolid::dropped_shear`] reports the largest one seen.
//!   Loads computed on an earlier boundary (the cycle holds them while the solid subcycles
//!   and inserts) go to the facets of that boundary; facets inserted since carry none until
//!   the fluid's next step. The path keeps its orientation from one export to the next.
//! * **Prediction.** [`SolidModel::predicted_boundary`] is the velocity-Verlet free motion
//!   under the held loads, run over the elements within a few rings of the crack faces
//!   (bulk stiffness exact there, cohesive tractions re-evaluated by their laws; see
//!   [`FemSolid::with_prediction_depth`]). A Taylor prediction x + n h v + ½ (n h)² M⁻¹F₀ is
//!   not enough: it misses the elastic restoring force of the face nodes' own (highest)
//!   modes, (ω h)² ≈ 2.5 at the stable step, and the staggered loop then diverges as soon as
//!   nearly closed cohesive-zone cells act as incompressible constraints. And
//!   [`SolidModel::response_time2`] the Verlet response h² Σ θₖ (n − k − ½). Together they give
//!   an implicit fluid the apertures the solid will really reach, to first order in the stiffness
//!   change over the step (the fix of the ~30 % opening lag seen with x + Δt v extrapolation).
//!   Limiter: a predicted gap never falls below half the current gap (free motion ignores
//!   the fluid that holds the faces apart; a violent closing transient, e.g. right after
//!   breakdown, would otherwise close a wet cell in the prediction).
//! * **Step.** [`FemSolid::stable_time_step`] is the model's Lanczos estimate × safety, cached;
//!   it is re-estimated after insertions, at most every `refresh_steps` steps (cohesive
//!   elements add stiffness at the tip; the estimate saturates after the first few).

// Index loops over paired per-node arrays read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use crate::{CrackFaces, FaceLoads, FacePolyline, SolidBoundary, SolidModel, Well};
use hydrofrac_fem::{CohesiveLaw, FemError, Model};
use hydrofrac_topo::{FacetId, NodeId};
use std::collections::BTreeMap;
use thiserror::Error;

/// Errors of the FEM adapter.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FemAdapterError {
    /// The well node is not a node of the mesh.
    #[error("well node {node} is not a node of the mesh ({count} nodes)")]
    WellNode {
        /// The node.
        node: NodeId,
        /// Nodes in the mesh.
        count: usize,
    },
    /// Loads that do not match the exported crack.
    #[error("loads: {reason}")]
    Loads {
        /// What is wrong.
        reason: &'static str,
    },
    /// An error of the FEM model.
    #[error(transparent)]
    Fem(#[from] FemError),
}

#[derive(Debug, Clone, Default)]
struct CrackCache {
    /// Number of fractured facets when built.
    fractured: usize,
    upper: Vec<NodeId>,
    lower: Vec<NodeId>,
    facets: Vec<FacetId>,
    well_station: Option<usize>,
}

/// An explicit FEM solid behind [`SolidModel`].
pub struct FemSolid<L: CohesiveLaw> {
    model: Model<L>,
    well_node: NodeId,
    dt: f64,
    refresh_steps: u64,
    last_estimate: (u64, usize),
    estimates: usize,
    /// The step the caller needs certified ([`FemSolid::with_required_step`]; ∞: none).
    required_step: f64,
    /// Re-estimates after insertions that the element-wise bound certified instead.
    bound_certified: usize,
    cache: CrackCache,
    /// Every crack facet list exported so far, by length (the crack only grows, so the length
    /// names the list), with the reference left normal of each facet: loads computed on an
    /// earlier boundary are mapped onto the facets they were computed for.
    lists: BTreeMap<usize, (Vec<FacetId>, Vec<[f64; 2]>)>,
    /// The face node ids (upper, lower) of every exported boundary, by station count.
    node_lists: BTreeMap<usize, (Vec<NodeId>, Vec<NodeId>)>,
    dropped_shear: f64,
    ring_depth: usize,
    ring: Ring,
    /// Central-difference loads (lockstep): the facet pressures held by the model, L_k.
    held: Option<BTreeMap<FacetId, f64>>,
    /// External nodal force before the last `apply_loads` (the nodal force of L_{k−1} while
    /// L_k is held).
    fe_before: Vec<f64>,
    /// Rekicked loads (lockstep): each new load set acts over the whole coming step.
    rekick: bool,
    /// Whether the predicted gaps are limited (see [`FemSolid::with_prediction_limiter`]).
    limiter: bool,
    /// The size of the last step taken (s): the closing half-kick a rekick redoes.
    last_step: Option<f64>,
    /// Whether the loads now on the model are concentrated face-node forces
    /// (`CrackLoads::upper_nodal`), which segment tractions must replace.
    nodal_loaded: bool,
}

/// The elements within `depth` element rings of the crack-face nodes, for the free-motion
/// prediction (local arrays; `nodes` ascending global ids).
#[derive(Debug, Clone, Default)]
struct Ring {
    fractured: usize,
    nodes: Vec<usize>,
    conn: Vec<[usize; 3]>,
    grad: Vec<[f64; 6]>,
    at: Vec<f64>,
}

impl<L: CohesiveLaw> FemSolid<L> {
    /// Wraps `model`; `well_node` is the (original) mesh node at the well, on the crack line.
    /// The model's own step check is switched off: the adapter hands the cycle its cached stable
    /// step (re-estimated after insertions, at most every `refresh_steps` ≥ 1 steps).
    pub fn new(
        mut model: Model<L>,
        well_node: NodeId,
        refresh_steps: u64,
    ) -> Result<Self, FemAdapterError> {
        if well_node as usize >= model.num_nodes() {
            return Err(FemAdapterError::WellNode {
                node: well_node,
                count: model.num_nodes(),
            });
        }
        let dt = model.stable_time_step().automatic;
        model.set_time_step_check(false);
        let mut s = Self {
            last_estimate: (model.steps(), model.mesh().num_cohesives()),
            model,
            well_node,
            dt,
            refresh_steps: refresh_steps.max(1),
            estimates: 1,
            required_step: f64::INFINITY,
            bound_certified: 0,
            cache: CrackCache::default(),
            lists: BTreeMap::new(),
            node_lists: BTreeMap::new(),
            dropped_shear: 0.0,
            ring_depth: 4,
            ring: Ring::default(),
            held: None,
            fe_before: vec![],
            rekick: false,
            limiter: true,
            last_step: None,
            nodal_loaded: false,
        };
        s.refresh_cache();
        Ok(s)
    }

    /// Element rings around the crack faces used by the free-motion prediction (default 4):
    /// the prediction over n substeps is exact for the bulk when `depth` ≥ n + 1 (a force error
    /// at the ring's edge travels one ring per substep). 0: Taylor prediction
    /// x + t v + ½ t² a with the current accelerations only.
    pub fn with_prediction_depth(mut self, depth: usize) -> Self {
        self.ring_depth = depth;
        self.ring = Ring::default();
        self.build_ring();
        self
    }

    /// Central-difference loads, for a cycle in lockstep (one solid step per fluid step).
    ///
    /// Velocity Verlet applies the load held during step k with half its kick in step k and
    /// half at the end of the step, after the positions moved: x_{k+1} − 2x_k + x_{k−1} =
    /// h²M⁻¹(F(x_k) + ½L_{k−1} + ½L_k). With the fluid's pressure P_k as L_k, an alternation
    /// P_k = −P_{k−1} does not move the solid at all, and a stiff implicit fluid, which sets P_k
    /// from the positions, drives that null mode. In this mode the adapter holds
    /// L_k = 2P_k − L_{k−1} per facet, so the positions follow the central difference with the
    /// fluid's pressure, x_{k+1} − 2x_k + x_{k−1} = h²M⁻¹(F(x_k) + P_k): the response to P_k is
    /// h²/m ([`SolidModel::response_time2`] gives h² Σθₖ(n − k)) and the free prediction holds
    /// P_{k−1}, whose first half-kick is ½(2P_{k−1} − L_{k−1}) = ½L_{k−2} (the nodal force
    /// before the previous [`SolidModel::apply_loads`]). `initial`: the facet pressures the
    /// model holds now (a static start). The external work Σ ½Δu(L_k + L_{k−1}) = Σ Δu·P_k stays
    /// exact; full-step velocities (kinetic energy) carry an error ½h(L_k − P_k)/m, of the
    /// order of the last pressure change.
    pub fn with_central_difference_loads(mut self, initial: &[(FacetId, f64)]) -> Self {
        self.held = Some(initial.iter().copied().collect());
        self.fe_before = self.model.external_force().to_vec();
        self
    }

    /// Rekicked loads, for a cycle in lockstep (one solid step per fluid step); the
    /// replacement of [`FemSolid::with_central_difference_loads`].
    ///
    /// Each [`SolidModel::apply_loads`] sets the fluid's pressure P_k and re-applies the last
    /// step's closing half-kick with it ([`Model::rekick_load_change`]), so P_k is the load of
    /// the whole coming step: x_{k+1} − 2x_k + x_{k−1} = h²M⁻¹(F(x_k) + P_k) (with mass
    /// damping c: the response to a load change is h²/(1 + ch/2) per unit m⁻¹). The free
    /// prediction holds P_{k−1}; unlike the central-difference loads no load sequence rings
    /// and the full-step velocities (kinetic energy, damping) are those of the leapfrog.
    pub fn with_rekicked_loads(mut self) -> Self {
        self.held = None;
        self.rekick = true;
        self
    }

    /// Concentrated face-node loads (`CrackLoads::upper_nodal` / `lower_nodal`): they replace
    /// every facet pressure and nodal force the model held (the segment tractions must be 0).
    fn apply_nodal_loads(&mut self, l: &crate::CrackLoads) -> Result<(), FemAdapterError> {
        let m = l.upper_nodal.len();
        let Some((up, lo)) = self.node_lists.get(&m).filter(|_| l.lower_nodal.len() == m) else {
            return Err(FemAdapterError::Loads {
                reason: "one nodal force per station and face of an exported boundary expected",
            });
        };
        if l.upper
            .iter()
            .chain(&l.lower)
            .any(|t| t[0] != 0.0 || t[1] != 0.0)
        {
            return Err(FemAdapterError::Loads {
                reason: "nodal loads with non-zero segment tractions are not supported",
            });
        }
        self.nodal_loaded = true;
        let th = self.model.material().thickness();
        let list: Vec<(NodeId, [f64; 2])> = up
            .iter()
            .zip(&l.upper_nodal)
            .chain(lo.iter().zip(&l.lower_nodal))
            .map(|(&n, f)| (n, [f[0] * th, f[1] * th]))
            .collect();
        self.set_loads(|m| {
            m.clear_facet_pressures();
            m.set_nodal_forces(&list)
        })
    }

    /// Sets new loads on the model with `set`, keeping the external force from before in
    /// `fe_before` (the central-difference prediction's first half-kick) and, with rekicked
    /// loads, re-applying the last half-kick with the change.
    fn set_loads(
        &mut self,
        set: impl FnOnce(&mut Model<L>) -> Result<(), FemError>,
    ) -> Result<(), FemAdapterError> {
        if self.rekick || self.held.is_some() {
            self.fe_before.clear();
            self.fe_before
                .extend_from_slice(self.model.external_force());
        }
        set(&mut self.model)?;
        if self.rekick {
            // the half-kick of the step last taken (before the first: of the stable step)
            let h = self.last_step.unwrap_or(self.dt);
            self.model.rekick_load_change(&self.fe_before, h)?;
        }
        Ok(())
    }

    /// Whether a predicted gap may shrink below half the current one (default `true`: it may
    /// not; the predicted faces are moved apart symmetrically). The limiter protects a free
    /// prediction that knows nothing of the fluid holding the faces apart (subcycled solids);
    /// in lockstep with rekicked loads the prediction is the solid's own next step, and the
    /// limiter only makes the fluid's volumes disagree with the solid's where it acts.
    pub fn with_prediction_limiter(mut self, on: bool) -> Self {
        self.limiter = on;
        self
    }

    /// The wrapped model.
    pub fn model(&self) -> &Model<L> {
        &self.model
    }
    /// The wrapped model, mutable (changes of topology are picked up at the next call).
    pub fn model_mut(&mut self) -> &mut Model<L> {
        &mut self.model
    }
    /// The crack facets in path order (segment k of the exported faces is facet k).
    pub fn crack_facets(&self) -> &[FacetId] {
        &self.cache.facets
    }
    /// Station index of the well on the exported crack.
    pub fn well_station(&self) -> Option<usize> {
        self.cache.well_station
    }
    /// How many Lanczos step estimates were made.
    pub fn step_estimates(&self) -> usize {
        self.estimates
    }

    /// For a caller whose steps are set elsewhere and never exceed `dt` (s), e.g. a lattice
    /// fluid's clock far below the solid's limit: after insertions the stable step is
    /// re-estimated by the element-wise bound λ ≤ λ_bound ([`Model::lambda_upper_bound`], one
    /// pass over the cohesive elements) whenever safety × 2/√λ_bound ≥ `dt`, and by Lanczos
    /// (m Krylov vectors, m² dot products of the dof count) only when the bound does not
    /// certify `dt`. [`SolidModel::stable_time_step`] is then the bound's step, which lies
    /// between `dt` and the Lanczos step, so a cycle capped at `dt` takes the same steps.
    /// Default: none (every re-estimate by Lanczos). Errors: `dt` not finite and > 0.
    pub fn with_required_step(mut self, dt: f64) -> Result<Self, FemAdapterError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(FemAdapterError::Fem(FemError::NonPositive {
                field: "required_step",
                value: dt,
            }));
        }
        self.required_step = dt;
        Ok(self)
    }

    /// How many re-estimates after insertions the element-wise bound certified
    /// ([`Self::with_required_step`]) instead of a Lanczos estimate.
    pub fn bound_certified_estimates(&self) -> usize {
        self.bound_certified
    }
    /// Largest tangential traction (Pa) of the loads that the facet-pressure mapping dropped.
    pub fn dropped_shear(&self) -> f64 {
        self.dropped_shear
    }

    fn refresh_cache(&mut self) {
        let mesh = self.model.mesh();
        let fractured = mesh.fractured_facets().len();
        if fractured == self.cache.fractured && !self.cache.facets.is_empty() {
            return;
        }
        let well = mesh.node_origin(self.well_node);
        let mut cache = CrackCache {
            fractured,
            ..CrackCache::default()
        };
        for c in mesh.cracks() {
            let Some(ws) = c.faces[0].iter().position(|&n| mesh.node_origin(n) == well) else {
                continue;
            };
            if c.facets.is_empty() {
                continue;
            }
            // which face is on the left of the path direction (station 0 → 1)?
            let coords = mesh.coordinates();
            let (a, b) = (
                coords[c.faces[0][0] as usize],
                coords[c.faces[0][1] as usize],
            );
            let f0 = c.facets[0];
            let els = mesh.facet_elements(f0);
            let side = if c.face0_is_minus[0] { els[0] } else { els[1] };
            let face0_left = side.is_some_and(|e| {
                let nodes = mesh.element_nodes(e);
                let mut g = [0.0; 2];
                for n in nodes {
                    g[0] += coords[n as usize][0] / 3.0;
                    g[1] += coords[n as usize][1] / 3.0;
                }
                (b[0] - a[0]) * (g[1] - a[1]) - (b[1] - a[1]) * (g[0] - a[0]) > 0.0
            });
            let [f0v, f1v] = c.faces.clone();
            let (mut upper, mut lower) = if face0_left { (f0v, f1v) } else { (f1v, f0v) };
            let mut facets = c.facets.clone();
            let mut ws = ws;
            // keep the orientation of the previous export (a branch may be listed either way)
            let prev = &self.cache.facets;
            let reversed = match (prev.first(), prev.last()) {
                (Some(a), Some(b)) if prev.len() > 1 => {
                    let ia = facets.iter().position(|f| f == a);
                    let ib = facets.iter().position(|f| f == b);
                    matches!((ia, ib), (Some(ia), Some(ib)) if ia > ib)
                }
                _ => false,
            };
            if reversed {
                facets.reverse();
                // reversing the path swaps left and right
                let (mut nu, mut nl) = (lower, upper);
                nu.reverse();
                nl.reverse();
                upper = nu;
                lower = nl;
                ws = upper.len() - 1 - ws;
            }
            cache.upper = upper;
            cache.lower = lower;
            cache.facets = facets;
            cache.well_station = Some(ws);
            break;
        }
        // reference left normals of the upper face's segments
        let coords = mesh.coordinates();
        let normals: Vec<[f64; 2]> = cache
            .upper
            .windows(2)
            .map(|p| {
                crate::faces::left_normal(coords[p[0] as usize], coords[p[1] as usize])
                    .unwrap_or([0.0, 0.0])
            })
            .collect();
        self.lists
            .insert(cache.facets.len(), (cache.facets.clone(), normals));
        self.node_lists.insert(
            cache.upper.len(),
            (cache.upper.clone(), cache.lower.clone()),
        );
        self.cache = cache;
        self.build_ring();
    }

    fn build_ring(&mut self) {
        let mesh = self.model.mesh();
        let fractured = mesh.fractured_facets().len();
        if self.ring_depth == 0 || (fractured == self.ring.fractured && !self.ring.nodes.is_empty())
        {
            return;
        }
        let mut nodes: std::collections::BTreeSet<usize> = self
            .cache
            .upper
            .iter()
            .chain(&self.cache.lower)
            .map(|&n| n as usize)
            .collect();
        let mut elems: std::collections::BTreeSet<u32> = Default::default();
        for _ in 0..self.ring_depth {
            let frontier: Vec<usize> = nodes.iter().copied().collect();
            for n in frontier {
                for &e in mesh.elements_around_node(n as NodeId) {
                    if elems.insert(e) {
                        for m in mesh.element_nodes(e) {
                            nodes.insert(m as usize);
                        }
                    }
                }
            }
        }
        let nodes: Vec<usize> = nodes.into_iter().collect();
        let local = |g: usize| nodes.binary_search(&g).unwrap_or(0);
        let coords = mesh.coordinates();
        let th = self.model.material().thickness();
        let mut ring = Ring {
            fractured,
            ..Ring::default()
        };
        for &e in &elems {
            let en = mesh.element_nodes(e);
            let p = en.map(|n| coords[n as usize]);
            let (g, area) = hydrofrac_fem::element::gradients(p);
            ring.conn.push(en.map(|n| local(n as usize)));
            ring.grad.push(g);
            ring.at.push(area * th);
        }
        ring.nodes = nodes;
        self.ring = ring;
    }

    /// Free motion of the ring nodes over `k` substeps of `h` under the held loads: velocity
    /// Verlet with F(u) = f_ext − f_int(u₀) − K_ring (u − u₀) − f_coh(u) (bulk stiffness exact
    /// inside the ring; cohesive forces re-evaluated by the elements' own laws from their
    /// current histories, without committing them). Returns the predicted displacements of the ring
    /// nodes (local order).
    fn ring_free_motion(&self, h: f64, k: u64) -> Vec<[f64; 2]> {
        let r = &self.ring;
        let m = self.model.mass();
        let (u, v) = (self.model.displacement(), self.model.velocity());
        let (fe, fi, fc) = (
            self.model.external_force(),
            self.model.internal_force(),
            self.model.cohesive_force(),
        );
        let cons = self.model.constraints();
        let d = self.model.material().d_constants();
        let nl = r.nodes.len();
        let free: Vec<[bool; 2]> = r
            .nodes
            .iter()
            .map(|&g| [0, 1].map(|c| cons[2 * g + c] == hydrofrac_fem::Constraint::Free))
            .collect();
        // held external force minus the current bulk force; cohesive forces are re-evaluated
        let f0: Vec<[f64; 2]> = r
            .nodes
            .iter()
            .map(|&g| [0, 1].map(|c| fe[2 * g + c] - fi[2 * g + c]))
            .collect();
        let _ = fc;
        // central-difference loads: the first half-kick holds the previous fluid pressure
        let f_first: Vec<[f64; 2]> = if self.held.is_some() {
            r.nodes
                .iter()
                .map(|&g| {
                    [0, 1].map(|c| {
                        self.fe_before.get(2 * g + c).copied().unwrap_or(0.0) - fi[2 * g + c]
                    })
                })
                .collect()
        } else {
            f0.clone()
        };
        let mesh = self.model.mesh();
        let x0 = mesh.coordinates();
        let th = self.model.material().thickness();
        let laws = self.model.cohesive_laws();
        let cohesives: Vec<(usize, [usize; 4], f64)> = mesh
            .cohesives()
            .iter()
            .enumerate()
            .filter_map(|(ci, c)| {
                let g = [c.minus[0], c.minus[1], c.plus[0], c.plus[1]];
                let mut loc = [0usize; 4];
                for (k, &n) in g.iter().enumerate() {
                    loc[k] = r.nodes.binary_search(&(n as usize)).ok()?;
                }
                let (a, b) = (x0[g[0] as usize], x0[g[1] as usize]);
                let l0 = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                Some((ci, loc, 0.5 * th * l0))
            })
            .collect();
        let states: Vec<Option<[L::State; 2]>> = cohesives
            .iter()
            .map(|&(ci, _, _)| self.model.cohesive_states(ci))
            .collect();
        let xref: Vec<[f64; 2]> = r.nodes.iter().map(|&g| x0[g]).collect();
        let u0: Vec<[f64; 2]> = r.nodes.iter().map(|&g| [u[2 * g], u[2 * g + 1]]).collect();
        let coh_force = |du: &[[f64; 2]], force: &mut [[f64; 2]]| {
            for (j, &(ci, loc, weight)) in cohesives.iter().enumerate() {
                let Some(st) = states[j] else { continue };
                let mut xc = [[0.0; 2]; 4];
                let mut uc = [[0.0; 2]; 4];
                for k in 0..4 {
                    let i = loc[k];
                    uc[k] = [u0[i][0] + du[i][0], u0[i][1] + du[i][1]];
                    xc[k] = [xref[i][0] + uc[k][0], xref[i][1] + uc[k][1]];
                }
                let Some((t, n)) = hydrofrac_fem::cohesive::frame(&xc) else {
                    continue;
                };
                let mut f = [[0.0; 2]; 4];
                for q in 0..2 {
                    let (dn, dt) = hydrofrac_fem::cohesive::separations(&uc, t, n, q);
                    let resp = laws[ci].evaluate(&st[q], dn, dt);
                    hydrofrac_fem::cohesive::add_forces(
                        &mut f,
                        t,
                        n,
                        q,
                        weight,
                        resp.traction_n,
                        resp.traction_t,
                    );
                }
                for k in 0..4 {
                    force[loc[k]][0] -= f[k][0];
                    force[loc[k]][1] -= f[k][1];
                }
            }
        };
        let minv: Vec<f64> = r.nodes.iter().map(|&g| 1.0 / m[g]).collect();
        let cd = if self.rekick {
            self.model.mass_damping()
        } else {
            0.0
        };
        let mut du = vec![[0.0; 2]; nl];
        let mut vel: Vec<[f64; 2]> = r.nodes.iter().map(|&g| [v[2 * g], v[2 * g + 1]]).collect();
        let mut force = f_first;
        coh_force(&du, &mut force);
        for _ in 0..k {
            for i in 0..nl {
                for c in 0..2 {
                    if free[i][c] {
                        vel[i][c] += 0.5 * h * (force[i][c] * minv[i] - cd * vel[i][c]);
                        du[i][c] += h * vel[i][c];
                    } else {
                        vel[i][c] = 0.0;
                    }
                }
            }
            // F = F0 − K du
            force.clone_from(&f0);
            for (e, tri) in r.conn.iter().enumerate() {
                let ue =
                    hydrofrac_fem::element::displacements(du.as_flattened(), tri.map(|n| n as u32));
                let g = &r.grad[e];
                let sig = hydrofrac_fem::element::stress(
                    d,
                    hydrofrac_fem::element::strain(g, &ue),
                    [0.0; 3],
                );
                let f = hydrofrac_fem::element::force(g, sig, r.at[e]);
                for (a, &n) in tri.iter().enumerate() {
                    force[n][0] -= f[2 * a];
                    force[n][1] -= f[2 * a + 1];
                }
            }
            coh_force(&du, &mut force);
            for i in 0..nl {
                for c in 0..2 {
                    if free[i][c] {
                        vel[i][c] =
                            (vel[i][c] + 0.5 * h * force[i][c] * minv[i]) / (1.0 + 0.5 * h * cd);
                    }
                }
            }
        }
        r.nodes
            .iter()
            .enumerate()
            .map(|(i, &g)| [u[2 * g] + du[i][0], u[2 * g + 1] + du[i][1]])
            .collect()
    }

    fn face(
        &self,
        ids: &[NodeId],
        predict: Option<(f64, u64)>,
        ring_u: Option<&[[f64; 2]]>,
    ) -> FacePolyline {
        let mesh = self.model.mesh();
        let x0 = mesh.coordinates();
        let u = self.model.displacement();
        let v = self.model.velocity();
        let m = self.model.mass();
        let (fe, fi, fc) = (
            self.model.external_force(),
            self.model.internal_force(),
            self.model.cohesive_force(),
        );
        let cons = self.model.constraints();
        let mut out = FacePolyline {
            node_ids: ids.iter().map(|&n| n as usize).collect(),
            positions: Vec::with_capacity(ids.len()),
            velocities: Vec::with_capacity(ids.len()),
            inverse_masses: Vec::with_capacity(ids.len()),
        };
        for &n in ids {
            let n = n as usize;
            let mut x = [x0[n][0] + u[2 * n], x0[n][1] + u[2 * n + 1]];
            let vel = [v[2 * n], v[2 * n + 1]];
            let from_ring =
                ring_u.and_then(|ru| self.ring.nodes.binary_search(&n).ok().map(|i| ru[i]));
            if let (Some(_), Some(up)) = (predict, from_ring) {
                x = [x0[n][0] + up[0], x0[n][1] + up[1]];
            } else if let Some((h, k)) = predict {
                let t = h * k as f64;
                for d in 0..2 {
                    let i = 2 * n + d;
                    let fe_i = if self.held.is_some() {
                        self.fe_before.get(i).copied().unwrap_or(0.0)
                    } else {
                        fe[i]
                    };
                    let a = if cons[i] == hydrofrac_fem::Constraint::Free {
                        (fe_i - fi[i] - fc[i]) / m[n]
                    } else {
                        0.0
                    };
                    x[d] += t * vel[d] + 0.5 * t * t * a;
                }
            }
            out.positions.push(x);
            out.velocities.push(vel);
            out.inverse_masses.push(1.0 / m[n]);
        }
        out
    }

    fn boundary_at(&self, predict: Option<(f64, u64)>) -> SolidBoundary {
        let mesh = self.model.mesh();
        let w = self.well_node as usize;
        let x0 = mesh.coordinates()[w];
        let u = self.model.displacement();
        let v = self.model.velocity();
        let mut time = self.model.time();
        if let Some((h, k)) = predict {
            time += h * k as f64;
        }
        let cracks = if self.cache.facets.is_empty() {
            vec![]
        } else {
            let ring_u = match predict {
                Some((h, k)) if self.ring_depth > 0 && !self.ring.nodes.is_empty() => {
                    Some(self.ring_free_motion(h, k))
                }
                _ => None,
            };
            let mut upper = self.face(&self.cache.upper, predict, ring_u.as_deref());
            let mut lower = self.face(&self.cache.lower, predict, ring_u.as_deref());
            if predict.is_some() && self.limiter {
                // limiter: a predicted gap may not shrink below half the current one (a free
                // prediction knows nothing of the fluid holding the faces apart; without the
                // limiter a fast closing transient could close a wet cell in the prediction)
                let now_u = self.face(&self.cache.upper, None, None);
                let now_l = self.face(&self.cache.lower, None, None);
                for k in 0..upper.len() {
                    let g0 = [
                        now_u.positions[k][0] - now_l.positions[k][0],
                        now_u.positions[k][1] - now_l.positions[k][1],
                    ];
                    let g1 = [
                        upper.positions[k][0] - lower.positions[k][0],
                        upper.positions[k][1] - lower.positions[k][1],
                    ];
                    let n0 = (g0[0] * g0[0] + g0[1] * g0[1]).sqrt();
                    if n0 <= 0.0 {
                        continue;
                    }
                    let along = (g1[0] * g0[0] + g1[1] * g0[1]) / n0;
                    if along < 0.5 * n0 {
                        let add = 0.5 * (0.5 * n0 - along) / n0;
                        for d in 0..2 {
                            upper.positions[k][d] += add * g0[d];
                            lower.positions[k][d] -= add * g0[d];
                        }
                    }
                }
            }
            vec![CrackFaces {
                upper,
                lower,
                well_station: self.cache.well_station,
            }]
        };
        SolidBoundary {
            time,
            cracks,
            well: Well {
                position: [x0[0] + u[2 * w], x0[1] + u[2 * w + 1]],
                velocity: [v[2 * w], v[2 * w + 1]],
            },
        }
    }
}

impl<L: CohesiveLaw> SolidModel for FemSolid<L> {
    type Error = FemAdapterError;

    fn stable_time_step(&self) -> f64 {
        self.dt
    }

    fn boundary(&self) -> SolidBoundary {
        self.boundary_at(None)
    }

    fn predicted_boundary(&self, h: f64, n: u64) -> SolidBoundary {
        self.boundary_at(Some((h, n)))
    }

    fn response_time2(&self, h: f64, theta: &[f64]) -> f64 {
        let n = theta.len();
        let lag = if self.held.is_some() || self.rekick {
            0.0
        } else {
            0.5
        };
        let damp = if self.rekick {
            1.0 / (1.0 + 0.5 * h * self.model.mass_damping())
        } else {
            1.0
        };
        damp * h
            * h
            * theta
                .iter()
                .enumerate()
                .map(|(k, th)| th * ((n - k) as f64 - lag))
                .sum::<f64>()
    }

    fn apply_loads(&mut self, loads: &FaceLoads) -> Result<(), Self::Error> {
        let Some(l) = loads.cracks.first() else {
            return Ok(());
        };
        if !l.upper_nodal.is_empty() || !l.lower_nodal.is_empty() {
            return self.apply_nodal_loads(l);
        }
        let nf = l.upper.len();
        let Some((facets, normals)) = self.lists.get(&nf).filter(|_| l.lower.len() == nf) else {
            return Err(FemAdapterError::Loads {
                reason: "one traction per crack facet and face of an exported boundary expected",
            });
        };
        let mut list = Vec::with_capacity(nf);
        for k in 0..nf {
            let n = normals[k];
            let (tu, tl) = (l.upper[k], l.lower[k]);
            let p = 0.5 * ((tu[0] * n[0] + tu[1] * n[1]) - (tl[0] * n[0] + tl[1] * n[1]));
            let su = (-tu[0] * n[1] + tu[1] * n[0]).abs();
            let sl = (-tl[0] * n[1] + tl[1] * n[0]).abs();
            self.dropped_shear = self.dropped_shear.max(su).max(sl);
            list.push((facets[k], p));
        }
        if let Some(held) = self.held.as_mut() {
            for (f, p) in list.iter_mut() {
                let l = 2.0 * *p - held.get(f).copied().unwrap_or(0.0);
                held.insert(*f, l);
                *p = l;
            }
        }
        // segment tractions after face-node forces (a caller switching fluids): the node
        // forces are cleared
        let clear_nodal = std::mem::take(&mut self.nodal_loaded);
        self.set_loads(|m| {
            if clear_nodal {
                m.set_nodal_forces(&[])?;
            }
            m.set_facet_pressures(&list)
        })
    }

    fn advance(&mut self, dt: f64) -> Result<(), Self::Error> {
        self.model.step_with(dt)?;
        self.after_step(dt);
        Ok(())
    }

    /// Begins the FEM step ([`Model::begin_step`]); a step that inserts cohesive elements
    /// (changes the faces) is finished at once (`false`), any other is left for
    /// [`SolidModel::finish_advance`] (`true`): its faces are then final.
    fn begin_advance(&mut self, dt: f64) -> Result<bool, Self::Error> {
        if self.model.begin_step(dt)? {
            self.model.finish_step()?;
            self.after_step(dt);
            return Ok(false);
        }
        self.last_step = Some(dt);
        Ok(true)
    }

    fn finish_advance(&mut self) -> Result<(), Self::Error> {
        self.model.finish_step()?;
        let dt = self.model.last_time_step();
        self.after_step(dt);
        Ok(())
    }
}

impl<L: CohesiveLaw> FemSolid<L> {
    /// After a step of `dt`: the step size the next rekick takes, the stable-step estimate
    /// after new cohesive elements, the crack's face lists.
    fn after_step(&mut self, dt: f64) {
        self.last_step = Some(dt);
        let nc = self.model.mesh().num_cohesives();
        if nc != self.last_estimate.1
            && self.model.steps() >= self.last_estimate.0 + self.refresh_steps
        {
            let bound = self.model.safety_factor() * 2.0 / self.model.lambda_upper_bound().sqrt();
            if bound >= self.required_step {
                self.dt = bound;
                self.bound_certified += 1;
            } else {
                self.dt = self.model.stable_time_step().automatic;
                self.estimates += 1;
            }
            self.last_estimate = (self.model.steps(), nc);
        }
        self.refresh_cache();
    }
}
