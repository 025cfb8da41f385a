//! A lower bound of the signed distance from many spheres to a box obstacle: the exact
//! sphere–box distance in the box frame (clamp), vectorised over the spheres like
//! [`super::distance_bound_spheres_polyhedron`].
//!
//! Most scene obstacles are boxes. For them the half-space bound `max_face(n · c − d)`
//! underestimates near edges and corners (by up to 42 % at a corner), which sends pairs the
//! spheres could decide on to the capsule and hull layers; the clamp is exact for the box.

use super::{ConvexPolyhedron, SphereSoa};
use crate::math::{Point3, Vector3};

/// Cosine beyond which two face normals count as antiparallel, and below which (in absolute
/// value) two face axes count as orthogonal, when recognising a box.
const AXIS_TOLERANCE: f64 = 1e-9;

/// An oriented box holding every vertex of a polyhedron that is a box: orthonormal axes,
/// centre and half-extents, grown by the round-off of the vertices so that the distance to
/// it never exceeds the distance to the vertices' hull (what exact queries measure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// `box_from_world` rows: the box axes (world).
    axes: [Vector3; 3],
    /// Centre (world).
    center: Point3,
    /// Half-extents along `axes` (m).
    half: [f64; 3],
}

impl OrientedBox {
    /// The box `poly` is, when its faces are three pairs of antiparallel, mutually
    /// orthogonal planes; `None` for any other polyhedron.
    #[must_use]
    pub fn of(poly: &ConvexPolyhedron) -> Option<Self> {
        let planes = poly.planes();
        if planes.len() != 6 {
            return None;
        }
        let mut axes: Vec<Vector3> = Vec::with_capacity(3);
        for p in planes {
            let n = p.normal;
            let known = axes.iter().any(|a| a.dot(&n).abs() > 1.0 - AXIS_TOLERANCE);
            if !known {
                if !planes
                    .iter()
                    .any(|q| q.normal.dot(&n) < -1.0 + AXIS_TOLERANCE)
                {
                    return None;
                }
                axes.push(n);
            }
        }
        if axes.len() != 3 || axes[0].dot(&axes[1]).abs() > AXIS_TOLERANCE {
            return None;
        }
        // Orthonormal axes (Gram–Schmidt of the face normals), then the extents of the
        // vertices along them: the box holds every vertex whatever round-off the planes carry.
        let e0 = axes[0].normalize();
        let e1 = (axes[1] - e0 * e0.dot(&axes[1])).normalize();
        let e2 = e0.cross(&e1);
        if e2.dot(&axes[2]).abs() < 1.0 - AXIS_TOLERANCE {
            return None;
        }
        let frame = [e0, e1, e2];
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in poly.vertices() {
            for k in 0..3 {
                let t = frame[k].dot(&v.coords);
                lo[k] = lo[k].min(t);
                hi[k] = hi[k].max(t);
            }
        }
        let mid: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let half = std::array::from_fn(|k| 0.5 * (hi[k] - lo[k]) * (1.0 + 1e-12) + 1e-12);
        let center = Point3::from(e0 * mid[0] + e1 * mid[1] + e2 * mid[2]);
        Some(Self {
            axes: frame,
            center,
            half,
        })
    }

    /// Axes (world, `box_from_world` rows), centre (world) and half-extents (m), for kernels
    /// that test against the box in its own frame (the state screen).
    #[must_use]
    pub(crate) fn axes_center_half(&self) -> (&[Vector3; 3], &Point3, &[f64; 3]) {
        (&self.axes, &self.center, &self.half)
    }

    /// Signed distance from `p` to the box: positive outside, minus the depth inside.
    #[must_use]
    #[inline]
    pub fn distance_to_point(&self, p: &Point3) -> f64 {
        let d = p - self.center;
        let q: [f64; 3] = std::array::from_fn(|k| self.axes[k].dot(&d).abs() - self.half[k]);
        let outside = q.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
        outside + q[0].max(q[1]).max(q[2]).min(0.0)
    }
}

#[inline(always)]
fn lanes(v: &[f64]) -> [f64; 4] {
    let mut out = [0.0; 4];
    out.copy_from_slice(v);
    out
}

#[inline(always)]
fn pos(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        0.0
    }
}

#[inline(always)]
fn max3(a: f64, b: f64, c: f64) -> f64 {
    let m = if a > b { a } else { b };
    if m > c {
        m
    } else {
        c
    }
}

