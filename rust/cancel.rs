//! Cooperative cancellation: a flag another thread sets to stop a long computation early.
//!
//! The Python bindings run long core calls on a worker thread and set the flag when the
//! interpreter reports a signal (Ctrl-C); loops poll it beside their time-limit check, so a
//! cancelled search stops within a few dozen expansions.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A shared "please stop" flag; cloning shares the same flag. `Send + Sync`.
#[derive(Debug, Clone, Default)]
pub struct CancelFlag(Arc<AtomicBool>);

impl CancelFlag {
    /// A flag that is not set.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every holder of the flag to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// True once [`CancelFlag::cancel`] was called on any clone, or while
    /// [`cancel_all`] is in force.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed) || CANCEL_ALL.load(Ordering::Relaxed)
    }
}

/// Process-wide "stop": Python's signal handlers run only on the main thread, so a batch that
/// plans on worker threads sets this when Ctrl-C reaches the main thread.
static CANCEL_ALL: AtomicBool = AtomicBool::new(false);

/// Makes every [`CancelFlag`] read as cancelled until [`reset_cancel_all`].
pub fn cancel_all() {
    CANCEL_ALL.store(true, Ordering::Relaxed);
}

/// Ends a [`cancel_all`].
pub fn reset_cancel_all() {
    CANCEL_ALL.store(false, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag() {
        let a = CancelFlag::new();
        let b = a.clone();
        assert!(!b.is_cancelled());
        a.cancel();
        assert!(b.is_cancelled());
    }
}
