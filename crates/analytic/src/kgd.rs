//! Plane-strain KGD: parameters, scalings, vertex solutions and the dimensional universal
//! solution.
//!
//! Assumptions (all solutions): plane strain, infinite homogeneous linear-elastic
//! impermeable solid, Newtonian incompressible fluid (cubic law), zero fluid lag, LEFM
//! propagation (K_I = K_Ic), constant **total** injection rate Q0 (m²/s per unit thickness)
//! split equally between the two wings. ℓ is the half-length, w the full opening, p the net
//! pressure (fluid pressure − σ0). SI units throughout.

use crate::error::{AnalyticError, Result, finite, inside_unit, non_negative, positive};
use crate::special::{gamma, rgamma};
use crate::universal::UniversalKgd;
use std::f64::consts::PI;

/// K-vertex constant γ_k = (2√2/π)^{2/3}: ℓ = γ_k L_k.
pub const K_VERTEX_GAMMA: f64 = 0.932_388_154_070_823_3;
/// K-vertex constant Ω_k(0) = π^{−1/3}: w(0) = Ω_k(0) W_k.
pub const K_VERTEX_OMEGA0: f64 = 0.682_784_063_255_295_7;
/// K-vertex constant Π_k = π^{1/3}/8: p = Π_k P_k (uniform).
pub const K_VERTEX_PI: f64 = 0.183_073_985_945_190_4;

/// Material and injection parameters of a KGD fracture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KgdParams {
    /// Plane-strain modulus E′ = E/(1 − ν²) (Pa).
    pub e_prime: f64,
    /// μ′ = 12 μ (Pa·s).
    pub mu_prime: f64,
    /// K′ = (32/π)^{1/2} K_Ic (Pa·m^{1/2}).
    pub k_prime: f64,
    /// Total injection rate Q0 (m²/s), split into the two wings.
    pub q0: f64,
}

/// Characteristic length, opening and pressure at one time (m, m, Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Length scale (m).
    pub length: f64,
    /// Opening scale (m).
    pub opening: f64,
    /// Pressure scale (Pa).
    pub pressure: f64,
}

impl KgdParams {
    /// From Young's modulus `young` (Pa), Poisson ratio `poisson` ∈ [0, ½), dynamic viscosity
    /// `viscosity` (Pa·s), fracture toughness `k_ic` ≥ 0 (Pa·√m) and total rate `q0` (m²/s).
    ///
    /// # Errors
    /// Typed errors naming the offending field.
    pub fn new(young: f64, poisson: f64, viscosity: f64, k_ic: f64, q0: f64) -> Result<Self> {
        positive("young", young)?;
        if !(0.0..0.5).contains(&poisson) {
            return Err(AnalyticError::OutOfRange {
                field: "poisson",
                value: poisson,
                min: 0.0,
                max: 0.5,
            });
        }
        positive("viscosity", viscosity)?;
        non_negative("k_ic", k_ic)?;
        positive("q0", q0)?;
        Ok(Self {
            e_prime: young / (1.0 - poisson * poisson),
            mu_prime: 12.0 * viscosity,
            k_prime: (32.0 / PI).sqrt() * k_ic,
            q0,
        })
    }

    /// As [`KgdParams::new`] with the toughness given as a fracture energy G_c ≥ 0 (J/m²):
    /// K_Ic = (G_c E′)^{1/2}.
    ///
    /// # Errors
    /// Typed errors naming the offending field.
    pub fn from_fracture_energy(
        young: f64,
        poisson: f64,
        viscosity: f64,
        g_c: f64,
        q0: f64,
    ) -> Result<Self> {
        non_negative("g_c", g_c)?;
        let p = Self::new(young, poisson, viscosity, 0.0, q0)?;
        Ok(Self {
            k_prime: (32.0 / PI).sqrt() * (g_c * p.e_prime).sqrt(),
            ..p
        })
    }

    /// Mode-I toughness K_Ic = K′/(32/π)^{1/2} (Pa·√m).
    pub fn k_ic(&self) -> f64 {
        self.k_prime / (32.0 / PI).sqrt()
    }

    /// Fracture energy G_c = K_Ic²/E′ (J/m²).
    pub fn fracture_energy(&self) -> f64 {
        self.k_ic().powi(2) / self.e_prime
    }

    /// Dimensionless toughness K = K′/(E′³ μ′ Q0)^{1/4} (time-independent for KGD).
    pub fn toughness(&self) -> f64 {
        self.k_prime / (self.e_prime.powi(3) * self.mu_prime * self.q0).powf(0.25)
    }

    fn check_t(t: f64) -> Result<f64> {
        positive("t", t)
    }

