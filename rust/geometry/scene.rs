//! A scene: an immutable set of convex obstacles, each kept raw (for distances) and inflated
//! (for the searches' node and edge tests), behind parry's BVH so that a query on a thousand
//! obstacles touches only the few whose bounds it meets.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhLeafCost, BvhNode};

use super::distance_segment_polyhedron::{
    distance_point_polyhedron, distance_segment_polyhedron, SignedDistance,
};
use super::intersection_test_segment_polyhedron::segment_polyhedron_interval;
use super::polyhedron::ConvexPolyhedron;
use super::scene_acm::SceneAcm;
use crate::error::{CoreError, CoreResult};
use crate::math::Point3;
use crate::search::{SearchCache, SearchCacheSlot};

/// One obstacle: the shape as given and the same shape grown by the scene's inflation.
#[derive(Debug, Clone)]
pub struct Obstacle {
    pub raw: ConvexPolyhedron,
    pub inflated: ConvexPolyhedron,
}

/// The first obstacle a segment enters, and where (`t` along the segment, in `[0, 1]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentHit {
    pub obstacle: usize,
    pub t_enter: f64,
}

/// Obstacles plus two BVHs (raw and inflated bounds). Immutable, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Scene {
    obstacles: Vec<Obstacle>,
    inflation: f64,
    raw_bvh: Bvh,
    inflated_bvh: Bvh,
    /// Per obstacle, the name of the object it belongs to (MoveIt's object id; "" unnamed).
    names: Vec<String>,
    /// Contacts never checked, by link and object name.
    acm: SceneAcm,
    /// What the improved A* keeps for this scene (rust/search/scene_cache.rs), built on the
    /// first search.
    search_cache: SearchCacheSlot,
}

/// A leaf of the nearest-obstacle search: the obstacle and its signed distance.
struct Candidate(usize, SignedDistance);

impl BvhLeafCost for Candidate {
    fn cost(&self) -> f64 {
        self.1.distance
    }
}

/// Below this many obstacles a linear scan beats walking the tree.
const LINEAR_SCAN_MAX: usize = 8;

