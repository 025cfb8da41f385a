//! Stage 5: validation of the whole waypoint path; then the trajectory ([`super::smooth`]).
//!
//! Each motion is validated once: the motions the stages validated in order as they appended
//! them (the flange walk without a fallback, the fallback's paths) are not checked again.
//! The result's `min_clearance_m` is, as before, the smallest obstacle distance the validator
//! measured on the path's motions (every waypoint and the states its bisection measured, each
//! a lower bound that is exact near an obstacle), whichever stage measured it.

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::status::PlanStatus;
use crate::arm::StateFault;
use crate::kinematics::JointVector;

/// What the final check found: valid, smallest measured distance, first bad segment, fault.
type Verdict = (bool, f64, Option<usize>, Option<StateFault>);

/// Validates `q_path` at the settings' resolution and records it as the result.
///
/// When the stages validated every motion in order as they appended it (the same
/// `Validator::path` check, segment by segment), the answer is already known and is not
/// computed twice; where the fallback made stretches of the path, only the motions outside
/// them are checked.
pub(crate) fn finish(ctx: &mut Ctx<'_>, q_path: Vec<JointVector>) -> Staged<()> {
    let t = Instant::now();
    let no_fallback = ctx.report.fallback_stretches.is_empty();
    let known = ctx
        .validated_in_order_min_m
        .filter(|m| m.is_finite() && q_path.len() >= 2 && no_fallback);
    let (valid, min_clearance_m, bad, fault) = match known {
        Some(m) => (true, m, None, None),
        None if !no_fallback && q_path.len() >= 2 => outside_stretches(ctx, &q_path),
        None => {
            let r = ctx.validator.path(&q_path);
            (r.valid, r.min_clearance_m, r.first_bad_segment, r.fault)
        }
    };
    ctx.report.times.validation += secs_since(t);
    if !valid {
        let why = fault.map_or_else(|| "empty path".to_string(), |f| ctx.describe(&f));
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

/// The path's motions outside the fallback's stretches checked by the validator (each run
/// of them as one path); the stretches' own the fallback validated, with the distances it
/// measured.
fn outside_stretches(ctx: &mut Ctx<'_>, q_path: &[JointVector]) -> Verdict {
    let n_seg = q_path.len() - 1;
    let mut by_fallback = vec![false; n_seg];
    for &(begin, end) in &ctx.report.fallback_stretches {
        for covered in by_fallback.iter_mut().take(end.min(n_seg)).skip(begin) {
            *covered = true;
        }
    }
    let mut min_d = ctx.fallback_min_m;
    let mut s = 0;
    while s < n_seg {
        if by_fallback[s] {
            s += 1;
            continue;
        }
        let e = (s..n_seg).find(|&k| by_fallback[k]).unwrap_or(n_seg);
        let r = ctx.validator.path(&q_path[s..=e]);
        if !r.valid {
            let bad = r.first_bad_segment.map(|k| k + s);
            return (false, r.min_clearance_m, bad, r.fault);
        }
        min_d = min_d.min(r.min_clearance_m);
        s = e;
    }
    (true, min_d, None, None)
}
