//! A planning problem: robot, scene, start and goal (OMPL's `ProblemDefinition`).

use crate::geometry::Scene;
use crate::kinematics::{JointVector, RobotModel};
use crate::math::Isometry3;

/// A start or goal: a joint vector or a `world_from_flange` pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoint {
    /// Joint angles (rad).
    Joints(JointVector),
    /// `world_from_flange`; resolved by IK (the goal's solution nearest the start).
    Pose(Isometry3),
}

/// What to plan: from `start` to `goal` for `robot` among the obstacles of `scene`.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    pub robot: &'a RobotModel,
    /// Its obstacles' own inflation is ignored: clearances come from the settings.
    pub scene: &'a Scene,
    pub start: Endpoint,
    pub goal: Endpoint,
}
