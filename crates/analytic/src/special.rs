//! Special functions and quadrature used by the reference solutions.
//!
//! Everything here is deterministic, allocation-free on the hot path and accurate to a few
//! units of 1e-15 relative in the ranges the crate uses. The routines are public because the
//! tests (and users) need an independent way to check closed forms.

use std::f64::consts::PI;

/// Lanczos coefficients (g = 7, n = 9), accurate to ≈ 1e-15 relative.
const LANCZOS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// Euler's gamma function Γ(x) for real x (reflection formula below ½).
///
/// Returns ±∞ at the poles x = 0, −1, −2, … (sign unspecified).
pub fn gamma(x: f64) -> f64 {
    if x < 0.5 {
        let s = (PI * x).sin();
        if s == 0.0 {
            return f64::INFINITY;
        }
        PI / (s * gamma(1.0 - x))
    } else {
        let x = x - 1.0;
        let mut a = LANCZOS[0];
        let t = x + 7.5;
        for (i, c) in LANCZOS.iter().enumerate().skip(1) {
            a += c / (x + i as f64);
        }
        (2.0 * PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
    }
}

/// Reciprocal gamma 1/Γ(x), exactly 0 at the poles x = 0, −1, −2, ….
pub fn rgamma(x: f64) -> f64 {
    if x <= 0.0 && x == x.round() {
        0.0
    } else {
        1.0 / gamma(x)
    }
}

/// Euler's beta function B(p, q) = Γ(p)Γ(q)/Γ(p+q).
pub fn beta(p: f64, q: f64) -> f64 {
    gamma(p) * gamma(q) * rgamma(p + q)
}

/// Power series of ₂F₁(a, b; c; z), used for |z| ≤ ½.
fn hyp2f1_series(a: f64, b: f64, c: f64, z: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    for n in 0..4000 {
        let nf = n as f64;
        term *= (a + nf) * (b + nf) / ((c + nf) * (nf + 1.0)) * z;
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() || term == 0.0 {
            break;
        }
    }
    sum
}

/// Gauss hypergeometric function ₂F₁(a, b; c; z) for real parameters and 0 ≤ z ≤ 1.
///
/// For z ≤ ½ the defining power series is summed; for z > ½ the 1 − z connection formula
/// (Abramowitz & Stegun 15.3.6) is used, which requires c − a − b not to be an integer (the
/// crate only calls it with such parameters). At z = 1 it returns Gauss's sum when
/// c − a − b > 0 and ±∞ otherwise.
pub fn hyp2f1(a: f64, b: f64, c: f64, z: f64) -> f64 {
    hyp2f1_zy(a, b, c, z, 1.0 - z)
}

/// ₂F₁(a, b; c; z) given both z and y = 1 − z (y passed separately keeps its relative
/// precision near z = 1).
pub(crate) fn hyp2f1_zy(a: f64, b: f64, c: f64, z: f64, y: f64) -> f64 {
    if z <= 0.5 {
        return hyp2f1_series(a, b, c, z);
    }
    let s = c - a - b;
    debug_assert!(
        (s - s.round()).abs() > 1e-9,
        "hyp2f1: c - a - b must not be an integer"
    );
    let g_c = gamma(c);
    let t1 = g_c * gamma(s) * rgamma(c - a) * rgamma(c - b) * hyp2f1_series(a, b, 1.0 - s, y);
    let c2 = g_c * gamma(-s) * rgamma(a) * rgamma(b);
    if c2 == 0.0 {
        return t1;
    }
    if y == 0.0 {
        return if s > 0.0 { t1 } else { f64::INFINITY };
    }
    t1 + c2 * y.powf(s) * hyp2f1_series(c - a, c - b, 1.0 + s, y)
}

/// Tanh–sinh (double-exponential) quadrature of `f` over [a, b].
///
/// Robust to integrable end-point singularities. `f` receives the abscissa and never an end
/// point. Levels are refined until two successive estimates differ by less than
/// `rel_tol`·|I| (+1e-300); returns the estimate and the last difference.
pub fn tanh_sinh<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, rel_tol: f64) -> (f64, f64) {
    let half = 0.5 * (b - a);
    // Evaluate on one side: abscissa from the distance to the end point (keeps precision).
    let mut eval = |t: f64| -> f64 {
        let u = 0.5 * PI * t.sinh();
        let ch = u.cosh();
        let w = 0.5 * PI * t.cosh() / (ch * ch);
        // 1 - tanh(u) = 2/(1+e^{2u}) computed without cancellation.
        let d = 2.0 / (1.0 + (2.0 * u).exp()); // distance from +1 in [-1,1]
        let xr = b - half * d;
        let xl = a + half * d;
        let mut s = 0.0;
        if xr < b && xr > a {
            s += f(xr) * w;
        }
        if t != 0.0 && xl > a && xl < b {
            s += f(xl) * w;
        }
        s
    };
    let tmax = 4.0;
    let mut h = 0.5;
    let mut sum = eval(0.0);
    let mut k = 1;
    while (k as f64) * h <= tmax {
        sum += eval(k as f64 * h);
        k += 1;
    }
    let mut est = sum * h * half;
    let mut diff = f64::INFINITY;
    for _level in 0..9 {
        h *= 0.5;
        let mut k = 1;
        while (k as f64) * h <= tmax {
            sum += eval(k as f64 * h);
            k += 2;
        }
        let new = sum * h * half;
        diff = (new - est).abs();
        est = new;
        if diff <= rel_tol * est.abs() + 1e-300 {
            break;
        }
    }
    (est, diff)
}

/// Bisection of the bracket (lo, hi) for the point where `below` turns from true (at `lo`) to false
/// (at `hi`): at most `iterations` halvings, keeping `lo` where `below(mid)` holds, and
/// returning the final midpoint. It stops as soon as the midpoint is no longer strictly
/// inside the bracket (adjacent floats): further halvings would return that same midpoint,
/// so the result is the one the full `iterations` would give.
pub(crate) fn bisect<F: Fn(f64) -> bool>(
    below: F,
    mut lo: f64,
    mut hi: f64,
    iterations: usize,
) -> f64 {
    for _ in 0..iterations {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return mid;
        }
        if below(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on Pₙ, n ≥ 1).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p1 = z;
                p0 = 1.0;
            }
            dp = nf * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    if n == 1 {
        x[0] = 0.0;
        w[0] = 2.0;
    }
    (x, w)
}
