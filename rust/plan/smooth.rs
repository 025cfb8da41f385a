//! Stage 6: the final trajectory — the validated waypoints smoothed into a cubic spline
//! ([`smooth_path_within`]: shortcut, spline, validation as a curve, local repair, within the
//! plan's budget), or, with smoothing
//! off, the waypoint polyline itself sampled at the trajectory step.

use std::time::Instant;

use super::context::{budget_status, secs_since, Ctx, Staged, Stop};
use super::spline_smoothing::{densify_linear, smooth_path_within, SmoothingSettings};
use super::status::PlanStatus;

/// Fills `report.trajectory` / `trajectory_s` from the validated `report.q_path`.
///
/// With smoothing off the samples lie on the validated straight motions, so the waypoints'
/// validation covers them. Smoothed, the curve is validated by [`smooth_path_within`] (module
/// doc of [`super::spline_smoothing`]): a failure there is VALIDATION_FAILED, never a silent
/// fall-back to the polyline; a budget spent during it ends the plan with the budget's status.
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
        Some(Err(stop)) => {
            return Err(Stop::new(
                budget_status(stop),
                "time limit spent while smoothing",
            ))
        }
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
