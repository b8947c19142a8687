//! Conversion between physical (SI) and lattice units.
//!
//! Lattice units: Δx = Δt = ρ0 = 1, c_s² = 1/3, p0 = c_s² ρ0 = 1/3. With a physical spacing Δx,
//! kinematic viscosity ν and density ρ, choosing either Δt or τ fixes the other through
//! ν = c_s² (τ − ½) Δx²/Δt. Scales: velocity C_u = Δx/Δt, pressure C_p = ρ C_u²,
//! force per unit depth C_F = ρ Δx³/Δt², volume rate per unit depth C_Q = Δx²/Δt.

use crate::d2q9::{CS2, P0};
use crate::error::LbmError;

/// How the time step is fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// Physical time step Δt \[s\]; τ follows.
    Dt(f64),
    /// Dimensionless relaxation time τ; Δt follows.
    Tau(f64),
}

/// Warning and hard limits for the Mach number and the pressure excursion δp/p0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Mach number above which a warning is reported (default 0.1: compressibility error ~Ma² ≈ 1 %).
    pub mach_warn: f64,
    /// Mach number above which a run is rejected (default 0.3).
    pub mach_max: f64,
    /// |δp|/p0 above which a warning is reported (default 0.01).
    pub dp_warn: f64,
    /// |δp|/p0 above which a run is rejected (default 0.1).
    pub dp_max: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            mach_warn: 0.1,
            mach_max: 0.3,
            dp_warn: 0.01,
            dp_max: 0.1,
        }
    }
}

/// A soft-limit violation (reported, not fatal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Warning {
    /// Mach number above [`Limits::mach_warn`].
    Mach {
        /// Measured value.
        value: f64,
        /// Warning level.
        level: f64,
    },
    /// |δp|/p0 above [`Limits::dp_warn`].
    PressureExcursion {
        /// Measured value.
        value: f64,
        /// Warning level.
        level: f64,
    },
    /// τ outside the accurate range \[0.6, 1.0\] for PSM walls (reference notes §2.6).
    TauOutsideAccurateRange {
        /// The relaxation time.
        tau: f64,
    },
}

/// Mach number and pressure excursion of a state, with the warnings they raise.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitReport {
    /// Mach number u_lat √3.
    pub mach: f64,
    /// |δp_lat|/p0.
    pub dp_over_p0: f64,
    /// Soft-limit violations.
    pub warnings: Vec<Warning>,
}

/// Checks a Mach number and pressure excursion against `limits`.
pub fn check_limits(
    mach: f64,
    dp_over_p0: f64,
    tau: f64,
    limits: &Limits,
) -> Result<LimitReport, LbmError> {
    if !mach.is_finite() || mach > limits.mach_max {
        return Err(LbmError::Mach {
            value: mach,
            limit: limits.mach_max,
        });
    }
    if !dp_over_p0.is_finite() || dp_over_p0 > limits.dp_max {
        return Err(LbmError::PressureExcursion {
            value: dp_over_p0,
            limit: limits.dp_max,
        });
    }
    let mut warnings = Vec::new();
    if mach > limits.mach_warn {
        warnings.push(Warning::Mach {
            value: mach,
            level: limits.mach_warn,
        });
    }
    if dp_over_p0 > limits.dp_warn {
        warnings.push(Warning::PressureExcursion {
            value: dp_over_p0,
            level: limits.dp_warn,
        });
    }
    if !(0.6..=1.0).contains(&tau) {
        warnings.push(Warning::TauOutsideAccurateRange { tau });
    }
    Ok(LimitReport {
        mach,
        dp_over_p0,
        warnings,
    })
}

/// Physical ↔ lattice unit conversion for a 2D (per unit depth) simulation.
///
/// ```
/// use hydrofrac_lbm::{Units, TimeStep};
/// // water, 10 µm cells, tau = 1
/// let u = Units::new(10e-6, 1e-6, 1000.0, TimeStep::Tau(1.0)).unwrap();
/// assert!((u.dt() - 1.0e-10 / 6.0e-6).abs() < 1e-18);          // Δt = (τ−½)Δx²/(3ν)
/// assert!((u.velocity_scale() - 0.6).abs() < 1e-12);            // C_u = Δx/Δt
/// assert!((u.pressure_to_physical(u.pressure_to_lattice(5.0)) - 5.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Units {
    dx: f64,
    dt: f64,
    nu: f64,
    rho: f64,
    tau: f64,
}

