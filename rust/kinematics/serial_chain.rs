//! A 6R serial chain read from a URDF: forward kinematics, link frames and Jacobians.
//!
//! The chain is stored as six joint origins (`parent_from_joint`, fixed joints already folded
//! in), six unit axes in the joint frames and a fixed tail `joint6_from_flange`. FK is then a
//! product of 6 origins and 6 axis rotations, with no allocation.

use nalgebra::{Matrix3x6, Matrix4, Matrix6, Unit, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::ik_analytic::{same_wrapped, BranchVisitor, UrFamily};
use super::ik_numeric::{self, NumericIkSettings};
use crate::error::{CoreError, CoreResult};
use crate::math::{Isometry3, Point3, Rotation3, Vector3};

/// Number of actuated joints of every chain this module handles.
pub const DOF: usize = 6;

/// A joint configuration: URDF joint order, radians.
pub type JointVector = [f64; DOF];

/// Position, velocity and acceleration limits of one revolute joint (rad, rad/s, rad/s²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lowest position (rad); `-inf` for a continuous joint.
    pub lower: f64,
    /// Highest position (rad); `+inf` for a continuous joint.
    pub upper: f64,
    /// Largest speed (rad/s) as the URDF states it (may be 0 when the file leaves it out).
    pub velocity: f64,
    /// Largest acceleration (rad/s²), when the URDF gives one (URDF ≥ 1.2).
    pub acceleration: Option<f64>,
}

/// One revolute joint of the chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainJoint {
    /// The URDF joint name.
    pub name: String,
    /// `parent_from_joint` at q = 0, with any fixed joints before it folded in.
    pub origin: Isometry3,
    /// The rotation axis in the joint frame (unit length).
    pub axis: Unit<Vector3>,
    /// Position and speed limits.
    pub limits: JointLimits,
}

/// A link on the chain, and the joint frame it rides on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainLink {
    /// The URDF link name.
    pub name: String,
    /// 0 = the base frame, `i` in 1..=6 = the frame of joint `i` (after its rotation).
    pub frame: usize,
    /// `frame_from_link`: identity for the child link of a revolute joint, the folded fixed
    /// joints otherwise.
    pub frame_from_link: Isometry3,
}

/// How [`SerialChain::ik`] solves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum IkSolver {
    /// Closed form for UR-type arms (J2 ∥ J3 ∥ J4, offset wrist), up to 8 branches.
    Analytic(Box<UrFamily>),
    /// Damped least squares with deterministic restarts.
    Numeric(NumericIkSettings),
}

/// A serial chain of exactly six revolute joints from a base link to a flange link.
///
/// Immutable after construction except for [`SerialChain::set_world_from_base`]; `Send + Sync`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SerialChain {
    joints: Vec<ChainJoint>,
    origins: [Isometry3; DOF],
    axes: [Unit<Vector3>; DOF],
    links: Vec<ChainLink>,
    joint6_from_flange: Isometry3,
    world_from_base: Isometry3,
    ik_solver: IkSolver,
}

fn robot_err(reason: impl Into<String>) -> CoreError {
    CoreError::RobotModel {
        reason: reason.into(),
    }
}

fn pose_to_isometry(joint: &str, pose: &urdf_rs::Pose) -> CoreResult<Isometry3> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    if ![x, y, z, r, p, yaw].iter().all(|v| v.is_finite()) {
        return Err(robot_err(format!(
            "joint '{joint}' has a non-finite origin (xyz {:?}, rpy {:?})",
            pose.xyz.0, pose.rpy.0
        )));
    }
    // URDF rpy is extrinsic X then Y then Z: R = Rz(yaw)·Ry(pitch)·Rx(roll), which is what
    // nalgebra's `from_euler_angles(roll, pitch, yaw)` builds.
    Ok(Isometry3::from_parts(
        Vector3::new(x, y, z).into(),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    ))
}

