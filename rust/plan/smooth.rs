//! Stage 6: the final trajectory — the validated waypoints smoothed into a cubic spline
//! ([`smooth_path_within`]: shortcut, spline, validation as a curve, local repair, within the
//! plan's budget), or, with smoothing
//! off, the waypoint polyline itself sampled at the trajectory step.

use std::time::Instant;

use super::context::{budget_status, secs_since, Ctx, Staged, Stop};
use super::spline_smoothing::{densify_linear, smooth_path_within, SmoothingSettings};
use super::status::PlanStatus;
use crate::budget::BudgetStop;

/// Fills `report.trajectory` / `trajectory_s` from the validated `report.q_path`.
///
/// With smoothing off the samples lie on the validated straight motions, so the waypoints'
/// validation covers them. Smoothed, the curve is validated by [`smooth_path_within`] (module
/// doc of [`super::spline_smoothing`]): a failure there is VALIDATION_FAILED, never a silent
/// fall-back to the polyline. The deadline passing during it does not undo the validated
/// path: the trajectory is then the waypoint polyline, as with smoothing off (every interior
/// waypoint counted as a velocity corner, the message says so); a cancel ends the plan.
pub(crate) fn smooth(ctx: &mut Ctx<'_>) -> Staged<()> {
    let t = Instant::now();
    let stage = ctx.settings.smoothing;
    let waypoints = std::mem::take(&mut ctx.report.q_path);
    let outcome = if stage.enabled {
        let settings = SmoothingSettings {
            sample_step_rad: stage.sample_step_rad,
            corner_blend_tries: stage.corner_blend_tries,
            ..SmoothingSettings::default()
        };

        smooth_path_within(&waypoints, &settings, &mut ctx.validator, ctx.budget).map(Some)
    } else {
        densify_linear(&waypoints, stage.sample_step_rad).map(|(q, s)| {
            ctx.report.trajectory = q;
            ctx.report.trajectory_s = s;
            None
        })
    };
    ctx.report.q_path = waypoints;
    ctx.report.times.smoothing += secs_since(t);
    let out = match outcome? {
        None => return Ok(()),
        Some(Ok(out)) => out,
        Some(Err(BudgetStop::TimeLimit)) => return unsmoothed(ctx),
        Some(Err(stop)) => return Err(Stop::new(budget_status(stop), "cancelled while smoothing")),
    };
    if !out.report.valid {
        let why = out
            .report
            .fault
            .map_or_else(|| "empty path".to_string(), |f| ctx.describe(&f));
        let message = format!(
            "the smoothed trajectory failed validation at sample {}: {why}",
            out.report.first_bad_segment.unwrap_or(0)
        );
        return Err(match out.report.fault {
            Some(f) => Stop::fault(PlanStatus::ValidationFailed, message, f),
            None => Stop::new(PlanStatus::ValidationFailed, message),
        });
    }
    ctx.report.min_clearance_m = ctx.report.min_clearance_m.min(out.report.min_clearance_m);
    ctx.report.smoothing_velocity_corners = out.velocity_corners;
    if out.has_velocity_corner() {
        ctx.report.message = format!(
            "{}; smoothing left {} velocity corners (straight spans meeting at an angle, no blend validated)",
            ctx.report.message, out.velocity_corners
        );
    }
    ctx.report.trajectory = out.samples;
    ctx.report.trajectory_s = out.s;
    Ok(())
}

/// The validated waypoints as the trajectory, sampled on their straight motions (the final
/// validation covered them): what a plan whose deadline passed while smoothing returns.
fn unsmoothed(ctx: &mut Ctx<'_>) -> Staged<()> {
    let (q, s) = densify_linear(&ctx.report.q_path, ctx.settings.smoothing.sample_step_rad)?;
    ctx.report.trajectory = q;
    ctx.report.trajectory_s = s;
    let corners = ctx.report.q_path.len().saturating_sub(2);
    ctx.report.smoothing_velocity_corners = corners;
    ctx.report.message = format!(
        "{}; the time limit passed while smoothing: the trajectory is the validated waypoint \
         polyline, unsmoothed ({corners} velocity corners)",
        ctx.report.message
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmWorld, Validator};
    use crate::budget::Budget;
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_problem, planned_case};
    use crate::plan::PlannerSettings;

    #[test]
    fn a_deadline_passing_while_smoothing_keeps_the_validated_polyline() {
        let s = PlannerSettings::default();
        let (scene, q_path) = planned_case(1, &s);
        assert!(q_path.len() >= 3, "a path with corners: {}", q_path.len());
        let robot = RobotModel::aubo_i10();
        let problem = case_problem(&robot, &scene, 1);
        // Its deadline has passed by the time smoothing first reads it.
        let spent = Budget::new(1e-9, 100).unwrap();
        let mut ctx = Ctx::new(problem, &s, &spent);
        ctx.report.q_path.clone_from(&q_path);
        ctx.report.status = PlanStatus::Success;
        ctx.report.message = "validated".into();
        assert!(smooth(&mut ctx).is_ok());
        assert_eq!(ctx.report.status, PlanStatus::Success);
        assert_eq!(ctx.report.q_path, q_path);
        assert!(
            ctx.report.message.contains("unsmoothed"),
            "{}",
            ctx.report.message
        );
        assert_eq!(ctx.report.smoothing_velocity_corners, q_path.len() - 2);
        let traj = &ctx.report.trajectory;
        assert_eq!(traj.first(), q_path.first());
        assert_eq!(traj.last(), q_path.last());
        assert!(
            q_path.iter().all(|w| traj.contains(w)),
            "every waypoint is a sample"
        );
        // A fresh validator accepts the samples' motions.
        let world = ArmWorld::new(&robot, &scene);
        let mut fresh = Validator::new(world, s.validation.validator_settings());
        assert!(fresh.path(traj).valid);
        // A cancel still ends the plan.
        let cancel = crate::cancel::CancelFlag::new();
        cancel.cancel();
        let cancelled = Budget::unlimited().with_cancel(cancel);
        let mut ctx = Ctx::new(problem, &s, &cancelled);
        ctx.report.q_path = q_path;
        assert!(smooth(&mut ctx).is_err());
    }
}
