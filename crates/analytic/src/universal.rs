//! Universal (M–K) self-similar KGD solution, solved numerically for any toughness K.
//!
//! # Problem (viscosity scaling, kgd.md §1 and §5.1)
//!
//! With ℓ = γ L_m, w = W_m Ω(ξ), p = P_m Π(ξ), ξ = x/ℓ and Ω = γ Ω̄, the self-similar
//! plane-strain problem is γ-free except for two scalar conditions:
//!
//! * lubrication (integrated once, zero flux at the tip):
//!   Ω̄³ (−dΠ/dξ) = ⅔ ξ Ω̄ + ∫_ξ¹ Ω̄ dξ′, 0 < ξ < 1;
//! * elasticity: Π(ξ) = (1/4π) PV∫₋₁¹ Ω̄′(s) ds/(ξ − s);
//! * global volume: 2γ² ∫₀¹ Ω̄ dξ = 1;
//! * LEFM tip: Ω → K γ^{1/2} (1 − ξ)^{1/2}, i.e. Ω̄ → K γ^{−1/2} (1 − ξ)^{1/2}.
//!
//! # Method
//!
//! Ω̄ is expanded (ξ = cos θ, s = sin θ = √(1−ξ²)) in functions whose elastic pressure is
//! known in closed form (each pair is checked against an independent quadrature of the
//! Hilbert transform in the tests):
//!
//! | term | opening Ω̄ | pressure Π |
//! |---|---|---|
//! | inlet (B) | 4s − 4ξ² artanh s | 2 − π\|ξ\| |
//! | power a = ⅔ + j | (1−ξ²)^a | (a/2π) B(½, a) ₂F₁(½ − a, 1; ½; ξ²) |
//! | Garagash (2006) | 2π − 4ξ arcsin ξ − (⅚ − ln2)s − (3/2)[(1+s)ln(1+s) − (1−s)ln(1−s)] | 1/24 + ln(4s) − ¾\|ξ\| arccos\|ξ\|/s |
//! | mode n odd | sin nθ | (n/4) sin nθ / sin θ |
//!
//! γ is eliminated with the volume condition, γ = (2∫₀¹Ω̄)^{−1/2}. The relative lubrication
//! residual is collocated at M = 2N + 8 points θᵢ = (i − ½)π/(2M) (clustered towards the
//! tip in ξ), the tip condition is added as a heavily weighted equation, and the
//! over-determined nonlinear system is solved by Levenberg–Marquardt (faer's blocked QR of
//! the augmented, column-scaled Jacobian). The energy balance and the residual between
//! collocation points are *not* imposed; they are diagnostics
//! ([`UniversalKgd::energy_balance`], [`UniversalKgd::lubrication_residual`]).

use crate::error::{AnalyticError, Result, finite, in_range, inside_unit, non_negative};
use crate::special::{beta, bisect, gauss_legendre, hyp2f1_zy, tanh_sinh};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::{LN_2, PI, SQRT_2};
use std::sync::{Arc, Mutex, OnceLock};

/// Coefficient of s in the Garagash term's opening (besides the closed-form parts).
const GARAGASH_C: f64 = 5.0 / 6.0 - LN_2;
/// Coefficient of s in the tip expansion Ω̄_G ≈ (1/6 + ln 2) s.
const GARAGASH_TIP: f64 = 1.0 / 6.0 + LN_2;
/// Weight of the tip equation relative to the collocated relative residuals.
const TIP_WEIGHT: f64 = 1e3;
/// Initial Levenberg–Marquardt damping (relative to the squared column norms) from a vertex
/// guess.
const LAMBDA_COLD: f64 = 1e-4;
/// Initial damping from a nearby solution (continuation in K or N): nearly Gauss–Newton.
const LAMBDA_WARM: f64 = 1e-20;

/// Options of the numerical universal solution.
#[derive(Debug, Clone, PartialEq)]
pub struct UniversalOptions {
    /// Number N of odd sine modes sin nθ, n = 1, 3, …, 2N − 1 (8 ≤ N ≤ 1000).
    pub modes: usize,
    /// Number M of collocation points; `None` means 2N + 8 (must be ≥ N + 8).
    pub collocation: Option<usize>,
    /// Number J of power terms (1−ξ²)^{2/3 + j}, j < J (0 ≤ J ≤ 6).
    pub power_terms: usize,
    /// Maximum number of Levenberg–Marquardt iterations.
    pub max_iterations: usize,
    /// Relative step tolerance of the nonlinear solve (1e-15 ≤ tol ≤ 1e-4).
    pub tolerance: f64,
}

impl Default for UniversalOptions {
    fn default() -> Self {
        Self {
            modes: 160,
            collocation: None,
            power_terms: 3,
            max_iterations: 400,
            tolerance: 1e-7,
        }
    }
}

/// Exponent h of the eigen-perturbation of the viscous tip asymptote w ∝ ρ^{2/3}:
/// the root in (0, ½) of α(α − 1) cot(πα) = ⅔·(⅔ cot(2π/3)) = −4/(9√3), h = 0.138673….
///
/// Derivation: for a semi-infinite crack, an opening ρ^α induces a net pressure ∝ α cot(πα)
/// ρ^{α−1}; linearising w²(−∂p/∂x) = μ′V about w = βρ^{2/3} with w = βρ^{2/3}(1 + δρ^{α−2/3})
/// gives the equation above. It is the exponent of the small-toughness correction of
/// Garagash & Detournay (2005) (kgd.md §3, h = 0.13867).
pub fn tip_eigen_exponent() -> f64 {
    let f = |a: f64| a * (a - 1.0) / (PI * a).tan() + 4.0 / (9.0 * 3f64.sqrt());
    bisect(|a| f(a) < 0.0, 0.05, 0.45, 200)
}

/// Net pressure Π(ξ) = (a/2π) B(½, a) ₂F₁(½ − a, 1; ½; ξ²) of the opening (1 − ξ²)^a,
/// 0 ≤ ξ < 1, a > 0 non-integer-offset (a − 1 ∉ ℤ), with Π = (1/4π) PV∫Ω̄′/(ξ − s).
pub(crate) fn power_pressure(a: f64, xi: f64) -> f64 {
    let z = xi * xi;
    let y = (1.0 - xi) * (1.0 + xi);
    a / (2.0 * PI) * beta(0.5, a) * hyp2f1_zy(0.5 - a, 1.0, 0.5, z, y)
}

/// Values of all basis columns at one point.
struct Row<'a> {
    val: &'a mut [f64],
    pi: &'a mut [f64],
    dpi: &'a mut [f64],
}

/// ξ² artanh(s) with s = √(1 − ξ²), accurate at both ends (0 at ξ = 0).
fn xi2_artanh(xi: f64, s: f64) -> f64 {
    if s < 0.5 {
        xi * xi * s.atanh()
    } else if xi == 0.0 {
        0.0
    } else {
        xi * xi * (s.ln_1p() - xi.ln())
    }
}

