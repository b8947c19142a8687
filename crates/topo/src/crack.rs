//! Crack geometry: fractured facets grouped into polylines with two ordered faces.

use crate::mesh::{FacetId, Mesh, NodeId};
use std::collections::{BTreeMap, BTreeSet};

/// How a crack polyline ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrackEnd {
    /// A crack tip inside the body: both faces end at the same (pinched) node.
    Tip(NodeId),
    /// The crack reaches the domain boundary (outer boundary, a well, or a notch mouth) at this
    /// original node: the faces end at different nodes and the cavity is open there (the
    /// boundary closes it).
    Mouth(NodeId),
    /// Three or more crack branches meet at this original node.
    Junction(NodeId),
    /// The crack is a closed loop (both ends at the same place; the first and last nodes of each
    /// face coincide).
    Closed,
}

/// One crack branch: a maximal chain of fractured facets (cohesive or cut) between tips, mouths
/// and junctions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Crack {
    /// `faces[0]`: minus-side nodes of `facets[0]` continued along the same geometric side,
    /// `faces[1]`: the other side; each ordered from one end to the other, with
    /// `faces[0][i]` and `faces[1][i]` coinciding in the reference configuration (equal at a tip).
    /// Each face has `facets.len() + 1` nodes.
    pub faces: [Vec<NodeId>; 2],
    /// The facets of the crack, in the same order along it (`facets[i]` joins node `i` and `i+1`).
    pub facets: Vec<FacetId>,
    /// For each facet, true when `faces[0]` holds its minus-side nodes (false: its plus side).
    pub face0_is_minus: Vec<bool>,
    /// The tips (pinched nodes at the ends), 0, 1 or 2 of them.
    pub tips: Vec<NodeId>,
    /// How each end closes: `ends[0]` at `faces[·][0]`, `ends[1]` at the last node.
    pub ends: [CrackEnd; 2],
}

impl Mesh {
    /// The cracks: fractured facets (cohesive and cut) grouped into branches and ordered tip to
    /// tip. Derived from the current topology, so it reflects every insertion so far.
    /// Deterministic: branches are listed by their smallest-id facet's discovery order.
    /// `O(k log k)` for `k` fractured facets.
    pub fn cracks(&self) -> Vec<Crack> {
        // Facets at each original vertex.
        let mut at: BTreeMap<NodeId, Vec<FacetId>> = BTreeMap::new();
        let mut all: Vec<FacetId> = self.fractured.clone();
        all.sort_unstable();
        for &f in &all {
            let [a, b] = self.facet_nodes(f);
            at.entry(self.node_origin(a)).or_default().push(f);
            at.entry(self.node_origin(b)).or_default().push(f);
        }
        let is_break = |r: NodeId| at[&r].len() != 2 || self.on_boundary[r as usize];
        let roots = |g: FacetId| {
            let [a, b] = self.facet_nodes(g);
            [self.node_origin(a), self.node_origin(b)]
        };
        let other_facet = |v: NodeId, g: FacetId| -> Option<FacetId> {
            if is_break(v) {
                return None;
            }
            let l = &at[&v];
            Some(if l[0] == g { l[1] } else { l[0] })
        };
        let other_end = |g: FacetId, v: NodeId| {
            let r = roots(g);
            if r[0] == v { r[1] } else { r[0] }
        };
        let mut done: BTreeSet<FacetId> = BTreeSet::new();
        let mut out = Vec::new();
        for &f in &all {
            if done.contains(&f) {
                continue;
            }
            // Walk backwards to a chain start.
            let r = roots(f);
            let (mut cur, mut v) = (f, r[0]);
            let mut closed = false;
            while let Some(g) = other_facet(v, cur) {
                if g == f {
                    closed = true;
                    break;
                }
                v = other_end(g, v);
                cur = g;
            }
            let (start_facet, start_v) = if closed { (f, r[0]) } else { (cur, v) };
            // Walk forwards, left side of travel = side 0.
            let mut facets = Vec::new();
            // Per facet: the left side of travel (side 0) is its minus side.
            let mut face0_is_minus = Vec::new();
            let mut side: [Vec<NodeId>; 2] = [Vec::new(), Vec::new()];
            let (mut g, mut v) = (start_facet, start_v);
            loop {
                let m = self.facet_nodes(g);
                let p = self
                    .facet_nodes_plus(g)
                    .expect("fractured facet is interior");
                let forward = self.node_origin(m[0]) == v;
                let (l, rr) = if forward {
                    (m, p)
                } else {
                    ([p[1], p[0]], [m[1], m[0]])
                };
                if facets.is_empty() {
                    side[0].push(l[0]);
                    side[1].push(rr[0]);
                }
                side[0].push(l[1]);
                side[1].push(rr[1]);
                facets.push(g);
                face0_is_minus.push(forward);
                done.insert(g);
                v = other_end(g, v);
                match other_facet(v, g) {
                    Some(h) if !(closed && h == start_facet) => g = h,
                    _ => break,
                }
            }
            let end_v = v;
            // faces[0] must be the minus side of facets[0].
            let [mut f0, mut f1] = side;
            if !face0_is_minus[0] {
                std::mem::swap(&mut f0, &mut f1);
                face0_is_minus.iter_mut().for_each(|x| *x = !*x);
            }
            let classify = |r: NodeId, n0: NodeId, n1: NodeId| {
                if closed {
                    CrackEnd::Closed
                } else if self.on_boundary[r as usize] {
                    CrackEnd::Mouth(r)
                } else if at[&r].len() >= 3 {
                    CrackEnd::Junction(r)
                } else {
                    debug_assert_eq!(n0, n1);
                    CrackEnd::Tip(n0)
                }
            };
            let last = f0.len() - 1;
            let ends = [
                classify(start_v, f0[0], f1[0]),
                classify(end_v, f0[last], f1[last]),
            ];
            let tips = ends
                .iter()
                .filter_map(|e| match e {
                    CrackEnd::Tip(n) => Some(*n),
                    _ => None,
                })
                .collect();
            out.push(Crack {
                faces: [f0, f1],
                facets,
                face0_is_minus,
                tips,
                ends,
            });
        }
        out
    }
}
