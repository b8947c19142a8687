//! The cohesive-law interface, a bilinear law for tests, and the 4-node cohesive kernel.
//!
//! # The trait
//! A [`CohesiveLaw`] maps the local separations (Δn, Δt) of one integration point and its history
//! to tractions (Tn, Tt) (Pa) and an updated history. It is *pure*: [`CohesiveLaw::evaluate`]
//! returns the new history inside [`CohesiveResponse`] and the caller stores it once a step is
//! accepted. Sign conventions: Δn > 0 is opening, Tn > 0 is a traction that resists opening
//! (tensile); Δt and Tt are measured along the element's tangent.
//!
//! Each cohesive element carries its own law instance (so a facet's own strength from a
//! [`crate::StrengthField`] enters through [`CohesiveLaw::with_strengths`]) and one history per
//! integration point.
//!
//! # The element
//! Node pairs (minus₀, plus₀), (minus₁, plus₁) coincide in the reference configuration. The
//! displacement jump at parameter ξ ∈ [−1, 1] is ⟦u⟧(ξ) = Σᵢ Nᵢ(ξ)(u(plusᵢ) − u(minusᵢ)) with
//! N₀ = (1−ξ)/2, N₁ = (1+ξ)/2. The local frame lives on the *deformed mid-line*
//! x̄ᵢ = (x(minusᵢ) + x(plusᵢ))/2: t = (x̄₁ − x̄₀)/|x̄₁ − x̄₀|, n = (t_y, −t_x), which points from
//! the minus into the plus side (topology convention). Δn = ⟦u⟧·n, Δt = ⟦u⟧·t. The integral
//! over the facet uses the *reference* length L₀ (small strain) and two Gauss points
//! ξ = ∓1/√3 with weights L₀ t/2 each (exact for the bilinear stiffness of a linear jump).
//! The internal force is f(plusᵢ) = +∫Nᵢ(Tn n + Tt t), f(minusᵢ) = −∫Nᵢ(Tn n + Tt t).

use crate::error::{FemError, positive};

/// The response of a cohesive law at one integration point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CohesiveResponse<S> {
    /// Normal traction Tn (Pa), positive in tension.
    pub traction_n: f64,
    /// Tangential traction Tt (Pa).
    pub traction_t: f64,
    /// The updated history (store it when the step is accepted).
    pub state: S,
    /// Reversible (elastically recoverable) energy stored at this point (J/m²).
    pub reversible_energy: f64,
}

/// A traction–separation law with history, used by every cohesive element.
///
/// Implemented here by [`BilinearLaw`] and, with the `ppr` feature, by `hydrofrac_ppr::PprLaw`.
pub trait CohesiveLaw: Clone + Send + Sync {
    /// History of one integration point.
    type State: Copy + Send + Sync + std::fmt::Debug;
    /// Zero history (intrinsic elements present from the start).
    fn initial_state(&self) -> Self::State;
    /// History of an element inserted extrinsically while the facet carried the traction
    /// (t_n, t_t) (Pa): the traction at zero separation should continue it (no jump).
    fn insertion_state(&self, t_n: f64, t_t: f64) -> Self::State;
    /// Tractions at separations (Δn, Δt) (m) given the history.
    fn evaluate(
        &self,
        state: &Self::State,
        delta_n: f64,
        delta_t: f64,
    ) -> CohesiveResponse<Self::State>;
    /// An upper bound (kn, kt) (Pa/m) of the stiffness `evaluate` can produce — used by the
    /// stable time-step estimate.
    fn max_stiffness(&self) -> (f64, f64);
    /// The normal and shear strengths (σ_max, τ_max) (Pa), used by the insertion criterion.
    fn strengths(&self) -> (f64, f64);
    /// The same law with other strengths (the fracture energies are kept).
    fn with_strengths(&self, sigma_max: f64, tau_max: f64) -> Result<Self, FemError>;
    /// Whether the point is fully separated (no traction except contact).
    fn is_failed(&self, state: &Self::State) -> bool;
    /// Energy dissipated at the point so far (J/m²), according to the law's own bookkeeping.
    fn dissipated_energy(&self, state: &Self::State) -> f64;
}

