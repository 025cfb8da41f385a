//! Validation of joint paths: "is this state free" and "is this motion free at resolution r".
//!
//! A state is valid when it is within the joint limits, every link keeps `clearance_m` from
//! every raw obstacle (but those the scene's allowed-collision matrix lets it touch, which are
//! not measured at all) and no two checked links (not in the robot's or the scene's
//! allowed-collision matrix) touch.
//! "Link" is the robot's collision geometry: its capsules for the capsule-only built-ins, its
//! collision meshes (through their convex hulls) for a robot read with its meshes. Each pair is judged in layers, one
//! function each, cheapest first: the covering spheres' lower bound decides pairs far apart
//! ([`SPHERE_DECIDES_BEYOND_M`] beyond the clearance); then the bounding capsule of each link
//! (a lower bound of the hull distance); then, for a mesh robot and only where the capsule's
//! slack is below [`HULL_MARGIN_M`], the hulls themselves (GJK/EPA; a lower bound where EPA
//! fails, never an upper bound); then, only where the hull distance is below the clearance
//! the pair needs (obstacle or self clearance), the closed collision meshes the hulls were
//! made from (`robot::LinkMesh`: surface distance, and contact when a solid holds a point of
//! the other), keeping the larger of the two lower bounds. A mesh that is not closed and
//! consistently oriented keeps its hull's verdict; VHACD parts are judged the same way, per
//! source mesh. Obstacle pairs skip the mesh query where the hull's witness point shows the
//! mesh nearer than the clearance anyway (the refusal stands; resolve's end distances, which
//! set the working clearance, are always measured: [`Validator::mesh_distances_exact`]).
//! A mesh robot's self pair measured at a recent state is not measured again while its
//! distance then, less what the joints moved its bodies relative to each other since,
//! stays beyond the sphere layer's margin (`pair_memory`); a state asked again under the
//! same clearances and margins is answered from the last few measured (`recent_states`).
//! Every slack is therefore a lower bound of (true distance − clearance) on the robot's own
//! geometry, which is all the certification below needs: the meshes lie inside the hulls,
//! and these inside the capsules whose motion bound it uses.
//!
//! A motion (straight line in joint space) is checked by bisection:
//! a sub-segment is *certified* free when the clearances at its two ends exceed what the
//! capsules can move in between (the per-capsule bound of [`ArmWorld::motion_bound`]; for a
//! self pair how much their distance can change, [`Validator::pair_motion_bound`]: the
//! joints below both leave it unchanged, each other moves it by at most the smaller of the
//! two bodies' reaches about its axis), and
//! otherwise split until its joint step is ≤ `joint_step_rad` and its tool step ≤
//! `tool_step_m`, where both ends must be valid. Certification is per pair (a capsule against
//! every obstacle, a self pair): a pair certified on a segment is free on all of it, so the
//! midpoints inside it do not measure that pair again (conservative advancement, pair by
//! pair; most midpoints split a segment for one or two near pairs, and a mesh pair certified
//! higher up was ~a third of the fallback's time). So every motion is checked, pair by pair,
//! at least as densely as uniform sampling at the stated resolution would check it, and
//! exactly wherever the bound certifies it.

use super::link_distance::ArmWorld;
use super::pair_memory::PairMemory;
use super::recent_states::{RecentStates, StateKey};
use crate::kinematics::{JointVector, WorldCapsule, DOF};
use crate::math::Isometry3;
use crate::robot::{CollisionModel, PairWitnesses, PlacedSpheres, SphereModel};
use std::sync::Arc;

/// Capsule slack (m) below which a mesh robot's link–obstacle and link–link pairs are
/// measured on the hulls. Beyond the contact decision it gives the motion bound room: a
/// bounding capsule is often centimetres fatter than its hull, and a slack that small would
/// make the bisection split motions the hulls clear easily.
pub const HULL_MARGIN_M: f64 = 0.05;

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
    /// Link `link` (chain link; `capsule` is the capsule, for a mesh robot the collision
    /// link) is `distance_m` from obstacle `obstacle`, closer than the clearance.
    Obstacle {
        link: usize,
        capsule: usize,
        obstacle: usize,
        distance_m: f64,
    },
    /// Links `link_a` and `link_b` (chain links; `capsules`, for a mesh robot the collision
    /// links) are `distance_m` apart (they touch or overlap).
    SelfCollision {
        link_a: usize,
        link_b: usize,
        capsules: (usize, usize),
        distance_m: f64,
    },
}

/// The clearances of one configuration, per capsule.
#[derive(Debug, Clone)]
pub struct StateClearance {
    /// Per capsule, the (lower bound of the) obstacle distance minus the clearance.
    pub obstacle_slack: Vec<f64>,
    /// Per capsule, the obstacle its slack was measured to (0 without obstacles).
    pub nearest_obstacle: Vec<usize>,
    /// Per checked self pair, distance minus the self clearance.
    pub self_slack: Vec<f64>,
    /// The flange position.
    pub tool: crate::math::Point3,
    /// Smallest obstacle distance (m), a lower bound that is exact when below the
    /// clearance + [`HULL_MARGIN_M`] (and [`SPHERE_DECIDES_BEYOND_M`]); `+inf` without
    /// obstacles.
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
    /// Capsule slack below which a mesh robot's pairs are measured on the hulls.
    hull_margin: f64,
    /// Pairs whose sphere bound exceeds the clearance by this much are decided by it.
    sphere_decides_beyond_m: f64,
    placed: PlacedSpheres,
    /// Measure the mesh distance wherever the hull refuses a pair, even where a cheap test
    /// shows the mesh refuses it too (for distances reported, not decisions).
    pub mesh_distances_exact: bool,
    /// Clearance added per capsule and per self pair while [`Self::path_with_margins`] runs
    /// (empty otherwise).
    margins: ClearanceMargins,
    /// A motion's bisection measures at a midpoint only the pairs not yet certified on the
    /// segment it splits (off for [`Self::exact`], whose smallest distance is measured on
    /// every pair at every state).
    settle_certified: bool,
    /// Per checked self pair, its meshes' nearest triangles at the last query (the next
    /// state asked is usually near).
    pair_witnesses: Vec<PairWitnesses>,
    /// Per checked self pair of a mesh robot, what its layers measured at recent states: a
    /// pair that cannot have come within the sphere layer's margin since is not measured.
    measured_self: PairMemory,
    /// The last states [`Self::clearance`] measured, with what they were measured under.
    recent: RecentStates,
    /// Which margins are in force for [`Self::recent`]: 0 for none, else a number no earlier
    /// margins had.
    margins_epoch: u64,
    margins_set: u64,
}

