//! Oriented boxes bounding a mesh BVH node's triangles, and the lower bounds on distance
//! the mesh queries prune with.
//!
//! Collision meshes are long thin triangles on curved surfaces (the UR5's cylinders): a box
//! on the mesh frame's axes around a slanted strip of them is mostly empty, and two such
//! boxes of surfaces 10 mm apart overlap. A box on the triangles' principal axes (as coal and
//! FCL fit theirs) is as thin as the strip is flat, so its bound comes near the surfaces'
//! distance and prunes the pairs the nearest one does not need.

use super::triangle_distance::{cross, dot, sub, P3};

/// Subtracted from every bound: round-off in a box's fit or in a bound never prunes a pair
/// at its true distance (m; far below the queries' resolutions, far above the round-off).
const SLACK_M: f64 = 1e-10;

/// A box `center + Σ s_k axes[k]`, `|s_k| <= half[k]`, and a sphere about `center`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Obb {
    pub(crate) center: P3,
    /// Orthonormal axes (rows).
    pub(crate) axes: [P3; 3],
    pub(crate) half: P3,
    /// Radius of the sphere about `center` holding the points.
    pub(crate) radius: f64,
}

impl Obb {
    /// The smaller (by surface) of the box on the mesh frame's axes and the box on the
    /// points' principal axes: each holds every point of `points` (non-empty).
    #[must_use]
    pub(crate) fn fit(points: &[P3]) -> Self {
        let aligned = Self::on_axes(points, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        match principal_axes(points) {
            Some(axes) => {
                let turned = Self::on_axes(points, axes);
                if turned.surface() < aligned.surface() {
                    turned
                } else {
                    aligned
                }
            }
            None => aligned,
        }
    }

    /// The box on `axes` (orthonormal rows) holding `points`.
    fn on_axes(points: &[P3], axes: [P3; 3]) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in points {
            for k in 0..3 {
                let s = dot(&axes[k], p);
                lo[k] = lo[k].min(s);
                hi[k] = hi[k].max(s);
            }
        }
        let mid: P3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let center: P3 = std::array::from_fn(|r| (0..3).map(|k| axes[k][r] * mid[k]).sum());
        let half: P3 = std::array::from_fn(|k| 0.5 * (hi[k] - lo[k]));
        let radius = points
            .iter()
            .map(|p| dot(&sub(p, &center), &sub(p, &center)).sqrt())
            .fold(0.0, f64::max);
        Self {
            center,
            axes,
            half,
            radius,
        }
    }

    fn surface(&self) -> f64 {
        let h = self.half;
        h[0] * h[1] + h[1] * h[2] + h[2] * h[0]
    }

    /// This box moved by `(rot, tr)` (a frame's pose in another): the same box and sphere
    /// in that frame.
    #[inline]
    #[must_use]
    pub(crate) fn placed(&self, rot: &[[f64; 3]; 3], tr: &P3) -> Self {
        let turn = |v: &P3| -> P3 { std::array::from_fn(|r| dot(&rot[r], v)) };
        let c = turn(&self.center);
        Self {
            center: [c[0] + tr[0], c[1] + tr[1], c[2] + tr[2]],
            axes: self.axes.map(|u| turn(&u)),
            half: self.half,
            radius: self.radius,
        }
    }

