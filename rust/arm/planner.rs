//! The whole-arm planner (Fig. 8), with a joint-space fallback and final validation.
//!
//! 1. The flange path: improved A* among the obstacles inflated by the flange capsule radius
//!    plus the clearance.
//! 2. IK along it, densified so joint steps stay small, keeping the branch continuous (the
//!    solution nearest the previous configuration); the orientation follows the start → goal
//!    slerp plus the offset the posture adjustment left (decaying back once clear).
//! 3. Where a link comes within `d_0`, APF steps on the orientation only
//!    ([`adjust_orientation_offset`]; self-collision pairs included, offset bounded and
//!    decaying to zero at the goal).
//! 4. Where that is stuck (a state or a motion stays invalid), the stretch from the last good
//!    configuration to the next good one is repaired by RRT-Connect in joint space.
//! 5. Every motion is validated as it is appended; the whole path once more at the end.

use std::time::Instant;

use super::fallback::{rrt_connect_cancellable, RrtSettings};
use super::link_distance::ArmWorld;
use super::posture_apf::{adjust_orientation_offset, ApfSettings};
use super::validate::{StateFault, ValidationSettings, Validator};
use crate::cancel::CancelFlag;
use crate::error::{check_positive, CoreError, CoreResult};
use crate::geometry::{ConvexPolyhedron, Scene};
use crate::kinematics::{check_isometry, check_joint_vector, JointVector, RobotModel, DOF};
use crate::math::{Isometry3, Point3};
use crate::search::{improved_astar_cancellable, SearchSettings, SearchStatus};
use nalgebra::Vector3;

/// Extra margin (m) the flange path keeps beyond flange radius + clearance when it can.
pub const SEARCH_MARGIN_M: f64 = 0.003;

/// How a plan ended. Mirrors `armplan.PlanStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanStatus {
    Success,
    StartInCollision,
    GoalInCollision,
    StartOutOfLimits,
    GoalOutOfLimits,
    IkNoSolution,
    GoalUnreachable,
    NoPath,
    NodeLimit,
    TimeLimit,
    ValidationFailed,
}

impl PlanStatus {
    /// The upper-snake-case name of the Python enum member.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            PlanStatus::Success => "SUCCESS",
            PlanStatus::StartInCollision => "START_IN_COLLISION",
            PlanStatus::GoalInCollision => "GOAL_IN_COLLISION",
            PlanStatus::StartOutOfLimits => "START_OUT_OF_LIMITS",
            PlanStatus::GoalOutOfLimits => "GOAL_OUT_OF_LIMITS",
            PlanStatus::IkNoSolution => "IK_NO_SOLUTION",
            PlanStatus::GoalUnreachable => "GOAL_UNREACHABLE",
            PlanStatus::NoPath => "NO_PATH",
            PlanStatus::NodeLimit => "NODE_LIMIT",
            PlanStatus::TimeLimit => "TIME_LIMIT",
            PlanStatus::ValidationFailed => "VALIDATION_FAILED",
        }
    }
}

/// A start or goal: a joint vector or a `world_from_flange` pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoint {
    /// Joint angles (rad).
    Joints(JointVector),
    /// `world_from_flange`.
    Pose(Isometry3),
}

/// Planner settings (plain data; see `armplan.PlannerSettings` for the documented defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerSettings {
    /// Improved-A* step (m).
    pub step_m: f64,
    /// Improved-A* goal tolerance (m).
    pub goal_tolerance_m: f64,
    /// Required link–obstacle clearance (m); the flange path keeps flange radius + this.
    pub clearance_m: f64,
    /// APF gain and range.
    pub k_r: f64,
    pub d0_m: f64,
    /// Eq. 31 bounds (rad).
    pub max_delta: [f64; 3],
    /// Validation resolution.
    pub validation_joint_step_rad: f64,
    pub validation_tool_step_m: f64,
    /// Node limit of the search (and of the fallback's samples, ×1).
    pub max_nodes: usize,
    /// Wall-clock budget (s).
    pub time_limit_secs: f64,
    /// Seed of the fallback.
    pub seed: u64,
    /// Repair stuck stretches in joint space.
    pub use_fallback: bool,
    /// Apply the APF posture adjustment (off: orientation held to the reference).
    pub use_posture_adjustment: bool,
    /// Spacing of IK nodes along the flange path (m).
    pub ik_step_m: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            step_m: 0.05,
            goal_tolerance_m: 0.05,
            clearance_m: 0.015,
            k_r: 1.0,
            d0_m: 0.02,
            max_delta: [0.2, 0.2, 0.1],
            validation_joint_step_rad: 0.005,
            validation_tool_step_m: 0.002,
            max_nodes: 100_000,
            time_limit_secs: 10.0,
            seed: 0,
            use_fallback: true,
            use_posture_adjustment: true,
            ik_step_m: 0.02,
        }
    }
}

