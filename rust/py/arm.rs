//! Bindings for whole-arm planning, validation and Jia's baseline. Convert, release the GIL,
//! call the core; the Python layer (`armplan.planner`, `armplan.baselines`) wraps the dicts.

use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{invalid, PyCoreResult};
use super::geometry::PyScene;
use super::interrupt::run_interruptible;
use super::kinematics::PyRobot;
use crate::arm::jia_astar::{jia_astar, JiaStatus};
use crate::arm::planner::{plan_cancellable, Endpoint, PlanOutput, PlannerSettings};
use crate::arm::{ArmWorld, ValidationSettings, Validator};
use crate::kinematics::{isometry_from_matrix, JointVector, DOF};

fn endpoint(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Endpoint> {
    let v = a.as_array();
    match v.shape() {
        [1, 6] => Ok(Endpoint::Joints(std::array::from_fn(|i| v[[0, i]]))),
        [4, 4] => {
            let m = nalgebra::Matrix4::from_fn(|r, c| v[[r, c]]);
            Ok(Endpoint::Pose(isometry_from_matrix(name, &m)?))
        }
        s => Err(invalid(
            name,
            s,
            "must be a (1, 6) joint vector or a (4, 4) pose",
        )),
    }
}

fn q_rows(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Vec<JointVector>> {
    let v = a.as_array();
    if v.ncols() != DOF {
        return Err(invalid(name, a.shape(), "must have shape (N, 6)"));
    }
    let mut out = Vec::with_capacity(v.nrows());
    for (i, row) in v.rows().into_iter().enumerate() {
        let q: JointVector = std::array::from_fn(|k| row[k]);
        if !q.iter().all(|x| x.is_finite()) {
            return Err(invalid(&format!("{name}[{i}]"), q, "must be finite"));
        }
        out.push(q);
    }
    Ok(out)
}

fn q_to<'py>(py: Python<'py>, q: &[JointVector]) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((q.len(), DOF));
    for (i, r) in q.iter().enumerate() {
        for k in 0..DOF {
            a[[i, k]] = r[k];
        }
    }
    PyArray2::from_owned_array(py, a)
}

fn output_dict<'py>(py: Python<'py>, o: &PlanOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", o.status.name())?;
    d.set_item("message", &o.message)?;
    d.set_item("q_path", q_to(py, &o.q_path))?;
    d.set_item(
        "searched_tool_path",
        super::convert::points_to(py, &o.searched_tool_path),
    )?;
    d.set_item("nodes_expanded", o.nodes_expanded)?;
    d.set_item("nodes_generated", o.nodes_generated)?;
    d.set_item("posture_adjustments", o.posture_adjustments)?;
    d.set_item("fallback_stretches", o.fallback_stretches.clone())?;
    let t = PyDict::new(py);
    t.set_item("search", o.times.search)?;
    t.set_item("ik", o.times.ik)?;
    t.set_item("posture", o.times.posture)?;
    t.set_item("fallback", o.times.fallback)?;
    t.set_item("validation", o.times.validation)?;
    d.set_item("times", t)?;
    d.set_item("min_clearance_m", o.min_clearance_m)?;
    Ok(d)
}

fn item<'py, T: for<'a> pyo3::FromPyObject<'a, 'py>>(
    d: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<T> {
    match d.get_item(key)? {
        Some(v) => v.extract::<T>().map_err(|_| {
            PyErr::from(invalid(
                &format!("settings.{key}"),
                v.to_string(),
                "has the wrong type",
            ))
        }),
        None => Err(PyErr::from(invalid("settings", key, "is missing this key"))),
    }
}

/// Plans with the Fig. 8 pipeline. `start`/`goal`: (1, 6) joints or (4, 4) world_from_flange.
/// `settings`: a dict with every field of `PlannerSettings` (`max_delta` as a 3-list).
#[pyfunction]
#[allow(clippy::needless_pass_by_value)]
fn plan_arm<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    scene: PyRef<'py, PyScene>,
    start: PyReadonlyArray2<'py, f64>,
    goal: PyReadonlyArray2<'py, f64>,
    settings: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let start = endpoint("start", &start)?;
    let goal = endpoint("goal", &goal)?;
    let d = &settings;
    let s = PlannerSettings {
        step_m: item(d, "step_m")?,
        goal_tolerance_m: item(d, "goal_tolerance_m")?,
        clearance_m: item(d, "clearance_m")?,
        k_r: item(d, "k_r")?,
        d0_m: item(d, "d0_m")?,
        max_delta: item(d, "max_delta")?,
        validation_joint_step_rad: item(d, "validation_joint_step_rad")?,
        validation_tool_step_m: item(d, "validation_tool_step_m")?,
        max_nodes: item(d, "max_nodes")?,
        time_limit_secs: item(d, "time_limit_secs")?,
        seed: item(d, "seed")?,
        use_fallback: item(d, "use_fallback")?,
        use_posture_adjustment: item(d, "use_posture_adjustment")?,
        ik_step_m: item(d, "ik_step_m")?,
    };
    let (r, sc) = (&robot.inner, &scene.inner);
    // Ctrl-C stops the plan (KeyboardInterrupt) instead of waiting out its time limit.
    let out = run_interruptible(py, |cancel| {
        plan_cancellable(r, sc, &start, &goal, &s, Some(cancel))
    })?
    .map_err(|e| PyErr::from(super::errors::CoreErr(e)))?;
    output_dict(py, &out)
}