/// (1+s)ln(1+s) − (1−s)ln(1−s), accurate at both ends.
fn garagash_log(xi: f64, s: f64) -> f64 {
    let a = (1.0 + s) * s.ln_1p();
    let b = if s < 0.5 {
        (1.0 - s) * (-s).ln_1p()
    } else if xi == 0.0 {
        0.0
    } else {
        let oms = xi * xi / (1.0 + s);
        oms * (2.0 * xi.ln() - s.ln_1p())
    };
    a - b
}

/// Opening of the Garagash term at ξ = cos θ.
fn garagash_value(theta: f64) -> f64 {
    let (s, xi) = theta.sin_cos();
    2.0 * PI - 4.0 * xi * (0.5 * PI - theta) - GARAGASH_C * s - 1.5 * garagash_log(xi, s)
}

/// Pressure of the Garagash term at ξ = cos θ, s = sin θ.
fn garagash_pressure(xi: f64, s: f64, theta: f64) -> f64 {
    1.0 / 24.0 + (4.0 * s).ln() - 0.75 * xi * theta / s
}

/// Opening 4s − 4ξ² artanh s of the inlet term at ξ ≥ 0, s = √(1 − ξ²).
fn inlet_value(xi: f64, s: f64) -> f64 {
    4.0 * s - 4.0 * xi2_artanh(xi, s)
}

/// Pressure 2 − πξ of the inlet term at ξ ≥ 0.
pub(crate) fn inlet_pressure(xi: f64) -> f64 {
    2.0 - PI * xi
}

/// (U_{2k}(ξ), U′_{2k}(ξ)) for k = 0, 1, 2, … (sin((2k+1)θ) = sin θ U_{2k}(cos θ)), by the
/// Chebyshev recurrence U_{n+1} = 2ξU_n − U_{n−1} (and its derivative) advanced two steps
/// per item.
struct EvenChebyshevU {
    xi: f64,
    /// U_{2k}, U_{2k+1}.
    u: (f64, f64),
    /// U′_{2k}, U′_{2k+1}.
    d: (f64, f64),
}

impl EvenChebyshevU {
    fn new(xi: f64) -> Self {
        Self {
            xi,
            u: (1.0, 2.0 * xi),
            d: (0.0, 2.0),
        }
    }
}

impl Iterator for EvenChebyshevU {
    type Item = (f64, f64);

    #[inline]
    fn next(&mut self) -> Option<(f64, f64)> {
        let xi = self.xi;
        let ((u0, u1), (d0, d1)) = (self.u, self.d);
        let u2 = 2.0 * xi * u1 - u0;
        let d2 = 2.0 * u1 + 2.0 * xi * d1 - d0;
        let u3 = 2.0 * xi * u2 - u1;
        let d3 = 2.0 * u2 + 2.0 * xi * d2 - d1;
        self.u = (u2, u3);
        self.d = (d2, d3);
        Some((u0, d0))
    }
}

/// The fixed set of basis functions and their data at the collocation points.
#[derive(Debug, Clone)]
struct Basis {
    modes: usize,
    powers: Vec<f64>,
    /// Pressure prefactors (a/2π) B(½, a).
    kp: Vec<f64>,
    ncols: usize,
    xi: Vec<f64>,
    phi: DMatrix<f64>,
    dpi: DMatrix<f64>,
    integ: DMatrix<f64>,
    volume: DVector<f64>,
    tip: DVector<f64>,
    pi_at0: DVector<f64>,
    val_at0: DVector<f64>,
}

impl Basis {
    fn col_g(&self) -> usize {
        1 + self.powers.len()
    }
    fn col_sine(&self) -> usize {
        2 + self.powers.len()
    }

    fn new(modes: usize, power_terms: usize, m: usize) -> Self {
        let powers: Vec<f64> = (0..power_terms).map(|j| 2.0 / 3.0 + j as f64).collect();
        let kp: Vec<f64> = powers
            .iter()
            .map(|&a| a / (2.0 * PI) * beta(0.5, a))
            .collect();
        let ncols = 2 + powers.len() + modes;
        let mut b = Basis {
            modes,
            powers,
            kp,
            ncols,
            xi: Vec::with_capacity(m),
            phi: DMatrix::zeros(m, ncols),
            dpi: DMatrix::zeros(m, ncols),
            integ: DMatrix::zeros(m, ncols),
            volume: DVector::zeros(ncols),
            tip: DVector::zeros(ncols),
            pi_at0: DVector::zeros(ncols),
            val_at0: DVector::zeros(ncols),
        };
        let mut val = vec![0.0; ncols];
        let mut pi = vec![0.0; ncols];
        let mut dpi = vec![0.0; ncols];
        let mut integ = vec![0.0; ncols];
        for i in 0..m {
            let theta = (i as f64 + 0.5) * 0.5 * PI / m as f64;
            b.xi.push(theta.cos());
            b.eval(
                theta,
                Row {
                    val: &mut val,
                    pi: &mut pi,
                    dpi: &mut dpi,
                },
            );
            b.integrals(theta, &mut integ);
            for j in 0..ncols {
                b.phi[(i, j)] = val[j];
                b.dpi[(i, j)] = dpi[j];
                b.integ[(i, j)] = integ[j];
            }
        }
        b.integrals(0.5 * PI, &mut integ);
        b.volume = DVector::from_column_slice(&integ);
        b.eval(
            0.5 * PI,
            Row {
                val: &mut val,
                pi: &mut pi,
                dpi: &mut dpi,
            },
        );
        b.pi_at0 = DVector::from_column_slice(&pi);
        b.val_at0 = DVector::from_column_slice(&val);
        let cg = b.col_g();
        let cs = b.col_sine();
        b.tip[cg] = GARAGASH_TIP;
        for k in 0..modes {
            b.tip[cs + k] = (2 * k + 1) as f64;
        }
        b
    }

    /// Opening, pressure and pressure gradient of every column at ξ = cos θ, 0 < θ ≤ π/2.
    fn eval(&self, theta: f64, row: Row<'_>) {
        let (s, xi) = theta.sin_cos();
        let z = xi * xi;
        let y = s * s;
        // Inlet term.
        row.val[0] = inlet_value(xi, s);
        row.pi[0] = inlet_pressure(xi);
        row.dpi[0] = -PI;
        // Power terms.
        for (j, (&a, &kp)) in self.powers.iter().zip(&self.kp).enumerate() {
            row.val[1 + j] = y.powf(a);
            row.pi[1 + j] = kp * hyp2f1_zy(0.5 - a, 1.0, 0.5, z, y);
            row.dpi[1 + j] = kp * 2.0 * xi * (1.0 - 2.0 * a) * hyp2f1_zy(1.5 - a, 2.0, 1.5, z, y);
        }
        // Garagash term.
        let cg = self.col_g();
        row.val[cg] = garagash_value(theta);
        row.pi[cg] = garagash_pressure(xi, s, theta);
        row.dpi[cg] = (-xi - 0.75 * (theta / s - xi)) / y;
        // Sine modes through Chebyshev U: sin nθ = s U_{n−1}(ξ).
        let cs = self.col_sine();
        for (k, (u, d)) in EvenChebyshevU::new(xi).take(self.modes).enumerate() {
            let n = (2 * k + 1) as f64;
            row.val[cs + k] = s * u;
            row.pi[cs + k] = 0.25 * n * u;
            row.dpi[cs + k] = 0.25 * n * d;
        }
    }

