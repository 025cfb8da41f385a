//! Bindings for the end-effector searches: typed extraction of the arguments (the checks of
//! `armplan._validate`, whose messages are reused for anything the fast path refuses), one
//! call on the calling thread with the GIL released, and a frozen result built here.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyInt};

use super::convert::points_to;
use super::errors::{armplan_error, CoreErr};
use super::geometry::PyScene;
use super::interrupt::detach_interruptible;
use crate::budget::Budget;
use crate::math::Point3;
use crate::search::{self, SearchResult, SearchSettings, SearchStatus};

/// How a search ended (`armplan.search.SearchStatus`); defined once, here.
#[pyclass(eq, eq_int, frozen, module = "armplan._core", name = "SearchStatus")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub enum PySearchStatus {
    SUCCESS,
    START_IN_COLLISION,
    GOAL_IN_COLLISION,
    NO_PATH,
    NODE_LIMIT,
    TIME_LIMIT,
    /// Stopped by Ctrl-C (the call then raises KeyboardInterrupt, so callers rarely see it).
    CANCELLED,
}

#[pymethods]
impl PySearchStatus {
    /// The member's name (`"SUCCESS"`, ...), as `enum.Enum` has it.
    #[getter]
    fn name(&self) -> &'static str {
        SearchStatus::from(*self).name()
    }
}

impl From<PySearchStatus> for SearchStatus {
    fn from(s: PySearchStatus) -> Self {
        match s {
            PySearchStatus::SUCCESS => SearchStatus::Success,
            PySearchStatus::START_IN_COLLISION => SearchStatus::StartInCollision,
            PySearchStatus::GOAL_IN_COLLISION => SearchStatus::GoalInCollision,
            PySearchStatus::NO_PATH => SearchStatus::NoPath,
            PySearchStatus::NODE_LIMIT => SearchStatus::NodeLimit,
            PySearchStatus::TIME_LIMIT => SearchStatus::TimeLimit,
            PySearchStatus::CANCELLED => SearchStatus::Cancelled,
        }
    }
}

/// The outcome of an end-effector search (`armplan.search.SearchResult`).
///
/// `points` is an `(N, 3)` float64 read-only array, start to goal, in the scene's frame and
/// unit; `(0, 3)` unless SUCCESS. `bool(result)` is true only for SUCCESS.
#[pyclass(frozen, module = "armplan._core", name = "SearchResult")]
pub struct PySearchResult {
    /// How the search ended (the enum's own member, so `is` comparisons hold).
    #[pyo3(get)]
    status: Py<PyAny>,
    /// The path as the core returned it; the array is made on the first read of `points`
    /// (a caller that only looks at the status or length pays nothing for it).
    path: Vec<Point3>,
    points: PyOnceLock<Py<PyArray2<f64>>>,
    /// Nodes taken off the open list and expanded (the paper's "nodes searched").
    #[pyo3(get)]
    nodes_expanded: usize,
    /// Nodes pushed onto the open list.
    #[pyo3(get)]
    nodes_generated: usize,
    /// Point and segment queries made on the scene.
    #[pyo3(get)]
    collision_checks: usize,
    /// Euclidean length of `points` (0 without a path).
    #[pyo3(get)]
    length: f64,
    /// Interior points where the path changes direction.
    #[pyo3(get)]
    turns: usize,
    /// Wall-clock time of the search in the core, seconds.
    #[pyo3(get)]
    time_secs: f64,
    success: bool,
}

#[pymethods]
impl PySearchResult {
    fn __bool__(&self) -> bool {
        self.success
    }

    /// `(N, 3)` float64, read-only (the same array on every read).
    #[getter]
    fn points(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        self.points
            .get_or_try_init(py, || {
                let points = points_to(py, &self.path);
                points
                    .getattr(intern!(py, "flags"))?
                    .setattr(intern!(py, "writeable"), false)?;
                Ok::<_, PyErr>(points.unbind())
            })
            .map(|p| p.clone_ref(py))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let status = self.status.bind(py).getattr("name")?;
        Ok(format!(
            "SearchResult(status={status}, points=<{} x 3>, nodes_expanded={}, length={})",
            self.path.len(),
            self.nodes_expanded,
            self.length
        ))
    }
}

