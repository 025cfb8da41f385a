//! Link–obstacle and link–link distances (§3.1, Eq. 6-20) for the capsule model of an arm.
//!
//! Each link is a capsule (segment swept by a sphere); its distance to a convex obstacle is
//! the exact segment–polyhedron distance (GJK/EPA through parry, which covers the paper's
//! edge–edge / edge–face case analysis) minus the radius, signed (negative = penetration).
//! A cheap AABB lower bound skips GJK whenever it already exceeds the cutoff of interest.

use super::allowed_contacts::AllowedContacts;
use super::pair_distance_map::PairDistanceMap;
use crate::geometry::{
    box_box_distance, distance_bound_spheres_box, distance_bound_spheres_polyhedron,
    distance_bound_spheres_spheres, distance_capsule_capsule, distance_segment_box,
    distance_segment_polyhedron, ConvexPolyhedron, HalfSpaces, OrientedBox, Scene, SphereSoa,
    SPHERE_LANES,
};
use crate::kinematics::{JointVector, RobotModel, WorldCapsule, DOF};
use crate::math::Point3;
use crate::robot::{PlacedSpheres, SphereModel};

/// For capsule-only robots, capsules on frames closer than this are never checked against each
/// other: the coarse one-capsule-per-link models overlap there at ordinary configurations
/// (AUBO-i10: forearm and wrist-2 capsules by 5 mm at the paper's case-1 goal), so checking
/// them would reject feasible motions. Robots loaded with their meshes check every pair their
/// allowed-collision matrix does not allow: a capsule overlap there is settled by the exact
/// hulls ([`crate::arm::Validator`]). The potential field keeps to the pairs this far apart for
/// every robot (bounding capsules of neighbouring links overlap by design).
pub const SELF_CHECK_MIN_FRAME_GAP: usize = 3;

/// The closest approach between one link capsule and one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkObstacleDistance {
    /// Index into [`RobotModel::capsules`].
    pub capsule: usize,
    /// Index into [`Scene::obstacles`].
    pub obstacle: usize,
    /// Capsule surface to obstacle distance (m), negative for penetration.
    pub distance: f64,
    /// Closest point on the capsule axis (world).
    pub point_on_link: Point3,
    /// Closest point on the raw obstacle (world).
    pub point_on_obstacle: Point3,
}

/// `Σ_i |qb_i − qa_i| · reach_i` (m): how far anything within `reach_i` of each joint's
/// axis moves along the straight joint motion `qa → qb`.
#[must_use]
#[inline]
pub(crate) fn reach_motion(reach: &[f64; DOF], qa: &JointVector, qb: &JointVector) -> f64 {
    (0..DOF).map(|i| (qb[i] - qa[i]).abs() * reach[i]).sum()
}

/// Robot + scene with the precomputed bounds every check needs. Borrowed, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct ArmWorld<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The scene; distances use the raw obstacles.
    pub scene: &'a Scene,
    /// `reach[c][i]`: an upper bound on the distance from joint `i`'s axis to any point of
    /// body `c` — its collision shapes for a robot read with meshes, else the axis segment
    /// of its capsule — over all configurations (0 when the joint does not move it). A joint
    /// motion `Δq` moves body `c` by at most `Σ_i |Δq_i| reach[c][i]`.
    pub reach: Vec<[f64; DOF]>,
    /// Per checked self pair (`self_pairs`), per joint: how far (m per rad) turning the joint
    /// alone can change the two bodies' distance ([`Self::pair_motion_bound`]).
    pub pair_reach: Vec<[f64; DOF]>,
    /// Capsule pairs checked for self-collision: not in the robot's ignore list (same or
    /// adjacent frames, disabled pairs, the allowed-collision matrix of a mesh robot); for
    /// capsule-only robots also at least [`SELF_CHECK_MIN_FRAME_GAP`] joint frames apart.
    pub self_pairs: Vec<(usize, usize)>,
    /// Per checked self pair, its distance map where one or two joints move it
    /// ([`RobotModel::pair_distance_maps`]).
    pub pair_maps: Vec<Option<&'a PairDistanceMap>>,
    /// The pairs of `self_pairs` at least [`SELF_CHECK_MIN_FRAME_GAP`] frames apart: the
    /// potential field's self-collision terms.
    pub apf_self_pairs: Vec<(usize, usize)>,
    /// AABBs of the raw obstacles.
    obstacle_boxes: Vec<(Point3, Point3)>,
    /// The raw obstacles as half-spaces, for the sphere kernel.
    obstacle_half_spaces: Vec<HalfSpaces>,
    /// The raw obstacles that are boxes, for the exact (clamp) sphere kernel.
    obstacle_oriented_boxes: Vec<Option<OrientedBox>>,
    /// Spheres covering each capsule (body) of the robot: the first, cheapest layer.
    pub spheres: &'a SphereModel,
    /// The scene's allowed-collision matrix for this robot: body–obstacle pairs no query
    /// measures, body pairs removed from `self_pairs`.
    pub allowed: AllowedContacts,
}

