//! Signed distance between two posed convex shapes (GJK, then EPA when they overlap), with
//! witness points. When EPA fails the answer is a lower bound, flagged inexact: never an
//! upper bound, so a caller that trusts it can only be too careful.

use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};

use parry3d_f64::shape::SupportMap;

use super::link_shape::LinkShape;
use crate::math::{Isometry3, Point3, Vector3};

/// A convex shape placed in the world, as GJK needs it.
#[derive(Clone, Copy)]
pub struct Posed<'a> {
    /// `world_from_parry`: the pose of the parry shape's own frame.
    pub world_from_shape: Isometry3,
    /// The shape.
    pub shape: &'a dyn SupportMap,
    /// A point (world) and a radius (m) whose ball contains the shape.
    pub ball: (Point3, f64),
}

impl<'a> Posed<'a> {
    /// A scene obstacle (world frame) with the ball of its bounding box.
    #[must_use]
    pub fn obstacle(obs: &'a crate::geometry::ConvexPolyhedron) -> Self {
        let (lo, hi) = obs.aabb();
        Self {
            world_from_shape: Isometry3::identity(),
            shape: obs.parry_shape(),
            ball: (nalgebra::center(&lo, &hi), (hi - lo).norm() / 2.0),
        }
    }

    /// A link shape at `world_from_shape` (the URDF shape frame).
    #[must_use]
    pub fn link_shape(world_from_shape: &Isometry3, s: &'a LinkShape) -> Self {
        Posed {
            world_from_shape: world_from_shape * s.shape_from_parry(),
            shape: s.support_map(),
            ball: (world_from_shape * Point3::origin(), s.radius_about_origin()),
        }
    }
}

/// The gap between two shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Signed distance (m): positive when apart, negative when penetrating (minus the
    /// penetration depth).
    pub distance_m: f64,
    /// Witness point on the first shape (world frame).
    pub point_a: Point3,
    /// Witness point on the second shape (world frame).
    pub point_b: Point3,
    /// False when EPA failed and `distance_m` is a lower bound (the witnesses are then the
    /// shapes' origins).
    pub exact: bool,
}