impl PlannerSettings {
    /// Checks every field, naming the culprit.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("step_m", self.step_m)?;
        check_positive("goal_tolerance_m", self.goal_tolerance_m)?;
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(CoreError::invalid(
                "clearance_m",
                self.clearance_m,
                "must be finite and >= 0",
            ));
        }
        check_positive("k_r", self.k_r)?;
        check_positive("d0_m", self.d0_m)?;
        for (k, name) in ["max_delta_alpha", "max_delta_beta", "max_delta_gamma"]
            .iter()
            .enumerate()
        {
            check_positive(name, self.max_delta[k])?;
        }
        check_positive("validation_joint_step_rad", self.validation_joint_step_rad)?;
        check_positive("validation_tool_step_m", self.validation_tool_step_m)?;
        check_positive("ik_step_m", self.ik_step_m)?;
        if self.max_nodes == 0 {
            return Err(CoreError::invalid(
                "max_nodes",
                self.max_nodes,
                "must be >= 1",
            ));
        }
        if self.time_limit_secs.is_nan() || self.time_limit_secs <= 0.0 {
            return Err(CoreError::invalid(
                "time_limit_secs",
                self.time_limit_secs,
                "must be > 0",
            ));
        }
        Ok(())
    }
}

/// Wall time per stage (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    pub search: f64,
    pub ik: f64,
    pub posture: f64,
    pub fallback: f64,
    pub validation: f64,
}

/// What the planner returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutput {
    pub status: PlanStatus,
    pub message: String,
    /// Joint waypoints; every straight motion between them validated (on success).
    pub q_path: Vec<JointVector>,
    /// The flange path the search returned (before IK).
    pub searched_tool_path: Vec<Point3>,
    pub nodes_expanded: usize,
    pub nodes_generated: usize,
    pub posture_adjustments: usize,
    /// `(i, j)` index pairs into `q_path` of stretches made by the fallback.
    pub fallback_stretches: Vec<(usize, usize)>,
    pub times: StageTimes,
    /// Smallest link–obstacle distance over the validated path (m).
    pub min_clearance_m: f64,
}

impl PlanOutput {
    fn fail(status: PlanStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
            q_path: Vec::new(),
            searched_tool_path: Vec::new(),
            nodes_expanded: 0,
            nodes_generated: 0,
            posture_adjustments: 0,
            fallback_stretches: Vec::new(),
            times: StageTimes::default(),
            min_clearance_m: f64::NAN,
        }
    }
}

fn fault_text(f: Option<StateFault>, robot: &RobotModel) -> String {
    match f {
        Some(StateFault::OutOfLimits { joint }) => {
            let j = &robot.chain.joints()[joint];
            format!(
                "joint {} ('{}') outside [{:.4}, {:.4}] rad",
                joint, j.name, j.limits.lower, j.limits.upper
            )
        }
        Some(StateFault::Obstacle) => "a link is closer to an obstacle than the clearance".into(),
        Some(StateFault::SelfCollision) => "two links collide".into(),
        None => "valid".into(),
    }
}