impl<'a> ArmWorld<'a> {
    /// Precomputes reach bounds, self-collision pairs (the robot's matrix merged with the
    /// scene's), the allowed body–obstacle pairs and obstacle bounds. Names of the scene's
    /// matrix the robot does not know are kept in `allowed.unknown` (the planner refuses them).
    #[must_use]
    pub fn new(robot: &'a RobotModel, scene: &'a Scene) -> Self {
        let mut world = Self::without_pair_maps(robot, scene);
        let maps = robot.pair_distance_maps();
        world.pair_maps = (world.self_pairs.iter())
            .map(|pair| maps.iter().find(|m| m.pair == *pair))
            .collect();
        world
    }

    /// [`Self::new`] without the pairs' distance maps (what the maps are made from).
    #[must_use]
    pub(crate) fn without_pair_maps(robot: &'a RobotModel, scene: &'a Scene) -> Self {
        let allowed = AllowedContacts::resolve(robot, scene);
        let chain = &robot.chain;
        let joints = chain.joints();
        let links = chain.links();
        let spheres = robot.sphere_model();
        // The joint frame body `c` rides on (0 = base).
        let frame = |c: usize| links[robot.capsules[c].link].frame;
        let reach: Vec<[f64; DOF]> = (0..robot.capsules.len())
            .map(|c| {
                let k = frame(c);
                let local = spheres.body_reach(c);
                let mut r = [0.0; DOF];
                // Joint i (0-based) rotates frame i+1 and everything after it. The axis passes
                // through the origin of frame i+1; frame k's origin is at most
                // Σ_{m=i+1}^{k-1} |origin_m| away from it. For i = k − 1 the axis is fixed in
                // frame k: the body's distance from that line is exact, not its norm.
                for (i, ri) in r.iter_mut().enumerate() {
                    if i + 1 == k {
                        *ri = local.from_own_axis_m;
                    } else if i < k {
                        let chain_len: f64 = joints[i + 1..k]
                            .iter()
                            .map(|j| j.origin.translation.vector.norm())
                            .sum();
                        *ri = chain_len + local.from_origin_m;
                    }
                }
                r
            })
            .collect();
        // How far joint `i` at or beyond body `c`'s frame `k` is from its points: exact about
        // joint k's own axis (fixed in frame k), else the chain from frame k's origin to the
        // axis plus the body's reach from that origin.
        let reach_as_inner = |c: usize, i: usize| {
            let k = frame(c);
            let local = spheres.body_reach(c);
            if i == k {
                local.from_next_axis_m
            } else {
                let chain_len: f64 = joints[k..=i]
                    .iter()
                    .map(|j| j.origin.translation.vector.norm())
                    .sum();
                chain_len + local.from_origin_m
            }
        };
        let n = robot.capsules.len();
        let mut self_pairs = Vec::new();
        let mut apf_self_pairs = Vec::new();
        let exact_hulls = robot.collision.is_some();
        for i in 0..n {
            for j in i + 1..n {
                if robot.self_collision_ignore.contains(&(i, j)) || allowed.self_pair_allowed(i, j)
                {
                    continue;
                }
                let gap = links[robot.capsules[i].link]
                    .frame
                    .abs_diff(links[robot.capsules[j].link].frame);
                if gap >= SELF_CHECK_MIN_FRAME_GAP {
                    apf_self_pairs.push((i, j));
                }
                if gap >= SELF_CHECK_MIN_FRAME_GAP || exact_hulls {
                    self_pairs.push((i, j));
                }
            }
        }
        // Turning joint i alone (axis fixed in the inner body's frame when i is the first
        // joint between the two; in any case a rotation of one body relative to the other)
        // moves the outer body relative to the inner by at most its reach, which is the same
        // as the inner turning the other way: the smaller of the two bounds the distance's
        // change. Joints below the inner body's frame carry both rigidly.
        let pair_reach = (self_pairs.iter())
            .map(|&(p, q)| {
                let (inner, outer) = if frame(p) <= frame(q) { (p, q) } else { (q, p) };
                std::array::from_fn(|i| {
                    if i < frame(inner) {
                        0.0
                    } else {
                        reach[outer][i].min(reach_as_inner(inner, i))
                    }
                })
            })
            .collect();
        let obstacle_boxes = scene.obstacles().iter().map(|o| o.raw.aabb()).collect();
        let obstacle_half_spaces = scene
            .obstacles()
            .iter()
            .map(|o| HalfSpaces::of(&o.raw))
            .collect();
        let obstacle_oriented_boxes = scene
            .obstacles()
            .iter()
            .map(|o| OrientedBox::of(&o.raw))
            .collect();
        ArmWorld {
            robot,
            scene,
            reach,
            pair_reach,
            pair_maps: vec![None; self_pairs.len()],
            self_pairs,
            apf_self_pairs,
            obstacle_boxes,
            obstacle_half_spaces,
            obstacle_oriented_boxes,
            spheres,
            allowed,
        }
    }

