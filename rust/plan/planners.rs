//! The planner interface: every planner turns a [`Problem`] into a [`PlanReport`] through the
//! same stages — resolve, its own motion stage, smooth, finish (validation) — so they are
//! interchangeable (one enum and one table, as in VAMP's `planner.hh`).

use std::time::Instant;

use super::context::{budget_status, secs_since, Ctx, Staged, Stop};
use super::fallback::whole_motion;
use super::flange_path::flange_path;
use super::follow::follow;
use super::jia_astar::jia_astar;
use super::problem::Problem;
use super::report::PlanReport;
use super::settings::PlannerSettings;
use super::status::PlanStatus;
use super::{finish, resolve, smooth};
use crate::budget::Budget;
use crate::error::{CoreError, CoreResult};
use crate::kinematics::JointVector;
use crate::math::Point3;

/// Which planner runs the motion stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// The paper's Fig. 8: flange path by improved A*, IK + APF posture adjustment, RRT-Connect
    /// where the field is stuck.
    Apf,
    /// Plain joint-space RRT-Connect (seeded) with shortcutting.
    RrtConnect,
    /// Jia's joint-space A* on a lattice (§4.2).
    JiaAstar,
}

/// Every planner with the name Python selects it by.
pub const PLANNERS: [(PlannerKind, &str); 3] = [
    (PlannerKind::Apf, "apf"),
    (PlannerKind::RrtConnect, "rrt_connect"),
    (PlannerKind::JiaAstar, "jia_astar"),
];

impl PlannerKind {
    /// The name in [`PLANNERS`].
    #[must_use]
    pub fn name(self) -> &'static str {
        PLANNERS
            .iter()
            .find(|(k, _)| *k == self)
            .map_or("apf", |(_, n)| n)
    }

    /// The planner called `name`; an error listing the names otherwise.
    pub fn from_name(name: &str) -> CoreResult<Self> {
        PLANNERS
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(k, _)| *k)
            .ok_or_else(|| {
                CoreError::invalid(
                    "planner",
                    name,
                    "must be one of 'apf', 'rrt_connect', 'jia_astar'",
                )
            })
    }

    /// The motion stage of this planner, between two valid joint states.
    fn motion(
        self,
        ctx: &mut Ctx<'_>,
        qs: &JointVector,
        qg: &JointVector,
    ) -> Staged<Vec<JointVector>> {
        match self {
            PlannerKind::Apf => apf_motion(ctx, qs, qg),
            PlannerKind::RrtConnect => {
                whole_motion(ctx, qs, qg, "joint-space RRT-Connect found no path")
            }
            PlannerKind::JiaAstar => jia_motion(ctx, qs, qg),
        }
    }
}

/// Plans `problem` with `planner` within `budget`.
///
/// Errors only for invalid input (settings, endpoints); every outcome is a [`PlanStatus`] in
/// the report, with the per-stage times and counters gathered so far.
pub fn plan(
    problem: &Problem<'_>,
    settings: &PlannerSettings,
    planner: PlannerKind,
    budget: &Budget,
) -> CoreResult<PlanReport> {
    settings.validate()?;
    let mut ctx = Ctx::new(*problem, settings, budget);
    ctx.validator.world.allowed.check_names()?;
    ctx.report.allowed_contacts = ctx.validator.world.allowed.named.clone();
    let outcome = run_stages(&mut ctx, planner);
    ctx.report.states_checked = ctx.validator.states_checked;
    match outcome {
        Ok(()) => Ok(ctx.report),
        Err(Stop::Invalid(e)) => Err(e),
        Err(Stop::Outcome {
            status,
            message,
            fault,
        }) => {
            let mut report = ctx.report;
            report.status = status;
            report.message = message;
            report.fault = fault;
            report.q_path.clear();
            report.trajectory.clear();
            report.trajectory_s.clear();
            report.min_clearance_m = f64::NAN;
            Ok(report)
        }
    }
}

/// The stages in order. The budget is read between them too, so a motion stage that ends
/// just inside the time limit (or a cancel that arrives during one) does not buy the later
/// stages unlimited time: a spent budget ends the plan with its status, never a late success.
fn run_stages(ctx: &mut Ctx<'_>, planner: PlannerKind) -> Staged<()> {
    let (qs, qg) = resolve::endpoints(ctx)?;
    let q_path = planner.motion(ctx, &qs, &qg)?;
    ctx.check_time(|| "spent before the final validation".into())?;
    finish::finish(ctx, q_path)?;
    ctx.check_time(|| "spent before smoothing".into())?;
    smooth::smooth(ctx)?;
    ctx.report.fill_tool_paths(&ctx.problem.robot.chain);
    Ok(())
}

fn apf_motion(ctx: &mut Ctx<'_>, qs: &JointVector, qg: &JointVector) -> Staged<Vec<JointVector>> {
    let chain = &ctx.problem.robot.chain;
    let p_start: Point3 = chain.fk(qs).translation.vector.into();
    let p_goal: Point3 = chain.fk(qg).translation.vector.into();
    match flange_path(ctx, &p_start, &p_goal)? {
        Some(points) => follow(ctx, qs, qg, &points),
        None => {
            // The flange cannot even be routed (it starts or ends too close to an obstacle, or
            // the search gave up): the whole motion is a joint-space stretch.
            let what = "no flange path and the joint-space fallback found none";
            whole_motion(ctx, qs, qg, what)
        }
    }
}

fn jia_motion(ctx: &mut Ctx<'_>, qs: &JointVector, qg: &JointVector) -> Staged<Vec<JointVector>> {
    let t = Instant::now();
    let step = ctx.settings.jia.step_rad;
    let out = jia_astar(&mut ctx.validator, qs, qg, step, ctx.budget);
    ctx.report.times.search += secs_since(t);
    let out = out?;
    ctx.report.nodes_expanded = out.nodes_expanded;
    ctx.report.nodes_generated = out.nodes_generated;
    match out.q_path {
        Some(path) => Ok(path),
        None => {
            let status = out.stop.map_or(PlanStatus::NoPath, budget_status);
            Err(Stop::new(
                status,
                format!("Jia joint-space A*: {}", status.name()),
            ))
        }
    }
}
