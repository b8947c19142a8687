//! D2Q9 lattice constants.

/// Lattice velocities e_α (in units of c = Δx/Δt).
pub const E: [[i32; 2]; 9] = [
    [0, 0],
    [1, 0],
    [0, 1],
    [-1, 0],
    [0, -1],
    [1, 1],
    [-1, 1],
    [-1, -1],
    [1, -1],
];
/// Lattice weights w_α.
pub const W: [f64; 9] = [
    4.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 9.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
    1.0 / 36.0,
];
/// Opposite direction −α.
pub const OPP: [usize; 9] = [0, 3, 4, 1, 2, 7, 8, 5, 6];
/// Squared lattice sound speed c_s² = 1/3.
pub const CS2: f64 = 1.0 / 3.0;
/// Reference pressure p0 = c_s² ρ0 with ρ0 = 1 (lattice units).
pub const P0: f64 = 1.0 / 3.0;

/// Index of the direction with velocity (ex, ey).
pub fn dir_of(ex: i32, ey: i32) -> usize {
    E.iter().position(|e| e[0] == ex && e[1] == ey).unwrap_or(0)
}

/// Equilibrium deviation q^eq_α − w_α p0 = w_α \[δp + p0 (3 e·u + 4.5 (e·u)² − 1.5 u²)\].
#[inline(always)]
pub fn feq(a: usize, dp: f64, ux: f64, uy: f64) -> f64 {
    let eu = E[a][0] as f64 * ux + E[a][1] as f64 * uy;
    W[a] * (dp + eu + 1.5 * eu * eu - 0.5 * (ux * ux + uy * uy))
}