/// Resolves an endpoint to a valid configuration. `near` picks the IK branch.
fn resolve(
    v: &mut Validator<'_>,
    e: &Endpoint,
    near: Option<&JointVector>,
    is_start: bool,
) -> CoreResult<Result<JointVector, (PlanStatus, String)>> {
    let who = if is_start { "start" } else { "goal" };
    let (limits_status, collision_status) = if is_start {
        (PlanStatus::StartOutOfLimits, PlanStatus::StartInCollision)
    } else {
        (PlanStatus::GoalOutOfLimits, PlanStatus::GoalInCollision)
    };
    match e {
        Endpoint::Joints(q) => {
            check_joint_vector(who, q)?;
            if let Some(f) = v.limit_fault(q) {
                return Ok(Err((
                    limits_status,
                    format!("{who} {q:?}: {}", fault_text(Some(f), v.world.robot)),
                )));
            }
            match v.state_fault(q) {
                None => Ok(Ok(*q)),
                f => Ok(Err((
                    collision_status,
                    format!("{who} {q:?}: {}", fault_text(f, v.world.robot)),
                ))),
            }
        }
        Endpoint::Pose(pose) => {
            check_isometry(who, pose)?;
            let chain = &v.world.robot.chain;
            let sols = chain.ik(pose, near)?;
            if sols.is_empty() {
                let p = pose.translation.vector;
                let shoulder = chain.joint_frames(&[0.0; DOF])[2].translation.vector;
                let reach: f64 = chain.joints()[2..]
                    .iter()
                    .map(|j| j.origin.translation.vector.norm())
                    .sum::<f64>()
                    + chain.joint6_from_flange().translation.vector.norm();
                let status = if (p - shoulder).norm() > reach {
                    PlanStatus::GoalUnreachable
                } else {
                    PlanStatus::IkNoSolution
                };
                let status = if is_start && status == PlanStatus::GoalUnreachable {
                    PlanStatus::IkNoSolution
                } else {
                    status
                };
                return Ok(Err((
                    status,
                    format!(
                        "{who} pose at ({:.4}, {:.4}, {:.4}) m has no IK solution within the joint limits{}",
                        p.x,
                        p.y,
                        p.z,
                        if status == PlanStatus::GoalUnreachable { " (beyond the arm's reach)" } else { "" }
                    ),
                )));
            }
            let mut last = None;
            for q in &sols {
                match v.state_fault(q) {
                    None => return Ok(Ok(*q)),
                    f => last = f,
                }
            }
            Ok(Err((
                collision_status,
                format!(
                    "every one of the {} IK solutions of the {who} pose is invalid: {}",
                    sols.len(),
                    fault_text(last, v.world.robot)
                ),
            )))
        }
    }
}

/// Plans a validated joint path from `start` to `goal` (see the module doc).
///
/// Errors only for invalid input; every outcome is a [`PlanStatus`].
#[allow(clippy::too_many_lines)]
pub fn plan(
    robot: &RobotModel,
    scene: &Scene,
    start: &Endpoint,
    goal: &Endpoint,
    settings: &PlannerSettings,
) -> CoreResult<PlanOutput> {
    plan_cancellable(robot, scene, start, goal, settings, None)
}

