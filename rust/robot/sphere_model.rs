//! The sphere layer of a robot's collision model: per collision body (one per
//! [`RobotModel::capsules`] entry: a capsule of a built-in robot, a collision link of a robot
//! read with its meshes) spheres that cover its geometry ([`super::sphere_cover`]), in the
//! frame of the chain link it rides on, stored flat and padded to the kernel's lane count,
//! plus one sphere around each body's spheres for the first cull.

use super::bounds::SphereBound;
use super::sphere_cover::{cover_capsule, enclosing_ball, PointHull, SphereCoverSettings};
use crate::geometry::{HalfSpaces, SphereSoa, SPHERE_LANES};
use crate::kinematics::{RobotModel, WorldCapsule, DOF};
use crate::math::{Isometry3, Point3, RigidMatrix, Vector3};

/// Covering spheres of every collision body of a robot.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereModel {
    /// Body `b`'s spheres are `local[starts[b]..starts[b + 1]]` (a multiple of the lanes).
    starts: Vec<usize>,
    local: Vec<SphereBound>,
    /// Spheres before padding, per body.
    counts: Vec<usize>,
    /// Per body, a sphere containing all of its spheres (chain-link frame).
    bounding: Vec<SphereBound>,
    /// Per body, the largest overshoot of its spheres beyond its geometry (m).
    overshoot_m: Vec<f64>,
    /// Per body, its convex shapes as half-spaces holding them (chain-link frame) when every
    /// shape is a polytope (meshes, boxes, cylinders' prisms), for sphere-vs-faces self
    /// bounds: a shape's own face planes, or for a shape of more than [`COARSE_PLANES`]
    /// faces a k-DOP (where it cannot decide, the hull GJK is cheaper than the full faces).
    faces: Vec<Option<Vec<HalfSpaces>>>,
    /// Per body, how far it reaches from its joint frame, for motion bounds.
    reach: Vec<BodyReach>,
}

/// Most planes per shape in the face sets. Mesh hulls carry up to thousands of faces
/// (the UR5+Robotiq force-torque sensor 5205): every sphere against every face would cost
/// more than the hull GJK it is meant to save. 128 spread directions leave at most ~0.2 rad
/// between a normal and the nearest direction (1.6% of a round link's radius of slack).
pub const COARSE_PLANES: usize = 128;

/// `n` unit directions spread evenly over the sphere (Fibonacci lattice).
fn spread_directions(n: usize) -> Vec<crate::math::Vector3> {
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let a = golden * i as f64;
            crate::math::Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// At most [`COARSE_PLANES`] half-spaces holding `pts`: the hull's own face `planes` when
/// it has no more, else the k-DOP on [`spread_directions`] (raising thousands of face planes
/// over thousands of vertices was most of a robot's sphere build).
fn face_set(planes: &[(crate::math::Vector3, f64)], pts: &[Point3]) -> HalfSpaces {
    if planes.len() <= COARSE_PLANES {
        return HalfSpaces::of_planes_containing(planes, pts);
    }
    let kdop: Vec<(crate::math::Vector3, f64)> = spread_directions(COARSE_PLANES)
        .into_iter()
        .map(|n| (n, f64::NEG_INFINITY))
        .collect();
    HalfSpaces::of_planes_containing(&kdop, pts)
}

/// How far a body reaches in the joint frame it rides on (m): what a joint motion's bound
/// multiplies. Measured on the collision shapes' vertices for a robot read with its meshes
/// (what validation judges; far tighter than the bounding capsule), else on the capsule's
/// axis ends (a capsule's slack is measured from its axis, which is all that moves).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyReach {
    /// Largest distance from the frame's origin.
    pub from_origin_m: f64,
    /// Largest distance from the axis of the joint that turns the frame (through its origin,
    /// fixed in it); `from_origin_m` for bodies on the base.
    pub from_own_axis_m: f64,
    /// Largest distance from the axis of the next joint, the one the frame carries (fixed in
    /// it: a pair's outer body turning about it moves relative to this body no more than
    /// this body would turning the other way); infinite for bodies on the last frame.
    pub from_next_axis_m: f64,
}

