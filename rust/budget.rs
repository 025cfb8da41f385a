//! One budget for every search and planner: a deadline, a cancel flag and a node limit
//! (OMPL's `PlannerTerminationCondition`, as plain data).
//!
//! Every long call takes a `&Budget` and asks it [`Budget::exhausted`] beside its own loop
//! counter; nothing else decides when to stop. The Python bindings build one per call (the
//! caller's `time_limit_secs` / `max_nodes`, and a cancel flag that Ctrl-C sets).

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::cancel::CancelFlag;
use crate::error::{CoreError, CoreResult};

/// Why a budget ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BudgetStop {
    /// The node limit was reached.
    NodeLimit,
    /// The deadline passed.
    TimeLimit,
    /// The cancel flag was set (Ctrl-C from Python, or another thread).
    Cancelled,
}

impl fmt::Display for BudgetStop {
    /// What ran out, as a plan's message says it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BudgetStop::NodeLimit => "node limit reached",
            BudgetStop::TimeLimit => "time limit reached",
            BudgetStop::Cancelled => "cancelled",
        })
    }
}

/// Longest time limit accepted as finite (s): ~11.6 days. `Instant + Duration` overflows
/// (a panic) for huge durations, so anything longer means "no deadline".
pub const MAX_FINITE_TIME_LIMIT_SECS: f64 = 1e6;

/// A deadline, a cancel flag and a node limit, shared by one call and everything it calls.
///
/// Cheap to query: [`Budget::exhausted`] reads the clock only when a deadline or a poll hook
/// is set.
#[derive(Debug, Clone)]
pub struct Budget {
    deadline: Option<Instant>,
    cancel: Option<CancelFlag>,
    max_nodes: usize,
    poll: Option<PollHook>,
}

/// A caller's hook run from [`Budget::exhausted`] at most once per interval; returning true
/// cancels the budget. The Python bindings use it to re-attach the interpreter and check for
/// Ctrl-C on the calling thread, so a call needs no watcher thread.
#[derive(Clone)]
struct PollHook {
    hook: Arc<dyn Fn() -> bool + Send + Sync>,
    every_nanos: u64,
    /// Nanoseconds since `epoch` at which the hook is next due (shared by clones).
    next_due_nanos: Arc<AtomicU64>,
    epoch: Instant,
}

impl fmt::Debug for PollHook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PollHook")
            .field("every_nanos", &self.every_nanos)
            .finish_non_exhaustive()
    }
}

impl PollHook {
    /// Runs the hook when it is due; true when it asked to stop.
    fn due_and_stop(&self) -> bool {
        let now = u64::try_from(self.epoch.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let due = self.next_due_nanos.load(Ordering::Relaxed);
        if now < due {
            return false;
        }
        // One caller runs it per interval, even when several threads share the budget.
        let next = now.saturating_add(self.every_nanos);
        if self
            .next_due_nanos
            .compare_exchange(due, next, Ordering::Relaxed, Ordering::Relaxed)
            .is_err()
        {
            return false;
        }
        (self.hook)()
    }
}

impl Default for Budget {
    /// No deadline, no cancel flag, no node limit.
    fn default() -> Self {
        Self::unlimited()
    }
}

impl Budget {
    /// No deadline, no cancel flag, no node limit (`usize::MAX`).
    #[must_use]
    pub fn unlimited() -> Self {
        Self {
            deadline: None,
            cancel: None,
            max_nodes: usize::MAX,
            poll: None,
        }
    }

    /// A budget of `time_limit_secs` from now (`+inf` for none) and `max_nodes` (≥ 1).
    ///
    /// Errors name the field: a NaN, zero or negative time limit, or zero nodes.
    pub fn new(time_limit_secs: f64, max_nodes: usize) -> CoreResult<Self> {
        if time_limit_secs.is_nan() || time_limit_secs <= 0.0 {
            return Err(CoreError::invalid(
                "time_limit_secs",
                time_limit_secs,
                "must be > 0 (or infinite)",
            ));
        }
        if max_nodes == 0 {
            return Err(CoreError::invalid("max_nodes", max_nodes, "must be >= 1"));
        }
        let deadline = (time_limit_secs <= MAX_FINITE_TIME_LIMIT_SECS)
            .then(|| Instant::now() + Duration::from_secs_f64(time_limit_secs));
        Ok(Self {
            deadline,
            cancel: None,
            max_nodes,
            poll: None,
        })
    }

    /// The same budget, also running `hook` from [`Budget::exhausted`] at most once per
    /// `every` (the first time `every` after this call); when the hook returns true the
    /// budget's cancel flag is set (one is added if there was none), so every later query
    /// says [`BudgetStop::Cancelled`].
    #[must_use]
    pub fn with_poll(
        mut self,
        every: Duration,
        hook: impl Fn() -> bool + Send + Sync + 'static,
    ) -> Self {
        let every_nanos = u64::try_from(every.as_nanos()).unwrap_or(u64::MAX);
        self.cancel.get_or_insert_with(CancelFlag::new);
        self.poll = Some(PollHook {
            hook: Arc::new(hook),
            every_nanos,
            next_due_nanos: Arc::new(AtomicU64::new(every_nanos)),
            epoch: Instant::now(),
        });
        self
    }