    /// True when the scene's matrix allows body `b` to touch obstacle `j`: no distance
    /// between them is measured.
    #[must_use]
    #[inline]
    pub fn contact_allowed(&self, b: usize, j: usize) -> bool {
        self.allowed.obstacle_allowed(b, j)
    }

    /// Number of capsules.
    #[must_use]
    pub fn n_capsules(&self) -> usize {
        self.robot.capsules.len()
    }

    /// Upper bound on how far capsule `c` moves when the joints move from `qa` to `qb` in a
    /// straight line.
    #[must_use]
    #[inline]
    pub fn motion_bound(&self, c: usize, qa: &JointVector, qb: &JointVector) -> f64 {
        reach_motion(&self.reach[c], qa, qb)
    }

    /// A lower bound (m) on checked self pair `k`'s hull distance at `q` from its distance
    /// map (its fine cells only where the coarse ones give less than `wanted_m`), −∞
    /// without one.
    #[must_use]
    #[inline]
    pub fn pair_map_bound(&self, k: usize, q: &JointVector, wanted_m: f64) -> f64 {
        self.pair_maps[k].map_or(f64::NEG_INFINITY, |m| {
            m.lower_bound(self.robot, q, wanted_m)
        })
    }

    /// Upper bound on how much the distance between the bodies of checked self pair `k`
    /// changes along the straight motion `qa → qb` ([`Self::pair_reach`]): the joints below
    /// the inner body's frame carry both rigidly, and each joint from there turns one body
    /// relative to the other by at most the smaller of their reaches about it. Far below
    /// the sum of their world motions for neighbouring links as the shoulder swings, and
    /// below the outer body's motion for a body beside a joint it is round about (the base
    /// beside the shoulder).
    #[must_use]
    #[inline]
    pub fn pair_motion_bound(&self, k: usize, qa: &JointVector, qb: &JointVector) -> f64 {
        reach_motion(&self.pair_reach[k], qa, qb)
    }

    /// World capsules at `q` into `out` (resized to the number of capsules).
    pub fn capsules_at(&self, q: &JointVector, out: &mut Vec<WorldCapsule>) {
        out.resize(
            self.robot.capsules.len(),
            (Point3::origin(), Point3::origin(), 0.0),
        );
        self.robot.capsules_world_into(q, out);
    }

    /// Distance lower bound between capsule `cap` and obstacle `j` from bounding boxes.
    #[must_use]
    #[inline]
    pub fn aabb_lower_bound(&self, cap: &WorldCapsule, j: usize) -> f64 {
        let (lo, hi) = &self.obstacle_boxes[j];
        let slo = cap.0.inf(&cap.1);
        let shi = cap.0.sup(&cap.1);
        box_box_distance(&slo, &shi, lo, hi) - cap.2
    }

