//! The crate's error type.

use thiserror::Error;

/// Errors raised for non-physical materials, broken meshes, bad loads or unstable steps.
///
/// Every variant names the offending field and the bound it violates.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FemError {
    /// Poisson ratio outside (-1, 0.5).
    #[error("poisson_ratio = {value} must lie in (-1, 0.5)")]
    PoissonRatio {
        /// The rejected value.
        value: f64,
    },
    /// A material or model parameter is not finite or not strictly positive.
    #[error("`{field}` = {value} must be finite and > 0")]
    NonPositive {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter is not finite or negative.
    #[error("`{field}` = {value} must be finite and >= 0")]
    Negative {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("`{field}` = {value} must be finite")]
    NonFinite {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter lies outside its documented range.
    #[error("`{field}` = {value} must lie in [{min}, {max}]")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// An element has (numerically) zero or negative area.
    #[error("element {element}: area {area} m² is not > {min_area} m² (degenerate triangle)")]
    DegenerateElement {
        /// The element.
        element: usize,
        /// Its signed area.
        area: f64,
        /// The minimum accepted area.
        min_area: f64,
    },
    /// A node, element, facet or cohesive index is out of range.
    #[error("{what} index {index} is out of range (count {count})")]
    IndexOutOfRange {
        /// What was indexed (`node`, `element`, `facet`, ...).
        what: &'static str,
        /// The index.
        index: usize,
        /// The number of entities.
        count: usize,
    },
    /// An array has the wrong length.
    #[error("`{field}` has length {len}, expected {expected}")]
    Length {
        /// Name of the array.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The expected length.
        expected: usize,
    },
    /// A pressure was set on a facet that has no free face (an uncut interior facet).
    #[error("facet {facet} is an uncracked interior facet: it has no free face to load")]
    FacetNotLoadable {
        /// The facet.
        facet: u32,
    },
    /// The requested time step exceeds the stable limit estimate.
    #[error(
        "time step dt = {dt} s exceeds the stable limit {limit} s (2/sqrt(lambda_max(M^-1 K)))"
    )]
    TimeStepTooLarge {
        /// The requested step.
        dt: f64,
        /// The estimated stable limit (already below the true limit).
        limit: f64,
    },
    /// The solution became non-finite (NaN or infinity) during a step.
    #[error("the state became non-finite at step {step} (t = {time} s)")]
    NonFiniteState {
        /// The step count at which the state was found non-finite.
        step: u64,
        /// The model time.
        time: f64,
    },
    /// A node has zero lumped mass (it belongs to no element).
    #[error("node {node} has zero lumped mass (it belongs to no element)")]
    ZeroMass {
        /// The node.
        node: usize,
    },
    /// The static (sparse Cholesky) solve failed: the constrained stiffness is singular.
    #[error("static solve failed: {reason}")]
    StaticSolve {
        /// Why.
        reason: String,
    },
    /// [`crate::Model::step_with`], [`crate::Model::begin_step`] or a method that changes the
    /// model (loads, conditions, state, topology, masses) was called while a step begun by
    /// [`crate::Model::begin_step`] awaits [`crate::Model::finish_step`].
    #[error("a step begun by begin_step awaits finish_step")]
    StepInProgress,
    /// [`crate::Model::finish_step`] was called with no step begun.
    #[error("finish_step called with no step begun by begin_step")]
    NoStepInProgress,
    /// An error reported by the topology crate.
    #[error("topology: {0}")]
    Topology(String),
    /// An error reported by the cohesive law.
    #[error("cohesive law: {0}")]
    CohesiveLaw(String),
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, FemError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FemError::NonPositive { field, value })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, FemError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(FemError::Negative { field, value })
    }
}

/// Checks that an array `field` has exactly `expected` entries.
pub(crate) fn length(field: &'static str, len: usize, expected: usize) -> Result<(), FemError> {
    if len == expected {
        Ok(())
    } else {
        Err(FemError::Length {
            field,
            len,
            expected,
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, FemError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FemError::NonFinite { field, value })
    }
}