impl SerialChain {
    /// Reads the chain `base_link → flange_link` from URDF text.
    ///
    /// Fixed joints are folded into the next joint origin (or the flange tail); meshes and
    /// unknown tags or attributes (AUBO's `start_stop`, `<property>`, ...) are ignored. Fails
    /// with [`CoreError::RobotModel`] naming the culprit when the XML is malformed, a link is
    /// missing, the links are not connected, a joint on the path is neither fixed nor
    /// revolute/continuous, or there are not exactly six moving joints.
    pub fn from_urdf_str(xml: &str, base_link: &str, flange_link: &str) -> CoreResult<Self> {
        let robot = urdf_rs::read_from_string(xml)
            .map_err(|e| robot_err(format!("malformed URDF: {e}")))?;
        for (role, name) in [("base_link", base_link), ("flange_link", flange_link)] {
            if !robot.links.iter().any(|l| l.name == name) {
                let known: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
                return Err(robot_err(format!(
                    "{role} '{name}' is not a link of robot '{}' (links: {})",
                    robot.name,
                    known.join(", ")
                )));
            }
        }
        // Walk flange → base through each link's parent joint.
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut link = flange_link;
        while link != base_link {
            let parent = robot.joints.iter().find(|j| j.child.link == link);
            let Some(joint) = parent else {
                return Err(robot_err(format!(
                    "link '{link}' has no parent joint: flange_link '{flange_link}' is not below base_link '{base_link}'"
                )));
            };
            if path.len() > robot.joints.len() {
                return Err(robot_err(format!(
                    "the joints above link '{link}' form a cycle"
                )));
            }
            path.push(joint);
            link = joint.parent.link.as_str();
        }
        path.reverse();

        let n_moving = path
            .iter()
            .filter(|j| {
                matches!(
                    j.joint_type,
                    urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
                )
            })
            .count();
        if let Some(j) = path.iter().find(|j| {
            !matches!(
                j.joint_type,
                urdf_rs::JointType::Revolute
                    | urdf_rs::JointType::Continuous
                    | urdf_rs::JointType::Fixed
            )
        }) {
            return Err(robot_err(format!(
                "joint '{}' between '{}' and '{}' is of type {:?}; only revolute, continuous and fixed joints are supported",
                j.name, j.parent.link, j.child.link, j.joint_type
            )));
        }
        if n_moving != DOF {
            let names: Vec<&str> = path
                .iter()
                .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
                .map(|j| j.name.as_str())
                .collect();
            return Err(robot_err(format!(
                "the chain '{base_link}' → '{flange_link}' has {n_moving} revolute joints, expected 6 ({})",
                names.join(", ")
            )));
        }
        let mut joints: Vec<ChainJoint> = Vec::with_capacity(DOF);
        let mut links = vec![ChainLink {
            name: base_link.to_string(),
            frame: 0,
            frame_from_link: Isometry3::identity(),
        }];
        let mut pending = Isometry3::identity();
        for j in &path {
            let origin = pose_to_isometry(&j.name, &j.origin)?;
            match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending *= origin;
                    links.push(ChainLink {
                        name: j.child.link.clone(),
                        frame: joints.len(),
                        frame_from_link: pending,
                    });
                }
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    let a = Vector3::from(j.axis.xyz.0);
                    let norm = a.norm();
                    if !(norm.is_finite() && norm > 1e-12) {
                        return Err(robot_err(format!(
                            "joint '{}' has an invalid axis {:?}",
                            j.name, j.axis.xyz.0
                        )));
                    }
                    let limits = if j.joint_type == urdf_rs::JointType::Continuous {
                        JointLimits {
                            lower: f64::NEG_INFINITY,
                            upper: f64::INFINITY,
                            velocity: j.limit.velocity,
                            acceleration: Some(j.limit.acceleration).filter(|a| a.is_finite()),
                        }
                    } else {
                        let (lo, hi) = (j.limit.lower, j.limit.upper);
                        if lo.is_nan() || hi.is_nan() || lo > hi {
                            return Err(robot_err(format!(
                                "joint '{}' has invalid limits lower={lo} upper={hi}",
                                j.name
                            )));
                        }
                        JointLimits {
                            lower: lo,
                            upper: hi,
                            velocity: j.limit.velocity,
                            acceleration: Some(j.limit.acceleration).filter(|a| a.is_finite()),
                        }
                    };
                    joints.push(ChainJoint {
                        name: j.name.clone(),
                        origin: pending * origin,
                        axis: Unit::new_normalize(a),
                        limits,
                    });
                    pending = Isometry3::identity();
                    links.push(ChainLink {
                        name: j.child.link.clone(),
                        frame: joints.len(),
                        frame_from_link: Isometry3::identity(),
                    });
                }
                _ => {
                    return Err(robot_err(format!(
                        "joint '{}' is of unsupported type {:?}",
                        j.name, j.joint_type
                    )));
                }
            }
        }
        let joint6_from_flange = pending;
        Self::from_joints(joints, links, joint6_from_flange)
    }

    /// Builds a chain from already-parsed parts (six joints; links as in [`ChainLink`]).
    pub fn from_joints(
        joints: Vec<ChainJoint>,
        links: Vec<ChainLink>,
        joint6_from_flange: Isometry3,
    ) -> CoreResult<Self> {
        if joints.len() != DOF {
            return Err(robot_err(format!(
                "expected 6 joints, got {}",
                joints.len()
            )));
        }
        if links.is_empty() {
            return Err(robot_err("a chain needs at least its base link"));
        }
        if let Some(l) = links.iter().find(|l| l.frame > DOF) {
            return Err(robot_err(format!(
                "link '{}' rides on frame {} (> 6)",
                l.name, l.frame
            )));
        }
        let origins = std::array::from_fn(|i| joints[i].origin);
        let axes = std::array::from_fn(|i| joints[i].axis);
        let mut chain = SerialChain {
            joints,
            origins,
            axes,
            links,
            joint6_from_flange,
            world_from_base: Isometry3::identity(),
            ik_solver: IkSolver::Numeric(NumericIkSettings::default()),
        };
        if let Some(ur) = UrFamily::detect(&chain) {
            chain.ik_solver = IkSolver::Analytic(Box::new(ur));
        }
        Ok(chain)
    }

    /// The six joints, base first.
    #[must_use]
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// The links on the chain, base first (base, each revolute joint's child, fixed-attached
    /// links such as a distinct flange).
    #[must_use]
    pub fn links(&self) -> &[ChainLink] {
        &self.links
    }

    /// Index in [`SerialChain::links`] of the link called `name`.
    #[must_use]
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the flange link (always the last link).
    #[must_use]
    pub fn flange_link_index(&self) -> usize {
        self.links.len() - 1
    }

    /// The fixed transform from the last joint frame to the flange.
    #[must_use]
    pub fn joint6_from_flange(&self) -> &Isometry3 {
        &self.joint6_from_flange
    }

    /// Where the robot base sits in the world.
    #[must_use]
    pub fn world_from_base(&self) -> &Isometry3 {
        &self.world_from_base
    }

    /// Moves the robot base in the world.
    pub fn set_world_from_base(&mut self, world_from_base: Isometry3) {
        self.world_from_base = world_from_base;
    }

    /// Builder form of [`SerialChain::set_world_from_base`].
    #[must_use]
    pub fn with_world_from_base(mut self, world_from_base: Isometry3) -> Self {
        self.world_from_base = world_from_base;
        self
    }

    /// The same chain ending at a tool centre point: FK, Jacobians and IK are then about
    /// `world_from_tcp = world_from_flange · flange_from_tcp` (the IK solver is re-detected:
    /// the closed form handles any fixed tool tail).
    pub fn with_tcp(self, flange_from_tcp: &Isometry3) -> CoreResult<Self> {
        check_isometry("tcp", flange_from_tcp)?;
        let world_from_base = self.world_from_base;
        let tail = self.joint6_from_flange * flange_from_tcp;
        Ok(Self::from_joints(self.joints, self.links, tail)?.with_world_from_base(world_from_base))
    }

    /// The IK method [`SerialChain::ik`] dispatches to.
    #[must_use]
    pub fn ik_solver(&self) -> &IkSolver {
        &self.ik_solver
    }

    /// `(lower, upper)` per joint, rad.
    #[must_use]
    pub fn position_limits(&self) -> [(f64, f64); DOF] {
        std::array::from_fn(|i| (self.joints[i].limits.lower, self.joints[i].limits.upper))
    }

    /// True when every joint of `q` is within its limits (inclusive, with `tol_rad` slack).
    #[must_use]
    pub fn within_limits(&self, q: &JointVector, tol_rad: f64) -> bool {
        self.joints
            .iter()
            .zip(q)
            .all(|(j, &v)| v >= j.limits.lower - tol_rad && v <= j.limits.upper + tol_rad)
    }

    /// `world_from_frame_i` for i = 0 (base) ..= 6 (joint 6, before the flange tail).
    /// Allocation-free; the hot-path form of [`SerialChain::link_frames`].
    #[must_use]
    #[inline]
    pub fn joint_frames(&self, q: &JointVector) -> [Isometry3; DOF + 1] {
        let mut f = [self.world_from_base; DOF + 1];
        for i in 0..DOF {
            let rot = UnitQuaternion::from_axis_angle(&self.axes[i], q[i]);
            f[i + 1] = f[i] * self.origins[i] * rot;
        }
        f
    }

    /// `world_from_flange` at `q`. NaN in `q` gives NaN out; callers validate user input.
    #[must_use]
    #[inline]
    pub fn fk(&self, q: &JointVector) -> Isometry3 {
        let mut t = self.world_from_base;
        for ((origin, axis), &qi) in self.origins.iter().zip(&self.axes).zip(q) {
            t = t * origin * UnitQuaternion::from_axis_angle(axis, qi);
        }
        t * self.joint6_from_flange
    }

    /// `base_from_flange` at `q` (FK without [`SerialChain::world_from_base`]).
    #[must_use]
    #[inline]
    pub fn fk_base(&self, q: &JointVector) -> Isometry3 {
        let mut t = Isometry3::identity();
        for ((origin, axis), &qi) in self.origins.iter().zip(&self.axes).zip(q) {
            t = t * origin * UnitQuaternion::from_axis_angle(axis, qi);
        }
        t * self.joint6_from_flange
    }

    /// `world_from_link` for every link of [`SerialChain::links`], base first.
    #[must_use]
    pub fn link_frames(&self, q: &JointVector) -> Vec<Isometry3> {
        let f = self.joint_frames(q);
        self.links_from_joint_frames(&f)
    }

    /// [`SerialChain::link_frames`] from frames already computed by [`SerialChain::joint_frames`].
    #[must_use]
    pub fn links_from_joint_frames(&self, f: &[Isometry3; DOF + 1]) -> Vec<Isometry3> {
        self.links
            .iter()
            .map(|l| f[l.frame] * l.frame_from_link)
            .collect()
    }

    /// Geometric Jacobian at the flange origin, world frame: rows 0..3 linear velocity,
    /// rows 3..6 angular velocity, one column per joint.
    #[must_use]
    pub fn jacobian(&self, q: &JointVector) -> Matrix6<f64> {
        let f = self.joint_frames(q);
        let p_e = (f[DOF] * self.joint6_from_flange).translation.vector;
        self.jacobian_from_frames(&f, &p_e)
    }

    /// Geometric Jacobian of a point `p_world` rigidly attached to the last link, from frames
    /// already computed by [`SerialChain::joint_frames`].
    #[must_use]
    pub fn jacobian_from_frames(
        &self,
        f: &[Isometry3; DOF + 1],
        p_world: &Vector3,
    ) -> Matrix6<f64> {
        let mut j = Matrix6::zeros();
        for i in 0..DOF {
            let z = f[i + 1].rotation * self.axes[i].into_inner();
            let lin = z.cross(&(p_world - f[i + 1].translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }

    /// Linear-velocity Jacobian of a point rigidly attached to link `link_index` (index into
    /// [`SerialChain::links`]), given in world coordinates. Columns of joints beyond that link
    /// are zero. This is `J_i` of the paper's Eq. 26.
    pub fn point_jacobian(
        &self,
        q: &JointVector,
        link_index: usize,
        point_world: &Point3,
    ) -> CoreResult<Matrix3x6<f64>> {
        let f = self.joint_frames(q);
        self.point_jacobian_from_frames(&f, link_index, point_world)
    }

    /// [`SerialChain::point_jacobian`] from frames already computed by
    /// [`SerialChain::joint_frames`].
    pub fn point_jacobian_from_frames(
        &self,
        f: &[Isometry3; DOF + 1],
        link_index: usize,
        point_world: &Point3,
    ) -> CoreResult<Matrix3x6<f64>> {
        let Some(link) = self.links.get(link_index) else {
            return Err(CoreError::invalid(
                "link",
                link_index,
                format!("must be < {} (the number of chain links)", self.links.len()),
            ));
        };
        let mut j = Matrix3x6::zeros();
        for i in 0..link.frame {
            let z = f[i + 1].rotation * self.axes[i].into_inner();
            let lin = z.cross(&(point_world.coords - f[i + 1].translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        }
        Ok(j)
    }

    /// Yoshikawa's manipulability `sqrt(det(J Jᵀ))` at the flange (0 at a singularity),
    /// computed as `|det J|` since J is square.
    #[must_use]
    pub fn manipulability(&self, q: &JointVector) -> f64 {
        self.jacobian(q).determinant().abs()
    }

    /// The smallest singular value of the flange Jacobian (0 at a singularity; NaN only for a
    /// non-finite `q`).
    #[must_use]
    pub fn min_singular_value(&self, q: &JointVector) -> f64 {
        let j = self.jacobian(q);
        if !j.iter().all(|v| v.is_finite()) {
            return f64::NAN;
        }
        match j.try_svd(false, false, f64::EPSILON, 10_000) {
            Some(svd) => svd.singular_values.min(),
            None => f64::NAN,
        }
    }

    /// All IK solutions for `world_from_flange` within the joint limits, nearest to `q_near`
    /// first (plain Euclidean distance in joint space, so ±2π copies are distinct entries;
    /// without `q_near`, nearest to q = 0). Empty when the pose is out of reach.
    ///
    /// UR-type arms use the closed form ([`UrFamily`]); other arms the numeric solver.
    /// Errors: a non-finite pose or `q_near` ([`CoreError::InvalidInput`]).
    pub fn ik(
        &self,
        world_from_flange: &Isometry3,
        q_near: Option<&JointVector>,
    ) -> CoreResult<Vec<JointVector>> {
        check_isometry("world_from_flange", world_from_flange)?;
        if let Some(qn) = q_near {
            check_joint_vector("q_near", qn)?;
        }
        let mut sols = match &self.ik_solver {
            IkSolver::Analytic(ur) => {
                let base_from_flange = self.world_from_base.inverse() * world_from_flange;
                let (branches, n) = ur.solve_fixed(&base_from_flange, q_near);
                let mut all = Vec::with_capacity(n * 2);
                for q in &branches[..n] {
                    push_limit_copies(self, q, &mut all);
                }
                all
            }
            IkSolver::Numeric(settings) => {
                ik_numeric::solve(self, world_from_flange, q_near, settings)
            }
        };
        sort_by_distance(&mut sols, q_near);
        Ok(sols)
    }

    /// The IK branch nearest `q_near` by its weighted jump `max_i weight_i·|q_i − near_i|`
    /// (each joint at its in-limit 2π copy nearest `q_near`), if that jump is at most
    /// `max_jump`; ties go to the smaller Euclidean distance. The same branch as the first
    /// of [`SerialChain::ik_branches`] with the least jump, but a UR-type arm's closed form
    /// stops solving a branch at the first joint that jumps too far, so the path-following
    /// callers (one call per posture step) solve about one branch instead of eight.
    pub fn ik_nearest(
        &self,
        world_from_flange: &Isometry3,
        q_near: &JointVector,
        weight: &[f64; DOF],
        max_jump: f64,
    ) -> CoreResult<Option<JointVector>> {
        check_isometry("world_from_flange", world_from_flange)?;
        check_joint_vector("q_near", q_near)?;
        let mut nearest = NearestBranch {
            chain: self,
            near: q_near,
            weight,
            bound: max_jump,
            best: None,
            seen: [[0.0; DOF]; 8],
            n_seen: 0,
        };
        match &self.ik_solver {
            IkSolver::Analytic(ur) => {
                let base_from_flange = self.world_from_base.inverse() * world_from_flange;
                ur.solve_visit(&base_from_flange, Some(q_near), &mut nearest);
            }
            // The same choice among the numeric solver's branches (their in-limit copies
            // nearest `q_near` already, which the visitor leaves as they are).
            IkSolver::Numeric(_) => {
                for q in self.ik_branches(world_from_flange, Some(q_near))? {
                    nearest.solution(q);
                }
            }
        }
        Ok(nearest.best.map(|(q, _)| q))
    }

    /// One solution per IK branch (≤ 8 for UR-type arms): each joint shifted by the multiple
    /// of 2π that brings it nearest `q_near` (0 without it) within limits; branches with no
    /// in-limit copy are dropped. Sorted nearest first: [`SerialChain::ik`]'s validation without
    /// the combinatorial ±2π copies. (Path following asks [`SerialChain::ik_nearest`] for the
    /// one branch it continues.)
    pub fn ik_branches(
        &self,
        world_from_flange: &Isometry3,
        q_near: Option<&JointVector>,
    ) -> CoreResult<Vec<JointVector>> {
        check_isometry("world_from_flange", world_from_flange)?;
        if let Some(qn) = q_near {
            check_joint_vector("q_near", qn)?;
        }
        let near = q_near.copied().unwrap_or([0.0; DOF]);
        let mut out: Vec<JointVector> = Vec::with_capacity(8);
        let keep = |mut q: JointVector, out: &mut Vec<JointVector>| {
            if nearest_copy_within_limits(self, &mut q, &near)
                && !out
                    .iter()
                    .any(|o| o.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9))
            {
                out.push(q);
            }
        };
        match &self.ik_solver {
            IkSolver::Analytic(ur) => {
                let base_from_flange = self.world_from_base.inverse() * world_from_flange;
                let (sols, n) = ur.solve_fixed(&base_from_flange, q_near);
                for q in &sols[..n] {
                    keep(*q, &mut out);
                }
            }
            IkSolver::Numeric(settings) => {
                for q in ik_numeric::solve(self, world_from_flange, q_near, settings) {
                    keep(q, &mut out);
                }
            }
        }
        sort_by_distance(&mut out, q_near);
        Ok(out)
    }
}

/// Shifts each joint of `q` by the multiple of 2π nearest `near` that lies within limits
/// (clamping within 1e-9 rad); false when some joint has no in-limit copy.
fn nearest_copy_within_limits(
    chain: &SerialChain,
    q: &mut JointVector,
    near: &JointVector,
) -> bool {
    for i in 0..DOF {
        match nearest_joint_copy(chain, i, q[i], near[i]) {
            Some(v) => q[i] = v,
            None => return false,
        }
    }
    true
}

/// Joint `i` at `v` shifted by the multiple of 2π nearest `near` that lies within its limits
/// (clamped onto a limit within 1e-9 rad); `None` when no copy is within them.
fn nearest_joint_copy(chain: &SerialChain, i: usize, v: f64, near: f64) -> Option<f64> {
    const TAU: f64 = std::f64::consts::TAU;
    const TOL: f64 = 1e-9;
    let lim = &chain.joints[i].limits;
    let inside = |v: f64| v >= lim.lower - TOL && v <= lim.upper + TOL;
    // The copy nearest `near`, then its neighbours (nearest first), then any copy.
    // `round` is a libm call on baseline x86-64; the common case needs none.
    let gap = near - v;
    let k0 = if gap.abs() <= std::f64::consts::PI {
        0.0
    } else {
        (gap / TAU).round()
    };
    let v0 = v + k0 * TAU;
    let (first, second) = if near > v0 { (1.0, -1.0) } else { (-1.0, 1.0) };
    [0.0, first, second]
        .into_iter()
        .map(|dk| v + (k0 + dk) * TAU)
        .find(|&c| inside(c))
        .or_else(|| {
            (-2i32..=2)
                .map(|k| v + f64::from(k) * TAU)
                .find(|&c| inside(c))
        })
        .map(|c| c.clamp(lim.lower, lim.upper))
}

/// The branch [`SerialChain::ik_nearest`] keeps: the least weighted jump, then the least
/// Euclidean distance, then the first found.
struct NearestBranch<'a> {
    chain: &'a SerialChain,
    near: &'a JointVector,
    weight: &'a [f64; DOF],
    /// The jump to beat (or equal): the bound, then the best branch's.
    bound: f64,
    /// The best branch so far with its Euclidean distance² to `near`, and the branches seen
    /// (deduplicated as [`UrFamily::solve_fixed`] does, so a branch found twice counts once).
    best: Option<(JointVector, f64)>,
    seen: [JointVector; 8],
    n_seen: usize,
}

impl NearestBranch<'_> {
    /// Joint `i`'s in-limit copy nearest `near` and its weighted jump.
    fn copy_and_jump(&self, i: usize, q_i: f64) -> Option<(f64, f64)> {
        let v = nearest_joint_copy(self.chain, i, q_i, self.near[i])?;
        Some((v, (v - self.near[i]).abs() * self.weight[i]))
    }
}

impl BranchVisitor for NearestBranch<'_> {
    fn joint(&mut self, i: usize, q_i: f64) -> bool {
        // A branch's jump is the largest of its joints', so one joint beyond the bound (or
        // without an in-limit copy) rules the whole branch out.
        self.copy_and_jump(i, q_i)
            .is_some_and(|(_, jump)| jump <= self.bound)
    }

    fn solution(&mut self, q: JointVector) {
        if self.seen[..self.n_seen].iter().any(|o| same_wrapped(o, &q)) {
            return;
        }
        if self.n_seen < self.seen.len() {
            self.seen[self.n_seen] = q;
            self.n_seen += 1;
        }
        let mut copy = [0.0; DOF];
        let mut jump = 0.0f64;
        for i in 0..DOF {
            let Some((v, j)) = self.copy_and_jump(i, q[i]) else {
                return;
            };
            copy[i] = v;
            jump = jump.max(j);
        }
        let d2: f64 = copy
            .iter()
            .zip(self.near)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let better = match &self.best {
            None => jump <= self.bound,
            Some((_, best_d2)) => jump < self.bound || (jump == self.bound && d2 < *best_d2),
        };
        if better {
            self.bound = jump;
            self.best = Some((copy, d2));
        }
    }
}

