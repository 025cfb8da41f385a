//! Validation of joint paths: "is this state free" and "is this motion free at resolution r".
//!
//! A state is valid when it is within the joint limits, every link capsule keeps
//! `clearance_m` from every raw obstacle and no two checked capsules (non-adjacent, not
//! disabled) overlap. Each pair is judged layer by layer: the covering spheres' lower bound
//! decides pairs far apart ([`SPHERE_DECIDES_BEYOND_M`] beyond the clearance), the exact
//! capsule (and, for a robot read with meshes, hull) distances the rest. A motion (straight line in joint space) is checked by bisection:
//! a sub-segment is *certified* free when the clearances at its two ends exceed what the
//! capsules can move in between (the per-capsule bound of [`ArmWorld::motion_bound`]), and
//! otherwise split until its joint step is ≤ `joint_step_rad` and its tool step ≤
//! `tool_step_m`, where both ends must be valid. So every motion is checked at least as
//! densely as uniform sampling at the stated resolution would check it, and exactly wherever
//! the bound certifies it.

use super::link_distance::ArmWorld;
use crate::kinematics::{JointVector, WorldCapsule, DOF};
use crate::robot::PlacedSpheres;

/// Resolution and margins of validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidationSettings {
    /// Largest joint step (rad, per joint) between checked configurations.
    pub joint_step_rad: f64,
    /// Largest flange step (m) between checked configurations.
    pub tool_step_m: f64,
    /// Required capsule–obstacle clearance (m, ≥ 0).
    pub clearance_m: f64,
    /// Required capsule–capsule clearance for self-collision (m, ≥ 0).
    pub self_clearance_m: f64,
}

impl Default for ValidationSettings {
    fn default() -> Self {
        Self {
            joint_step_rad: 0.005,
            tool_step_m: 0.002,
            clearance_m: 0.0,
            self_clearance_m: 0.0,
        }
    }
}

/// Why a state is invalid, naming the culprit (indices into the robot's joints and links and
/// the scene's obstacles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StateFault {
    /// Joint `joint` is at `position_rad`, outside `[lower_rad, upper_rad]`.
    OutOfLimits {
        joint: usize,
        position_rad: f64,
        lower_rad: f64,
        upper_rad: f64,
    },
    /// Link `link` is `distance_m` from obstacle `obstacle`, closer than the clearance.
    Obstacle {
        link: usize,
        obstacle: usize,
        distance_m: f64,
    },
    /// Links `link_a` and `link_b` are `distance_m` apart (they touch or overlap).
    SelfCollision {
        link_a: usize,
        link_b: usize,
        distance_m: f64,
    },
}

/// The clearances of one configuration, per capsule.
#[derive(Debug, Clone)]
pub struct StateClearance {
    /// Per capsule, the (lower bound of the) obstacle distance minus the clearance.
    pub obstacle_slack: Vec<f64>,
    /// Per checked self pair, distance minus the self clearance.
    pub self_slack: Vec<f64>,
    /// The flange position.
    pub tool: crate::math::Point3,
    /// Smallest obstacle distance (m), exact when below the clearance plus
    /// [`SPHERE_DECIDES_BEYOND_M`] (a lower bound above), `+inf` without obstacles.
    pub min_distance: f64,
}

/// The outcome of validating a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathReport {
    /// True when every state and motion is valid.
    pub valid: bool,
    /// Index of the first invalid segment (`i` means `path[i] → path[i+1]`; for a path of one
    /// state, 0), when invalid.
    pub first_bad_segment: Option<usize>,
    /// Smallest capsule–obstacle distance seen at the checked states (m).
    pub min_clearance_m: f64,
    /// Configurations evaluated.
    pub states_checked: usize,
    /// What failed first.
    pub fault: Option<StateFault>,
}

/// A reusable checker (buffers are kept between calls).
#[derive(Debug, Clone)]
pub struct Validator<'a> {
    /// Robot and scene.
    pub world: ArmWorld<'a>,
    /// Resolution and margins.
    pub settings: ValidationSettings,
    caps: Vec<WorldCapsule>,
    /// Configurations evaluated since construction.
    pub states_checked: usize,
    /// Exact GJK evaluations above this slack are skipped (the AABB bound is used instead).
    lookahead: f64,
    /// Pairs whose sphere bound exceeds the clearance by this much are decided by it.
    sphere_decides_beyond_m: f64,
    placed: PlacedSpheres,
}

