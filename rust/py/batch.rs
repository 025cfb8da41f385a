//! `armplan._core.plan_batch`: whole plans on a rayon pool with the GIL released, for the
//! threads backend of `armplan.plan_many`.
//!
//! Python threads each holding the GIL for a plan's argument checks and result wrapping
//! contend for it; here the plans run on `workers` native threads that never touch the
//! interpreter, and the calling thread only waits: every [`POLL_INTERVAL`] it re-attaches to
//! check for Ctrl-C (which cancels every plan still running) and to report progress.
//! Each plan gets its own budget (its own time limit from the settings) and is the same
//! computation as `plan`, so the reports are identical for any worker count.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rayon::prelude::*;

use super::convert::endpoint_from;
use super::errors::{invalid, CoreErr};
use super::geometry::PyScene;
use super::interrupt::POLL_INTERVAL;
use super::kinematics::PyRobot;
use super::plan::PyPlanReport;
use super::settings::PyPlannerSettings;
use crate::cancel::CancelFlag;
use crate::error::CoreError;
use crate::geometry::Scene;
use crate::kinematics::RobotModel;
use crate::plan::{plan as plan_core, Endpoint, PlanReport, PlannerKind, PlannerSettings, Problem};

/// One query's start and goal, or why they were refused.
type Ends = Result<(Endpoint, Endpoint), CoreError>;

/// How one query ended, before it is handed to Python.
enum Outcome {
    /// The report and the plan's wall time (s).
    Planned(Box<PlanReport>, f64),
    /// An endpoint or the core refused the query.
    Refused(CoreError),
    /// The core panicked (a bug): the message.
    Panicked(String),
}

/// Plans one query with its own budget, stopped by `cancel`; a panic becomes that query's
/// outcome, never the batch's.
fn plan_one(
    ends: &Ends,
    robot: &RobotModel,
    scene: &Scene,
    settings: &PlannerSettings,
    kind: PlannerKind,
    cancel: &CancelFlag,
) -> Outcome {
    let (start, goal) = match ends {
        Ok(e) => *e,
        Err(e) => return Outcome::Refused(e.clone()),
    };
    let problem = Problem {
        robot,
        scene,
        start,
        goal,
    };
    let t = Instant::now();
    let run = || -> Result<PlanReport, CoreError> {
        let budget = settings.budget()?.with_cancel(cancel.clone());
        plan_core(&problem, settings, kind, &budget)
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(Ok(report)) => Outcome::Planned(Box::new(report), t.elapsed().as_secs_f64()),
        Ok(Err(e)) => Outcome::Refused(e),
        Err(panic) => Outcome::Panicked(panic_message(&panic)),
    }
}

fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic in the core".into())
}

/// Plans every `(starts[i], goals[i])` ((1, 6) joints or (4, 4) `world_from_flange`) with
/// `planner` on `workers` threads; returns, in input order, a `PlanReport` or the exception
/// that query raised (an instance, not raised: one query never stops the batch). `progress`,
/// if given, is called on the calling thread with the number of plans finished so far.
/// Ctrl-C cancels the plans still running and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (robot, scene, starts, goals, settings, planner = "apf", workers = 1, progress = None))]
#[allow(clippy::needless_pass_by_value, clippy::too_many_arguments)]
fn plan_batch<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    scene: PyRef<'py, PyScene>,
    starts: Vec<PyReadonlyArray2<'py, f64>>,
    goals: Vec<PyReadonlyArray2<'py, f64>>,
    settings: PyRef<'py, PyPlannerSettings>,
    planner: &str,
    workers: usize,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Vec<Py<PyAny>>> {
    let kind = PlannerKind::from_name(planner).map_err(CoreErr)?;
    if starts.len() != goals.len() {
        return Err(invalid("goals", goals.len(), "must have as many entries as starts").into());
    }
    if workers == 0 {
        return Err(invalid("workers", workers, "must be >= 1").into());
    }
    let s = settings.0;
    s.budget().map_err(CoreErr)?; // a bad time limit is the caller's, not every query's
    let ends: Vec<Ends> = starts
        .iter()
        .zip(&goals)
        .map(|(a, b)| Ok((endpoint_from("start", a)?, endpoint_from("goal", b)?)))
        .map(|e: Result<_, CoreErr>| e.map_err(|CoreErr(e)| e))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("armplan-{i}"))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("plan_batch: no thread pool: {e}")))?;
    let progress: Option<Py<PyAny>> = progress.map(Bound::unbind);
    let (robot, scene) = (&robot.inner, &scene.inner);
    let cancel = CancelFlag::new();
    let finished = AtomicUsize::new(0);
    let mut raised: Option<PyErr> = None;
    let outcomes: Vec<Outcome> = py.detach(|| {
        std::thread::scope(|scope| {
            let (done_tx, done_rx) = mpsc::channel();
            let (ends, cancel, finished) = (&ends, &cancel, &finished);
            scope.spawn(move || {
                let out: Vec<_> = pool.install(|| {
                    ends.par_iter()
                        .map(|e| {
                            let r = plan_one(e, robot, scene, &s, kind, cancel);
                            finished.fetch_add(1, Ordering::Relaxed);
                            r
                        })
                        .collect()
                });
                // The receiver lives until this is sent: it waits for it.
                let _ = done_tx.send(out);
            });
            loop {
                match done_rx.recv_timeout(POLL_INTERVAL) {
                    Ok(out) => return out,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        Python::attach(|py| {
                            if raised.is_none() {
                                if let Err(e) = py.check_signals() {
                                    cancel.cancel();
                                    raised = Some(e);
                                }
                            }
                            if let (Some(cb), None) = (&progress, &raised) {
                                let n = finished.load(Ordering::Relaxed);
                                if let Err(e) = cb.call1(py, (n,)) {
                                    cancel.cancel();
                                    raised = Some(e);
                                }
                            }
                        });
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => return Vec::new(),
                }
            }
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    if outcomes.len() != ends.len() {
        return Err(PyRuntimeError::new_err(
            "plan_batch: the worker pool stopped early",
        ));
    }
    outcomes
        .into_iter()
        .map(|outcome| {
            Ok(match outcome {
                Outcome::Planned(report, secs) => {
                    Py::new(py, PyPlanReport::new(*report, kind, secs))?.into_any()
                }
                Outcome::Refused(e) => PyErr::from(CoreErr(e)).into_value(py).into_any(),
                Outcome::Panicked(m) => PyRuntimeError::new_err(format!(
                    "internal error (a bug in armplan's core, please report it): {m}"
                ))
                .into_value(py)
                .into_any(),
            })
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_batch, m)?)?;
    Ok(())
}
