//! [`GradedRectangle`]: a 2:1-balanced quadtree triangulation graded away from a fine crack zone.

use super::{
    MAX_GENERATED_ELEMENTS, add_box_sets, facets_where, grading, non_negative, positive,
    too_many_elements,
};
use crate::error::TopoError;
use crate::mesh::Mesh;
use std::collections::{BTreeSet, HashMap, HashSet};

/// Deepest quadtree level (root cells at most `2^40` fine cells wide; keeps integer
/// coordinates far inside `i64`).
const MAX_LEVEL: u32 = 40;

/// Graded rectangle `[−Lx/2, Lx/2] × [−Ly/2, Ly/2]` for domains much larger than the crack zone:
/// a 2:1-balanced quadtree of (nearly) square cells, triangulated with conforming transition
/// triangles, so that the mesh coarsens away from the fine zone without slivers.
///
/// Same fields and named sets as [`StructuredRectangle`](super::StructuredRectangle); the
/// differences are in how the fields are honoured:
///
/// * **Fine zone.** The fine cell size is `h = fine_half_length / n`, `n = ⌈fine_half_length /
///   h_fine⌉` (so `h ≤ h_fine`, and `y = 0` has exactly `n` facets of length `h` on each side of
///   `x = 0`). Cells of size `h` cover `|x| ≤ fine_half_length`, `|y| ≤ m·h` with
///   `m = max(1, ⌈fine_half_height / h⌉)`, each split into two right isosceles triangles.
/// * **Grading.** A cell of size `s` (in units of `h`) is split while it meets the fine zone or
///   `s > 1 + (grading − 1)·d`, `d` = Chebyshev distance (units of `h`) from its centre to the
///   fine zone; then the tree is 2:1 balanced (edge neighbours differ by at most one level).
///   So element size grows linearly with distance, about `1/(grading − 1)` cells per level —
///   an average growth per layer of `2^(grading − 1) ≤ grading` for `grading ∈ [1, 2]`; any
///   `grading ≥ 2` gives the plain 2:1 tree (size doubles every layer). Across a level change
///   the size jumps by 2 inside the transition triangles.
/// * **Triangles.** A leaf cell without hanging nodes is split along the diagonal that points
///   away from the origin; a leaf with a hanging node on any side (the midpoint of a finer
///   neighbour) is split into a fan from its centre. On square cells every angle is 45° or 90°.
/// * **Exact outer boundary.** The quadtree root grid (cells of `2^L h`, `L` as large as leaves
///   at least 1.5 root cells between the fine zone and the boundary) covers the fine zone
///   unchanged; the outer band of root cells is stretched linearly, separately in `x` and `y`,
///   to end exactly on `±Lx/2`, `±Ly/2`. The stretch factors lie in `[0.75, 1.25]`, so the cell
///   aspect ratio is in `[0.6, 1.67]` and the minimum angle is ≥ `atan(0.6)` = 30.9°.
///
/// The mesh is mirror-symmetric about `x = 0` and `y = 0` (every coordinate is computed from
/// its absolute value and then signed), and deterministic. The crack path it offers is the line
/// `y = 0` (and the 0°/90°/±45° edges of the structured cells): intended for KGD.
///
/// Named sets: node sets `"left"`, `"right"`, `"bottom"`, `"top"`; facet sets `"left"`,
/// `"right"`, `"bottom"`, `"top"`, and `"crack_line"` = the facets on `y = 0` with
/// `|x| ≤ fine_half_length` (exactly `2n` facets, ascending id order; the line `y = 0` continues
/// as mesh edges beyond the fine zone, but those facets are not in the set).
///
/// Bounds: `width`, `height`, `h_fine` finite and > 0; `fine_half_length` finite, > 0 and
/// `≤ width/2 − 1.5·h_fine`; `fine_half_height` finite, ≥ 0 and `≤ height/2 − 2.5·h_fine` (room
/// for a graded band); `grading` finite and ≥ 1. For a fine zone that reaches the boundary use
/// [`StructuredRectangle`](super::StructuredRectangle), which is then uniform.
///
/// ```
/// use hydrofrac_topo::generate::{GradedRectangle, min_angle_deg};
/// let m = GradedRectangle {
///     width: 1.0, height: 1.0, h_fine: 0.01,
///     fine_half_length: 0.1, fine_half_height: 0.02, grading: 1.5,
/// }.build()?;
/// assert!(min_angle_deg(&m) >= 30.0);
/// assert_eq!(m.facet_set("crack_line").unwrap().len(), 20);
/// # Ok::<(), hydrofrac_topo::TopoError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GradedRectangle {
    /// Lx (m), > 0.
    pub width: f64,
    /// Ly (m), > 0.
    pub height: f64,
    /// Largest element (cell) size along the crack line (m), > 0.
    pub h_fine: f64,
    /// Half length of the fine zone along x (m), in `(0, Lx/2 − 1.5·h_fine]`.
    pub fine_half_length: f64,
    /// Half height of the fine zone along y (m), in `[0, Ly/2 − 2.5·h_fine]`.
    pub fine_half_height: f64,
    /// Target growth of the element size per layer away from the fine zone, ≥ 1 (see above).
    pub grading: f64,
}

