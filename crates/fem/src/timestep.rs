//! Largest eigenvalue of M⁻¹K by restarted Lanczos, for the central-difference stable step.
//!
//! The operator is the symmetric A = M^{-1/2} K M^{-1/2} restricted to the free degrees of freedom
//! (it has the eigenvalues of M⁻¹K). Lanczos with full re-orthogonalisation builds an m-step
//! Krylov basis from a seeded random start; the largest Ritz value θ of the tridiagonal matrix
//! approaches λ_max from below (Rayleigh quotients never exceed it) and its residual
//! ‖A y − θ y‖ = β_m |s_m| bounds the distance to the nearest eigenvalue. The estimate returned
//! is θ + ‖r‖ (never below θ), capped by an element-wise upper bound supplied by the caller, and
//! the solve restarts from the Ritz vector until ‖r‖ ≤ `tol`·θ.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Result of a λ_max estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct LambdaEstimate {
    /// Largest Ritz value θ (1/s²): a lower bound of λ_max.
    pub ritz: f64,
    /// Residual norm of its Ritz pair (1/s²).
    pub residual: f64,
    /// The value used for the step: min(θ + ‖r‖, upper bound) (1/s²).
    pub lambda: f64,
    /// The element-wise upper bound (1/s²).
    pub upper_bound: f64,
    /// Operator applications spent.
    pub matvecs: usize,
    /// The Ritz vector (unit norm, in the M^{1/2}-scaled space) for a warm restart.
    pub ritz_vector: Vec<f64>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Estimates λ_max of the symmetric operator `op` (y = A x) of dimension `n`.
///
/// `start`: an optional warm start (e.g. the previous Ritz vector); `upper`: a known upper bound;
/// `m`: Krylov dimension per cycle; `tol`: relative residual target; `max_cycles`: restarts.
pub fn lanczos_max<F: FnMut(&[f64], &mut [f64])>(
    n: usize,
    mut op: F,
    start: Option<&[f64]>,
    upper: f64,
    m: usize,
    tol: f64,
    max_cycles: usize,
) -> LambdaEstimate {
    let mut q0 = vec![0.0; n];
    match start {
        Some(s) if s.len() == n && dot(s, s) > 0.0 => q0.copy_from_slice(s),
        _ => {
            let mut rng = ChaCha8Rng::seed_from_u64(0x5EED_1A2C);
            for v in q0.iter_mut() {
                *v = rng.random::<f64>() - 0.5;
            }
        }
    }
    if n == 0 {
        return LambdaEstimate {
            ritz: 0.0,
            residual: 0.0,
            lambda: 0.0,
            upper_bound: upper,
            matvecs: 0,
            ritz_vector: vec![],
        };
    }
    let m = m.clamp(1, n);
    let mut matvecs = 0;
    let mut best = (0.0, f64::INFINITY);
    let mut w = vec![0.0; n];
    for _cycle in 0..max_cycles.max(1) {
        let nrm = dot(&q0, &q0).sqrt();
        q0.iter_mut().for_each(|x| *x /= nrm);
        let mut basis: Vec<Vec<f64>> = vec![q0.clone()];
        let mut alpha = Vec::with_capacity(m);
        let mut beta: Vec<f64> = Vec::with_capacity(m);
        for j in 0..m {
            op(&basis[j], &mut w);
            matvecs += 1;
            let a = dot(&w, &basis[j]);
            alpha.push(a);
            // full re-orthogonalisation (twice, classical Gram-Schmidt)
            for _ in 0..2 {
                for q in &basis {
                    let c = dot(&w, q);
                    w.iter_mut().zip(q).for_each(|(x, y)| *x -= c * y);
                }
            }
            let b = dot(&w, &w).sqrt();
            beta.push(b);
            if j + 1 == m || b <= 1e-14 * a.abs().max(1e-300) {
                break;
            }
            basis.push(w.iter().map(|x| x / b).collect());
        }
        let k = alpha.len();
        let t = nalgebra::DMatrix::from_fn(k, k, |i, j| {
            if i == j {
                alpha[i]
            } else if i + 1 == j {
                beta[i]
            } else if j + 1 == i {
                beta[j]
            } else {
                0.0
            }
        });
        let eig = t.symmetric_eigen();
        let (imax, theta) =
            eig.eigenvalues
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |acc, (i, &v)| if v > acc.1 { (i, v) } else { acc },
                );
        let s = eig.eigenvectors.column(imax);
        let res = beta[k - 1].abs() * s[k - 1].abs();
        // Ritz vector
        let mut y = vec![0.0; n];
        for (i, q) in basis.iter().enumerate().take(k) {
            let c = s[i];
            y.iter_mut().zip(q).for_each(|(x, v)| *x += c * v);
        }
        best = (theta, res);
        q0 = y;
        if res <= tol * theta.abs() || k < m {
            break;
        }
    }
    let (ritz, residual) = best;
    let lambda = (ritz + residual).min(upper).max(ritz);
    let nrm = dot(&q0, &q0).sqrt();
    if nrm > 0.0 {
        q0.iter_mut().for_each(|x| *x /= nrm);
    }
    LambdaEstimate {
        ritz,
        residual,
        lambda,
        upper_bound: upper,
        matvecs,
        ritz_vector: q0,
    }
}