fn positive(name: &'static str, v: f64) -> Result<f64, LbmError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(LbmError::InvalidParameter {
            name,
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

impl Units {
    /// Builds the conversion from Δx \[m\], ν \[m²/s\], ρ \[kg/m³\] and either Δt \[s\] or τ.
    ///
    /// Errors: non-positive inputs ([`LbmError::InvalidParameter`]); τ ≤ ½ ([`LbmError::Tau`]).
    pub fn new(dx: f64, nu: f64, rho: f64, time: TimeStep) -> Result<Self, LbmError> {
        let dx = positive("dx", dx)?;
        let nu = positive("nu", nu)?;
        let rho = positive("rho", rho)?;
        let (dt, tau) = match time {
            TimeStep::Dt(dt) => {
                let dt = positive("dt", dt)?;
                (dt, 0.5 + nu * dt / (CS2 * dx * dx))
            }
            TimeStep::Tau(tau) => {
                if !(tau.is_finite() && tau > 0.5) {
                    return Err(LbmError::Tau { value: tau });
                }
                (CS2 * (tau - 0.5) * dx * dx / nu, tau)
            }
        };
        if !(tau.is_finite() && tau > 0.5) {
            return Err(LbmError::Tau { value: tau });
        }
        Ok(Units {
            dx,
            dt,
            nu,
            rho,
            tau,
        })
    }
    /// Cell size Δx \[m\].
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Time step Δt \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Relaxation time τ.
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// Physical kinematic viscosity ν \[m²/s\].
    pub fn nu(&self) -> f64 {
        self.nu
    }
    /// Physical density ρ \[kg/m³\].
    pub fn rho(&self) -> f64 {
        self.rho
    }
    /// Lattice viscosity ν_lat = c_s² (τ − ½).
    pub fn lattice_viscosity(&self) -> f64 {
        CS2 * (self.tau - 0.5)
    }
    /// Velocity scale C_u = Δx/Δt \[m/s\].
    pub fn velocity_scale(&self) -> f64 {
        self.dx / self.dt
    }
    /// Pressure scale C_p = ρ C_u² \[Pa\].
    pub fn pressure_scale(&self) -> f64 {
        self.rho * self.velocity_scale().powi(2)
    }
    /// Force-per-depth scale C_F = ρ Δx³/Δt² \[N/m\].
    pub fn force_scale(&self) -> f64 {
        self.rho * self.dx.powi(3) / (self.dt * self.dt)
    }
    /// Physical velocity \[m/s\] → lattice velocity.
    pub fn velocity_to_lattice(&self, u: f64) -> f64 {
        u / self.velocity_scale()
    }
    /// Lattice velocity → physical \[m/s\].
    pub fn velocity_to_physical(&self, u: f64) -> f64 {
        u * self.velocity_scale()
    }
    /// Physical pressure difference from the reference \[Pa\] → lattice deviation δp = p − p0.
    pub fn pressure_to_lattice(&self, dp: f64) -> f64 {
        dp / self.pressure_scale()
    }
    /// Lattice pressure deviation δp → physical pressure difference \[Pa\]
    /// (add the reservoir pressure p_ref yourself).
    pub fn pressure_to_physical(&self, dp: f64) -> f64 {
        dp * self.pressure_scale()
    }
    /// Lattice force (per unit depth) → physical \[N/m\].
    pub fn force_to_physical(&self, f: f64) -> f64 {
        f * self.force_scale()
    }
    /// Physical force per depth \[N/m\] → lattice.
    pub fn force_to_lattice(&self, f: f64) -> f64 {
        f / self.force_scale()
    }
    /// Physical volume rate per unit depth \[m²/s\] → lattice (cells² per step).
    pub fn volume_rate_to_lattice(&self, q: f64) -> f64 {
        q * self.dt / (self.dx * self.dx)
    }
    /// Physical length \[m\] → cells.
    pub fn length_to_lattice(&self, l: f64) -> f64 {
        l / self.dx
    }
    /// Physical time \[s\] → number of steps (rounded up).
    pub fn steps_for(&self, t: f64) -> u64 {
        (t / self.dt).ceil().max(0.0) as u64
    }
    /// Mach number of a physical speed: u_lat / c_s.
    pub fn mach(&self, u: f64) -> f64 {
        self.velocity_to_lattice(u).abs() / CS2.sqrt()
    }
    /// Reynolds number u L / ν of a physical speed and length.
    pub fn reynolds(&self, u: f64, l: f64) -> f64 {
        u * l / self.nu
    }
    /// Relative pressure excursion |δp_lat|/p0 of a physical pressure difference \[Pa\].
    pub fn pressure_excursion(&self, dp: f64) -> f64 {
        self.pressure_to_lattice(dp).abs() / P0
    }
    /// Checks the expected maximum speed \[m/s\] and pressure difference \[Pa\] of a run
    /// against `limits`: error beyond the hard limits, warnings beyond the soft ones.
    pub fn check(&self, u_max: f64, dp_max: f64, limits: &Limits) -> Result<LimitReport, LbmError> {
        check_limits(
            self.mach(u_max),
            self.pressure_excursion(dp_max),
            self.tau,
            limits,
        )
    }
}