    /// ∫_ξ¹ Ω̄ dξ′ for every column at ξ = cos θ.
    fn integrals(&self, theta: f64, out: &mut [f64]) {
        let (s, xi) = theta.sin_cos();
        out[0] = 4.0 / 3.0 * theta - 8.0 / 3.0 * xi * s + 4.0 / 3.0 * xi * xi2_artanh(xi, s);
        let y = s * s;
        let z = xi * xi;
        for (j, &a) in self.powers.iter().enumerate() {
            out[1 + j] = 0.5 * y.powf(a + 1.0) / (a + 1.0) * hyp2f1_zy(a + 1.0, 0.5, a + 2.0, y, z);
        }
        let (ig, _) = tanh_sinh(|phi| garagash_value(phi) * phi.sin(), 0.0, theta, 1e-15);
        out[self.col_g()] = ig;
        let cs = self.col_sine();
        for k in 0..self.modes {
            let n = (2 * k + 1) as f64;
            out[cs + k] = if k == 0 {
                0.5 * (theta - s * xi)
            } else {
                0.5 * (((n - 1.0) * theta).sin() / (n - 1.0)
                    - ((n + 1.0) * theta).sin() / (n + 1.0))
            };
        }
    }
}

/// Convergence record of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
    /// Largest relative lubrication residual at the collocation points.
    pub max_collocation_residual: f64,
    /// Tip condition error √2 C (2V)^{−1/4} − K (absolute, in units of K).
    pub tip_residual: f64,
    /// Number of collocation points.
    pub collocation_points: usize,
    /// Number of unknown coefficients.
    pub unknowns: usize,
}

/// Terms of the global energy balance, normalised by Q0·P_m (dimensionless):
/// `input = dissipation + elastic_rate + fracture`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    /// Injection power Q0 p(0): Π(0).
    pub input: f64,
    /// Viscous dissipation ∫ q (−∂p/∂x) dx: 2γ² ∫₀¹ Ω̄³ Π′² dξ.
    pub dissipation: f64,
    /// Fraction of `dissipation` that comes from the unresolved tip zone.
    pub tip_zone: f64,
    /// Rate of elastic energy d/dt(½∫ p w dx): ⅔ γ² ∫₀¹ Π Ω̄ dξ.
    pub elastic_rate: f64,
    /// Fracture energy rate 2 G_c dℓ/dt (two tips): (π/24) γ K².
    pub fracture: f64,
}

impl EnergyBalance {
    /// Relative imbalance (input − dissipation − elastic − fracture)/input.
    pub fn relative_imbalance(&self) -> f64 {
        (self.input - self.dissipation - self.elastic_rate - self.fracture) / self.input
    }
}

/// A solver holding the basis and collocation data (independent of K): build it once and
/// call [`UniversalSolver::solve`] for as many K as needed.
#[derive(Debug, Clone)]
pub struct UniversalSolver {
    opts: UniversalOptions,
    basis: Basis,
}

/// The solved universal self-similar KGD solution for one dimensionless toughness K.
///
/// All quantities are in the viscosity scaling of kgd.md §1: ℓ = γ L_m, w = W_m Ω(ξ),
/// p = P_m Π(ξ), ξ = x/ℓ. Evaluation is cheap (a few µs per point for the profile,
/// nothing for γ, Ω(0), Π(0)).
#[derive(Debug, Clone)]
pub struct UniversalKgd {
    k: f64,
    gamma: f64,
    omega0: f64,
    pi0: f64,
    coef: Vec<f64>,
    basis_powers: Vec<f64>,
    basis_kp: Vec<f64>,
    modes: usize,
    report: SolveReport,
    extrapolation: Option<ModeExtrapolation>,
}

/// Mode counts of the default Richardson extrapolation for 0 < K < 1
/// ([`UniversalKgd::solve`]); two consecutive triples give two order estimates and the error
/// estimate.
pub const DEFAULT_EXTRAPOLATION_MODES: [usize; 4] = [240, 320, 480, 640];

/// Richardson extrapolation of (γ, Ω(0), Π(0)) in the number N of sine modes.
///
/// For 0 < K < 1 the LEFM tip creates a boundary layer of relative size ∝ K⁶ (≈ 2·10⁻⁵ at
/// K = 0.35, ≈ 3·10⁻⁶ at K = 0.25) that the sine modes resolve only slowly: the error of a
/// single solve decays algebraically, e(N) ≈ C N^{−p}, with p ≈ 1–2.2 (rising with N as
/// the layer becomes resolved). From each consecutive triple (N_a, N_b, N_c) the order p
/// is the root of (v_b − v_a)/(v_c − v_b) = (N_a^{−p} − N_b^{−p})/(N_b^{−p} − N_c^{−p}),
/// and the extrapolant is v_c + (v_c − v_b) N_c^{−p}/(N_b^{−p} − N_c^{−p}). The value
/// reported is the extrapolant of the finest triple; the error estimate is its distance to
/// the extrapolant of the previous triple (because p rises with N, the earlier triple
/// over-shoots, so this bounds the remaining error in the tests at K = 0.25 to 0.6), or,
/// where p cannot be estimated (changes at the solver tolerance, non-monotone), the change
/// between the two finest solves, with the finest value reported.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeExtrapolation {
    /// Mode counts N of the solves, increasing.
    pub modes: Vec<usize>,
    /// (γ, Ω(0), Π(0)) of the solve at each N.
    pub values: Vec<[f64; 3]>,
    /// Order p (error ∝ N^{−p}) of each consecutive triple, per quantity; NaN where it
    /// cannot be estimated.
    pub orders: Vec<[f64; 3]>,
    /// Extrapolated (γ, Ω(0), Π(0)).
    pub extrapolated: [f64; 3],
    /// Absolute error estimate of `extrapolated`.
    pub error: [f64; 3],
}

/// Order p and extrapolant of one triple, `None` if not estimable.
fn richardson_triple(n: [f64; 3], v: [f64; 3]) -> Option<(f64, f64)> {
    let (d1, d2) = (v[1] - v[0], v[2] - v[1]);
    // Changes at the level of the nonlinear solve's tolerance carry no order information.
    let noise = 1e-9 * v[2].abs().max(1e-300);
    if d1.abs() < noise || d2.abs() < noise || d1.signum() != d2.signum() {
        return None;
    }
    let ratio = d1 / d2;
    let r = |p: f64| {
        let (a, b, c) = (n[0].powf(-p), n[1].powf(-p), n[2].powf(-p));
        (a - b) / (b - c)
    };
    let (lo, hi) = (0.1, 10.0);
    if !(r(lo) < ratio && ratio < r(hi)) {
        return None;
    }
    let p = bisect(|p| r(p) < ratio, lo, hi, 100);
    let (b, c) = (n[1].powf(-p), n[2].powf(-p));
    Some((p, v[2] + d2 * c / (b - c)))
}