impl BodyReach {
    /// The reach of the hull of `points` grown by `rounding`, about `own_axis` (unit, through
    /// the origin) and `next_axis` (a point on it and its unit direction) when given.
    fn of(
        points: &[Point3],
        rounding: f64,
        own_axis: Option<&Vector3>,
        next_axis: Option<(Point3, Vector3)>,
    ) -> Self {
        let from_line = |origin: &Point3, a: &Vector3| {
            points
                .iter()
                .map(|p| {
                    let v = p - origin;
                    (v - a * a.dot(&v)).norm()
                })
                .fold(0.0, f64::max)
                + rounding
        };
        let from_origin_m = points.iter().map(|p| p.coords.norm()).fold(0.0, f64::max) + rounding;
        let from_own_axis_m = own_axis.map_or(from_origin_m, |a| from_line(&Point3::origin(), a));
        let from_next_axis_m = next_axis.map_or(f64::INFINITY, |(o, a)| from_line(&o, &a));
        Self {
            from_origin_m,
            from_own_axis_m,
            from_next_axis_m,
        }
    }
}

/// A [`SphereModel`] placed at one state: per body its pose and bounding sphere, and its
/// world spheres once a caller asks for them ([`SphereModel::placed_spheres`]): most pairs
/// are decided by the bounding spheres or by another layer, so most bodies' spheres are
/// never moved.
#[derive(Debug, Clone, Default)]
pub struct PlacedSpheres {
    /// Every body's spheres (world), at [`SphereModel::range`]: body `b`'s are current only
    /// when `placed[b]`.
    spheres: SphereSoa,
    placed: Vec<bool>,
    /// Per body, its bounding sphere (world centre, radius).
    pub bounding: Vec<(Point3, f64)>,
    /// Per body, `world_from_body` (its chain link's pose) as a matrix.
    world_from_body_matrix: Vec<RigidMatrix>,
    /// Scratch for spheres moved into another body's frame.
    pub scratch: SphereSoa,
}

impl SphereModel {
    /// Spheres covering `robot`'s bodies: its collision links' convex shapes when it has a
    /// collision model, else its capsules.
    #[must_use]
    pub fn of_robot(robot: &RobotModel, settings: &SphereCoverSettings) -> Self {
        let links = robot.chain.links();
        let mut model = SphereModel {
            starts: vec![0],
            local: Vec::new(),
            counts: Vec::new(),
            bounding: Vec::new(),
            overshoot_m: Vec::new(),
            faces: Vec::new(),
            reach: Vec::new(),
        };
        let joints = robot.chain.joints();
        for (b, cap) in robot.capsules.iter().enumerate() {
            let mut spheres = Vec::new();
            let mut overshoot: f64 = 0.0;
            let mut faces: Option<Vec<HalfSpaces>> = None;
            let collision_link = robot.collision.as_ref().and_then(|cm| cm.links().get(b));
            // Frame-k coordinates of what the body moves (and their rounding), for its reach.
            let mut frame_points = Vec::new();
            let mut frame_rounding: f64 = 0.0;
            match (collision_link, links.get(cap.link)) {
                (Some(cl), Some(chain_link)) => {
                    let chain_link_from_link =
                        chain_link.frame_from_link.inverse() * cl.frame_from_link;
                    let mut all_faces = Some(Vec::new());
                    for (link_from_shape, shape) in &cl.shapes {
                        let (pts, rounding) = shape.bounding_points();
                        let frame_from_shape = cl.frame_from_link * link_from_shape;
                        frame_points.extend(pts.iter().map(|p| frame_from_shape * p));
                        frame_rounding = frame_rounding.max(rounding);
                        let w = chain_link_from_link * link_from_shape;
                        let pts: Vec<Point3> = pts.iter().map(|p| w * p).collect();
                        let hull = PointHull::new(&pts);
                        match (rounding == 0.0, hull.planes(), all_faces.as_mut()) {
                            (true, Some(planes), Some(v)) => v.push(face_set(&planes, &pts)),
                            _ => all_faces = None,
                        }
                        if let Some(c) = hull.cover(rounding, settings) {
                            overshoot = overshoot.max(c.overshoot_m);
                            spheres.extend(c.spheres);
                        }
                    }
                    faces = all_faces;
                    if cl.frame != chain_link.frame || frame_points.is_empty() {
                        // Not measurable in the capsule's frame: the hulls lie within their
                        // bounding capsule, up to its radius beyond the axis.
                        let w = chain_link.frame_from_link;
                        frame_points = vec![w * cap.p0, w * cap.p1];
                        frame_rounding = cap.radius;
                    }
                }
                _ => {
                    let c = cover_capsule(&cap.p0, &cap.p1, cap.radius, settings);
                    overshoot = c.overshoot_m;
                    spheres = c.spheres;
                    let w = links
                        .get(cap.link)
                        .map_or_else(Isometry3::identity, |l| l.frame_from_link);
                    frame_points = vec![w * cap.p0, w * cap.p1];
                    // A capsule robot's slack is measured from the axis; a mesh robot's body
                    // without a collision link is judged within its capsule, radius and all.
                    if robot.collision.is_some() {
                        frame_rounding = cap.radius;
                    }
                }
            }
            let k = links.get(cap.link).map_or(0, |l| l.frame);
            let own_axis = k
                .checked_sub(1)
                .and_then(|i| joints.get(i))
                .map(|j| j.axis.into_inner());
            // Joint k turns frame k + 1 about its axis through that frame's origin: in frame k
            // a fixed line.
            let next_axis = joints.get(k).map(|j| {
                let through = Point3::from(j.origin.translation.vector);
                (through, j.origin.rotation * j.axis.into_inner())
            });
            model.reach.push(BodyReach::of(
                &frame_points,
                frame_rounding,
                own_axis.as_ref(),
                next_axis,
            ));
            model.push_body(spheres, overshoot);
            model.faces.push(faces);
        }
        model
    }