    /// Viscosity scales L_m = (E′Q0³t⁴/μ′)^{1/6}, W_m = (μ′Q0³t²/E′)^{1/6},
    /// P_m = (μ′E′²/t)^{1/3} at time `t` > 0 (s).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0.
    pub fn viscosity_scales(&self, t: f64) -> Result<Scales> {
        Self::check_t(t)?;
        let (e, m, q) = (self.e_prime, self.mu_prime, self.q0);
        Ok(Scales {
            length: (e * q.powi(3) * t.powi(4) / m).powf(1.0 / 6.0),
            opening: (m * q.powi(3) * t * t / e).powf(1.0 / 6.0),
            pressure: (m * e * e / t).cbrt(),
        })
    }

    /// Toughness scales L_k = (E′Q0t/K′)^{2/3}, W_k = (K′²Q0t/E′²)^{1/3},
    /// P_k = (K′⁴/(E′Q0t))^{1/3} at time `t` > 0 (s).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0 or K′ = 0.
    pub fn toughness_scales(&self, t: f64) -> Result<Scales> {
        Self::check_t(t)?;
        positive("k_prime", self.k_prime)?;
        let (e, k, q) = (self.e_prime, self.k_prime, self.q0);
        Ok(Scales {
            length: (e * q * t / k).powf(2.0 / 3.0),
            opening: (k * k * q * t / (e * e)).cbrt(),
            pressure: (k.powi(4) / (e * q * t)).cbrt(),
        })
    }

    /// K-vertex (M = 0) solution at time t: (ℓ, w(0), p) with w(x) = w(0)(1 − x²/ℓ²)^{1/2}
    /// and uniform p (valid for K ≳ 4–6, kgd.md §4).
    ///
    /// # Errors
    /// As [`KgdParams::toughness_scales`].
    pub fn k_vertex(&self, t: f64) -> Result<Scales> {
        let s = self.toughness_scales(t)?;
        Ok(Scales {
            length: K_VERTEX_GAMMA * s.length,
            opening: K_VERTEX_OMEGA0 * s.opening,
            pressure: K_VERTEX_PI * s.pressure,
        })
    }

    /// M-vertex (K = 0) solution at time t from the Garagash & Detournay (2005) 7-term series:
    /// (ℓ, w(0), p(0)) (valid for K ≲ 0.7 to 1 %, kgd.md §4).
    ///
    /// # Errors
    /// As [`KgdParams::viscosity_scales`].
    pub fn m_vertex(&self, t: f64) -> Result<Scales> {
        let s = self.viscosity_scales(t)?;
        let m = MVertexSeries::new();
        Ok(Scales {
            length: m.gamma() * s.length,
            opening: m.omega(0.0)? * s.opening,
            pressure: m.pi(0.0)? * s.pressure,
        })
    }
}

/// The M-vertex series solution of Garagash & Detournay (2005): 7 Gegenbauer terms plus the
/// inlet term, Ω̄ = B[4s + 2ξ² ln((1−s)/(1+s))] + Σⱼ Aⱼ (1−ξ²)^{2/3} C^{(1/6)}_{2j−2}(ξ),
/// Ω = γΩ̄, γ = 0.61524 (coefficients as in kgd.md §2). The pressure of each term is
/// evaluated in closed form (₂F₁ kernels). The truncated series is accurate to ≈ 0.2 % in
/// Ω(0) (use [`UniversalKgd`] with K = 0 for the converged solution).
#[derive(Debug, Clone)]
pub struct MVertexSeries {
    /// Coefficients c_k of (1−ξ²)^{2/3 + k}, k = 0..6, after re-expanding the Gegenbauer terms.
    power: [f64; 7],
}

/// Coefficients A_j of the 7-term series (kgd.md §2).
const MV_A: [f64; 7] = [
    1.61750,
    0.39650,
    1.00297e-2,
    1.06179e-2,
    -2.97947e-3,
    -0.74268e-3,
    -1.34675e-3,
];
/// Inlet coefficient B of the series.
const MV_B: f64 = 0.06858;
/// γ of the series.
const MV_GAMMA: f64 = 0.61524;

impl Default for MVertexSeries {
    fn default() -> Self {
        Self::new()
    }
}