    /// The sphere layer for body `b` and obstacle `j`: a lower bound of the distance from
    /// the body's geometry (its capsule, or its hulls for a robot read with meshes) to the
    /// obstacle when that bound is at least `decide_m`, else `None` (the spheres cannot
    /// decide; an exact layer must). `placed` is the sphere model at the state
    /// ([`SphereModel::place`]). The body's bounding sphere is tried first, then every
    /// sphere: against a box obstacle the exact sphere–box distance, against any other
    /// obstacle its AABB (bounding sphere) and faces (spheres).
    #[must_use]
    #[inline]
    pub fn sphere_obstacle_bound(
        &self,
        placed: &mut PlacedSpheres,
        b: usize,
        j: usize,
        decide_m: f64,
    ) -> Option<f64> {
        let &(center, radius) = placed.bounding.get(b)?;
        if self.spheres.sphere_count(b) == 0 {
            return None;
        }
        if let Some(obb) = &self.obstacle_oriented_boxes[j] {
            let cull = obb.distance_to_point(&center) - radius;
            if cull >= decide_m {
                return Some(cull);
            }
            let spheres = self.spheres.placed_spheres(placed, b);
            let lb = distance_bound_spheres_box(spheres, self.spheres.range(b), obb);
            return (lb >= decide_m).then_some(lb);
        }
        let (lo, hi) = &self.obstacle_boxes[j];
        let cull = box_box_distance(&center, &center, lo, hi) - radius;
        if cull >= decide_m {
            return Some(cull);
        }
        let lb = distance_bound_spheres_polyhedron(
            self.spheres.placed_spheres(placed, b),
            self.spheres.range(b),
            &self.obstacle_half_spaces[j],
        );
        (lb >= decide_m).then_some(lb)
    }

    /// The sphere layer for the self pair of bodies `a`, `b`: a lower bound of the distance
    /// between their geometries when it is at least `decide_m`, else `None`. Tried in turn:
    /// the bounding spheres, each body's spheres against the other's faces (in its frame;
    /// one body's overshoot only; a k-DOP for a shape of many faces),
    /// the two sphere sets against each other (only where a body has no faces: with both
    /// face bounds failing, the two-overshoot sphere bound hardly ever decides).
    #[must_use]
    pub fn sphere_pair_bound(
        &self,
        placed: &mut PlacedSpheres,
        a: usize,
        b: usize,
        decide_m: f64,
    ) -> Option<f64> {
        let ((ca, ra), (cb, rb)) = (*placed.bounding.get(a)?, *placed.bounding.get(b)?);
        if self.spheres.sphere_count(a) == 0 || self.spheres.sphere_count(b) == 0 {
            return None;
        }
        let cull = (ca - cb).norm() - ra - rb;
        if cull >= decide_m {
            return Some(cull);
        }
        let mut best = f64::NEG_INFINITY;
        for (from, to) in [(a, b), (b, a)] {
            let Some(faces) = self.spheres.faces(to) else {
                continue;
            };
            self.spheres.spheres_in_frame_of(placed, from, to);
            let lb = faces_bound(&placed.scratch, faces, decide_m);
            best = best.max(lb);
            if best >= decide_m {
                return Some(best);
            }
        }
        if self.spheres.faces(a).is_some() && self.spheres.faces(b).is_some() {
            // Not worth its N x M square roots: the hull GJK follows.
            return None;
        }
        self.spheres.placed_spheres(placed, a);
        let lb = distance_bound_spheres_spheres(
            self.spheres.placed_spheres(placed, b),
            self.spheres.range(a),
            self.spheres.range(b),
        );
        let best = best.max(lb);
        (best >= decide_m).then_some(best)
    }