/// One half axis in leaf units: `[0, xa]` unstretched, `[xa, nx]` stretched to end on `half`.
struct Axis {
    xa: i64,
    nx: i64,
    half: f64,
    fine_len: f64,
    n: f64,
}

impl Axis {
    /// Physical coordinate of the integer leaf coordinate `xi` (exactly mirror-symmetric).
    fn coord(&self, xi: i64) -> f64 {
        let a = xi.abs();
        let v = if a <= self.xa {
            self.fine_len * (a as f64 / self.n)
        } else if a == self.nx {
            self.half
        } else {
            let x0 = self.fine_len * (self.xa as f64 / self.n);
            x0 + (self.half - x0) * ((a - self.xa) as f64 / (self.nx - self.xa) as f64)
        };
        if xi < 0 { -v } else { v }
    }
}

/// Root cells `(ka unstretched, m stretched)` of a half axis for root size `root` (leaf units),
/// if at least 1.5 root cells fit between the fine zone and the boundary.
fn root_cells(a: f64, fine: i64, root: f64) -> Option<(f64, f64)> {
    let ka = (fine as f64 / root).ceil().max(1.0);
    let r = (a - ka * root) / root;
    (r >= 1.5).then(|| (ka, r.round()))
}

type Cell = (u32, i64, i64); // (level, x origin, y origin) in leaf units

