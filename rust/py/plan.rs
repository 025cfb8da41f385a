//! `armplan._core.plan` and what it returns: the report, its status and fault as pyclasses
//! defined here once (the Python layer re-exports them).

use numpy::{PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{endpoint_from, joints_to, points_to};
use super::errors::CoreErr;
use super::geometry::PyScene;
use super::interrupt::detach_interruptible;
use super::kinematics::{poses_to, PyRobot};
use super::settings::PyPlannerSettings;
use crate::arm::StateFault;
use crate::math::Point3;
use crate::plan::{plan as plan_core, FaultKind, PlanReport, PlanStatus, PlannerKind, Problem};

/// How a plan ended (OMPL style: outcomes, not exceptions). Members are only ever added.
#[pyclass(
    frozen,
    eq,
    eq_int,
    hash,
    module = "armplan._core",
    name = "PlanStatus"
)]
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub(crate) enum PyPlanStatus {
    SUCCESS,
    START_IN_COLLISION,
    GOAL_IN_COLLISION,
    START_OUT_OF_LIMITS,
    GOAL_OUT_OF_LIMITS,
    IK_NO_SOLUTION,
    GOAL_UNREACHABLE,
    NO_PATH,
    NODE_LIMIT,
    TIME_LIMIT,
    VALIDATION_FAILED,
}

impl From<PlanStatus> for PyPlanStatus {
    fn from(s: PlanStatus) -> Self {
        match s {
            PlanStatus::Success => Self::SUCCESS,
            PlanStatus::StartInCollision => Self::START_IN_COLLISION,
            PlanStatus::GoalInCollision => Self::GOAL_IN_COLLISION,
            PlanStatus::StartOutOfLimits => Self::START_OUT_OF_LIMITS,
            PlanStatus::GoalOutOfLimits => Self::GOAL_OUT_OF_LIMITS,
            PlanStatus::IkNoSolution => Self::IK_NO_SOLUTION,
            PlanStatus::GoalUnreachable => Self::GOAL_UNREACHABLE,
            PlanStatus::NoPath => Self::NO_PATH,
            PlanStatus::NodeLimit => Self::NODE_LIMIT,
            PlanStatus::TimeLimit => Self::TIME_LIMIT,
            PlanStatus::ValidationFailed => Self::VALIDATION_FAILED,
        }
    }
}

/// Every member, in declaration order (the core's names are the members' names).
const ALL_STATUSES: [PlanStatus; 11] = [
    PlanStatus::Success,
    PlanStatus::StartInCollision,
    PlanStatus::GoalInCollision,
    PlanStatus::StartOutOfLimits,
    PlanStatus::GoalOutOfLimits,
    PlanStatus::IkNoSolution,
    PlanStatus::GoalUnreachable,
    PlanStatus::NoPath,
    PlanStatus::NodeLimit,
    PlanStatus::TimeLimit,
    PlanStatus::ValidationFailed,
];

/// The class attribute for `status`, so `report.status is PlanStatus.SUCCESS` holds.
fn status_member(py: Python<'_>, status: PlanStatus) -> PyResult<Bound<'_, PyAny>> {
    py.get_type::<PyPlanStatus>().getattr(status.name())
}

#[pymethods]
impl PyPlanStatus {
    /// The member's name (as `enum.Enum.name`).
    #[getter]
    fn name(&self) -> &'static str {
        ALL_STATUSES
            .iter()
            .find(|s| PyPlanStatus::from(**s) == *self)
            .map_or("NO_PATH", |s| s.name())
    }

    /// The same as `name` (as a str-valued `enum.Enum` has it).
    #[getter]
    fn value(&self) -> &'static str {
        self.name()
    }

    /// The member called `name`; `KeyError` otherwise (as `Enum[name]`).
    #[classmethod]
    fn from_name<'py>(
        cls: &Bound<'py, pyo3::types::PyType>,
        name: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        if ALL_STATUSES.iter().any(|s| s.name() == name) {
            cls.getattr(name)
        } else {
            Err(pyo3::exceptions::PyKeyError::new_err(name.to_string()))
        }
    }

    /// Every member, in order (as `list(Enum)`).
    #[classmethod]
    fn members<'py>(cls: &Bound<'py, pyo3::types::PyType>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        ALL_STATUSES.iter().map(|s| cls.getattr(s.name())).collect()
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let getattr = py.import("builtins")?.getattr("getattr")?;
        let args = PyTuple::new(
            py,
            [
                slf.as_any().get_type().into_any(),
                slf.get().name().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((getattr, args))
    }
}

/// Which kind of fault refused a state.
#[pyclass(frozen, eq, eq_int, hash, module = "armplan._core", name = "FaultKind")]
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub(crate) enum PyFaultKind {
    OUT_OF_LIMITS,
    OBSTACLE,
    SELF_COLLISION,
}