impl ModeExtrapolation {
    /// Builds the extrapolation from solves at increasing N (at least three).
    fn from_values(modes: Vec<usize>, values: Vec<[f64; 3]>) -> Self {
        let nt = modes.len() - 2;
        let mut orders = vec![[f64::NAN; 3]; nt];
        let mut extrapolated = [0.0; 3];
        let mut error = [0.0; 3];
        let last = values.len() - 1;
        for q in 0..3 {
            let mut ext = Vec::with_capacity(nt);
            for t in 0..nt {
                let n = [modes[t] as f64, modes[t + 1] as f64, modes[t + 2] as f64];
                let v = [values[t][q], values[t + 1][q], values[t + 2][q]];
                let e = richardson_triple(n, v);
                if let Some((p, _)) = e {
                    orders[t][q] = p;
                }
                ext.push(e.map(|x| x.1));
            }
            let change = (values[last][q] - values[last - 1][q]).abs();
            match (ext.len(), ext.last().copied().flatten()) {
                (_, Some(e)) => {
                    extrapolated[q] = e;
                    let correction = (e - values[last][q]).abs();
                    let spread = match nt.checked_sub(2).and_then(|i| ext[i]) {
                        Some(prev) => (e - prev).abs(),
                        None => correction,
                    };
                    // Floors: a tenth of the correction (the order still drifts with N) and
                    // the nonlinear solve's relative tolerance (1e-7 by default).
                    error[q] = spread.max(0.1 * correction).max(1e-7 * e.abs());
                }
                _ => {
                    extrapolated[q] = values[last][q];
                    error[q] = change;
                }
            }
        }
        Self {
            modes,
            values,
            orders,
            extrapolated,
            error,
        }
    }
}

fn extrapolation_solvers() -> &'static Vec<UniversalSolver> {
    static SOLVERS: OnceLock<Vec<UniversalSolver>> = OnceLock::new();
    SOLVERS.get_or_init(|| {
        DEFAULT_EXTRAPOLATION_MODES
            .iter()
            .map(|&modes| {
                UniversalSolver::new(UniversalOptions {
                    modes,
                    ..UniversalOptions::default()
                })
                .expect("default extrapolation options are valid")
            })
            .collect()
    })
}

/// Least-squares solution of min ‖A x − b‖₂ (A with at least as many rows as columns) by
/// faer's blocked Householder QR, run sequentially so the bits do not depend on the thread
/// count. `None` if R has a zero or non-finite diagonal entry or the solution is not finite.
fn least_squares(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::qr::no_pivoting::{factor, solve};
    let (m, n) = a.shape();
    let par = faer::Par::Seq;
    // nalgebra's and faer's matrices are both column-major
    let mut qr = faer::Mat::<f64>::from_fn(m, n, |i, j| a[(i, j)]);
    let block = factor::recommended_block_size::<f64>(m, n);
    let mut coeff = faer::Mat::<f64>::zeros(block, m.min(n));
    let scratch = factor::qr_in_place_scratch::<f64>(m, n, block, par, Default::default()).or(
        solve::solve_lstsq_in_place_scratch::<f64>(m, n, block, 1, par),
    );
    let mut buffer = MemBuffer::new(scratch);
    let stack = MemStack::new(&mut buffer);
    factor::qr_in_place(qr.as_mut(), coeff.as_mut(), par, stack, Default::default());
    if (0..n).any(|j| {
        let d = qr[(j, j)];
        d == 0.0 || !d.is_finite()
    }) {
        return None;
    }
    let mut rhs = faer::Mat::<f64>::from_fn(m, 1, |i, _| b[i]);
    solve::solve_lstsq_in_place(
        qr.as_ref(),
        coeff.as_ref(),
        qr.as_ref(),
        rhs.as_mut(),
        par,
        stack,
    );
    let x = DVector::from_fn(n, |i, _| rhs[(i, 0)]);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Number of distinct K whose solutions [`UniversalKgd::solve`] keeps (≈ 10 kB each).
pub const SOLVE_CACHE_LEN: usize = 64;

/// A solution per K (by its bits), oldest first; each slot is solved once.
type SolveSlot = Arc<OnceLock<Result<UniversalKgd>>>;
static SOLVE_CACHE: Mutex<Vec<(u64, SolveSlot)>> = Mutex::new(Vec::new());

fn default_solver() -> &'static UniversalSolver {
    static SOLVER: OnceLock<UniversalSolver> = OnceLock::new();
    SOLVER.get_or_init(|| {
        UniversalSolver::new(UniversalOptions::default()).expect("default options are valid")
    })
}

impl UniversalSolver {
    /// Builds the basis and the collocation matrices.
    ///
    /// # Errors
    /// [`AnalyticError::SizeOutOfRange`] / [`AnalyticError::OutOfRange`] for options outside
    /// their documented bounds.
    pub fn new(opts: UniversalOptions) -> Result<Self> {
        if !(8..=1000).contains(&opts.modes) {
            return Err(AnalyticError::SizeOutOfRange {
                field: "modes",
                value: opts.modes,
                min: 8,
                max: 1000,
            });
        }
        if opts.power_terms > 6 {
            return Err(AnalyticError::SizeOutOfRange {
                field: "power_terms",
                value: opts.power_terms,
                min: 0,
                max: 6,
            });
        }
        let m = opts.collocation.unwrap_or(2 * opts.modes + 8);
        let nmin = opts.modes + opts.power_terms + 4;
        if m < nmin || m > 20_000 {
            return Err(AnalyticError::SizeOutOfRange {
                field: "collocation",
                value: m,
                min: nmin,
                max: 20_000,
            });
        }
        if opts.max_iterations == 0 {
            return Err(AnalyticError::SizeOutOfRange {
                field: "max_iterations",
                value: 0,
                min: 1,
                max: usize::MAX,
            });
        }
        in_range("tolerance", opts.tolerance, 1e-15, 1e-4)?;
        let basis = Basis::new(opts.modes, opts.power_terms, m);
        Ok(Self { opts, basis })
    }

    /// The options this solver was built with.
    pub fn options(&self) -> &UniversalOptions {
        &self.opts
    }