impl Scene {
    /// Builds a scene; every obstacle is inflated by `inflation` (≥ 0).
    pub fn new(raw: Vec<ConvexPolyhedron>, inflation: f64) -> CoreResult<Self> {
        if !inflation.is_finite() || inflation < 0.0 {
            return Err(CoreError::invalid(
                "inflation",
                inflation,
                "must be finite and >= 0",
            ));
        }
        let obstacles = raw
            .into_iter()
            .enumerate()
            .map(|(i, raw)| {
                let inflated = raw.inflated(inflation).map_err(|e| match e {
                    CoreError::DegenerateGeometry { reason, .. } => {
                        CoreError::degenerate(format!("obstacles[{i}]"), reason)
                    }
                    other => other,
                })?;
                Ok(Obstacle { raw, inflated })
            })
            .collect::<CoreResult<Vec<_>>>()?;
        let aabb = |p: &ConvexPolyhedron| {
            let (lo, hi) = p.aabb();
            Aabb::new(lo, hi)
        };
        let raw_leaves: Vec<Aabb> = obstacles.iter().map(|o| aabb(&o.raw)).collect();
        let inflated_leaves: Vec<Aabb> = obstacles.iter().map(|o| aabb(&o.inflated)).collect();
        Ok(Self {
            raw_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &raw_leaves),
            inflated_bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &inflated_leaves),
            names: vec![String::new(); obstacles.len()],
            obstacles,
            inflation,
            acm: SceneAcm::default(),
            search_cache: SearchCacheSlot::default(),
        })
    }

    /// This scene with its obstacles named (one name per obstacle, the object it belongs
    /// to: several obstacles may share one) and the allowed-collision matrix that names them.
    pub fn with_names_and_acm(mut self, names: Vec<String>, acm: SceneAcm) -> CoreResult<Self> {
        if names.len() != self.obstacles.len() {
            return Err(CoreError::invalid(
                "names",
                names.len(),
                format!("needs one name per obstacle ({})", self.obstacles.len()),
            ));
        }
        self.names = names;
        self.acm = acm;
        Ok(self)
    }

    /// Per obstacle, the name of its object ("" when unnamed).
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The allowed-collision matrix (empty unless given).
    #[must_use]
    pub fn acm(&self) -> &SceneAcm {
        &self.acm
    }

    /// The improved A*'s per-scene cache, built on first use.
    #[must_use]
    pub fn search_cache(&self) -> &SearchCache {
        self.search_cache.get_or_build(self)
    }

    /// The obstacles, in input order.
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The margin every face plane was moved out by.
    #[must_use]
    pub fn inflation(&self) -> f64 {
        self.inflation
    }

    /// Number of obstacles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// True for a scene without obstacles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Bounds of the inflated obstacles, `None` for an empty scene.
    #[must_use]
    pub fn inflated_bounds(&self) -> Option<(Point3, Point3)> {
        let mut it = self.obstacles.iter().map(|o| o.inflated.aabb());
        let first = it.next()?;
        Some(it.fold(first, |(lo, hi), (a, b)| (lo.inf(&a), hi.sup(&b))))
    }

    /// Index of an inflated obstacle that holds `x` (Eq. 3), if any.
    #[must_use]
    pub fn obstacle_containing(&self, x: &Point3) -> Option<usize> {
        if self.obstacles.len() <= LINEAR_SCAN_MAX {
            return self.obstacles.iter().position(|o| {
                let (lo, hi) = o.inflated.aabb();
                in_box(x, &lo, &hi) && o.inflated.contains_point(x)
            });
        }
        self.inflated_bvh
            .leaves(|node: &BvhNode| in_box(x, &node.mins(), &node.maxs()))
            .map(|i| i as usize)
            .filter(|&i| self.obstacles[i].inflated.contains_point(x))
            .min()
    }

    /// True when `x` is inside some inflated obstacle.
    #[inline]
    #[must_use]
    pub fn contains_point(&self, x: &Point3) -> bool {
        self.obstacle_containing(x).is_some()
    }

    /// The first inflated obstacle the segment `p0 p1` enters (smallest entry parameter).
    #[must_use]
    pub fn first_segment_hit(&self, p0: &Point3, p1: &Point3) -> Option<SegmentHit> {
        let mut best: Option<SegmentHit> = None;
        let mut consider = |i: usize| {
            if let Some((t_in, _)) =
                segment_polyhedron_interval(p0, p1, &self.obstacles[i].inflated)
            {
                if best.is_none_or(|b| t_in < b.t_enter) {
                    best = Some(SegmentHit {
                        obstacle: i,
                        t_enter: t_in,
                    });
                }
            }
        };
        let slab = SegmentSlab::new(p0, p1);
        if self.obstacles.len() <= LINEAR_SCAN_MAX {
            for (i, o) in self.obstacles.iter().enumerate() {
                let (lo, hi) = o.inflated.aabb();
                if slab.meets(&lo, &hi) {
                    consider(i);
                }
            }
        } else {
            for i in self
                .inflated_bvh
                .leaves(|node: &BvhNode| slab.meets(&node.mins(), &node.maxs()))
            {
                consider(i as usize);
            }
        }
        best
    }

    /// True when the segment passes through the interior of some inflated obstacle (exact).
    #[must_use]
    pub fn segment_collides(&self, p0: &Point3, p1: &Point3) -> bool {
        let slab = SegmentSlab::new(p0, p1);
        if self.obstacles.len() <= LINEAR_SCAN_MAX {
            return self.obstacles.iter().any(|o| {
                let (lo, hi) = o.inflated.aabb();
                slab.meets(&lo, &hi) && segment_polyhedron_interval(p0, p1, &o.inflated).is_some()
            });
        }
        self.inflated_bvh
            .leaves(|node: &BvhNode| slab.meets(&node.mins(), &node.maxs()))
            .any(|i| {
                segment_polyhedron_interval(p0, p1, &self.obstacles[i as usize].inflated).is_some()
            })
    }

    /// The nearest raw obstacle to the segment `p0 p1` (a point when `p0 == p1`), with its
    /// index; obstacles farther than `cutoff` may be skipped. `None` for an empty scene or
    /// when nothing is within `cutoff`.
    #[must_use]
    pub fn nearest_to_segment(
        &self,
        p0: &Point3,
        p1: &Point3,
        cutoff: f64,
    ) -> Option<(usize, SignedDistance)> {
        let seg_lo = p0.inf(p1);
        let seg_hi = p0.sup(p1);
        if self.obstacles.len() <= LINEAR_SCAN_MAX {
            let mut best: Option<(usize, SignedDistance)> = None;
            let mut bound = cutoff;
            for (i, o) in self.obstacles.iter().enumerate() {
                let (lo, hi) = o.raw.aabb();
                // Overlapping bounds are always visited: the deepest penetration must be found.
                if box_box_distance(&seg_lo, &seg_hi, &lo, &hi) <= bound.max(0.0) {
                    let d = self.distance_to_obstacle(p0, p1, i);
                    if d.distance <= bound
                        && best.as_ref().is_none_or(|b| d.distance < b.1.distance)
                    {
                        bound = d.distance;
                        best = Some((i, d));
                    }
                }
            }
            best
        } else {
            // Best-first descent (nearer child first) so the bound tightens early. Boxes that
            // overlap the segment's bounds cost −∞ so the deepest penetration is always found.
            self.raw_bvh
                .find_best(
                    cutoff,
                    |node: &BvhNode, _| {
                        let d = box_box_distance(&seg_lo, &seg_hi, &node.mins(), &node.maxs());
                        if d == 0.0 {
                            f64::MIN
                        } else {
                            d
                        }
                    },
                    |leaf, _| {
                        Some(Candidate(
                            leaf as usize,
                            self.distance_to_obstacle(p0, p1, leaf as usize),
                        ))
                    },
                )
                .map(|(_, Candidate(i, d))| (i, d))
                .filter(|(_, d)| d.distance <= cutoff)
        }
    }

    fn distance_to_obstacle(&self, p0: &Point3, p1: &Point3, i: usize) -> SignedDistance {
        if p0 == p1 {
            distance_point_polyhedron(p0, &self.obstacles[i].raw)
        } else {
            distance_segment_polyhedron(p0, p1, &self.obstacles[i].raw)
        }
    }

    /// Signed distance from the segment to the nearest raw obstacle (+∞ for an empty scene).
    #[must_use]
    pub fn distance_to_segment(&self, p0: &Point3, p1: &Point3) -> f64 {
        self.nearest_to_segment(p0, p1, f64::INFINITY)
            .map_or(f64::INFINITY, |(_, d)| d.distance)
    }

    /// Signed distance from `x` to the nearest raw obstacle (+∞ for an empty scene).
    #[must_use]
    pub fn distance_to_point(&self, x: &Point3) -> f64 {
        self.distance_to_segment(x, x)
    }
}

