//! Fluid properties and the cubic law.

use crate::error::{LubricationError, finite, positive};

/// Isothermal compressibility of water at 20 °C, 4.5e-10 1/Pa (bulk modulus ≈ 2.2 GPa).
pub const WATER_COMPRESSIBILITY: f64 = 4.5e-10;
/// Isothermal compressibility of glycerol at 20 °C, ≈ 2.2e-10 1/Pa (bulk modulus ≈ 4.5 GPa).
pub const GLYCEROL_COMPRESSIBILITY: f64 = 2.2e-10;

/// A Newtonian, slightly compressible fluid.
///
/// The density is linear in pressure, ρ = ρ₀ [1 + c_f (p − p_ref)]; all fluid amounts in this
/// crate are *reference volumes* m/ρ₀ (m² per unit depth), so ρ₀ itself never enters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    viscosity: f64,
    compressibility: f64,
    reference_pressure: f64,
}

impl Fluid {
    /// A fluid of dynamic viscosity μ (Pa·s, > 0), compressibility c_f (1/Pa, > 0) and reference
    /// pressure p_ref (Pa, finite) at which its density is ρ₀.
    ///
    /// A strictly positive c_f keeps the pressure system non-singular in a closed crack; use the
    /// physical value (e.g. [`WATER_COMPRESSIBILITY`]).
    pub fn new(
        viscosity: f64,
        compressibility: f64,
        reference_pressure: f64,
    ) -> Result<Self, LubricationError> {
        if !(viscosity.is_finite() && viscosity > 0.0) {
            return Err(LubricationError::Viscosity { value: viscosity });
        }
        positive("compressibility", compressibility)?;
        finite("reference_pressure", reference_pressure)?;
        Ok(Self {
            viscosity,
            compressibility,
            reference_pressure,
        })
    }

    /// Water: μ = 1.0e-3 Pa·s, c_f = [`WATER_COMPRESSIBILITY`].
    pub fn water(reference_pressure: f64) -> Result<Self, LubricationError> {
        Self::new(1.0e-3, WATER_COMPRESSIBILITY, reference_pressure)
    }

    /// Dynamic viscosity μ (Pa·s).
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }
    /// Compressibility c_f (1/Pa).
    pub fn compressibility(&self) -> f64 {
        self.compressibility
    }
    /// Reference pressure p_ref (Pa).
    pub fn reference_pressure(&self) -> f64 {
        self.reference_pressure
    }
    /// Relative density ρ/ρ₀ = 1 + c_f (p − p_ref) at pressure `p`.
    pub fn relative_density(&self, p: f64) -> f64 {
        1.0 + self.compressibility * (p - self.reference_pressure)
    }
    /// Mobility w³/(12μ) (m³/(Pa·s)) of a slot of aperture `w` (negative apertures count as closed).
    pub fn mobility(&self, w: f64) -> f64 {
        let w = w.max(0.0);
        w * w * w / (12.0 * self.viscosity)
    }
}

/// Cubic-law flux per unit depth q = −w³/(12μ) ∂p/∂x (m²/s) of a slot of aperture `w` (m).
///
/// ```
/// let q = hydrofrac_lubrication::cubic_law_flux(1e-3, 1e-3, -12.0).unwrap();
/// assert!((q - 1e-6).abs() < 1e-18);
/// ```
pub fn cubic_law_flux(aperture: f64, viscosity: f64, dp_dx: f64) -> Result<f64, LubricationError> {
    if !(viscosity.is_finite() && viscosity > 0.0) {
        return Err(LubricationError::Viscosity { value: viscosity });
    }
    Ok(-aperture.powi(3) / (12.0 * viscosity) * dp_dx)
}

/// ∫₀ᵈ dx / w³ for an aperture linear from `a` to `b` over length `d`: d (a + b) / (2 a² b²).
///
/// Infinite when either end is closed (≤ 0): a closed station carries no flow.
pub(crate) fn inverse_cube_integral(d: f64, a: f64, b: f64) -> f64 {
    if a <= 0.0 || b <= 0.0 {
        return f64::INFINITY;
    }
    let r = d * (a + b) / (2.0 * a * a * b * b);
    if r.is_finite() { r } else { f64::INFINITY }
}
