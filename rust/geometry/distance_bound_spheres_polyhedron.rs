//! A lower bound of the signed distance from many spheres to a convex polyhedron, branch-free
//! and vectorised over the spheres: `max_face(n · c − d) − r`.
//!
//! The polyhedron lies in every face's half-space, so a point's distance to it is at least its
//! distance in front of any face plane (exact when the nearest feature is a face, smaller
//! near edges and corners), and inside it the largest plane value is minus the depth. A
//! sphere's signed distance is its centre's minus its radius.

use super::ConvexPolyhedron;
use crate::math::Point3;

/// Lanes of the kernel: spheres are processed in blocks of this many (sets are padded).
pub const SPHERE_LANES: usize = 4;

/// A convex polyhedron as half-spaces `n · x ≤ d` in structure-of-arrays form, offsets
/// grown so that every vertex of the polyhedron (what exact queries measure) satisfies them.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfSpaces {
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    d: Vec<f64>,
}

impl HalfSpaces {
    /// The face planes of `poly`, offsets raised by the largest vertex excess (round-off of
    /// the hull) so that the bound stays below the distance to the vertices' hull.
    #[must_use]
    pub fn of(poly: &ConvexPolyhedron) -> Self {
        let excess = poly
            .vertices()
            .iter()
            .map(|v| poly.max_plane_distance(v))
            .fold(0.0, f64::max);
        let planes = poly.planes();
        Self {
            nx: planes.iter().map(|p| p.normal.x).collect(),
            ny: planes.iter().map(|p| p.normal.y).collect(),
            nz: planes.iter().map(|p| p.normal.z).collect(),
            d: planes.iter().map(|p| p.offset + excess + 1e-12).collect(),
        }
    }

    /// Half-spaces `n · x ≤ d` (unit normals) raised so that every one of `points` satisfies
    /// them: a bound on the hull of `points` whatever round-off the planes carry.
    #[must_use]
    pub fn of_planes_containing(planes: &[(crate::math::Vector3, f64)], points: &[Point3]) -> Self {
        let raised: Vec<f64> = planes
            .iter()
            .map(|(n, d)| points.iter().map(|p| n.dot(&p.coords)).fold(*d, f64::max) + 1e-12)
            .collect();
        Self {
            nx: planes.iter().map(|(n, _)| n.x).collect(),
            ny: planes.iter().map(|(n, _)| n.y).collect(),
            nz: planes.iter().map(|(n, _)| n.z).collect(),
            d: raised,
        }
    }

    /// Number of planes.
    #[must_use]
    pub fn len(&self) -> usize {
        self.d.len()
    }

    /// True without planes (never for a polyhedron).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.d.is_empty()
    }
}

/// World spheres in structure-of-arrays form; every set handed to the kernel has a multiple
/// of [`SPHERE_LANES`] entries (padded by repeating a sphere, which leaves minima unchanged).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SphereSoa {
    /// Centre x (m).
    pub x: Vec<f64>,
    /// Centre y (m).
    pub y: Vec<f64>,
    /// Centre z (m).
    pub z: Vec<f64>,
    /// Radius (m).
    pub r: Vec<f64>,
}

impl SphereSoa {
    /// Empties the set, keeping its buffers.
    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
        self.r.clear();
    }

    /// Appends a sphere.
    #[inline]
    pub fn push(&mut self, c: &Point3, r: f64) {
        self.x.push(c.x);
        self.y.push(c.y);
        self.z.push(c.z);
        self.r.push(r);
    }

    /// Number of spheres.
    #[must_use]
    pub fn len(&self) -> usize {
        self.r.len()
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.r.is_empty()
    }
}

#[inline(always)]
fn max4(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    // `if` rather than f64::max: no NaN handling, so it lowers to one packed max.
    std::array::from_fn(|k| if a[k] > b[k] { a[k] } else { b[k] })
}

#[inline(always)]
fn min4(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|k| if a[k] < b[k] { a[k] } else { b[k] })
}