    /// A lower bound of the distance between a point of `self` and one of `other` (in this
    /// box's frame): the largest of the spheres' distance, the two boxes' distance with
    /// `other` widened to a box on `self`'s axes, and the same the other way round; the first
    /// of them found above `limit` is returned without the rest (a descent pruning at
    /// `limit` needs no more, and the axes' products are most of the cost). A descent places
    /// each node of the other tree once ([`Self::placed`]) for all the pairs it is in.
    #[inline]
    #[must_use]
    pub(crate) fn gap_to_placed(&self, other: &Obb, limit: f64) -> f64 {
        let d = sub(&other.center, &self.center);
        let balls = dot(&d, &d).sqrt() - self.radius - other.radius - SLACK_M;
        if balls > limit {
            return balls;
        }
        // c[i][k]: this box's axis i against the other's axis k.
        let c: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|k| dot(&self.axes[i], &other.axes[k])));
        let da: P3 = std::array::from_fn(|i| dot(&self.axes[i], &d));
        let in_a = widened_gap(&da, &self.half, &c, &other.half) - SLACK_M;
        if in_a > limit {
            return in_a.max(balls);
        }
        // The same on the other box's axes: `c` transposed turns this one onto them.
        let ct: [[f64; 3]; 3] = std::array::from_fn(|k| std::array::from_fn(|i| c[i][k]));
        let db: P3 = std::array::from_fn(|k| dot(&ct[k], &da));
        let in_b = widened_gap(&db, &other.half, &ct, &self.half) - SLACK_M;
        in_b.max(in_a).max(balls)
    }

    /// A lower bound of the distance between a point of `self` and the convex solid
    /// `{x : n·x <= offset}` over `planes` (this box's frame): the box's largest margin in
    /// front of one plane (a point that far in front of a face plane is that far from the
    /// solid).
    #[must_use]
    pub(crate) fn gap_to_planes(&self, planes: &[Plane]) -> f64 {
        planes
            .iter()
            .map(|p| {
                let spread: f64 = (0..3)
                    .map(|k| dot(&p.normal, &self.axes[k]).abs() * self.half[k])
                    .sum();
                dot(&p.normal, &self.center) - spread - p.offset
            })
            .fold(f64::NEG_INFINITY, f64::max)
            - SLACK_M
    }
}

/// The distance between a box of half-extents `half` on its own axes at the origin and a
/// box of half-extents `other_half` at `d` whose axis `k` is column `k` of `turn` (rows on
/// the first box's axes), widened to a box on the first's axes: a lower bound of the two
/// boxes' distance.
#[inline]
fn widened_gap(d: &P3, half: &P3, turn: &[[f64; 3]; 3], other_half: &P3) -> f64 {
    let mut squared = 0.0;
    for ((di, hi), row) in d.iter().zip(half).zip(turn) {
        let spread = dot(&row.map(f64::abs), other_half);
        let g = di.abs() - hi - spread;
        if g > 0.0 {
            squared += g * g;
        }
    }
    squared.sqrt()
}

/// A face plane of a convex solid, `normal · x = offset` (unit normal, pointing out).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub(crate) normal: P3,
    pub(crate) offset: f64,
}

/// A lower bound of the distance between triangle `t` and the convex solid bounded by
/// `planes`: its farthest vertex-free margin in front of one plane.
#[must_use]
pub(crate) fn triangle_gap_to_planes(t: &[P3; 3], planes: &[Plane]) -> f64 {
    planes
        .iter()
        .map(|p| {
            t.iter()
                .map(|v| dot(&p.normal, v))
                .fold(f64::INFINITY, f64::min)
                - p.offset
        })
        .fold(f64::NEG_INFINITY, f64::max)
        - SLACK_M
}