    /// Solves the self-similar problem for toughness `k` ≥ 0 (dimensionless,
    /// K = K′/(E′³μ′Q0)^{1/4}). Starts from the nearest vertex solution and, if the direct
    /// solve fails, continues in K.
    ///
    /// # Errors
    /// [`AnalyticError::Negative`] for K < 0 or non-finite; [`AnalyticError::OutOfRange`]
    /// for K > 1e3 (use the K-vertex there: its relative error is ≈ 3 K⁻⁴);
    /// [`AnalyticError::NoConvergence`] if the nonlinear solve fails.
    pub fn solve(&self, k: f64) -> Result<UniversalKgd> {
        non_negative("k", k)?;
        in_range("k", k, 0.0, 1e3)?;
        if !(1.0..3.0).contains(&k) {
            let x0 = self.initial_guess(k);
            if let Ok(s) = self.newton(k, x0, LAMBDA_COLD) {
                return Ok(s);
            }
        }
        // Continuation from the K-vertex side (K = 3), where the solve is robust, in steps
        // of at most 0.5 (or from K = 20 downwards for large K).
        let start = if k < 3.0 { 3.0 } else { 20f64.max(2.0 * k) };
        let start = if k < 1.0 { 0.0 } else { start };
        let mut sol = self.newton(start, self.initial_guess(start), LAMBDA_COLD)?;
        let steps = ((start - k).abs() / 0.5).ceil().max(1.0) as usize;
        for i in 1..=steps {
            let ki = if i == steps {
                k
            } else {
                start + (k - start) * i as f64 / steps as f64
            };
            sol = self.newton(ki, DVector::from_vec(sol.coef.clone()), LAMBDA_WARM)?;
        }
        Ok(sol)
    }

    /// Solves for `k` starting from a previous solution (continuation).
    ///
    /// # Errors
    /// As [`UniversalSolver::solve`]; also [`AnalyticError::SizeOutOfRange`] if `start` was
    /// computed with a different basis.
    pub fn solve_from(&self, k: f64, start: &UniversalKgd) -> Result<UniversalKgd> {
        non_negative("k", k)?;
        in_range("k", k, 0.0, 1e3)?;
        if start.coef.len() != self.basis.ncols {
            return Err(AnalyticError::SizeOutOfRange {
                field: "start.modes",
                value: start.modes,
                min: self.basis.modes,
                max: self.basis.modes,
            });
        }
        self.newton(k, DVector::from_vec(start.coef.clone()), LAMBDA_WARM)
    }

    /// Solves for `k` starting from a solution computed with another number of sine modes
    /// (same number of power terms): its coefficients are padded with zeros (or truncated)
    /// to this solver's basis. A refinement in N started this way needs a few iterations
    /// instead of the ≈ 20 of a cold start.
    ///
    /// # Errors
    /// As [`UniversalSolver::solve`]; also [`AnalyticError::SizeOutOfRange`] if `start` has
    /// a different number of power terms.
    pub fn solve_refining(&self, k: f64, start: &UniversalKgd) -> Result<UniversalKgd> {
        non_negative("k", k)?;
        in_range("k", k, 0.0, 1e3)?;
        let np = self.basis.powers.len();
        if start.basis_powers.len() != np {
            return Err(AnalyticError::SizeOutOfRange {
                field: "start.power_terms",
                value: start.basis_powers.len(),
                min: np,
                max: np,
            });
        }
        let mut x = DVector::zeros(self.basis.ncols);
        for (xi, ci) in x.iter_mut().zip(&start.coef) {
            *xi = *ci;
        }
        self.newton(k, x, LAMBDA_WARM)
    }

    fn initial_guess(&self, k: f64) -> DVector<f64> {
        let b = &self.basis;
        let mut x = DVector::zeros(b.ncols);
        if k <= 2.0 {
            // 3-term M-vertex series of Garagash & Detournay (2005), kgd.md §2.
            x[0] = 0.13264 / 2.0;
            if self.opts.power_terms > 0 {
                x[1] = 3f64.sqrt();
            }
            if self.opts.power_terms > 1 {
                x[2] = -0.15601;
            }
            if self.opts.power_terms == 0 {
                x[b.col_sine()] = 1.5;
            }
        } else {
            // K-vertex + Garagash (2006) first-order viscosity correction, kgd.md §3.
            let m = k.powi(-4);
            let delta = m / (1.0 + m / 0.0333).sqrt();
            let f = k.powf(4.0 / 3.0);
            x[b.col_sine()] = f * PI.cbrt() / 2.0;
            x[b.col_g()] = f * delta * 8.0 / (3.0 * PI.powf(2.0 / 3.0));
        }
        x
    }

    /// Residual vector (M collocation rows + tip row) and optionally its Jacobian.
    fn residual(&self, k: f64, x: &DVector<f64>, jac: Option<&mut DMatrix<f64>>) -> DVector<f64> {
        let b = &self.basis;
        let m = b.xi.len();
        let om = &b.phi * x;
        let dp = &b.dpi * x;
        let iq = &b.integ * x;
        let mut r = DVector::zeros(m + 1);
        let vol = b.volume.dot(x);
        let c = b.tip.dot(x);
        let two_v = 2.0 * vol;
        let scale = 1.0 / (1.0 + k);
        if two_v.is_nan() || two_v <= 0.0 {
            r.fill(f64::INFINITY);
            return r;
        }
        let g = SQRT_2 * c * two_v.powf(-0.25);
        r[m] = TIP_WEIGHT * (g - k) * scale;
        let mut ratio = vec![0.0; m];
        let mut rhs_v = vec![0.0; m];
        for i in 0..m {
            let rhs = 2.0 / 3.0 * b.xi[i] * om[i] + iq[i];
            let lhs = om[i].powi(3) * (-dp[i]);
            if rhs.is_nan() || rhs <= 0.0 {
                r[i] = f64::INFINITY;
            } else {
                ratio[i] = lhs / rhs;
                rhs_v[i] = rhs;
                r[i] = ratio[i] - 1.0;
            }
        }
        if let Some(jm) = jac {
            for j in 0..b.ncols {
                for i in 0..m {
                    let phi = b.phi[(i, j)];
                    let dlhs = 3.0 * om[i] * om[i] * (-dp[i]) * phi - om[i].powi(3) * b.dpi[(i, j)];
                    let drhs = 2.0 / 3.0 * b.xi[i] * phi + b.integ[(i, j)];
                    jm[(i, j)] = (dlhs - ratio[i] * drhs) / rhs_v[i];
                }
                let dg = SQRT_2 * two_v.powf(-0.25) * (b.tip[j] - c / two_v * b.volume[j]);
                jm[(m, j)] = TIP_WEIGHT * dg * scale;
            }
        }
        r
    }

