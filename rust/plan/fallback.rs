//! Stage 4 of "apf" (and the whole of "rrt_connect"): joint-space RRT-Connect between two
//! valid states, seeded from the settings so the same seed gives the same plan.
//!
//! Where the potential field is stuck, a short stretch is repaired locally first (cheap when
//! the obstacle is small); when that fails, the rest of the motion is one RRT-Connect from the
//! path so far (its start tree holds that path) to the goal, with the whole remaining budget:
//! so "apf" solves whatever RRT-Connect solves.

use std::time::Instant;

use super::context::{budget_status, secs_since, Ctx, Staged, Stop};
use super::rrt_connect::{rrt_connect_from, RrtOutcome, RrtSettings};
use super::status::PlanStatus;
use crate::kinematics::JointVector;

/// Samples of a local repair between two states the field reached (a later node, or the
/// rest of the motion, is tried when it fails).
pub const LOCAL_REPAIR_SAMPLES: usize = 200;

/// RRT-Connect from the valid path `chain` (its first state the start) to `qb` with at most
/// `max_samples` samples and the budget's node limit; `stream` picks the seed's sub-stream (one per call site), counting its nodes,
/// samples, states and time in the report.
pub(crate) fn connect(
    ctx: &mut Ctx<'_>,
    chain: &[JointVector],
    qb: &JointVector,
    stream: u64,
    max_samples: usize,
    try_straight: bool,
) -> RrtOutcome {
    let t = Instant::now();
    let settings = RrtSettings {
        try_straight,
        seed: ctx
            .settings
            .fallback
            .seed
            .wrapping_mul(0x100_0000_01B3)
            .wrapping_add(stream),
        max_samples,
        ..RrtSettings::default()
    };
    let out = rrt_connect_from(&mut ctx.validator, chain, qb, &settings, ctx.budget);
    ctx.report.times.fallback += secs_since(t);
    ctx.report.nodes_generated += out.nodes;
    ctx.report.fallback_samples += out.samples;
    ctx.report.fallback_states_checked += out.states_checked;
    out
}

/// Records the motions of `path[from..]` as validated with the smallest distance the
/// RRT's validator measured on them (every motion of a returned path passed its check):
/// the final check does not check them again.
fn record_validated(ctx: &mut Ctx<'_>, from: usize, path: &[JointVector], min_m: f64) {
    ctx.validated_motions.truncate(from);
    ctx.validated_motions.resize(from, None);
    ctx.validated_motions
        .resize(path.len().saturating_sub(1), Some(min_m));
}

/// The motion from the valid path `chain` (from the start) to the goal `qg` by RRT-Connect
/// with the budget's whole node limit (tree nodes; samples are bounded by the time alone),
/// recording where it leaves `chain` as a fallback stretch. Running out of nodes is
/// `NodeLimit`, of time `TimeLimit`.
pub(crate) fn rest_of_motion(
    ctx: &mut Ctx<'_>,
    chain: &[JointVector],
    qg: &JointVector,
    what_failed: &str,
) -> Staged<Vec<JointVector>> {
    let out = connect(ctx, chain, qg, u64::MAX, usize::MAX, true);
    let Some(path) = out.path else {
        let Some(stop) = out.stop else {
            return Err(Stop::new(PlanStatus::NoPath, what_failed));
        };
        let why = format!(
            "{what_failed} ({stop} after {} tree nodes, {} samples)",
            out.nodes, out.samples
        );
        return Err(Stop::new(budget_status(stop), why));
    };
    let kept = path.iter().zip(chain).take_while(|(a, b)| a == b).count();
    let from = kept.saturating_sub(1);
    ctx.report.fallback_stretches.push((from, path.len() - 1));
    record_validated(ctx, from, &path, out.min_clearance_m);
    Ok(path)
}

/// The whole motion as one joint-space stretch (planner "rrt_connect", or no flange path).
pub(crate) fn whole_motion(
    ctx: &mut Ctx<'_>,
    qs: &JointVector,
    qg: &JointVector,
    what_failed: &str,
) -> Staged<Vec<JointVector>> {
    rest_of_motion(ctx, &[*qs], qg, what_failed)
}

/// A local repair from `qa`, the last state of the path so far (`ctx.validated_motions`
/// covers its motions), to `qb`, whose straight motion was just found invalid, within
/// [`LOCAL_REPAIR_SAMPLES`]; `None` when it found no path (the budget's time running out
/// included: the caller's next stage reads the clock). Its motions are recorded as validated
/// after the path so far.
pub(crate) fn local_repair(
    ctx: &mut Ctx<'_>,
    qa: &JointVector,
    qb: &JointVector,
    stream: u64,
) -> Option<Vec<JointVector>> {
    let out = connect(ctx, &[*qa], qb, stream, LOCAL_REPAIR_SAMPLES, false);
    let path = out.path?;
    let motions = path.len().saturating_sub(1);
    ctx.validated_motions
        .extend(std::iter::repeat_n(Some(out.min_clearance_m), motions));
    Some(path)
}