/// Clearance finite and ≥ 0; both resolutions finite and > 0.
fn check_validation_settings(
    clearance_m: f64,
    joint_step_rad: f64,
    tool_step_m: f64,
) -> PyCoreResult<()> {
    for (name, x) in [
        ("clearance_m", clearance_m),
        ("joint_step_rad", joint_step_rad),
        ("tool_step_m", tool_step_m),
    ] {
        if !(x.is_finite() && x >= 0.0) || (name != "clearance_m" && x == 0.0) {
            return Err(invalid(name, x, "must be finite and > 0 (clearance >= 0)"));
        }
    }
    Ok(())
}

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
) -> PyCoreResult<(bool, Option<usize>, f64, usize, String)> {
    let path = q_rows("q_path", &q_path)?;
    check_validation_settings(clearance_m, joint_step_rad, tool_step_m)?;
    let (r, sc) = (&robot.inner, &scene.inner);
    let rep = py.detach(|| {
        let mut v = Validator::new(
            ArmWorld::new(r, sc),
            ValidationSettings {
                joint_step_rad,
                tool_step_m,
                clearance_m,
                self_clearance_m: 0.0,
            },
        );
        if exact_clearance {
            v = v.exact();
        }
        v.path(&path)
    });
    Ok((
        rep.valid,
        rep.first_bad_segment,
        rep.min_clearance_m,
        rep.states_checked,
        format!("{:?}", rep.fault),
    ))
}

/// Jia's joint-space A*: (status, q_path, nodes_expanded, nodes_generated, time_secs).
#[pyfunction]
#[allow(
    clippy::needless_pass_by_value,
    clippy::too_many_arguments,
    clippy::type_complexity
)]
fn jia_astar_q<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    scene: PyRef<'py, PyScene>,
    q_start: PyReadonlyArray2<'py, f64>,
    q_goal: PyReadonlyArray2<'py, f64>,
    step_rad: f64,
    clearance_m: f64,
    joint_step_rad: f64,
    tool_step_m: f64,
    max_nodes: usize,
    time_limit_secs: f64,
) -> PyCoreResult<(&'static str, Bound<'py, PyArray2<f64>>, usize, usize, f64)> {
    let qs = q_rows("q_start", &q_start)?;
    let qg = q_rows("q_goal", &q_goal)?;
    let (Some(qs), Some(qg)) = (qs.first().copied(), qg.first().copied()) else {
        return Err(invalid("q_start/q_goal", (), "need one row each"));
    };
    if !(step_rad.is_finite() && step_rad > 0.0) {
        return Err(invalid("step_rad", step_rad, "must be finite and > 0"));
    }
    // The validation settings and limits were passed through unchecked: a zero resolution or
    // a zero / NaN time limit still "succeeded" (tests/test_bad_input.py, "jia-*").
    check_validation_settings(clearance_m, joint_step_rad, tool_step_m)?;
    if max_nodes == 0 {
        return Err(invalid("max_nodes", max_nodes, "must be >= 1"));
    }
    if time_limit_secs.is_nan() || time_limit_secs <= 0.0 {
        return Err(invalid("time_limit_secs", time_limit_secs, "must be > 0"));
    }
    let (r, sc) = (&robot.inner, &scene.inner);
    let res = py.detach(|| {
        let mut v = Validator::new(
            ArmWorld::new(r, sc),
            ValidationSettings {
                joint_step_rad,
                tool_step_m,
                clearance_m,
                self_clearance_m: 0.0,
            },
        );
        jia_astar(&mut v, &qs, &qg, step_rad, max_nodes, time_limit_secs)
    });
    let status = match res.status {
        JiaStatus::Success => "SUCCESS",
        JiaStatus::NoPath => "NO_PATH",
        JiaStatus::NodeLimit => "NODE_LIMIT",
        JiaStatus::TimeLimit => "TIME_LIMIT",
    };
    Ok((
        status,
        q_to(py, &res.q_path),
        res.nodes_expanded,
        res.nodes_generated,
        res.time_secs,
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_arm, m)?)?;
    m.add_function(wrap_pyfunction!(validate_q_path, m)?)?;
    m.add_function(wrap_pyfunction!(jia_astar_q, m)?)?;
    Ok(())
}
