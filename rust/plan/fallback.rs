//! Stage 4 of "apf" (and the whole of "rrt_connect"): joint-space RRT-Connect between two
//! valid states, seeded from the settings so the same seed gives the same plan.

use std::time::Instant;

use super::context::{budget_status, secs_since, Ctx, Staged, Stop};
use super::rrt_connect::{rrt_connect, RrtOutcome, RrtSettings};
use super::status::PlanStatus;
use crate::budget::BudgetStop;
use crate::kinematics::JointVector;

/// Samples of one stretch the fallback repairs (capped by the budget's node limit).
pub const STRETCH_SAMPLES: usize = 20_000;
/// Samples of a stretch that may still be skipped (a later node may be easier to reach).
pub const SKIPPABLE_STRETCH_SAMPLES: usize = 1500;

/// RRT-Connect from `qa` to `qb` with at most `max_samples`; `stream` picks the seed's
/// sub-stream (one per stretch), counting its nodes and time in the report.
pub(crate) fn connect(
    ctx: &mut Ctx<'_>,
    qa: &JointVector,
    qb: &JointVector,
    stream: u64,
    max_samples: usize,
) -> RrtOutcome {
    let t = Instant::now();
    let settings = RrtSettings {
        seed: ctx
            .settings
            .fallback
            .seed
            .wrapping_mul(0x100_0000_01B3)
            .wrapping_add(stream),
        ..RrtSettings::default()
    };
    let budget = ctx.budget.with_max_nodes(max_samples);
    let out = rrt_connect(&mut ctx.validator, qa, qb, &settings, &budget);
    ctx.report.times.fallback += secs_since(t);
    ctx.report.nodes_generated += out.nodes;
    out
}

/// The whole motion as one joint-space stretch (no flange path, or planner "rrt_connect").
/// Running out of samples is `NodeLimit` when they are the caller's `max_nodes`, `NoPath`
/// when they are the fallback's own share ([`STRETCH_SAMPLES`]).
pub(crate) fn whole_motion(
    ctx: &mut Ctx<'_>,
    qs: &JointVector,
    qg: &JointVector,
    max_samples: usize,
    what_failed: &str,
) -> Staged<Vec<JointVector>> {
    let out = connect(ctx, qs, qg, 0, max_samples);
    let Some(path) = out.path else {
        let samples_are_the_budget = max_samples >= ctx.budget.max_nodes();
        let status = match out.stop {
            Some(BudgetStop::NodeLimit) if !samples_are_the_budget => PlanStatus::NoPath,
            Some(stop) => budget_status(stop),
            None => PlanStatus::NoPath,
        };
        return Err(Stop::new(status, what_failed));
    };
    ctx.report.fallback_stretches.push((0, path.len() - 1));
    Ok(path)
}