/// Per capsule (against every obstacle) and per checked self pair, whether the motion bound
/// certified it free on a segment of the motion being checked.
#[derive(Debug, Clone)]
struct Certified {
    obstacle: Vec<bool>,
    self_pairs: Vec<bool>,
}

/// A part of a motion still to check: its ends, their clearances (shared with the neighbouring
/// part) and the pairs certified on an enclosing part.
type Segment = (
    JointVector,
    JointVector,
    Arc<StateClearance>,
    Arc<StateClearance>,
    Certified,
);

/// Slacks a midpoint takes without measuring, from the pairs certified on the segment it
/// splits: `(slack, nearest obstacle)` per capsule, the slack per self pair, `None` where
/// the pair is measured.
struct Settled {
    obstacle: Vec<Option<(f64, usize)>>,
    self_pairs: Vec<Option<f64>>,
}

impl Certified {
    fn clear(&mut self) {
        self.obstacle.fill(false);
        self.self_pairs.fill(false);
    }
}

/// Clearance (m) added on top of the settings' per capsule (obstacles) and per checked self
/// pair: what a curve that leaves its validated chords by a bounded deviation needs, each
/// body only as much as that deviation can move it (`plan::spline_smoothing`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClearanceMargins {
    /// Per capsule (collision link), added to `clearance_m`.
    pub obstacle_m: Vec<f64>,
    /// Per checked self pair (`ArmWorld::self_pairs`), added to `self_clearance_m`.
    pub self_m: Vec<f64>,
}

/// Sphere bounds this far (m) beyond the clearance decide a pair without exact distances: far
/// enough that the motion certificates, which sum the slack at both ends, stay long (at 2 cm
/// as at 5 cm: the same states per motion on the realistic scenes), near enough that the
/// capsule and hull layers run only close to an obstacle.
pub const SPHERE_DECIDES_BEYOND_M: f64 = 0.02;

/// Self pairs of a mesh robot are decided by their sphere bound this far (m) beyond the self
/// clearance: lower than for obstacles, since neighbouring links sit a few cm apart and
/// the hull GJK it saves is the dearest query; motions near them are at the resolution
/// floor anyway.
pub const SPHERE_SELF_DECIDES_BEYOND_M: f64 = 0.005;

impl<'a> Validator<'a> {
    /// A validator for `world` at `settings`.
    #[must_use]
    pub fn new(world: ArmWorld<'a>, settings: ValidationSettings) -> Self {
        let n_pairs = world.self_pairs.len();
        Self {
            world,
            settings,
            caps: Vec::new(),
            states_checked: 0,
            lookahead: 0.25,
            hull_margin: HULL_MARGIN_M,
            sphere_decides_beyond_m: SPHERE_DECIDES_BEYOND_M,
            placed: PlacedSpheres::default(),
            mesh_distances_exact: false,
            margins: ClearanceMargins::default(),
            settle_certified: true,
            pair_witnesses: vec![PairWitnesses::default(); n_pairs],
            measured_self: PairMemory::new(n_pairs),
            recent: RecentStates::default(),
            margins_epoch: 0,
            margins_set: 0,
        }
    }

    /// This validator with every link–obstacle distance computed exactly (on the hulls for a
    /// mesh robot), however far: for independent checks that report the true minimum
    /// clearance rather than a lower bound.
    #[must_use]
    pub fn exact(mut self) -> Self {
        self.lookahead = f64::INFINITY;
        self.hull_margin = f64::INFINITY;
        self.sphere_decides_beyond_m = f64::INFINITY;
        self.settle_certified = false;
        // States measured before were measured otherwise.
        self.recent = RecentStates::default();
        self
    }

