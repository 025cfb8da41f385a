//! Stage 1: start and goal to valid joint states. Contact is invalid; closer than the
//! clearance is refused too, with the culprit named.

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::problem::Endpoint;
use super::status::PlanStatus;
use crate::kinematics::{check_isometry, check_joint_vector, JointVector, DOF};

/// Both endpoints as joint states (the goal's IK branch nearest the start).
pub(crate) fn endpoints(ctx: &mut Ctx<'_>) -> Staged<(JointVector, JointVector)> {
    let t = Instant::now();
    let (start, goal) = (ctx.problem.start, ctx.problem.goal);
    let resolved = endpoint(ctx, &start, None, true).and_then(|qs| {
        let qg = endpoint(ctx, &goal, Some(&qs), false)?;
        Ok((qs, qg))
    });
    ctx.report.times.ik += secs_since(t);
    resolved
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
    let v = &mut ctx.validator;
    match e {
        Endpoint::Joints(q) => {
            check_joint_vector(who, q)?;
            match v.state_fault(q) {
                None => Ok(*q),
                Some(f) => {
                    let status = match f {
                        crate::arm::StateFault::OutOfLimits { .. } => limits_status,
                        _ => collision_status,
                    };
                    Err(Stop::fault(
                        status,
                        format!("{who} {q:?}: {}", f.describe(robot)),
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
            let mut last = None;
            for q in &sols {
                match v.state_fault(q) {
                    None => return Ok(*q),
                    f => last = f,
                }
            }
            let why = last.map_or_else(|| "invalid".to_string(), |f| f.describe(robot));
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
