//! Mesh generators: a graded structured rectangle, a graded quadtree rectangle and a
//! Delaunay-quality unstructured rectangle.
//!
//! [`StructuredRectangle`] is a tensor grid: when the domain is much larger than the fine zone
//! its graded columns become slivers (0.5° at a 1 m domain around a 1 mm fine zone). Use
//! [`GradedRectangle`] (2:1 quadtree with transition triangles, ≥ 30° everywhere) for such
//! domains, e.g. KGD scenes whose domain must be ≥ 10× the final half-length.
//!
//! Structured patterns confine cracks to their three edge directions (here 0°, 90° and ±45°),
//! so a crack-path study on them measures the mesh as much as the physics; use
//! [`RandomRectangle`] (isotropic, random edge directions) for crack-path studies and
//! [`StructuredRectangle`] where the path is known (the KGD line `y = 0`).

use crate::error::TopoError;
use crate::mesh::{FacetId, FacetKind, Mesh, NodeId};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod graded;
pub use graded::GradedRectangle;

/// Largest number of elements a generator will build (keeps allocation bounded on bad input).
pub const MAX_GENERATED_ELEMENTS: usize = 1 << 28;

/// Structured rectangle `[−Lx/2, Lx/2] × [−Ly/2, Ly/2]`, symmetric about `y = 0` and `x = 0`,
/// with a row of horizontal edges on `y = 0` (the expected crack line), element size `h_fine`
/// (or just below it, to fit exactly) in the crack zone `|x| ≤ fine_half_length`,
/// `|y| ≤ fine_half_height`, graded geometrically outside: consecutive cell sizes grow by a
/// constant ratio ≤ `grading`, scaled down so the last cell ends on the boundary (the ratio at the
/// fine/coarse interface is then in `[1/2, grading]`). Each cell is split along the diagonal that
/// points away from the origin, so the mesh is mirror-symmetric about both axes.
///
/// Named sets: node sets `"left"`, `"right"`, `"bottom"`, `"top"`; facet sets `"left"`,
/// `"right"`, `"bottom"`, `"top"`, `"crack_line"` (all facets on `y = 0`; like every set, in
/// ascending id order, not in order of `x`).
#[derive(Clone, Debug, PartialEq)]
pub struct StructuredRectangle {
    /// Lx (m), > 0.
    pub width: f64,
    /// Ly (m), > 0.
    pub height: f64,
    /// Element (cell) size in the crack zone (m), > 0.
    pub h_fine: f64,
    /// Half length of the fine zone along x (m), in `[0, Lx/2]` (clamped to Lx/2).
    pub fine_half_length: f64,
    /// Half height of the fine zone along y (m), in `[0, Ly/2]` (clamped to Ly/2).
    pub fine_half_height: f64,
    /// Largest ratio of consecutive cell sizes outside the fine zone, ≥ 1.
    pub grading: f64,
}

/// `InvalidParameter` naming `name` and `bound` unless `v` is finite and satisfies `ok`.
fn require(
    name: &'static str,
    v: f64,
    ok: impl Fn(f64) -> bool,
    bound: &'static str,
) -> Result<(), TopoError> {
    if !(v.is_finite() && ok(v)) {
        return Err(TopoError::InvalidParameter {
            name,
            value: v,
            bound,
        });
    }
    Ok(())
}

fn positive(name: &'static str, v: f64) -> Result<(), TopoError> {
    require(name, v, |v| v > 0.0, "finite and > 0")
}

fn non_negative(name: &'static str, v: f64) -> Result<(), TopoError> {
    require(name, v, |v| v >= 0.0, "finite and >= 0")
}

/// The `grading` field of the rectangle generators: finite and >= 1.
fn grading(v: f64) -> Result<(), TopoError> {
    require("grading", v, |v| v >= 1.0, "finite and >= 1")
}

/// The error for a generator asked for `count` elements (more than [`MAX_GENERATED_ELEMENTS`]).
fn too_many_elements(count: usize) -> TopoError {
    TopoError::TooLarge {
        what: "elements",
        count,
        max: MAX_GENERATED_ELEMENTS,
    }
}