    /// The same budget, also stopped by `cancel`.
    #[must_use]
    pub fn with_cancel(mut self, cancel: CancelFlag) -> Self {
        self.cancel = Some(cancel);
        self
    }

    /// The same budget with a smaller node limit (a sub-search's share); never larger.
    #[must_use]
    pub fn with_max_nodes(&self, max_nodes: usize) -> Self {
        Self {
            max_nodes: self.max_nodes.min(max_nodes),
            ..self.clone()
        }
    }

    /// The node limit.
    #[must_use]
    pub fn max_nodes(&self) -> usize {
        self.max_nodes
    }

    /// The deadline, if any.
    #[must_use]
    pub fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// Seconds left before the deadline (`+inf` without one; 0 once past it).
    #[must_use]
    pub fn remaining_secs(&self) -> f64 {
        self.deadline.map_or(f64::INFINITY, |d| {
            d.saturating_duration_since(Instant::now()).as_secs_f64()
        })
    }

    /// True once the cancel flag is set.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.cancel.as_ref().is_some_and(CancelFlag::is_cancelled)
    }

    /// Why to stop now, given the nodes used so far; `None` to go on. Cancellation wins over
    /// the deadline, the deadline over the node limit.
    #[must_use]
    pub fn exhausted(&self, nodes_used: usize) -> Option<BudgetStop> {
        if let (Some(poll), Some(cancel)) = (&self.poll, &self.cancel) {
            if poll.due_and_stop() {
                cancel.cancel();
            }
        }
        if self.is_cancelled() {
            Some(BudgetStop::Cancelled)
        } else if self.deadline.is_some_and(|d| Instant::now() > d) {
            Some(BudgetStop::TimeLimit)
        } else if nodes_used >= self.max_nodes {
            Some(BudgetStop::NodeLimit)
        } else {
            None
        }
    }

    /// The time or cancel part of [`Budget::exhausted`] (for loops without a node count).
    #[must_use]
    pub fn out_of_time(&self) -> Option<BudgetStop> {
        self.exhausted(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_limits_name_the_field() {
        for t in [0.0, -1.0, f64::NAN] {
            match Budget::new(t, 10) {
                Err(CoreError::InvalidInput { field, .. }) => assert_eq!(field, "time_limit_secs"),
                other => panic!("{t}: {other:?}"),
            }
        }
        match Budget::new(1.0, 0) {
            Err(CoreError::InvalidInput { field, .. }) => assert_eq!(field, "max_nodes"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn stops_for_nodes_time_and_cancel() {
        let b = Budget::new(f64::INFINITY, 5).unwrap();
        assert!(b.deadline().is_none());
        assert_eq!(b.exhausted(4), None);
        assert_eq!(b.exhausted(5), Some(BudgetStop::NodeLimit));
        assert_eq!(
            b.with_max_nodes(2).exhausted(2),
            Some(BudgetStop::NodeLimit)
        );
        assert_eq!(b.with_max_nodes(99).max_nodes(), 5);

        let short = Budget::new(1e-9, 5).unwrap();
        std::thread::sleep(Duration::from_millis(1));
        assert_eq!(short.exhausted(0), Some(BudgetStop::TimeLimit));
        assert_eq!(short.remaining_secs(), 0.0);

        let flag = CancelFlag::new();
        let c = Budget::unlimited().with_cancel(flag.clone());
        assert_eq!(c.out_of_time(), None);
        flag.cancel();
        assert_eq!(c.out_of_time(), Some(BudgetStop::Cancelled));
    }

    #[test]
    fn a_poll_hook_runs_at_its_interval_and_can_cancel() {
        let calls = Arc::new(AtomicU64::new(0));
        let seen = calls.clone();
        let b = Budget::unlimited().with_poll(Duration::from_millis(20), move || {
            seen.fetch_add(1, Ordering::Relaxed) >= 1
        });
        assert_eq!(b.exhausted(0), None); // not yet due
        assert_eq!(calls.load(Ordering::Relaxed), 0);
        std::thread::sleep(Duration::from_millis(25));
        assert_eq!(b.exhausted(0), None); // first call: hook says go on
        assert_eq!(b.exhausted(0), None); // not due again yet
        assert_eq!(calls.load(Ordering::Relaxed), 1);
        std::thread::sleep(Duration::from_millis(25));
        assert_eq!(b.clone().exhausted(0), Some(BudgetStop::Cancelled));
        assert_eq!(b.exhausted(0), Some(BudgetStop::Cancelled)); // stays cancelled
        assert_eq!(calls.load(Ordering::Relaxed), 2);
    }

    #[test]
    fn huge_time_limits_mean_no_deadline() {
        let b = Budget::new(1e300, 1).unwrap();
        assert!(b.deadline().is_none());
        assert!(b.remaining_secs().is_infinite());
    }
}
