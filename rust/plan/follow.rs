//! Stage 3 of "apf": IK along the flange path, densified so joint steps stay small, keeping
//! the branch continuous (the solution nearest the previous configuration); the orientation
//! follows the start → goal slerp plus the offset the posture adjustment left (decaying back
//! once clear). Where a link comes within `d0`, APF steps act on the orientation only
//! ([`adjust_orientation_offset`]). Where that is stuck (a state or a motion stays invalid),
//! the stretch from the last good configuration to the next good one goes to the fallback;
//! when that local repair fails, or no good state comes within [`MAX_STUCK_NODES`], the rest
//! of the motion is the fallback's ([`rest_of_motion`]). Every motion is validated as it is
//! appended.

use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};

use super::context::{secs_since, Ctx, Staged, Stop};
use super::fallback::{local_repair, rest_of_motion};
use super::status::PlanStatus;
use crate::arm::posture_apf::{adjust_orientation_offset, ApfSettings};
use crate::kinematics::{JointVector, WorldCapsule};
use crate::math::Point3;

/// Flange nodes without a valid state after which the walk stops and hands the rest of the
/// motion to the fallback (at the default 2 cm IK step: 20 cm of flange path).
pub const MAX_STUCK_NODES: usize = 10;

/// The joint path along the flange path `points` from `qs` to `qg`.
pub(crate) fn follow(
    ctx: &mut Ctx<'_>,
    qs: &JointVector,
    qg: &JointVector,
    points: &[Point3],
) -> Staged<Vec<JointVector>> {
    let p_goal: Point3 = ctx.problem.robot.chain.fk(qg).translation.vector.into();
    let dense = densify(ctx, points, &p_goal)?;
    let mut f = Follow::new(ctx, qs, qg, dense);
    ctx.validated_motions.clear();
    let mut k = 0;
    while k + 1 < f.dense.len() {
        k += 1;
        let n_dense = f.dense.len();
        ctx.check_time(|| format!("at flange node {k} of {n_dense}"))?;
        let seg = (f.dense[k] - f.dense[k - 1]).norm();
        f.arc += seg;
        let is_last = k == n_dense - 1;
        let candidate = if is_last {
            Some(*qg)
        } else {
            f.candidate(ctx, k)
        };
        let (state_ok, motion_ok, seg_min) = f.check(ctx, candidate.as_ref());
        if !motion_ok && f.pending_from.is_none() && f.inserts_left > 0 && seg > 2.0 * f.min_seg {
            // Re-interpolate: a shorter step keeps the joint step small (near a wrist
            // singularity) and gives the potential field a finer path.
            f.inserts_left -= 1;
            let mid = f.dense[k - 1] + (f.dense[k] - f.dense[k - 1]) * 0.5;
            f.dense.insert(k, mid);
            f.arc -= seg;
            k -= 1;
            continue;
        }
        let done = match (candidate, state_ok, motion_ok) {
            (Some(q), true, true) => {
                f.q_path.push(q);
                ctx.validated_motions.push(Some(seg_min));
                f.last_good = q;
                f.stuck_nodes = 0;
                None
            }
            (Some(q), true, false) => f.repair(ctx, &q, k, is_last)?,
            _ => f.stuck(ctx, candidate.as_ref(), k)?,
        };
        if let Some(path) = done {
            return Ok(path);
        }
    }
    Ok(f.q_path)
}

