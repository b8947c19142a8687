//! Solid objects as polygons and the exact area of their intersection with lattice cells.
//!
//! Cell (i, j) covers \[i, i+1\] × \[j, j+1\] in lattice coordinates (Δx = 1); its centre is
//! (i + ½, j + ½). The area of a polygon P inside the cell box is computed exactly with the
//! clamped-trapezoid rule
//! A(P ∩ box) = |Σ_edges ∫ (clamp(y(x), y0, y1) − y0) dx|,
//! summing over each edge's x-range inside \[x0, x1\] (Green's theorem, exact for any simple polygon).

use crate::error::LbmError;

/// A solid body: a simple closed polygon (either orientation; solid inside) with a velocity at
/// each vertex, interpolated linearly along edges. Coordinates in lattice units.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidObject {
    vertices: Vec<[f64; 2]>,
    velocities: Vec<[f64; 2]>,
    orientation: f64,
}

impl SolidObject {
    /// A polygon with a velocity per vertex (lattice units).
    ///
    /// Errors ([`LbmError::Geometry`], object index 0 — re-labelled when added to a lattice):
    /// fewer than 3 vertices, mismatched velocity count, non-finite coordinates, zero area.
    pub fn new(vertices: Vec<[f64; 2]>, velocities: Vec<[f64; 2]>) -> Result<Self, LbmError> {
        let err = |reason| LbmError::Geometry { object: 0, reason };
        if vertices.len() < 3 {
            return Err(err("a polygon needs at least 3 vertices"));
        }
        if velocities.len() != vertices.len() {
            return Err(err("one velocity per vertex is required"));
        }
        if vertices
            .iter()
            .chain(velocities.iter())
            .any(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            return Err(err("coordinates and velocities must be finite"));
        }
        let a = signed_area(&vertices);
        if a.abs() < 1e-14 {
            return Err(err("polygon area is zero"));
        }
        Ok(SolidObject {
            vertices,
            velocities,
            orientation: a.signum(),
        })
    }
    /// A polygon moving rigidly with velocity `v` (translation only).
    pub fn rigid(vertices: Vec<[f64; 2]>, v: [f64; 2]) -> Result<Self, LbmError> {
        let n = vertices.len();
        Self::new(vertices, vec![v; n])
    }
    /// An axis-aligned rectangle \[x0, x1\] × \[y0, y1\] moving with velocity `v`.
    pub fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64, v: [f64; 2]) -> Result<Self, LbmError> {
        Self::rigid(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]], v)
    }
    /// Vertices.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }
    /// Vertex velocities.
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.velocities
    }
    /// Replaces the vertex velocities (lattice units), keeping the shape.
    ///
    /// Errors ([`LbmError::Geometry`], object index 0): a count other than the vertex count,
    /// or non-finite velocities.
    pub fn set_velocities(&mut self, velocities: &[[f64; 2]]) -> Result<(), LbmError> {
        let err = |reason| LbmError::Geometry { object: 0, reason };
        if velocities.len() != self.vertices.len() {
            return Err(err("one velocity per vertex is required"));
        }
        if velocities
            .iter()
            .any(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            return Err(err("velocities must be finite"));
        }
        self.velocities.copy_from_slice(velocities);
        Ok(())
    }
    /// Number of edges (= vertices); edge k joins vertex k to vertex k+1 (mod n).
    pub fn edge_count(&self) -> usize {
        self.vertices.len()
    }
    /// Edge `k` as (start, end).
    pub fn edge(&self, k: usize) -> ([f64; 2], [f64; 2]) {
        let n = self.vertices.len();
        (self.vertices[k], self.vertices[(k + 1) % n])
    }
    /// Outward unit normal of edge `k` (pointing from the solid into the fluid) and its length.
    pub fn edge_normal(&self, k: usize) -> ([f64; 2], f64) {
        let (a, b) = self.edge(k);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = (dx * dx + dy * dy).sqrt();
        if l == 0.0 {
            return ([0.0, 0.0], 0.0);
        }
        // CCW polygon: outward normal (dy, -dx)/l.
        let s = self.orientation;
        ([s * dy / l, -s * dx / l], l)
    }
    /// Polygon area.
    pub fn area(&self) -> f64 {
        signed_area(&self.vertices).abs()
    }
    /// Bounding box (xmin, ymin, xmax, ymax).
    pub fn bbox(&self) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in &self.vertices {
            b[0] = b[0].min(v[0]);
            b[1] = b[1].min(v[1]);
            b[2] = b[2].max(v[0]);
            b[3] = b[3].max(v[1]);
        }
        b
    }
    /// Exact area of the polygon inside the unit cell with lower-left corner (cx, cy), using
    /// only the edges listed (all edges whose x-range meets \[cx, cx+1\] must be listed).
    pub fn cell_area_with(&self, edges: &[u32], cx: f64, cy: f64) -> f64 {
        let mut s = 0.0;
        for &k in edges {
            let (a, b) = self.edge(k as usize);
            s += edge_integral(a, b, cx, cy);
        }
        (-s * self.orientation).clamp(0.0, 1.0)
    }
    /// Exact area of the polygon inside the unit cell with lower-left corner (cx, cy).
    pub fn cell_area(&self, cx: f64, cy: f64) -> f64 {
        let all: Vec<u32> = (0..self.edge_count() as u32).collect();
        self.cell_area_with(&all, cx, cy)
    }
    /// Nearest point of the boundary to `p`: (edge index, parameter t ∈ \[0,1\], distance).
    pub fn nearest_on_edges(
        &self,
        p: [f64; 2],
        edges: impl Iterator<Item = usize>,
    ) -> Option<(usize, f64, f64)> {
        let mut best: Option<(usize, f64, f64)> = None;
        for k in edges {
            let (a, b) = self.edge(k);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l2 = dx * dx + dy * dy;
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
            let d = (qx * qx + qy * qy).sqrt();
            if best.is_none_or(|bb| d < bb.2) {
                best = Some((k, t, d));
            }
        }
        best
    }
    /// Whether point `p` lies inside the polygon (even–odd crossing rule).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let n = self.vertices.len();
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }
    /// Velocity on edge `k` at parameter `t`.
    pub fn velocity_on_edge(&self, k: usize, t: f64) -> [f64; 2] {
        let n = self.vertices.len();
        let (va, vb) = (self.velocities[k], self.velocities[(k + 1) % n]);
        [va[0] + t * (vb[0] - va[0]), va[1] + t * (vb[1] - va[1])]
    }
}

