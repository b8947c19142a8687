//! Typed errors of the topology crate.

use thiserror::Error;

/// Errors raised while building, reading or modifying a mesh.
///
/// Every variant names the offending entity (node, element, facet, parameter, file line) and,
/// where one applies, the bound that was violated.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TopoError {
    /// The mesh has no nodes or no elements.
    #[error(
        "mesh is empty: {nodes} nodes, {elements} elements (need at least 3 nodes and 1 element)"
    )]
    EmptyMesh {
        /// Number of nodes given.
        nodes: usize,
        /// Number of elements given.
        elements: usize,
    },
    /// More entities than the 32-bit ids can address.
    #[error("too many {what}: {count} (maximum {max})")]
    TooLarge {
        /// Which entity overflowed ("nodes", "elements", "facets", "cohesive elements").
        what: &'static str,
        /// The requested count.
        count: usize,
        /// The largest supported count.
        max: usize,
    },
    /// A node coordinate is NaN or infinite.
    #[error("node {node}: coordinate is not finite")]
    NonFiniteCoordinate {
        /// Index of the offending node.
        node: usize,
    },
    /// An element refers to a node index `>= num_nodes`.
    #[error("element {element}: node index {node} out of range (num_nodes = {num_nodes})")]
    NodeIndexOutOfRange {
        /// Element index.
        element: usize,
        /// The bad node index.
        node: usize,
        /// Number of nodes in the mesh.
        num_nodes: usize,
    },
    /// An element uses the same node twice.
    #[error("element {element}: node {node} appears twice")]
    RepeatedNode {
        /// Element index.
        element: usize,
        /// The repeated node.
        node: usize,
    },
    /// The element's area is zero, or tiny relative to its own size or to the mean element area.
    #[error(
        "element {element}: area {area:e} m² is below the bound {min_area:e} m² (1e-10·longest_edge² and 1e-12·mean element area)"
    )]
    DegenerateElement {
        /// Element index.
        element: usize,
        /// Absolute area of the element (m²).
        area: f64,
        /// The bound it fell below (m²).
        min_area: f64,
    },
    /// Two elements have the same three nodes.
    #[error("element {element} duplicates element {duplicate_of}")]
    DuplicateElement {
        /// The later element.
        element: usize,
        /// The earlier element with the same nodes.
        duplicate_of: usize,
    },
    /// A facet (edge) is shared by more than two elements.
    #[error("facet ({}, {}) of element {element} is shared by {count} elements (at most 2)", nodes[0], nodes[1])]
    FacetSharedByMoreThanTwo {
        /// An element containing the facet.
        element: usize,
        /// The facet's two nodes.
        nodes: [usize; 2],
        /// How many elements contain it.
        count: usize,
    },
    /// Two elements sharing a facet lie on the same side of it (overlapping / folded mesh).
    #[error(
        "elements {} and {} overlap: both traverse facet ({}, {}) in the same direction after CCW orientation",
        elements[0], elements[1], nodes[0], nodes[1]
    )]
    OverlappingElements {
        /// The two elements.
        elements: [usize; 2],
        /// The shared facet's nodes.
        nodes: [usize; 2],
    },
    /// A node is not used by any element.
    #[error("node {node} is not used by any element")]
    UnusedNode {
        /// The unused node.
        node: usize,
    },
    /// The elements around a node do not form one edge-connected fan (e.g. two triangles touching
    /// only at a vertex, a "bow-tie").
    #[error(
        "node {node} is non-manifold: its element fan has {components} edge-connected components (need 1)"
    )]
    NonManifoldNode {
        /// The node.
        node: usize,
        /// Number of fan components found.
        components: usize,
    },
    /// A node id is `>= num_nodes()`.
    #[error("node id {node} out of range (num_nodes = {num_nodes})")]
    NodeOutOfRange {
        /// The bad node id.
        node: u32,
        /// Number of nodes.
        num_nodes: usize,
    },
    /// An element id is `>= num_elements()`.
    #[error("element id {element} out of range (num_elements = {num_elements})")]
    ElementOutOfRange {
        /// The bad element id.
        element: u32,
        /// Number of elements.
        num_elements: usize,
    },
    /// A facet id is `>= num_facets()`.
    #[error("facet id {facet} out of range (num_facets = {num_facets})")]
    FacetOutOfRange {
        /// The bad facet id.
        facet: u32,
        /// Number of facets.
        num_facets: usize,
    },
    /// Insertion or a cut was requested on a boundary facet.
    #[error("facet {facet} is on the boundary: it has one element and cannot be fractured")]
    BoundaryFacet {
        /// The facet.
        facet: u32,
    },
    /// Insertion or a cut was requested on a facet that is already cohesive or cut.
    #[error("facet {facet} is already fractured (cohesive or cut)")]
    AlreadyFractured {
        /// The facet.
        facet: u32,
    },
    /// Cohesive insertion was requested on a facet whose `may_fracture` flag is false.
    #[error("facet {facet} has may_fracture = false")]
    FacetMayNotFracture {
        /// The facet.
        facet: u32,
    },
    /// `set_facet_may_fracture(f, true)` on a boundary or already fractured facet.
    #[error(
        "facet {facet} is not an unfractured interior facet, so it cannot be allowed to fracture"
    )]
    CannotAllowFracture {
        /// The facet.
        facet: u32,
    },
    /// A named set already exists.
    #[error("a {kind} set named {name:?} already exists")]
    SetExists {
        /// "node", "facet" or "element".
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A generator parameter is out of its bounds.
    #[error("parameter {name} = {value} is invalid: must be {bound}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The bound, in words.
        bound: &'static str,
    },
    /// The Delaunay triangulation library refused the point set.
    #[error("Delaunay triangulation failed: {reason}")]
    Triangulation {
        /// Reason reported.
        reason: String,
    },
    /// A Gmsh file could not be read.
    #[error("gmsh file, line {line}, section {section}: {message}")]
    Msh {
        /// 1-based line number (0 when unknown, e.g. an I/O error).
        line: usize,
        /// The `$Section` being read ("" before the first section).
        section: String,
        /// What went wrong.
        message: String,
    },
    /// The Gmsh file is binary, which this reader does not support.
    #[error(
        "gmsh file is binary (MSH 4.1 file-type 1); only ASCII MSH 4.1 is supported — re-export with `-format msh41 -save_all 0` and Mesh.Binary = 0"
    )]
    MshBinaryUnsupported,
}
