//! The mesh: flat arrays, adjacency, validation, cohesive insertion.

use crate::error::TopoError;
use std::collections::BTreeMap;

/// Node id (index into [`Mesh::coordinates`]).
pub type NodeId = u32;
/// Bulk (T3) element id.
pub type ElementId = u32;
/// Facet (edge) id; stable for the life of the mesh.
pub type FacetId = u32;
/// Cohesive element id (index into [`Mesh::cohesives`]).
pub type CohesiveId = u32;

/// Sentinel for "no element" in the flat arrays.
pub(crate) const NONE: u32 = u32::MAX;
/// Facet code: unfractured interior facet.
const CODE_INTERIOR: u32 = u32::MAX;
/// Facet code: boundary facet.
const CODE_BOUNDARY: u32 = u32::MAX - 1;
/// Facet code: traction-free cut.
const CODE_CUT: u32 = u32::MAX - 2;
/// Largest id usable by any entity (the top few values are sentinels).
pub(crate) const MAX_ID: usize = (u32::MAX - 3) as usize;

/// Shape tolerance: an element is degenerate when `|A| <= SHAPE_TOL * longest_edge²`
/// (its height is below `2e-10` of its longest edge, i.e. it is collinear to within round-off
/// amplified ~1e6 times; its stiffness condition number would exceed ~1e10).
pub const SHAPE_TOL: f64 = 1e-10;
/// Size tolerance: an element is tiny when `|A| <= SIZE_TOL * mean element area`
/// (such an element would cut the explicit stable time step by a factor > 1e6).
pub const SIZE_TOL: f64 = 1e-12;

/// The state of a facet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FacetKind {
    /// Unfractured facet between two bulk elements.
    Interior,
    /// Facet with a single bulk element (domain boundary).
    Boundary,
    /// Fractured facet carrying the cohesive element with this id.
    Cohesive(CohesiveId),
    /// Fractured, traction-free facet (pre-notch, well slot) without a cohesive element.
    Cut,
}

impl FacetKind {
    /// True for [`FacetKind::Cohesive`] and [`FacetKind::Cut`].
    pub fn is_fractured(self) -> bool {
        matches!(self, FacetKind::Cohesive(_) | FacetKind::Cut)
    }
}

/// A 4-node cohesive element on a fractured facet.
///
/// `minus[i]` and `plus[i]` coincide in the reference configuration. The minus face belongs to
/// `facet_elements(facet)[0]`, which traverses `minus[0] → minus[1]` counter-clockwise. The unit
/// normal `n = (t_y, −t_x)`, `t = unit(x(minus[1]) − x(minus[0]))`, points from the minus side
/// into the plus side; the opening is `(u(plus) − u(minus))·n`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CohesiveElement {
    /// The facet it sits on.
    pub facet: FacetId,
    /// Minus-side nodes (current ids).
    pub minus: [NodeId; 2],
    /// Plus-side nodes (current ids), paired with `minus`.
    pub plus: [NodeId; 2],
}

/// A node created by duplication.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NewNode {
    /// The new node's id (`>=` the node count before the insertion).
    pub node: NodeId,
    /// The node it was copied from (same reference coordinates).
    pub parent: NodeId,
}

/// What one insertion or cut changed — enough for a FEM to copy nodal fields (u, v, a, fixity)
/// from `parent` to `node` and re-lump the masses of both from their now separate element sets.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InsertionRecord {
    /// The fractured facet.
    pub facet: FacetId,
    /// The new cohesive element (`None` for a cut).
    pub cohesive: Option<CohesiveId>,
    /// Nodes created, in creation order (0, 1 or 2 in 2D).
    pub new_nodes: Vec<NewNode>,
    /// Bulk elements whose connectivity now uses a new node (ascending, each once).
    pub relinked_elements: Vec<ElementId>,
}

