//! Stage 1: start and goal to joint states, and the working clearance.
//!
//! Contact is the constraint, the clearance a preference (issue 11 item 3): an end state whose
//! links touch an obstacle or each other (signed distance ≤ 0 on the robot's geometry) is
//! refused, naming the pair; one closer than `clearance_m` is planned from/to. With `d_end`
//! the smaller of the start's and goal's obstacle distances, the working clearance is
//! `clearance_m` when `d_end ≥ clearance_m` (ends that keep the requested clearance never
//! lower it), else `½·d_end`: half, so the end states keep a positive slack that lets the
//! bisection certify the motions leaving and reaching them, and the path room to leave them.
//! (The suggested `min(clearance_m, ½·d_end)` would also lower it for ends between
//! `clearance_m` and twice that, which were valid before.) Self pairs do not enter `d_end`:
//! their clearance is 0 (contact) throughout. It is set here, once, on the validator every
//! later stage uses (follow/APF, fallback, smoothing, final validation).

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::problem::Endpoint;
use super::status::PlanStatus;
use crate::arm::StateFault;
use crate::kinematics::{check_isometry, check_joint_vector, JointVector, DOF};

/// Both endpoints as joint states (the goal's IK branch nearest the start), with the working
/// clearance set on `ctx.validator`.
pub(crate) fn endpoints(ctx: &mut Ctx<'_>) -> Staged<(JointVector, JointVector)> {
    let t = Instant::now();
    let (start, goal) = (ctx.problem.start, ctx.problem.goal);
    let requested = ctx.settings.validation.clearance_m;
    let resolved = endpoint(ctx, &start, None, true).and_then(|qs| {
        let qg = endpoint(ctx, &goal, Some(&qs), false)?;
        Ok((qs, qg))
    });
    ctx.validator.settings.clearance_m = requested;
    let resolved = resolved.and_then(|(qs, qg)| {
        working_clearance(ctx, &qs, &qg, requested)?;
        Ok((qs, qg))
    });
    ctx.report.times.ik += secs_since(t);
    resolved
}

/// Sets the working clearance from the end states' obstacle distances (see the module doc);
/// a state touching an obstacle (distance ≤ 0) is refused.
fn working_clearance(
    ctx: &mut Ctx<'_>,
    qs: &JointVector,
    qg: &JointVector,
    requested: f64,
) -> Staged<()> {
    let start = nearest_obstacle(ctx, qs);
    let goal = nearest_obstacle(ctx, qg);
    for (who, status, near) in [
        ("start", PlanStatus::StartInCollision, start),
        ("goal", PlanStatus::GoalInCollision, goal),
    ] {
        if let Some(f @ StateFault::Obstacle { distance_m, .. }) = near {
            if distance_m <= 0.0 {
                let q = if who == "start" { qs } else { qg };
                let why = ctx.describe(&f);
                return Err(Stop::fault(status, format!("{who} {q:?}: {why}"), f));
            }
        }
    }
    let distance = |f: &Option<StateFault>| match f {
        Some(StateFault::Obstacle { distance_m, .. }) => *distance_m,
        _ => f64::INFINITY,
    };
    let (who, near) = if distance(&goal) < distance(&start) {
        ("goal", goal)
    } else {
        ("start", start)
    };
    let d_end = distance(&near);
    let working = if d_end >= requested {
        requested
    } else {
        0.5 * d_end
    };
    ctx.validator.settings.clearance_m = working;
    ctx.report.clearance_m = working;
    if let (true, Some(f)) = (working < requested, near) {
        ctx.clearance_note = Some(format!(
            "clearance lowered from {:.1} mm to {:.1} mm (half the end states' least obstacle \
             distance, which is below it): the {who}'s {}",
            requested * 1e3,
            working * 1e3,
            ctx.describe(&f)
        ));
    }
    Ok(())
}

/// The link nearest an obstacle at `q`, as an obstacle fault carrying its signed distance
/// (exact below the requested clearance + the hull margin — on the meshes where the hulls are
/// nearer than the clearance —, a lower bound above it: at worst the working clearance comes
/// out lower than it needed to be); `None` without obstacles.
fn nearest_obstacle(ctx: &mut Ctx<'_>, q: &JointVector) -> Option<StateFault> {
    // The end's distance sets the working clearance: measured on the meshes wherever the
    // hulls are nearer than the clearance, never left at the hull's bound.
    ctx.validator.mesh_distances_exact = true;
    let c = ctx.validator.clearance(q);
    ctx.validator.mesh_distances_exact = false;
    let robot = ctx.problem.robot;
    let ci = (0..c.obstacle_slack.len())
        .min_by(|&a, &b| c.obstacle_slack[a].total_cmp(&c.obstacle_slack[b]))?;
    let distance_m = c.obstacle_slack[ci] + ctx.validator.settings.clearance_m;
    (distance_m.is_finite()).then(|| StateFault::Obstacle {
        link: robot.capsules[ci].link,
        capsule: ci,
        obstacle: c.nearest_obstacle[ci],
        distance_m,
    })
}

