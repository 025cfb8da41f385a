//! The settings and result shared by every end-effector search.

use crate::budget::{Budget, BudgetStop};
use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3};

/// How a search ended. Outcomes are statuses, not errors (OMPL style).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SearchStatus {
    /// A collision-free path from start to goal was found.
    Success,
    /// The start lies inside an inflated obstacle.
    StartInCollision,
    /// The goal lies inside an inflated obstacle.
    GoalInCollision,
    /// The search space was exhausted without reaching the goal.
    NoPath,
    /// The budget's node limit was spent.
    NodeLimit,
    /// The budget's deadline passed.
    TimeLimit,
    /// The budget's cancel flag was set (Ctrl-C in Python).
    Cancelled,
}

impl From<BudgetStop> for SearchStatus {
    fn from(stop: BudgetStop) -> Self {
        match stop {
            BudgetStop::NodeLimit => SearchStatus::NodeLimit,
            BudgetStop::TimeLimit => SearchStatus::TimeLimit,
            BudgetStop::Cancelled => SearchStatus::Cancelled,
        }
    }
}

impl SearchStatus {
    /// The upper-snake-case name used by the Python layer (`"SUCCESS"`, `"NO_PATH"`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SearchStatus::Success => "SUCCESS",
            SearchStatus::StartInCollision => "START_IN_COLLISION",
            SearchStatus::GoalInCollision => "GOAL_IN_COLLISION",
            SearchStatus::NoPath => "NO_PATH",
            SearchStatus::NodeLimit => "NODE_LIMIT",
            SearchStatus::TimeLimit => "TIME_LIMIT",
            SearchStatus::Cancelled => "CANCELLED",
        }
    }
}

/// The geometry of both searches, as plain data; how long they may run is the caller's
/// [`Budget`]. Validate with [`SearchSettings::validate`] (the searches do it for you).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// Grid spacing of the traditional A*, straight-line step `d` of the improved A* (Eq. 4),
    /// in scene length units. Finite and > 0.
    pub step: f64,
    /// A node this close to the goal (and seeing it) ends the search. Finite and > 0.
    pub goal_tolerance: f64,
}

impl Default for SearchSettings {
    /// The paper's settings: step 1, tolerance 1.
    fn default() -> Self {
        Self {
            step: 1.0,
            goal_tolerance: 1.0,
        }
    }
}

impl SearchSettings {
    /// Checks every field, naming the culprit in the error.
    pub fn validate(&self) -> CoreResult<()> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(CoreError::invalid(
                "step",
                self.step,
                "must be finite and > 0",
            ));
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance > 0.0) {
            return Err(CoreError::invalid(
                "goal_tolerance",
                self.goal_tolerance,
                "must be finite and > 0",
            ));
        }
        Ok(())
    }
}

/// What a search returns: the status, the path and the effort it took.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    pub status: SearchStatus,
    /// Path points from start to goal; empty unless `status == Success`.
    pub points: Vec<Point3>,
    /// Nodes taken off the open list and expanded (the paper's "nodes searched", Table II).
    pub nodes_expanded: usize,
    /// Nodes pushed onto the open list.
    pub nodes_generated: usize,
    /// Point-in-obstacle and segment-versus-obstacle queries made on the scene.
    pub collision_checks: usize,
    /// Euclidean length of `points` (0 when there is no path).
    pub length: f64,
    /// Interior points where the path changes direction.
    pub turns: usize,
    /// Wall-clock time of the search, seconds.
    pub time_secs: f64,
}

impl SearchResult {
    /// True on success.
    #[must_use]
    pub fn is_success(&self) -> bool {
        self.status == SearchStatus::Success
    }

    pub(crate) fn failure(status: SearchStatus, stats: &SearchStats) -> Self {
        Self {
            status,
            points: Vec::new(),
            nodes_expanded: stats.expanded,
            nodes_generated: stats.generated,
            collision_checks: stats.checks,
            length: 0.0,
            turns: 0,
            time_secs: stats.elapsed(),
        }
    }

    pub(crate) fn success(points: Vec<Point3>, stats: &SearchStats) -> Self {
        Self {
            status: SearchStatus::Success,
            length: super::shortcut::path_length(&points),
            turns: super::shortcut::count_turns(&points),
            points,
            nodes_expanded: stats.expanded,
            nodes_generated: stats.generated,
            collision_checks: stats.checks,
            time_secs: stats.elapsed(),
        }
    }
}

/// Counters of a running search and its budget.
pub(crate) struct SearchStats<'b> {
    pub expanded: usize,
    pub generated: usize,
    pub checks: usize,
    /// For `time_secs` only; when to stop is the budget's call.
    started: std::time::Instant,
    budget: &'b Budget,
}

/// The budget's clock and cancel flag are read once per this many expansions (the node limit
/// at every one).
pub(crate) const TIME_CHECK_EVERY: usize = 32;

impl<'b> SearchStats<'b> {
    pub fn start(budget: &'b Budget) -> Self {
        Self {
            expanded: 0,
            generated: 0,
            checks: 0,
            started: std::time::Instant::now(),
            budget,
        }
    }

    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The budget's deadline or cancel flag, read now (for loops that expand nothing).
    pub fn budget_stop(&self) -> Option<SearchStatus> {
        self.budget.out_of_time().map(SearchStatus::from)
    }

    /// The limit status to stop with before the next expansion, if any.
    pub fn limit_reached(&self) -> Option<SearchStatus> {
        if self.expanded >= self.budget.max_nodes() || self.expanded % TIME_CHECK_EVERY == 0 {
            return self.budget.exhausted(self.expanded).map(SearchStatus::from);
        }
        None
    }
}

/// Validates the common inputs of a search.
pub(crate) fn check_inputs(
    start: &Point3,
    goal: &Point3,
    settings: &SearchSettings,
) -> CoreResult<()> {
    for (field, p) in [("start", start), ("goal", goal)] {
        if !is_valid_point(p) {
            return Err(CoreError::invalid(field, p, crate::math::POINT_RULE));
        }
    }
    settings.validate()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_errors_name_the_field() {
        let ok = SearchSettings::default();
        assert!(ok.validate().is_ok());
        let cases = [
            (SearchSettings { step: 0.0, ..ok }, "step"),
            (
                SearchSettings {
                    step: f64::NAN,
                    ..ok
                },
                "step",
            ),
            (
                SearchSettings {
                    goal_tolerance: -1.0,
                    ..ok
                },
                "goal_tolerance",
            ),
        ];
        for (s, field) in cases {
            match s.validate() {
                Err(CoreError::InvalidInput { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
