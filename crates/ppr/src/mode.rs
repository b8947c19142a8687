//! One mode (normal or tangential) of the PPR law in normalised form.
//!
//! With x = Δ/δ ∈ [0, 1), u = 1 − x and h = 1 + (α/m)x, the mode function is
//! g(x) = u^α h^m (intrinsic) or g(x) = u^α (extrinsic), g(0) = 1, g(1) = 0, and the mode
//! factor of the potential is A = Γ̂ g + ⟨φ − φ_other⟩ with Γ̂ = Γ (m/α)^m ∈ {−φ, 1}.
//! Working with Γ̂ and h instead of Γ and (m/α + x) removes the (α/m)^m factor that
//! under/overflows for large m and the 0·∞ form of the λ → 0 limit.

/// How the power u^(α−2) is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Pow {
    /// α = 2: u^(α−2) = 1.
    Two,
    /// Integer α in [3, 16]: `powi`.
    Int(i32),
    /// Anything else: `powf`.
    Real,
}

/// Derived constants of one mode.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mode {
    /// Shape exponent α (or β).
    pub shape: f64,
    /// Intrinsic exponent m (or n); 0 for the extrinsic law.
    pub expo: f64,
    /// α/m (intrinsic only).
    pub a_over_m: f64,
    /// α(1 + α/m) (intrinsic) or α (extrinsic): −g′(x) = coef1 · x · u^(α−1) h^(m−1) (intr.).
    pub coef1: f64,
    /// (α/m)(α + m − 1): bracket of g″ is 1 − c2 x².
    pub c2: f64,
    pub pow: Pow,
    pub intrinsic: bool,
    /// Fracture energy φ of this mode.
    pub phi: f64,
    /// Strength of this mode (σmax or τmax).
    pub strength: f64,
    /// Slope indicator λ (0 extrinsic).
    pub lambda: f64,
    /// Final width δ.
    pub delta: f64,
    pub inv_delta: f64,
    /// Conjugate final width δ̄ (the other traction vanishes beyond it).
    pub conj: f64,
    /// Normalised energy constant Γ̂ (−φ for the larger-energy mode, 1 otherwise).
    pub gamma_hat: f64,
    /// Macaulay term ⟨φ − φ_other⟩.
    pub mac: f64,
    /// 1 / A(0), with A(0) = Γ̂ + ⟨φ − φ_other⟩ ∈ {1, −φ_min} (≠ 0).
    pub inv_at_zero: f64,
    /// History gate: the maximum separation is recorded only beyond it.
    pub gate: f64,
    /// Cap on the unloading secant stiffness (Pa/m), pure-mode units.
    pub cap: f64,
}

impl Mode {
    /// Builds a mode; `larger` says whether this mode carries Γ̂ = −φ.
    pub(crate) fn new(
        phi: f64,
        phi_other: f64,
        strength: f64,
        shape: f64,
        lambda: f64,
        larger: bool,
    ) -> Mode {
        let intrinsic = lambda > 0.0;
        let (expo, a_over_m, coef1, c2, delta) = if intrinsic {
            let l2 = lambda * lambda;
            let m = shape * (shape - 1.0) * l2 / (1.0 - shape * l2);
            let aom = shape / m;
            // (I3): δ = (φ/σ) αλ (1−λ)^(α−1) (α/m + 1) (αλ/m + 1)^(m−1)
            let delta = (phi / strength)
                * shape
                * lambda
                * (1.0 - lambda).powf(shape - 1.0)
                * (aom + 1.0)
                * (aom * lambda + 1.0).powf(m - 1.0);
            (m, aom, shape * (1.0 + aom), aom * (shape + m - 1.0), delta)
        } else {
            (0.0, 0.0, shape, 0.0, shape * phi / strength)
        };
        let pow = if shape == 2.0 {
            Pow::Two
        } else if shape.fract() == 0.0 && (3.0..=16.0).contains(&shape) {
            Pow::Int(shape as i32)
        } else {
            Pow::Real
        };
        let gamma_hat = if larger { -phi } else { 1.0 };
        let mac = (phi - phi_other).max(0.0);
        let mut mode = Mode {
            shape,
            expo,
            a_over_m,
            coef1,
            c2,
            pow,
            intrinsic,
            phi,
            strength,
            lambda,
            delta,
            inv_delta: 1.0 / delta,
            conj: delta,
            gamma_hat,
            mac,
            inv_at_zero: 1.0 / (gamma_hat + mac),
            gate: 0.0,
            cap: f64::INFINITY,
        };
        if phi > phi_other {
            // Larger-energy mode: A vanishes where q(x̄) = φ_other/φ (I8, E6).
            let r = phi_other / phi;
            let xbar = if intrinsic {
                bisect(|x| mode.q(x) - r, 0.0, 1.0)
            } else {
                -((-r).ln_1p() / shape).exp_m1()
            };
            mode.conj = xbar * delta;
        }
        if intrinsic {
            // PP2012 gate at the peak λδ, moved outward where the pre-peak branch lies
            // below the peak secant (only for m ≳ 2), so that secant unloading never
            // returns more energy than was stored (dissipation ≥ 0).
            let peak = lambda * delta;
            let d1 = |d: f64| {
                let a = mode.pure_traction(d);
                mode.phi * mode.q(d * mode.inv_delta) - 0.5 * a * d
            };
            mode.gate = if d1(peak) >= 0.0 {
                peak
            } else {
                bisect(d1, peak, delta)
            };
        }
        mode
    }

