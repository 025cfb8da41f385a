//! Distance between two triangles in closed form (Larsen, Gottschalk, Lin and Manocha's
//! `TriDist` of PQP, as FCL ships it): the nine edge pairs' closest points, each kept only
//! where the slab they define holds both triangles' third vertices on its sides, then the
//! vertex–face cases; overlapping triangles are at distance 0.
//!
//! The mesh–mesh query measures thousands of triangle pairs per folded self pair; parry's
//! GJK on two triangles (support points, a Voronoi simplex) was most of its time, and this
//! is a handful of dot products per edge pair, with no iteration.

/// A point or vector.
pub(crate) type P3 = [f64; 3];

#[inline(always)]
pub(crate) fn sub(a: &P3, b: &P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn add_scaled(a: &P3, v: &P3, s: f64) -> P3 {
    [a[0] + v[0] * s, a[1] + v[1] * s, a[2] + v[2] * s]
}

#[inline(always)]
pub(crate) fn dot(a: &P3, b: &P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub(crate) fn cross(a: &P3, b: &P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Below this `sin²` of their angle two segments are parallel to [`segment_points`]: the
/// lines' closest points are then round-off (the determinant below loses every digit).
const PARALLEL_SIN2: f64 = 1e-14;

/// Closest points of segments `p + s·a` and `q + t·b` (s, t in [0, 1]) and a direction `vec`
/// separating them there (PQP's `SegPoints`): `(x, y, vec)`. Segments parallel within
/// [`PARALLEL_SIN2`] are measured from `p` (start `s = 0`), which is their nearest pair
/// when they are parallel, else within `(|a| + |b|)·sin θ` of it.
#[inline]
fn segment_points(p: &P3, a: &P3, q: &P3, b: &P3) -> (P3, P3, P3) {
    let t_ = sub(q, p);
    let (aa, bb, ab) = (dot(a, a), dot(b, b), dot(a, b));
    let (at, bt) = (dot(a, &t_), dot(b, &t_));
    let denom = aa * bb - ab * ab;
    let mut t = if denom <= PARALLEL_SIN2 * aa * bb {
        0.0
    } else {
        (at * bb - bt * ab) / denom
    };
    if t < 0.0 || t.is_nan() {
        t = 0.0;
    } else if t > 1.0 {
        t = 1.0;
    }
    let u = (t * ab - bt) / bb;
    if u <= 0.0 || u.is_nan() {
        let y = *q;
        let t = at / aa;
        if t <= 0.0 || t.is_nan() {
            (*p, y, sub(q, p))
        } else if t >= 1.0 {
            let x = add_scaled(p, a, 1.0);
            (x, y, sub(q, &x))
        } else {
            (add_scaled(p, a, t), y, cross(a, &cross(&t_, a)))
        }
    } else if u >= 1.0 {
        let y = add_scaled(q, b, 1.0);
        let t = (ab + at) / aa;
        if t <= 0.0 || t.is_nan() {
            (*p, y, sub(&y, p))
        } else if t >= 1.0 {
            let x = add_scaled(p, a, 1.0);
            (x, y, sub(&y, &x))
        } else {
            let x = add_scaled(p, a, t);
            (x, y, cross(a, &cross(&sub(&y, p), a)))
        }
    } else {
        let y = add_scaled(q, b, u);
        if t <= 0.0 || t.is_nan() {
            (*p, y, cross(b, &cross(&t_, b)))
        } else if t >= 1.0 {
            let x = add_scaled(p, a, 1.0);
            (x, y, cross(b, &cross(&sub(q, &x), b)))
        } else {
            let x = add_scaled(p, a, t);
            let mut v = cross(a, b);
            if dot(&v, &t_) < 0.0 {
                v = [-v[0], -v[1], -v[2]];
            }
            (x, y, v)
        }
    }
}

/// The plane side of each vertex of `t` against triangle `s` (normal `n`, unnormalised): the
/// signed offsets `(t[k] - s[0]) · n`.
#[inline]
fn offsets(s: &[P3; 3], n: &P3, t: &[P3; 3]) -> [f64; 3] {
    std::array::from_fn(|k| dot(&sub(&t[k], &s[0]), n))
}

/// True when `x`, on or off the plane of `s` (normal `n`), projects inside `s`'s face.
#[inline]
fn projects_inside(s: &[P3; 3], sv: &[P3; 3], n: &P3, x: &P3) -> bool {
    (0..3).all(|e| dot(&sub(x, &s[e]), &cross(n, &sv[e])) >= 0.0)
}

/// The squared distance from the vertices of `t` that project inside `s`'s face to it
/// (`+inf` when none does, or `s` is degenerate), and whether an edge of `t` crosses `s`.
#[inline]
fn vertex_face(s: &[P3; 3], sv: &[P3; 3], t: &[P3; 3]) -> (f64, bool) {
    let n = cross(&sv[0], &sv[1]);
    let nl = dot(&n, &n);
    if nl <= 1e-30 {
        return (f64::INFINITY, false);
    }
    let tp = offsets(s, &n, t);
    let mut best = f64::INFINITY;
    for k in 0..3 {
        if projects_inside(s, sv, &n, &t[k]) {
            best = best.min(tp[k] * tp[k] / nl);
        }
    }
    let mut crosses = false;
    for k in 0..3 {
        let (a, b) = (tp[k], tp[(k + 1) % 3]);
        if (a < 0.0 && b > 0.0) || (a > 0.0 && b < 0.0) {
            let x = add_scaled(&t[k], &sub(&t[(k + 1) % 3], &t[k]), a / (a - b));
            crosses |= projects_inside(s, sv, &n, &x);
        }
    }
    (best, crosses)
}

/// Distance between triangles `s` and `t` (same frame); 0 when they overlap.
///
/// The nearest points of two disjoint triangles are an edge pair's or a vertex and the other
/// face: PQP's slab test returns the first kind early; otherwise every edge pair and every
/// vertex projecting inside the other face are candidates (PQP tries only the vertex
/// nearest the other's plane, wrong for parallel triangles), and the triangles overlap
/// only when an edge of one crosses the other's face (coplanar ones: an edge pair or a
/// vertex in the face at 0).
#[must_use]
pub(crate) fn triangle_distance(s: &[P3; 3], t: &[P3; 3]) -> f64 {
    let sv = [sub(&s[1], &s[0]), sub(&s[2], &s[1]), sub(&s[0], &s[2])];
    let tv = [sub(&t[1], &t[0]), sub(&t[2], &t[1]), sub(&t[0], &t[2])];
    let mut mindd = f64::INFINITY;
    for i in 0..3 {
        for j in 0..3 {
            let (p, q, vec) = segment_points(&s[i], &sv[i], &t[j], &tv[j]);
            let v = sub(&q, &p);
            let mut dd = dot(&v, &v);
            let (aa, bb, ab) = (
                dot(&sv[i], &sv[i]),
                dot(&tv[j], &tv[j]),
                dot(&sv[i], &tv[j]),
            );
            if aa * bb - ab * ab <= PARALLEL_SIN2 * aa * bb {
                // Parallel edges: a candidate made a lower bound, never an early answer.
                let slack = (aa.sqrt() + bb.sqrt()) * PARALLEL_SIN2.sqrt();
                dd = (dd.sqrt() - slack).max(0.0).powi(2);
                mindd = mindd.min(dd);
                continue;
            }
            if dd <= mindd {
                mindd = dd;
                let a = dot(&sub(&s[(i + 2) % 3], &p), &vec);
                let b = dot(&sub(&t[(j + 2) % 3], &q), &vec);
                if a <= 0.0 && b >= 0.0 {
                    return dd.sqrt();
                }
            }
        }
    }
    let (face_s, t_crosses_s) = vertex_face(s, &sv, t);
    let (face_t, s_crosses_t) = vertex_face(t, &tv, s);
    if t_crosses_s || s_crosses_t {
        0.0
    } else {
        mindd.min(face_s).min(face_t).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::Triangle;
    use rand::{Rng, SeedableRng};

    fn parry_distance(s: &[P3; 3], t: &[P3; 3]) -> f64 {
        let tri = |x: &[P3; 3]| Triangle::new(x[0].into(), x[1].into(), x[2].into());
        let id = crate::math::Isometry3::identity();
        parry3d_f64::query::distance(&id, &tri(s), &id, &tri(t)).unwrap()
    }

    /// Against parry's GJK on random pairs: apart, crossing, touching at a vertex, sharing an
    /// edge's line, coplanar, and near-degenerate (needles): the same distance within GJK's
    /// tolerance, overlapping pairs at 0.
    #[test]
    fn agrees_with_gjk_on_random_triangle_pairs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut apart, mut overlapping) = (0, 0);
        for n in 0..200_000 {
            let mut pt = |r: f64| -> P3 { std::array::from_fn(|_| rng.gen_range(-r..r)) };
            let s: [P3; 3] = [pt(0.1), pt(0.1), pt(0.1)];
            let off = pt(0.15);
            let mut t: [P3; 3] = std::array::from_fn(|_| {
                let p = pt(0.1);
                std::array::from_fn(|k| p[k] + off[k])
            });
            match n % 6 {
                // A vertex of t on s's plane region, or coplanar triangles.
                1 => t[0] = s[1],
                2 => {
                    for p in &mut t {
                        p[2] = s[0][2];
                    }
                }
                // A needle: t's third vertex on its first edge.
                3 => t[2] = add_scaled(&t[0], &sub(&t[1], &t[0]), 0.37),
                // Parallel planes.
                4 => {
                    let lift = rng.gen_range(0.0..0.02);
                    t = s.map(|p| [p[0] + off[0] * 0.5, p[1] + off[1] * 0.5, p[2] + lift]);
                }
                _ => {}
            }
            if n % 6 == 2 {
                // Coplanar: flatten s too.
                let z = s[0][2];
                let s2 = s.map(|p| [p[0], p[1], z]);
                let (ours, gjk) = (triangle_distance(&s2, &t), parry_distance(&s2, &t));
                assert!(
                    (ours - gjk).abs() < 1e-7,
                    "{n}: {ours} vs {gjk}: {s2:?} {t:?}"
                );
                continue;
            }
            let (ours, gjk) = (triangle_distance(&s, &t), parry_distance(&s, &t));
            assert!(
                (ours - gjk).abs() < 1e-7,
                "{n}: {ours} vs {gjk}: {s:?} {t:?}"
            );
            assert!(ours <= gjk + 1e-9, "{n}: {ours} above {gjk}");
            if gjk > 1e-7 {
                apart += 1;
            } else {
                overlapping += 1;
            }
        }
        assert!(
            apart > 10_000 && overlapping > 1_000,
            "{apart} {overlapping}"
        );
    }
}
