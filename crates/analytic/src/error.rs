//! The crate's error type.

use thiserror::Error;

/// Errors raised for non-physical inputs or a failed solve.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalyticError {
    /// A parameter that must be strictly positive and finite is not.
    #[error("{field} = {value} must be finite and > 0")]
    NotPositive {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite and ≥ 0 is not.
    #[error("{field} = {value} must be finite and >= 0")]
    Negative {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite is not.
    #[error("{field} = {value} must be finite")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter lies outside its admissible interval.
    #[error("{field} = {value} must lie in [{min}, {max}]")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Lower bound (inclusive).
        min: f64,
        /// Upper bound (inclusive).
        max: f64,
    },
    /// An integer size parameter lies outside its admissible interval.
    #[error("{field} = {value} must lie in [{min}, {max}]")]
    SizeOutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: usize,
        /// Lower bound (inclusive).
        min: usize,
        /// Upper bound (inclusive).
        max: usize,
    },
    /// Two arrays that must have the same length do not.
    #[error("{field}: lengths {left} and {right} differ (or are < {min})")]
    LengthMismatch {
        /// Name of the field.
        field: &'static str,
        /// Length of the first array.
        left: usize,
        /// Length of the second array.
        right: usize,
        /// Minimum admissible length.
        min: usize,
    },
    /// An iterative solve did not reach its tolerance.
    #[error("{what} did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// What was being solved.
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Final residual measure.
        residual: f64,
    },
}

/// Crate result alias.
pub type Result<T> = std::result::Result<T, AnalyticError>;

pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(AnalyticError::NotPositive { field, value })
    }
}

pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value >= 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(AnalyticError::Negative { field, value })
    }
}

pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(AnalyticError::NotFinite { field, value })
    }
}

/// A point strictly inside the crack: `value` finite with |value| < 1; returns |value|.
pub(crate) fn inside_unit(field: &'static str, value: f64) -> Result<f64> {
    let x = finite(field, value)?.abs();
    if x < 1.0 {
        Ok(x)
    } else {
        Err(AnalyticError::OutOfRange {
            field,
            value,
            min: -1.0,
            max: 1.0,
        })
    }
}

pub(crate) fn in_range(field: &'static str, value: f64, min: f64, max: f64) -> Result<f64> {
    if value >= min && value <= max {
        Ok(value)
    } else {
        Err(AnalyticError::OutOfRange {
            field,
            value,
            min,
            max,
        })
    }
}
