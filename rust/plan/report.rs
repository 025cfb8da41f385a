//! What a planner returns: one report, whichever planner ran.

use super::status::PlanStatus;
use crate::arm::StateFault;
use crate::kinematics::JointVector;
use crate::math::Point3;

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
    /// Spans of the spline the smoothing had to leave straight (0: smooth throughout).
    pub smoothing_linear_spans: usize,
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
    /// Smallest link–obstacle distance over the validated path, m (`nan` when not validated).
    pub min_clearance_m: f64,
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
            smoothing_linear_spans: 0,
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
        }
    }
}
