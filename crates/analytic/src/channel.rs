//! Channel flows between parallel walls: Poiseuille, Couette, the cubic law and slots of
//! varying aperture.
//!
//! Steady, incompressible, Newtonian, fully developed laminar flow (Re·w/L ≪ 1 for slots);
//! walls at y = 0 and y = w; flux per unit depth (m²/s). Lubrication approximation for a
//! slowly varying aperture w(x): q = Δp / ∫₀ᴸ 12μ/w³ dx with Δp = p(0) − p(L).

use crate::error::{AnalyticError, Result, finite, positive};
use crate::special::gauss_legendre;

/// Poiseuille velocity u(y) = G y (w − y)/(2μ), G = −dp/dx (Pa/m), 0 ≤ y ≤ w (m/s).
///
/// # Errors
/// Typed errors for w ≤ 0, μ ≤ 0, non-finite G or y outside [0, w].
pub fn poiseuille_velocity(
    y: f64,
    aperture: f64,
    pressure_gradient: f64,
    viscosity: f64,
) -> Result<f64> {
    positive("aperture", aperture)?;
    positive("viscosity", viscosity)?;
    finite("pressure_gradient", pressure_gradient)?;
    crate::error::in_range("y", y, 0.0, aperture)?;
    Ok(-pressure_gradient * y * (aperture - y) / (2.0 * viscosity))
}

/// Couette velocity u(y) = U y/w for a wall at y = w moving at U (m/s), 0 ≤ y ≤ w.
///
/// # Errors
/// Typed errors for w ≤ 0, non-finite U or y outside [0, w].
pub fn couette_velocity(y: f64, aperture: f64, wall_velocity: f64) -> Result<f64> {
    positive("aperture", aperture)?;
    finite("wall_velocity", wall_velocity)?;
    crate::error::in_range("y", y, 0.0, aperture)?;
    Ok(wall_velocity * y / aperture)
}

/// Couette flux q = U w/2 (m²/s).
///
/// # Errors
/// As [`couette_velocity`].
pub fn couette_flux(aperture: f64, wall_velocity: f64) -> Result<f64> {
    positive("aperture", aperture)?;
    finite("wall_velocity", wall_velocity)?;
    Ok(0.5 * wall_velocity * aperture)
}

/// Cubic-law flux q = −w³/(12μ) dp/dx (m²/s).
///
/// # Errors
/// Typed errors for w ≤ 0, μ ≤ 0 or non-finite dp/dx.
pub fn cubic_law_flux(aperture: f64, pressure_gradient: f64, viscosity: f64) -> Result<f64> {
    positive("aperture", aperture)?;
    positive("viscosity", viscosity)?;
    finite("pressure_gradient", pressure_gradient)?;
    Ok(-aperture.powi(3) * pressure_gradient / (12.0 * viscosity))
}

/// Flux through a slot whose aperture varies linearly from `w0` to `w1` over `length`:
/// ∫₀ᴸ dx/w³ = L (w0 + w1)/(2 w0² w1²), q = Δp/(12μ ∫ dx/w³).
///
/// # Errors
/// Typed errors for non-positive apertures, length or viscosity, or non-finite Δp.
pub fn slot_flux_linear(
    w0: f64,
    w1: f64,
    length: f64,
    delta_p: f64,
    viscosity: f64,
) -> Result<f64> {
    positive("w0", w0)?;
    positive("w1", w1)?;
    positive("length", length)?;
    positive("viscosity", viscosity)?;
    finite("delta_p", delta_p)?;
    let r = linear_segment_resistance(length, w0, w1);
    Ok(delta_p / (12.0 * viscosity * r))
}

/// ∫ dx/w³ over a segment of length `dx` whose aperture varies linearly from `w0` to `w1`:
/// dx (w0 + w1)/(2 w0² w1²).
fn linear_segment_resistance(dx: f64, w0: f64, w1: f64) -> f64 {
    dx * (w0 + w1) / (2.0 * w0 * w0 * w1 * w1)
}

/// Flux through a slot with a piecewise-linear aperture `apertures` at increasing positions
/// `positions` (exact integral of 12μ/w³ on each segment).
///
/// # Errors
/// [`AnalyticError::LengthMismatch`] for different lengths or fewer than 2 nodes; typed
/// errors for non-positive apertures, non-increasing positions or bad μ, Δp.
pub fn slot_flux(
    positions: &[f64],
    apertures: &[f64],
    delta_p: f64,
    viscosity: f64,
) -> Result<f64> {
    if positions.len() != apertures.len() || positions.len() < 2 {
        return Err(AnalyticError::LengthMismatch {
            field: "positions/apertures",
            left: positions.len(),
            right: apertures.len(),
            min: 2,
        });
    }
    positive("viscosity", viscosity)?;
    finite("delta_p", delta_p)?;
    let mut r = 0.0;
    for i in 0..positions.len() - 1 {
        let (w0, w1) = (
            positive("apertures", apertures[i])?,
            positive("apertures", apertures[i + 1])?,
        );
        let dx = positive("positions (increments)", positions[i + 1] - positions[i])?;
        r += linear_segment_resistance(dx, w0, w1);
    }
    Ok(delta_p / (12.0 * viscosity * r))
}

/// Flux through a slot of aperture w(x), 0 ≤ x ≤ `length`, given as a function; the
/// resistance integral uses `panels` × 8-point Gauss–Legendre (1 ≤ panels ≤ 10⁶).
///
/// # Errors
/// Typed errors for bad scalars, and [`AnalyticError::NotPositive`] (field `aperture(x)`)
/// if w(x) ≤ 0 or non-finite at a quadrature node.
pub fn slot_flux_fn<F: Fn(f64) -> f64>(
    aperture: F,
    length: f64,
    delta_p: f64,
    viscosity: f64,
    panels: usize,
) -> Result<f64> {
    positive("length", length)?;
    positive("viscosity", viscosity)?;
    finite("delta_p", delta_p)?;
    if !(1..=1_000_000).contains(&panels) {
        return Err(AnalyticError::SizeOutOfRange {
            field: "panels",
            value: panels,
            min: 1,
            max: 1_000_000,
        });
    }
    let (gx, gw) = gauss_legendre(8);
    let h = length / panels as f64;
    let mut r = 0.0;
    for p in 0..panels {
        let x0 = p as f64 * h;
        for (x, w) in gx.iter().zip(&gw) {
            let wx = positive("aperture(x)", aperture(x0 + 0.5 * h * (x + 1.0)))?;
            r += 0.5 * h * w / wx.powi(3);
        }
    }
    Ok(delta_p / (12.0 * viscosity * r))
}
