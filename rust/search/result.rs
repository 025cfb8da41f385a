//! The settings and result shared by every end-effector search.

use crate::cancel::CancelFlag;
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
    /// `max_nodes` expansions were spent.
    NodeLimit,
    /// `time_limit_secs` elapsed.
    TimeLimit,
    /// The caller's [`CancelFlag`] was set (Ctrl-C in Python).
    Cancelled,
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

/// Settings shared by both searches, as plain data. Validate with [`SearchSettings::validate`]
/// (the searches do it for you).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// Grid spacing of the traditional A*, straight-line step `d` of the improved A* (Eq. 4),
    /// in scene length units. Finite and > 0.
    pub step: f64,
    /// A node this close to the goal (and seeing it) ends the search. Finite and > 0.
    pub goal_tolerance: f64,
    /// Upper bound on node expansions; ≥ 1.
    pub max_nodes: usize,
    /// Wall-clock budget in seconds; > 0, `f64::INFINITY` for none.
    pub time_limit_secs: f64,
}

impl Default for SearchSettings {
    /// The paper's settings: step 1, tolerance 1; a million nodes, ten seconds.
    fn default() -> Self {
        Self {
            step: 1.0,
            goal_tolerance: 1.0,
            max_nodes: 1_000_000,
            time_limit_secs: 10.0,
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
        if self.max_nodes < 1 {
            return Err(CoreError::invalid(
                "max_nodes",
                self.max_nodes,
                "must be >= 1",
            ));
        }
        // NaN fails the comparison; +inf is allowed ("no limit").
        if self.time_limit_secs.is_nan() || self.time_limit_secs <= 0.0 {
            return Err(CoreError::invalid(
                "time_limit_secs",
                self.time_limit_secs,
                "must be > 0 (or infinite)",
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

/// Counters and the clock of a running search.
pub(crate) struct SearchStats {
    pub expanded: usize,
    pub generated: usize,
    pub checks: usize,
    started: std::time::Instant,
    cancel: Option<CancelFlag>,
}

/// The clock (and the cancel flag) is read once per this many expansions.
pub(crate) const TIME_CHECK_EVERY: usize = 32;

impl SearchStats {
    pub fn start(cancel: Option<&CancelFlag>) -> Self {
        Self {
            expanded: 0,
            generated: 0,
            checks: 0,
            started: std::time::Instant::now(),
            cancel: cancel.cloned(),
        }
    }

    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The limit status to stop with before the next expansion, if any.
    pub fn limit_reached(&self, settings: &SearchSettings) -> Option<SearchStatus> {
        if self.expanded >= settings.max_nodes {
            return Some(SearchStatus::NodeLimit);
        }
        if self.expanded % TIME_CHECK_EVERY == 0 {
            if self.cancel.as_ref().is_some_and(CancelFlag::is_cancelled) {
                return Some(SearchStatus::Cancelled);
            }
            if settings.time_limit_secs.is_finite() && self.elapsed() > settings.time_limit_secs {
                return Some(SearchStatus::TimeLimit);
            }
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
            (SearchSettings { max_nodes: 0, ..ok }, "max_nodes"),
            (
                SearchSettings {
                    time_limit_secs: 0.0,
                    ..ok
                },
                "time_limit_secs",
            ),
            (
                SearchSettings {
                    time_limit_secs: f64::NAN,
                    ..ok
                },
                "time_limit_secs",
            ),
        ];
        for (s, field) in cases {
            match s.validate() {
                Err(CoreError::InvalidInput { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let inf = SearchSettings {
            time_limit_secs: f64::INFINITY,
            ..ok
        };
        assert!(inf.validate().is_ok());
    }
}
