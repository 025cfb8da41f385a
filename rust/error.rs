//! The one error type of the core. Every variant names the culprit so the Python layer can
//! raise an exception whose message says which argument was wrong and what its value was.

use thiserror::Error;

/// Everything that can go wrong in the core on account of the caller's input.
///
/// Planning *outcomes* (no path, node limit, ...) are not errors: they are statuses in results.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// An argument is malformed: NaN, wrong length, out of its domain.
    #[error("invalid {field}: {reason} (got {value})")]
    InvalidInput {
        field: String,
        value: String,
        reason: String,
    },
    /// A shape cannot be built: fewer than 4 affinely independent points, a zero-size box, ...
    #[error("degenerate geometry in {field}: {reason}")]
    DegenerateGeometry { field: String, reason: String },
    /// A robot description is not what the kinematics needs (not a 6R serial chain, ...).
    #[error("robot model: {reason}")]
    RobotModel { reason: String },
    /// A robot description file (URDF, SRDF, mesh) is missing, unreadable or wrong: names the
    /// file and the element (link, collision, disable_collisions ...) that is at fault.
    #[error("robot file {file}: {element}: {reason}")]
    RobotFile {
        file: String,
        element: String,
        reason: String,
    },
    /// A time law could not be handed out within the limits (see `plan::time_law`).
    #[error("timing: {reason}")]
    Timing { reason: String },
}

/// Result alias for the core.
pub type CoreResult<T> = Result<T, CoreError>;

impl CoreError {
    /// Shorthand for [`CoreError::InvalidInput`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        reason: impl Into<String>,
    ) -> Self {
        CoreError::InvalidInput {
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`CoreError::DegenerateGeometry`].
    pub fn degenerate(field: impl Into<String>, reason: impl Into<String>) -> Self {
        CoreError::DegenerateGeometry {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Checks a scalar is finite, naming it in the error otherwise.
pub fn check_finite(field: &str, value: f64) -> CoreResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(field, value, "must be finite"))
    }
}

/// Checks a scalar is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> CoreResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(field, value, "must be finite and > 0"))
    }
}
