//! Stage 5: validation of the whole waypoint path; then the trajectory ([`super::smooth`]).

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::status::PlanStatus;
use crate::kinematics::JointVector;

/// Validates `q_path` at the settings' resolution and records it as the result.
///
/// When the stages validated every motion in order as they appended it (the same
/// `Validator::path` check, segment by segment), the answer is already known and is not
/// computed twice.
pub(crate) fn finish(ctx: &mut Ctx<'_>, q_path: Vec<JointVector>) -> Staged<()> {
    let t = Instant::now();
    let known = ctx
        .validated_in_order_min_m
        .filter(|m| m.is_finite() && q_path.len() >= 2 && ctx.report.fallback_stretches.is_empty());
    let (valid, min_clearance_m, bad, fault) = match known {
        Some(m) => (true, m, None, None),
        None => {
            let r = ctx.validator.path(&q_path);
            (r.valid, r.min_clearance_m, r.first_bad_segment, r.fault)
        }
    };
    ctx.report.times.validation += secs_since(t);
    if !valid {
        let why = fault.map_or_else(
            || "empty path".to_string(),
            |f| f.describe_in(ctx.problem.robot, Some(ctx.problem.scene)),
        );
        let message = format!(
            "final validation failed at segment {}: {why}",
            bad.unwrap_or(0)
        );
        return Err(match fault {
            Some(f) => Stop::fault(PlanStatus::ValidationFailed, message, f),
            None => Stop::new(PlanStatus::ValidationFailed, message),
        });
    }
    ctx.report.min_clearance_m = min_clearance_m;
    ctx.report.q_path = q_path;
    ctx.report.status = PlanStatus::Success;
    ctx.report.message = match &ctx.clearance_note {
        Some(note) => format!("validated; {note}"),
        None => "validated".into(),
    };
    Ok(())
}
