//! Kernels of the linear triangle (T3, constant strain) on flat arrays.
//!
//! Shape-function gradients of the triangle (x₁, x₂, x₃) with 2A = (x₂−x₁)×(x₃−x₁):
//! ∂N₁/∂x = (y₂−y₃)/2A, ∂N₂/∂x = (y₃−y₁)/2A, ∂N₃/∂x = (y₁−y₂)/2A,
//! ∂N₁/∂y = (x₃−x₂)/2A, ∂N₂/∂y = (x₁−x₃)/2A, ∂N₃/∂y = (x₂−x₁)/2A.
//! Strain ε = (Σ bᵢuᵢ, Σ cᵢvᵢ, Σ cᵢuᵢ + bᵢvᵢ), nodal force fᵢ = A t (bᵢσxx + cᵢσxy, cᵢσyy + bᵢσxy).

/// Gradients `[b1, b2, b3, c1, c2, c3]` (1/m) and signed area (m²) of a triangle.
#[inline]
pub fn gradients(p: [[f64; 2]; 3]) -> ([f64; 6], f64) {
    let [[x1, y1], [x2, y2], [x3, y3]] = p;
    let two_a = (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1);
    let inv = 1.0 / two_a;
    (
        [
            (y2 - y3) * inv,
            (y3 - y1) * inv,
            (y1 - y2) * inv,
            (x3 - x2) * inv,
            (x1 - x3) * inv,
            (x2 - x1) * inv,
        ],
        0.5 * two_a,
    )
}

/// The 6 nodal displacements (u1, v1, u2, v2, u3, v3) of triangle `tri` from the flat
/// displacement array `u` (2 entries per node).
#[inline(always)]
pub fn displacements(u: &[f64], tri: [u32; 3]) -> [f64; 6] {
    let [a, b, c] = tri.map(|n| 2 * n as usize);
    [u[a], u[a + 1], u[b], u[b + 1], u[c], u[c + 1]]
}

/// Strain (εxx, εyy, γxy) from element gradients and the 6 nodal displacements (u1,v1,u2,v2,u3,v3).
#[inline(always)]
pub fn strain(g: &[f64; 6], ue: &[f64; 6]) -> [f64; 3] {
    let exx = g[0] * ue[0] + g[1] * ue[2] + g[2] * ue[4];
    let eyy = g[3] * ue[1] + g[4] * ue[3] + g[5] * ue[5];
    let gxy =
        g[3] * ue[0] + g[4] * ue[2] + g[5] * ue[4] + g[0] * ue[1] + g[1] * ue[3] + g[2] * ue[5];
    [exx, eyy, gxy]
}

/// Stress σ = D ε (+ σ₀) for the constants (D11, D12, D33).
#[inline(always)]
pub fn stress(d: (f64, f64, f64), e: [f64; 3], s0: [f64; 3]) -> [f64; 3] {
    [
        d.0 * e[0] + d.1 * e[1] + s0[0],
        d.1 * e[0] + d.0 * e[1] + s0[1],
        d.2 * e[2] + s0[2],
    ]
}

/// Nodal internal force Bᵀσ·(A t) of one element, interleaved (fx1, fy1, fx2, fy2, fx3, fy3).
#[inline(always)]
pub fn force(g: &[f64; 6], s: [f64; 3], at: f64) -> [f64; 6] {
    let mut f = [0.0; 6];
    for i in 0..3 {
        let (b, c) = (g[i], g[3 + i]);
        f[2 * i] = at * (b * s[0] + c * s[2]);
        f[2 * i + 1] = at * (c * s[1] + b * s[2]);
    }
    f
}

/// The 6×6 element stiffness K_e = A t Bᵀ D B, row-major, dofs interleaved.
pub fn stiffness(g: &[f64; 6], d: (f64, f64, f64), at: f64) -> [[f64; 6]; 6] {
    // B columns: for dof 2i (u): (b_i, 0, c_i); for dof 2i+1 (v): (0, c_i, b_i).
    let mut bcol = [[0.0; 3]; 6];
    for i in 0..3 {
        bcol[2 * i] = [g[i], 0.0, g[3 + i]];
        bcol[2 * i + 1] = [0.0, g[3 + i], g[i]];
    }
    let mut k = [[0.0; 6]; 6];
    for (a, ba) in bcol.iter().enumerate() {
        let db = [
            d.0 * ba[0] + d.1 * ba[1],
            d.1 * ba[0] + d.0 * ba[1],
            d.2 * ba[2],
        ];
        for (b, bb) in bcol.iter().enumerate() {
            k[b][a] = at * (bb[0] * db[0] + bb[1] * db[1] + bb[2] * db[2]);
        }
    }
    k
}

/// Largest eigenvalue of a symmetric 6×6 matrix (nalgebra's symmetric eigen-solver).
pub fn max_eigenvalue6(k: &[[f64; 6]; 6]) -> f64 {
    let m = nalgebra::Matrix6::from_fn(|i, j| k[i][j]);
    m.symmetric_eigenvalues().max()
}