/// The facets among `facets` whose two nodes (minus side) both satisfy `at`, in the given order.
fn facets_where(
    mesh: &Mesh,
    facets: impl IntoIterator<Item = FacetId>,
    at: impl Fn([f64; 2]) -> bool,
) -> Vec<FacetId> {
    facets
        .into_iter()
        .filter(|&f| {
            let [a, b] = mesh.facet_nodes(f);
            at(mesh.coords[a as usize]) && at(mesh.coords[b as usize])
        })
        .collect()
}

/// Positions `0 = x_0 < … < x_n = half` of one half axis.
fn half_axis(half: f64, fine: f64, h: f64, g: f64) -> Vec<f64> {
    let mut fine = fine.min(half);
    if half - fine < 0.5 * h {
        fine = half;
    }
    let mut xs = vec![0.0];
    let mut hf = h;
    if fine > 0.0 {
        let n = (fine / h).ceil().max(1.0) as usize;
        hf = fine / n as f64;
        for i in 1..=n {
            xs.push(if i == n { fine } else { i as f64 * hf });
        }
    }
    if fine < half {
        let rem = half - fine;
        let mut sizes = Vec::new();
        let mut s = if fine > 0.0 { hf * g } else { hf };
        let mut sum = 0.0;
        while sum < rem {
            sizes.push(s);
            sum += s;
            s *= g;
        }
        let scale = rem / sum;
        let mut x = fine;
        let m = sizes.len();
        for (i, s) in sizes.into_iter().enumerate() {
            x += s * scale;
            xs.push(if i + 1 == m { half } else { x });
        }
    }
    xs
}

fn full_axis(half: f64, fine: f64, h: f64, g: f64) -> Vec<f64> {
    let pos = half_axis(half, fine, h, g);
    let mut out: Vec<f64> = pos.iter().rev().map(|x| -x).collect();
    out.extend_from_slice(&pos[1..]);
    out
}

/// Estimated cells of one half axis (upper bound) before allocating.
fn estimate_cells(half: f64, fine: f64, h: f64, g: f64) -> f64 {
    let fine_cells = (fine.min(half) / h).ceil() + 1.0;
    let coarse = if g > 1.0 {
        ((half / h) * (g - 1.0) + 1.0).ln() / g.ln() + 1.0
    } else {
        half / h + 1.0
    };
    fine_cells + coarse
}

impl StructuredRectangle {
    /// Builds the mesh. Errors name the bad parameter.
    pub fn build(&self) -> Result<Mesh, TopoError> {
        positive("width", self.width)?;
        positive("height", self.height)?;
        positive("h_fine", self.h_fine)?;
        grading(self.grading)?;
        non_negative("fine_half_length", self.fine_half_length)?;
        non_negative("fine_half_height", self.fine_half_height)?;
        let (hx, hy) = (0.5 * self.width, 0.5 * self.height);
        let est = 4.0
            * estimate_cells(hx, self.fine_half_length, self.h_fine, self.grading)
            * estimate_cells(hy, self.fine_half_height, self.h_fine, self.grading);
        if est.is_nan() || est > MAX_GENERATED_ELEMENTS as f64 * 4.0 {
            return Err(too_many_elements(est.min(usize::MAX as f64) as usize));
        }
        let xs = full_axis(hx, self.fine_half_length, self.h_fine, self.grading);
        let ys = full_axis(hy, self.fine_half_height, self.h_fine, self.grading);
        let ne = 2 * (xs.len() - 1) * (ys.len() - 1);
        if ne > MAX_GENERATED_ELEMENTS {
            return Err(too_many_elements(ne));
        }
        grid_mesh(&xs, &ys)
    }
}