#[pymethods]
impl PyFaultKind {
    /// The member's name.
    #[getter]
    fn name(&self) -> &'static str {
        match self {
            Self::OUT_OF_LIMITS => "OUT_OF_LIMITS",
            Self::OBSTACLE => "OBSTACLE",
            Self::SELF_COLLISION => "SELF_COLLISION",
        }
    }
}

/// What was wrong with a refused state; the fields that do not apply to its kind are None.
#[pyclass(frozen, eq, module = "armplan._core", name = "Fault")]
#[derive(Clone, PartialEq)]
pub(crate) struct PyFault(pub(crate) StateFault);

#[pymethods]
impl PyFault {
    #[getter]
    fn kind(&self) -> PyFaultKind {
        match self.0.kind() {
            FaultKind::OutOfLimits => PyFaultKind::OUT_OF_LIMITS,
            FaultKind::Obstacle => PyFaultKind::OBSTACLE,
            FaultKind::SelfCollision => PyFaultKind::SELF_COLLISION,
        }
    }
    /// The joint outside its limits, and its position and limits (rad).
    #[getter]
    fn joint(&self) -> Option<usize> {
        match self.0 {
            StateFault::OutOfLimits { joint, .. } => Some(joint),
            _ => None,
        }
    }
    #[getter]
    fn position_rad(&self) -> Option<f64> {
        match self.0 {
            StateFault::OutOfLimits { position_rad, .. } => Some(position_rad),
            _ => None,
        }
    }
    #[getter]
    fn limits_rad(&self) -> Option<(f64, f64)> {
        match self.0 {
            StateFault::OutOfLimits {
                lower_rad,
                upper_rad,
                ..
            } => Some((lower_rad, upper_rad)),
            _ => None,
        }
    }
    /// The link too close to an obstacle, or the two links that collide (chain link indices).
    #[getter]
    fn links(&self) -> Vec<usize> {
        match self.0 {
            StateFault::OutOfLimits { .. } => Vec::new(),
            StateFault::Obstacle { link, .. } => vec![link],
            StateFault::SelfCollision { link_a, link_b, .. } => vec![link_a, link_b],
        }
    }
    /// The obstacle's index in the scene.
    #[getter]
    fn obstacle(&self) -> Option<usize> {
        match self.0 {
            StateFault::Obstacle { obstacle, .. } => Some(obstacle),
            _ => None,
        }
    }
    /// The offending distance (m).
    #[getter]
    fn distance_m(&self) -> Option<f64> {
        match self.0 {
            StateFault::Obstacle { distance_m, .. }
            | StateFault::SelfCollision { distance_m, .. } => Some(distance_m),
            StateFault::OutOfLimits { .. } => None,
        }
    }
    fn __repr__(&self) -> String {
        match self.0 {
            StateFault::OutOfLimits {
                joint,
                position_rad,
                lower_rad,
                upper_rad,
            } => format!(
                "Fault(OUT_OF_LIMITS, joint={joint}, position_rad={position_rad}, limits_rad=({lower_rad}, {upper_rad}))"
            ),
            StateFault::Obstacle {
                link,
                obstacle,
                distance_m,
                ..
            } => format!("Fault(OBSTACLE, link={link}, obstacle={obstacle}, distance_m={distance_m})"),
            StateFault::SelfCollision {
                link_a,
                link_b,
                distance_m,
                ..
            } => format!("Fault(SELF_COLLISION, links=({link_a}, {link_b}), distance_m={distance_m})"),
        }
    }
}

/// The core's outcome of one plan (wrapped by `armplan.PlanResult`).
#[pyclass(frozen, module = "armplan._core", name = "PlanReport")]
pub(crate) struct PyPlanReport {
    report: PlanReport,
    planner: &'static str,
    wall_secs: f64,
}

impl PyPlanReport {
    pub(crate) fn new(report: PlanReport, planner: PlannerKind, wall_secs: f64) -> Self {
        Self {
            report,
            planner: planner.name(),
            wall_secs,
        }
    }
}

