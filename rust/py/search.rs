//! Bindings for the end-effector searches. Convert, release the GIL, call the core.

use numpy::{PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::convert::{point_from, points_to};
use super::errors::CoreErr;
use super::geometry::PyScene;
use super::interrupt::run_interruptible;
use crate::cancel::CancelFlag;
use crate::math::Point3;
use crate::search::{self, SearchResult, SearchSettings};

/// The outcome of a search (see `armplan.search.SearchResult`, which wraps it).
#[pyclass(frozen, module = "armplan._core", name = "SearchResult")]
pub struct PySearchResult {
    inner: SearchResult,
}

#[pymethods]
impl PySearchResult {
    /// Status name: SUCCESS, START_IN_COLLISION, GOAL_IN_COLLISION, NO_PATH, NODE_LIMIT,
    /// TIME_LIMIT.
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.name()
    }
    /// `(N, 3)` path points, start to goal; `(0, 3)` unless SUCCESS.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to(py, &self.inner.points)
    }
    #[getter]
    fn nodes_expanded(&self) -> usize {
        self.inner.nodes_expanded
    }
    #[getter]
    fn nodes_generated(&self) -> usize {
        self.inner.nodes_generated
    }
    #[getter]
    fn collision_checks(&self) -> usize {
        self.inner.collision_checks
    }
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }
    #[getter]
    fn turns(&self) -> usize {
        self.inner.turns
    }
    #[getter]
    fn time_secs(&self) -> f64 {
        self.inner.time_secs
    }
}

type CoreSearch = fn(
    &crate::geometry::Scene,
    &Point3,
    &Point3,
    &SearchSettings,
    Option<&CancelFlag>,
) -> crate::CoreResult<SearchResult>;

#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    f: CoreSearch,
    scene: &Bound<'_, PyScene>,
    start: PyReadonlyArray1<'_, f64>,
    goal: PyReadonlyArray1<'_, f64>,
    settings: SearchSettings,
    shortcut: bool,
) -> PyResult<PySearchResult> {
    let (start, goal) = (point_from("start", &start)?, point_from("goal", &goal)?);
    let scene = &scene.get().inner;
    // Ctrl-C stops the search (KeyboardInterrupt) instead of waiting out its time limit.
    let inner = run_interruptible(py, |cancel| -> crate::CoreResult<SearchResult> {
        let mut r = f(scene, &start, &goal, &settings, Some(cancel))?;
        if shortcut && r.is_success() {
            r.points = search::shortcut_path(scene, &r.points);
            r.length = search::path_length(&r.points);
            r.turns = search::count_turns(&r.points);
        }
        Ok(r)
    })?
    .map_err(CoreErr)?;
    Ok(PySearchResult { inner })
}

/// The improved A* (key nodes on front-face edges, Eq. 4-5, plus path optimisation).
#[pyfunction]
#[pyo3(signature = (scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs))]
#[allow(clippy::too_many_arguments)]
fn improved_astar(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    start: PyReadonlyArray1<'_, f64>,
    goal: PyReadonlyArray1<'_, f64>,
    step: f64,
    goal_tolerance: f64,
    max_nodes: usize,
    time_limit_secs: f64,
) -> PyResult<PySearchResult> {
    let settings = SearchSettings {
        step,
        goal_tolerance,
        max_nodes,
        time_limit_secs,
    };
    run(
        py,
        search::improved_astar_cancellable,
        scene,
        start,
        goal,
        settings,
        false,
    )
}

/// The traditional 26-connected grid A*; `shortcut` applies the line-of-sight shortcut.
#[pyfunction]
#[pyo3(signature = (scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs, shortcut))]
#[allow(clippy::too_many_arguments)]
fn grid_astar(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    start: PyReadonlyArray1<'_, f64>,
    goal: PyReadonlyArray1<'_, f64>,
    step: f64,
    goal_tolerance: f64,
    max_nodes: usize,
    time_limit_secs: f64,
    shortcut: bool,
) -> PyResult<PySearchResult> {
    let settings = SearchSettings {
        step,
        goal_tolerance,
        max_nodes,
        time_limit_secs,
    };
    run(
        py,
        search::grid_astar_cancellable,
        scene,
        start,
        goal,
        settings,
        shortcut,
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySearchResult>()?;
    m.add_function(wrap_pyfunction!(improved_astar, m)?)?;
    m.add_function(wrap_pyfunction!(grid_astar, m)?)?;
    Ok(())
}