#[inline(always)]
fn lanes(v: &[f64]) -> [f64; 4] {
    let mut out = [0.0; 4];
    out.copy_from_slice(v);
    out
}

/// `min_s max_face(n · c_s − d) − r_s` over spheres `range` of `s` (a lower bound of the
/// smallest signed distance from those spheres to the polyhedron; `+inf` for an empty
/// range). The range's length must be a multiple of [`SPHERE_LANES`]; extra entries beyond
/// a multiple are ignored.
#[must_use]
pub fn distance_bound_spheres_polyhedron(
    s: &SphereSoa,
    range: std::ops::Range<usize>,
    h: &HalfSpaces,
) -> f64 {
    let (xs, ys, zs, rs) = (
        &s.x[range.clone()],
        &s.y[range.clone()],
        &s.z[range.clone()],
        &s.r[range],
    );
    let mut best = [f64::INFINITY; 4];
    let blocks = xs
        .chunks_exact(4)
        .zip(ys.chunks_exact(4))
        .zip(zs.chunks_exact(4).zip(rs.chunks_exact(4)));
    for ((x, y), (z, r)) in blocks {
        let (x, y, z, r) = (lanes(x), lanes(y), lanes(z), lanes(r));
        let mut m = [f64::NEG_INFINITY; 4];
        for (((nx, ny), nz), d) in h.nx.iter().zip(&h.ny).zip(&h.nz).zip(&h.d) {
            let v: [f64; 4] = std::array::from_fn(|k| nx * x[k] + ny * y[k] + nz * z[k] - d);
            m = max4(m, v);
        }
        best = min4(best, std::array::from_fn(|k| m[k] - r[k]));
    }
    best.iter().copied().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance_point_polyhedron;
    use crate::math::{Rotation3, Vector3};
    use proptest::prelude::*;

    proptest! {
        /// The bound never exceeds the exact sphere–polyhedron signed distance, and equals
        /// it when the sphere is straight in front of a face.
        #[test]
        fn bound_is_below_the_exact_distance(
            cx in -1.0..1.0f64, cy in -1.0..1.0f64, cz in -1.0..1.0f64,
            sx in 0.05..0.8f64, sy in 0.05..0.8f64, sz in 0.05..0.8f64,
            roll in -3.0..3.0f64, pitch in -1.5..1.5f64,
            pts in proptest::collection::vec((-1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64, 0.0..0.3f64), 1..11),
        ) {
            let poly = ConvexPolyhedron::from_box(
                &Point3::new(cx, cy, cz),
                &Vector3::new(sx, sy, sz),
                &Rotation3::from_euler_angles(roll, pitch, 0.3),
            ).unwrap();
            let h = HalfSpaces::of(&poly);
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
            let bound = distance_bound_spheres_polyhedron(&s, 0..s.len(), &h);
            prop_assert!(bound <= exact + 1e-12, "{bound} > {exact}");
        }
    }

    #[test]
    fn bound_is_exact_in_front_of_a_face() {
        let poly = ConvexPolyhedron::from_box(
            &Point3::origin(),
            &Vector3::new(1.0, 1.0, 1.0),
            &Rotation3::identity(),
        )
        .unwrap();
        let h = HalfSpaces::of(&poly);
        let mut s = SphereSoa::default();
        for k in 0..4 {
            s.push(&Point3::new(0.1, 0.2, 0.9 + 0.1 * f64::from(k)), 0.1);
        }
        let b = distance_bound_spheres_polyhedron(&s, 0..4, &h);
        assert!((b - 0.3).abs() < 1e-9, "{b}");
        // Inside: minus the depth to the nearest face, minus the radius.
        let mut s = SphereSoa::default();
        for _ in 0..4 {
            s.push(&Point3::new(0.0, 0.0, 0.4), 0.05);
        }
        let b = distance_bound_spheres_polyhedron(&s, 0..4, &h);
        assert!((b + 0.15).abs() < 1e-9, "{b}");
    }
}