    fn push_body(&mut self, spheres: Vec<SphereBound>, overshoot_m: f64) {
        let count = spheres.len();
        let bounding = if spheres.is_empty() {
            SphereBound {
                center: Point3::origin(),
                radius: 0.0,
            }
        } else {
            let centers: Vec<Point3> = spheres.iter().map(|s| s.center).collect();
            let (center, _) = enclosing_ball(&centers);
            let radius = spheres
                .iter()
                .map(|s| (s.center - center).norm() + s.radius)
                .fold(0.0, f64::max);
            SphereBound {
                center,
                radius: radius * (1.0 + 1e-12),
            }
        };
        if let Some(&last) = spheres.last() {
            self.local.extend(spheres);
            while self.local.len() % SPHERE_LANES != 0 {
                self.local.push(last);
            }
        }
        self.starts.push(self.local.len());
        self.counts.push(count);
        self.bounding.push(bounding);
        self.overshoot_m.push(overshoot_m);
    }

    /// Number of bodies.
    #[must_use]
    pub fn n_bodies(&self) -> usize {
        self.counts.len()
    }

    /// Spheres of body `b` (unpadded count).
    #[must_use]
    pub fn sphere_count(&self, b: usize) -> usize {
        self.counts[b]
    }

    /// Spheres of every body.
    #[must_use]
    pub fn total_spheres(&self) -> usize {
        self.counts.iter().sum()
    }

    /// Indices of body `b`'s spheres in a placed [`SphereSoa`] (padded length).
    #[must_use]
    pub fn range(&self, b: usize) -> std::ops::Range<usize> {
        self.starts[b]..self.starts[b + 1]
    }

    /// Body `b`'s spheres in its chain-link frame (unpadded).
    #[must_use]
    pub fn local_spheres(&self, b: usize) -> &[SphereBound] {
        &self.local[self.starts[b]..self.starts[b] + self.counts[b]]
    }

    /// The sphere around body `b`'s spheres (chain-link frame).
    #[must_use]
    pub fn bounding_sphere(&self, b: usize) -> SphereBound {
        self.bounding[b]
    }

    /// Largest overshoot of body `b`'s spheres beyond its geometry (m).
    #[must_use]
    pub fn overshoot_m(&self, b: usize) -> f64 {
        self.overshoot_m[b]
    }

    /// How far body `b` reaches in its joint frame.
    #[must_use]
    pub fn body_reach(&self, b: usize) -> BodyReach {
        self.reach[b]
    }

    /// Body `b`'s convex shapes as half-spaces holding them in its chain-link frame (at most
    /// [`COARSE_PLANES`] each), when all are polytopes.
    #[must_use]
    pub fn faces(&self, b: usize) -> Option<&[HalfSpaces]> {
        self.faces.get(b)?.as_deref()
    }

    /// Places the bodies at the joint frames `f` of `robot` (the robot this model was made
    /// for): poses and bounding spheres; the spheres themselves on demand.
    pub fn place(&self, robot: &RobotModel, f: &[Isometry3; DOF + 1], out: &mut PlacedSpheres) {
        out.bounding.clear();
        out.world_from_body_matrix.clear();
        out.placed.clear();
        out.placed.resize(self.n_bodies(), false);
        let n = self.local.len();
        if out.spheres.r.len() != n {
            out.spheres.x.resize(n, 0.0);
            out.spheres.y.resize(n, 0.0);
            out.spheres.z.resize(n, 0.0);
            out.spheres.r.clear();
            out.spheres.r.extend(self.local.iter().map(|s| s.radius));
        }
        let links = robot.chain.links();
        for cap in robot.capsules.iter().take(self.n_bodies()) {
            let w = links.get(cap.link).map_or_else(Isometry3::identity, |l| {
                f[l.frame.min(DOF)] * l.frame_from_link
            });
            let m = RigidMatrix::of(&w);
            let bs = self.bounding[out.bounding.len()];
            out.bounding
                .push((Point3::from(m.apply(bs.center.coords.into())), bs.radius));
            out.world_from_body_matrix.push(m);
        }
    }