/// Triangulated tensor grid on the given (ascending, symmetric) axes, with the named sets.
pub(crate) fn grid_mesh(xs: &[f64], ys: &[f64]) -> Result<Mesh, TopoError> {
    let (nx, ny) = (xs.len() - 1, ys.len() - 1);
    let id = |i: usize, j: usize| i + j * (nx + 1);
    let mut coords = Vec::with_capacity((nx + 1) * (ny + 1));
    for &y in ys {
        for &x in xs {
            coords.push([x, y]);
        }
    }
    let mut tris = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let xc = 0.5 * (xs[i] + xs[i + 1]);
            let yc = 0.5 * (ys[j] + ys[j + 1]);
            let (p00, p10, p01, p11) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            if xc * yc > 0.0 {
                tris.push([p00, p10, p11]);
                tris.push([p00, p11, p01]);
            } else {
                tris.push([p00, p10, p01]);
                tris.push([p10, p11, p01]);
            }
        }
    }
    let mut mesh = Mesh::from_triangles(coords, tris)?;
    let (x0, x1, y0, y1) = (xs[0], xs[nx], ys[0], ys[ny]);
    add_box_sets(&mut mesh, x0, x1, y0, y1)?;
    let line = facets_where(&mesh, 0..mesh.num_facets() as u32, |p| p[1] == 0.0);
    mesh.add_facet_set("crack_line", line)?;
    Ok(mesh)
}

/// Adds node and facet sets "left", "right", "bottom", "top" of an axis-aligned box.
fn add_box_sets(mesh: &mut Mesh, x0: f64, x1: f64, y0: f64, y1: f64) -> Result<(), TopoError> {
    let sides: [(&str, usize, f64); 4] = [
        ("left", 0, x0),
        ("right", 0, x1),
        ("bottom", 1, y0),
        ("top", 1, y1),
    ];
    for (name, axis, val) in sides {
        let nodes: Vec<NodeId> = (0..mesh.num_nodes() as u32)
            .filter(|&n| mesh.coords[n as usize][axis] == val)
            .collect();
        let facets = facets_where(mesh, mesh.boundary_facets(), |p| p[axis] == val);
        mesh.add_node_set(name, nodes)?;
        mesh.add_facet_set(name, facets)?;
    }
    Ok(())
}

/// Unstructured, Delaunay-quality triangulation of `[−Lx/2, Lx/2] × [−Ly/2, Ly/2]`:
/// boundary points at spacing ≈ `h`, interior points on a triangular lattice of spacing `h`
/// randomly jittered by up to `jitter·h` (seeded ChaCha8, reproducible), triangulated by a
/// constrained Delaunay triangulation (`spade`). With `crack_line` the line `y = 0` is seeded with
/// points at spacing ≈ `h` and kept as constraint edges, so it is a row of mesh facets.
///
/// Named sets as [`StructuredRectangle`] ("crack_line" only when requested).
#[derive(Clone, Debug, PartialEq)]
pub struct RandomRectangle {
    /// Lx (m), > 0.
    pub width: f64,
    /// Ly (m), > 0.
    pub height: f64,
    /// Target element edge length (m), > 0.
    pub h: f64,
    /// Lattice jitter as a fraction of `h`, in `[0, 0.35]` (0.35 keeps minimum angles ≳ 15°).
    pub jitter: f64,
    /// Seed of the point jitter.
    pub seed: u64,
    /// Insert the line `y = 0` as mesh facets.
    pub crack_line: bool,
}