/// The topological mesh of T3 bulk elements, facets and 4-node cohesive elements.
///
/// Storage (structure of arrays, all `u32` ids):
/// * `coords[n]`, `elems[e]` (CCW node triples), `elem_facets[e][k]` (facet joining local nodes
///   `k` and `(k+1)%3`);
/// * per facet: its `[minus, plus]` elements, its local index in each, a state code and a
///   `may_fracture` flag — facets are explicit with ids `0..num_facets()` fixed at construction;
/// * per node: a slice `[start, start+len)` of one fan array listing the elements that use it.
///   All copies of an original node share the original's slice, each owning a contiguous part,
///   so duplication is an in-place partition of `O(valence)` and the array never grows.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub(crate) coords: Vec<[f64; 2]>,
    pub(crate) elems: Vec<[NodeId; 3]>,
    pub(crate) elem_facets: Vec<[FacetId; 3]>,
    pub(crate) facet_elems: Vec<[ElementId; 2]>,
    pub(crate) facet_local: Vec<[u8; 2]>,
    pub(crate) facet_code: Vec<u32>,
    pub(crate) may_fracture: Vec<bool>,
    pub(crate) fan_start: Vec<u32>,
    pub(crate) fan_len: Vec<u32>,
    pub(crate) fan: Vec<ElementId>,
    pub(crate) num_original_nodes: usize,
    /// Parent of node `num_original_nodes + i`.
    pub(crate) parent: Vec<NodeId>,
    /// Original node of node `num_original_nodes + i`.
    pub(crate) origin: Vec<NodeId>,
    /// Original node lies on the domain boundary (has two boundary facets).
    pub(crate) on_boundary: Vec<bool>,
    pub(crate) cohesives: Vec<CohesiveElement>,
    /// Fractured facets in insertion order.
    pub(crate) fractured: Vec<FacetId>,
    pub(crate) node_sets: BTreeMap<String, Vec<NodeId>>,
    pub(crate) facet_sets: BTreeMap<String, Vec<FacetId>>,
    pub(crate) element_sets: BTreeMap<String, Vec<ElementId>>,
}

/// Signed area (m²) of the triangle `a, b, c`: positive when counter-clockwise.
///
/// ```
/// let a = hydrofrac_topo::signed_area([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
/// assert_eq!(a, 0.5);
/// ```
pub fn signed_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Adds the set `name` (sorted, deduplicated) to `sets`: `SetExists` if the name is taken,
/// `out_of_range(id)` for the first id `>= len`.
fn add_set(
    sets: &mut BTreeMap<String, Vec<u32>>,
    kind: &'static str,
    name: &str,
    mut ids: Vec<u32>,
    len: usize,
    out_of_range: impl Fn(u32) -> TopoError,
) -> Result<(), TopoError> {
    if sets.contains_key(name) {
        return Err(TopoError::SetExists {
            kind,
            name: name.to_string(),
        });
    }
    if let Some(&id) = ids.iter().find(|&&id| id as usize >= len) {
        return Err(out_of_range(id));
    }
    ids.sort_unstable();
    ids.dedup();
    sets.insert(name.to_string(), ids);
    Ok(())
}

#[inline]
fn local_of(t: &[NodeId; 3], v: NodeId) -> Option<usize> {
    t.iter().position(|&x| x == v)
}

