//! `armplan._core.validate_q_path`: the validator on a joint path, for independent checks.

use numpy::PyReadonlyArray2;
use pyo3::prelude::*;

use super::convert::joints_from;
use super::errors::{invalid, PyCoreResult};
use super::geometry::PyScene;
use super::kinematics::PyRobot;
use super::plan::PyFault;
use crate::arm::{ArmWorld, ValidationSettings, Validator};

/// (valid, first_bad_segment, min_clearance_m, states_checked, fault).
type PathCheck = (bool, Option<usize>, f64, usize, Option<PyFault>);

/// Validates a piecewise-linear joint path: (valid, first_bad_segment, min_clearance_m,
/// states_checked, fault). With `exact_clearance` every distance is computed exactly, so the
/// minimum is the true one even far from obstacles (slower; for independent checks).
#[pyfunction]
#[pyo3(signature = (robot, scene, q_path, clearance_m, joint_step_rad, tool_step_m, exact_clearance=false))]
#[allow(clippy::needless_pass_by_value, clippy::too_many_arguments)]
fn validate_q_path<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    scene: PyRef<'py, PyScene>,
    q_path: PyReadonlyArray2<'py, f64>,
    clearance_m: f64,
    joint_step_rad: f64,
    tool_step_m: f64,
    exact_clearance: bool,
) -> PyCoreResult<PathCheck> {
    let path = joints_from("q_path", &q_path)?;
    let settings = crate::plan::ValidationStage {
        clearance_m,
        joint_step_rad,
        tool_step_m,
    };
    settings.validate().map_err(|e| match e {
        crate::CoreError::InvalidInput {
            field,
            value,
            reason,
        } => invalid(field.trim_start_matches("validation."), value, &reason),
        other => other.into(),
    })?;
    let (r, sc) = (&robot.inner, &scene.inner);
    let rep = py.detach(|| {
        let vs: ValidationSettings = settings.validator_settings();
        let world = ArmWorld::new(r, sc);
        world.allowed.check_names()?;
        let mut v = Validator::new(world, vs);
        if exact_clearance {
            v = v.exact();
        }
        Ok::<_, crate::CoreError>(v.path(&path))
    })?;
    Ok((
        rep.valid,
        rep.first_bad_segment,
        rep.min_clearance_m,
        rep.states_checked,
        rep.fault.map(PyFault),
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(validate_q_path, m)?)?;
    Ok(())
}
