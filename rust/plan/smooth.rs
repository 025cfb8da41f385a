//! Stage 5: smoothing into the final trajectory.
//!
//! The cubic B-spline smoothing still runs in Python after the core call
//! (`armplan.smoothing`); once `arm::smooth::smooth_path` lands in the core this stage calls
//! it, and [`super::finish`] validates what it returns.

use super::context::{Ctx, Staged};
use crate::kinematics::JointVector;

/// The path to validate: today the waypoints themselves.
#[allow(clippy::unnecessary_wraps)]
pub(crate) fn smooth(_ctx: &mut Ctx<'_>, q_path: Vec<JointVector>) -> Staged<Vec<JointVector>> {
    Ok(q_path)
}