impl Mesh {
    /// Builds a mesh from coordinates (m) and triangle connectivity.
    ///
    /// Validates, in this order: sizes, non-finite coordinates, node indices, repeated nodes,
    /// degenerate or tiny elements (`|A| <= 1e-10·longest_edge²` or `<= 1e-12·mean area`),
    /// duplicate elements, facets shared by more than two elements, overlapping neighbours,
    /// unused nodes, non-manifold nodes. Clockwise triangles are reoriented counter-clockwise
    /// (nodes 1 and 2 swapped). Facet ids are assigned in order of first appearance scanning
    /// elements and their local facets in ascending order; the minus element of a facet is the
    /// lower element id.
    pub fn from_triangles(
        coords: Vec<[f64; 2]>,
        triangles: Vec<[usize; 3]>,
    ) -> Result<Mesh, TopoError> {
        let nn = coords.len();
        let ne = triangles.len();
        if nn < 3 || ne == 0 {
            return Err(TopoError::EmptyMesh {
                nodes: nn,
                elements: ne,
            });
        }
        if nn > MAX_ID {
            return Err(TopoError::TooLarge {
                what: "nodes",
                count: nn,
                max: MAX_ID,
            });
        }
        // 3 facets per element at most; keep facet ids addressable too.
        if ne > MAX_ID / 3 {
            return Err(TopoError::TooLarge {
                what: "elements",
                count: ne,
                max: MAX_ID / 3,
            });
        }
        for (i, c) in coords.iter().enumerate() {
            if !(c[0].is_finite() && c[1].is_finite()) {
                return Err(TopoError::NonFiniteCoordinate { node: i });
            }
        }
        let mut elems: Vec<[NodeId; 3]> = Vec::with_capacity(ne);
        let mut total_area = 0.0;
        let mut areas = Vec::with_capacity(ne);
        for (e, t) in triangles.iter().enumerate() {
            for &n in t {
                if n >= nn {
                    return Err(TopoError::NodeIndexOutOfRange {
                        element: e,
                        node: n,
                        num_nodes: nn,
                    });
                }
            }
            if t[0] == t[1] || t[0] == t[2] {
                return Err(TopoError::RepeatedNode {
                    element: e,
                    node: t[0],
                });
            }
            if t[1] == t[2] {
                return Err(TopoError::RepeatedNode {
                    element: e,
                    node: t[1],
                });
            }
            let (a, b, c) = (coords[t[0]], coords[t[1]], coords[t[2]]);
            let s = signed_area(a, b, c);
            let lmax2 = dist2(a, b).max(dist2(b, c)).max(dist2(c, a));
            let bound = SHAPE_TOL * lmax2;
            if s.is_nan() || s.abs() <= bound {
                return Err(TopoError::DegenerateElement {
                    element: e,
                    area: s.abs(),
                    min_area: bound,
                });
            }
            total_area += s.abs();
            areas.push(s.abs());
            if s > 0.0 {
                elems.push([t[0] as u32, t[1] as u32, t[2] as u32]);
            } else {
                elems.push([t[0] as u32, t[2] as u32, t[1] as u32]);
            }
        }
        let mean = total_area / ne as f64;
        for (e, &a) in areas.iter().enumerate() {
            if a <= SIZE_TOL * mean {
                return Err(TopoError::DegenerateElement {
                    element: e,
                    area: a,
                    min_area: SIZE_TOL * mean,
                });
            }
        }
        drop(areas);

        // Node -> element CSR (counting sort; elements ascending within a node).
        let mut fan_len = vec![0u32; nn];
        for t in &elems {
            for &n in t {
                fan_len[n as usize] += 1;
            }
        }
        if let Some(n) = fan_len.iter().position(|&c| c == 0) {
            return Err(TopoError::UnusedNode { node: n });
        }
        let mut fan_start = vec![0u32; nn];
        let mut acc = 0u32;
        for n in 0..nn {
            fan_start[n] = acc;
            acc += fan_len[n];
        }
        let mut fill = fan_start.clone();
        let mut fan = vec![0u32; acc as usize];
        for (e, t) in elems.iter().enumerate() {
            for &n in t {
                fan[fill[n as usize] as usize] = e as u32;
                fill[n as usize] += 1;
            }
        }
        drop(fill);

        // Facets.
        let mut elem_facets = vec![[NONE; 3]; ne];
        // Euler: facets = (3·elements + boundary facets)/2 <= (3·elements + nodes)/2.
        let cap = (3 * ne + nn) / 2 + 2;
        let mut facet_elems: Vec<[u32; 2]> = Vec::with_capacity(cap);
        let mut facet_local: Vec<[u8; 2]> = Vec::with_capacity(cap);
        for e in 0..ne {
            let t = elems[e];
            for k in 0..3 {
                if elem_facets[e][k] != NONE {
                    continue;
                }
                let a = t[k];
                let b = t[(k + 1) % 3];
                let c = t[(k + 2) % 3];
                let fid = facet_elems.len() as u32;
                let mut count = 1usize;
                let mut other: Option<(usize, usize)> = None;
                let (s, l) = (fan_start[a as usize] as usize, fan_len[a as usize] as usize);
                for &e2 in &fan[s..s + l] {
                    let e2 = e2 as usize;
                    if e2 == e {
                        continue;
                    }
                    let t2 = elems[e2];
                    if let Some(jb) = local_of(&t2, b) {
                        count += 1;
                        if local_of(&t2, c).is_some() {
                            return Err(TopoError::DuplicateElement {
                                element: e.max(e2),
                                duplicate_of: e.min(e2),
                            });
                        }
                        // e2 must traverse b -> a.
                        if t2[(jb + 1) % 3] != a {
                            return Err(TopoError::OverlappingElements {
                                elements: [e.min(e2), e.max(e2)],
                                nodes: [a as usize, b as usize],
                            });
                        }
                        other = Some((e2, jb));
                    }
                }
                if count > 2 {
                    return Err(TopoError::FacetSharedByMoreThanTwo {
                        element: e,
                        nodes: [a as usize, b as usize],
                        count,
                    });
                }
                elem_facets[e][k] = fid;
                match other {
                    Some((e2, jb)) => {
                        elem_facets[e2][jb] = fid;
                        facet_elems.push([e as u32, e2 as u32]);
                        facet_local.push([k as u8, jb as u8]);
                    }
                    None => {
                        facet_elems.push([e as u32, NONE]);
                        facet_local.push([k as u8, 0]);
                    }
                }
            }
        }
        let nf = facet_elems.len();
        facet_elems.shrink_to_fit();
        facet_local.shrink_to_fit();
        let facet_code: Vec<u32> = facet_elems
            .iter()
            .map(|fe| {
                if fe[1] == NONE {
                    CODE_BOUNDARY
                } else {
                    CODE_INTERIOR
                }
            })
            .collect();
        let may_fracture: Vec<bool> = facet_code.iter().map(|&c| c == CODE_INTERIOR).collect();

        let mut mesh = Mesh {
            coords,
            elems,
            elem_facets,
            facet_elems,
            facet_local,
            facet_code,
            may_fracture,
            fan_start,
            fan_len,
            fan,
            num_original_nodes: nn,
            parent: Vec::new(),
            origin: Vec::new(),
            on_boundary: vec![false; nn],
            cohesives: Vec::new(),
            fractured: Vec::new(),
            node_sets: BTreeMap::new(),
            facet_sets: BTreeMap::new(),
            element_sets: BTreeMap::new(),
        };
        // Boundary count per node and manifoldness.
        let mut nb = vec![0u8; nn];
        for f in 0..nf {
            if mesh.facet_code[f] == CODE_BOUNDARY {
                let [a, b] = mesh.facet_nodes(f as u32);
                nb[a as usize] = nb[a as usize].saturating_add(1);
                nb[b as usize] = nb[b as usize].saturating_add(1);
            }
        }
        #[allow(clippy::needless_range_loop)]
        for n in 0..nn {
            let comps = mesh.count_fan_components(n as u32);
            if comps != 1 || !(nb[n] == 0 || nb[n] == 2) {
                return Err(TopoError::NonManifoldNode {
                    node: n,
                    components: comps.max(1 + (nb[n] as usize > 2) as usize),
                });
            }
            mesh.on_boundary[n] = nb[n] == 2;
        }
        Ok(mesh)
    }

