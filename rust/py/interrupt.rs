//! Ctrl-C during a long core call.
//!
//! A core call that releases the GIL cannot see Python signals: the interpreter only runs its
//! SIGINT handler when some thread calls `PyErr_CheckSignals`. [`detach_interruptible`] runs
//! the call on the calling thread with the GIL released and gives it a budget whose poll hook
//! re-attaches every [`POLL_INTERVAL`] to call `py.check_signals()`; when that raises
//! (`KeyboardInterrupt`, or whatever a user's handler raised) the budget is cancelled, the work
//! stops at its next budget check and the exception propagates. No thread per call.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use pyo3::prelude::*;

use crate::budget::Budget;

/// How often the waiting thread checks for signals.
pub(crate) const POLL_INTERVAL: Duration = Duration::from_millis(50);

/// Runs `work` on the calling thread with the GIL released, within `budget`, honouring
/// Ctrl-C without a watcher thread: the budget's poll hook re-attaches the interpreter every
/// [`POLL_INTERVAL`] (from the work's own budget checks) and calls `check_signals()`; when that
/// raises, the budget is cancelled, the work stops at its next check and the exception is
/// returned in place of the result.
pub(crate) fn detach_interruptible<T, F>(py: Python<'_>, budget: Budget, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Budget) -> T + Send,
{
    let raised: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let slot = Arc::clone(&raised);
    let budget = budget.with_poll(POLL_INTERVAL, move || {
        Python::attach(|py| match py.check_signals() {
            Ok(()) => false,
            Err(e) => {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(e);
                }
                true
            }
        })
    });
    let out = py.detach(|| work(&budget));
    let pending = raised.lock().ok().and_then(|mut s| s.take());
    match pending {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// Every running core call that polls a cancel flag stops (batch Ctrl-C; see
/// `armplan.batch.plan_many`). Stays in force until `_reset_cancel_all`.
#[pyfunction]
fn _cancel_all() {
    crate::cancel::cancel_all();
}

/// Ends `_cancel_all`.
#[pyfunction]
fn _reset_cancel_all() {
    crate::cancel::reset_cancel_all();
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_cancel_all, m)?)?;
    m.add_function(wrap_pyfunction!(_reset_cancel_all, m)?)?;
    Ok(())
}