/// `min_s (distance(c_s, box) − r_s)` over spheres `range` of `s`: the exact smallest signed
/// distance from those spheres to the box (a lower bound of the distance to what the spheres
/// cover; `+inf` for an empty range). The range's length must be a multiple of
/// [`super::SPHERE_LANES`]; extra entries beyond a multiple are ignored.
#[must_use]
pub fn distance_bound_spheres_box(
    s: &SphereSoa,
    range: std::ops::Range<usize>,
    b: &OrientedBox,
) -> f64 {
    let (xs, ys, zs, rs) = (
        &s.x[range.clone()],
        &s.y[range.clone()],
        &s.z[range.clone()],
        &s.r[range],
    );
    let [a0, a1, a2] = b.axes;
    let (cx, cy, cz) = (b.center.x, b.center.y, b.center.z);
    let [h0, h1, h2] = b.half;
    let mut best = [f64::INFINITY; 4];
    let blocks = xs
        .chunks_exact(4)
        .zip(ys.chunks_exact(4))
        .zip(zs.chunks_exact(4).zip(rs.chunks_exact(4)));
    for ((x, y), (z, r)) in blocks {
        let (x, y, z, r) = (lanes(x), lanes(y), lanes(z), lanes(r));
        let d: [f64; 4] = std::array::from_fn(|k| {
            let (dx, dy, dz) = (x[k] - cx, y[k] - cy, z[k] - cz);
            let q0 = (a0.x * dx + a0.y * dy + a0.z * dz).abs() - h0;
            let q1 = (a1.x * dx + a1.y * dy + a1.z * dz).abs() - h1;
            let q2 = (a2.x * dx + a2.y * dy + a2.z * dz).abs() - h2;
            let (o0, o1, o2) = (pos(q0), pos(q1), pos(q2));
            let inside = max3(q0, q1, q2);
            let inside = if inside < 0.0 { inside } else { 0.0 };
            (o0 * o0 + o1 * o1 + o2 * o2).sqrt() + inside - r[k]
        });
        best = std::array::from_fn(|k| if d[k] < best[k] { d[k] } else { best[k] });
    }
    best.iter().copied().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{distance_point_polyhedron, SPHERE_LANES};
    use crate::math::Rotation3;
    use proptest::prelude::*;

    proptest! {
        /// The clamp bound equals the exact sphere–box signed distance (parry's projection
        /// outside, the plane depth inside) and never exceeds it.
        #[test]
        fn bound_is_the_exact_distance_and_never_above_it(
            cx in -1.0..1.0f64, cy in -1.0..1.0f64, cz in -1.0..1.0f64,
            sx in 0.005..0.8f64, sy in 0.05..0.8f64, sz in 0.05..0.8f64,
            roll in -3.0..3.0f64, pitch in -1.5..1.5f64, yaw in -3.0..3.0f64,
            pts in proptest::collection::vec((-1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64, 0.0..0.3f64), 1..11),
        ) {
            let poly = ConvexPolyhedron::from_box(
                &Point3::new(cx, cy, cz),
                &Vector3::new(sx, sy, sz),
                &Rotation3::from_euler_angles(roll, pitch, yaw),
            ).unwrap();
            let b = OrientedBox::of(&poly).expect("a box is recognised");
            let mut s = SphereSoa::default();
            for &(x, y, z, r) in &pts {
                s.push(&Point3::new(x, y, z), r);
            }
            while s.len() % SPHERE_LANES != 0 {
                let (x, y, z, r) = pts[0];
                s.push(&Point3::new(x, y, z), r);
            }
            let exact = pts.iter().map(|&(x, y, z, r)| {
                distance_point_polyhedron(&Point3::new(x, y, z), &poly).distance - r
            }).fold(f64::INFINITY, f64::min);
            let bound = distance_bound_spheres_box(&s, 0..s.len(), &b);
            prop_assert!(bound <= exact + 1e-12, "{bound} > {exact}");
            prop_assert!(bound >= exact - 1e-9, "{bound} well below {exact}");
            let (x, y, z, r) = pts[0];
            let one = b.distance_to_point(&Point3::new(x, y, z)) - r;
            let exact_one = distance_point_polyhedron(&Point3::new(x, y, z), &poly).distance - r;
            prop_assert!(one <= exact_one + 1e-12 && one >= exact_one - 1e-9, "{one} vs {exact_one}");
        }
    }

    #[test]
    fn beats_the_half_space_bound_at_a_corner() {
        let poly = ConvexPolyhedron::from_box(
            &Point3::origin(),
            &Vector3::new(1.0, 1.0, 1.0),
            &Rotation3::identity(),
        )
        .unwrap();
        let b = OrientedBox::of(&poly).unwrap();
        let mut s = SphereSoa::default();
        for _ in 0..4 {
            s.push(&Point3::new(1.5, 1.5, 1.5), 0.1);
        }
        let d = distance_bound_spheres_box(&s, 0..4, &b);
        assert!((d - (3.0f64.sqrt() - 0.1)).abs() < 1e-9, "{d}");
        let half_space = crate::geometry::distance_bound_spheres_polyhedron(
            &s,
            0..4,
            &crate::geometry::HalfSpaces::of(&poly),
        );
        assert!((half_space - 0.9).abs() < 1e-9, "{half_space}");
    }

    #[test]
    fn other_polyhedra_are_not_boxes() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        let tetra = ConvexPolyhedron::from_points(&pts).unwrap();
        assert!(OrientedBox::of(&tetra).is_none());
        // A hexagonal prism has 8 faces; a parallelepiped 6 faces but no orthogonal axes.
        let skew: Vec<Point3> = [0.0, 1.0]
            .iter()
            .flat_map(|&a| {
                [0.0, 1.0].into_iter().flat_map(move |b| {
                    [0.0, 1.0]
                        .into_iter()
                        .map(move |c| Point3::new(a + 0.5 * b, b, c))
                })
            })
            .collect();
        let para = ConvexPolyhedron::from_points(&skew).unwrap();
        assert_eq!(para.planes().len(), 6);
        assert!(OrientedBox::of(&para).is_none());
    }
}
