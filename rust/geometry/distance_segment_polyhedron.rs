//! Signed distances from points and segments to convex polyhedra, with closest points.
//!
//! Apart: the Euclidean distance (GJK). Overlapping: minus the penetration depth (EPA), the
//! smallest translation that separates them. Both through parry's support-map queries, which
//! cover the paper's Eq. 6-20 case analysis (edge-edge and edge-face closest points) exactly.

use parry3d_f64::query::contact::contact_support_map_support_map;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Segment;

use super::polyhedron::ConvexPolyhedron;
use crate::math::{Isometry3, Point3};

/// A signed distance and the pair of closest (or deepest) points realising it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedDistance {
    /// Positive when apart, negative for penetration depth.
    pub distance: f64,
    /// The point on the query (segment or point).
    pub point_on_query: Point3,
    /// The point on the polyhedron.
    pub point_on_obstacle: Point3,
}

/// Signed distance from `x` to `poly`.
#[must_use]
pub fn distance_point_polyhedron(x: &Point3, poly: &ConvexPolyhedron) -> SignedDistance {
    let depth = poly.max_plane_distance(x);
    if depth < 0.0 {
        // Inside a convex polyhedron the nearest boundary point is on the nearest face plane.
        let nearest_face = poly
            .planes()
            .iter()
            .max_by(|a, b| a.signed_distance(x).total_cmp(&b.signed_distance(x)));
        let normal = nearest_face.map_or_else(crate::math::Vector3::zeros, |p| p.normal);
        return SignedDistance {
            distance: depth,
            point_on_query: *x,
            point_on_obstacle: x - normal * depth,
        };
    }
    let proj = poly
        .parry_shape()
        .project_point(&Isometry3::identity(), x, true);
    SignedDistance {
        distance: (proj.point - x).norm(),
        point_on_query: *x,
        point_on_obstacle: proj.point,
    }
}

/// Signed distance from the segment `p0 p1` to `poly`.
#[must_use]
pub fn distance_segment_polyhedron(
    p0: &Point3,
    p1: &Point3,
    poly: &ConvexPolyhedron,
) -> SignedDistance {
    if (p1 - p0).norm_squared() == 0.0 {
        return distance_point_polyhedron(p0, poly);
    }
    let segment = Segment::new(*p0, *p1);
    match contact_support_map_support_map(
        &Isometry3::identity(),
        &segment,
        poly.parry_shape(),
        f64::MAX,
    ) {
        Some(c) => SignedDistance {
            distance: c.dist,
            point_on_query: c.point1,
            point_on_obstacle: c.point2,
        },
        // GJK gives up only on numerically degenerate input; fall back to the end points.
        None => {
            let a = distance_point_polyhedron(p0, poly);
            let b = distance_point_polyhedron(p1, poly);
            if a.distance <= b.distance {
                a
            } else {
                b
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};
    use proptest::prelude::*;

    fn rotated_box() -> ConvexPolyhedron {
        ConvexPolyhedron::from_box(
            &Point3::new(0.2, 0.1, -0.3),
            &Vector3::new(2.0, 1.0, 0.6),
            &Rotation3::from_euler_angles(0.4, 0.2, -0.7),
        )
        .unwrap()
    }

    /// Brute-force distance from `x` to a box given by its frame: clamp in the box frame.
    fn box_oracle(x: &Point3) -> f64 {
        let rot = Rotation3::from_euler_angles(0.4, 0.2, -0.7);
        let local = rot.inverse() * (x - Point3::new(0.2, 0.1, -0.3));
        let half = Vector3::new(1.0, 0.5, 0.3);
        let outside = local.abs() - half;
        let apart = outside.map(|v| v.max(0.0)).norm();
        if apart > 0.0 {
            apart
        } else {
            outside.max()
        }
    }

    proptest! {
        #[test]
        fn point_distance_matches_box_oracle(a in prop::array::uniform3(-3.0f64..3.0)) {
            let x = Point3::from(a);
            let d = distance_point_polyhedron(&x, &rotated_box());
            prop_assert!((d.distance - box_oracle(&x)).abs() < 1e-9);
        }

        #[test]
        fn segment_distance_matches_dense_sampling(
            a in prop::array::uniform3(-3.0f64..3.0),
            b in prop::array::uniform3(-3.0f64..3.0),
        ) {
            let (p0, p1) = (Point3::from(a), Point3::from(b));
            let d = distance_segment_polyhedron(&p0, &p1, &rotated_box());
            let sampled = (0..=2000)
                .map(|k| box_oracle(&(p0 + (p1 - p0) * (k as f64 / 2000.0))))
                .fold(f64::INFINITY, f64::min);
            if sampled > 0.0 {
                // Exact is the true minimum: never above the samples, and close to them.
                prop_assert!(d.distance <= sampled + 1e-7);
                prop_assert!(d.distance >= sampled - 4e-3);
                prop_assert!((box_oracle(&d.point_on_obstacle)).abs() < 1e-6);
            } else {
                prop_assert!(d.distance <= 1e-7);
            }
        }
    }
}