    fn newton(&self, k: f64, mut x: DVector<f64>, lambda0: f64) -> Result<UniversalKgd> {
        let b = &self.basis;
        let n = b.ncols;
        let m = b.xi.len() + 1;
        let mut jm = DMatrix::zeros(m, n);
        let mut dscale = DVector::<f64>::zeros(n);
        let mut lambda: f64 = lambda0;
        let mut r = self.residual(k, &x, Some(&mut jm));
        let mut cost = r.norm_squared();
        if !cost.is_finite() {
            return Err(AnalyticError::NoConvergence {
                what: "universal KGD (initial guess)",
                iterations: 0,
                residual: cost,
            });
        }
        let mut iterations = 0;
        let mut converged = false;
        let observables = |x: &DVector<f64>| [b.volume.dot(x), b.val_at0.dot(x), b.pi_at0.dot(x)];
        let mut obs = observables(&x);
        let mut quiet = 0;
        let mut prev_dobs = 0.0;
        let mut cost_drop: f64 = 1.0;
        let mut aug = DMatrix::zeros(m + n, n);
        let mut rhs = DVector::zeros(m + n);
        while iterations < self.opts.max_iterations {
            iterations += 1;
            for j in 0..n {
                dscale[j] = dscale[j].max(jm.column(j).norm()).max(1e-300);
            }
            let mut accepted = false;
            let mut step_rel = f64::INFINITY;
            for _ in 0..40 {
                aug.view_mut((0, 0), (m, n)).copy_from(&jm);
                aug.view_mut((m, 0), (n, n)).fill(0.0);
                for j in 0..n {
                    aug[(m + j, j)] = lambda.sqrt() * dscale[j];
                }
                rhs.rows_mut(0, m).copy_from(&(-&r));
                rhs.rows_mut(m, n).fill(0.0);
                let Some(delta) = least_squares(&aug, &rhs) else {
                    lambda *= 10.0;
                    continue;
                };
                // Backtracking along the (nearly Gauss–Newton) direction before damping more.
                let mut found = None;
                for alpha in [1.0, 0.5, 0.25] {
                    let xn = &x + &delta * alpha;
                    let cn = self.residual(k, &xn, None).norm_squared();
                    if cn.is_finite() && cn <= cost {
                        found = Some((xn, cn, alpha));
                        break;
                    }
                }
                if let Some((xn, cn, alpha)) = found {
                    let delta = &delta * alpha;
                    let dn = delta.component_mul(&dscale).norm();
                    let xnrm = x.component_mul(&dscale).norm();
                    step_rel = dn / (xnrm + 1e-300);
                    x = xn;
                    lambda = (lambda * 0.1).max(1e-20);
                    accepted = true;
                    let small_change = cost - cn <= 1e-14 * cost;
                    cost_drop = (cost - cn) / cost;
                    cost = cn;
                    r = self.residual(k, &x, Some(&mut jm));
                    if small_change && step_rel < 1e-6 {
                        step_rel = 0.0;
                    }
                    break;
                }
                lambda *= 10.0;
                if lambda > 1e20 {
                    break;
                }
            }
            if !accepted {
                // No descent direction left: converged to the least-squares minimum if the
                // residual is small, else failure.
                converged = cost.sqrt() < 1e-6;
                break;
            }
            let new_obs = observables(&x);
            let dobs = (0..3)
                .map(|i| ((new_obs[i] - obs[i]) / new_obs[i]).abs())
                .fold(0.0, f64::max);
            obs = new_obs;
            // Observables (γ, Ω̄(0), Π(0)) settled for three iterations: converged. The basis
            // has a near-null space (sine modes ≈ power terms), along which the coefficients
            // may drift without changing the solution, so the step norm is not used alone.
            // Estimated remaining change for a linearly converging sequence (Aitken).
            let rate = if prev_dobs > 0.0 {
                (dobs / prev_dobs).min(0.999)
            } else {
                0.999
            };
            prev_dobs = dobs;
            let remaining = dobs * rate / (1.0 - rate);
            if (dobs < 1e-2 * self.opts.tolerance || remaining < self.opts.tolerance)
                && cost.sqrt() < 1e-2
                && cost_drop < 1e-2
            {
                quiet += 1;
            } else {
                quiet = 0;
            }
            if quiet >= 3 || step_rel < self.opts.tolerance {
                converged = true;
                break;
            }
        }
        let ml = b.xi.len();
        let max_res = r.rows(0, ml).amax();
        let tip_res = r[ml] / (TIP_WEIGHT / (1.0 + k));
        if !converged || !max_res.is_finite() || max_res > 1e-3 {
            return Err(AnalyticError::NoConvergence {
                what: "universal KGD self-similar solution",
                iterations,
                residual: max_res,
            });
        }
        let vol = b.volume.dot(&x);
        let gamma = (2.0 * vol).powf(-0.5);
        let omega0 = gamma * b.val_at0.dot(&x);
        let pi0 = b.pi_at0.dot(&x);
        Ok(UniversalKgd {
            k,
            gamma,
            omega0,
            pi0,
            coef: x.as_slice().to_vec(),
            basis_powers: b.powers.clone(),
            basis_kp: b.kp.clone(),
            modes: b.modes,
            report: SolveReport {
                iterations,
                max_collocation_residual: max_res,
                tip_residual: tip_res,
                collocation_points: ml,
                unknowns: n,
            },
            extrapolation: None,
        })
    }
}

/// Opening and pressure of the universal solution at one point (viscosity scaling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniversalPoint {
    /// Ω_m(ξ) = w/W_m.
    pub omega: f64,
    /// Π_m(ξ) = p/P_m.
    pub pi: f64,
    /// dΠ_m/dξ (for ξ ≥ 0; odd in ξ).
    pub dpi_dxi: f64,
}

impl UniversalKgd {
    /// Solves for toughness `k` with the default options (cached bases).
    ///
    /// K = 0 and K ≥ 1: one solve with N = 160 modes (converged to ≲ 1e-6 there).
    /// 0 < K < 1: solves at N = [`DEFAULT_EXTRAPOLATION_MODES`] (each warm-started from the
    /// previous one) and Richardson-extrapolates γ, Ω(0), Π(0) in N
    /// ([`UniversalKgd::extrapolation`]); the profiles are those of the finest solve.
    ///
    /// Solutions are memoised per process (the last [`SOLVE_CACHE_LEN`] distinct K): scenes
    /// of the same K, even on different threads at once, solve once (≈ 2.5 s for
    /// 0 < K < 1 on one core, ≈ 0.1–0.3 s otherwise).
    ///
    /// # Errors
    /// See [`UniversalSolver::solve`].
    pub fn solve(k: f64) -> Result<Self> {
        non_negative("k", k)?;
        let slot = {
            let mut cache = SOLVE_CACHE.lock().unwrap_or_else(|e| e.into_inner());
            let found = cache.iter().find(|(key, _)| *key == k.to_bits());
            match found {
                Some((_, slot)) => Arc::clone(slot),
                None => {
                    if cache.len() >= SOLVE_CACHE_LEN {
                        cache.remove(0);
                    }
                    let slot = Arc::new(OnceLock::new());
                    cache.push((k.to_bits(), Arc::clone(&slot)));
                    slot
                }
            }
        };
        // the lock is released: other K solve meanwhile, the same K waits for this one
        slot.get_or_init(|| Self::solve_uncached(k)).clone()
    }

    /// [`UniversalKgd::solve`] without its memo: solves every time (the bases stay cached).
    ///
    /// # Errors
    /// See [`UniversalSolver::solve`].
    pub fn solve_uncached(k: f64) -> Result<Self> {
        non_negative("k", k)?;
        if k > 0.0 && k < 1.0 {
            Self::solve_extrapolated_with(k, extrapolation_solvers())
        } else {
            default_solver().solve(k)
        }
    }