/// Sorts joint vectors by Euclidean distance to `q_near` (to 0 when `None`); stable, so ties
/// keep their order.
pub fn sort_by_distance(sols: &mut [JointVector], q_near: Option<&JointVector>) {
    let near = q_near.copied().unwrap_or([0.0; DOF]);
    let d2 = |q: &JointVector| -> f64 { q.iter().zip(&near).map(|(a, b)| (a - b) * (a - b)).sum() };
    if sols.len() <= 20 {
        // Small slices: an insertion sort that allocates nothing.
        sols.sort_by(|a, b| d2(a).total_cmp(&d2(b)));
        return;
    }
    // Squared distances are ≥ 0, so their bit patterns order like the values.
    sols.sort_by_cached_key(|q| {
        q.iter()
            .zip(&near)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .to_bits()
    });
}

/// Pushes every 2π-copy of `q` (each joint wrapped by multiples of 2π) that lies within the
/// chain's limits, clamping values within 1e-9 rad outside a limit onto it. Continuous joints
/// keep the value given.
pub(crate) fn push_limit_copies(chain: &SerialChain, q: &JointVector, out: &mut Vec<JointVector>) {
    const TAU: f64 = std::f64::consts::TAU;
    const TOL: f64 = 1e-9;
    let mut options: [[f64; 5]; DOF] = [[0.0; 5]; DOF];
    let mut counts = [0usize; DOF];
    for i in 0..DOF {
        let lim = &chain.joints[i].limits;
        if !(lim.lower.is_finite() && lim.upper.is_finite()) {
            options[i][0] = q[i];
            counts[i] = 1;
            continue;
        }
        for k in -2i32..=2 {
            let v = q[i] + f64::from(k) * TAU;
            if v >= lim.lower - TOL && v <= lim.upper + TOL && counts[i] < 5 {
                options[i][counts[i]] = v.clamp(lim.lower, lim.upper);
                counts[i] += 1;
            }
        }
        if counts[i] == 0 {
            return;
        }
    }
    let mut idx = [0usize; DOF];
    loop {
        out.push(std::array::from_fn(|i| options[i][idx[i]]));
        let mut i = 0;
        loop {
            idx[i] += 1;
            if idx[i] < counts[i] {
                break;
            }
            idx[i] = 0;
            i += 1;
            if i == DOF {
                return;
            }
        }
    }
}

