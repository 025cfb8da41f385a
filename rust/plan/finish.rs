//! Stage 5: validation of the whole waypoint path; then the trajectory ([`super::smooth`]).
//!
//! Each motion is validated once: the motions a stage validated with the validator's own
//! check as it built the path (the flange walk's, the fallback's: `Ctx::validated_motions`)
//! are not checked again. The result's `min_clearance_m` is the smallest obstacle distance
//! the validator measured on the returned path's motions (every waypoint and the states its
//! bisection measured, each a lower bound that is exact near an obstacle), whichever stage
//! measured it; motions a stage validated and a later one dropped do not count.

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::status::PlanStatus;
use crate::arm::StateFault;
use crate::kinematics::JointVector;

/// What the final check found: valid, smallest measured distance, first bad segment, fault.
type Verdict = (bool, f64, Option<usize>, Option<StateFault>);

/// Validates `q_path` at the settings' resolution and records it as the result.
///
/// The motions a stage already validated with the same check (`ctx.validated_motions`: the
/// flange walk's, the fallback's) are not checked again, their measured distances taken as
/// they are; each run of the others is checked as one path.
pub(crate) fn finish(ctx: &mut Ctx<'_>, q_path: Vec<JointVector>) -> Staged<()> {
    let t = Instant::now();
    let (valid, min_clearance_m, bad, fault) = check_unvalidated(ctx, &q_path);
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

/// The path's motions no stage validated, checked by the validator (each run of them as one
/// path), with the distances the stages measured on the others. A path whose every motion was
/// validated but measured no finite distance (or a single state) is checked whole, so the
/// result always carries the validator's own measurement.
fn check_unvalidated(ctx: &mut Ctx<'_>, q_path: &[JointVector]) -> Verdict {
    let n_seg = q_path.len().saturating_sub(1);
    let mut known = std::mem::take(&mut ctx.validated_motions);
    known.resize(n_seg, None);
    let mut min_d = known.iter().flatten().fold(f64::INFINITY, |m, &d| m.min(d));
    if n_seg == 0 || (known.iter().all(Option::is_some) && !min_d.is_finite()) {
        let r = ctx.validator.path(q_path);
        return (r.valid, r.min_clearance_m, r.first_bad_segment, r.fault);
    }
    let mut s = 0;
    while s < n_seg {
        if known[s].is_some() {
            s += 1;
            continue;
        }
        let e = (s..n_seg).find(|&k| known[k].is_some()).unwrap_or(n_seg);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_problem, case_q, case_scene};
    use crate::plan::PlannerSettings;

    /// The final check trusts what the stages recorded and checks the rest: the straight
    /// motion from case 1's start to its goal crosses a box; recorded as validated it is
    /// taken with its recorded distance, unrecorded (or past the records) it is refused at
    /// its own segment index.
    #[test]
    fn only_motions_no_stage_validated_are_checked() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let (qs, qg) = case_q(1);
        let problem = case_problem(&robot, &scene, 1);
        let settings = PlannerSettings::default();
        let budget = Budget::unlimited();
        let verdict = |path: &[JointVector], recorded: Vec<Option<f64>>| {
            let mut ctx = Ctx::new(problem, &settings, &budget);
            ctx.validated_motions = recorded;
            let states_before = ctx.validator.states_checked;
            let v = check_unvalidated(&mut ctx, path);
            (v, ctx.validator.states_checked - states_before)
        };
        let crossing = [qs, qg];
        let ((valid, _, bad, _), states) = verdict(&crossing, vec![None]);
        assert!(!valid && bad == Some(0) && states > 0);
        let ((valid, min_m, _, _), states) = verdict(&crossing, vec![Some(0.123)]);
        assert!(valid && min_m == 0.123 && states == 0, "{min_m} {states}");
        // A standing motion (valid) recorded, the crossing one not: refused at segment 1.
        let standing_then_crossing = [qs, qs, qg];
        let ((valid, _, bad, _), _) = verdict(&standing_then_crossing, vec![Some(0.5)]);
        assert!(!valid && bad == Some(1), "{bad:?}");
        let ((valid, min_m, _, _), states) =
            verdict(&standing_then_crossing, vec![None, Some(0.2)]);
        assert!(valid && min_m <= 0.2 && states > 0, "{min_m} {states}");
    }
}