/// The eigenvectors of the points' covariance, largest spread first, made an orthonormal
/// right-handed frame; `None` for fewer than two distinct points or a failed decomposition.
fn principal_axes(points: &[P3]) -> Option<[P3; 3]> {
    if points.len() < 2 {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let n = points.len() as f64;
    let mean: P3 = std::array::from_fn(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in points {
        let d = nalgebra::Vector3::from(sub(p, &mean));
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::try_new(cov, 1e-15, 100)?;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let col = |i: usize| -> P3 {
        let c = eig.eigenvectors.column(order[i]);
        [c[0], c[1], c[2]]
    };
    let unit = |v: P3| -> Option<P3> {
        let l = dot(&v, &v).sqrt();
        (l > 1e-12).then(|| v.map(|x| x / l))
    };
    let u0 = unit(col(0))?;
    let v1 = col(1);
    let s = dot(&v1, &u0);
    let u1 = unit([v1[0] - s * u0[0], v1[1] - s * u0[1], v1[2] - s * u0[2]])?;
    let u2 = unit(cross(&u0, &u1))?;
    let u1 = cross(&u2, &u0);
    Some([u0, u1, u2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::triangle_distance::triangle_distance;
    use rand::{Rng, SeedableRng};

    fn rotation(rng: &mut impl Rng) -> [[f64; 3]; 3] {
        let r = crate::math::Rotation3::from_euler_angles(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
        );
        let m = r.matrix();
        std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
    }

    /// Random strips of slivers (a slanted patch of a cylinder, as the UR5's meshes are)
    /// and single triangles.
    fn patch(rng: &mut impl Rng, n: usize) -> Vec<[P3; 3]> {
        let rot = rotation(rng);
        let at: P3 = std::array::from_fn(|_| rng.gen_range(-0.05..0.05));
        let radius = rng.gen_range(0.02..0.1);
        let length = rng.gen_range(0.01..0.2);
        let start = rng.gen_range(0.0..6.0);
        let step = rng.gen_range(0.01..0.3);
        let point = |a: f64, z: f64| -> P3 {
            let p = [radius * a.cos(), radius * a.sin(), z];
            std::array::from_fn(|r| dot(&rot[r], &p) + at[r])
        };
        (0..n)
            .map(|i| {
                #[allow(clippy::cast_precision_loss)]
                let a = start + step * (i / 2) as f64;
                if i % 2 == 0 {
                    [point(a, 0.0), point(a + step, 0.0), point(a, length)]
                } else {
                    [
                        point(a + step, 0.0),
                        point(a + step, length),
                        point(a, length),
                    ]
                }
            })
            .collect()
    }

    fn fitted(tris: &[[P3; 3]]) -> Obb {
        let points: Vec<P3> = tris.iter().flatten().copied().collect();
        Obb::fit(&points)
    }

    /// The box holds its points, and on random poses the box–box bound is never above the
    /// nearest triangle pair of the two patches (brute force), nor the plane bound above
    /// the distance of any of its triangles' vertices to a box solid.
    #[test]
    fn a_bound_is_never_above_the_true_distance_of_its_triangles() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut tight, mut turned, mut near_box) = (0, 0, 0);
        for n in 0..3000 {
            let (na, nb) = (rng.gen_range(1..12), rng.gen_range(1..12));
            let (a, b) = (patch(&mut rng, na), patch(&mut rng, nb));
            let (oa, ob) = (fitted(&a), fitted(&b));
            turned += usize::from(oa.axes[0][0] != 1.0);
            for p in a.iter().flatten() {
                let d = sub(p, &oa.center);
                for k in 0..3 {
                    assert!(dot(&d, &oa.axes[k]).abs() <= oa.half[k] + 1e-12, "{n}");
                }
                assert!(dot(&d, &d).sqrt() <= oa.radius + 1e-12);
            }
            let rot = rotation(&mut rng);
            let tr: P3 = std::array::from_fn(|_| rng.gen_range(-0.2..0.2));
            let b_in_a: Vec<[P3; 3]> = b
                .iter()
                .map(|t| t.map(|p| std::array::from_fn(|r| dot(&rot[r], &p) + tr[r])))
                .collect();
            let truth = a
                .iter()
                .flat_map(|s| b_in_a.iter().map(|t| triangle_distance(s, t)))
                .fold(f64::INFINITY, f64::min);
            let ob = ob.placed(&rot, &tr);
            let bound = oa.gap_to_placed(&ob, f64::INFINITY);
            let early = oa.gap_to_placed(&ob, rng.gen_range(-0.01..0.1));
            assert!(early <= bound, "{n}: {early} above {bound}");
            assert!(bound <= truth, "{n}: bound {bound} above {truth}");
            tight += usize::from(truth > 0.0 && bound > 0.5 * truth);
            // Against a box solid (half-extents h about the origin): each vertex's distance.
            let h: P3 = std::array::from_fn(|_| rng.gen_range(0.01..0.1));
            let planes: Vec<Plane> = (0..6)
                .map(|f| {
                    let mut normal = [0.0; 3];
                    normal[f % 3] = if f < 3 { 1.0 } else { -1.0 };
                    Plane {
                        normal,
                        offset: h[f % 3],
                    }
                })
                .collect();
            let solid = parry3d_f64::shape::Cuboid::new(h.into());
            let id = crate::math::Isometry3::identity();
            let node = oa.gap_to_planes(&planes);
            for t in &a {
                let tri = triangle_gap_to_planes(t, &planes);
                assert!(node <= tri + 1e-12, "{n}: node {node} above triangle {tri}");
                let shape =
                    parry3d_f64::shape::Triangle::new(t[0].into(), t[1].into(), t[2].into());
                // GJK's distance is between points of the two shapes: never below the true one.
                let gjk = parry3d_f64::query::distance(&id, &shape, &id, &solid).unwrap();
                assert!(tri <= gjk, "{n}: {tri} above {gjk}");
                near_box += usize::from(gjk < 0.05 && tri > 0.5 * gjk);
            }
        }
        assert!(
            tight > 500 && turned > 1000 && near_box > 500,
            "{tight} {turned} {near_box}"
        );
    }
}