/// The first state of `candidates` that is valid at the requested clearance, else the first
/// free of contact (the validator judging contact only), else the last fault.
fn first_valid(
    ctx: &mut Ctx<'_>,
    candidates: &[JointVector],
) -> Result<JointVector, Option<StateFault>> {
    let requested = ctx.settings.validation.clearance_m;
    let v = &mut ctx.validator;
    v.settings.clearance_m = requested;
    if let Some(q) = candidates.iter().find(|q| v.state_fault(q).is_none()) {
        return Ok(*q);
    }
    v.settings.clearance_m = 0.0;
    let mut last = None;
    for q in candidates {
        match v.state_fault(q) {
            None => {
                v.settings.clearance_m = requested;
                return Ok(*q);
            }
            f => last = f,
        }
    }
    v.settings.clearance_m = requested;
    Err(last)
}

fn endpoint(
    ctx: &mut Ctx<'_>,
    e: &Endpoint,
    near: Option<&JointVector>,
    is_start: bool,
) -> Staged<JointVector> {
    let who = if is_start { "start" } else { "goal" };
    let (limits_status, collision_status) = if is_start {
        (PlanStatus::StartOutOfLimits, PlanStatus::StartInCollision)
    } else {
        (PlanStatus::GoalOutOfLimits, PlanStatus::GoalInCollision)
    };
    let robot = ctx.problem.robot;
    match e {
        Endpoint::Joints(q) => {
            check_joint_vector(who, q)?;
            match first_valid(ctx, std::slice::from_ref(q)) {
                Ok(q) => Ok(q),
                Err(None) => Err(Stop::new(collision_status, format!("{who} {q:?}: invalid"))),
                Err(Some(f)) => {
                    let status = match f {
                        StateFault::OutOfLimits { .. } => limits_status,
                        _ => collision_status,
                    };
                    Err(Stop::fault(
                        status,
                        format!("{who} {q:?}: {}", ctx.describe(&f)),
                        f,
                    ))
                }
            }
        }
        Endpoint::Pose(pose) => {
            check_isometry(who, pose)?;
            let sols = robot.chain.ik(pose, near)?;
            if sols.is_empty() {
                return Err(no_ik_solution(ctx, pose, is_start));
            }
            match first_valid(ctx, &sols) {
                Ok(q) => Ok(q),
                Err(last) => {
                    let why = last.map_or_else(|| "invalid".to_string(), |f| ctx.describe(&f));
                    let message = format!(
                        "every one of the {} IK solutions of the {who} pose is invalid: {why}",
                        sols.len()
                    );
                    Err(match last {
                        Some(f) => Stop::fault(collision_status, message, f),
                        None => Stop::new(collision_status, message),
                    })
                }
            }
        }
    }
}
/// `GoalUnreachable` when the goal is beyond the arm's reach from the shoulder, else
/// `IkNoSolution` (a start pose is never "unreachable": the start is where the arm is).
fn no_ik_solution(ctx: &Ctx<'_>, pose: &crate::math::Isometry3, is_start: bool) -> Stop {
    let who = if is_start { "start" } else { "goal" };
    let chain = &ctx.problem.robot.chain;
    let p = pose.translation.vector;
    let shoulder = chain.joint_frames(&[0.0; DOF])[2].translation.vector;
    let reach: f64 = chain.joints()[2..]
        .iter()
        .map(|j| j.origin.translation.vector.norm())
        .sum::<f64>()
        + chain.joint6_from_flange().translation.vector.norm();
    let unreachable = !is_start && (p - shoulder).norm() > reach;
    let status = if unreachable {
        PlanStatus::GoalUnreachable
    } else {
        PlanStatus::IkNoSolution
    };
    Stop::new(
        status,
        format!(
            "{who} pose at ({:.4}, {:.4}, {:.4}) m has no IK solution within the joint limits{}",
            p.x,
            p.y,
            p.z,
            if unreachable {
                " (beyond the arm's reach)"
            } else {
                ""
            }
        ),
    )
}
