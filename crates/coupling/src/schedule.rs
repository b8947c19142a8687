//! Injection schedule Q(t) at the well.

use crate::CouplingError;

/// How the rate varies between the points of a schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Q holds the value of the last point until the next (steps).
    PiecewiseConstant,
    /// Q varies linearly between points (ramps).
    PiecewiseLinear,
}

/// Total well rate Q(t) (m²/s per unit depth, both wings) as points (tᵢ, Qᵢ), t₀ = 0 (the start of
/// injection), strictly increasing; after the last point Q keeps its last value.
///
/// Pressurisation, breakdown and propagation all run under the injection rate (breakdown is an
/// outcome, not an input); shut-in is a drop of Q to 0.
///
/// ```
/// use hydrofrac_coupling::InjectionSchedule;
/// let s = InjectionSchedule::constant_then_shut_in(2e-4, 4.0).unwrap();
/// assert_eq!(s.rate(1.0), 2e-4);
/// assert_eq!(s.rate(5.0), 0.0);
/// assert!((s.volume(0.0, 10.0) - 8e-4).abs() < 1e-18);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct InjectionSchedule {
    times: Vec<f64>,
    rates: Vec<f64>,
    interp: Interpolation,
}

impl InjectionSchedule {
    /// A schedule from points; errors name the index of a bad time or rate.
    pub fn new(points: &[(f64, f64)], interp: Interpolation) -> Result<Self, CouplingError> {
        if points.is_empty() {
            return Err(CouplingError::Schedule {
                index: 0,
                reason: "needs at least one point",
            });
        }
        for (i, &(t, q)) in points.iter().enumerate() {
            if !t.is_finite() || (i == 0 && t != 0.0) || (i > 0 && t <= points[i - 1].0) {
                return Err(CouplingError::Schedule {
                    index: i,
                    reason: "times must start at 0 and increase strictly",
                });
            }
            if !(q.is_finite() && q >= 0.0) {
                return Err(CouplingError::Schedule {
                    index: i,
                    reason: "rate must be finite and >= 0",
                });
            }
        }
        Ok(Self {
            times: points.iter().map(|p| p.0).collect(),
            rates: points.iter().map(|p| p.1).collect(),
            interp,
        })
    }
    /// Constant rate `q` for ever.
    pub fn constant(q: f64) -> Result<Self, CouplingError> {
        Self::new(&[(0.0, q)], Interpolation::PiecewiseConstant)
    }
    /// Constant rate `q` until `t_shut`, then 0 (shut-in).
    pub fn constant_then_shut_in(q: f64, t_shut: f64) -> Result<Self, CouplingError> {
        Self::new(&[(0.0, q), (t_shut, 0.0)], Interpolation::PiecewiseConstant)
    }
    /// Linear ramp 0 → `q` over `t_ramp` (> 0: a soft pressurisation), then constant `q`.
    pub fn ramp_then_constant(q: f64, t_ramp: f64) -> Result<Self, CouplingError> {
        Self::new(&[(0.0, 0.0), (t_ramp, q)], Interpolation::PiecewiseLinear)
    }
    /// The points.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.times.iter().copied().zip(self.rates.iter().copied())
    }
    /// Q(t) (0 before t = 0).
    pub fn rate(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let i = self.times.partition_point(|&ti| ti <= t) - 1;
        match self.interp {
            Interpolation::PiecewiseConstant => self.rates[i],
            Interpolation::PiecewiseLinear => {
                if i + 1 == self.times.len() {
                    self.rates[i]
                } else {
                    let s = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
                    self.rates[i] + s * (self.rates[i + 1] - self.rates[i])
                }
            }
        }
    }
    /// Exact ∫_{t0}^{t1} Q dt (m²).
    pub fn volume(&self, t0: f64, t1: f64) -> f64 {
        if t1 <= t0 {
            return 0.0;
        }
        let mut v = 0.0;
        let mut a = t0.max(0.0);
        let mut i = if a <= 0.0 {
            0
        } else {
            self.times.partition_point(|&ti| ti <= a) - 1
        };
        while a < t1 {
            let b = if i + 1 < self.times.len() {
                self.times[i + 1].min(t1)
            } else {
                t1
            };
            v += match self.interp {
                Interpolation::PiecewiseConstant => self.rates[i] * (b - a),
                Interpolation::PiecewiseLinear => {
                    0.5 * (self.rate(a) + self.rate_left(b, i)) * (b - a)
                }
            };
            a = b;
            i += 1;
            if i >= self.times.len() {
                if a < t1 {
                    v += self.rates[self.rates.len() - 1] * (t1 - a);
                }
                break;
            }
        }
        v
    }
    /// Mean rate over [t0, t1] (what a fluid step of that span should inject).
    pub fn mean_rate(&self, t0: f64, t1: f64) -> f64 {
        if t1 > t0 {
            self.volume(t0, t1) / (t1 - t0)
        } else {
            self.rate(t0)
        }
    }
    /// Rate at `t` approached from inside segment `i` (for linear pieces).
    fn rate_left(&self, t: f64, i: usize) -> f64 {
        if i + 1 >= self.times.len() {
            return self.rates[i];
        }
        let s = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        self.rates[i] + s * (self.rates[i + 1] - self.rates[i])
    }
}