/// A bilinear (linear rise, linear softening) coupled-mode law for tests and verification.
///
/// Effective separation δ = √(⟨Δn⟩² + Δt²); envelope T(δ) = k δ for δ ≤ δ₀ and
/// σ_c (δ_c − δ)/(δ_c − δ₀) for δ₀ < δ < δ_c, 0 beyond; δ_c = 2φ/σ_c so the area is φ;
/// δ₀ = η δ_c; k = σ_c/δ₀. Unloading follows the secant to the origin (damage
/// D = 1 − T(δ_max)/(k δ_max)); in compression Tn = k Δn (contact penalty), also after failure.
/// Tractions: Tn = k(1−D)Δn (Δn ≥ 0), Tt = k(1−D)Δt. The shear strength τ_c is used only by the
/// insertion criterion. [`CohesiveLaw::insertion_state`] is the zero history: this law starts
/// from zero traction (use it intrinsically; the PPR law handles extrinsic continuity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilinearLaw {
    sigma_c: f64,
    tau_c: f64,
    phi: f64,
    eta: f64,
    delta_c: f64,
    delta_0: f64,
    k: f64,
}

/// History of [`BilinearLaw`]: the largest effective separation reached (m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BilinearState {
    /// Largest effective separation reached (m).
    pub delta_max: f64,
}

impl BilinearLaw {
    /// σ_c, τ_c (Pa), fracture energy φ (J/m²) and η = δ₀/δ_c ∈ (0, 1).
    pub fn new(sigma_c: f64, tau_c: f64, phi: f64, eta: f64) -> Result<Self, FemError> {
        positive("sigma_c", sigma_c)?;
        positive("tau_c", tau_c)?;
        positive("phi", phi)?;
        if !(eta > 0.0 && eta < 1.0) {
            return Err(FemError::OutOfRange {
                field: "eta",
                value: eta,
                min: 0.0,
                max: 1.0,
            });
        }
        let delta_c = 2.0 * phi / sigma_c;
        let delta_0 = eta * delta_c;
        Ok(Self {
            sigma_c,
            tau_c,
            phi,
            eta,
            delta_c,
            delta_0,
            k: sigma_c / delta_0,
        })
    }
    /// Final separation δ_c = 2φ/σ_c (m).
    pub fn delta_c(&self) -> f64 {
        self.delta_c
    }
    /// Initial stiffness k = σ_c/δ₀ (Pa/m).
    pub fn stiffness(&self) -> f64 {
        self.k
    }
    /// Fracture energy φ (J/m²).
    pub fn fracture_energy(&self) -> f64 {
        self.phi
    }
    fn envelope(&self, d: f64) -> f64 {
        if d <= self.delta_0 {
            self.k * d
        } else if d < self.delta_c {
            self.sigma_c * (self.delta_c - d) / (self.delta_c - self.delta_0)
        } else {
            0.0
        }
    }
}

