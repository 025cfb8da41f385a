//! One mapping from core errors to the exceptions of `armplan.errors`.
//!
//! The exception classes are defined once, in Python; this module looks them up by name so a
//! caller can `except armplan.InvalidInputError` whatever layer raised it.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::error::CoreError;

/// Builds an instance of `armplan.errors.<class_name>` with `message`.
pub(crate) fn armplan_error(class_name: &str, message: String) -> PyErr {
    Python::attach(|py| {
        let made = py
            .import("armplan.errors")
            .and_then(|m| m.getattr(class_name))
            .and_then(|cls| cls.call1((message.clone(),)));
        match made {
            Ok(instance) => PyErr::from_value(instance),
            Err(_) => PyValueError::new_err(message),
        }
    })
}

/// Wraps a core error in the exception the Python layer documents.
pub(crate) struct CoreErr(pub CoreError);

impl From<CoreError> for CoreErr {
    fn from(e: CoreError) -> Self {
        CoreErr(e)
    }
}

impl From<CoreErr> for PyErr {
    fn from(CoreErr(e): CoreErr) -> PyErr {
        let class = match &e {
            CoreError::InvalidInput { .. } => "InvalidInputError",
            CoreError::DegenerateGeometry { .. } => "GeometryError",
            CoreError::RobotModel { .. } | CoreError::RobotFile { .. } => "RobotModelError",
            CoreError::Timing { .. } => "TimingError",
        };
        armplan_error(class, e.to_string())
    }
}

/// Result alias for binding functions.
pub(crate) type PyCoreResult<T> = Result<T, CoreErr>;

/// An `InvalidInputError` naming the argument, its value and the rule it broke.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Debug, reason: &str) -> CoreErr {
    CoreErr(CoreError::invalid(field, value, reason))
}
