//! Distances between segments and between capsules (segment + radius): the closest points
//! of two segments, clamped to them (Ericson, *Real-Time Collision Detection* §5.1.9).

use crate::kinematics::WorldCapsule;
use crate::math::{Point3, Vector3};

/// Surface distance between two capsules (negative when they overlap).
#[must_use]
pub fn distance_capsule_capsule(a: &WorldCapsule, b: &WorldCapsule) -> f64 {
    distance_segment_segment(&a.0, &a.1, &b.0, &b.1) - a.2 - b.2
}

/// Distance between segments `p0 p1` and `q0 q1` (clamped closest points; degenerate
/// segments handled as points).
#[must_use]
pub fn distance_segment_segment(p0: &Point3, p1: &Point3, q0: &Point3, q1: &Point3) -> f64 {
    let d1: Vector3 = p1 - p0;
    let d2: Vector3 = q1 - q0;
    let r: Vector3 = p0 - q0;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    const EPS: f64 = 1e-18;
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.norm();
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let cp = p0 + d1 * s;
    let cq = q0 + d2 * t;
    (cp - cq).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let o = Point3::origin();
        let x = Point3::new(1.0, 0.0, 0.0);
        let a = Point3::new(0.5, 1.0, -1.0);
        let b = Point3::new(0.5, 1.0, 1.0);
        assert!((distance_segment_segment(&o, &x, &a, &b) - 1.0).abs() < 1e-12);
        assert!((distance_segment_segment(&o, &o, &x, &x) - 1.0).abs() < 1e-12);
        let c = Point3::new(2.0, 0.0, 0.0);
        assert!(
            (distance_segment_segment(&o, &x, &c, &Point3::new(3.0, 0.0, 0.0)) - 1.0).abs() < 1e-12
        );
    }
}