/// Sphere bounds this far (m) beyond the clearance decide a pair without exact distances: far
/// enough that the motion certificates, which sum the slack at both ends, stay long.
pub const SPHERE_DECIDES_BEYOND_M: f64 = 0.05;

/// Self pairs of a mesh robot are decided by their sphere bound this far (m) beyond the self
/// clearance: lower than for obstacles, since neighbouring links sit a few cm apart and
/// the hull GJK it saves is the dearest query; motions near them are at the resolution
/// floor anyway.
pub const SPHERE_SELF_DECIDES_BEYOND_M: f64 = 0.005;

impl<'a> Validator<'a> {
    /// A validator for `world` at `settings`.
    #[must_use]
    pub fn new(world: ArmWorld<'a>, settings: ValidationSettings) -> Self {
        Self {
            world,
            settings,
            caps: Vec::new(),
            states_checked: 0,
            lookahead: 0.25,
            sphere_decides_beyond_m: SPHERE_DECIDES_BEYOND_M,
            placed: PlacedSpheres::default(),
        }
    }

    /// This validator with every capsule–obstacle distance computed exactly, however far: for
    /// independent checks that report the true minimum clearance rather than a lower bound.
    #[must_use]
    pub fn exact(mut self) -> Self {
        self.lookahead = f64::INFINITY;
        self.sphere_decides_beyond_m = f64::INFINITY;
        self
    }

    /// This validator with the sphere layer off: every pair goes to the capsule and hull
    /// layers (the reference the sphere layer is measured against).
    #[must_use]
    pub fn without_spheres(mut self) -> Self {
        self.sphere_decides_beyond_m = f64::INFINITY;
        self
    }

    /// Joint-limit check with 1e-9 rad slack.
    #[must_use]
    pub fn limit_fault(&self, q: &JointVector) -> Option<StateFault> {
        let lim = self.world.robot.chain.position_limits();
        (0..DOF)
            .find(|&i| !(q[i] >= lim[i].0 - 1e-9 && q[i] <= lim[i].1 + 1e-9))
            .map(|joint| StateFault::OutOfLimits {
                joint,
                position_rad: q[joint],
                lower_rad: lim[joint].0,
                upper_rad: lim[joint].1,
            })
    }

    /// What is wrong with the state whose clearances `c` were just computed (the capsules of
    /// that state are still in the buffer); `None` when it is free.
    fn collision_fault(&self, c: &StateClearance) -> Option<StateFault> {
        let links = |ci: usize| self.world.robot.capsules[ci].link;
        if let Some(ci) = c.obstacle_slack.iter().position(|&s| s < 0.0) {
            let limit = self.settings.clearance_m + self.lookahead;
            let (obstacle, distance_m) = (0..self.world.scene.len())
                .map(|j| {
                    (
                        j,
                        self.world
                            .capsule_obstacle(ci, &self.caps[ci], j, limit)
                            .0
                            .distance,
                    )
                })
                .fold(
                    (0, f64::INFINITY),
                    |best, x| if x.1 < best.1 { x } else { best },
                );
            return Some(StateFault::Obstacle {
                link: links(ci),
                obstacle,
                distance_m,
            });
        }
        let k = c.self_slack.iter().position(|&s| s < 0.0)?;
        let (a, b) = self.world.self_pairs[k];
        Some(StateFault::SelfCollision {
            link_a: links(a),
            link_b: links(b),
            distance_m: c.self_slack[k] + self.settings.self_clearance_m,
        })
    }