    /// u^(α−2) for u = 1 − x.
    #[inline(always)]
    fn upow(&self, u: f64) -> f64 {
        match self.pow {
            Pow::Two => 1.0,
            Pow::Int(k) => u.powi(k - 2),
            Pow::Real => u.powf(self.shape - 2.0),
        }
    }

    /// (g, dg/dx, d²g/dx²) for 0 ≤ x < 1 (callers guarantee the range).
    #[inline(always)]
    pub(crate) fn g_all(&self, x: f64) -> (f64, f64, f64) {
        let u = 1.0 - x;
        let p = self.upow(u);
        if self.intrinsic {
            let h = 1.0 + self.a_over_m * x;
            let ph = h.powf(self.expo - 2.0);
            let g = p * u * u * ph * h * h;
            let g1 = -self.coef1 * x * p * u * ph * h;
            let g2 = -self.coef1 * p * ph * (1.0 - self.c2 * x * x);
            (g, g1, g2)
        } else {
            (
                p * u * u,
                -self.shape * p * u,
                self.shape * (self.shape - 1.0) * p,
            )
        }
    }

    /// Mode factor A = Γ̂ g + ⟨φ − φ_other⟩ and its derivatives dA/dΔ, d²A/dΔ², given
    /// (g, g′, g″) at x = Δ/δ.
    #[inline(always)]
    pub(crate) fn factor(&self, g: f64, g1: f64, g2: f64) -> (f64, f64, f64) {
        (
            self.gamma_hat * g + self.mac,
            self.gamma_hat * g1 * self.inv_delta,
            self.gamma_hat * g2 * self.inv_delta * self.inv_delta,
        )
    }

    /// Energy constant Γ of the papers: Γ̂ (α/m)^m (intrinsic; may under/overflow for
    /// extreme m, the law never uses it), Γ̂ (extrinsic).
    pub(crate) fn gamma(&self) -> f64 {
        if self.intrinsic {
            self.gamma_hat * self.a_over_m.powf(self.expo)
        } else {
            self.gamma_hat
        }
    }

    /// q(x) = 1 − g(x), accurate also for small x; 1 for x ≥ 1.
    pub(crate) fn q(&self, x: f64) -> f64 {
        if x >= 1.0 {
            return 1.0;
        }
        let x = x.max(0.0);
        if !self.intrinsic && self.pow == Pow::Two {
            return x * (2.0 - x);
        }
        let mut l = self.shape * (-x).ln_1p();
        if self.intrinsic {
            l += self.expo * (self.a_over_m * x).ln_1p();
        }
        -l.exp_m1()
    }

    /// q(x) = 1 − g(x) given g(x): 1 − g is exact enough (absolute error ε) once g ≤ ½.
    #[inline(always)]
    pub(crate) fn q_from(&self, x: f64, g: f64) -> f64 {
        if g <= 0.5 { 1.0 - g } else { self.q(x) }
    }

    /// Pure-mode envelope traction −φ g′(x)/δ at separation d ≥ 0 (0 for d ≥ δ).
    pub(crate) fn pure_traction(&self, d: f64) -> f64 {
        let x = d * self.inv_delta;
        if x >= 1.0 {
            return 0.0;
        }
        let (_, g1, _) = self.g_all(x.max(0.0));
        -self.phi * g1 * self.inv_delta
    }

    /// Unloading line through the envelope point (m, a), m > 0:
    /// (a, slope k = min(a/m, cap), traction at zero t0 = a − k m ≥ 0).
    #[inline(always)]
    pub(crate) fn line_from(&self, a: f64, m: f64) -> (f64, f64, f64) {
        let secant = a / m;
        if secant > self.cap {
            (a, self.cap, a - self.cap * m)
        } else {
            (a, secant, 0.0)
        }
    }

    /// Pure-mode dissipation function: energy under the loading envelope from 0 to m minus
    /// the energy recoverable along the unloading line (trapezoid (t0 + a) m / 2).
    pub(crate) fn d1(&self, m: f64, a: f64, t0: f64) -> f64 {
        if m <= 0.0 {
            return 0.0;
        }
        self.phi * self.q(m * self.inv_delta) - 0.5 * (a + t0) * m
    }

    /// Rigorous upper bound of the positive envelope tangent d(pure traction)/dΔ (Pa/m);
    /// 0 for the extrinsic law, which only softens.
    pub(crate) fn envelope_stiffness_bound(&self) -> f64 {
        if !self.intrinsic {
            return 0.0;
        }
        // −φ g″/δ² ≤ φ α(1+α/m) max u^(α−2) max h^(m−2) / δ² on the pre-peak range [0, λ].
        let u = 1.0 - self.lambda;
        let pu = if self.shape < 2.0 {
            u.powf(self.shape - 2.0)
        } else {
            1.0
        };
        let h = 1.0 + self.a_over_m * self.lambda;
        let ph = if self.expo > 2.0 {
            h.powf(self.expo - 2.0)
        } else {
            1.0
        };
        self.phi * self.coef1 * pu * ph * self.inv_delta * self.inv_delta
    }

    /// Initial stiffness −φ g″(0)/δ² (intrinsic; (I7)).
    pub(crate) fn initial_stiffness(&self) -> f64 {
        self.phi * self.coef1 * self.inv_delta * self.inv_delta
    }
}

/// Bisection for a sign change of a monotone function on [lo, hi] to full precision.
pub(crate) fn bisect<F: Fn(f64) -> f64>(f: F, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = f(mid);
        if (fm > 0.0) == (flo > 0.0) && fm != 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