/// The flange path cut into steps of at most `ik_step_m`, ending exactly at the goal. The
/// node count is bounded by `max_nodes` first: a tiny `ik_step_m` once tried to allocate
/// ~1e11 points (tests/test_bad_input.py "plan-ik-step-tiny": the process ran out of memory).
fn densify(ctx: &Ctx<'_>, points: &[Point3], p_goal: &Point3) -> Staged<Vec<Point3>> {
    let ik_step_m = ctx.settings.posture.ik_step_m;
    let n_ik: f64 = points
        .windows(2)
        .map(|w| ((w[1] - w[0]).norm() / ik_step_m).ceil().max(1.0))
        .sum();
    let max_nodes = ctx.budget.max_nodes();
    #[allow(clippy::cast_precision_loss)]
    if n_ik > max_nodes as f64 {
        return Err(Stop::new(
            PlanStatus::NodeLimit,
            format!(
                "ik_step_m {ik_step_m:?} would place {n_ik:.0} IK nodes along the flange path, \
                 more than max_nodes {max_nodes}"
            ),
        ));
    }
    let mut dense: Vec<Point3> = points.first().copied().into_iter().collect();
    for w in points.windows(2) {
        let len = (w[1] - w[0]).norm();
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = ((len / ik_step_m).ceil() as usize).max(1);
        for k in 1..=n {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f64 / n as f64;
            dense.push(w[0] + (w[1] - w[0]) * t);
        }
    }
    // The search ends within tolerance of the goal: finish exactly at it. A goal at the start
    // position (a pure reorientation) still gets its one step.
    if dense.len() < 2 || dense.last().is_some_and(|l| (l - p_goal).norm() > 1e-9) {
        dense.push(*p_goal);
    }
    Ok(dense)
}

/// The state of the walk along the dense flange path.
struct Follow {
    dense: Vec<Point3>,
    /// Arc length of `dense` and how far along it the walk is (m).
    total: f64,
    arc: f64,
    r_start: UnitQuaternion<f64>,
    r_goal: UnitQuaternion<f64>,
    /// Orientation offset the posture adjustment carries from node to node.
    offset: Vector3<f64>,
    apf: ApfSettings,
    caps: Vec<WorldCapsule>,
    q_path: Vec<JointVector>,
    last_good: JointVector,
    /// `q_path` index where a stuck stretch began.
    pending_from: Option<usize>,
    /// Consecutive flange nodes without a valid state.
    stuck_nodes: usize,
    qg: JointVector,
    /// Nodes inserted where a step fails (re-interpolation), bounded in number and size.
    inserts_left: usize,
    min_seg: f64,
}

impl Follow {
    fn new(ctx: &Ctx<'_>, qs: &JointVector, qg: &JointVector, dense: Vec<Point3>) -> Self {
        let chain = &ctx.problem.robot.chain;
        let total = dense
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum::<f64>()
            .max(1e-12);
        let p = &ctx.settings.posture;
        Self {
            inserts_left: 4 * dense.len(),
            dense,
            total,
            arc: 0.0,
            r_start: chain.fk(qs).rotation,
            r_goal: chain.fk(qg).rotation,
            offset: Vector3::zeros(),
            apf: ApfSettings {
                k_r: p.k_r,
                d0_m: p.d0_m,
                max_delta: p.max_delta(),
                max_steps: if p.enabled {
                    ApfSettings::default().max_steps
                } else {
                    0
                },
                on_hulls: p.on_hulls,
                ..ApfSettings::default()
            },
            caps: Vec::new(),
            q_path: vec![*qs],
            last_good: *qs,
            pending_from: None,
            stuck_nodes: 0,
            qg: *qg,
            min_seg: p.ik_step_m / 32.0,
        }
    }

    /// IK at node `k` with the posture adjustment; `None` when no IK solution is near.
    fn candidate(&mut self, ctx: &mut Ctx<'_>, k: usize) -> Option<JointVector> {
        let t = Instant::now();
        // Slerps drift off unit norm (~1e-5 seen); the IK rejects |q| − 1 > 1e-9, which once
        // turned a valid query into an exception (regression test
        // test_valid_joint_query_never_raises_from_inside_the_planner).
        let mut r_ref = self.r_start.slerp(&self.r_goal, self.arc / self.total);
        r_ref.renormalize();
        let cap = if ctx.settings.posture.enabled {
            self.apf
                .max_offset_rad
                .min(self.apf.offset_per_remaining_m * (self.total - self.arc).max(0.0))
        } else {
            0.0
        };
        let o = adjust_orientation_offset(
            &ctx.validator.world,
            &self.last_good,
            &self.dense[k],
            &r_ref,
            &self.offset,
            cap,
            ctx.clearance_m(),
            &self.apf,
            &mut self.caps,
        );
        ctx.report.times.posture += secs_since(t);
        let o = o?;
        ctx.report.posture_adjustments += o.steps;
        self.offset = o.offset;
        Some(o.q)
    }

