//! Ctrl-C during a long core call.
//!
//! A core call that releases the GIL cannot see Python signals: the interpreter only runs its
//! SIGINT handler when some thread calls `PyErr_CheckSignals`. [`run_interruptible`] runs the
//! call on a scoped worker thread while the calling thread waits on a channel, waking every
//! [`POLL_INTERVAL`] to re-acquire the GIL and call `py.check_signals()`. When that raises
//! (`KeyboardInterrupt`, or whatever a user's handler raised) the [`CancelFlag`] is set, the
//! worker stops at its next poll (the searches read it beside their clock) and the exception
//! propagates. A panic in the worker is resumed on the calling thread, where PyO3 turns it into
//! `PanicException` as usual.

use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::cancel::CancelFlag;

/// How often the waiting thread checks for signals.
pub(crate) const POLL_INTERVAL: Duration = Duration::from_millis(50);

/// Runs `work` with the GIL released, honouring Ctrl-C (see the module doc).
///
/// `work` receives the cancel flag it must poll; its result is returned unless a signal
/// handler raised, in which case that exception is returned and the result discarded.
pub(crate) fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&CancelFlag) -> T + Send,
{
    let cancel = CancelFlag::new();
    py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel::<T>();
            let worker_cancel = &cancel;
            let handle = scope.spawn(move || {
                // The receiver may be gone after an interrupt; the result is then dropped.
                let _ = tx.send(work(worker_cancel));
            });
            loop {
                match rx.recv_timeout(POLL_INTERVAL) {
                    Ok(value) => {
                        join_or_resume(handle);
                        return Ok(value);
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        // The worker ended without sending: it panicked.
                        join_or_resume(handle);
                        unreachable_worker_exit();
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            cancel.cancel();
                            join_or_resume(handle);
                            return Err(e);
                        }
                    }
                }
            }
        })
    })
}

fn join_or_resume(handle: std::thread::ScopedJoinHandle<'_, ()>) {
    if let Err(payload) = handle.join() {
        std::panic::resume_unwind(payload);
    }
}

/// A worker that neither sent nor panicked cannot happen (`send` precedes its return).
#[cold]
fn unreachable_worker_exit() -> ! {
    panic!("armplan: worker thread ended without a result (bug)")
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
