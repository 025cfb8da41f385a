//! Conservative bounds of a link's shapes: one capsule and a chain of spheres that contain
//! every shape, so that a pair whose bounds are far apart costs no GJK call.
//!
//! The capsule runs along the principal axis of the shapes' points and is the smallest
//! capsule on that axis that contains them; the spheres, centred on the capsule's segment
//! at a spacing of one capsule radius, have radius `√1.25 ×` the capsule's and so contain
//! it (overshoot ≤ 12% of the capsule radius beyond the capsule).

use nalgebra::{Matrix3, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::math::{Point3, Vector3};

/// A capsule bound in the link frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CapsuleBound {
    /// Segment end (m, link frame).
    pub p0: Point3,
    /// Segment end (m, link frame); equal to `p0` for a sphere.
    pub p1: Point3,
    /// Radius (m).
    pub radius: f64,
}

/// A sphere bound in the link frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphereBound {
    /// Centre (m, link frame).
    pub center: Point3,
    /// Radius (m).
    pub radius: f64,
}

/// The smallest capsule along the principal axis of `points` that contains every point
/// grown by its rounding (`points[i].1`, m). `None` for an empty list.
#[must_use]
pub fn fit_capsule(points: &[(Point3, f64)]) -> Option<CapsuleBound> {
    let n = points.len();
    if n == 0 {
        return None;
    }
    let mean = points
        .iter()
        .fold(Vector3::zeros(), |acc, (p, _)| acc + p.coords)
        / n as f64;
    let mut cov = Matrix3::zeros();
    for (p, _) in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imax();
    let axis = eig.eigenvectors.column(k).into_owned();
    let axis = if axis.norm() > 1e-12 && axis.iter().all(|v| v.is_finite()) {
        axis.normalize()
    } else {
        Vector3::z()
    };
    let split = |p: &Point3| {
        let d = p.coords - mean;
        let t = d.dot(&axis);
        (t, (d - axis * t).norm())
    };
    let radius = points
        .iter()
        .map(|(p, rho)| split(p).1 + rho)
        .fold(0.0, f64::max);
    // Segment [a, b] on the axis covers point i iff it meets [t - s, t + s], with
    // s = √((r - ρ)² - d²): a ≤ min(t + s), b ≥ max(t - s).
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (p, rho) in points {
        let (t, d) = split(p);
        let s = ((radius - rho).powi(2) - d * d).max(0.0).sqrt();
        lo = lo.min(t + s);
        hi = hi.max(t - s);
    }
    let (a, b) = if lo <= hi {
        (lo, hi)
    } else {
        ((lo + hi) / 2.0, (lo + hi) / 2.0)
    };
    // Round-off in s can leave a point a hair outside: pad by a relative epsilon.
    let radius = radius * (1.0 + 1e-9) + 1e-12;
    Some(CapsuleBound {
        p0: Point3::from(mean + axis * a),
        p1: Point3::from(mean + axis * b),
        radius,
    })
}

/// Spheres that together contain `capsule`: centres every `radius` along the segment (at
/// least one), radius `√1.25 · radius`.
#[must_use]
pub fn spheres_covering(capsule: &CapsuleBound) -> Vec<SphereBound> {
    let r = capsule.radius;
    let len = (capsule.p1 - capsule.p0).norm();
    let n = ((len / r).ceil() as usize).max(1);
    let big = r * 1.25_f64.sqrt();
    (0..=n)
        .map(|i| SphereBound {
            center: capsule.p0 + (capsule.p1 - capsule.p0) * (i as f64 / n as f64),
            radius: big,
        })
        .collect()
}

/// Distance from `p` to the segment `a`–`b`.
#[cfg(test)]
fn point_segment_distance(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_contains_every_point_and_is_tight_on_a_rod() {
        let pts: Vec<(Point3, f64)> = (0..=20)
            .flat_map(|i| {
                let z = f64::from(i) * 0.05;
                [
                    (Point3::new(0.03, 0.0, z), 0.0),
                    (Point3::new(-0.03, 0.01, z), 0.0),
                ]
            })
            .collect();
        let c = fit_capsule(&pts).unwrap();
        for (p, _) in &pts {
            assert!(point_segment_distance(p, &c.p0, &c.p1) <= c.radius);
        }
        assert!(c.radius < 0.04, "{c:?}");
        for s in spheres_covering(&c) {
            assert!(s.radius <= 1.12 * c.radius);
        }
    }

    #[test]
    fn spheres_cover_the_capsule_surface() {
        let c = CapsuleBound {
            p0: Point3::new(0.0, 0.0, 0.0),
            p1: Point3::new(0.37, 0.1, 0.0),
            radius: 0.05,
        };
        let spheres = spheres_covering(&c);
        let dir = (c.p1 - c.p0).normalize();
        let perp = dir.cross(&Vector3::z()).normalize();
        for i in 0..=200 {
            for k in 0..16 {
                let t = f64::from(i) / 200.0;
                let ang = f64::from(k) * std::f64::consts::PI / 8.0;
                let off = (perp * ang.cos() + Vector3::z() * ang.sin()) * c.radius;
                let p = c.p0 + (c.p1 - c.p0) * t + off;
                assert!(spheres
                    .iter()
                    .any(|s| (p - s.center).norm() <= s.radius + 1e-12));
            }
        }
    }
}