    /// Clearances at `q` (no limit check).
    pub fn clearance(&mut self, q: &JointVector) -> StateClearance {
        self.states_checked += 1;
        let f = self.world.robot.chain.joint_frames(q);
        self.caps.resize(
            self.world.n_capsules(),
            (
                crate::math::Point3::origin(),
                crate::math::Point3::origin(),
                0.0,
            ),
        );
        self.world
            .robot
            .capsules_world_from_frames(&f, &mut self.caps);
        let tool = (f[DOF] * self.world.robot.chain.joint6_from_flange())
            .translation
            .vector
            .into();
        let c = self.settings.clearance_m;
        let sc = self.settings.self_clearance_m;
        let decide = self.sphere_decides_beyond_m.min(self.lookahead);
        if decide.is_finite() {
            self.world
                .spheres
                .place(self.world.robot, &f, &mut self.placed);
        } else {
            self.placed.bounding.clear();
        }
        let self_decide = decide.min(SPHERE_SELF_DECIDES_BEYOND_M);
        let mut min_distance = f64::INFINITY;
        let mut obstacle_slack = vec![f64::INFINITY; self.caps.len()];
        for (ci, cap) in self.caps.iter().enumerate() {
            for j in 0..self.world.scene.len() {
                let d = self.obstacle_distance(ci, cap, j, c + decide);
                obstacle_slack[ci] = obstacle_slack[ci].min(d - c);
                min_distance = min_distance.min(d);
            }
        }
        let robot = self.world.robot;
        let mut link_poses: Option<Vec<crate::math::Isometry3>> = None;
        let world = &self.world;
        let placed = &mut self.placed;
        let caps = &self.caps;
        let self_slack = world
            .self_pairs
            .iter()
            .map(|&(a, b)| {
                let bound = crate::geometry::distance_capsule_capsule(&caps[a], &caps[b]);
                match &robot.collision {
                    // Bounding capsules that overlap decide nothing for a mesh robot: its
                    // collision links (capsule k = collision link k) are measured on their
                    // spheres, and exactly where those cannot decide.
                    Some(cm) if bound < sc => {
                        let spheres = world.sphere_pair_bound(placed, a, b, sc + self_decide);
                        spheres.unwrap_or_else(|| {
                            let poses =
                                link_poses.get_or_insert_with(|| cm.link_poses_from_frames(&f));
                            // Exact within 5 cm beyond the clearance (room for the motion
                            // bounds, whose reach includes the capsule radius for mesh robots).
                            cm.pair_distance(poses, a, b, sc + 0.05)
                        }) - sc
                    }
                    _ => bound - sc,
                }
            })
            .collect();
        StateClearance {
            obstacle_slack,
            self_slack,
            tool,
            min_distance,
        }
    }

    /// Distance from body `ci` (world capsule `cap`) to obstacle `j`, layer by layer: the
    /// spheres' lower bound where it is at least `decide_m` (a bound of the body's geometry,
    /// so the motion certificates on it stay valid), else the exact layer (beyond the
    /// lookahead, the AABB bound).
    fn obstacle_distance(&self, ci: usize, cap: &WorldCapsule, j: usize, decide_m: f64) -> f64 {
        if let Some(lb) = self
            .world
            .sphere_obstacle_bound(&self.placed, ci, j, decide_m)
        {
            return lb;
        }
        let c = self.settings.clearance_m;
        // Beyond the lookahead `d` is a lower bound above it: the minimum stays exact
        // whenever it is below `c + lookahead`, and is a conservative bound otherwise.
        self.world
            .capsule_obstacle(ci, cap, j, c + self.lookahead)
            .0
            .distance
    }

    /// Why `q` is invalid, or `None` when it is a valid state.
    pub fn state_fault(&mut self, q: &JointVector) -> Option<StateFault> {
        if let Some(f) = self.limit_fault(q) {
            return Some(f);
        }
        let c = self.clearance(q);
        self.collision_fault(&c)
    }

    /// True when `q` is a valid state.
    pub fn state_valid(&mut self, q: &JointVector) -> bool {
        self.state_fault(q).is_none()
    }

    #[allow(clippy::needless_range_loop)]
    fn certified(
        &self,
        qa: &JointVector,
        qb: &JointVector,
        a: &StateClearance,
        b: &StateClearance,
    ) -> bool {
        let n = self.world.n_capsules();
        let mut moves = [0.0f64; 32];
        for (c, m) in moves.iter_mut().enumerate().take(n.min(32)) {
            *m = self.world.motion_bound(c, qa, qb);
        }
        for c in 0..n {
            let m = if c < 32 {
                moves[c]
            } else {
                self.world.motion_bound(c, qa, qb)
            };
            if a.obstacle_slack[c] + b.obstacle_slack[c] < m {
                return false;
            }
        }
        for (k, &(p, q)) in self.world.self_pairs.iter().enumerate() {
            let m = if p < 32 && q < 32 {
                moves[p] + moves[q]
            } else {
                self.world.motion_bound(p, qa, qb) + self.world.motion_bound(q, qa, qb)
            };
            if a.self_slack[k] + b.self_slack[k] < m {
                return false;
            }
        }
        true
    }