impl RandomRectangle {
    /// Builds the mesh. Errors name the bad parameter.
    pub fn build(&self) -> Result<Mesh, TopoError> {
        use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
        positive("width", self.width)?;
        positive("height", self.height)?;
        positive("h", self.h)?;
        if !(self.jitter.is_finite() && (0.0..=0.35).contains(&self.jitter)) {
            return Err(TopoError::InvalidParameter {
                name: "jitter",
                value: self.jitter,
                bound: "in [0, 0.35]",
            });
        }
        let (hx, hy, h) = (0.5 * self.width, 0.5 * self.height, self.h);
        let est = 2.5 * self.width * self.height / (h * h);
        if est.is_nan() || est > MAX_GENERATED_ELEMENTS as f64 {
            return Err(too_many_elements(est.min(usize::MAX as f64) as usize));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut pts: Vec<[f64; 2]> = Vec::new();
        let mut edges: Vec<[usize; 2]> = Vec::new();
        let nx = ((self.width / h).round() as usize).max(1);
        let mut ny = ((self.height / h).round() as usize).max(1);
        if self.crack_line && ny % 2 == 1 {
            ny += 1; // so that y = 0 is a boundary point on both sides
        }
        // Exact symmetric stations: s(k, n) = 2k/n − 1 is exactly 0 when 2k = n.
        let st = |k: usize, n: usize| (2 * k) as f64 / n as f64 - 1.0;
        // Boundary, counter-clockwise from the lower-left corner.
        for i in 0..nx {
            pts.push([hx * st(i, nx), -hy]);
        }
        for j in 0..ny {
            pts.push([hx, hy * st(j, ny)]);
        }
        for i in 0..nx {
            pts.push([-hx * st(i, nx), hy]);
        }
        for j in 0..ny {
            pts.push([-hx, -hy * st(j, ny)]);
        }
        if self.crack_line {
            let li = 2 * nx + ny + ny / 2; // left-side point with y = 0
            let ri = nx + ny / 2; // right-side point with y = 0
            debug_assert_eq!(pts[li], [-hx, 0.0]);
            debug_assert_eq!(pts[ri], [hx, 0.0]);
            let mut prev = li;
            for i in 1..nx {
                pts.push([hx * st(i, nx), 0.0]);
                edges.push([prev, pts.len() - 1]);
                prev = pts.len() - 1;
            }
            edges.push([prev, ri]);
        }
        // Interior triangular lattice, jittered, keeping clear of the boundary and the line.
        let dy = h * 3f64.sqrt() / 2.0;
        let margin = 0.5 * h;
        let rows = (self.height / dy).ceil() as i64 + 1;
        let cols = (self.width / h).ceil() as i64 + 1;
        for r in 0..=rows {
            let y = -hy + r as f64 * dy;
            for c in 0..=cols {
                let x = -hx + (c as f64 + if r % 2 == 1 { 0.5 } else { 0.0 }) * h;
                let jx = rng.random_range(-1.0..=1.0) * self.jitter * h;
                let jy = rng.random_range(-1.0..=1.0) * self.jitter * h;
                let (x, y) = (x + jx, y + jy);
                if x <= -hx + margin || x >= hx - margin || y <= -hy + margin || y >= hy - margin {
                    continue;
                }
                if self.crack_line && y.abs() < margin {
                    continue;
                }
                pts.push([x, y]);
            }
        }
        let verts: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
        let n_in = verts.len();
        let mut conflict = false;
        let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(
            verts,
            edges,
            |_| conflict = true,
        )
        .map_err(|e| TopoError::Triangulation {
            reason: format!("{e:?}"),
        })?;
        if conflict || cdt.num_vertices() != n_in {
            return Err(TopoError::Triangulation {
                reason: "duplicate points or conflicting constraint edges".into(),
            });
        }
        let coords: Vec<[f64; 2]> = cdt
            .vertices()
            .map(|v| [v.position().x, v.position().y])
            .collect();
        let tris: Vec<[usize; 3]> = cdt
            .inner_faces()
            .map(|f| {
                let v = f.vertices();
                [v[0].fix().index(), v[1].fix().index(), v[2].fix().index()]
            })
            .collect();
        let mut mesh = Mesh::from_triangles(coords, tris)?;
        add_box_sets(&mut mesh, -hx, hx, -hy, hy)?;
        if self.crack_line {
            let interior = (0..mesh.num_facets() as u32)
                .filter(|&f| mesh.facet_kind(f) == FacetKind::Interior);
            let line = facets_where(&mesh, interior, |p| p[1] == 0.0);
            mesh.add_facet_set("crack_line", line)?;
        }
        Ok(mesh)
    }
}

/// Smallest interior angle (degrees) over all elements — a mesh-quality figure.
pub fn min_angle_deg(mesh: &Mesh) -> f64 {
    let mut m = 180.0f64;
    for t in mesh.elements() {
        let p = t.map(|n| mesh.coordinates()[n as usize]);
        for k in 0..3 {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let u = [b[0] - a[0], b[1] - a[1]];
            let v = [c[0] - a[0], c[1] - a[1]];
            let cos = (u[0] * v[0] + u[1] * v[1])
                / ((u[0] * u[0] + u[1] * u[1]).sqrt() * (v[0] * v[0] + v[1] * v[1]).sqrt());
            m = m.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    m
}