/// Shoelace signed area (positive for counter-clockwise).
pub fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    let mut s = 0.0;
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        s += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * s
}

/// Antiderivative of h(t) = clamp(t, 0, 1).
#[inline]
fn h_int(t: f64) -> f64 {
    if t <= 0.0 {
        0.0
    } else if t <= 1.0 {
        0.5 * t * t
    } else {
        t - 0.5
    }
}

/// ∫_{xa}^{xb} clamp(y(x) − cy, 0, 1) dx over the part of edge a→b inside \[cx, cx+1\].
fn edge_integral(a: [f64; 2], b: [f64; 2], cx: f64, cy: f64) -> f64 {
    let (xa, xb) = (a[0], b[0]);
    if xa == xb {
        return 0.0;
    }
    let lo = cx.max(xa.min(xb));
    let hi = (cx + 1.0).min(xa.max(xb));
    if hi <= lo {
        return 0.0;
    }
    let slope = (b[1] - a[1]) / (xb - xa);
    let y1 = a[1] + slope * (lo - xa) - cy;
    let y2 = a[1] + slope * (hi - xa) - cy;
    let w = hi - lo;
    let val = if (y2 - y1).abs() < 1e-12 {
        w * (0.5 * (y1 + y2)).clamp(0.0, 1.0)
    } else {
        w * (h_int(y2) - h_int(y1)) / (y2 - y1)
    };
    if xb > xa { val } else { -val }
}