    /// Exact capsule–obstacle distance when the AABB bound is ≤ `cutoff`, else the bound
    /// itself (still a valid lower bound, flagged by `exact = false`).
    #[must_use]
    pub fn capsule_obstacle(
        &self,
        c: usize,
        cap: &WorldCapsule,
        j: usize,
        cutoff: f64,
    ) -> (LinkObstacleDistance, bool) {
        let lb = self.aabb_lower_bound(cap, j);
        // Only a positive box gap bounds the signed distance from below.
        if lb > cutoff && lb > -cap.2 {
            return (
                LinkObstacleDistance {
                    capsule: c,
                    obstacle: j,
                    distance: lb,
                    point_on_link: cap.0,
                    point_on_obstacle: cap.0,
                },
                false,
            );
        }
        // A box in closed form where apart; contact (and any other polytope) by GJK/EPA.
        let d = self.obstacle_oriented_boxes[j]
            .as_ref()
            .and_then(|obb| distance_segment_box(&cap.0, &cap.1, obb))
            .unwrap_or_else(|| {
                let raw: &ConvexPolyhedron = &self.scene.obstacles()[j].raw;
                distance_segment_polyhedron(&cap.0, &cap.1, raw)
            });
        (
            LinkObstacleDistance {
                capsule: c,
                obstacle: j,
                distance: d.distance - cap.2,
                point_on_link: d.point_on_query,
                point_on_obstacle: d.point_on_obstacle,
            },
            true,
        )
    }

    /// Per obstacle `j`, the closest link (Eq. 19: `d_j^X = min_i d_ij`) when it is within
    /// `cutoff`; appended to `out` (cleared first). `caps` are the world capsules at the
    /// configuration of interest.
    pub fn per_obstacle_nearest(
        &self,
        caps: &[WorldCapsule],
        cutoff: f64,
        out: &mut Vec<LinkObstacleDistance>,
    ) {
        out.clear();
        for j in 0..self.scene.len() {
            let mut best: Option<LinkObstacleDistance> = None;
            for (c, cap) in caps.iter().enumerate() {
                if self.contact_allowed(c, j) {
                    continue;
                }
                let bound = best.map_or(cutoff, |b| b.distance.min(cutoff));
                let (d, exact) = self.capsule_obstacle(c, cap, j, bound);
                if exact && d.distance <= bound && best.is_none_or(|b| d.distance < b.distance) {
                    best = Some(d);
                }
            }
            if let Some(b) = best {
                out.push(b);
            }
        }
    }

    /// Smallest capsule–obstacle distance at `caps`, exact up to `cutoff` (values above it are
    /// lower bounds), or `+inf` without obstacles.
    #[must_use]
    pub fn min_obstacle_distance(&self, caps: &[WorldCapsule], cutoff: f64) -> f64 {
        let mut best = f64::INFINITY;
        for j in 0..self.scene.len() {
            for (c, cap) in caps.iter().enumerate() {
                if self.contact_allowed(c, j) {
                    continue;
                }
                let (d, _) = self.capsule_obstacle(c, cap, j, best.min(cutoff));
                best = best.min(d.distance);
            }
        }
        best
    }

