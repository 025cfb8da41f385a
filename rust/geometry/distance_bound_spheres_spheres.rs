//! A lower bound of the distance between two sphere-covered bodies: the smallest gap between
//! a sphere of one and a sphere of the other, `min |c_a − c_b| − r_a − r_b`.

use super::SphereSoa;

/// Smallest `|c_a − c_b| − r_a − r_b` over spheres `ra` of `s` against spheres `rb` of `s`
/// (`+inf` when either range is empty). Whatever the spheres cover is at least that far apart.
#[must_use]
pub fn distance_bound_spheres_spheres(
    s: &SphereSoa,
    ra: std::ops::Range<usize>,
    rb: std::ops::Range<usize>,
) -> f64 {
    let (bx, by, bz, br) = (
        &s.x[rb.clone()],
        &s.y[rb.clone()],
        &s.z[rb.clone()],
        &s.r[rb],
    );
    let mut best = f64::INFINITY;
    for i in ra {
        let (x, y, z, r) = (s.x[i], s.y[i], s.z[i], s.r[i]);
        let mut lowest = f64::INFINITY;
        for (((bx, by), bz), br) in bx.iter().zip(by).zip(bz).zip(br) {
            let d2 = (x - bx) * (x - bx) + (y - by) * (y - by) + (z - bz) * (z - bz);
            let gap = d2.sqrt() - br;
            lowest = if gap < lowest { gap } else { lowest };
        }
        best = best.min(lowest - r);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    #[test]
    fn bound_is_the_smallest_sphere_gap() {
        let mut s = SphereSoa::default();
        s.push(&Point3::new(0.0, 0.0, 0.0), 0.1);
        s.push(&Point3::new(1.0, 0.0, 0.0), 0.2);
        s.push(&Point3::new(0.5, 0.0, 0.0), 0.1);
        s.push(&Point3::new(0.0, 2.0, 0.0), 0.1);
        // Spheres 0-1 against 2-3: 0↔2 gap 0.3, 1↔2 gap 0.2.
        let b = distance_bound_spheres_spheres(&s, 0..2, 2..4);
        assert!((b - 0.2).abs() < 1e-12, "{b}");
        assert_eq!(
            distance_bound_spheres_spheres(&s, 0..0, 2..4),
            f64::INFINITY
        );
    }
}