impl MVertexSeries {
    /// Builds the series (re-expands the Gegenbauer polynomials in powers of 1 − ξ²).
    pub fn new() -> Self {
        let lam = 1.0 / 6.0;
        let mut power = [0.0; 7];
        for (j, &a) in MV_A.iter().enumerate() {
            let n = 2 * j; // C_{2j}^{λ}(ξ) = Σ_k (−1)^k Γ(n−k+λ)/(Γ(λ) k! (n−2k)!) (2ξ)^{n−2k}
            for k in 0..=j {
                let c = (-1f64).powi(k as i32) * gamma((n - k) as f64 + lam) * rgamma(lam)
                    / (factorial(k) * factorial(n - 2 * k))
                    * 2f64.powi((n - 2 * k) as i32);
                // ξ^{2(j−k)} = (1 − u)^{j−k} = Σ_i binom(j−k, i) (−u)^i
                let e = j - k;
                for (i, pw) in power.iter_mut().enumerate().take(e + 1) {
                    *pw += a * c * binom(e, i) * (-1f64).powi(i as i32);
                }
            }
        }
        Self { power }
    }
    /// γ_m0 of the series (0.61524).
    pub fn gamma(&self) -> f64 {
        MV_GAMMA
    }
    /// Ω_m0(ξ) = w/W_m for |ξ| ≤ 1 (0 beyond).
    ///
    /// # Errors
    /// [`AnalyticError::NotFinite`] for non-finite ξ.
    pub fn omega(&self, xi: f64) -> Result<f64> {
        finite("xi", xi)?;
        let x = xi.abs();
        if x >= 1.0 {
            return Ok(0.0);
        }
        let u = 1.0 - x * x;
        let s = u.sqrt();
        let inlet = 4.0 * s + 2.0 * x * x * ((1.0 - s) / (1.0 + s)).ln();
        let inlet = if x == 0.0 { 4.0 } else { inlet };
        let mut om = MV_B * inlet;
        for (k, c) in self.power.iter().enumerate() {
            om += c * u.powf(2.0 / 3.0 + k as f64);
        }
        Ok(MV_GAMMA * om)
    }
    /// Π_m0(ξ) = p/P_m for |ξ| < 1.
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] unless |ξ| < 1.
    pub fn pi(&self, xi: f64) -> Result<f64> {
        let x = inside_unit("xi", xi)?;
        let mut p = MV_B * crate::universal::inlet_pressure(x);
        for (k, c) in self.power.iter().enumerate() {
            p += c * crate::universal::power_pressure(2.0 / 3.0 + k as f64, x);
        }
        Ok(p)
    }
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|i| i as f64).product()
}
fn binom(n: usize, k: usize) -> f64 {
    factorial(n) / (factorial(k) * factorial(n - k))
}

/// The universal KGD solution for given parameters, dimensional: solve once (per K), then
/// evaluate ℓ(t), w(x,t), p(x,t) at any t at negligible cost.
#[derive(Debug, Clone)]
pub struct KgdSolution {
    params: KgdParams,
    universal: UniversalKgd,
}

impl KgdSolution {
    /// Solves the self-similar problem for `params.toughness()` (default resolution).
    ///
    /// # Errors
    /// See [`UniversalKgd::solve`].
    pub fn new(params: KgdParams) -> Result<Self> {
        Ok(Self {
            params,
            universal: UniversalKgd::solve(params.toughness())?,
        })
    }
    /// Wraps an already solved universal solution.
    ///
    /// # Errors
    /// [`AnalyticError::OutOfRange`] if its K differs from `params.toughness()` by > 1e-9
    /// relative.
    pub fn from_universal(params: KgdParams, universal: UniversalKgd) -> Result<Self> {
        let k = params.toughness();
        if (universal.k() - k).abs() > 1e-9 * k.max(1.0) {
            return Err(AnalyticError::OutOfRange {
                field: "universal.k",
                value: universal.k(),
                min: k,
                max: k,
            });
        }
        Ok(Self { params, universal })
    }
    /// The parameters.
    pub fn params(&self) -> &KgdParams {
        &self.params
    }
    /// The dimensionless solution.
    pub fn universal(&self) -> &UniversalKgd {
        &self.universal
    }
    /// Half-length ℓ(t) = γ L_m (m).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0.
    pub fn length(&self, t: f64) -> Result<f64> {
        Ok(self.universal.gamma() * self.params.viscosity_scales(t)?.length)
    }
    /// Inlet values at time t: (ℓ, w(0), p(0)) in (m, m, Pa).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0.
    pub fn inlet(&self, t: f64) -> Result<Scales> {
        let s = self.params.viscosity_scales(t)?;
        Ok(Scales {
            length: self.universal.gamma() * s.length,
            opening: self.universal.omega0() * s.opening,
            pressure: self.universal.pi0() * s.pressure,
        })
    }
    /// Opening w(x, t) (m); 0 for |x| ≥ ℓ(t).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0, [`AnalyticError::NotFinite`] for x.
    pub fn opening(&self, x: f64, t: f64) -> Result<f64> {
        let s = self.params.viscosity_scales(t)?;
        let l = self.universal.gamma() * s.length;
        Ok(s.opening * self.universal.omega(finite("x", x)? / l)?)
    }
    /// Net pressure p(x, t) (Pa) for |x| < ℓ(t).
    ///
    /// # Errors
    /// [`AnalyticError::NotPositive`] for t ≤ 0, [`AnalyticError::OutOfRange`] for |x| ≥ ℓ.
    pub fn pressure(&self, x: f64, t: f64) -> Result<f64> {
        let s = self.params.viscosity_scales(t)?;
        let l = self.universal.gamma() * s.length;
        Ok(s.pressure * self.universal.pi(finite("x", x)? / l)?)
    }
}