    /// (state valid, motion from the last good state valid, that motion's clearance).
    ///
    /// The motion check validates its end state too, so the state is checked on its own only
    /// when the motion is not checked or fails (one clearance evaluation per node saved).
    fn check(&self, ctx: &mut Ctx<'_>, candidate: Option<&JointVector>) -> (bool, bool, f64) {
        let t = Instant::now();
        let v = &mut ctx.validator;
        let out = match candidate {
            None => (false, false, f64::INFINITY),
            Some(q) => {
                // The same check `Validator::path` makes on this segment.
                let motion = self
                    .pending_from
                    .is_none()
                    .then(|| v.path(&[self.last_good, *q]))
                    .filter(|r| r.valid);
                match motion {
                    Some(r) => (true, true, r.min_clearance_m),
                    None => (v.state_valid(q), false, f64::INFINITY),
                }
            }
        };
        ctx.report.times.validation += secs_since(t);
        out
    }

    /// A valid state `q` to resume from: repair the stretch since the last good one, or
    /// (`Some`) the whole path when the rest of the motion went to the fallback.
    fn repair(
        &mut self,
        ctx: &mut Ctx<'_>,
        q: &JointVector,
        k: usize,
        is_last: bool,
    ) -> Staged<Option<Vec<JointVector>>> {
        let n_dense = self.dense.len();
        if !ctx.settings.fallback.enabled {
            return Err(Stop::new(
                PlanStatus::NoPath,
                format!(
                    "posture adjustment stuck at flange node {k} of {n_dense} (no valid motion \
                     from the previous node); fallback off"
                ),
            ));
        }
        if is_last {
            return self.rest(ctx, k).map(Some);
        }
        let from = self.q_path.len() - 1;
        let Some(p) = local_repair(ctx, &self.last_good, q, k as u64) else {
            ctx.check_time(|| format!("repairing the stretch to flange node {k} of {n_dense}"))?;
            return self.rest(ctx, k).map(Some);
        };
        self.q_path.extend(p.into_iter().skip(1));
        let begin = self.pending_from.take().unwrap_or(from);
        ctx.report
            .fallback_stretches
            .push((begin, self.q_path.len() - 1));
        self.last_good = *q;
        self.stuck_nodes = 0;
        self.offset = Vector3::zeros();
        Ok(None)
    }

    /// The path so far, then the fallback's motion from it to the goal.
    fn rest(&mut self, ctx: &mut Ctx<'_>, k: usize) -> Staged<Vec<JointVector>> {
        let n_dense = self.dense.len();
        let what = format!(
            "posture adjustment stuck at flange node {k} of {n_dense}; the joint-space \
             fallback found no path from there to the goal"
        );
        rest_of_motion(ctx, &self.q_path, &self.qg, &what)
    }

    /// No valid state at node `k`: a stretch begins here (or planning ends, fallback off; or
    /// the rest of the motion goes to the fallback after [`MAX_STUCK_NODES`]).
    fn stuck(
        &mut self,
        ctx: &mut Ctx<'_>,
        candidate: Option<&JointVector>,
        k: usize,
    ) -> Staged<Option<Vec<JointVector>>> {
        if !ctx.settings.fallback.enabled {
            let n_dense = self.dense.len();
            let fault = candidate.and_then(|q| ctx.validator.state_fault(q));
            let why = fault.map_or_else(
                || "no IK solution near the previous configuration".to_string(),
                |f| ctx.describe(&f),
            );
            let message = format!(
                "posture adjustment stuck at flange node {k} of {n_dense}: {why}; fallback off"
            );
            return Err(match fault {
                Some(f) => Stop::fault(PlanStatus::NoPath, message, f),
                None => Stop::new(PlanStatus::NoPath, message),
            });
        }
        self.pending_from.get_or_insert(self.q_path.len() - 1);
        self.stuck_nodes += 1;
        if self.stuck_nodes > MAX_STUCK_NODES {
            return self.rest(ctx, k).map(Some);
        }
        Ok(None)
    }
}
