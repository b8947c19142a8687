//! # hydrofrac-topo — a TopS-like topological mesh for cohesive fracture
//!
//! Nodes, linear-triangle (T3) bulk elements, facets (edges) and 4-node cohesive
//! elements, with the adjacency a fracture code needs, and extrinsic cohesive
//! insertion that duplicates nodes by the TopS rule.
//!
//! *Skeleton: the workspace issue creates this crate; the topology issue fills it.*

#![warn(missing_docs)]

use thiserror::Error;

/// Errors raised while building or modifying a mesh.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TopoError {
    /// A node coordinate is NaN or infinite.
    #[error("node {node}: coordinate is not finite")]
    NonFiniteCoordinate {
        /// Index of the offending node.
        node: usize,
    },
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
