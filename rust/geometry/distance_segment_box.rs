//! Distance from a segment to an oriented box in closed form.
//!
//! In the box's frame the squared distance from the point `a + t (b − a)` to the box is
//! `Σ_k max(|p_k(t)| − h_k, 0)²`: a convex piecewise quadratic in `t`, whose pieces change
//! where the segment crosses one of the six face planes. Each piece is minimised exactly, so
//! a capsule against a box (most obstacles of the paper's cases and of MoveIt scenes) needs
//! no GJK iterations. Where the segment meets the box the answer is `None`: the penetration
//! depth is EPA's ([`super::distance_segment_polyhedron`]).

use super::distance_bound_spheres_box::OrientedBox;
use super::distance_segment_polyhedron::SignedDistance;
use crate::math::Point3;

/// Distance from the segment `a`–`b` to `obb` with the closest points (`point_on_query` on
/// the segment), or `None` when the segment touches or enters the box.
///
/// `obb` holds its polyhedron's vertices with a margin of round-off, so the distance is never
/// above the distance to that polyhedron.
#[must_use]
pub fn distance_segment_box(a: &Point3, b: &Point3, obb: &OrientedBox) -> Option<SignedDistance> {
    let (axes, center, half) = obb.axes_center_half();
    let (ra, ab) = (a - center, b - a);
    let p0: [f64; 3] = std::array::from_fn(|k| axes[k].dot(&ra));
    let d: [f64; 3] = std::array::from_fn(|k| axes[k].dot(&ab));
    // The pieces' ends: where the segment crosses a face plane, inside (0, 1).
    let mut cuts = [0.0; 8];
    let mut n = 1;
    for k in 0..3 {
        if d[k] != 0.0 {
            for plane in [half[k], -half[k]] {
                let t = (plane - p0[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
    }
    cuts[n] = 1.0;
    n += 1;
    cuts[..n].sort_unstable_by(f64::total_cmp);
    let gap_squared = |t: f64| -> f64 {
        (0..3)
            .map(|k| {
                let e = (p0[k] + t * d[k]).abs() - half[k];
                if e > 0.0 {
                    e * e
                } else {
                    0.0
                }
            })
            .sum()
    };
    let (mut best_t, mut best) = (0.0, gap_squared(0.0));
    for w in cuts[..n].windows(2) {
        let (lo, hi) = (w[0], w[1]);
        // On this piece each axis is below, inside or above the box throughout (its middle
        // tells which): the squared gap is the quadratic Σ (d_k t + e_k)² of the outside axes.
        let mid = 0.5 * (lo + hi);
        let (mut qa, mut qb) = (0.0, 0.0);
        for k in 0..3 {
            let p = p0[k] + mid * d[k];
            let face = if p > half[k] {
                half[k]
            } else if p < -half[k] {
                -half[k]
            } else {
                continue;
            };
            qa += d[k] * d[k];
            qb += d[k] * (p0[k] - face);
        }
        // Every axis inside on this piece: its middle is in the box (a gap of exactly 0, where
        // a piece end on a face plane could carry round-off).
        let t = if qa > 0.0 {
            (-qb / qa).clamp(lo, hi)
        } else {
            mid
        };
        let g = gap_squared(t);
        if g < best {
            (best_t, best) = (t, g);
        }
        let g_hi = gap_squared(hi);
        if g_hi < best {
            (best_t, best) = (hi, g_hi);
        }
    }
    if best <= 0.0 {
        return None;
    }
    let on_segment = a + ab * best_t;
    let on_box = (0..3).fold(center.coords, |acc, k| {
        let p = p0[k] + best_t * d[k];
        acc + axes[k] * p.clamp(-half[k], half[k])
    });
    Some(SignedDistance {
        distance: best.sqrt(),
        point_on_query: on_segment,
        point_on_obstacle: Point3::from(on_box),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{distance_segment_polyhedron, ConvexPolyhedron};
    use crate::math::{Rotation3, Vector3};
    use rand::{Rng, SeedableRng};

    fn random_box(rng: &mut impl Rng) -> (ConvexPolyhedron, OrientedBox) {
        let c = Point3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let s = Vector3::new(
            rng.gen_range(0.01..0.8),
            rng.gen_range(0.01..0.8),
            rng.gen_range(0.01..0.8),
        );
        let r = Rotation3::from_euler_angles(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-1.5..1.5),
            rng.gen_range(-3.0..3.0),
        );
        let poly = ConvexPolyhedron::from_box(&c, &s, &r).unwrap();
        let obb = OrientedBox::of(&poly).unwrap();
        (poly, obb)
    }

    fn random_point(rng: &mut impl Rng) -> Point3 {
        Point3::new(
            rng.gen_range(-1.5..1.5),
            rng.gen_range(-1.5..1.5),
            rng.gen_range(-1.5..1.5),
        )
    }

    /// Against the GJK/EPA query on random boxes and segments (points, axis-parallel ones
    /// among them): the same distance where apart, `None` exactly where GJK finds contact
    /// (away from grazing), closest points that realise the distance and lie on both shapes.
    #[test]
    fn agrees_with_gjk_on_random_boxes_and_segments() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (mut apart, mut overlapping) = (0, 0);
        for i in 0..20_000 {
            let (poly, obb) = random_box(&mut rng);
            let a = random_point(&mut rng);
            let b = match i % 4 {
                0 => a,
                1 => a + Vector3::new(rng.gen_range(-1.0..1.0), 0.0, 0.0),
                // Through the box's centre: overlapping.
                2 => Point3::from(2.0 * obb.axes_center_half().1.coords - a.coords),
                _ => random_point(&mut rng),
            };
            let reference = distance_segment_polyhedron(&a, &b, &poly);
            match distance_segment_box(&a, &b, &obb) {
                Some(d) => {
                    apart += 1;
                    assert!(reference.distance > -1e-9, "{i}: {reference:?} vs {d:?}");
                    assert!(
                        (d.distance - reference.distance).abs() < 1e-9,
                        "{i}: {} vs {}",
                        d.distance,
                        reference.distance
                    );
                    let realised = (d.point_on_query - d.point_on_obstacle).norm();
                    assert!((realised - d.distance).abs() < 1e-9, "{i}");
                    assert!(obb.distance_to_point(&d.point_on_obstacle) < 1e-9, "{i}");
                    let along = (d.point_on_query - a).cross(&(b - a)).norm();
                    assert!(
                        along < 1e-9 * (1.0 + (b - a).norm()),
                        "{i}: off the segment"
                    );
                }
                None => {
                    overlapping += 1;
                    assert!(reference.distance < 1e-9, "{i}: {reference:?}");
                }
            }
        }
        assert!(
            apart > 5_000 && overlapping > 1_000,
            "{apart} {overlapping}"
        );
    }

    /// Against dense samples of the segment (each sample's exact distance to the box): never
    /// above their minimum, and within the sampling step of it.
    #[test]
    fn never_above_the_sampled_distance() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        for i in 0..2_000 {
            let (_, obb) = random_box(&mut rng);
            let (a, b) = (random_point(&mut rng), random_point(&mut rng));
            let Some(d) = distance_segment_box(&a, &b, &obb) else {
                continue;
            };
            let steps = 2_000;
            let sampled = (0..=steps)
                .map(|s| obb.distance_to_point(&(a + (b - a) * (s as f64 / steps as f64))))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d.distance <= sampled + 1e-12,
                "{i}: {} > {sampled}",
                d.distance
            );
            assert!(
                sampled - d.distance <= (b - a).norm() / steps as f64 + 1e-12,
                "{i}"
            );
        }
    }
}