    /// Validates the straight joint motion `qa → qb` (ends assumed within limits, which makes
    /// the whole motion within limits). `ca`, `cb` are the ends' clearances. Returns
    /// `Ok(min_distance)` or `Err(fault)`.
    fn motion(
        &mut self,
        qa: &JointVector,
        qb: &JointVector,
        ca: StateClearance,
        cb: StateClearance,
        min_d: &mut f64,
    ) -> Result<(), StateFault> {
        // Explicit stack of (qa, qb, ca, cb); depth is bounded by the resolution.
        let mut stack: Vec<(JointVector, JointVector, StateClearance, StateClearance)> =
            vec![(*qa, *qb, ca, cb)];
        let mut guard = 0usize;
        while let Some((a, b, sa, sb)) = stack.pop() {
            guard += 1;
            if guard > 2_000_000 {
                // Unreachable at any sane resolution; refuse rather than certify.
                let c = self.clearance(&a);
                return Err(self.collision_fault(&c).unwrap_or(StateFault::Obstacle {
                    link: 0,
                    obstacle: 0,
                    distance_m: c.min_distance,
                }));
            }
            if self.certified(&a, &b, &sa, &sb) {
                continue;
            }
            let max_dq = (0..DOF).map(|i| (b[i] - a[i]).abs()).fold(0.0, f64::max);
            let tool_step = (sb.tool - sa.tool).norm();
            if max_dq <= self.settings.joint_step_rad && tool_step <= self.settings.tool_step_m {
                // At resolution: both ends were checked valid before being pushed.
                continue;
            }
            let m: JointVector = std::array::from_fn(|i| 0.5 * (a[i] + b[i]));
            let sm = self.clearance(&m);
            *min_d = min_d.min(sm.min_distance);
            if let Some(f) = self.collision_fault(&sm) {
                return Err(f);
            }
            stack.push((m, b, sm.clone(), sb));
            stack.push((a, m, sa, sm));
        }
        Ok(())
    }

    /// Validates a piecewise-linear joint path (every state and every motion).
    pub fn path(&mut self, path: &[JointVector]) -> PathReport {
        let start_count = self.states_checked;
        let mut min_d = f64::INFINITY;
        let fail = |seg: usize, fault: StateFault, min_d: f64, n: usize| PathReport {
            valid: false,
            first_bad_segment: Some(seg),
            min_clearance_m: min_d,
            states_checked: n,
            fault: Some(fault),
        };
        let Some(first) = path.first() else {
            return PathReport {
                valid: false,
                first_bad_segment: Some(0),
                min_clearance_m: f64::NAN,
                states_checked: 0,
                fault: None,
            };
        };
        if let Some(f) = self.limit_fault(first) {
            return fail(0, f, min_d, 0);
        }
        let mut prev = self.clearance(first);
        min_d = min_d.min(prev.min_distance);
        if let Some(f) = self.collision_fault(&prev) {
            return fail(0, f, min_d, self.states_checked - start_count);
        }
        for (i, w) in path.windows(2).enumerate() {
            if let Some(f) = self.limit_fault(&w[1]) {
                return fail(i, f, min_d, self.states_checked - start_count);
            }
            let next = self.clearance(&w[1]);
            min_d = min_d.min(next.min_distance);
            if let Some(f) = self.collision_fault(&next) {
                return fail(i, f, min_d, self.states_checked - start_count);
            }
            if let Err(f) = self.motion(&w[0], &w[1], prev, next.clone(), &mut min_d) {
                return fail(i, f, min_d, self.states_checked - start_count);
            }
            prev = next;
        }
        PathReport {
            valid: true,
            first_bad_segment: None,
            min_clearance_m: min_d,
            states_checked: self.states_checked - start_count,
            fault: None,
        }
    }

    /// True when the straight motion `qa → qb` is valid, ends included.
    pub fn motion_valid(&mut self, qa: &JointVector, qb: &JointVector) -> bool {
        self.path(&[*qa, *qb]).valid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexPolyhedron, Scene};
    use crate::kinematics::RobotModel;
    use crate::math::{Point3, Rotation3, Vector3};