/// Signed distance between `a` and `b`, or `None` when it exceeds `max_distance_m` (≥ 0;
/// `f64::INFINITY` for always).
#[must_use]
pub fn signed_distance(a: &Posed<'_>, b: &Posed<'_>, max_distance_m: f64) -> Option<Gap> {
    let pa = a.world_from_shape;
    let pos12 = pa.inv_mul(&b.world_from_shape);
    let (g1, g2) = (a.shape, b.shape);
    let dir = if pos12.translation.vector.norm() > 1e-12 {
        pos12.translation.vector
    } else {
        Vector3::x()
    };
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CSOPoint::from_shapes(&pos12, g1, g2, &dir));
    let max = if max_distance_m.is_finite() {
        max_distance_m.max(0.0)
    } else {
        f64::MAX
    };
    match gjk::closest_points(&pos12, g1, g2, max, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2_1, n1) => Some(Gap {
            distance_m: (p2_1 - p1).dot(&n1),
            point_a: pa * p1,
            point_b: pa * p2_1,
            exact: true,
        }),
        GJKResult::Intersection => {
            let mut epa = EPA::new();
            match epa.closest_points(&pos12, g1, g2, &simplex) {
                Some((p1, p2_1, n1)) => Some(Gap {
                    distance_m: (p2_1 - p1).dot(&n1).min(0.0),
                    point_a: pa * p1,
                    point_b: pa * p2_1,
                    exact: true,
                }),
                // Separating the bounding spheres separates the shapes, so the depth is at
                // most the sum of their radii.
                None => Some(Gap {
                    distance_m: -(a.ball.1 + b.ball.1),
                    point_a: a.ball.0,
                    point_b: b.ball.0,
                    exact: false,
                }),
            }
        }
        GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::link_shape::ShapeSpec;

    fn sd(pa: &Isometry3, a: &LinkShape, pb: &Isometry3, b: &LinkShape, max: f64) -> Option<Gap> {
        signed_distance(&Posed::link_shape(pa, a), &Posed::link_shape(pb, b), max)
    }

    fn boxed(h: [f64; 3]) -> LinkShape {
        LinkShape::new(ShapeSpec::Box { half_extents: h }, "box").unwrap()
    }

    /// Dense-sampling oracle: the least distance between points sampled on both surfaces
    /// (an upper bound on the true separation that converges from above).
    fn sampled_distance(pa: &Isometry3, a: &[Point3], pb: &Isometry3, b: &[Point3]) -> f64 {
        let wb: Vec<Point3> = b.iter().map(|p| pb * p).collect();
        a.iter()
            .map(|p| {
                let w = pa * p;
                wb.iter()
                    .map(|q| (w - q).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn box_surface_samples(h: [f64; 3], n: usize) -> Vec<Point3> {
        let mut out = Vec::new();
        let f = |i: usize, hh: f64| -hh + 2.0 * hh * (i as f64) / (n as f64 - 1.0);
        for i in 0..n {
            for j in 0..n {
                for (s, axis) in [
                    (-1.0, 0),
                    (1.0, 0),
                    (-1.0, 1),
                    (1.0, 1),
                    (-1.0, 2),
                    (1.0, 2),
                ] {
                    let p = match axis {
                        0 => Point3::new(s * h[0], f(i, h[1]), f(j, h[2])),
                        1 => Point3::new(f(i, h[0]), s * h[1], f(j, h[2])),
                        _ => Point3::new(f(i, h[0]), f(j, h[1]), s * h[2]),
                    };
                    out.push(p);
                }
            }
        }
        out
    }

    #[test]
    fn box_box_distance_matches_dense_sampling_and_witnesses_are_on_the_shapes() {
        let ha = [0.1, 0.2, 0.05];
        let hb = [0.3, 0.05, 0.1];
        let (a, b) = (boxed(ha), boxed(hb));
        let (sa, sb) = (box_surface_samples(ha, 25), box_surface_samples(hb, 25));
        for k in 0..12 {
            let t = f64::from(k);
            let pa = Isometry3::new(
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(0.3 * t, 0.1, -0.2 * t),
            );
            let pb = Isometry3::new(
                Vector3::new(0.5 + 0.02 * t, 0.1 * t.sin(), 0.3),
                Vector3::new(0.1, 0.7 * t, 0.2),
            );
            let gap = sd(&pa, &a, &pb, &b, f64::INFINITY).unwrap();
            let oracle = sampled_distance(&pa, &sa, &pb, &sb);
            if oracle > 0.02 {
                // Samples every ~1.7 cm: the oracle overshoots by at most a few mm.
                assert!(gap.distance_m <= oracle + 1e-9, "{k}: {gap:?} vs {oracle}");
                assert!(gap.distance_m >= oracle - 0.02, "{k}: {gap:?} vs {oracle}");
                assert!(((gap.point_a - gap.point_b).norm() - gap.distance_m).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn overlapping_boxes_give_minus_the_penetration_depth() {
        let a = boxed([0.5, 0.5, 0.5]);
        let b = boxed([0.5, 0.5, 0.5]);
        let pb = Isometry3::translation(0.9, 0.0, 0.0);
        let gap = sd(&Isometry3::identity(), &a, &pb, &b, 0.0).unwrap();
        assert!((gap.distance_m + 0.1).abs() < 1e-9, "{gap:?}");
        assert!(gap.exact);
    }

    #[test]
    fn far_pairs_beyond_the_cutoff_are_none() {
        let a = boxed([0.1, 0.1, 0.1]);
        let pb = Isometry3::translation(1.0, 0.0, 0.0);
        assert!(sd(&Isometry3::identity(), &a, &pb, &a, 0.5).is_none());
        let g = sd(&Isometry3::identity(), &a, &pb, &a, 0.9).unwrap();
        assert!((g.distance_m - 0.8).abs() < 1e-9);
    }

    #[test]
    fn cylinder_runs_along_z_as_in_urdf() {
        let c = LinkShape::new(
            ShapeSpec::Cylinder {
                radius: 0.05,
                half_length: 0.5,
            },
            "cyl",
        )
        .unwrap();
        let s = LinkShape::new(ShapeSpec::Sphere { radius: 0.1 }, "s").unwrap();
        let above = Isometry3::translation(0.0, 0.0, 1.0);
        let g = sd(&Isometry3::identity(), &c, &above, &s, 10.0).unwrap();
        assert!((g.distance_m - 0.4).abs() < 1e-9, "{g:?}");
    }
}
