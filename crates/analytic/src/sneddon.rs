//! Sneddon's pressurised crack and the shut-in arrest reference.
//!
//! Plane strain, a straight crack of half-length a in an infinite linear-elastic solid,
//! uniform net pressure p on its faces (Sneddon 1946): w(x) = (4p/E′)(a² − x²)^{1/2},
//! volume V = ∫w dx = 2πpa²/E′, K_I = p(πa)^{1/2}.

use crate::error::{Result, finite, positive};
use std::f64::consts::PI;

/// Opening w(x) = (4p/E′)(a² − x²)^{1/2} (m) of Sneddon's crack; 0 for |x| ≥ a.
/// `p` net pressure (Pa, any sign), `a` half-length (m), `e_prime` plane-strain modulus (Pa).
///
/// # Errors
/// Typed errors for a ≤ 0, E′ ≤ 0 or non-finite inputs.
pub fn sneddon_opening(p: f64, a: f64, e_prime: f64, x: f64) -> Result<f64> {
    finite("p", p)?;
    positive("half_length", a)?;
    positive("e_prime", e_prime)?;
    finite("x", x)?;
    if x.abs() >= a {
        return Ok(0.0);
    }
    Ok(4.0 * p / e_prime * ((a - x) * (a + x)).sqrt())
}

/// Opening at the centre, w(0) = 4pa/E′ (m).
///
/// ```
/// let w = hydrofrac_analytic::sneddon_centre_opening(1e6, 1.0, 4e9).unwrap();
/// assert!((w - 1e-3).abs() < 1e-15);
/// ```
///
/// # Errors
/// As [`sneddon_opening`].
pub fn sneddon_centre_opening(p: f64, a: f64, e_prime: f64) -> Result<f64> {
    sneddon_opening(p, a, e_prime, 0.0)
}

/// Volume per unit thickness V = 2πpa²/E′ (m²).
///
/// # Errors
/// As [`sneddon_opening`].
pub fn sneddon_volume(p: f64, a: f64, e_prime: f64) -> Result<f64> {
    finite("p", p)?;
    positive("half_length", a)?;
    positive("e_prime", e_prime)?;
    Ok(2.0 * PI * p * a * a / e_prime)
}

/// Stress-intensity factor K_I = p(πa)^{1/2} (Pa·√m).
///
/// # Errors
/// As [`sneddon_opening`].
pub fn sneddon_stress_intensity(p: f64, a: f64) -> Result<f64> {
    finite("p", p)?;
    positive("half_length", a)?;
    Ok(p * (PI * a).sqrt())
}

/// Arrested state of a shut-in fracture holding volume V (per unit thickness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShutIn {
    /// Arrest half-length ℓa = (E′V/(2√π K_Ic))^{2/3} (m).
    pub length: f64,
    /// Uniform net pressure p = K_Ic/(πℓa)^{1/2} (Pa).
    pub pressure: f64,
    /// Centre opening w(0) = 4pℓa/E′ (m).
    pub centre_opening: f64,
}

/// Shut-in arrest: once the fluid has equilibrated (uniform pressure, no flow), a fracture of
/// volume `volume` (m²) in a solid of plane-strain modulus `e_prime` (Pa) and toughness
/// `k_ic` (Pa·√m) stands at K_I = K_Ic with the Sneddon shape.
///
/// # Errors
/// Typed errors for non-positive or non-finite inputs.
pub fn shut_in_arrest(volume: f64, e_prime: f64, k_ic: f64) -> Result<ShutIn> {
    positive("volume", volume)?;
    positive("e_prime", e_prime)?;
    positive("k_ic", k_ic)?;
    let length = (e_prime * volume / (2.0 * PI.sqrt() * k_ic)).powf(2.0 / 3.0);
    let pressure = k_ic / (PI * length).sqrt();
    Ok(ShutIn {
        length,
        pressure,
        centre_opening: 4.0 * pressure * length / e_prime,
    })
}
