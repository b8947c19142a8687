//! Typed errors of the crate.

use thiserror::Error;

/// Errors raised for invalid input, unstable parameters or a diverging run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LbmError {
    /// Relaxation time at or below the stability limit 1/2 (or not finite).
    #[error("tau = {value} must be finite and > 0.5")]
    Tau {
        /// The rejected value.
        value: f64,
    },
    /// A physical or lattice parameter outside its admissible range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Name of the field.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The bound it violates.
        reason: &'static str,
    },
    /// Lattice Mach number beyond the hard limit.
    #[error("Mach number {value} exceeds the limit {limit}")]
    Mach {
        /// Measured or requested Mach number u_lat·√3.
        value: f64,
        /// The hard limit.
        limit: f64,
    },
    /// Relative pressure excursion δp/p0 beyond the hard limit.
    #[error("pressure excursion |δp|/p0 = {value} exceeds the limit {limit}")]
    PressureExcursion {
        /// Measured or requested |δp|/p0.
        value: f64,
        /// The hard limit.
        limit: f64,
    },
    /// Inconsistent boundary conditions.
    #[error("boundary conditions: {reason}")]
    Boundary {
        /// What is inconsistent.
        reason: &'static str,
    },
    /// Invalid solid geometry.
    #[error("solid object {object}: {reason}")]
    Geometry {
        /// Index of the object.
        object: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A cell index outside the grid.
    #[error("cell ({x}, {y}) is outside the {nx} x {ny} grid")]
    CellOutOfRange {
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// Grid width.
        nx: usize,
        /// Grid height.
        ny: usize,
    },
    /// A non-finite population appeared: the run diverged.
    #[error("non-finite value in cell ({x}, {y}) at step {step}")]
    NonFinite {
        /// Column of the first bad cell found (lowest row, then lowest column).
        x: usize,
        /// Row of that cell.
        y: usize,
        /// Time step (after increment) at which it was detected.
        step: u64,
    },
}
