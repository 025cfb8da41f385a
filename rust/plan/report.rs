//! What a planner returns: one report, whichever planner ran.

use super::status::PlanStatus;
use crate::arm::StateFault;
use crate::kinematics::{JointVector, SerialChain};
use crate::math::{Isometry3, Point3};

/// Wall time per stage (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// The flange-path search (or the whole joint-space search of a baseline).
    pub search: f64,
    /// IK of the endpoints and along the flange path.
    pub ik: f64,
    /// The potential field.
    pub posture: f64,
    /// RRT-Connect stretches.
    pub fallback: f64,
    /// Smoothing into the final trajectory.
    pub smoothing: f64,
    /// State and motion checks, the final validation included.
    pub validation: f64,
}

/// The outcome of one plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanReport {
    pub status: PlanStatus,
    /// Why, in a sentence naming the culprit.
    pub message: String,
    /// The refused state's fault, when a state decided the outcome.
    pub fault: Option<StateFault>,
    /// Joint waypoints; every straight motion between them validated (on success).
    pub q_path: Vec<JointVector>,
    /// The final trajectory's samples (smoothed, or the waypoint polyline sampled), validated
    /// as a curve (see `plan::spline_smoothing`); what the robot is given.
    pub trajectory: Vec<JointVector>,
    /// The trajectory's path parameter in `[0, 1]`, one per sample.
    pub trajectory_s: Vec<f64>,
    /// Velocity corners the smoothing left: straight spans meeting at an angle where no blend
    /// validated (0: C¹ throughout).
    pub smoothing_velocity_corners: usize,
    /// `world_from_flange` at each of `q_path` (on success).
    pub waypoint_poses: Vec<Isometry3>,
    /// Flange positions along `trajectory`, world frame (m).
    pub tool_trajectory: Vec<Point3>,
    /// Length of `tool_trajectory`'s polyline (m).
    pub tool_path_length_m: f64,
    /// Sum of the Euclidean joint steps of `trajectory` (rad).
    pub joint_path_length_rad: f64,
    /// The flange path the search returned (before IK); empty for joint-space planners.
    pub searched_tool_path: Vec<Point3>,
    pub nodes_expanded: usize,
    pub nodes_generated: usize,
    /// APF orientation steps applied.
    pub posture_adjustments: usize,
    /// `(i, j)` index pairs into `q_path` of stretches made by the fallback.
    pub fallback_stretches: Vec<(usize, usize)>,
    /// Samples the joint-space RRT-Connect drew (its iterations), over every call.
    pub fallback_samples: usize,
    /// Configurations the validator evaluated over the whole call (the cost of checking is
    /// this count times the per-state cost).
    pub states_checked: usize,
    /// Of those, the ones the fallback evaluated.
    pub fallback_states_checked: usize,
    pub times: StageTimes,
    /// Smallest link–obstacle distance over the states validation measured, m (`nan` when not
    /// validated): the clearance achieved there; between them the motion is certified to keep
    /// `clearance_m`.
    pub min_clearance_m: f64,
    /// The working clearance every stage kept and validation judged, m: the requested one, or
    /// half the end states' least obstacle distance when that is below the requested one.
    pub clearance_m: f64,
    /// `(link, object)` and `(link, link)` name pairs the scene's allowed-collision matrix
    /// allowed for this robot: contacts no stage measured.
    pub allowed_contacts: Vec<(String, String)>,
}

impl Default for PlanReport {
    fn default() -> Self {
        Self {
            status: PlanStatus::NoPath,
            message: String::new(),
            fault: None,
            q_path: Vec::new(),
            trajectory: Vec::new(),
            trajectory_s: Vec::new(),
            smoothing_velocity_corners: 0,
            waypoint_poses: Vec::new(),
            tool_trajectory: Vec::new(),
            tool_path_length_m: 0.0,
            joint_path_length_rad: 0.0,
            searched_tool_path: Vec::new(),
            nodes_expanded: 0,
            nodes_generated: 0,
            posture_adjustments: 0,
            fallback_stretches: Vec::new(),
            fallback_samples: 0,
            states_checked: 0,
            fallback_states_checked: 0,
            times: StageTimes::default(),
            min_clearance_m: f64::NAN,
            clearance_m: f64::NAN,
            allowed_contacts: Vec::new(),
        }
    }
}

impl PlanReport {
    /// Fills what the result shows besides the joints — flange poses at the waypoints, the
    /// flange path of the trajectory and both lengths — inside the planning call, so the
    /// caller (Python, holding its interpreter lock) only wraps arrays.
    pub(crate) fn fill_tool_paths(&mut self, chain: &SerialChain) {
        self.waypoint_poses = self.q_path.iter().map(|q| chain.fk(q)).collect();
        self.tool_trajectory = self
            .trajectory
            .iter()
            .map(|q| chain.fk(q).translation.vector.into())
            .collect();
        self.tool_path_length_m = crate::search::path_length(&self.tool_trajectory);
        self.joint_path_length_rad = self
            .trajectory
            .windows(2)
            .map(|w| {
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| (b - a) * (b - a))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
    }
}