#[pymethods]
impl PyPlanReport {
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        status_member(py, self.report.status)
    }
    #[getter]
    fn message(&self) -> &str {
        &self.report.message
    }
    #[getter]
    fn fault(&self) -> Option<PyFault> {
        self.report.fault.map(PyFault)
    }
    #[getter]
    fn planner(&self) -> &'static str {
        self.planner
    }
    /// `(N, 6)` joint waypoints (rad); empty unless SUCCESS.
    #[getter]
    fn q_path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.report.q_path)
    }
    /// `(M, 6)` samples of the final trajectory (rad), validated as a curve; empty unless
    /// SUCCESS.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        joints_to(py, &self.report.trajectory)
    }
    /// `(M,)` path parameter of the trajectory samples in `[0, 1]`.
    #[getter]
    fn trajectory_s<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.report.trajectory_s)
    }
    /// Velocity corners the smoothing left: straight spans meeting at an angle where no blend
    /// validated (0: C¹ throughout).
    #[getter]
    fn smoothing_velocity_corners(&self) -> usize {
        self.report.smoothing_velocity_corners
    }
    /// `(N, 4, 4)` world_from_flange at the waypoints; empty unless SUCCESS.
    #[getter]
    fn waypoint_poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        poses_to(py, &self.report.waypoint_poses)
    }
    /// `(N, 3)` flange positions at the waypoints, world frame (m).
    #[getter]
    fn tool_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let points: Vec<Point3> = self
            .report
            .waypoint_poses
            .iter()
            .map(|t| t.translation.vector.into())
            .collect();
        points_to(py, &points)
    }
    /// `(M, 3)` flange positions along the trajectory, world frame (m).
    #[getter]
    fn tool_trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to(py, &self.report.tool_trajectory)
    }
    /// Length of the trajectory's flange path (m).
    #[getter]
    fn tool_path_length_m(&self) -> f64 {
        self.report.tool_path_length_m
    }
    /// Sum of the Euclidean joint steps of the trajectory (rad).
    #[getter]
    fn joint_path_length_rad(&self) -> f64 {
        self.report.joint_path_length_rad
    }
    /// `(M, 3)` flange path of the search, world frame (m); empty for joint-space planners.
    #[getter]
    fn searched_tool_path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to(py, &self.report.searched_tool_path)
    }
    #[getter]
    fn nodes_expanded(&self) -> usize {
        self.report.nodes_expanded
    }
    #[getter]
    fn nodes_generated(&self) -> usize {
        self.report.nodes_generated
    }
    #[getter]
    fn posture_adjustments(&self) -> usize {
        self.report.posture_adjustments
    }
    #[getter]
    fn fallback_stretches(&self) -> Vec<(usize, usize)> {
        self.report.fallback_stretches.clone()
    }
    /// Samples the joint-space RRT-Connect drew (its iterations), over every call.
    #[getter]
    fn fallback_samples(&self) -> usize {
        self.report.fallback_samples
    }
    /// Configurations the validator evaluated over the whole call.
    #[getter]
    fn states_checked(&self) -> usize {
        self.report.states_checked
    }
    /// Of those, the ones the joint-space fallback evaluated.
    #[getter]
    fn fallback_states_checked(&self) -> usize {
        self.report.fallback_states_checked
    }
    #[getter]
    fn min_clearance_m(&self) -> f64 {
        self.report.min_clearance_m
    }
    /// The working clearance (m) the stages kept and validation judged.
    #[getter]
    fn clearance_m(&self) -> f64 {
        self.report.clearance_m
    }
    /// `(link, object)` and `(link, link)` pairs the scene's allowed-collision matrix
    /// allowed: contacts no stage measured.
    #[getter]
    fn allowed_contacts(&self) -> Vec<(String, String)> {
        self.report.allowed_contacts.clone()
    }
    /// Wall time of the whole core call (s), the stages and what lies between them.
    #[getter]
    fn wall_secs(&self) -> f64 {
        self.wall_secs
    }
    /// Wall time per stage (s): search, ik, posture, fallback, smoothing, validation.
    #[getter]
    fn time_per_stage_secs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.report.times;
        let d = PyDict::new(py);
        for (k, v) in [
            ("search", t.search),
            ("ik", t.ik),
            ("posture", t.posture),
            ("fallback", t.fallback),
            ("smoothing", t.smoothing),
            ("validation", t.validation),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "PlanReport(planner={:?}, status={}, waypoints={}, message={:?})",
            self.planner,
            self.report.status.name(),
            self.report.q_path.len(),
            self.report.message
        )
    }
}

/// Plans from `start` to `goal` ((1, 6) joints or (4, 4) world_from_flange) with `planner`
/// ("apf", "rrt_connect", "jia_astar"). Ctrl-C stops it (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (robot, scene, start, goal, settings, planner = "apf"))]
#[allow(clippy::needless_pass_by_value)]
fn plan<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    scene: PyRef<'py, PyScene>,
    start: PyReadonlyArray2<'py, f64>,
    goal: PyReadonlyArray2<'py, f64>,
    settings: PyRef<'py, PyPlannerSettings>,
    planner: &str,
) -> PyResult<PyPlanReport> {
    let kind = PlannerKind::from_name(planner).map_err(CoreErr)?;
    let problem = Problem {
        robot: &robot.inner,
        scene: &scene.inner,
        start: endpoint_from("start", &start)?,
        goal: endpoint_from("goal", &goal)?,
    };
    let s = settings.0;
    let budget = s.budget().map_err(CoreErr)?;
    // On the calling thread with the GIL released; Ctrl-C is checked every 50 ms by the
    // budget's poll hook (no thread per call).
    let t = std::time::Instant::now();
    let report = detach_interruptible(py, budget, |budget| plan_core(&problem, &s, kind, budget))?
        .map_err(CoreErr)?;
    Ok(PyPlanReport::new(report, kind, t.elapsed().as_secs_f64()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlanStatus>()?;
    m.add_class::<PyFaultKind>()?;
    m.add_class::<PyFault>()?;
    m.add_class::<PyPlanReport>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    Ok(())
}