    fn case1() -> Scene {
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        Scene::new(
            vec![
                b([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                b([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ],
            0.0,
        )
        .unwrap()
    }

    const START: JointVector = [
        0.11606810254028366,
        0.06480116445468731,
        -2.3692110114874025,
        0.7075804776477028,
        1.6868644293351789,
        0.0,
    ];
    const GOAL: JointVector = [
        -0.7290359175048113,
        0.49239686686325834,
        -1.2134270293821388,
        1.4357687573443956,
        0.8417604092900781,
        0.0,
    ];

    /// The straight joint segment of case 1 collides (the scene file says so); the
    /// validator agrees with uniform dense sampling on it.
    #[test]
    fn agrees_with_dense_sampling() {
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        assert!(v.state_valid(&START));
        assert!(v.state_valid(&GOAL));
        let n = 2000;
        let dense_free = (0..=n).all(|k| {
            let t = f64::from(k) / f64::from(n);
            let q: JointVector = std::array::from_fn(|i| START[i] + t * (GOAL[i] - START[i]));
            v.state_valid(&q)
        });
        assert!(!dense_free);
        assert!(!v.motion_valid(&START, &GOAL));
        // A short, free motion is certified with few states.
        let mut near = START;
        near[0] += 0.01;
        let r = v.path(&[START, near]);
        assert!(r.valid);
        assert!(r.states_checked < 10, "{}", r.states_checked);
    }

    #[test]
    fn out_of_limits_is_invalid() {
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let mut q = START;
        q[1] = 4.0;
        assert!(matches!(
            v.state_fault(&q),
            Some(StateFault::OutOfLimits { joint: 1, position_rad, .. }) if position_rad == 4.0
        ));
        assert!(!v.path(&[]).valid);
    }

    /// The sphere layer changes no verdict of a capsule robot (it bounds the capsules from
    /// below and decides only pairs clear by a margin), and keeps states and motions valid.
    #[test]
    fn spheres_agree_with_the_capsule_layers_on_a_capsule_robot() {
        use rand::{Rng, SeedableRng};
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        let vs = ValidationSettings::default();
        let mut with = Validator::new(ArmWorld::new(&robot, &scene), vs);
        let mut without = Validator::new(ArmWorld::new(&robot, &scene), vs).without_spheres();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut valid = 0;
        for _ in 0..400 {
            let q: JointVector = std::array::from_fn(|_| rng.gen_range(-3.0..3.0));
            let (a, b) = (with.state_fault(&q), without.state_fault(&q));
            assert_eq!(a.is_none(), b.is_none(), "{q:?}: {a:?} vs {b:?}");
            let (ca, cb) = (with.clearance(&q), without.clearance(&q));
            for (x, y) in ca.obstacle_slack.iter().zip(&cb.obstacle_slack) {
                assert!(x <= y, "a sphere slack {x} above the capsule's {y}");
            }
            if a.is_none() {
                valid += 1;
                let qb: JointVector = std::array::from_fn(|i| q[i] + rng.gen_range(-0.2..0.2));
                assert_eq!(with.motion_valid(&q, &qb), without.motion_valid(&q, &qb));
            }
        }
        assert!(valid > 50, "{valid}");
        assert!(!with.motion_valid(&START, &GOAL));
    }

    /// Every state of the UR5 + Robotiq the validator accepts with its sphere layer is free
    /// on the exact hulls (checked by the collision model's own GJK queries), and the sphere
    /// layer decides most obstacle pairs.
    #[test]
    fn ur5_robotiq_states_accepted_with_spheres_are_free_on_the_hulls() {
        use rand::{Rng, SeedableRng};
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let loaded = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default()).unwrap();
        let robot = RobotModel::from_description(loaded, None, None).unwrap();
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        let mut boxes: Vec<ConvexPolyhedron> = [0.6, 0.93, 1.26, 1.59]
            .iter()
            .map(|&z| b([0.0, 0.75, z], [0.8, 0.3, 0.02]))
            .collect();
        boxes.push(b([0.4, 0.75, 1.1], [0.02, 0.3, 1.0]));
        boxes.push(b([0.75, -0.1, 0.37], [0.6, 0.9, 0.74]));
        let scene = Scene::new(boxes, 0.0).unwrap();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..300 {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            if v.state_valid(&q) {
                valid += 1;
                let hit = cm.contact(&robot.chain, &q, &scene);
                assert!(hit.is_none(), "{q:?} accepted but {hit:?}");
            } else {
                invalid += 1;
            }
        }
        assert!(
            valid > 30 && invalid > 30,
            "{valid} valid, {invalid} invalid"
        );
    }
}
