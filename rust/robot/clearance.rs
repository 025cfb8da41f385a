//! Clearance of a robot state on the real shapes: each link's nearest obstacle and the
//! checked self-collision pairs, with witness points, the bounds first so that far pairs
//! cost no GJK call. Pure functions of (model, chain, q, scene).

use super::collision_model::CollisionModel;
use super::signed_distance_convex_convex::{signed_distance, Gap, Posed};
use crate::geometry::{ConvexPolyhedron, Scene};
use crate::kinematics::{JointVector, SerialChain};
use crate::math::{Isometry3, Point3};

/// What a link is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// Obstacle index in [`Scene::obstacles`] (the raw, uninflated shape).
    Obstacle(usize),
    /// Collision link index in [`CollisionModel::links`].
    Link(usize),
}

/// The nearest gap between a link and something else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairClearance {
    /// Collision link index.
    pub link: usize,
    /// What it is measured against.
    pub other: Other,
    /// Signed distance and witnesses (`point_a` on the link, `point_b` on the other).
    pub gap: Gap,
}

/// The clearance of one state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateClearance {
    /// Per link (that has anything within the cutoff), its nearest obstacle.
    pub obstacles: Vec<PairClearance>,
    /// Per checked self pair within the cutoff, its gap.
    pub self_pairs: Vec<PairClearance>,
}