    /// Number of edge-connected components of the fan of `n` (walking only across unfractured
    /// interior facets). `O(valence)`.
    pub(crate) fn count_fan_components(&self, n: NodeId) -> usize {
        let fan = self.elements_around_node(n);
        let mut seen = vec![false; fan.len()];
        let mut comps = 0;
        for i in 0..fan.len() {
            if seen[i] {
                continue;
            }
            comps += 1;
            let mut stack = vec![fan[i]];
            seen[i] = true;
            while let Some(e) = stack.pop() {
                let t = self.elems[e as usize];
                let Some(k) = local_of(&t, n) else { continue };
                for kf in [k, (k + 2) % 3] {
                    let f = self.elem_facets[e as usize][kf] as usize;
                    if self.facet_code[f] != CODE_INTERIOR {
                        continue;
                    }
                    let o = self.other_element(f, e);
                    if let Some(j) = fan.iter().position(|&x| x == o)
                        && !seen[j]
                    {
                        seen[j] = true;
                        stack.push(o);
                    }
                }
            }
        }
        comps
    }

    /// Number of nodes (original plus duplicated).
    pub fn num_nodes(&self) -> usize {
        self.coords.len()
    }
    /// Number of nodes of the mesh as built (before any duplication).
    pub fn num_original_nodes(&self) -> usize {
        self.num_original_nodes
    }
    /// Number of bulk (T3) elements.
    pub fn num_elements(&self) -> usize {
        self.elems.len()
    }
    /// Number of facets (edges); constant for the life of the mesh.
    pub fn num_facets(&self) -> usize {
        self.facet_elems.len()
    }
    /// Number of cohesive elements.
    pub fn num_cohesives(&self) -> usize {
        self.cohesives.len()
    }
    /// Reference coordinates by node id (m); a duplicated node has its parent's coordinates.
    pub fn coordinates(&self) -> &[[f64; 2]] {
        &self.coords
    }
    /// Current connectivity (after relinking), counter-clockwise.
    pub fn elements(&self) -> &[[NodeId; 3]] {
        &self.elems
    }
    /// Current nodes of element `e` (CCW). Panics if `e` is out of range (an indexing error).
    pub fn element_nodes(&self, e: ElementId) -> [NodeId; 3] {
        self.elems[e as usize]
    }
    /// Facets of element `e`: facet `k` joins local nodes `k` and `(k+1)%3`.
    pub fn element_facets(&self, e: ElementId) -> [FacetId; 3] {
        self.elem_facets[e as usize]
    }
    /// Signed area of element `e` in the reference configuration (m², positive).
    pub fn element_area(&self, e: ElementId) -> f64 {
        let t = self.elems[e as usize];
        signed_area(
            self.coords[t[0] as usize],
            self.coords[t[1] as usize],
            self.coords[t[2] as usize],
        )
    }
    /// The bulk element across local facet `k` of element `e` (`None` on the boundary). Also
    /// returns the neighbour across a fractured facet; check [`Mesh::facet_kind`]. `O(1)`.
    pub fn element_across(&self, e: ElementId, k: usize) -> Option<ElementId> {
        let o = self.other_element(self.elem_facets[e as usize][k] as usize, e);
        (o != NONE).then_some(o)
    }
    /// The element of facet `f` that is not `e` (`NONE` across a boundary facet).
    #[inline]
    fn other_element(&self, f: usize, e: ElementId) -> ElementId {
        let fe = self.facet_elems[f];
        if fe[0] == e { fe[1] } else { fe[0] }
    }
    /// `[minus, plus]`: minus traverses the facet in [`Mesh::facet_nodes`] order (CCW); plus is
    /// the element on the other side (`None` on the boundary).
    pub fn facet_elements(&self, f: FacetId) -> [Option<ElementId>; 2] {
        let fe = self.facet_elems[f as usize];
        [Some(fe[0]), (fe[1] != NONE).then_some(fe[1])]
    }
    /// Local facet index of `f` in its `[minus, plus]` elements (plus entry meaningless on the
    /// boundary).
    pub fn facet_local_indices(&self, f: FacetId) -> [usize; 2] {
        let l = self.facet_local[f as usize];
        [l[0] as usize, l[1] as usize]
    }
    /// The facet's two nodes as seen from the minus element (current ids on the minus side).
    pub fn facet_nodes(&self, f: FacetId) -> [NodeId; 2] {
        let e = self.facet_elems[f as usize][0] as usize;
        let k = self.facet_local[f as usize][0] as usize;
        let t = self.elems[e];
        [t[k], t[(k + 1) % 3]]
    }
    /// The facet's two nodes as seen from the plus element, paired with [`Mesh::facet_nodes`]
    /// (entry `i` coincides with `facet_nodes(f)[i]`); `None` on the boundary.
    pub fn facet_nodes_plus(&self, f: FacetId) -> Option<[NodeId; 2]> {
        let e = self.facet_elems[f as usize][1];
        if e == NONE {
            return None;
        }
        let k = self.facet_local[f as usize][1] as usize;
        let t = self.elems[e as usize];
        Some([t[(k + 1) % 3], t[k]])
    }
    /// Length of facet `f` in the reference configuration (m).
    pub fn facet_length(&self, f: FacetId) -> f64 {
        let [a, b] = self.facet_nodes(f);
        dist2(self.coords[a as usize], self.coords[b as usize]).sqrt()
    }
    /// The facet's state.
    pub fn facet_kind(&self, f: FacetId) -> FacetKind {
        match self.facet_code[f as usize] {
            CODE_INTERIOR => FacetKind::Interior,
            CODE_BOUNDARY => FacetKind::Boundary,
            CODE_CUT => FacetKind::Cut,
            c => FacetKind::Cohesive(c),
        }
    }
    /// Whether a cohesive element may be inserted at `f` (true initially for every interior
    /// facet; false for boundary and fractured facets).
    pub fn facet_may_fracture(&self, f: FacetId) -> bool {
        self.may_fracture[f as usize]
    }
    /// Sets the may-fracture flag; `true` is only accepted on unfractured interior facets.
    pub fn set_facet_may_fracture(&mut self, f: FacetId, may: bool) -> Result<(), TopoError> {
        self.check_facet(f)?;
        if may && self.facet_code[f as usize] != CODE_INTERIOR {
            return Err(TopoError::CannotAllowFracture { facet: f });
        }
        self.may_fracture[f as usize] = may;
        Ok(())
    }
    /// All boundary facets, each once, ascending id. `O(num_facets)`.
    pub fn boundary_facets(&self) -> Vec<FacetId> {
        (0..self.num_facets() as u32)
            .filter(|&f| self.facet_code[f as usize] == CODE_BOUNDARY)
            .collect()
    }
    /// All facets that are fractured (cohesive or cut), in insertion order.
    pub fn fractured_facets(&self) -> &[FacetId] {
        &self.fractured
    }
    /// Bulk elements using node `n` (its fan). `O(1)`; order unspecified but deterministic.
    pub fn elements_around_node(&self, n: NodeId) -> &[ElementId] {
        let s = self.fan_start[n as usize] as usize;
        &self.fan[s..s + self.fan_len[n as usize] as usize]
    }
    /// Facets incident to node `n` through its elements, ascending, each once. `O(valence)`.
    pub fn facets_around_node(&self, n: NodeId) -> Vec<FacetId> {
        let mut out = Vec::with_capacity(2 * self.fan_len[n as usize] as usize + 2);
        for &e in self.elements_around_node(n) {
            let t = self.elems[e as usize];
            if let Some(k) = local_of(&t, n) {
                out.push(self.elem_facets[e as usize][k]);
                out.push(self.elem_facets[e as usize][(k + 2) % 3]);
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
    /// The node `n` was copied from (`None` for an original node).
    pub fn node_parent(&self, n: NodeId) -> Option<NodeId> {
        let n = n as usize;
        (n >= self.num_original_nodes).then(|| self.parent[n - self.num_original_nodes])
    }
    /// The original node (as built) that `n` descends from (`n` itself when original).
    pub fn node_origin(&self, n: NodeId) -> NodeId {
        let i = n as usize;
        if i >= self.num_original_nodes {
            self.origin[i - self.num_original_nodes]
        } else {
            n
        }
    }
    /// Whether the original node of `n` lies on the domain boundary.
    pub fn node_on_boundary(&self, n: NodeId) -> bool {
        self.on_boundary[self.node_origin(n) as usize]
    }
    /// The cohesive elements, by id.
    pub fn cohesives(&self) -> &[CohesiveElement] {
        &self.cohesives
    }
    /// Named node set (ascending ids). Kept right after duplication: a copy joins every set its
    /// parent is in.
    pub fn node_set(&self, name: &str) -> Option<&[NodeId]> {
        self.node_sets.get(name).map(|v| v.as_slice())
    }
    /// Named facet set (ascending ids; facet ids never change).
    pub fn facet_set(&self, name: &str) -> Option<&[FacetId]> {
        self.facet_sets.get(name).map(|v| v.as_slice())
    }
    /// Named element set (ascending ids; element ids never change).
    pub fn element_set(&self, name: &str) -> Option<&[ElementId]> {
        self.element_sets.get(name).map(|v| v.as_slice())
    }
    /// Names of the node sets, ascending.
    pub fn node_set_names(&self) -> Vec<&str> {
        self.node_sets.keys().map(|s| s.as_str()).collect()
    }
    /// Names of the facet sets, ascending.
    pub fn facet_set_names(&self) -> Vec<&str> {
        self.facet_sets.keys().map(|s| s.as_str()).collect()
    }
    /// Names of the element sets, ascending.
    pub fn element_set_names(&self) -> Vec<&str> {
        self.element_sets.keys().map(|s| s.as_str()).collect()
    }
    /// Adds a named node set (sorted, deduplicated). Current nodes are accepted; if a node has
    /// copies, only the given ids are included (future copies of members join automatically).
    pub fn add_node_set(&mut self, name: &str, nodes: Vec<NodeId>) -> Result<(), TopoError> {
        let num_nodes = self.num_nodes();
        add_set(
            &mut self.node_sets,
            "node",
            name,
            nodes,
            num_nodes,
            |node| TopoError::NodeOutOfRange { node, num_nodes },
        )
    }
    /// Adds a named facet set (sorted, deduplicated).
    pub fn add_facet_set(&mut self, name: &str, facets: Vec<FacetId>) -> Result<(), TopoError> {
        let num_facets = self.num_facets();
        add_set(
            &mut self.facet_sets,
            "facet",
            name,
            facets,
            num_facets,
            |facet| TopoError::FacetOutOfRange { facet, num_facets },
        )
    }
    /// Adds a named element set (sorted, deduplicated).
    pub fn add_element_set(
        &mut self,
        name: &str,
        elements: Vec<ElementId>,
    ) -> Result<(), TopoError> {
        let num_elements = self.num_elements();
        add_set(
            &mut self.element_sets,
            "element",
            name,
            elements,
            num_elements,
            |element| TopoError::ElementOutOfRange {
                element,
                num_elements,
            },
        )
    }

    /// Reserves room for `nodes` more duplicated nodes and `cohesives` more cohesive elements,
    /// so that the next insertions never reallocate the per-node arrays (whose one-off doubling
    /// otherwise costs `O(num_nodes)` once).
    ///
    /// **Callers planning many insertions** (a FEM with an insertion budget) should call this
    /// once, right after building the mesh. Each insertion or cut adds one cohesive element (a
    /// cut none) and at most two nodes; a single crack of `k` facets adds at most `k + 1`
    /// nodes (`k − 1` for an interior crack, `k` from one boundary), so
    /// `mesh.reserve(k + 1, k)` covers it; `mesh.reserve(2 * k, k)` covers any `k`
    /// insertions. The fan array never grows, and the sets are not affected. Without it the
    /// results are identical; only the first duplication pays a one-off copy (measured in
    /// `docs/performance/topo.md`: 2.15× vs 1.20× the 10k-insertion time at 1M elements).
    pub fn reserve(&mut self, nodes: usize, cohesives: usize) {
        self.coords.reserve(nodes);
        self.fan_start.reserve(nodes);
        self.fan_len.reserve(nodes);
        self.parent.reserve(nodes);
        self.origin.reserve(nodes);
        self.cohesives.reserve(cohesives);
        self.fractured.reserve(cohesives);
    }

    /// Heap bytes held by the representation (capacities of all arrays, sets excluded).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        self.coords.capacity() * size_of::<[f64; 2]>()
            + self.elems.capacity() * size_of::<[u32; 3]>()
            + self.elem_facets.capacity() * size_of::<[u32; 3]>()
            + self.facet_elems.capacity() * size_of::<[u32; 2]>()
            + self.facet_local.capacity() * size_of::<[u8; 2]>()
            + self.facet_code.capacity() * size_of::<u32>()
            + self.may_fracture.capacity()
            + self.fan_start.capacity() * 4
            + self.fan_len.capacity() * 4
            + self.fan.capacity() * 4
            + self.parent.capacity() * 4
            + self.origin.capacity() * 4
            + self.on_boundary.capacity()
            + self.cohesives.capacity() * size_of::<CohesiveElement>()
            + self.fractured.capacity() * 4
    }

    fn check_facet(&self, f: FacetId) -> Result<(), TopoError> {
        if f as usize >= self.num_facets() {
            return Err(TopoError::FacetOutOfRange {
                facet: f,
                num_facets: self.num_facets(),
            });
        }
        Ok(())
    }

    fn check_fracturable(&self, f: FacetId, cohesive: bool) -> Result<(), TopoError> {
        self.check_facet(f)?;
        match self.facet_code[f as usize] {
            CODE_BOUNDARY => Err(TopoError::BoundaryFacet { facet: f }),
            CODE_INTERIOR => {
                if cohesive && !self.may_fracture[f as usize] {
                    Err(TopoError::FacetMayNotFracture { facet: f })
                } else {
                    Ok(())
                }
            }
            _ => Err(TopoError::AlreadyFractured { facet: f }),
        }
    }

    /// Extrinsic insertion of a cohesive element at facet `f`.
    ///
    /// The facet is marked fractured; then, for each of its two nodes `v`, the bulk elements
    /// around `v` are walked from the plus element across unfractured facets. If the walk
    /// reaches the minus element, `v` stays shared (the cohesive element is pinched there);
    /// otherwise a copy `v'` is created (ids `>=` the old [`Mesh::num_nodes`]) and the walked
    /// elements — the plus side — are relinked to it. So copies of a node always equal the
    /// connected components of its fan cut along fractured facets: a boundary node splits at
    /// its first fractured facet, an interior node at its second. Nothing is renumbered.
    ///
    /// Errors: out of range, boundary, already fractured, or `may_fracture` false.
    pub fn insert_cohesive(&mut self, f: FacetId) -> Result<InsertionRecord, TopoError> {
        self.check_fracturable(f, true)?;
        self.fracture(f, true)
    }

    /// Inserts cohesive elements at many facets, processed in ascending facet id after
    /// deduplication (so the same set gives the same topology and numbering whatever the order
    /// or the thread count). All facets are checked before anything changes.
    pub fn insert_cohesives(
        &mut self,
        facets: &[FacetId],
    ) -> Result<Vec<InsertionRecord>, TopoError> {
        let mut fs = facets.to_vec();
        fs.sort_unstable();
        fs.dedup();
        for &f in &fs {
            self.check_fracturable(f, true)?;
        }
        if self.cohesives.len() + fs.len() > MAX_ID {
            return Err(TopoError::TooLarge {
                what: "cohesive elements",
                count: self.cohesives.len() + fs.len(),
                max: MAX_ID,
            });
        }
        fs.into_iter().map(|f| self.fracture(f, true)).collect()
    }

    /// A traction-free cut (pre-notch, well slot) at facet `f`, by the same duplication rule as
    /// [`Mesh::insert_cohesive`] but without a cohesive element. Ignores `may_fracture`.
    pub fn cut_facet(&mut self, f: FacetId) -> Result<InsertionRecord, TopoError> {
        self.check_fracturable(f, false)?;
        self.fracture(f, false)
    }

    /// Cuts many facets (ascending id after deduplication), checked before anything changes.
    pub fn cut_facets(&mut self, facets: &[FacetId]) -> Result<Vec<InsertionRecord>, TopoError> {
        let mut fs = facets.to_vec();
        fs.sort_unstable();
        fs.dedup();
        for &f in &fs {
            self.check_fracturable(f, false)?;
        }
        fs.into_iter().map(|f| self.fracture(f, false)).collect()
    }

    fn fracture(&mut self, f: FacetId, cohesive: bool) -> Result<InsertionRecord, TopoError> {
        if cohesive && self.cohesives.len() >= MAX_ID {
            return Err(TopoError::TooLarge {
                what: "cohesive elements",
                count: self.cohesives.len() + 1,
                max: MAX_ID,
            });
        }
        if self.coords.len() + 2 > MAX_ID {
            return Err(TopoError::TooLarge {
                what: "nodes",
                count: self.coords.len() + 2,
                max: MAX_ID,
            });
        }
        let fu = f as usize;
        let [e1, e2] = self.facet_elems[fu];
        let l1 = self.facet_local[fu][0];
        let t1 = self.elems[e1 as usize];
        let a = t1[l1 as usize];
        let b = t1[(l1 as usize + 1) % 3];
        let cid = self.cohesives.len() as u32;
        self.facet_code[fu] = if cohesive { cid } else { CODE_CUT };
        self.may_fracture[fu] = false;
        self.fractured.push(f);
        let mut record = InsertionRecord {
            facet: f,
            cohesive: cohesive.then_some(cid),
            new_nodes: Vec::new(),
            relinked_elements: Vec::new(),
        };
        let mut walked: Vec<ElementId> = Vec::new();
        for v in [a, b] {
            // Walk from e2 away from f across unfractured facets containing v.
            walked.clear();
            walked.push(e2);
            let mut e = e2;
            let mut came = f;
            let mut reached = false;
            let limit = self.fan_len[v as usize] as usize;
            loop {
                let t = self.elems[e as usize];
                let k = local_of(&t, v).expect("fan invariant: element contains v");
                let fa = self.elem_facets[e as usize][k];
                let fb = self.elem_facets[e as usize][(k + 2) % 3];
                let next = if fa == came { fb } else { fa };
                if self.facet_code[next as usize] != CODE_INTERIOR {
                    break;
                }
                let o = self.other_element(next as usize, e);
                if o == e1 {
                    reached = true;
                    break;
                }
                walked.push(o);
                e = o;
                came = next;
                if walked.len() > limit {
                    break; // cannot happen on a valid mesh; guards against a corrupt state
                }
            }
            if reached {
                continue;
            }
            // Split v: the walked elements get the copy.
            let vn = self.coords.len() as u32;
            let c = self.coords[v as usize];
            self.coords.push(c);
            let org = self.node_origin(v);
            self.parent.push(v);
            self.origin.push(org);
            for &w in &walked {
                let t = &mut self.elems[w as usize];
                let k = local_of(t, v).expect("walked element contains v");
                t[k] = vn;
                // Cohesive elements hanging off w at v follow w's side.
                for kf in [k, (k + 2) % 3] {
                    let g = self.elem_facets[w as usize][kf] as usize;
                    let code = self.facet_code[g];
                    if g == fu || code >= CODE_CUT {
                        continue;
                    }
                    let side = if self.facet_elems[g][0] == w { 0 } else { 1 };
                    let ce = &mut self.cohesives[code as usize];
                    let pair = if side == 0 {
                        &mut ce.minus
                    } else {
                        &mut ce.plus
                    };
                    for x in pair.iter_mut() {
                        if *x == v {
                            *x = vn;
                        }
                    }
                }
            }
            // Partition v's fan slice: elements now using vn go to the end.
            let s = self.fan_start[v as usize] as usize;
            let l = self.fan_len[v as usize] as usize;
            let slice = &mut self.fan[s..s + l];
            let mut i = 0;
            let mut j = l;
            while i < j {
                if local_of(&self.elems[slice[i] as usize], vn).is_some() {
                    j -= 1;
                    slice.swap(i, j);
                } else {
                    i += 1;
                }
            }
            let moved = l - j;
            self.fan_len[v as usize] = j as u32;
            self.fan_start.push((s + j) as u32);
            self.fan_len.push(moved as u32);
            // Node sets: the copy joins every set of its parent (vn is the largest id: push).
            for set in self.node_sets.values_mut() {
                if set.binary_search(&v).is_ok() {
                    set.push(vn);
                }
            }
            record.new_nodes.push(NewNode {
                node: vn,
                parent: v,
            });
            record.relinked_elements.extend_from_slice(&walked);
        }
        record.relinked_elements.sort_unstable();
        record.relinked_elements.dedup();
        if cohesive {
            let plus = self
                .facet_nodes_plus(f)
                .expect("interior facet has a plus element");
            self.cohesives.push(CohesiveElement {
                facet: f,
                minus: [a, b],
                plus,
            });
        }
        Ok(record)
    }
}