    /// This validator with the sphere layer off: every pair goes to the capsule and hull
    /// layers (the reference the sphere layer is measured against).
    #[must_use]
    pub fn without_spheres(mut self) -> Self {
        self.sphere_decides_beyond_m = f64::INFINITY;
        self.recent = RecentStates::default();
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

    /// What is wrong with the state whose clearances `c` were just computed; `None` when it
    /// is free.
    fn collision_fault(&self, c: &StateClearance) -> Option<StateFault> {
        let links = |ci: usize| self.world.robot.capsules[ci].link;
        if let Some(ci) = c.obstacle_slack.iter().position(|&s| s < 0.0) {
            return Some(StateFault::Obstacle {
                link: links(ci),
                capsule: ci,
                obstacle: c.nearest_obstacle[ci],
                distance_m: c.obstacle_slack[ci] + self.obstacle_clearance(ci),
            });
        }
        let k = c.self_slack.iter().position(|&s| s < 0.0)?;
        let (a, b) = self.world.self_pairs[k];
        Some(StateFault::SelfCollision {
            link_a: links(a),
            link_b: links(b),
            capsules: (a, b),
            distance_m: c.self_slack[k] + self.self_clearance(k),
        })
    }

    /// The obstacle clearance capsule `ci` must keep: the settings', plus its margin while
    /// [`Self::path_with_margins`] runs.
    #[inline]
    fn obstacle_clearance(&self, ci: usize) -> f64 {
        self.settings.clearance_m + self.margins.obstacle_m.get(ci).copied().unwrap_or(0.0)
    }

    /// The clearance checked self pair `k` must keep (as [`Self::obstacle_clearance`]).
    #[inline]
    fn self_clearance(&self, k: usize) -> f64 {
        self.settings.self_clearance_m + self.margins.self_m.get(k).copied().unwrap_or(0.0)
    }

    /// Clearances at `q` (no limit check): per capsule its obstacle slack, per checked pair
    /// its self slack, each from the cheapest layer that decides it. A state measured lately
    /// under the same clearances and margins is not measured again (`recent_states`).
    pub fn clearance(&mut self, q: &JointVector) -> Arc<StateClearance> {
        if self.mesh_distances_exact {
            return Arc::new(self.clearance_except(q, None));
        }
        let key = StateKey::new(
            q,
            self.settings.clearance_m,
            self.settings.self_clearance_m,
            self.margins_epoch,
        );
        if let Some(c) = self.recent.get(&key) {
            return Arc::clone(c);
        }
        let c = Arc::new(self.clearance_except(q, None));
        self.recent.insert(key, Arc::clone(&c));
        c
    }

    /// [`Self::clearance`] but for the capsules and pairs `settled` holds, whose slacks are
    /// taken from it unmeasured (and left out of the smallest distance): a motion's bisection
    /// knows them free all along the segment this state splits.
    fn clearance_except(&mut self, q: &JointVector, settled: Option<&Settled>) -> StateClearance {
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
        let tool = (f[DOF] * self.world.robot.chain.joint6_from_flange())
            .translation
            .vector
            .into();
        // World poses of a mesh robot's collision links, computed once per state and only
        // when some pair reaches the hull layer.
        let mut link_poses: Option<Vec<Isometry3>> = None;
        let decide = self.sphere_decides_beyond_m.min(self.lookahead);
        let robot = self.world.robot;
        // The capsules from the link poses the spheres are placed at, when they are.
        if decide.is_finite() {
            self.world.spheres.place(robot, &f, &mut self.placed);
            if !SphereModel::world_capsules(robot, &self.placed, &mut self.caps) {
                robot.capsules_world_from_frames(&f, &mut self.caps);
            }
        } else {
            self.placed.bounding.clear();
            robot.capsules_world_from_frames(&f, &mut self.caps);
        }
        let self_decide = decide.min(SPHERE_SELF_DECIDES_BEYOND_M);
        let mut min_distance = f64::INFINITY;
        let n = self.caps.len();
        let mut obstacle_slack = vec![f64::INFINITY; n];
        let mut nearest_obstacle = vec![0; n];
        for ci in 0..n {
            if let Some((slack, j)) = settled.and_then(|s| s.obstacle[ci]) {
                obstacle_slack[ci] = slack;
                nearest_obstacle[ci] = j;
                continue;
            }
            let c = self.obstacle_clearance(ci);
            for j in 0..self.world.scene.len() {
                if self.world.contact_allowed(ci, j) {
                    continue;
                }
                let d = self.obstacle_distance(ci, j, &f, &mut link_poses, c, c + decide);
                if d - c < obstacle_slack[ci] {
                    obstacle_slack[ci] = d - c;
                    nearest_obstacle[ci] = j;
                }
                min_distance = min_distance.min(d);
            }
        }
        let self_slack = (0..self.world.self_pairs.len())
            .map(|k| {
                if let Some(slack) = settled.and_then(|s| s.self_pairs[k]) {
                    return slack;
                }
                let sc = self.self_clearance(k);
                self.self_distance(k, q, &f, &mut link_poses, sc, sc + self_decide) - sc
            })
            .collect();
        self.measured_self.next_state();
        StateClearance {
            obstacle_slack,
            nearest_obstacle,
            self_slack,
            tool,
            min_distance,
        }
    }

    /// Capsule layer: distance from capsule `ci` (world pose in the buffer) to obstacle `j`,
    /// exact below its clearance `c` + lookahead, a lower bound above it. For a mesh robot a
    /// lower bound of its hulls' distance.
    fn capsule_obstacle_distance(&self, ci: usize, j: usize, c: f64) -> f64 {
        let cutoff = c + self.lookahead;
        self.world
            .capsule_obstacle(ci, &self.caps[ci], j, cutoff)
            .0
            .distance
    }

    /// Hull layer: distance from a mesh robot's collision link `ci` to obstacle `j`, exact
    /// below its clearance `c` + hull margin, never above the true distance.
    fn hull_obstacle_distance(
        &self,
        cm: &CollisionModel,
        poses: &[Isometry3],
        ci: usize,
        j: usize,
        c: f64,
    ) -> f64 {
        let cutoff = c + self.hull_margin;
        cm.link_obstacle_distance(poses, ci, &self.world.scene.obstacles()[j].raw, cutoff)
    }

    /// Link `ci` to obstacle `j`, which it must keep `c` from: the spheres where their bound
    /// reaches `sphere_decide_m` (infinite: sphere layer off), the capsule bound, then the
    /// hulls of a mesh robot where the capsule's slack is below the hull margin.
    fn obstacle_distance(
        &mut self,
        ci: usize,
        j: usize,
        f: &[Isometry3; DOF + 1],
        link_poses: &mut Option<Vec<Isometry3>>,
        c: f64,
        sphere_decide_m: f64,
    ) -> f64 {
        if sphere_decide_m.is_finite() {
            if let Some(lb) =
                self.world
                    .sphere_obstacle_bound(&mut self.placed, ci, j, sphere_decide_m)
            {
                return lb;
            }
        }
        let bound = self.capsule_obstacle_distance(ci, j, c);
        match &self.world.robot.collision {
            Some(cm) if bound - c < self.hull_margin => {
                let poses = link_poses.get_or_insert_with(|| cm.link_poses_from_frames(f));
                // Both are lower bounds of the hull distance: keep the better one.
                let hull = self.hull_obstacle_distance(cm, poses, ci, j, c).max(bound);
                // Mesh layer: only where the hulls would refuse the pair.
                let obs = &self.world.scene.obstacles()[j].raw;
                cm.refined_obstacle_distance(poses, ci, obs, hull, c, !self.mesh_distances_exact)
            }
            _ => bound,
        }
    }

    /// Self pair `k` of the checked pairs at `q`, which must keep `sc` apart: the capsule
    /// distance, then for a mesh robot whose capsules overlap within `sc`, a distance
    /// remembered from a recent state or the spheres, where their bound reaches
    /// `sphere_decide_m`, else the hulls (capsule k = collision link k).
    fn self_distance(
        &mut self,
        k: usize,
        q: &JointVector,
        f: &[Isometry3; DOF + 1],
        link_poses: &mut Option<Vec<Isometry3>>,
        sc: f64,
        sphere_decide_m: f64,
    ) -> f64 {
        let (a, b) = self.world.self_pairs[k];
        let bound = crate::geometry::distance_capsule_capsule(&self.caps[a], &self.caps[b]);
        let robot = self.world.robot;
        match &robot.collision {
            // Bounding capsules of neighbouring links overlap by design: they decide nothing.
            Some(cm) if bound < sc => {
                if sphere_decide_m.is_finite() {
                    let reach = &self.world.pair_reach[k];
                    // The map's fine cells too, not just enough to decide: the slack sizes
                    // the motion certificates, and the coarse cells' would shorten them.
                    let remembered = (self.measured_self.lower_bound(k, reach, q))
                        .max(self.world.pair_map_bound(k, q, f64::INFINITY));
                    if remembered >= sphere_decide_m {
                        return remembered;
                    }
                    if let Some(lb) =
                        self.world
                            .sphere_pair_bound(&mut self.placed, a, b, sphere_decide_m)
                    {
                        self.measured_self.remember(k, q, lb);
                        return lb;
                    }
                }
                let poses = link_poses.get_or_insert_with(|| cm.link_poses_from_frames(f));
                let hull = cm.pair_distance(poses, a, b, sc + HULL_MARGIN_M);
                // Mesh layer: only where the hulls would refuse the pair.
                let witnesses = &mut self.pair_witnesses[k];
                let d = cm.refined_pair_distance(
                    poses,
                    (a, b),
                    hull,
                    sc,
                    sc + HULL_MARGIN_M,
                    witnesses,
                );
                self.measured_self.remember(k, q, d);
                d
            }
            _ => bound,
        }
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

    /// [`ArmWorld::pair_motion_bound`]: how much the distance between the bodies of checked
    /// self pair `k` can change along the straight motion `qa → qb`.
    #[must_use]
    #[inline]
    pub fn pair_motion_bound(&self, k: usize, qa: &JointVector, qb: &JointVector) -> f64 {
        self.world.pair_motion_bound(k, qa, qb)
    }

    /// Marks in `certified` the capsules and self pairs the motion bound certifies free along
    /// `qa → qb` (ends' clearances `a`, `b`); true when that is all of them. A pair certified
    /// on a segment is free on every part of it, so the pairs already marked (on an enclosing
    /// segment) are not tested again.
    fn certify(
        &self,
        qa: &JointVector,
        qb: &JointVector,
        a: &StateClearance,
        b: &StateClearance,
        certified: &mut Certified,
    ) -> bool {
        let mut all = true;
        for (c, done) in certified.obstacle.iter_mut().enumerate() {
            if !*done {
                let m = self.world.motion_bound(c, qa, qb);
                *done = a.obstacle_slack[c] + b.obstacle_slack[c] >= m;
                all &= *done;
            }
        }
        for (k, done) in certified.self_pairs.iter_mut().enumerate() {
            if !*done {
                let m = self.pair_motion_bound(k, qa, qb);
                *done = a.self_slack[k] + b.self_slack[k] >= m;
                all &= *done;
            }
        }
        all
    }

    /// The slacks the midpoint of `qa → qb` (ends' clearances `a`, `b`) takes unmeasured for
    /// the pairs `certified` marks, into `out` (sized like `certified`): a pair's slack
    /// anywhere on the segment is at least an end's slack less its motion bound from that
    /// end, half the segment's at the midpoint, and at least 0 (certified: `a + b ≥ bound`).
    /// Only the marks certify the halves.
    fn settle(
        &self,
        (qa, qb): (&JointVector, &JointVector),
        a: &StateClearance,
        b: &StateClearance,
        certified: &Certified,
        out: &mut Settled,
    ) {
        let lower = |x: f64, y: f64, bound: f64| (x.max(y) - 0.5 * bound).max(0.0);
        for (c, (&done, o)) in certified.obstacle.iter().zip(&mut out.obstacle).enumerate() {
            *o = done.then(|| {
                let m = self.world.motion_bound(c, qa, qb);
                let slack = lower(a.obstacle_slack[c], b.obstacle_slack[c], m);
                (slack, a.nearest_obstacle[c])
            });
        }
        for (k, (&done, o)) in certified
            .self_pairs
            .iter()
            .zip(&mut out.self_pairs)
            .enumerate()
        {
            *o = done.then(|| {
                let m = self.pair_motion_bound(k, qa, qb);
                lower(a.self_slack[k], b.self_slack[k], m)
            });
        }
    }

    /// Validates the straight joint motion `qa → qb` (ends assumed within limits, which makes
    /// the whole motion within limits). `ca`, `cb` are the ends' clearances. Returns
    /// `Ok(min_distance)` or `Err(fault)`.
    fn motion(
        &mut self,
        qa: &JointVector,
        qb: &JointVector,
        ca: Arc<StateClearance>,
        cb: Arc<StateClearance>,
        min_d: &mut f64,
    ) -> Result<(), StateFault> {
        // Explicit stack of (qa, qb, ca, cb, the pairs certified on an enclosing segment);
        // depth is bounded by the resolution.
        let (n_capsules, n_pairs) = (self.world.n_capsules(), self.world.self_pairs.len());
        let none = Certified {
            obstacle: vec![false; n_capsules],
            self_pairs: vec![false; n_pairs],
        };
        // Filled anew for each midpoint; the ends' clearances shared by the two halves.
        let mut settled = Settled {
            obstacle: vec![None; n_capsules],
            self_pairs: vec![None; n_pairs],
        };
        let mut stack: Vec<Segment> = vec![(*qa, *qb, ca, cb, none)];
        let mut guard = 0usize;
        while let Some((a, b, sa, sb, mut certified)) = stack.pop() {
            guard += 1;
            if guard > 2_000_000 {
                // Unreachable at any sane resolution; refuse rather than certify.
                let c = self.clearance(&a);
                return Err(self.collision_fault(&c).unwrap_or(StateFault::Obstacle {
                    link: 0,
                    capsule: 0,
                    obstacle: 0,
                    distance_m: c.min_distance,
                }));
            }
            if self.certify(&a, &b, &sa, &sb, &mut certified) {
                continue;
            }
            let max_dq = (0..DOF).map(|i| (b[i] - a[i]).abs()).fold(0.0, f64::max);
            let tool_step = (sb.tool - sa.tool).norm();
            if max_dq <= self.settings.joint_step_rad && tool_step <= self.settings.tool_step_m {
                // At resolution: both ends were checked valid before being pushed.
                continue;
            }
            let m: JointVector = std::array::from_fn(|i| 0.5 * (a[i] + b[i]));
            let sm = if self.settle_certified {
                self.settle((&a, &b), &sa, &sb, &certified, &mut settled);
                Arc::new(self.clearance_except(&m, Some(&settled)))
            } else {
                certified.clear();
                self.clearance(&m)
            };
            *min_d = min_d.min(sm.min_distance);
            if let Some(f) = self.collision_fault(&sm) {
                return Err(f);
            }
            stack.push((m, b, Arc::clone(&sm), sb, certified.clone()));
            stack.push((a, m, sa, sm, certified));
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
            if let Err(f) = self.motion(&w[0], &w[1], prev, Arc::clone(&next), &mut min_d) {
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

    /// [`Self::path`] with each capsule's obstacle clearance and each self pair's clearance
    /// raised by its entry of `margins` (a missing entry adds nothing).
    pub fn path_with_margins(
        &mut self,
        path: &[JointVector],
        margins: ClearanceMargins,
    ) -> (PathReport, ClearanceMargins) {
        let any = !(margins.obstacle_m.is_empty() && margins.self_m.is_empty());
        self.margins_set += 1;
        self.margins_epoch = if any { self.margins_set } else { 0 };
        self.margins = margins;
        let report = self.path(path);
        self.margins_epoch = 0;
        (report, std::mem::take(&mut self.margins))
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

    /// Batches move a validator into a worker thread: nothing in it may tie it to one.
    #[test]
    fn a_validator_is_send_and_sync() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<Validator<'static>>();
    }

    /// A state measured before [`Validator::exact`] is measured again after it: the lower
    /// bounds the layered check keeps for far pairs are not the exact distances asked for.
    #[test]
    fn an_exact_validator_does_not_answer_from_states_measured_before() {
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        let new = || Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let mut reused = 0;
        for k in 0..20 {
            let q: JointVector =
                std::array::from_fn(|i| START[i] + 0.1 * f64::from(k) * (i as f64 - 2.5));
            let mut v = new();
            let layered = v.clearance(&q).min_distance;
            let mut v = v.exact();
            let after = v.clearance(&q).min_distance;
            let fresh = new().exact().clearance(&q).min_distance;
            assert_eq!(after.to_bits(), fresh.to_bits(), "state {k}");
            reused += usize::from(layered != fresh);
        }
        assert!(
            reused > 0,
            "no state where the layered bound differs from the exact distance"
        );
    }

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

    /// A margin raises one capsule's (or one self pair's) clearance only: the state fails
    /// when the margin passes that body's slack, naming it and its distance, and passes with
    /// the same margin on another body; after the call the margins are gone.
    #[test]
    fn margins_raise_one_bodys_clearance() {
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        // Exact distances: a slack is then the distance itself, not a bound of it.
        let mut v =
            Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default()).exact();
        let c = v.clearance(&START);
        let n = v.world.n_capsules();
        let near = (0..n)
            .min_by(|&a, &b| c.obstacle_slack[a].total_cmp(&c.obstacle_slack[b]))
            .unwrap();
        let slack = c.obstacle_slack[near];
        assert!(slack > 0.0 && slack < 1.0, "{slack}");
        let far = (0..n)
            .find(|&k| c.obstacle_slack[k] > slack + 0.01)
            .unwrap();
        let on = |k: usize| ClearanceMargins {
            obstacle_m: (0..n)
                .map(|i| if i == k { slack + 1e-4 } else { 0.0 })
                .collect(),
            self_m: Vec::new(),
        };
        let (r, _) = v.path_with_margins(&[START], on(near));
        assert!(!r.valid);
        match r.fault {
            Some(StateFault::Obstacle {
                capsule,
                distance_m,
                ..
            }) => {
                assert_eq!(capsule, near);
                assert!(
                    (distance_m - slack).abs() < 1e-12,
                    "{distance_m} vs {slack}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(v.path_with_margins(&[START], on(far)).0.valid);
        assert!(v.path(&[START]).valid);
        let k = (0..c.self_slack.len())
            .min_by(|&a, &b| c.self_slack[a].total_cmp(&c.self_slack[b]))
            .unwrap();
        let self_on = ClearanceMargins {
            obstacle_m: Vec::new(),
            self_m: (0..c.self_slack.len())
                .map(|i| if i == k { c.self_slack[k] + 1e-4 } else { 0.0 })
                .collect(),
        };
        let (r, _) = v.path_with_margins(&[START], self_on);
        assert!(
            matches!(r.fault, Some(StateFault::SelfCollision { capsules, .. })
            if capsules == v.world.self_pairs[k])
        );
    }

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
    /// on the exact hulls (checked by the collision model's own GJK queries), or where they
    /// touch, on the meshes (its mesh queries).
    /// Four shelf boards, a post and a table about a UR5 + Robotiq.
    fn shelf_scene() -> Scene {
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
        Scene::new(boxes, 0.0).unwrap()
    }

    /// The UR5 + Robotiq, [`shelf_scene`], a 15 mm clearance.
    fn ur5_robotiq_on_shelves() -> (RobotModel, Scene, ValidationSettings) {
        let settings = ValidationSettings {
            clearance_m: 0.015,
            ..ValidationSettings::default()
        };
        (
            super::super::link_distance::tests::ur5_robotiq(),
            shelf_scene(),
            settings,
        )
    }

    /// The self pairs' distance maps change no verdict: random states and motions of the
    /// UR5 with its Robotiq gripper among shelves, judged with the maps and without them
    /// (every pair measured), get the same faults and verdicts, and the sphere screen with
    /// them never calls free a state the validator without them refuses.
    #[test]
    fn pair_distance_maps_change_no_verdict() {
        use crate::arm::state_screen::StateScreen;
        use rand::{Rng, SeedableRng};
        let (robot, scene, settings) = ur5_robotiq_on_shelves();
        let mapped_world = ArmWorld::new(&robot, &scene);
        assert!(mapped_world.pair_maps.iter().any(Option::is_some));
        let mut mapped = Validator::new(mapped_world, settings);
        let mut measured = Validator::new(ArmWorld::without_pair_maps(&robot, &scene), settings);
        let mut screen = StateScreen::new(&mapped, 0.1, 0.05);
        let lim = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let (mut refused, mut self_faults) = (0, 0);
        for s in 0..600 {
            // Half anywhere, half folded about the shoulder and wrists, where the mapped
            // pairs come near.
            let q: JointVector = std::array::from_fn(|i| {
                if s % 2 == 0 || i == 0 || i == 5 {
                    rng.gen_range(lim[i].0.max(-3.2)..=lim[i].1.min(3.2))
                } else {
                    rng.gen_range(-2.6..2.6)
                }
            });
            let (a, b) = (mapped.state_fault(&q), measured.state_fault(&q));
            assert_eq!(a.is_some(), b.is_some(), "{q:?}: {a:?} vs {b:?}");
            refused += usize::from(b.is_some());
            self_faults += usize::from(matches!(b, Some(StateFault::SelfCollision { .. })));
            if b.is_some() {
                // The screen with the maps; what it leaves undecided, the validator without.
                assert!(!screen.motion_free(&mut measured, &q, &q), "{q:?}");
            }
            let qb: JointVector = std::array::from_fn(|i| {
                (q[i] + rng.gen_range(-0.3..0.3)).clamp(lim[i].0, lim[i].1)
            });
            if a.is_none() && s % 4 == 1 {
                assert_eq!(
                    mapped.motion_valid(&q, &qb),
                    measured.motion_valid(&q, &qb),
                    "{q:?} -> {qb:?}"
                );
            }
        }
        assert!(refused > 50 && self_faults > 5, "{refused} {self_faults}");
        let used: usize = (mapped.world.pair_maps.iter().flatten())
            .map(|m| m.measured_cells())
            .sum();
        assert!(used > 100, "{used}");
    }

    #[test]
    fn pairs_certified_on_a_segment_are_not_measured_inside_it_and_change_no_verdict() {
        // The same motions checked with every pair measured at every midpoint: the same
        // verdicts and faults, never more states.
        use rand::{Rng, SeedableRng};
        let (robot, scene, settings) = ur5_robotiq_on_shelves();
        let mut settling = Validator::new(ArmWorld::new(&robot, &scene), settings);
        let mut measuring = Validator::new(ArmWorld::new(&robot, &scene), settings);
        measuring.settle_certified = false;
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut valid, mut invalid, mut fewer) = (0, 0, 0);
        while valid < 10 || invalid < 10 {
            let qa: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let qb: JointVector = std::array::from_fn(|i| qa[i] + rng.gen_range(-1.5..1.5));
            if !(settling.state_valid(&qa) && settling.state_valid(&qb)) {
                continue;
            }
            let (a, b) = (settling.path(&[qa, qb]), measuring.path(&[qa, qb]));
            assert_eq!(
                (a.valid, a.first_bad_segment, a.fault),
                (b.valid, b.first_bad_segment, b.fault),
                "{qa:?} -> {qb:?}"
            );
            // A midpoint's measured slack may be below what certification proves there (a
            // lower bound), so measuring every pair can split where settling does not.
            assert!(a.states_checked <= b.states_checked, "{a:?} {b:?}");
            fewer += usize::from(a.states_checked < b.states_checked);
            if a.valid {
                valid += 1;
            } else {
                invalid += 1;
            }
        }
        assert!(fewer > 0, "settling saved no state");
    }

    #[test]
    fn ur5_robotiq_states_accepted_with_spheres_are_free_on_the_hulls() {
        use rand::{Rng, SeedableRng};
        let robot = super::super::link_distance::tests::ur5_robotiq();
        let scene = shelf_scene();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        let (mut valid, mut invalid, mut mesh_judged) = (0, 0, 0);
        for _ in 0..300 {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            if v.state_valid(&q) {
                valid += 1;
                // Every hull contact of an accepted state is a pair the meshes keep apart.
                let poses = cm.link_poses(&robot.chain, &q);
                let hulls = cm.state_clearance(&robot.chain, &q, &scene, 0.0);
                for p in hulls.obstacles.iter().chain(&hulls.self_pairs) {
                    let d = p.gap.distance_m;
                    let mesh = match p.other {
                        crate::robot::Other::Link(j) => {
                            cm.mesh_pair_distance(&poses, p.link, j, d, 1.0)
                        }
                        crate::robot::Other::Obstacle(o) => {
                            let obs = &scene.obstacles()[o].raw;
                            cm.mesh_obstacle_distance(&poses, p.link, obs, d, None)
                        }
                    };
                    assert!(mesh > 0.0, "{q:?} accepted but {p:?}, mesh {mesh}");
                    mesh_judged += 1;
                }
            } else {
                invalid += 1;
            }
        }
        assert!(
            valid > 30 && invalid > 30,
            "{valid} valid, {invalid} invalid"
        );
        // Some accepted states are ones only the meshes accept.
        assert!(mesh_judged > 0, "{mesh_judged}");
    }
    /// A contact the scene's matrix allows is not measured (the base in its pedestal), and an
    /// allowed pair masks no other link touching the same object.
    #[test]
    fn allowed_contacts_skip_only_their_pairs() {
        use crate::arm::body_name;
        use crate::geometry::SceneAcm;
        let robot = RobotModel::aubo_i10();
        let mut caps = vec![(Point3::origin(), Point3::origin(), 0.0); robot.capsules.len()];
        robot.capsules_world_into(&START, &mut caps);
        let base = body_name(&robot, 0).to_owned();
        let cube = |c: Point3| {
            ConvexPolyhedron::from_box(&c, &Vector3::new(0.04, 0.04, 0.04), &Rotation3::identity())
                .unwrap()
        };
        let allow = |on: bool| {
            let names = vec![base.clone(), "pedestal".to_owned()];
            SceneAcm::new(&names, &[vec![false, on], vec![on, false]], &[], &[]).unwrap()
        };
        let scene = |boxes: Vec<ConvexPolyhedron>, on: bool| {
            let n = boxes.len();
            Scene::new(boxes, 0.0)
                .unwrap()
                .with_names_and_acm(vec!["pedestal".to_owned(); n], allow(on))
                .unwrap()
        };
        let on_base: Vec<usize> = (0..robot.capsules.len())
            .filter(|&c| body_name(&robot, c) == base)
            .collect();
        // Under the base capsule's lower end, 2 cm into it (a pedestal's top).
        let (p0, p1, r) = caps[0];
        let low = if p0.z < p1.z { p0 } else { p1 };
        let under = low - Vector3::z() * r;
        // A cube at the base capsule's end: without the entry a base body touches it.
        let touching = scene(vec![cube(under)], false);
        let mut v = Validator::new(
            ArmWorld::new(&robot, &touching),
            ValidationSettings::default(),
        );
        let c = v.clearance(&START);
        assert!(c.obstacle_slack[0] < 0.0);
        let Some(StateFault::Obstacle { capsule, .. }) = v.state_fault(&START) else {
            panic!("{:?}", v.state_fault(&START))
        };
        assert!(on_base.contains(&capsule) || c.obstacle_slack[capsule] < 0.0);
        // With it the base's bodies measure nothing, and nothing else touches the cube here.
        let allowed = scene(vec![cube(under)], true);
        let mut v = Validator::new(
            ArmWorld::new(&robot, &allowed),
            ValidationSettings::default(),
        );
        let c = v.clearance(&START);
        for &b in &on_base {
            assert_eq!(c.obstacle_slack[b], f64::INFINITY);
        }
        assert!(
            v.state_fault(&START).is_none(),
            "{:?}",
            v.state_fault(&START)
        );
        assert!(v
            .world
            .allowed
            .named
            .contains(&(base.clone(), "pedestal".to_owned())));
        // The same object through the last link's capsule is still a fault, naming that link.
        let last = robot.capsules.len() - 1;
        let mid = nalgebra::center(&caps[last].0, &caps[last].1);
        let through = scene(vec![cube(under), cube(mid)], true);
        let mut v = Validator::new(
            ArmWorld::new(&robot, &through),
            ValidationSettings::default(),
        );
        let Some(StateFault::Obstacle {
            capsule, obstacle, ..
        }) = v.state_fault(&START)
        else {
            panic!("{:?}", v.state_fault(&START))
        };
        assert!(!on_base.contains(&capsule));
        assert_eq!(obstacle, 1);
    }
}

/// The hull layer on the UR5 + Robotiq read with its meshes.
#[cfg(test)]
pub(crate) mod mesh_tests {
    pub(crate) use super::super::link_distance::tests::ur5_robotiq;
    use super::*;
    use crate::geometry::{ConvexPolyhedron, Scene};
    use crate::kinematics::RobotModel;
    use crate::math::{Point3, Rotation3, Vector3};

    const Q: JointVector = [0.3, -1.2, 1.0, -1.4, -1.57, 0.2];

    fn cube(center: Point3, side_m: f64) -> Scene {
        let b = ConvexPolyhedron::from_box(
            &center,
            &Vector3::new(side_m, side_m, side_m),
            &Rotation3::identity(),
        )
        .unwrap();
        Scene::new(vec![b], 0.0).unwrap()
    }

    /// The index of the collision link called `name`.
    fn collision_link(cm: &CollisionModel, name: &str) -> usize {
        cm.links().iter().position(|l| l.name == name).unwrap()
    }

    /// A 1 cm cube inside the forearm's bounding capsule but clear of its hull, found by
    /// walking out from the capsule axis: `(scene, hull distance)`.
    fn cube_between_capsule_and_hull(robot: &RobotModel, li: usize) -> (Scene, f64) {
        let mut caps = vec![(Point3::origin(), Point3::origin(), 0.0); robot.capsules.len()];
        robot.capsules_world_into(&Q, &mut caps);
        let (p0, p1, r) = caps[li];
        let axis = (p1 - p0).normalize();
        let cm = robot.collision.as_ref().unwrap();
        let poses = cm.link_poses(&robot.chain, &Q);
        for k in 0..64 {
            let a = f64::from(k) * std::f64::consts::TAU / 64.0;
            let side = axis.cross(&Vector3::z()).normalize();
            let n = side * a.cos() + axis.cross(&side) * a.sin();
            let mid = nalgebra::center(&p0, &p1);
            // Cube centre 2 mm + half-diagonal inside the capsule surface.
            let scene = cube(mid + n * (r - 0.002 - 0.0087), 0.01);
            let d = cm.link_obstacle_distance(&poses, li, &scene.obstacles()[0].raw, 1.0);
            if d > 0.005 {
                return (scene, d);
            }
        }
        panic!("the forearm hull fills its capsule in every direction");
    }

    #[test]
    fn an_obstacle_inside_the_capsule_but_clear_of_the_hull_is_free() {
        let robot = ur5_robotiq();
        let cm = robot.collision.as_ref().unwrap();
        let li = collision_link(cm, "forearm_link");
        let (scene, hull_d) = cube_between_capsule_and_hull(&robot, li);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let c = v.clearance(&Q);
        // The capsule layer alone would refuse this state.
        assert!(v.capsule_obstacle_distance(li, 0, v.settings.clearance_m) < 0.0);
        assert!(v.state_fault(&Q).is_none(), "{:?}", v.state_fault(&Q));
        // The hull distance is what the slack says, and what the other hull query says.
        assert!((c.obstacle_slack[li] - hull_d).abs() < 1e-12);
        let poses = cm.link_poses(&robot.chain, &Q);
        let nearest = cm.obstacle_clearances(&poses, &scene, 1.0);
        let other = nearest.iter().find(|p| p.link == li).unwrap();
        assert!((other.gap.distance_m - hull_d).abs() < 1e-9);
        // A clearance beyond the hull distance is judged on the mesh (never nearer than the
        // hull); beyond the mesh distance too, it is a fault naming the link and the obstacle.
        let mesh_d = cm.mesh_obstacle_distance(&poses, li, &scene.obstacles()[0].raw, hull_d, None);
        assert!(mesh_d >= hull_d, "{mesh_d} < {hull_d}");
        v.settings.clearance_m = mesh_d + 0.01;
        let f = v.state_fault(&Q).unwrap();
        let StateFault::Obstacle {
            capsule,
            obstacle,
            distance_m,
            ..
        } = f
        else {
            panic!("{f:?}")
        };
        assert_eq!(obstacle, 0);
        assert!(distance_m <= mesh_d + 1e-12, "{distance_m} > {mesh_d}");
        // The farthest-inside part of the forearm's capsule may belong to a neighbour link:
        // whichever link it is, it is the one nearer than the clearance.
        assert!(v.clearance(&Q).obstacle_slack[capsule] < 0.0);
        assert!(f.describe(&robot).contains("collision link '"));
    }

    /// Motions certified by the bisection stay clear at every densely sampled state, judged
    /// by the model's own nearest-obstacle query on the hulls, then its mesh query where the
    /// hull is nearer than the clearance (not the validator's layers).
    #[test]
    fn certified_motions_near_a_hull_are_free_when_densely_sampled() {
        let robot = ur5_robotiq();
        let cm = robot.collision.as_ref().unwrap();
        let li = collision_link(cm, "forearm_link");
        let (scene, _) = cube_between_capsule_and_hull(&robot, li);
        let settings = ValidationSettings {
            clearance_m: 0.002,
            ..ValidationSettings::default()
        };
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), settings);
        let (mut valid, mut invalid) = (0, 0);
        for k in 0..40 {
            let t = f64::from(k);
            let qb: JointVector =
                std::array::from_fn(|i| Q[i] + 0.3 * ((t + 1.0) * (i as f64 + 1.3)).sin());
            if !v.state_valid(&qb) {
                continue;
            }
            if !v.motion_valid(&Q, &qb) {
                invalid += 1;
                continue;
            }
            valid += 1;
            for s in 0..=400 {
                let u = f64::from(s) / 400.0;
                let q: JointVector = std::array::from_fn(|i| Q[i] + u * (qb[i] - Q[i]));
                let poses = cm.link_poses(&robot.chain, &q);
                for p in cm.obstacle_clearances(&poses, &scene, 0.01) {
                    // Where the hull is nearer than the clearance, the mesh judges.
                    let d = cm.mesh_obstacle_distance(
                        &poses,
                        p.link,
                        &scene.obstacles()[0].raw,
                        p.gap.distance_m,
                        None,
                    );
                    assert!(d >= 0.002 - 1e-9, "motion {k} at {u}: {d} {p:?}");
                }
            }
        }
        assert!(valid > 0 && invalid > 0, "{valid} valid, {invalid} invalid");
    }

    /// The relative motion bound of every checked self pair of the UR5 + Robotiq holds: no
    /// vertex of the outer body's hulls moves farther than it in the inner body's frame along
    /// straight joint motions (sampled at 10 points), and it is far below the sum of the two
    /// bodies' world bounds for some pairs (which it can never exceed: it sums part of one).
    #[test]
    fn pair_motion_bound_is_an_upper_bound() {
        use rand::{Rng, SeedableRng};
        let robot = ur5_robotiq();
        let scene = Scene::new(Vec::new(), 0.0).unwrap();
        let v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(34);
        let (mut tightest, mut loosest_ratio) = (0.0f64, 1.0f64);
        // The hull distance (clamped at contact), judged with a cutoff far beyond the arm.
        let distance = |poses: &[Isometry3], (a, b): (usize, usize)| {
            cm.pair_distance(poses, a, b, 10.0).max(0.0)
        };
        for _ in 0..60 {
            let qa: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let qb: JointVector = std::array::from_fn(|i| qa[i] + rng.gen_range(-0.4..0.4));
            let pa = cm.link_poses(&robot.chain, &qa);
            for s in 1..=10 {
                let t = f64::from(s) / 10.0;
                let q: JointVector = std::array::from_fn(|i| qa[i] + t * (qb[i] - qa[i]));
                let pq = cm.link_poses(&robot.chain, &q);
                for (k, &(p, o)) in v.world.self_pairs.iter().enumerate() {
                    let bound = v.pair_motion_bound(k, &qa, &q);
                    let change = (distance(&pq, (p, o)) - distance(&pa, (p, o))).abs();
                    assert!(change <= bound + 1e-9, "pair {p}-{o}: {change} > {bound}");
                    tightest = tightest.max(change / bound.max(1e-12));
                    let sum = v.world.motion_bound(p, &qa, &q) + v.world.motion_bound(o, &qa, &q);
                    if sum > 1e-6 {
                        loosest_ratio = loosest_ratio.min(bound / sum);
                    }
                }
            }
        }
        assert!(tightest > 0.3, "the bound is loose everywhere: {tightest}");
        assert!(
            loosest_ratio < 0.2,
            "never much below the world bounds: {loosest_ratio}"
        );
        // The base is round about the shoulder-pan axis: turning it alone barely changes the
        // base's distance to the upper arm, however far the upper arm swings.
        use crate::arm::body_name;
        let named = |n: &str| {
            (0..cm.links().len())
                .find(|&b| body_name(&robot, b) == n)
                .unwrap()
        };
        let (base, upper) = (named("base_link"), named("upper_arm_link"));
        let k = (v.world.self_pairs.iter())
            .position(|&pair| pair == (base, upper) || pair == (upper, base))
            .expect("base-upper arm is a checked pair");
        let (qa, mut qb) = ([0.0; DOF], [0.0; DOF]);
        qb[0] = 0.1;
        let pan_only = v.pair_motion_bound(k, &qa, &qb);
        assert!(
            pan_only < 0.3 * v.world.motion_bound(upper, &qa, &qb),
            "{pan_only} vs the upper arm's own motion {}",
            v.world.motion_bound(upper, &qa, &qb)
        );
    }

    /// bookshelf_thin_003's end states (benches/realistic.py, copied into tests/data): at one
    /// of them the forearm and wrist_2 hulls overlap while their meshes are apart.
    pub(crate) const BOOKSHELF_THIN_003_ENDS: [JointVector; 2] = [
        [
            -0.7960120708788905,
            -1.9444613423379855,
            -1.8739586702062716,
            0.6768273589544646,
            1.1236817622334296,
            -1.5707963267948968,
        ],
        [
            -0.6701660458598968,
            -1.9503832547790607,
            -0.674299697856571,
            2.624682952635633,
            -0.9978357372144367,
            0.0,
        ],
    ];

    #[test]
    fn a_state_whose_hulls_touch_but_meshes_do_not_is_valid() {
        let robot = ur5_robotiq();
        let cm = robot.collision.as_ref().unwrap();
        let (fa, w2) = (
            collision_link(cm, "forearm_link"),
            collision_link(cm, "wrist_2_link"),
        );
        assert!(cm.pair_indices().contains(&(fa.min(w2), fa.max(w2))));
        let hull_at = |q: &JointVector| {
            let poses = cm.link_poses(&robot.chain, q);
            (cm.pair_distance(&poses, fa, w2, 1.0), poses)
        };
        let q = BOOKSHELF_THIN_003_ENDS
            .iter()
            .find(|q| hull_at(q).0 < 0.0)
            .expect("one end's forearm and wrist_2 hulls overlap");
        let (hull, poses) = hull_at(q);
        let mesh = cm.mesh_pair_distance(&poses, fa, w2, hull, 1.0);
        assert!(mesh > 0.0, "hull {hull}, mesh {mesh}");
        let empty = Scene::new(Vec::new(), 0.0).unwrap();
        let mut v = Validator::new(ArmWorld::new(&robot, &empty), ValidationSettings::default());
        assert!(v.state_fault(q).is_none(), "{:?}", v.state_fault(q));
        let k = v
            .world
            .self_pairs
            .iter()
            .position(|&p| p == (fa.min(w2), fa.max(w2)))
            .unwrap();
        assert!((v.clearance(q).self_slack[k] - mesh).abs() < 1e-12);
        // Asked for more self clearance than the meshes have, the pair is a fault again.
        v.settings.self_clearance_m = mesh + 0.001;
        assert!(matches!(
            v.state_fault(q),
            Some(StateFault::SelfCollision { .. })
        ));
    }

    /// A cube in the forearm's hull: refused where it is inside the mesh's solid (its surface
    /// distance is positive: only the inside test sees it), accepted where it is only in the
    /// hull's concave excess.
    #[test]
    fn an_obstacle_in_the_hull_is_judged_on_the_mesh() {
        let robot = ur5_robotiq();
        let cm = robot.collision.as_ref().unwrap();
        let poses = cm.link_poses(&robot.chain, &Q);
        let mut inside_found = false;
        let mut excess_found = false;
        for name in [
            "forearm_link",
            "upper_arm_link",
            "shoulder_link",
            "wrist_1_link",
        ] {
            let li = collision_link(cm, name);
            let link = &cm.links()[li];
            let m = &link.meshes[0];
            let world_from_mesh = poses[li] * m.link_from_mesh;
            for v in m.mesh.spec().vertices.iter().step_by(7) {
                // Points 1 cm and 3 cm inward along the direction to the hull's centre.
                let vw = world_from_mesh * Point3::from(*v);
                let c = poses[li] * link.bounding_sphere.center;
                for t in [0.01, 0.03] {
                    let p = vw + (c - vw).normalize() * t;
                    let scene = cube(p, 0.002);
                    let obs = &scene.obstacles()[0].raw;
                    let hull = cm.link_obstacle_distance(&poses, li, obs, 1.0);
                    if hull >= 0.0 {
                        continue;
                    }
                    let best = cm.mesh_obstacle_distance(&poses, li, obs, hull, None);
                    let local = world_from_mesh.inverse_transform_point(&p);
                    let inside = m.mesh.contains_local_point(&local);
                    let mut val = Validator::new(
                        ArmWorld::new(&robot, &scene),
                        ValidationSettings::default(),
                    );
                    if inside && !inside_found {
                        inside_found = true;
                        assert!(best <= 0.0, "{name}: inside but {best}");
                        assert!(val.state_fault(&Q).is_some());
                    } else if !inside && best > 0.003 && !excess_found {
                        let c = val.clearance(&Q);
                        assert!((c.obstacle_slack[li] - best).abs() < 1e-12);
                        // Judged on the whole robot only where no other link is in the way.
                        if c.obstacle_slack.iter().all(|&s| s >= 0.0) {
                            excess_found = true;
                            assert!(val.state_fault(&Q).is_none(), "{:?}", val.state_fault(&Q));
                        }
                    }
                }
            }
        }
        assert!(
            inside_found && excess_found,
            "{inside_found} {excess_found}"
        );
    }
}