#[inline]
fn in_box(x: &Point3, lo: &Point3, hi: &Point3) -> bool {
    (0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
}

/// The segment `p0 p1` prepared for slab tests against many boxes: "does the closed segment
/// meet the closed box", with the direction's reciprocals computed once.
pub(crate) struct SegmentSlab {
    p0: [f64; 3],
    d: [f64; 3],
    inv: [f64; 3],
}

impl SegmentSlab {
    #[must_use]
    pub(crate) fn new(p0: &Point3, p1: &Point3) -> Self {
        let d = p1 - p0;
        Self {
            p0: [p0.x, p0.y, p0.z],
            d: [d.x, d.y, d.z],
            inv: [1.0 / d.x, 1.0 / d.y, 1.0 / d.z],
        }
    }

    /// Does the closed segment meet the closed box `[lo, hi]`?
    #[must_use]
    #[inline]
    pub(crate) fn meets<B: std::ops::Index<usize, Output = f64>>(&self, lo: &B, hi: &B) -> bool {
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for k in 0..3 {
            if self.d[k].abs() < 1e-300 {
                if self.p0[k] < lo[k] || self.p0[k] > hi[k] {
                    return false;
                }
                continue;
            }
            let (a, b) = (
                (lo[k] - self.p0[k]) * self.inv[k],
                (hi[k] - self.p0[k]) * self.inv[k],
            );
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

/// Euclidean distance between two axis-aligned boxes (0 when they overlap).
#[inline]
#[must_use]
pub fn box_box_distance(alo: &Point3, ahi: &Point3, blo: &Point3, bhi: &Point3) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let gap = (blo[k] - ahi[k]).max(alo[k] - bhi[k]).max(0.0);
        s += gap * gap;
    }
    s.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_scene(n: usize, seed: u64) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let boxes = (0..n)
            .map(|_| {
                ConvexPolyhedron::from_box(
                    &Point3::new(
                        rng.gen_range(0.0..50.0),
                        rng.gen_range(0.0..50.0),
                        rng.gen_range(0.0..50.0),
                    ),
                    &Vector3::new(
                        rng.gen_range(0.5..4.0),
                        rng.gen_range(0.5..4.0),
                        rng.gen_range(0.5..4.0),
                    ),
                    &Rotation3::from_euler_angles(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    ),
                )
                .unwrap()
            })
            .collect();
        Scene::new(boxes, 0.3).unwrap()
    }

    /// The BVH paths (many obstacles) agree with brute force over every obstacle.
    #[test]
    fn bvh_queries_match_brute_force() {
        let scene = random_scene(200, 1);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..2000 {
            let p = Point3::new(
                rng.gen_range(-5.0..55.0),
                rng.gen_range(-5.0..55.0),
                rng.gen_range(-5.0..55.0),
            );
            let q = p + Vector3::new(
                rng.gen_range(-6.0..6.0),
                rng.gen_range(-6.0..6.0),
                rng.gen_range(-6.0..6.0),
            );
            let brute_in = scene
                .obstacles()
                .iter()
                .any(|o| o.inflated.contains_point(&p));
            assert_eq!(scene.contains_point(&p), brute_in);
            let brute_seg = scene
                .obstacles()
                .iter()
                .any(|o| segment_polyhedron_interval(&p, &q, &o.inflated).is_some());
            assert_eq!(scene.segment_collides(&p, &q), brute_seg);
            assert_eq!(scene.first_segment_hit(&p, &q).is_some(), brute_seg);
            let brute_d = scene
                .obstacles()
                .iter()
                .map(|o| distance_segment_polyhedron(&p, &q, &o.raw).distance)
                .fold(f64::INFINITY, f64::min);
            let got = scene.distance_to_segment(&p, &q);
            assert!((got - brute_d).abs() < 1e-9, "{got} vs {brute_d}");
        }
    }

    #[test]
    fn empty_scene_is_free_and_infinitely_far() {
        let s = Scene::new(vec![], 0.5).unwrap();
        assert!(!s.contains_point(&Point3::origin()));
        assert_eq!(s.distance_to_point(&Point3::origin()), f64::INFINITY);
        assert!(s.inflated_bounds().is_none());
        assert!(Scene::new(vec![], -1.0).is_err());
        assert!(Scene::new(vec![], f64::NAN).is_err());
    }

    #[test]
    fn first_hit_is_the_nearest_along_the_segment() {
        let mk = |x: f64| {
            ConvexPolyhedron::from_box(
                &Point3::new(x, 0.0, 0.0),
                &Vector3::new(1.0, 1.0, 1.0),
                &Rotation3::identity(),
            )
            .unwrap()
        };
        let s = Scene::new(vec![mk(8.0), mk(4.0)], 0.0).unwrap();
        let hit = s
            .first_segment_hit(&Point3::origin(), &Point3::new(10.0, 0.0, 0.0))
            .unwrap();
        assert_eq!(hit.obstacle, 1);
        assert!((hit.t_enter - 0.35).abs() < 1e-12);
    }
}