/// Checks every entry of a joint vector is finite, naming it otherwise.
pub fn check_joint_vector(field: &str, q: &JointVector) -> CoreResult<()> {
    match q.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            field,
            q,
            format!("entry {i} must be finite"),
        )),
    }
}

/// Checks an isometry is finite with a unit rotation quaternion.
pub fn check_isometry(field: &str, t: &Isometry3) -> CoreResult<()> {
    let finite = t.translation.vector.iter().all(|v| v.is_finite())
        && t.rotation.coords.iter().all(|v| v.is_finite());
    if !finite {
        return Err(CoreError::invalid(field, t, "must be finite"));
    }
    if (t.rotation.coords.norm() - 1.0).abs() > 1e-9 {
        return Err(CoreError::invalid(
            field,
            t,
            "rotation quaternion must have unit norm",
        ));
    }
    Ok(())
}

/// Converts a 4×4 homogeneous matrix into a rigid motion, rejecting non-finite entries, a
/// last row other than `[0, 0, 0, 1]`, and a 3×3 block that is not a rotation (tolerance
/// 1e-6 on `RᵀR = I` and `det R = 1`).
pub fn isometry_from_matrix(field: &str, m: &Matrix4<f64>) -> CoreResult<Isometry3> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(CoreError::invalid(field, m, "must be finite"));
    }
    let last = m.fixed_view::<1, 4>(3, 0);
    if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
        return Err(CoreError::invalid(
            field,
            m,
            "last row must be [0, 0, 0, 1]",
        ));
    }
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let ortho = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if ortho > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
        return Err(CoreError::invalid(
            field,
            m,
            "upper-left 3x3 block must be a rotation (orthonormal, det = +1)",
        ));
    }
    // The block is orthonormal only to 1e-6, so the quaternion is unit only to ~1e-6; the IK
    // demands 1e-9 and rejected such accepted poses with a message about quaternions the
    // caller never gave (tests/test_bad_input.py "ik-pose-nearly-orthonormal").
    let mut rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    rot.renormalize();
    let t = m.fixed_view::<3, 1>(0, 3).into_owned();
    Ok(Isometry3::from_parts(t.into(), rot))
}
