//! Exact segment-versus-convex-polyhedron test by clipping the segment against every face
//! half-space (Cyrus–Beck). Exact in the sense that diagonal moves cannot clip a corner
//! unseen, unlike testing sampled points.

use super::polyhedron::ConvexPolyhedron;
use crate::math::Point3;

/// Parameter band below which an overlap is treated as a graze, not a collision.
const T_EPS: f64 = 1e-12;

/// The interval `(t_in, t_out) ⊂ [0, 1]` of `p0 + t (p1 − p0)` that lies strictly inside the
/// polyhedron, or `None` when the segment only touches or misses it.
#[must_use]
pub fn segment_polyhedron_interval(
    p0: &Point3,
    p1: &Point3,
    poly: &ConvexPolyhedron,
) -> Option<(f64, f64)> {
    let d = p1 - p0;
    let mut t_in = 0.0_f64;
    let mut t_out = 1.0_f64;
    for plane in poly.planes() {
        // Inside the face half-space when T(p0) + t·(n·d) < 0.
        let start = plane.signed_distance(p0);
        let rate = plane.normal.dot(&d);
        if rate.abs() < 1e-300 {
            if start >= 0.0 {
                return None;
            }
            continue;
        }
        let t = -start / rate;
        if rate < 0.0 {
            t_in = t_in.max(t);
        } else {
            t_out = t_out.min(t);
        }
        if t_in >= t_out - T_EPS {
            return None;
        }
    }
    Some((t_in, t_out))
}

/// True when the segment `p0 p1` passes through the interior of `poly`.
#[inline]
#[must_use]
pub fn intersection_test_segment_polyhedron(
    p0: &Point3,
    p1: &Point3,
    poly: &ConvexPolyhedron,
) -> bool {
    segment_polyhedron_interval(p0, p1, poly).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation3, Vector3};
    use proptest::prelude::*;

    fn cube() -> ConvexPolyhedron {
        ConvexPolyhedron::from_box(
            &Point3::origin(),
            &Vector3::new(2.0, 2.0, 2.0),
            &Rotation3::identity(),
        )
        .unwrap()
    }

    #[test]
    fn crossing_missing_and_grazing() {
        let c = cube();
        let hit = segment_polyhedron_interval(
            &Point3::new(-3.0, 0.0, 0.0),
            &Point3::new(3.0, 0.0, 0.0),
            &c,
        )
        .unwrap();
        assert!((hit.0 - 1.0 / 3.0).abs() < 1e-12 && (hit.1 - 2.0 / 3.0).abs() < 1e-12);
        assert!(!intersection_test_segment_polyhedron(
            &Point3::new(-3.0, 2.0, 0.0),
            &Point3::new(3.0, 2.0, 0.0),
            &c
        ));
        // Sliding along a face touches but does not enter.
        assert!(!intersection_test_segment_polyhedron(
            &Point3::new(-3.0, 1.0, 0.0),
            &Point3::new(3.0, 1.0, 0.0),
            &c
        ));
        // A diagonal that cuts a corner is caught even though both ends are outside.
        assert!(intersection_test_segment_polyhedron(
            &Point3::new(0.5, 1.2, 0.0),
            &Point3::new(1.2, 0.5, 0.0),
            &c
        ));
    }

    proptest! {
        /// Oracle: dense sampling of the segment agrees with the clipping test.
        #[test]
        fn agrees_with_dense_sampling(
            a in prop::array::uniform3(-3.0f64..3.0),
            b in prop::array::uniform3(-3.0f64..3.0),
            yaw in -3.0f64..3.0,
        ) {
            let poly = ConvexPolyhedron::from_box(
                &Point3::new(0.1, -0.2, 0.3),
                &Vector3::new(2.0, 1.0, 1.5),
                &Rotation3::from_euler_angles(0.3, -0.2, yaw),
            ).unwrap();
            let (p0, p1) = (Point3::from(a), Point3::from(b));
            let sampled = (0..=4000).any(|k| {
                let t = k as f64 / 4000.0;
                poly.contains_point(&(p0 + (p1 - p0) * t))
            });
            let exact = intersection_test_segment_polyhedron(&p0, &p1, &poly);
            // Sampling can only miss a hit (a sliver shorter than the sample spacing).
            if sampled { prop_assert!(exact); }
            if exact && !sampled {
                let (t0, t1) = segment_polyhedron_interval(&p0, &p1, &poly).unwrap();
                prop_assert!((t1 - t0) * (p1 - p0).norm() < 2e-3);
            }
        }
    }
}