impl StateClearance {
    /// The smallest signed distance found (m), `+inf` when nothing is within the cutoff.
    #[must_use]
    pub fn min_distance_m(&self) -> f64 {
        self.obstacles
            .iter()
            .chain(&self.self_pairs)
            .map(|p| p.gap.distance_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// The pair with the smallest signed distance.
    #[must_use]
    pub fn nearest(&self) -> Option<&PairClearance> {
        self.obstacles
            .iter()
            .chain(&self.self_pairs)
            .min_by(|a, b| a.gap.distance_m.total_cmp(&b.gap.distance_m))
    }
}

/// Distance from `c` to the box `[lo, hi]` (0 inside).
fn point_box_distance(c: &Point3, lo: &Point3, hi: &Point3) -> f64 {
    let d = (lo - c).sup(&(c - hi)).sup(&nalgebra::Vector3::zeros());
    d.norm()
}

fn keep_nearer(best: &mut Option<PairClearance>, cand: PairClearance) {
    if best.is_none_or(|b| cand.gap.distance_m < b.gap.distance_m) {
        *best = Some(cand);
    }
}

impl CollisionModel {
    /// Each link's nearest obstacle within `max_distance_m` (signed; negative = contact),
    /// links at `world_from_link` poses ([`CollisionModel::link_poses`]).
    #[must_use]
    pub fn obstacle_clearances(
        &self,
        poses: &[Isometry3],
        scene: &Scene,
        max_distance_m: f64,
    ) -> Vec<PairClearance> {
        let mut out = Vec::new();
        for (li, (link, pose)) in self.links().iter().zip(poses).enumerate() {
            let c = pose * link.bounding_sphere.center;
            let r = link.bounding_sphere.radius;
            let mut best: Option<PairClearance> = None;
            for (oi, obs) in scene.obstacles().iter().enumerate() {
                let (lo, hi) = obs.raw.aabb();
                // The box contains the obstacle: farther than the cutoff from it is far.
                let cutoff = best.map_or(max_distance_m, |b| b.gap.distance_m.min(max_distance_m));
                if point_box_distance(&c, &lo, &hi) - r > cutoff {
                    continue;
                }
                if let Some(gap) = self.link_obstacle_gap(poses, li, &obs.raw, cutoff) {
                    keep_nearer(
                        &mut best,
                        PairClearance {
                            link: li,
                            other: Other::Obstacle(oi),
                            gap,
                        },
                    );
                }
            }
            out.extend(best);
        }
        out
    }

    /// Gaps of the checked self-collision pairs within `max_distance_m`.
    #[must_use]
    pub fn self_clearances(&self, poses: &[Isometry3], max_distance_m: f64) -> Vec<PairClearance> {
        let links = self.links();
        let mut out = Vec::new();
        for &(i, j) in self.pair_indices() {
            let (a, b) = (&links[i], &links[j]);
            let ca = poses[i] * a.bounding_sphere.center;
            let cb = poses[j] * b.bounding_sphere.center;
            if (ca - cb).norm() - a.bounding_sphere.radius - b.bounding_sphere.radius
                > max_distance_m
            {
                continue;
            }
            let mut best: Option<PairClearance> = None;
            for (fa, sa) in &a.shapes {
                let pa = Posed::link_shape(&(poses[i] * fa), sa);
                for (fb, sb) in &b.shapes {
                    let pb = Posed::link_shape(&(poses[j] * fb), sb);
                    let cutoff =
                        best.map_or(max_distance_m, |b| b.gap.distance_m.min(max_distance_m));
                    if (pa.ball.0 - pb.ball.0).norm() - pa.ball.1 - pb.ball.1 > cutoff {
                        continue;
                    }
                    if let Some(gap) = signed_distance(&pa, &pb, cutoff) {
                        keep_nearer(
                            &mut best,
                            PairClearance {
                                link: i,
                                other: Other::Link(j),
                                gap,
                            },
                        );
                    }
                }
            }
            out.extend(best);
        }
        out
    }

    /// Signed distance between collision link `li` at `poses` and the convex obstacle `obs`
    /// (exact below `max_distance_m`; above it a value ≥ `max_distance_m`; a lower bound
    /// where EPA failed): never more than the true distance, so a validator may trust it.
    #[must_use]
    pub fn link_obstacle_distance(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        max_distance_m: f64,
    ) -> f64 {
        self.nearest_shape_gap(poses, li, obs, max_distance_m).0
    }

    /// The nearest pair between collision link `li` at `poses` and the convex obstacle `obs`
    /// when it is within `max_distance_m`: signed distance and witness points (`point_a` on
    /// the link's hull, `point_b` on the obstacle). What the potential field pushes on.
    #[must_use]
    pub fn link_obstacle_gap(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        max_distance_m: f64,
    ) -> Option<Gap> {
        self.nearest_shape_gap(poses, li, obs, max_distance_m).1
    }

    /// The one loop over a link's shapes against an obstacle, the ball bound before each GJK:
    /// (the value of [`Self::link_obstacle_distance`], the nearest gap GJK/EPA found within
    /// the cutoff).
    fn nearest_shape_gap(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        max_distance_m: f64,
    ) -> (f64, Option<Gap>) {
        let (lo, hi) = obs.aabb();
        let obstacle = Posed::obstacle(obs);
        let mut best = f64::INFINITY;
        let mut nearest: Option<Gap> = None;
        for (link_from_shape, shape) in &self.links()[li].shapes {
            let posed = Posed::link_shape(&(poses[li] * link_from_shape), shape);
            let cutoff = best.min(max_distance_m);
            // The box contains the obstacle and the ball the shape: a lower bound.
            let boxed = point_box_distance(&posed.ball.0, &lo, &hi) - posed.ball.1;
            if boxed > cutoff {
                best = best.min(boxed);
                continue;
            }
            match signed_distance(&posed, &obstacle, cutoff) {
                Some(gap) => {
                    best = best.min(gap.distance_m);
                    if nearest.is_none_or(|n| gap.distance_m < n.distance_m) {
                        nearest = Some(gap);
                    }
                }
                None => best = best.min(boxed.max(cutoff)),
            }
        }
        (best, nearest)
    }

    /// Signed distance between collision links `i` and `j` at `poses` (exact below
    /// `max_distance_m`, a value above it otherwise; a lower bound where EPA failed).
    #[must_use]
    pub fn pair_distance(
        &self,
        poses: &[Isometry3],
        i: usize,
        j: usize,
        max_distance_m: f64,
    ) -> f64 {
        let links = self.links();
        let (a, b) = (&links[i], &links[j]);
        let mut best = f64::INFINITY;
        for (fa, sa) in &a.shapes {
            let pa = Posed::link_shape(&(poses[i] * fa), sa);
            for (fb, sb) in &b.shapes {
                let pb = Posed::link_shape(&(poses[j] * fb), sb);
                let cutoff = best.min(max_distance_m);
                let balls = (pa.ball.0 - pb.ball.0).norm() - pa.ball.1 - pb.ball.1;
                if balls > cutoff {
                    best = best.min(balls);
                    continue;
                }
                match signed_distance(&pa, &pb, cutoff) {
                    Some(gap) => best = best.min(gap.distance_m),
                    None => best = best.min(balls.max(cutoff)),
                }
            }
        }
        best
    }

    /// Obstacle and self clearances of state `q` within `max_distance_m`.
    #[must_use]
    pub fn state_clearance(
        &self,
        chain: &SerialChain,
        q: &JointVector,
        scene: &Scene,
        max_distance_m: f64,
    ) -> StateClearance {
        let poses = self.link_poses(chain, q);
        StateClearance {
            obstacles: self.obstacle_clearances(&poses, scene, max_distance_m),
            self_pairs: self.self_clearances(&poses, max_distance_m),
        }
    }

    /// The first contact (signed distance ≤ 0) at `q`, or `None` when the state is free.
    #[must_use]
    pub fn contact(
        &self,
        chain: &SerialChain,
        q: &JointVector,
        scene: &Scene,
    ) -> Option<PairClearance> {
        self.state_clearance(chain, q, scene, 0.0)
            .nearest()
            .copied()
    }
}