impl PySearchResult {
    fn build(py: Python<'_>, r: SearchResult) -> PyResult<Self> {
        let status = status_member(py, r.status)?;
        let success = r.is_success();
        Ok(Self {
            status,
            path: r.points,
            points: PyOnceLock::new(),
            nodes_expanded: r.nodes_expanded,
            nodes_generated: r.nodes_generated,
            collision_checks: r.collision_checks,
            length: r.length,
            turns: r.turns,
            time_secs: r.time_secs,
            success,
        })
    }
}

/// Every status, in [`SearchStatus`] order.
const STATUSES: [SearchStatus; 7] = [
    SearchStatus::Success,
    SearchStatus::StartInCollision,
    SearchStatus::GoalInCollision,
    SearchStatus::NoPath,
    SearchStatus::NodeLimit,
    SearchStatus::TimeLimit,
    SearchStatus::Cancelled,
];

/// The `SearchStatus` member for `status`, looked up on the class once per interpreter.
fn status_member(py: Python<'_>, status: SearchStatus) -> PyResult<Py<PyAny>> {
    static MEMBERS: PyOnceLock<Vec<Py<PyAny>>> = PyOnceLock::new();
    let members = MEMBERS.get_or_try_init(py, || {
        let class = py.get_type::<PySearchStatus>();
        STATUSES
            .iter()
            .map(|s| class.getattr(s.name()).map(Bound::unbind))
            .collect::<PyResult<Vec<_>>>()
    })?;
    // Exhaustive: a status added to the core fails to compile here until it is listed.
    let k = match status {
        SearchStatus::Success => 0,
        SearchStatus::StartInCollision => 1,
        SearchStatus::GoalInCollision => 2,
        SearchStatus::NoPath => 3,
        SearchStatus::NodeLimit => 4,
        SearchStatus::TimeLimit => 5,
        SearchStatus::Cancelled => 6,
    };
    debug_assert!(STATUSES[k] == status);
    Ok(members[k].clone_ref(py))
}

/// Calls `armplan.<module>.<function>(*args)`: the Python checks, for whatever the fast
/// paths below refuse, so the messages are theirs.
fn python_check<'py>(
    py: Python<'py>,
    module: &str,
    function: &str,
    args: impl pyo3::call::PyCallArgs<'py>,
) -> PyResult<Bound<'py, PyAny>> {
    py.import(module)?.getattr(function)?.call1(args)
}

/// A finite point from a float64 `(3,)` array or a 3-sequence of numbers; anything else goes
/// through `armplan._validate.as_point` (which raises the documented error, or converts).
fn point_arg(py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<Point3> {
    let fast = if let Ok(a) = value.cast::<PyArray1<f64>>() {
        // A copy of three floats: no borrow bookkeeping needed (and none paid for).
        a.to_vec()
            .ok()
            .and_then(|v| <[f64; 3]>::try_from(v.as_slice()).ok())
    } else if value.is_instance_of::<pyo3::types::PyList>()
        || value.is_instance_of::<pyo3::types::PyTuple>()
    {
        value.extract::<[f64; 3]>().ok()
    } else {
        None
    };
    if let Some(p) = fast.filter(|p| p.iter().all(|v| v.is_finite())) {
        return Ok(Point3::from(p));
    }
    let checked = python_check(py, "armplan._validate", "as_point", (name, value))?;
    Ok(Point3::from(checked.extract::<[f64; 3]>()?))
}

/// A real number, range-checked by the core (which names the field); what does not convert
/// goes through `armplan._validate.as_positive` (its error, or its conversion, e.g. of "1.5").
fn number_arg(
    py: Python<'_>,
    name: &str,
    value: &Bound<'_, PyAny>,
    allow_inf: bool,
) -> PyResult<f64> {
    if let Ok(x) = value.extract::<f64>() {
        return Ok(x);
    }
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("allow_inf", allow_inf)?;
    py.import("armplan._validate")?
        .getattr("as_positive")?
        .call((name, value), Some(&kwargs))?
        .extract()
}

/// The core counts in usize; a larger budget is "no limit" in practice.
const MAX_NODES_CAP: u64 = 1 << 62;

/// An integer ≥ 1 (not a bool), capped at 2**62.
fn max_nodes_arg(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    if !value.is_instance_of::<PyBool>() && value.is_instance_of::<PyInt>() {
        if let Ok(n) = value.extract::<u64>() {
            if n >= 1 {
                return Ok(n.min(MAX_NODES_CAP) as usize);
            }
        }
    }
    python_check(py, "armplan.planning.search", "_max_nodes", (value,))?.extract()
}

/// The core scene of an `armplan.Scene` (or the core scene itself).
fn scene_arg<'py>(value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyScene>> {
    if let Ok(core) = value.cast::<PyScene>() {
        return Ok(core.clone());
    }
    value
        .getattr("_core")
        .ok()
        .and_then(|c| c.cast_into::<PyScene>().ok())
        .ok_or_else(|| {
            let type_name = value
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            armplan_error(
                "InvalidInputError",
                format!("scene must be an armplan.Scene, got {type_name}"),
            )
        })
}

