//! What the stages share: the problem, the settings, the budget, one validator and the report
//! being filled; and the one early-return type, [`Stop`].

use std::time::Instant;

use super::problem::Problem;
use super::report::PlanReport;
use super::settings::PlannerSettings;
use super::status::PlanStatus;
use crate::arm::{ArmWorld, StateFault, Validator};
use crate::budget::{Budget, BudgetStop};
use crate::error::CoreError;

/// Why the stages stopped before a validated success.
#[derive(Debug)]
pub(crate) enum Stop {
    /// A planning outcome: a status and a sentence (and the state's fault when one decided it).
    Outcome {
        status: PlanStatus,
        message: String,
        fault: Option<StateFault>,
    },
    /// Bad input found while planning (an IK pose that is not rigid, ...): an error.
    Invalid(CoreError),
}

impl From<CoreError> for Stop {
    fn from(e: CoreError) -> Self {
        Stop::Invalid(e)
    }
}

impl Stop {
    /// An outcome without a fault.
    pub(crate) fn new(status: PlanStatus, message: impl Into<String>) -> Self {
        Stop::Outcome {
            status,
            message: message.into(),
            fault: None,
        }
    }

    /// An outcome decided by a refused state.
    pub(crate) fn fault(status: PlanStatus, message: impl Into<String>, fault: StateFault) -> Self {
        Stop::Outcome {
            status,
            message: message.into(),
            fault: Some(fault),
        }
    }
}

/// The result of a stage: its value, or why planning ends here.
pub(crate) type Staged<T> = Result<T, Stop>;

/// The status a spent budget ends a plan with.
pub(crate) fn budget_status(stop: BudgetStop) -> PlanStatus {
    match stop {
        BudgetStop::NodeLimit => PlanStatus::NodeLimit,
        BudgetStop::TimeLimit | BudgetStop::Cancelled => PlanStatus::TimeLimit,
    }
}

/// The state every stage reads and writes.
pub(crate) struct Ctx<'a> {
    pub problem: Problem<'a>,
    pub settings: &'a PlannerSettings,
    pub budget: &'a Budget,
    pub validator: Validator<'a>,
    pub report: PlanReport,
    /// Per motion of the path the motion stage builds (`q_path[i] → q_path[i + 1]`): a lower
    /// bound of the smallest obstacle distance the validator measured on it when a stage
    /// already validated it with the validator's own check (`Validator::path`, at this
    /// plan's settings), `None` when none did. The final check validates only the `None`s.
    pub validated_motions: Vec<Option<f64>>,
    /// Why the working clearance is below the requested one (set by [`super::resolve`]).
    pub clearance_note: Option<String>,
}

impl<'a> Ctx<'a> {
    /// `fault` in the problem's own names: the robot's links and joints, the scene's objects.
    pub(crate) fn describe(&self, fault: &StateFault) -> String {
        fault.describe_in(self.problem.robot, Some(self.problem.scene))
    }

    pub(crate) fn new(
        problem: Problem<'a>,
        settings: &'a PlannerSettings,
        budget: &'a Budget,
    ) -> Self {
        let world = ArmWorld::new(problem.robot, problem.scene);
        Self {
            problem,
            settings,
            budget,
            validator: Validator::new(world, settings.validation.validator_settings()),
            report: PlanReport {
                clearance_m: settings.validation.clearance_m,
                ..PlanReport::default()
            },
            validated_motions: Vec::new(),
            clearance_note: None,
        }
    }

    /// The working clearance (m) every stage keeps: the validator's, which
    /// [`super::resolve`] sets once from the requested clearance and the end states.
    pub(crate) fn clearance_m(&self) -> f64 {
        self.validator.settings.clearance_m
    }

    /// Stops with the budget's status when it is spent (time or cancel), saying `where_`.
    pub(crate) fn check_time(&self, where_: impl FnOnce() -> String) -> Staged<()> {
        match self.budget.out_of_time() {
            Some(stop) => Err(Stop::new(
                budget_status(stop),
                format!("time limit {}", where_()),
            )),
            None => Ok(()),
        }
    }
}

/// Seconds since `t`.
pub(crate) fn secs_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}