    /// Solves at each of `modes` (increasing, at least three; the other options as
    /// `base`) and Richardson-extrapolates γ, Ω(0), Π(0) in N (see [`ModeExtrapolation`]).
    ///
    /// # Errors
    /// [`AnalyticError::SizeOutOfRange`] for fewer than three or non-increasing mode
    /// counts, or invalid options; otherwise as [`UniversalSolver::solve`].
    pub fn solve_extrapolated(k: f64, modes: &[usize], base: &UniversalOptions) -> Result<Self> {
        if modes.len() < 3 {
            return Err(AnalyticError::SizeOutOfRange {
                field: "modes.len()",
                value: modes.len(),
                min: 3,
                max: usize::MAX,
            });
        }
        for w in modes.windows(2) {
            if w[1] <= w[0] {
                return Err(AnalyticError::SizeOutOfRange {
                    field: "modes (increasing)",
                    value: w[1],
                    min: w[0] + 1,
                    max: usize::MAX,
                });
            }
        }
        let solvers = modes
            .iter()
            .map(|&n| {
                UniversalSolver::new(UniversalOptions {
                    modes: n,
                    ..base.clone()
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::solve_extrapolated_with(k, &solvers)
    }

    fn solve_extrapolated_with(k: f64, solvers: &[UniversalSolver]) -> Result<Self> {
        let mut sol = solvers[0].solve(k)?;
        let mut values = vec![[sol.gamma, sol.omega0, sol.pi0]];
        for s in &solvers[1..] {
            sol = s.solve_refining(k, &sol)?;
            values.push([sol.gamma, sol.omega0, sol.pi0]);
        }
        let modes = solvers.iter().map(|s| s.opts.modes).collect();
        sol.extrapolation = Some(ModeExtrapolation::from_values(modes, values));
        Ok(sol)
    }

    /// The Richardson extrapolation in N, if this solution was extrapolated.
    pub fn extrapolation(&self) -> Option<&ModeExtrapolation> {
        self.extrapolation.as_ref()
    }

    /// Estimated absolute error of (γ, Ω(0), Π(0)) (from the extrapolation), if known.
    pub fn error_estimate(&self) -> Option<[f64; 3]> {
        self.extrapolation.as_ref().map(|e| e.error)
    }

    /// Dimensionless toughness K.
    pub fn k(&self) -> f64 {
        self.k
    }
    /// γ_m = ℓ/L_m (extrapolated in N where [`UniversalKgd::extrapolation`] is set).
    pub fn gamma(&self) -> f64 {
        self.extrapolation
            .as_ref()
            .map_or(self.gamma, |e| e.extrapolated[0])
    }
    /// Ω_m(0) = w(0)/W_m (extrapolated in N where [`UniversalKgd::extrapolation`] is set).
    pub fn omega0(&self) -> f64 {
        self.extrapolation
            .as_ref()
            .map_or(self.omega0, |e| e.extrapolated[1])
    }
    /// Π_m(0) = p(0)/P_m (extrapolated in N where [`UniversalKgd::extrapolation`] is set).
    pub fn pi0(&self) -> f64 {
        self.extrapolation
            .as_ref()
            .map_or(self.pi0, |e| e.extrapolated[2])
    }
    /// The same three numbers in the toughness scaling (γ_k, Ω_k(0), Π_k(0)),
    /// γ_k = γ_m K^{2/3}, Ω_k = Ω_m K^{−2/3}, Π_k = Π_m K^{−4/3}; `None` for K = 0.
    pub fn toughness_scaled(&self) -> Option<(f64, f64, f64)> {
        if self.k > 0.0 {
            let k23 = self.k.powf(2.0 / 3.0);
            Some((
                self.gamma() * k23,
                self.omega0() / k23,
                self.pi0() / (k23 * k23),
            ))
        } else {
            None
        }
    }
    /// The convergence record of the solve.
    pub fn report(&self) -> &SolveReport {
        &self.report
    }
    /// Number of sine modes of the basis.
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// Evaluates Ω̄ (= Ω/γ), Π and dΠ/dξ at θ ∈ (0, π/2], ξ = cos θ.
    fn eval_theta(&self, theta: f64) -> (f64, f64, f64) {
        let (s, xi) = theta.sin_cos();
        let c = &self.coef;
        let z = xi * xi;
        let y = s * s;
        let mut om = c[0] * inlet_value(xi, s);
        let mut pi = c[0] * inlet_pressure(xi);
        let mut dpi = -c[0] * PI;
        for (j, (&a, &kp)) in self.basis_powers.iter().zip(&self.basis_kp).enumerate() {
            let cj = c[1 + j];
            om += cj * y.powf(a);
            pi += cj * kp * hyp2f1_zy(0.5 - a, 1.0, 0.5, z, y);
            dpi += cj * kp * 2.0 * xi * (1.0 - 2.0 * a) * hyp2f1_zy(1.5 - a, 2.0, 1.5, z, y);
        }
        let cg = 1 + self.basis_powers.len();
        let g = c[cg];
        om += g * garagash_value(theta);
        pi += g * garagash_pressure(xi, s, theta);
        dpi += g * (-xi - 0.75 * (theta / s - xi)) / y;
        let cs = cg + 1;
        let (mut su, mut sp, mut sd) = (0.0, 0.0, 0.0);
        for (k, (&a, (u, d))) in c[cs..].iter().zip(EvenChebyshevU::new(xi)).enumerate() {
            let n = (2 * k + 1) as f64;
            su += a * u;
            sp += a * n * u;
            sd += a * n * d;
        }
        om += s * su;
        pi += 0.25 * sp;
        dpi += 0.25 * sd;
        (om, pi, dpi)
    }

    /// Ω_m(ξ), Π_m(ξ) and dΠ_m/dξ at ξ ∈ (−1, 1) (even/even/odd in ξ).
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] unless |ξ| < 1 (the pressure is singular at the tip).
    pub fn point(&self, xi: f64) -> Result<UniversalPoint> {
        let (om, pi, dpi) = self.eval_theta(inside_unit("xi", xi)?.acos());
        Ok(UniversalPoint {
            omega: self.gamma * om,
            pi,
            dpi_dxi: dpi * xi.signum(),
        })
    }

    /// Opening Ω_m(ξ) = w/W_m at ξ = x/ℓ; 0 for |ξ| ≥ 1 (closed crack beyond the tip).
    ///
    /// # Errors
    /// [`AnalyticError::NotFinite`] for a non-finite ξ.
    pub fn omega(&self, xi: f64) -> Result<f64> {
        finite("xi", xi)?;
        if xi.abs() >= 1.0 {
            return Ok(0.0);
        }
        Ok(self.gamma * self.eval_theta(xi.abs().acos()).0)
    }

    /// Net pressure Π_m(ξ) = p/P_m at ξ = x/ℓ, |ξ| < 1.
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] unless |ξ| < 1.
    pub fn pi(&self, xi: f64) -> Result<f64> {
        Ok(self.point(xi)?.pi)
    }

    /// Relative residual of the lubrication equation,
    /// [Ω̄³(−Π′) − ⅔ξΩ̄ − ∫_ξ¹Ω̄]/[⅔ξΩ̄ + ∫_ξ¹Ω̄], at any ξ ∈ [0, 1) (the integral is evaluated
    /// by quadrature, independently of the collocation matrices).
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] unless 0 ≤ ξ < 1.
    pub fn lubrication_residual(&self, xi: f64) -> Result<f64> {
        in_range("xi", xi, 0.0, 1.0 - f64::EPSILON)?;
        let theta = xi.acos();
        let (om, _, dpi) = self.eval_theta(theta);
        let (int, _) = tanh_sinh(|phi| self.eval_theta(phi).0 * phi.sin(), 0.0, theta, 1e-13);
        let rhs = 2.0 / 3.0 * xi * om + int;
        Ok((om.powi(3) * (-dpi) - rhs) / rhs)
    }

    /// The global energy balance evaluated by quadrature of the solved profiles (it is not
    /// imposed by the method, so its imbalance measures the solution's accuracy).
    ///
    /// The viscous dissipation is Poiseuille's ∫ w³ (∂p/∂x)²/μ′ dx over the resolved region
    /// θ ≥ θ₁ (θ₁ = π/4M, the first collocation point; 1 − ξ ≈ 3·10⁻⁶ for N = 160). Inside
    /// the unresolved tip zone θ < θ₁, where the finite basis cannot reproduce the K–M
    /// boundary layer (its Π′ ∝ (1−ξ)^{−4/3} from the power terms is not cancelled there),
    /// the flux from mass balance q = ⅔ξΩ̄ + ∫_ξ¹Ω̄ replaces w³(−∂p/∂x). The tip zone
    /// carries a fraction [`EnergyBalance::tip_zone`] of the dissipation.
    pub fn energy_balance(&self) -> EnergyBalance {
        let g2 = self.gamma * self.gamma;
        let theta_c = 0.25 * PI / self.report.collocation_points as f64;
        let gl = gauss_legendre(24);
        let (diss, _) = tanh_sinh(
            |t| {
                let (om, _, dpi) = self.eval_theta(t);
                om.powi(3) * dpi * dpi * t.sin()
            },
            theta_c,
            0.5 * PI,
            1e-12,
        );
        let (tip, _) = tanh_sinh(
            |t| {
                let (om, _, dpi) = self.eval_theta(t);
                // ∫_ξ¹Ω̄ over the tiny zone (0, t): Gauss–Legendre in φ/t ∈ (0, 1) with
                // the φ^{4/3}-type end behaviour absorbed by the substitution φ = t u^{3/2}.
                let mut int = 0.0;
                for (u, w) in gl.0.iter().zip(&gl.1) {
                    let uu = 0.5 * (u + 1.0);
                    let phi = t * uu.powf(1.5);
                    let dphi = t * 1.5 * uu.sqrt() * 0.5 * w;
                    int += self.eval_theta(phi).0 * phi.sin() * dphi;
                }
                (2.0 / 3.0 * t.cos() * om + int) * (-dpi) * t.sin()
            },
            0.0,
            theta_c,
            1e-8,
        );
        let (el, _) = tanh_sinh(
            |t| {
                let (om, pi, _) = self.eval_theta(t);
                om * pi * t.sin()
            },
            0.0,
            0.5 * PI,
            1e-12,
        );
        EnergyBalance {
            input: self.pi0,
            dissipation: 2.0 * g2 * (diss + tip),
            tip_zone: tip / (diss + tip),
            elastic_rate: 2.0 / 3.0 * g2 * el,
            fracture: PI / 24.0 * self.gamma * self.k * self.k,
        }
    }
}

/// One function of the universal-solution basis with its closed-form elastic pressure
/// Π = (1/4π) PV∫₋₁¹ Ω̄′(s) ds/(ξ − s), exposed so that the pairs can be checked
/// independently.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BasisTerm {
    /// 4s − 4ξ² artanh s ↔ 2 − π|ξ| (the inlet flux-jump term).
    Inlet,
    /// (1 − ξ²)^a ↔ (a/2π) B(½, a) ₂F₁(½ − a, 1; ½; ξ²), for a > 0 with a − 1 ∉ ℤ.
    Power(f64),
    /// Garagash (2006) first-order viscosity correction (see the module table).
    Garagash,
    /// sin nθ ↔ (n/4) sin nθ/sin θ, n odd.
    Mode(usize),
}