type CoreSearch = fn(
    &crate::geometry::Scene,
    &Point3,
    &Point3,
    &SearchSettings,
    &Budget,
) -> crate::CoreResult<SearchResult>;

/// The arguments shared by both searches, checked in signature order.
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    f: CoreSearch,
    scene: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    step: &Bound<'_, PyAny>,
    goal_tolerance: &Bound<'_, PyAny>,
    max_nodes: &Bound<'_, PyAny>,
    time_limit_secs: &Bound<'_, PyAny>,
    shortcut: bool,
) -> PyResult<PySearchResult> {
    let scene = scene_arg(scene)?;
    let start = point_arg(py, "start", start)?;
    let goal = point_arg(py, "goal", goal)?;
    let settings = SearchSettings {
        step: number_arg(py, "step", step, false)?,
        goal_tolerance: number_arg(py, "goal_tolerance", goal_tolerance, false)?,
    };
    let max_nodes = max_nodes_arg(py, max_nodes)?;
    let time_limit_secs = number_arg(py, "time_limit_secs", time_limit_secs, true)?;
    let budget = Budget::new(time_limit_secs, max_nodes).map_err(CoreErr)?;
    let core_scene = &scene.get().inner;
    // Ctrl-C stops the search (KeyboardInterrupt) instead of waiting out its time limit.
    let result = detach_interruptible(py, budget, |budget| -> crate::CoreResult<SearchResult> {
        let mut r = f(core_scene, &start, &goal, &settings, budget)?;
        if shortcut && r.is_success() {
            r.points = search::shortcut_path(core_scene, &r.points);
            r.length = search::path_length(&r.points);
            r.turns = search::count_turns(&r.points);
        }
        Ok(r)
    })?
    .map_err(CoreErr)?;
    PySearchResult::build(py, result)
}

/// The improved A* (key nodes on front-face edges, Eq. 4-5, plus path optimisation).
#[pyfunction]
#[pyo3(signature = (scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs))]
#[allow(clippy::too_many_arguments)]
fn improved_astar(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    step: &Bound<'_, PyAny>,
    goal_tolerance: &Bound<'_, PyAny>,
    max_nodes: &Bound<'_, PyAny>,
    time_limit_secs: &Bound<'_, PyAny>,
) -> PyResult<PySearchResult> {
    run(
        py,
        search::improved_astar,
        scene,
        start,
        goal,
        step,
        goal_tolerance,
        max_nodes,
        time_limit_secs,
        false,
    )
}

/// The traditional 26-connected grid A*; `shortcut` applies the line-of-sight shortcut.
#[pyfunction]
#[pyo3(signature = (scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs, shortcut))]
#[allow(clippy::too_many_arguments)]
fn grid_astar(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    step: &Bound<'_, PyAny>,
    goal_tolerance: &Bound<'_, PyAny>,
    max_nodes: &Bound<'_, PyAny>,
    time_limit_secs: &Bound<'_, PyAny>,
    shortcut: bool,
) -> PyResult<PySearchResult> {
    run(
        py,
        search::grid_astar,
        scene,
        start,
        goal,
        step,
        goal_tolerance,
        max_nodes,
        time_limit_secs,
        shortcut,
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySearchStatus>()?;
    m.add_class::<PySearchResult>()?;
    m.add_function(wrap_pyfunction!(improved_astar, m)?)?;
    m.add_function(wrap_pyfunction!(grid_astar, m)?)?;
    Ok(())
}