impl GradedRectangle {
    /// Builds the mesh. Errors name the bad parameter.
    pub fn build(&self) -> Result<Mesh, TopoError> {
        positive("width", self.width)?;
        positive("height", self.height)?;
        positive("h_fine", self.h_fine)?;
        positive("fine_half_length", self.fine_half_length)?;
        grading(self.grading)?;
        let hf = self.fine_half_height;
        non_negative("fine_half_height", hf)?;
        let (hx, hy) = (0.5 * self.width, 0.5 * self.height);
        let lf = self.fine_half_length;
        // All values are finite here, so plain comparisons are NaN-safe.
        if lf > hx - 1.5 * self.h_fine {
            return Err(TopoError::InvalidParameter {
                name: "fine_half_length",
                value: lf,
                bound: "<= width/2 - 1.5*h_fine (room for the graded zone)",
            });
        }
        if hf > hy - 2.5 * self.h_fine {
            return Err(TopoError::InvalidParameter {
                name: "fine_half_height",
                value: hf,
                bound: "<= height/2 - 2.5*h_fine (room for the graded zone)",
            });
        }
        // Fine cells: n per half crack line, mf rows per half height.
        let nf = ((lf / self.h_fine) * (1.0 - 1e-12)).ceil().max(1.0);
        let h = lf / nf;
        let mf = ((hf / h) * (1.0 - 1e-12)).ceil().max(1.0);
        let fine_cells = 8.0 * nf * mf;
        if fine_cells > MAX_GENERATED_ELEMENTS as f64 {
            return Err(too_many_elements(fine_cells.min(usize::MAX as f64) as usize));
        }
        let (nfx, nfy) = (nf as i64, mf as i64);
        let (ax, ay) = (hx / h, hy / h);
        // Deepest root level with room for the stretched band on both axes.
        let top = (ax.min(ay).log2().floor().max(0.0) as u32).min(MAX_LEVEL);
        let mut choice = None;
        for l in (0..=top).rev() {
            let root = (1u64 << l) as f64;
            if let (Some(x), Some(y)) = (root_cells(ax, nfx, root), root_cells(ay, nfy, root)) {
                choice = Some((l, x, y));
                break;
            }
        }
        let (lev, (kax, mx), (kay, my)) = choice.ok_or(TopoError::InvalidParameter {
            // Only reachable through round-off at the bounds checked above.
            name: "fine_half_length",
            value: lf,
            bound: "small enough to leave 1.5 fine cells of graded zone on each axis",
        })?;
        let roots = 4.0 * (kax + mx) * (kay + my);
        if roots * 2.0 > MAX_GENERATED_ELEMENTS as f64 {
            return Err(too_many_elements(
                (roots * 2.0).min(usize::MAX as f64) as usize
            ));
        }
        let rs = 1i64 << lev;
        let axis = |ka: f64, m: f64, half: f64| Axis {
            xa: ka as i64 * rs,
            nx: (ka + m) as i64 * rs,
            half,
            fine_len: lf,
            n: nf,
        };
        let (xaxis, yaxis) = (axis(kax, mx, hx), axis(kay, my, hy));

        // 1. Refine every root cell by the size criterion.
        let g = self.grading;
        let needs_split = |k: u32, i: i64, j: i64| -> bool {
            if k == 0 {
                return false;
            }
            let s = 1i64 << k;
            if i < nfx && i + s > -nfx && j < nfy && j + s > -nfy {
                return true;
            }
            let half = 0.5 * s as f64;
            let dx = ((i as f64 + half).abs() - nfx as f64).max(0.0);
            let dy = ((j as f64 + half).abs() - nfy as f64).max(0.0);
            s as f64 > 1.0 + (g - 1.0) * dx.max(dy)
        };
        let max_leaves = MAX_GENERATED_ELEMENTS / 2;
        let mut leaves: HashSet<Cell> = HashSet::new();
        let mut stack: Vec<Cell> = Vec::new();
        for rj in -(kay + my) as i64..(kay + my) as i64 {
            for ri in -(kax + mx) as i64..(kax + mx) as i64 {
                stack.push((lev, ri * rs, rj * rs));
            }
        }
        while let Some((k, i, j)) = stack.pop() {
            if needs_split(k, i, j) {
                let c = 1i64 << (k - 1);
                for (di, dj) in [(0, 0), (c, 0), (0, c), (c, c)] {
                    stack.push((k - 1, i + di, j + dj));
                }
            } else {
                leaves.insert((k, i, j));
                if leaves.len() > max_leaves {
                    return Err(too_many_elements(2 * leaves.len()));
                }
            }
        }

        // 2. 2:1 balance (edge neighbours): the unique coarsest balanced refinement.
        let (nx, ny) = (xaxis.nx, yaxis.nx);
        let inside = |p: (i64, i64)| p.0 >= -nx && p.0 < nx && p.1 >= -ny && p.1 < ny;
        let find = |leaves: &HashSet<Cell>, p: (i64, i64)| -> Option<Cell> {
            (0..=lev).find_map(|k| {
                let s = 1i64 << k;
                let c = (k, p.0.div_euclid(s) * s, p.1.div_euclid(s) * s);
                leaves.contains(&c).then_some(c)
            })
        };
        let mut work: Vec<Cell> = leaves.iter().copied().collect();
        work.sort_unstable_by(|a, b| b.cmp(a)); // finest popped first
        while let Some(cell) = work.pop() {
            if !leaves.contains(&cell) {
                continue;
            }
            let (k, i, j) = cell;
            let s = 1i64 << k;
            for p in [(i - 1, j), (i + s, j), (i, j - 1), (i, j + s)] {
                if !inside(p) {
                    continue;
                }
                if let Some(nb) = find(&leaves, p)
                    && nb.0 > k + 1
                {
                    leaves.remove(&nb);
                    let c = 1i64 << (nb.0 - 1);
                    for (di, dj) in [(0, 0), (c, 0), (0, c), (c, c)] {
                        let child = (nb.0 - 1, nb.1 + di, nb.2 + dj);
                        leaves.insert(child);
                        work.push(child);
                    }
                    work.push(cell);
                    if leaves.len() > max_leaves {
                        return Err(too_many_elements(2 * leaves.len()));
                    }
                }
            }
        }

        // 3. Nodes (leaf corners, row-major leaf order) and triangles.
        let order: BTreeSet<(i64, i64, u32)> = leaves.iter().map(|&(k, i, j)| (j, i, k)).collect();
        let mut ids: HashMap<(i64, i64), usize> = HashMap::with_capacity(order.len() + 8);
        let mut pts: Vec<(i64, i64)> = Vec::with_capacity(order.len() + 8);
        for &(j, i, k) in &order {
            let s = 1i64 << k;
            for p in [(i, j), (i + s, j), (i, j + s), (i + s, j + s)] {
                ids.entry(p).or_insert_with(|| {
                    pts.push(p);
                    pts.len() - 1
                });
            }
        }
        let mut tris: Vec<[usize; 3]> = Vec::with_capacity(2 * order.len() + 16);
        let mut centres: Vec<(i64, i64)> = Vec::new();
        for &(j, i, k) in &order {
            let s = 1i64 << k;
            let (c00, c10, c11, c01) = (
                ids[&(i, j)],
                ids[&(i + s, j)],
                ids[&(i + s, j + s)],
                ids[&(i, j + s)],
            );
            let h2 = s / 2;
            let mids = if k == 0 {
                [None; 4]
            } else {
                [(i + h2, j), (i + s, j + h2), (i + h2, j + s), (i, j + h2)]
                    .map(|p| ids.get(&p).copied())
            };
            if mids.iter().all(Option::is_none) {
                // Diagonal pointing away from the origin (mirror symmetry about both axes).
                let (xc, yc) = (2 * i + s, 2 * j + s);
                if (xc > 0) == (yc > 0) {
                    tris.push([c00, c10, c11]);
                    tris.push([c00, c11, c01]);
                } else {
                    tris.push([c00, c10, c01]);
                    tris.push([c10, c11, c01]);
                }
            } else {
                let centre = pts.len() + centres.len();
                centres.push((i + h2, j + h2));
                let mut ring = Vec::with_capacity(8);
                for (corner, mid) in [c00, c10, c11, c01].into_iter().zip(mids) {
                    ring.push(corner);
                    if let Some(m) = mid {
                        ring.push(m);
                    }
                }
                for q in 0..ring.len() {
                    tris.push([centre, ring[q], ring[(q + 1) % ring.len()]]);
                }
            }
        }
        pts.extend_from_slice(&centres);
        let coords: Vec<[f64; 2]> = pts
            .iter()
            .map(|&(i, j)| [xaxis.coord(i), yaxis.coord(j)])
            .collect();
        let mut mesh = Mesh::from_triangles(coords, tris)?;
        add_box_sets(&mut mesh, -hx, hx, -hy, hy)?;
        let line = facets_where(&mesh, 0..mesh.num_facets() as u32, |p| {
            p[1] == 0.0 && p[0].abs() <= lf
        });
        mesh.add_facet_set("crack_line", line)?;
        Ok(mesh)
    }
}
