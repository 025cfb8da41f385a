//! How a plan ended, and what was wrong when a state was refused.

use crate::arm::StateFault;
use crate::geometry::Scene;
use crate::kinematics::RobotModel;

/// How a plan ended (OMPL style: outcomes, not errors). `armplan.PlanStatus` is this enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanStatus {
    Success,
    StartInCollision,
    GoalInCollision,
    StartOutOfLimits,
    GoalOutOfLimits,
    IkNoSolution,
    GoalUnreachable,
    NoPath,
    NodeLimit,
    TimeLimit,
    ValidationFailed,
}

impl PlanStatus {
    /// The upper-snake-case name (as Python shows it).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            PlanStatus::Success => "SUCCESS",
            PlanStatus::StartInCollision => "START_IN_COLLISION",
            PlanStatus::GoalInCollision => "GOAL_IN_COLLISION",
            PlanStatus::StartOutOfLimits => "START_OUT_OF_LIMITS",
            PlanStatus::GoalOutOfLimits => "GOAL_OUT_OF_LIMITS",
            PlanStatus::IkNoSolution => "IK_NO_SOLUTION",
            PlanStatus::GoalUnreachable => "GOAL_UNREACHABLE",
            PlanStatus::NoPath => "NO_PATH",
            PlanStatus::NodeLimit => "NODE_LIMIT",
            PlanStatus::TimeLimit => "TIME_LIMIT",
            PlanStatus::ValidationFailed => "VALIDATION_FAILED",
        }
    }
}

/// Which kind of [`StateFault`] (the Python `FaultKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultKind {
    OutOfLimits,
    Obstacle,
    SelfCollision,
}

impl StateFault {
    /// The kind of this fault.
    #[must_use]
    pub fn kind(&self) -> FaultKind {
        match self {
            StateFault::OutOfLimits { .. } => FaultKind::OutOfLimits,
            StateFault::Obstacle { .. } => FaultKind::Obstacle,
            StateFault::SelfCollision { .. } => FaultKind::SelfCollision,
        }
    }

    /// A sentence naming the culprit by the robot's joint and link names (for a mesh robot
    /// the collision link, e.g. a gripper finger, rather than the chain link it rides on).
    #[must_use]
    pub fn describe(&self, robot: &RobotModel) -> String {
        self.describe_in(robot, None)
    }

    /// As [`StateFault::describe`], naming the obstacle's object too when `scene` names it.
    #[must_use]
    pub fn describe_in(&self, robot: &RobotModel, scene: Option<&Scene>) -> String {
        let link = |i: usize| {
            robot.chain.links().get(i).map_or_else(
                || format!("link {i}"),
                |l| format!("link {i} ('{}')", l.name),
            )
        };
        let part = |chain_link: usize, capsule: usize| match &robot.collision {
            Some(cm) => cm.links().get(capsule).map_or_else(
                || link(chain_link),
                |l| format!("collision link '{}'", l.name),
            ),
            None => link(chain_link),
        };
        match *self {
            StateFault::OutOfLimits {
                joint,
                position_rad,
                lower_rad,
                upper_rad,
            } => {
                let name = robot
                    .chain
                    .joints()
                    .get(joint)
                    .map_or("", |j| j.name.as_str());
                format!(
                    "joint {joint} ('{name}') at {position_rad:.4} rad is outside \
                     [{lower_rad:.4}, {upper_rad:.4}] rad"
                )
            }
            StateFault::Obstacle {
                link: l,
                capsule,
                obstacle,
                distance_m,
            } => {
                let how = if distance_m <= 0.0 {
                    "in contact with"
                } else {
                    "closer than the clearance to"
                };
                let object = scene
                    .and_then(|s| s.names().get(obstacle))
                    .filter(|n| !n.is_empty())
                    .map_or_else(String::new, |n| format!(" ('{n}')"));
                format!(
                    "{} is {how} obstacle {obstacle}{object} (signed distance {distance_m:.4} m)",
                    part(l, capsule)
                )
            }
            StateFault::SelfCollision {
                link_a,
                link_b,
                capsules: (a, b),
                distance_m,
            } => format!(
                "{} and {} collide (signed distance {distance_m:.4} m)",
                part(link_a, a),
                part(link_b, b)
            ),
        }
    }
}
