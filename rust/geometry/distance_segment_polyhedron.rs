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
    if far_field(p0, p1, poly) {
        return plane_bound(p0, p1, poly);
    }
    let segment = Segment::new(*p0, *p1);
    // parry asserts on some degenerate simplices (`denom != 0.0` in point_tetrahedron, found
    // by `cargo fuzz run segment_kernels`); a panic must not reach Python, so it is caught
    // and answered with the conservative bound.
    let contact = std::panic::catch_unwind(|| {
        contact_support_map_support_map(
            &Isometry3::identity(),
            &segment,
            poly.parry_shape(),
            f64::MAX,
        )
    });
    let Ok(contact) = contact else {
        return plane_bound(p0, p1, poly);
    };
    match contact {
        Some(c) if c.dist > 0.0 && (p1 - p0).norm() < SHORT_SEGMENT_RATIO * c.dist => {
            // GJK stops within a relative tolerance and, on a segment short against its
            // distance, may stop at the farther end point (seen: 2e-6 m too far at 1.8 m for a
            // 2e-6 m segment). The end points' exact distances cap it there.
            let gjk = SignedDistance {
                distance: c.dist,
                point_on_query: c.point1,
                point_on_obstacle: c.point2,
            };
            [
                gjk,
                distance_point_polyhedron(p0, poly),
                distance_point_polyhedron(p1, poly),
            ]
            .into_iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
            .unwrap_or(gjk)
        }
        Some(c) => SignedDistance {
            distance: c.dist,
            point_on_query: c.point1,
            point_on_obstacle: c.point2,
        },
        // GJK gives up only on numerically degenerate input. The nearer end point would be an
        // upper bound on the distance, unsafe inside a validator; the plane bound is a lower one.
        None => plane_bound(p0, p1, poly),
    }
}

/// A segment shorter than this fraction of its GJK distance is capped by its end points'
/// exact distances (see [`distance_segment_polyhedron`]); longer ones never needed it in
/// 20,000 property-test cases.
const SHORT_SEGMENT_RATIO: f64 = 1e-2;

/// Segments this many obstacle sizes away (or with squares near overflow) are beyond GJK's
/// precision: the simplex degenerates and parry panicked on `-1.2e294` (fuzz finding).
const FAR_FIELD_RATIO: f64 = 1e8;

fn far_field(p0: &Point3, p1: &Point3, poly: &ConvexPolyhedron) -> bool {
    let (lo, hi) = poly.aabb();
    let size = (hi - lo).norm().max(1e-300);
    let centre = nalgebra::center(&lo, &hi);
    [p0, p1]
        .iter()
        .any(|p| p.coords.amax() > 1e150 || (*p - centre).amax() > FAR_FIELD_RATIO * size.max(1.0))
}

/// A conservative signed distance from plane tests alone: when the segment enters the
/// polyhedron, the (negative) depth of the middle of the part inside; otherwise a lower bound
/// on the distance, the largest plane distance both end points are in front of (0 when no
/// face plane separates them, i.e. "touching" — never farther than the truth).
fn plane_bound(p0: &Point3, p1: &Point3, poly: &ConvexPolyhedron) -> SignedDistance {
    if let Some((t0, t1)) = super::segment_polyhedron_interval(p0, p1, poly) {
        let m = Point3::from(p0.coords * (1.0 - 0.5 * (t0 + t1)) + p1.coords * (0.5 * (t0 + t1)));
        return distance_point_polyhedron(&m, poly);
    }
    let mut best = (f64::NEG_INFINITY, *p0);
    for plane in poly.planes() {
        let (a, b) = (plane.signed_distance(p0), plane.signed_distance(p1));
        let (d, p) = if a <= b { (a, *p0) } else { (b, *p1) };
        if d > best.0 {
            best = (d, p);
        }
    }
    let on_obstacle = distance_point_polyhedron(&best.1, poly).point_on_obstacle;
    SignedDistance {
        distance: best.0.max(0.0),
        point_on_query: best.1,
        point_on_obstacle: on_obstacle,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};
    use proptest::prelude::*;

    #[test]
    fn far_and_degenerate_segments_do_not_panic() {
        // `cargo fuzz run segment_kernels`: parry's GJK asserted `denom != 0.0`.
        let poly = ConvexPolyhedron::from_box(
            &Point3::new(1.0, 1.0, -0.1),
            &Vector3::new(12.8, 4.75, 12.8),
            &Rotation3::from_euler_angles(-0.025, -2.275, 2.525),
        )
        .unwrap();
        let p0 = Point3::new(
            -9.165493702050547e151,
            -1.2375769169357085e294,
            1.0655661574639008e-255,
        );
        let d = distance_segment_polyhedron(&p0, &Point3::origin(), &poly);
        // The segment ends at the origin, inside the box: contact or penetration, never apart.
        assert!(d.distance <= 0.0, "{d:?}");
        let far = Point3::new(1e12, 0.0, 0.0);
        let d = distance_segment_polyhedron(&far, &Point3::new(1e12, 1.0, 0.0), &poly);
        // Far field: a conservative lower bound from the face planes, never above the truth.
        assert!(d.distance > 0.5e12 && d.distance <= 1e12, "{d:?}");
    }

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

    /// Brute-force distance from `x` to the axis-aligned box `lo`..`hi` (clamping).
    fn aabb_oracle(x: &Point3, lo: &Vector3, hi: &Vector3) -> f64 {
        let outside = (lo - x.coords).sup(&(x.coords - hi));
        let apart = outside.map(|v| v.max(0.0)).norm();
        if apart > 0.0 {
            apart
        } else {
            outside.max()
        }
    }

    proptest! {
        /// Degenerate shapes (slivers down to 1e-9, segments of 1e-12 and of 1e6, end points on
        /// the faces): the distance is never above the truth by more than GJK's tolerance,
        /// 1e-7 (1 + d) m (seen: 1e-8 m on a 2e-8 m sliver, 1.1e-7 m at 2.4 m from a 2e-8 m
        /// segment), whatever path the kernel takes (GJK, its failure, the far-field or panic
        /// fallback).
        #[test]
        fn degenerate_shapes_never_overstate_the_distance(
            size_exp in prop::array::uniform3(-9.0f64..1.0),
            a in prop::array::uniform3(-2.0f64..2.0),
            dir in prop::array::uniform3(-1.0f64..1.0),
            len_exp in -12.0f64..6.0,
            snap in 0usize..4,
        ) {
            let half = Vector3::from(size_exp.map(|e| 0.5 * 10f64.powf(e)));
            let Ok(poly) = ConvexPolyhedron::from_box(
                &Point3::origin(), &(2.0 * half), &Rotation3::identity()) else {
                return Ok(());
            };
            let mut p0 = Point3::from(a);
            if snap > 0 {
                // Put the start on a face plane (a common degenerate contact).
                p0[snap - 1] = half[snap - 1];
            }
            let d = Vector3::from(dir);
            if d.norm() < 1e-6 {
                return Ok(());
            }
            let p1 = p0 + d.normalize() * 10f64.powf(len_exp);
            let got = distance_segment_polyhedron(&p0, &p1, &poly).distance;
            let truth = (0..=4000)
                .map(|k| aabb_oracle(&(p0 + (p1 - p0) * (k as f64 / 4000.0)), &-half, &half))
                .fold(f64::INFINITY, f64::min);
            // Samples over-estimate the minimum by at most half a sample spacing.
            let spacing = (p1 - p0).norm() / 4000.0;
            prop_assert!(got <= truth.max(0.0) + 1e-7 * (1.0 + truth.abs()) + spacing, "got {got}, sampled {truth}");
        }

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
