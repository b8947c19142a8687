//! # hydrofrac-topo — a TopS-like topological mesh for cohesive fracture
//!
//! Nodes, linear-triangle (T3) bulk elements, facets (edges) and 4-node cohesive elements, with
//! the adjacency a fracture code needs, and **extrinsic** cohesive insertion that duplicates
//! nodes by the TopS rule (Celes, Paulino & Espinha 2005; Paulino et al. 2008).
//!
//! ## Model
//!
//! A [`Mesh`] is built from coordinates and triangles ([`Mesh::from_triangles`], the
//! [`generate`] module, or a Gmsh file via [`msh`]). Facets are explicit, with ids
//! `0..num_facets()` that never change, so a FEM can key per-facet data (strength, history) on
//! them. Facet `k` of element `e` joins its local nodes `k` and `(k+1) % 3`; each facet has a
//! *minus* element (traversing it counter-clockwise in [`Mesh::facet_nodes`] order) and, if
//! interior, a *plus* element.
//!
//! **Duplication rule.** Let the fan of a node `v` be the bulk elements using it, linked when
//! they share an *unfractured* facet containing `v`. After any sequence of insertions,
//!
//! ```text
//!   copies(v) = number of connected components of fan(v)
//! ```
//!
//! so a boundary node splits at the first fractured facet through it and an interior node at the
//! second (the first cohesive element at an interior node is *pinched* there and cannot open).
//! Each insertion walks only the fans of the facet's two nodes — `O(valence)` — and never
//! renumbers anything: new nodes get ids `>= num_nodes()` before the call. The returned
//! [`InsertionRecord`] lists the new nodes with their parents and the relinked elements, which
//! is what a FEM needs to copy `u, v, a` and re-lump masses (`m_v + m_v' = m_v^old`), leaving
//! mass, momentum and kinetic energy unchanged.
//!
//! **Cohesive element.** [`CohesiveElement`] holds `minus = [a, b]` (the minus element's nodes
//! in its CCW order) and `plus`, paired node by node. With `t = (x_b − x_a)/|x_b − x_a|`, the
//! normal `n = (t_y, −t_x)` points from the minus into the plus side and the normal opening is
//! `δ_n = (u_plus − u_minus)·n`.
//!
//! **Cracks.** [`Mesh::cracks`] groups fractured facets into branches, each with its two faces
//! as node polylines ordered tip to tip — what a lubrication or lattice-Boltzmann fluid reads.
//!
//! ## Example
//!
//! A 2 × 1 structured strip; cracking the middle of the line `y = 0` from the left boundary:
//!
//! ```
//! use hydrofrac_topo::{generate::StructuredRectangle, FacetKind, Mesh};
//! let mut mesh = StructuredRectangle {
//!     width: 2.0, height: 1.0, h_fine: 0.25,
//!     fine_half_length: 1.0, fine_half_height: 0.5, grading: 1.0,
//! }.build()?;
//! let line = mesh.facet_set("crack_line").unwrap().to_vec();
//! // Interior facets on y = 0, sorted by x.
//! let mut line: Vec<_> = line.into_iter()
//!     .filter(|&f| mesh.facet_kind(f) == FacetKind::Interior).collect();
//! let cx = |m: &Mesh, f| { let [a, b] = m.facet_nodes(f);
//!     m.coordinates()[a as usize][0] + m.coordinates()[b as usize][0] };
//! line.sort_by(|&f, &g| cx(&mesh, f).total_cmp(&cx(&mesh, g)));
//! let n0 = mesh.num_nodes();
//! // First facet touches the left boundary: its boundary node splits at once.
//! let r = mesh.insert_cohesive(line[0])?;
//! assert_eq!(r.new_nodes.len(), 1);
//! // The next one splits the (now twice-cut) interior node between them.
//! let r = mesh.insert_cohesive(line[1])?;
//! assert_eq!(r.new_nodes.len(), 1);
//! assert_eq!(mesh.num_nodes(), n0 + 2);
//! let cracks = mesh.cracks();
//! assert_eq!(cracks.len(), 1);
//! assert_eq!(cracks[0].facets.len(), 2);
//! assert_eq!(cracks[0].tips.len(), 1); // one tip; the other end is a mouth on the boundary
//! # Ok::<(), hydrofrac_topo::TopoError>(())
//! ```

#![warn(missing_docs)]

mod crack;
mod error;
pub mod generate;
mod mesh;
pub mod msh;

pub use crack::{Crack, CrackEnd};
pub use error::TopoError;
pub use mesh::{
    CohesiveElement, CohesiveId, ElementId, FacetId, FacetKind, InsertionRecord, Mesh, NewNode,
    NodeId, SHAPE_TOL, SIZE_TOL, signed_area,
};