impl BasisTerm {
    /// Opening Ω̄(ξ) and pressure Π(ξ) at 0 ≤ |ξ| < 1.
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] unless |ξ| < 1; for `Power(a)`, a ≤ 0 or a − 1 ∈ ℤ; for
    /// `Mode(n)`, n even or 0.
    pub fn eval(&self, xi: f64) -> Result<(f64, f64)> {
        let x = inside_unit("xi", xi)?;
        let theta = x.acos();
        let (s, _) = theta.sin_cos();
        Ok(match *self {
            BasisTerm::Inlet => (inlet_value(x, s), inlet_pressure(x)),
            BasisTerm::Power(a) => {
                if a.is_nan() || a <= 0.0 || ((a - 1.0) - (a - 1.0).round()).abs() < 1e-9 {
                    return Err(AnalyticError::OutOfRange {
                        field: "a",
                        value: a,
                        min: 0.0,
                        max: f64::INFINITY,
                    });
                }
                ((s * s).powf(a), power_pressure(a, x))
            }
            BasisTerm::Garagash => (garagash_value(theta), garagash_pressure(x, s, theta)),
            BasisTerm::Mode(n) => {
                if n % 2 == 0 {
                    return Err(AnalyticError::SizeOutOfRange {
                        field: "n",
                        value: n,
                        min: 1,
                        max: usize::MAX,
                    });
                }
                let nf = n as f64;
                ((nf * theta).sin(), 0.25 * nf * (nf * theta).sin() / s)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The QR least-squares solution satisfies the normal equations AᵀA x = Aᵀb of an
    /// over-determined, well-conditioned system (an independent characterisation).
    #[test]
    fn least_squares_satisfies_the_normal_equations() {
        let (m, n) = (157, 61);
        // deterministic pseudo-random entries plus a dominant diagonal block
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a = DMatrix::from_fn(m, n, |i, j| next() + if i == j { 4.0 } else { 0.0 });
        let b = DVector::from_fn(m, |_, _| next());
        let x = least_squares(&a, &b).expect("full rank");
        let lhs = a.transpose() * (&a * &x);
        let rhs = a.transpose() * &b;
        assert!((lhs - &rhs).amax() <= 1e-12 * rhs.amax());
    }

    /// A zero column (rank-deficient system) gives `None`, not a NaN solution.
    #[test]
    fn least_squares_rejects_a_rank_deficient_system() {
        let mut a = DMatrix::from_fn(12, 5, |i, j| (i * 5 + j) as f64 + 1.0);
        a.column_mut(3).fill(0.0);
        assert!(least_squares(&a, &DVector::from_element(12, 1.0)).is_none());
    }
}