    /// The robot's capsules in the world at the link poses [`Self::place`] put in `placed`
    /// (one pose product per link and state, shared with the spheres), into `out`; false,
    /// and `out` untouched, when `placed` does not hold a pose for every capsule.
    pub fn world_capsules(
        robot: &RobotModel,
        placed: &PlacedSpheres,
        out: &mut [WorldCapsule],
    ) -> bool {
        let m = &placed.world_from_body_matrix;
        if m.len() != robot.capsules.len() || out.len() != m.len() {
            return false;
        }
        for ((c, o), m) in robot.capsules.iter().zip(out.iter_mut()).zip(m) {
            let at = |p: &Point3| Point3::from(m.apply(p.coords.into()));
            *o = (at(&c.p0), at(&c.p1), c.radius);
        }
        true
    }

    /// The placed world spheres, body `b`'s among them (at [`Self::range`]`(b)`).
    pub fn placed_spheres<'p>(&self, out: &'p mut PlacedSpheres, b: usize) -> &'p SphereSoa {
        if !out.placed[b] {
            let m = out.world_from_body_matrix[b];
            let w = &mut out.spheres;
            for k in self.range(b) {
                let [x, y, z] = m.apply(self.local[k].center.coords.into());
                (w.x[k], w.y[k], w.z[k]) = (x, y, z);
            }
            out.placed[b] = true;
        }
        &out.spheres
    }

    /// Body `from`'s spheres in body `to`'s frame, into `out.scratch` (padded like
    /// [`Self::range`]`(from)`).
    pub fn spheres_in_frame_of(&self, out: &mut PlacedSpheres, from: usize, to: usize) {
        let m = out.world_from_body_matrix[to].inverse_times(&out.world_from_body_matrix[from]);
        out.scratch.clear();
        for s in &self.local[self.range(from)] {
            out.scratch
                .push(&Point3::from(m.apply(s.center.coords.into())), s.radius);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::RobotModel;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn world_capsules_from_the_placed_links_are_the_chains_capsules() {
        let robot = RobotModel::aubo_i10();
        let m = SphereModel::of_robot(&robot, &SphereCoverSettings::default());
        let n = robot.capsules.len();
        let origin = (Point3::origin(), Point3::origin(), 0.0);
        let (mut placed_caps, mut chain_caps) = (vec![origin; n], vec![origin; n]);
        let mut placed = PlacedSpheres::default();
        assert!(!SphereModel::world_capsules(
            &robot,
            &placed,
            &mut placed_caps
        ));
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..200 {
            let q: crate::kinematics::JointVector =
                std::array::from_fn(|_| rng.gen_range(-3.0..3.0));
            let f = robot.chain.joint_frames(&q);
            m.place(&robot, &f, &mut placed);
            assert!(SphereModel::world_capsules(
                &robot,
                &placed,
                &mut placed_caps
            ));
            robot.capsules_world_from_frames(&f, &mut chain_caps);
            for (a, b) in placed_caps.iter().zip(&chain_caps) {
                assert!(
                    (a.0 - b.0).norm() < 1e-12 && (a.1 - b.1).norm() < 1e-12,
                    "{a:?} {b:?}"
                );
                assert_eq!(a.2, b.2);
            }
        }
        // Too short an output: refused, untouched.
        assert!(!SphereModel::world_capsules(
            &robot,
            &placed,
            &mut chain_caps[..n - 1]
        ));
    }

    #[test]
    fn capsule_robot_spheres_cover_its_capsules() {
        let robot = RobotModel::aubo_i10();
        let m = SphereModel::of_robot(&robot, &SphereCoverSettings::default());
        assert_eq!(m.n_bodies(), robot.capsules.len());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for (b, c) in robot.capsules.iter().enumerate() {
            let spheres = m.local_spheres(b);
            assert!(m.overshoot_m(b) <= 0.015 + 1e-12);
            for _ in 0..5000 {
                let a = c.p0 + (c.p1 - c.p0) * rng.gen::<f64>();
                let d = crate::math::Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                let p = a + d.normalize() * c.radius;
                assert!(spheres.iter().any(|s| (p - s.center).norm() <= s.radius));
                let bs = m.bounding_sphere(b);
                assert!((p - bs.center).norm() <= bs.radius);
            }
        }
    }
}