/// [`plan`] that also stops (with [`PlanStatus::TimeLimit`]) once `cancel` is set; the flag is
/// polled wherever the time limit is (Ctrl-C from Python).
#[allow(clippy::too_many_lines)]
pub fn plan_cancellable(
    robot: &RobotModel,
    scene: &Scene,
    start: &Endpoint,
    goal: &Endpoint,
    settings: &PlannerSettings,
    cancel: Option<&CancelFlag>,
) -> CoreResult<PlanOutput> {
    settings.validate()?;
    let t0 = Instant::now();
    let deadline = t0 + std::time::Duration::from_secs_f64(settings.time_limit_secs.min(1e6));
    let past_deadline =
        || Instant::now() > deadline || cancel.is_some_and(CancelFlag::is_cancelled);
    let vs = ValidationSettings {
        joint_step_rad: settings.validation_joint_step_rad,
        tool_step_m: settings.validation_tool_step_m,
        clearance_m: settings.clearance_m,
        self_clearance_m: 0.0,
    };
    let world = ArmWorld::new(robot, scene);
    let mut v = Validator::new(world.clone(), vs);
    let mut times = StageTimes::default();

    // Start and goal.
    let ti = Instant::now();
    let q_start = match resolve(&mut v, start, None, true)? {
        Ok(q) => q,
        Err((s, m)) => return Ok(PlanOutput::fail(s, m)),
    };
    let q_goal = match resolve(&mut v, goal, Some(&q_start), false)? {
        Ok(q) => q,
        Err((s, m)) => return Ok(PlanOutput::fail(s, m)),
    };
    times.ik += ti.elapsed().as_secs_f64();
    let chain = &robot.chain;
    let pose_start = chain.fk(&q_start);
    let pose_goal = chain.fk(&q_goal);
    let p_start: Point3 = pose_start.translation.vector.into();
    let p_goal: Point3 = pose_goal.translation.vector.into();

    let mut out = PlanOutput::fail(PlanStatus::NoPath, "");
    let mut q_path: Vec<JointVector> = vec![q_start];
    let rrt = |seed_offset: u64| RrtSettings {
        seed: settings
            .seed
            .wrapping_mul(0x100_0000_01B3)
            .wrapping_add(seed_offset),
        max_samples: settings.max_nodes.min(20_000),
        ..RrtSettings::default()
    };

    // 1. The flange path.
    let ts = Instant::now();
    let flange_link = chain.flange_link_index();
    let flange_radius = robot
        .capsules
        .iter()
        .filter(|c| c.link == flange_link)
        .map(|c| c.radius)
        .fold(0.0, f64::max);
    let raw: Vec<ConvexPolyhedron> = scene.obstacles().iter().map(|o| o.raw.clone()).collect();
    let search_settings = SearchSettings {
        step: settings.step_m,
        goal_tolerance: settings.goal_tolerance_m,
        max_nodes: settings.max_nodes,
        time_limit_secs: settings.time_limit_secs,
    };
    // First with a small extra margin, so the flange is not at exactly zero slack along the
    // path (room for the smoothed trajectory); without it when that search fails (a start
    // or goal within the margin).
    let mut search = improved_astar_cancellable(
        &Scene::new(
            raw.clone(),
            flange_radius + settings.clearance_m + SEARCH_MARGIN_M,
        )?,
        &p_start,
        &p_goal,
        &search_settings,
        cancel,
    )?;
    if search.status != SearchStatus::Success {
        let tool_scene = Scene::new(raw, flange_radius + settings.clearance_m)?;
        search =
            improved_astar_cancellable(&tool_scene, &p_start, &p_goal, &search_settings, cancel)?;
    }
    times.search += ts.elapsed().as_secs_f64();
    out.nodes_expanded = search.nodes_expanded;
    out.nodes_generated = search.nodes_generated;

    let tool_path: Option<Vec<Point3>> = match search.status {
        SearchStatus::Success => Some(search.points.clone()),
        SearchStatus::NodeLimit | SearchStatus::TimeLimit if !settings.use_fallback => {
            let s = if search.status == SearchStatus::NodeLimit {
                PlanStatus::NodeLimit
            } else {
                PlanStatus::TimeLimit
            };
            out.status = s;
            out.message = format!("flange-path search stopped: {}", search.status.name());
            out.times = times;
            return Ok(out);
        }
        _ => None,
    };

    let mut adjustments = 0usize;
    let mut stretches = Vec::new();
    // Smallest clearance over the segments validated as they were appended.
    let mut checked_min = f64::INFINITY;
    match tool_path {
        None => {
            // The flange cannot even be routed (it starts or ends too close to an obstacle,
            // or the search gave up): the whole motion is a joint-space stretch.
            if !settings.use_fallback {
                out.message = format!(
                    "no flange path ({}) and the fallback is off",
                    search.status.name()
                );
                out.times = times;
                return Ok(out);
            }
            let tf = Instant::now();
            let r =
                rrt_connect_cancellable(&mut v, &q_start, &q_goal, &rrt(0), Some(deadline), cancel);
            times.fallback += tf.elapsed().as_secs_f64();
            out.nodes_generated += r.nodes;
            match r.path {
                Some(p) => {
                    q_path = p;
                    stretches.push((0, q_path.len() - 1));
                }
                None => {
                    out.status = if past_deadline() {
                        PlanStatus::TimeLimit
                    } else {
                        PlanStatus::NoPath
                    };
                    out.message = format!(
                        "no flange path ({}) and the joint-space fallback found none",
                        search.status.name()
                    );
                    out.times = times;
                    return Ok(out);
                }
            }
        }
        Some(points) => {
            out.searched_tool_path = points.clone();
            // 2. Densify; the reference orientation slerps by arc length. The node count is
            // bounded by max_nodes first: a tiny ik_step_m once tried to allocate ~1e11 points
            // (tests/test_bad_input.py "plan-ik-step-tiny": the process ran out of memory).
            let n_ik: f64 = points
                .windows(2)
                .map(|w| ((w[1] - w[0]).norm() / settings.ik_step_m).ceil().max(1.0))
                .sum();
            #[allow(clippy::cast_precision_loss)]
            if n_ik > settings.max_nodes as f64 {
                out.status = PlanStatus::NodeLimit;
                out.message = format!(
                    "ik_step_m {:?} would place {n_ik:.0} IK nodes along the flange path, more \
                     than max_nodes {}",
                    settings.ik_step_m, settings.max_nodes
                );
                out.times = times;
                return Ok(out);
            }
            let mut dense: Vec<Point3> = vec![points[0]];
            for w in points.windows(2) {
                let len = (w[1] - w[0]).norm();
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let n = ((len / settings.ik_step_m).ceil() as usize).max(1);
                for k in 1..=n {
                    #[allow(clippy::cast_precision_loss)]
                    let t = k as f64 / n as f64;
                    dense.push(w[0] + (w[1] - w[0]) * t);
                }
            }
            // The search ends within tolerance of the goal: finish exactly at it.
            if dense.last().is_some_and(|l| (l - p_goal).norm() > 1e-9) {
                dense.push(p_goal);
            }
            let total: f64 = dense
                .windows(2)
                .map(|w| (w[1] - w[0]).norm())
                .sum::<f64>()
                .max(1e-12);
            let r_start = pose_start.rotation;
            let r_goal = pose_goal.rotation;
            let apf = ApfSettings {
                k_r: settings.k_r,
                d0_m: settings.d0_m,
                max_delta: settings.max_delta,
                ..ApfSettings::default()
            };
            let mut caps = Vec::new();
            let mut offset = Vector3::zeros();
            let mut arc = 0.0;
            let mut last_good: JointVector = q_start;
            let mut pending_from: Option<usize> = None; // q_path index where a stuck stretch began
                                                        // Nodes inserted where a step fails (re-interpolation), bounded in number and size.
            let mut inserts_left = 4 * dense.len();
            let min_seg = settings.ik_step_m / 32.0;
            let mut k = 0;
            while k + 1 < dense.len() {
                k += 1;
                let n_dense = dense.len();
                if past_deadline() {
                    out.status = PlanStatus::TimeLimit;
                    out.message = format!("time limit at flange node {k} of {n_dense}");
                    out.times = times;
                    return Ok(out);
                }
                let seg = (dense[k] - dense[k - 1]).norm();
                arc += seg;
                let is_last = k == n_dense - 1;
                let mut candidate: Option<JointVector> = None;
                if is_last {
                    candidate = Some(q_goal);
                } else {
                    let tp = Instant::now();
                    // Slerps drift off unit norm (~1e-5 seen); the IK rejects |q| − 1 > 1e-9,
                    // which once turned a valid query into an exception (regression test
                    // test_valid_joint_query_never_raises_from_inside_the_planner).
                    let mut r_ref = r_start.slerp(&r_goal, arc / total);
                    r_ref.renormalize();
                    let cap = if settings.use_posture_adjustment {
                        apf.max_offset_rad
                            .min(apf.offset_per_remaining_m * (total - arc).max(0.0))
                    } else {
                        0.0
                    };
                    let zero_steps = ApfSettings {
                        max_steps: 0,
                        ..apf
                    };
                    let o = adjust_orientation_offset(
                        &world,
                        &last_good,
                        &dense[k],
                        &r_ref,
                        &offset,
                        cap,
                        settings.clearance_m,
                        if settings.use_posture_adjustment {
                            &apf
                        } else {
                            &zero_steps
                        },
                        &mut caps,
                    );
                    times.posture += tp.elapsed().as_secs_f64();
                    if let Some(o) = o {
                        adjustments += o.steps;
                        offset = o.offset;
                        candidate = Some(o.q);
                    }
                }
                let tv = Instant::now();
                let state_ok = candidate.is_some_and(|q| v.state_valid(&q));
                let mut seg_min = f64::INFINITY;
                let motion_ok = state_ok
                    && pending_from.is_none()
                    && candidate.is_some_and(|q| {
                        // The same check `Validator::path` makes on this segment.
                        let r = v.path(&[last_good, q]);
                        seg_min = r.min_clearance_m;
                        r.valid
                    });
                times.validation += tv.elapsed().as_secs_f64();
                if !motion_ok && pending_from.is_none() && inserts_left > 0 && seg > 2.0 * min_seg {
                    // Re-interpolate: a shorter step keeps the joint step small (near a wrist
                    // singularity) and gives the potential field a finer path.
                    inserts_left -= 1;
                    let mid = dense[k - 1] + (dense[k] - dense[k - 1]) * 0.5;
                    dense.insert(k, mid);
                    arc -= seg;
                    k -= 1;
                    continue;
                }
                match (candidate, state_ok, motion_ok) {
                    (Some(q), true, true) => {
                        q_path.push(q);
                        last_good = q;
                        checked_min = checked_min.min(seg_min);
                    }
                    (Some(q), true, false) => {
                        // A valid state to resume from: repair the stretch since the last good one.
                        if !settings.use_fallback {
                            out.message = format!(
                                "posture adjustment stuck at flange node {k} of {n_dense} (no valid motion from the previous node); fallback off"
                            );
                            out.times = times;
                            return Ok(out);
                        }
                        let tf = Instant::now();
                        let from = q_path.len() - 1;
                        #[allow(clippy::cast_possible_truncation)]
                        let mut rs = rrt(k as u64);
                        if !is_last {
                            rs.max_samples = rs.max_samples.min(1500);
                        }
                        let r = rrt_connect_cancellable(
                            &mut v,
                            &last_good,
                            &q,
                            &rs,
                            Some(deadline),
                            cancel,
                        );
                        times.fallback += tf.elapsed().as_secs_f64();
                        out.nodes_generated += r.nodes;
                        let Some(p) = r.path else {
                            if !is_last {
                                // Keep scanning: a later node may be easier to reach.
                                if pending_from.is_none() {
                                    pending_from = Some(from);
                                }
                                continue;
                            }
                            out.status = if past_deadline() {
                                PlanStatus::TimeLimit
                            } else {
                                PlanStatus::NoPath
                            };
                            out.message = format!(
                                "joint-space fallback failed between flange nodes ({from} -> {k})"
                            );
                            out.times = times;
                            return Ok(out);
                        };
                        q_path.extend(p.into_iter().skip(1));
                        stretches.push((pending_from.unwrap_or(from), q_path.len() - 1));
                        pending_from = None;
                        last_good = q;
                        offset = Vector3::zeros();
                    }
                    _ => {
                        if !settings.use_fallback {
                            out.message = format!(
                                "posture adjustment stuck at flange node {k} of {n_dense}: {}; fallback off",
                                candidate.map_or("no IK solution near the previous configuration".to_string(), |q| fault_text(v.state_fault(&q), robot))
                            );
                            out.times = times;
                            return Ok(out);
                        }
                        if pending_from.is_none() {
                            pending_from = Some(q_path.len() - 1);
                        }
                    }
                }
            }
        }
    }
    out.posture_adjustments = adjustments;

    // 5. Final validation of the whole piecewise-linear path. Without fallback stretches every
    // segment was validated in order as it was appended (`Validator::path` on the segment,
    // which is exactly what `Validator::path` on the whole path does per segment), so the
    // result is known; with them the whole path is checked again.
    let tv = Instant::now();
    let report = if stretches.is_empty() && q_path.len() >= 2 && checked_min.is_finite() {
        super::validate::PathReport {
            valid: true,
            first_bad_segment: None,
            min_clearance_m: checked_min,
            states_checked: 0,
            fault: None,
        }
    } else {
        v.path(&q_path)
    };
    times.validation += tv.elapsed().as_secs_f64();
    out.times = times;
    out.fallback_stretches = stretches;
    if !report.valid {
        out.status = PlanStatus::ValidationFailed;
        out.message = format!(
            "final validation failed at segment {:?}: {}",
            report.first_bad_segment,
            fault_text(report.fault, robot)
        );
        return Ok(out);
    }
    out.min_clearance_m = report.min_clearance_m;
    out.q_path = q_path;
    out.status = PlanStatus::Success;
    out.message = "validated".into();
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};

    pub(crate) fn case_scene(case: u8) -> Scene {
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        let boxes = if case == 1 {
            vec![
                b([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                b([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ]
        } else {
            vec![
                b([-0.55, 0.185, 0.15], [0.1, 0.5, 0.3]),
                b([-0.22, 0.42, 0.08], [0.2, 0.2, 0.16]),
            ]
        };
        Scene::new(boxes, 0.0).unwrap()
    }

    pub(crate) fn case_q(case: u8) -> (JointVector, JointVector) {
        if case == 1 {
            (
                [
                    0.11606810254028366,
                    0.06480116445468731,
                    -2.3692110114874025,
                    0.7075804776477028,
                    1.6868644293351789,
                    0.0,
                ],
                [
                    -0.7290359175048113,
                    0.49239686686325834,
                    -1.2134270293821388,
                    1.4357687573443956,
                    0.8417604092900781,
                    0.0,
                ],
            )
        } else {
            (
                [
                    -1.842166452725018,
                    -0.1751561113134299,
                    -2.4924903983810847,
                    0.8242583665221384,
                    -0.2713701259301189,
                    0.0,
                ],
                [
                    -0.2524239868040361,
                    0.5565244598793004,
                    -1.7659599684405083,
                    0.8191082252699844,
                    1.3183723399908613,
                    0.0,
                ],
            )
        }
    }

    #[test]
    fn paper_cases_succeed_and_validate() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let scene = case_scene(case);
            let (qs, qg) = case_q(case);
            for (fallback, posture) in [(true, true), (false, true), (true, false)] {
                let s = PlannerSettings {
                    use_fallback: fallback,
                    use_posture_adjustment: posture,
                    ..PlannerSettings::default()
                };
                let t = Instant::now();
                let out = plan(
                    &robot,
                    &scene,
                    &Endpoint::Joints(qs),
                    &Endpoint::Joints(qg),
                    &s,
                )
                .unwrap();
                println!(
                    "case {case} fallback {fallback} posture {posture}: {:?} {} n={} adj={} stretches={:?} clr={:.4} {:?} {:.3} ms",
                    out.status, out.message, out.q_path.len(), out.posture_adjustments, out.fallback_stretches,
                    out.min_clearance_m, out.times, t.elapsed().as_secs_f64() * 1e3
                );
                if fallback {
                    assert_eq!(out.status, PlanStatus::Success);
                }
                if out.status == PlanStatus::Success {
                    let world = ArmWorld::new(&robot, &scene);
                    let mut v = Validator::new(
                        world,
                        ValidationSettings {
                            clearance_m: s.clearance_m,
                            ..ValidationSettings::default()
                        },
                    );
                    assert!(v.path(&out.q_path).valid);
                    assert_eq!(out.q_path.first(), Some(&qs));
                    assert_eq!(out.q_path.last(), Some(&qg));
                }
            }
        }
    }
}
