//! Typed errors of the lubrication fluid.

use thiserror::Error;

/// Errors raised for non-physical parameters, inconsistent geometry or a failed step.
///
/// Every variant names the offending field and, where there is one, the bound it broke.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LubricationError {
    /// Dynamic viscosity not strictly positive and finite.
    #[error("viscosity = {value} Pa·s must be finite and > 0")]
    Viscosity {
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite and strictly positive.
    #[error("{field} = {value} must be finite and > 0")]
    NotPositive {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite and ≥ 0.
    #[error("{field} = {value} must be finite and >= 0")]
    Negative {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite.
    #[error("{field} = {value} must be finite")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// Station arc lengths that are not strictly increasing (or too few stations).
    #[error("stations: need >= 2 finite, strictly increasing arc lengths; bad at index {index}")]
    Stations {
        /// First offending index (0 when there are too few stations).
        index: usize,
    },
    /// A per-station or per-cell array of the wrong length.
    #[error("{field}: expected {expected} values, got {got}")]
    Length {
        /// Name of the field.
        field: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A well station outside the interior of the path.
    #[error(
        "well station = {station} must lie strictly inside the path (0 < station < {stations})"
    )]
    WellStation {
        /// The rejected station index.
        station: usize,
        /// Number of stations of the path.
        stations: usize,
    },
    /// A NaN or infinite aperture (or compliance) value.
    #[error("{field}[{index}] = {value} must be finite")]
    BadGeometry {
        /// `"apertures"` or `"compliance"`.
        field: &'static str,
        /// Offending index.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// A negative compliance value.
    #[error("compliance[{index}] = {value} m/Pa must be >= 0")]
    NegativeCompliance {
        /// Offending index.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// In the zero-lag model a cell was decompressed below zero density: the front opens faster than
    /// fluid can reach it at this step. Use a smaller step or the lag front model.
    #[error(
        "cell {cell}: pressure {pressure} Pa is below reference − 1/compressibility (fluid mass < 0); \
         reduce the step or use FrontModel::Lag"
    )]
    Decompressed {
        /// The offending cell.
        cell: usize,
        /// The solved pressure (Pa).
        pressure: f64,
    },
    /// Fluid injected into a well cell that the solid has closed (zero volume): there is no crack
    /// to take it. Start from an open initial crack (a notch) at the well.
    #[error("well cell {cell} is closed (zero aperture) while the injection rate is > 0")]
    ClosedWell {
        /// The closed well cell.
        cell: usize,
    },
    /// The wet/lag active set of the lag front model did not settle.
    #[error("lag front active set did not converge in {iterations} iterations")]
    ActiveSetNotConverged {
        /// Iterations spent.
        iterations: usize,
    },
    /// The linear solve produced a non-finite value (should not happen for valid input).
    #[error("pressure solve produced a non-finite value in cell {cell}")]
    NonFinite {
        /// The offending cell.
        cell: usize,
    },
    /// A regrid map naming an old cell that does not exist or twice.
    #[error("carry[{index}] = {old}: old cell out of range or used twice")]
    Carry {
        /// Index in the new grid.
        index: usize,
        /// The old cell named.
        old: usize,
    },
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, LubricationError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(LubricationError::NotPositive { field, value })
    }
}

/// Checks that `value` is finite and ≥ 0.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, LubricationError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(LubricationError::Negative { field, value })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, LubricationError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LubricationError::NotFinite { field, value })
    }
}