impl CohesiveLaw for BilinearLaw {
    type State = BilinearState;
    fn initial_state(&self) -> BilinearState {
        BilinearState::default()
    }
    fn insertion_state(&self, _t_n: f64, _t_t: f64) -> BilinearState {
        BilinearState::default()
    }
    fn evaluate(&self, s: &BilinearState, dn: f64, dt: f64) -> CohesiveResponse<BilinearState> {
        let dnp = dn.max(0.0);
        let d = (dnp * dnp + dt * dt).sqrt();
        let dm = s.delta_max.max(d);
        let keff = if dm <= self.delta_0 {
            self.k
        } else {
            self.envelope(dm) / dm
        };
        let (tn, contact) = if dn >= 0.0 {
            (keff * dn, 0.0)
        } else {
            (self.k * dn, 0.5 * self.k * dn * dn)
        };
        CohesiveResponse {
            traction_n: tn,
            traction_t: keff * dt,
            state: BilinearState { delta_max: dm },
            reversible_energy: 0.5 * keff * d * d + contact,
        }
    }
    fn max_stiffness(&self) -> (f64, f64) {
        (self.k, self.k)
    }
    fn strengths(&self) -> (f64, f64) {
        (self.sigma_c, self.tau_c)
    }
    fn with_strengths(&self, sigma_max: f64, tau_max: f64) -> Result<Self, FemError> {
        Self::new(sigma_max, tau_max, self.phi, self.eta)
    }
    fn is_failed(&self, s: &BilinearState) -> bool {
        s.delta_max >= self.delta_c
    }
    fn dissipated_energy(&self, s: &BilinearState) -> f64 {
        let dm = s.delta_max;
        if dm <= self.delta_0 {
            return 0.0;
        }
        if dm >= self.delta_c {
            return self.phi;
        }
        let (d0, dc) = (self.delta_0, self.delta_c);
        let prim = |x: f64| dc * x - 0.5 * x * x;
        let w = 0.5 * self.sigma_c * d0 + self.sigma_c / (dc - d0) * (prim(dm) - prim(d0));
        w - 0.5 * self.envelope(dm) * dm
    }
}

/// Gauss abscissae on [−1, 1] used by the cohesive element.
pub const GAUSS_XI: [f64; 2] = [-0.577_350_269_189_625_8, 0.577_350_269_189_625_8];

/// Local frame (t, n) of a cohesive element from the current positions of its 4 nodes
/// `[minus0, minus1, plus0, plus1]`; `None` if the mid-line has (numerically) zero length.
#[inline]
pub fn frame(x: &[[f64; 2]; 4]) -> Option<([f64; 2], [f64; 2])> {
    let m0 = [0.5 * (x[0][0] + x[2][0]), 0.5 * (x[0][1] + x[2][1])];
    let m1 = [0.5 * (x[1][0] + x[3][0]), 0.5 * (x[1][1] + x[3][1])];
    let d = [m1[0] - m0[0], m1[1] - m0[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if l <= 0.0 || !l.is_finite() {
        return None;
    }
    let t = [d[0] / l, d[1] / l];
    Some((t, [t[1], -t[0]]))
}

/// Local separations (Δn, Δt) at Gauss point `q` from the 8 nodal displacements
/// `[minus0, minus1, plus0, plus1]` and the frame.
#[inline]
pub fn separations(u: &[[f64; 2]; 4], t: [f64; 2], n: [f64; 2], q: usize) -> (f64, f64) {
    let xi = GAUSS_XI[q];
    let (n0, n1) = (0.5 * (1.0 - xi), 0.5 * (1.0 + xi));
    let j = [
        n0 * (u[2][0] - u[0][0]) + n1 * (u[3][0] - u[1][0]),
        n0 * (u[2][1] - u[0][1]) + n1 * (u[3][1] - u[1][1]),
    ];
    (j[0] * n[0] + j[1] * n[1], j[0] * t[0] + j[1] * t[1])
}

/// Adds the nodal forces of the tractions (Tn, Tt) at Gauss point `q` (weight `w` = L₀ t/2)
/// into `f` (`[minus0, minus1, plus0, plus1]`).
#[inline]
pub fn add_forces(
    f: &mut [[f64; 2]; 4],
    t: [f64; 2],
    n: [f64; 2],
    q: usize,
    w: f64,
    tn: f64,
    tt: f64,
) {
    let xi = GAUSS_XI[q];
    let shape = [0.5 * (1.0 - xi), 0.5 * (1.0 + xi)];
    let tr = [tn * n[0] + tt * t[0], tn * n[1] + tt * t[1]];
    for i in 0..2 {
        let s = w * shape[i];
        f[2 + i][0] += s * tr[0];
        f[2 + i][1] += s * tr[1];
        f[i][0] -= s * tr[0];
        f[i][1] -= s * tr[1];
    }
}