    /// Smallest self-collision distance (capsule surface to surface) over the checked pairs,
    /// `+inf` when none are checked.
    #[must_use]
    pub fn min_self_distance(&self, caps: &[WorldCapsule]) -> f64 {
        self.self_pairs
            .iter()
            .map(|&(a, b)| distance_capsule_capsule(&caps[a], &caps[b]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Body `b`'s nearest obstacle on its convex hulls (a robot read with meshes, collision
    /// model `cm`, link poses `poses`) when within `cutoff`: signed distance and witness
    /// points. The body's capsule `cap` contains its hulls, so an obstacle whose capsule
    /// distance exceeds the cutoff, or the nearest hull distance found so far, costs no hull
    /// GJK (an AABB test first, then the segment GJK). Allowed contacts are skipped.
    #[must_use]
    pub fn nearest_obstacle_on_hulls(
        &self,
        cm: &crate::robot::CollisionModel,
        poses: &[crate::math::Isometry3],
        b: usize,
        cap: &WorldCapsule,
        cutoff: f64,
    ) -> Option<crate::robot::PairClearance> {
        let mut best: Option<crate::robot::PairClearance> = None;
        for j in 0..self.scene.len() {
            if self.contact_allowed(b, j) {
                continue;
            }
            let bound = best.map_or(cutoff, |n| n.gap.distance_m.min(cutoff));
            let (d, exact) = self.capsule_obstacle(b, cap, j, bound);
            if !exact || d.distance > bound {
                continue;
            }
            let raw = &self.scene.obstacles()[j].raw;
            if let Some(gap) = cm.link_obstacle_gap(poses, b, raw, bound) {
                if best.is_none_or(|n| gap.distance_m < n.gap.distance_m) {
                    best = Some(crate::robot::PairClearance {
                        link: b,
                        other: crate::robot::Other::Obstacle(j),
                        gap,
                    });
                }
            }
        }
        best
    }
}

/// `min` over `faces` of the spheres' face bound, or `-inf` as soon as one block of spheres
/// against one shape is below `decide_m` (the pair is then undecided whatever the rest give).
fn faces_bound(spheres: &SphereSoa, faces: &[HalfSpaces], decide_m: f64) -> f64 {
    let mut lb = f64::INFINITY;
    for block in (0..spheres.len()).step_by(SPHERE_LANES) {
        for h in faces {
            let b = distance_bound_spheres_polyhedron(spheres, block..block + SPHERE_LANES, h);
            if b < decide_m {
                return f64::NEG_INFINITY;
            }
            lb = lb.min(b);
        }
    }
    lb
}

/// Signed capsule–box distance by brute force (dense sampling of the axis): a test oracle.
#[cfg(test)]
pub(crate) fn brute_capsule_distance(cap: &WorldCapsule, poly: &ConvexPolyhedron) -> f64 {
    let n = 400;
    (0..=n)
        .map(|k| {
            let t = f64::from(k) / f64::from(n);
            let p = cap.0 + (cap.1 - cap.0) * t;
            crate::geometry::distance_point_polyhedron(&p, poly).distance
        })
        .fold(f64::INFINITY, f64::min)
        - cap.2
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};
    use crate::robot::PlacedSpheres;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn boxes() -> Vec<ConvexPolyhedron> {
        vec![
            ConvexPolyhedron::from_box(
                &Point3::new(-0.72, 0.12, 0.225),
                &Vector3::new(0.5, 0.1, 0.45),
                &Rotation3::identity(),
            )
            .unwrap(),
            ConvexPolyhedron::from_box(
                &Point3::new(-0.95, 0.5, 0.16),
                &Vector3::new(0.3, 0.3, 0.32),
                &Rotation3::identity(),
            )
            .unwrap(),
        ]
    }

    #[test]
    fn capsule_distance_matches_brute_force() {
        let robot = RobotModel::aubo_i10();
        let scene = Scene::new(boxes(), 0.0).unwrap();
        let w = ArmWorld::new(&robot, &scene);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut caps = Vec::new();
        for _ in 0..50 {
            let q: JointVector = std::array::from_fn(|_| rng.gen_range(-2.5..2.5));
            w.capsules_at(&q, &mut caps);
            for (c, cap) in caps.iter().enumerate() {
                for j in 0..scene.len() {
                    let (d, exact) = w.capsule_obstacle(c, cap, j, f64::INFINITY);
                    assert!(exact);
                    let b = brute_capsule_distance(cap, &scene.obstacles()[j].raw);
                    if b > 0.0 {
                        assert!((d.distance - b).abs() < 2e-3, "{} vs {}", d.distance, b);
                    } else {
                        assert!(d.distance <= 1e-9);
                    }
                    // the AABB bound never exceeds the true distance
                    let lb = w.aabb_lower_bound(cap, j);
                    assert!(lb <= -cap.2 || lb <= d.distance + 1e-9);
                }
            }
        }
    }

    #[test]
    fn motion_bound_is_an_upper_bound() {
        let robot = RobotModel::aubo_i10();
        let scene = Scene::new(vec![], 0.0).unwrap();
        let w = ArmWorld::new(&robot, &scene);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (mut ca, mut cb) = (Vec::new(), Vec::new());
        for _ in 0..500 {
            let qa: JointVector = std::array::from_fn(|_| rng.gen_range(-3.0..3.0));
            let qb: JointVector = std::array::from_fn(|i| qa[i] + rng.gen_range(-0.3..0.3));
            w.capsules_at(&qa, &mut ca);
            w.capsules_at(&qb, &mut cb);
            for c in 0..w.n_capsules() {
                let moved = (ca[c].0 - cb[c].0).norm().max((ca[c].1 - cb[c].1).norm());
                assert!(moved <= w.motion_bound(c, &qa, &qb) + 1e-12);
            }
        }
    }

    /// The packaged UR5 + Robotiq, read with its meshes.
    pub(crate) fn ur5_robotiq() -> RobotModel {
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let loaded = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default()).unwrap();
        RobotModel::from_description(loaded, None, None).unwrap()
    }

    /// Every collision link's shape vertices (hull bounding points) in the link's frame.
    pub(crate) fn shape_vertices_in_link_frames(robot: &RobotModel) -> Vec<Vec<Point3>> {
        let cm = robot.collision.as_ref().unwrap();
        cm.links()
            .iter()
            .map(|l| {
                l.shapes
                    .iter()
                    .flat_map(|(link_from_shape, shape)| {
                        let (pts, _) = shape.bounding_points();
                        pts.into_iter().map(move |p| link_from_shape * p)
                    })
                    .collect()
            })
            .collect()
    }

    /// Thin tilted boards (boxes, on the clamp kernel) and a tetrahedron (on the face
    /// kernel) around the UR5 + Robotiq: whatever the sphere layer returns is below the exact
    /// hull distance (parry GJK, the collision model's own query) whenever it decides at a
    /// non-negative level, and it decides pairs near the obstacles as well as far ones.
    #[test]
    fn sphere_obstacle_bound_is_below_the_hull_distance() {
        let robot = ur5_robotiq();
        let board = |c: [f64; 3], s: [f64; 3], yaw: f64, pitch: f64| {
            ConvexPolyhedron::from_box(
                &Point3::from(c),
                &Vector3::from(s),
                &Rotation3::from_euler_angles(0.1, pitch, yaw),
            )
            .unwrap()
        };
        let mut obstacles = vec![
            board([0.4, 0.3, 1.0], [0.6, 0.22, 0.01], 2.3, 0.0),
            board([-0.3, 0.5, 1.2], [0.02, 0.5, 0.6], 0.7, 0.4),
            board([0.0, -0.5, 0.7], [0.8, 0.3, 0.3], -0.4, 0.0),
        ];
        obstacles.push(
            ConvexPolyhedron::from_points(&[
                Point3::new(0.3, -0.3, 1.2),
                Point3::new(0.6, -0.3, 1.2),
                Point3::new(0.3, 0.0, 1.2),
                Point3::new(0.3, -0.3, 1.5),
            ])
            .unwrap(),
        );
        let scene = Scene::new(obstacles, 0.0).unwrap();
        let w = ArmWorld::new(&robot, &scene);
        assert!(w.obstacle_oriented_boxes[..3].iter().all(Option::is_some));
        assert!(w.obstacle_oriented_boxes[3].is_none());
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let mut placed = PlacedSpheres::default();
        let (mut near_decided, mut checked) = (0, 0);
        for _ in 0..200 {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let f = robot.chain.joint_frames(&q);
            w.spheres.place(&robot, &f, &mut placed);
            let poses = cm.link_poses(&robot.chain, &q);
            for b in 0..w.n_capsules() {
                for j in 0..scene.len() {
                    let hull = cm.link_obstacle_distance(
                        &poses,
                        b,
                        &scene.obstacles()[j].raw,
                        f64::INFINITY,
                    );
                    // The validator decides at clearance + margin ≥ 0: below zero spheres
                    // bound no penetration depth, only contact.
                    for decide in [hull - 0.05, hull - 0.02, hull - 0.005, 0.0] {
                        let decide = decide.max(0.0);
                        if let Some(lb) = w.sphere_obstacle_bound(&mut placed, b, j, decide) {
                            checked += 1;
                            assert!(lb <= hull + 1e-9, "body {b} obstacle {j}: {lb} > {hull}");
                            if hull < 0.1 && decide >= hull - 0.02 {
                                near_decided += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(
            checked > 1000 && near_decided > 20,
            "{checked} {near_decided}"
        );
    }

    /// On the UR5 + Robotiq, no vertex of any collision shape moves farther than the motion
    /// bound along a straight joint motion (sampled at 20 points), and the bound is tighter
    /// than the bounding capsule's one for the wrist-3 joint turning the gripper.
    #[test]
    fn mesh_motion_bound_covers_every_hull_vertex() {
        let robot = ur5_robotiq();
        let scene = Scene::new(vec![], 0.0).unwrap();
        let w = ArmWorld::new(&robot, &scene);
        let cm = robot.collision.as_ref().unwrap();
        let verts = shape_vertices_in_link_frames(&robot);
        let lims = robot.chain.position_limits();
        let mut rng = ChaCha8Rng::seed_from_u64(32);
        let mut tightest: f64 = 0.0;
        for _ in 0..200 {
            let qa: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let qb: JointVector = std::array::from_fn(|i| qa[i] + rng.gen_range(-0.4..0.4));
            let pa = cm.link_poses(&robot.chain, &qa);
            for s in 1..=20 {
                let t = f64::from(s) / 20.0;
                let q: JointVector = std::array::from_fn(|i| qa[i] + t * (qb[i] - qa[i]));
                let pq = cm.link_poses(&robot.chain, &q);
                for (c, vs) in verts.iter().enumerate() {
                    let bound = w.motion_bound(c, &qa, &q);
                    for v in vs {
                        let moved = (pq[c] * v - pa[c] * v).norm();
                        assert!(moved <= bound + 1e-12, "body {c}: {moved} > {bound}");
                        tightest = tightest.max(moved / bound.max(1e-12));
                    }
                }
            }
        }
        assert!(tightest > 0.5, "the bound is loose everywhere: {tightest}");
        // Turning wrist 3 alone: the gripper's points sit close to that axis.
        let last = robot.capsules.len() - 1;
        let cap = &robot.capsules[last];
        let link = &robot.chain.links()[cap.link];
        assert_eq!(link.frame, DOF);
        let capsule_reach = (link.frame_from_link * cap.p0)
            .coords
            .norm()
            .max((link.frame_from_link * cap.p1).coords.norm())
            + cap.radius;
        assert!(
            w.reach[last][DOF - 1] < capsule_reach,
            "{:?} vs {capsule_reach}",
            w.reach[last]
        );
    }

    /// The self-pair sphere layer (k-DOP face sets for the many-faced hulls) never decides
    /// with a bound above the exact hull distance of the pair (parry GJK).
    #[test]
    fn sphere_pair_bound_is_below_the_hull_distance() {
        let robot = ur5_robotiq();
        let scene = Scene::new(vec![], 0.0).unwrap();
        let w = ArmWorld::new(&robot, &scene);
        // Bodies with a k-DOP (the force-torque sensor's hull has thousands of faces).
        let coarse: Vec<usize> = (0..w.n_capsules())
            .filter(|&b| {
                w.spheres
                    .faces(b)
                    .is_some_and(|fs| fs.iter().any(|h| h.len() == crate::robot::COARSE_PLANES))
            })
            .collect();
        assert!(!coarse.is_empty());
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = ChaCha8Rng::seed_from_u64(33);
        let mut placed = PlacedSpheres::default();
        let (mut decided, mut decided_coarse, mut near) = (0, 0, 0);
        for _ in 0..300 {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let f = robot.chain.joint_frames(&q);
            w.spheres.place(&robot, &f, &mut placed);
            let poses = cm.link_poses(&robot.chain, &q);
            for &(a, b) in &w.self_pairs {
                let hull = cm.pair_distance(&poses, a, b, f64::INFINITY);
                if hull < 0.1 {
                    near += 1;
                }
                for decide in [hull - 0.02, hull - 0.005, hull - 0.001, 0.0] {
                    if let Some(lb) = w.sphere_pair_bound(&mut placed, a, b, decide.max(0.0)) {
                        assert!(lb <= hull + 1e-9, "pair {a}-{b}: {lb} > {hull}");
                        decided += 1;
                        if coarse.contains(&a) || coarse.contains(&b) {
                            decided_coarse += 1;
                        }
                    }
                }
            }
        }
        assert!(
            decided > 1000 && decided_coarse > 100 && near > 100,
            "{decided} {decided_coarse} {near}"
        );
    }
}
