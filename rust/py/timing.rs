//! `armplan._core.time_optimal`: the time law of `plan::time_law` on a joint path.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::convert::{joints_from, joints_to, vec_to};
use super::errors::{invalid, PyCoreResult};
use crate::kinematics::{JointVector, DOF};
use crate::plan::time_law::{time_optimal as core_time_optimal, TimeLawSettings};

/// (times_s, q, qd, qdd, path_deviation_rad).
type Timed<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    f64,
);

fn limits(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyCoreResult<JointVector> {
    let v = a.as_array();
    if v.len() != DOF {
        return Err(invalid(name, v.shape(), "must have shape (6,)"));
    }
    Ok(std::array::from_fn(|j| v[j]))
}

/// The time-optimal rest-to-rest time law along `path` (M, 6), sampled every `dt` seconds
/// within `velocity_limits` / `acceleration_limits` (6,), solved on limits shrunk by `margin`.
#[pyfunction]
#[pyo3(signature = (path, dt, velocity_limits, acceleration_limits, margin, max_rescalings))]
fn time_optimal<'py>(
    py: Python<'py>,
    path: PyReadonlyArray2<'py, f64>,
    dt: f64,
    velocity_limits: PyReadonlyArray1<'py, f64>,
    acceleration_limits: PyReadonlyArray1<'py, f64>,
    margin: f64,
    max_rescalings: usize,
) -> PyCoreResult<Timed<'py>> {
    let path = joints_from("path", &path)?;
    let settings = TimeLawSettings {
        velocity_limits: limits("velocity_limits", &velocity_limits)?,
        acceleration_limits: limits("acceleration_limits", &acceleration_limits)?,
        margin,
        dt_s: dt,
        max_rescalings,
    };
    let timed = py.detach(|| core_time_optimal(&path, &settings))?;
    Ok((
        vec_to(py, timed.times_s),
        joints_to(py, &timed.q),
        joints_to(py, &timed.qd),
        joints_to(py, &timed.qdd),
        timed.path_deviation_rad,
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(time_optimal, m)?)?;
    Ok(())
}
