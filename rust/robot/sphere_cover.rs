//! Spheres that provably cover a convex shape, with a bounded overshoot.
//!
//! A polytope's bounding box (on its principal axes) is split k-d fashion into boxes; each
//! box ∩ polytope is a convex polytope whose vertices are the polytope's vertices in the box,
//! its edges' crossings of the box faces, and the box edges' crossings of its faces (box
//! corners inside it included). The smallest enclosing ball of those points covers that
//! piece, so the balls together cover the polytope. The piece whose ball reaches farthest
//! beyond the shape (measured on sampled directions) is split until none reaches farther
//! than `max_overshoot_m` or the sphere cap is reached: interior pieces stay big. A segment swept by a ball (capsule) gets balls on its axis spaced so that they
//! cover it with an overshoot of exactly `max_overshoot_m`.

use nalgebra::{Matrix3, SymmetricEigen};

use super::bounds::SphereBound;
use crate::math::{Point3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron as ParryHull;

/// How covering spheres are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereCoverSettings {
    /// Largest distance a sphere may reach beyond the shape (m, > 0): smaller gives more
    /// spheres and tighter bounds.
    pub max_overshoot_m: f64,
    /// Most spheres per convex shape; the overshoot target is given up beyond it.
    pub max_spheres_per_shape: usize,
}

impl Default for SphereCoverSettings {
    fn default() -> Self {
        Self {
            max_overshoot_m: 0.015,
            max_spheres_per_shape: 32,
        }
    }
}

/// Spheres covering a shape and how far they reach beyond it.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereCover {
    /// The spheres (shape frame).
    pub spheres: Vec<SphereBound>,
    /// How far the spheres reach beyond the shape (m): on 42 sampled directions per sphere,
    /// an upper bound when within the target overshoot; exact for balls and capsules; a
    /// bound for flat point sets.
    pub overshoot_m: f64,
}

/// Relative and absolute padding of every radius: round-off never leaves a point outside.
fn padded(r: f64) -> f64 {
    r * (1.0 + 1e-9) + 1e-9
}

/// Spheres covering the capsule `p0`–`p1` swept by `radius` (≥ 0): radius
/// `radius + overshoot` on the axis, spaced `2 √(R² − r²)` so that neighbours meet outside
/// the capsule surface; the end spheres sit on the segment ends.
#[must_use]
pub fn cover_capsule(
    p0: &Point3,
    p1: &Point3,
    radius: f64,
    settings: &SphereCoverSettings,
) -> SphereCover {
    let big = radius + settings.max_overshoot_m;
    let spacing = 2.0 * (big * big - radius * radius).sqrt();
    let len = (p1 - p0).norm();
    let max_gaps = settings.max_spheres_per_shape.max(2) - 1;
    let gaps = ((len / spacing).ceil() as usize).clamp(1, max_gaps);
    // With the cap reached the spacing is wider: grow the radius to still cover.
    let step = len / gaps as f64;
    let big = big.max((radius * radius + step * step / 4.0).sqrt());
    let spheres = (0..=gaps)
        .map(|i| SphereBound {
            center: p0 + (p1 - p0) * (i as f64 / gaps as f64),
            radius: padded(big),
        })
        .collect();
    SphereCover {
        spheres,
        overshoot_m: big - radius,
    }
}

/// Spheres covering the convex hull of `points` grown by `rounding` (m): a polytope cover
/// when the points span a volume, else one ball about all of them (which covers too).
/// `None` for an empty point list.
#[must_use]
pub fn cover_points(
    points: &[Point3],
    rounding: f64,
    settings: &SphereCoverSettings,
) -> Option<SphereCover> {
    PointHull::new(points).cover(rounding, settings)
}

/// A point set and its convex hull, made once for both its face planes and its cover (the
/// hull is most of either's cost on a mesh's few hundred vertices).
pub struct PointHull<'a> {
    points: &'a [Point3],
    /// The hull when the points span a volume and it contains them all.
    hull: Option<ParryHull>,
}

impl<'a> PointHull<'a> {
    /// The hull of `points` (none for fewer than 3, or flat or collapsed sets).
    #[must_use]
    pub fn new(points: &'a [Point3]) -> Self {
        let hull = if points.len() < 3 {
            None
        } else {
            hull_of(points)
        };
        Self { points, hull }
    }

    /// Face planes `n · x ≤ d` (unit normals) of the hull; `None` without one or for fewer
    /// than 4 points.
    #[must_use]
    pub fn planes(&self) -> Option<Vec<(Vector3, f64)>> {
        if self.points.len() < 4 {
            return None;
        }
        self.hull.as_ref().map(face_planes)
    }

    /// Spheres covering the hull grown by `rounding` (m): a polytope cover when the points
    /// span a volume, else one ball about all of them (which covers too). `None` for an
    /// empty point list.
    #[must_use]
    pub fn cover(&self, rounding: f64, settings: &SphereCoverSettings) -> Option<SphereCover> {
        let points = self.points;
        match points {
            [] => None,
            [p] => Some(SphereCover {
                spheres: vec![SphereBound {
                    center: *p,
                    radius: padded(rounding),
                }],
                overshoot_m: 0.0,
            }),
            [a, b] => Some(cover_capsule(a, b, rounding, settings)),
            _ => Some(match &self.hull {
                Some(hull) => cover_polytope(hull, points, rounding, settings),
                None => {
                    let (center, r) = enclosing_ball(points);
                    SphereCover {
                        spheres: vec![SphereBound {
                            center,
                            radius: padded(r + rounding),
                        }],
                        // Every ball point is within 2r of every point of the shape.
                        overshoot_m: 2.0 * r,
                    }
                }
            }),
        }
    }
}

/// The convex hull of `points` when it spans a volume and contains every point (parry
/// collapses very thin sets; those get one ball instead).
fn hull_of(points: &[Point3]) -> Option<ParryHull> {
    let hull = ParryHull::from_convex_hull(points)?;
    let planes = face_planes(&hull);
    let (lo, hi) = points
        .iter()
        .fold((points[0], points[0]), |(l, h), p| (l.inf(p), h.sup(p)));
    let tol = 1e-9 * (hi - lo).norm();
    // The hull's vertices (copies of input points) are in it: only the other points are
    // tested against every face (a mesh hull's thousands of vertices are nearly all kept).
    let bits = |p: &Point3| p.coords.map(f64::to_bits);
    let vertices: std::collections::HashSet<_> = hull.points().iter().map(bits).collect();
    let contains_all = points
        .iter()
        .filter(|p| !vertices.contains(&bits(p)))
        .all(|p| planes.iter().all(|(n, d)| n.dot(&p.coords) <= d + tol));
    (contains_all && !planes.is_empty()).then_some(hull)
}

/// Face planes `n · x ≤ d` (unit outward normals) of a parry hull.
fn face_planes(hull: &ParryHull) -> Vec<(Vector3, f64)> {
    let adj = hull.vertices_adj_to_face();
    hull.faces()
        .iter()
        .map(|f| {
            let n = f.normal.into_inner();
            let v = hull.points()[adj[f.first_vertex_or_edge as usize] as usize];
            (n, n.dot(&v.coords))
        })
        .collect()
}

/// The principal axes of `points`, longest spread first.
fn principal_axes(points: &[Point3]) -> [Vector3; 3] {
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let u = eig.eigenvectors.column(order[0]).into_owned();
    let u = if u.norm() > 1e-12 && u.iter().all(|x| x.is_finite()) {
        u.normalize()
    } else {
        Vector3::x()
    };
    // Orthonormal by construction, whatever the eigen solver returned for ties.
    let seed = eig.eigenvectors.column(order[1]).into_owned();
    let mut v = seed - u * u.dot(&seed);
    if v.norm() < 1e-9 || !v.iter().all(|x| x.is_finite()) {
        v = u.cross(&if u.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        });
    }
    let v = v.normalize();
    [u, v, u.cross(&v)]
}

/// The cover of `poly` (whose vertices, with the original `points`, are all inside it up to
/// round-off) by the balls of the pieces of a k-d split of its bounding box along its
/// principal axes: the piece whose ball reaches farthest beyond the shape is split at the
/// middle of its longest side until every ball keeps the overshoot or the cap is reached.
fn cover_polytope(
    poly: &ParryHull,
    points: &[Point3],
    rounding: f64,
    settings: &SphereCoverSettings,
) -> SphereCover {
    let axes = principal_axes(points);
    let frame = Frame::new(poly, &axes);
    let planes = face_planes(poly);
    let ball_of = |piece: &[Vector3]| -> (SphereBound, f64) {
        let pts: Vec<Point3> = piece.iter().map(|t| frame.to_world(t)).collect();
        let (center, r) = enclosing_ball(&pts);
        let sphere = SphereBound {
            center,
            radius: padded(r + rounding),
        };
        let over = sphere_overshoot(
            &sphere,
            poly,
            &planes,
            &pts,
            rounding,
            settings.max_overshoot_m,
        );
        (sphere, over)
    };
    // Leaves of the split: (piece box lo, hi, ball, overshoot).
    let (lo, hi) = frame.bounds();
    let mut leaves: Vec<(Vector3, Vector3, SphereBound, f64)> = Vec::new();
    let whole = frame.piece(&lo, &hi);
    let (sphere, over) = ball_of(&whole);
    let (plo, phi) = aabb(&whole);
    leaves.push((plo, phi, sphere, over));
    while leaves.len() < settings.max_spheres_per_shape {
        let Some(worst) = (0..leaves.len()).max_by(|&a, &b| leaves[a].3.total_cmp(&leaves[b].3))
        else {
            break;
        };
        if leaves[worst].3 <= settings.max_overshoot_m {
            break;
        }
        let (lo, hi, ..) = leaves.swap_remove(worst);
        let side = hi - lo;
        let a = side.imax();
        let mid = 0.5 * (lo[a] + hi[a]);
        let (mut hi_left, mut lo_right) = (hi, lo);
        hi_left[a] = mid;
        lo_right[a] = mid;
        for (l, h) in [(lo, hi_left), (lo_right, hi)] {
            let piece = frame.piece(&l, &h);
            if !piece.is_empty() {
                let (sphere, over) = ball_of(&piece);
                let (plo, phi) = aabb(&piece);
                leaves.push((plo, phi, sphere, over));
            }
        }
    }
    SphereCover {
        overshoot_m: leaves.iter().map(|l| l.3).fold(0.0, f64::max),
        spheres: leaves.into_iter().map(|l| l.2).collect(),
    }
}

fn aabb(pts: &[Vector3]) -> (Vector3, Vector3) {
    pts.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(l, h), p| (l.inf(p), h.sup(p)),
    )
}

/// A polytope in the coordinates of orthonormal axes: `t = (u · x, v · x, w · x)`.
struct Frame {
    axes: [Vector3; 3],
    verts: Vec<Vector3>,
    edges: Vec<[u32; 2]>,
    /// Face planes `n · t ≤ d` in the frame.
    planes: Vec<(Vector3, f64)>,
    eps: f64,
}

impl Frame {
    fn new(hull: &ParryHull, axes: &[Vector3; 3]) -> Self {
        let to = |p: &Point3| {
            Vector3::new(
                axes[0].dot(&p.coords),
                axes[1].dot(&p.coords),
                axes[2].dot(&p.coords),
            )
        };
        let verts: Vec<Vector3> = hull.points().iter().map(to).collect();
        let edges = hull
            .edges()
            .iter()
            .map(|e| [e.vertices.x, e.vertices.y])
            .collect();
        let planes = face_planes(hull)
            .into_iter()
            .map(|(n, d)| (to(&Point3::from(n)), d))
            .collect();
        let (lo, hi) = aabb(&verts);
        let eps = 1e-12 * (hi - lo).max().max(1e-3);
        Frame {
            axes: *axes,
            verts,
            edges,
            planes,
            eps,
        }
    }

    fn to_world(&self, t: &Vector3) -> Point3 {
        Point3::from(self.axes[0] * t.x + self.axes[1] * t.y + self.axes[2] * t.z)
    }

    fn bounds(&self) -> (Vector3, Vector3) {
        aabb(&self.verts)
    }

    fn inside_box(&self, t: &Vector3, lo: &Vector3, hi: &Vector3) -> bool {
        (0..3).all(|a| t[a] >= lo[a] - self.eps && t[a] <= hi[a] + self.eps)
    }

    /// Candidate vertices of polytope ∩ box `[lo, hi]` (all inside both up to round-off,
    /// every vertex of the piece among them): the polytope's vertices in the box, its edges'
    /// crossings of the box faces, the box edges clipped by the polytope (whose ends include
    /// the box corners inside it).
    fn piece(&self, lo: &Vector3, hi: &Vector3) -> Vec<Vector3> {
        let mut out: Vec<Vector3> = self
            .verts
            .iter()
            .filter(|t| self.inside_box(t, lo, hi))
            .copied()
            .collect();
        for e in &self.edges {
            let (a, b) = (self.verts[e[0] as usize], self.verts[e[1] as usize]);
            for ax in 0..3 {
                for c in [lo[ax], hi[ax]] {
                    if (a[ax] - c) * (b[ax] - c) < 0.0 {
                        let p = a + (b - a) * ((c - a[ax]) / (b[ax] - a[ax]));
                        if self.inside_box(&p, lo, hi) {
                            out.push(p);
                        }
                    }
                }
            }
        }
        for ax in 0..3 {
            let (o1, o2) = ((ax + 1) % 3, (ax + 2) % 3);
            for c1 in [lo[o1], hi[o1]] {
                for c2 in [lo[o2], hi[o2]] {
                    let mut origin = Vector3::zeros();
                    origin[o1] = c1;
                    origin[o2] = c2;
                    let (mut t0, mut t1) = (lo[ax], hi[ax]);
                    for (n, d) in &self.planes {
                        let (num, den) = (d - n.dot(&origin), n[ax]);
                        if den.abs() < 1e-15 {
                            if num < 0.0 {
                                t0 = f64::INFINITY;
                            }
                        } else if den > 0.0 {
                            t1 = t1.min(num / den);
                        } else {
                            t0 = t0.max(num / den);
                        }
                    }
                    if t0 <= t1 {
                        for t in [t0, t1] {
                            let mut p = origin;
                            p[ax] = t;
                            out.push(p);
                        }
                    }
                }
            }
        }
        out
    }
}

/// 42 directions: the vertices of a once-subdivided icosahedron.
fn directions() -> Vec<Vector3> {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut base = Vec::new();
    for s1 in [-1.0, 1.0] {
        for s2 in [-1.0, 1.0] {
            base.push(Vector3::new(0.0, s1, s2 * g));
            base.push(Vector3::new(s1, s2 * g, 0.0));
            base.push(Vector3::new(s2 * g, 0.0, s1));
        }
    }
    let mut dirs: Vec<Vector3> = base.iter().map(|d| d.normalize()).collect();
    for i in 0..base.len() {
        for j in i + 1..base.len() {
            // Icosahedron edges have length 2.
            if ((base[i] - base[j]).norm() - 2.0).abs() < 1e-9 {
                dirs.push((base[i] + base[j]).normalize());
            }
        }
    }
    dirs
}

/// How far sphere `s` reaches beyond `poly` (face planes `planes`) grown by `rounding`, on
/// sampled directions: an upper bound when it is at most `target_m`, exact (parry) when
/// it is near it, and a lower bound above it (enough to know the sphere must be split). A
/// direction's point inside every face plane is inside; otherwise its distance to the
/// hull lies between its height over the highest plane and its distance to the nearest
/// `piece` point (points of the hull), and only where those straddle the target is parry's
/// exact point distance asked.
fn sphere_overshoot(
    s: &SphereBound,
    poly: &ParryHull,
    planes: &[(Vector3, f64)],
    piece: &[Point3],
    rounding: f64,
    target_m: f64,
) -> f64 {
    directions()
        .iter()
        .map(|d| {
            let x = s.center + d * s.radius;
            let above = planes
                .iter()
                .map(|(n, o)| n.dot(&x.coords) - o)
                .fold(f64::NEG_INFINITY, f64::max);
            if above <= 0.0 {
                return 0.0;
            }
            let lower = above - rounding;
            if lower > target_m {
                return lower;
            }
            let upper = piece
                .iter()
                .map(|p| (p - x).norm_squared())
                .fold(f64::INFINITY, f64::min)
                .sqrt()
                - rounding;
            if upper <= target_m {
                return upper;
            }
            poly.distance_to_local_point(&x, true) - rounding
        })
        .fold(0.0, f64::max)
}

/// A small ball containing every point: Welzl's smallest enclosing ball (move-to-front),
/// then the radius is taken as the farthest point's distance from its centre, so that the
/// ball encloses the points whatever round-off did. `points` must not be empty.
#[must_use]
pub fn enclosing_ball(points: &[Point3]) -> (Point3, f64) {
    let mut pts = points.to_vec();
    let mut support = Vec::with_capacity(4);
    let n = pts.len();
    let (center, _) = welzl(&mut pts, n, &mut support).unwrap_or((points[0], 0.0));
    let r = points
        .iter()
        .map(|p| (p - center).norm())
        .fold(0.0, f64::max);
    (center, r)
}

fn welzl(pts: &mut [Point3], n: usize, support: &mut Vec<Point3>) -> Option<(Point3, f64)> {
    let mut ball = ball_through(support);
    if support.len() == 4 {
        return ball;
    }
    for i in 0..n {
        let p = pts[i];
        let inside = ball.is_some_and(|(c, r)| (p - c).norm() <= r * (1.0 + 1e-12) + 1e-15);
        if !inside {
            support.push(p);
            ball = welzl(pts, i, support).or(ball);
            support.pop();
            pts[..=i].rotate_right(1);
        }
    }
    ball
}

/// The smallest ball with every point of `s` (≤ 4) on its boundary; `None` when empty or
/// degenerate (collinear triples, coplanar quadruples).
fn ball_through(s: &[Point3]) -> Option<(Point3, f64)> {
    match s {
        [] => None,
        [a] => Some((*a, 0.0)),
        [a, b] => Some((nalgebra::center(a, b), (b - a).norm() / 2.0)),
        [a, b, c] => {
            let (x, y) = (b - a, c - a);
            let n = x.cross(&y);
            let n2 = n.norm_squared();
            if n2 < 1e-24 {
                return None;
            }
            let off = (y * x.norm_squared() - x * y.norm_squared()).cross(&n) / (2.0 * n2);
            Some((a + off, off.norm()))
        }
        [a, b, c, d] => {
            let m = Matrix3::from_rows(&[
                (b - a).transpose(),
                (c - a).transpose(),
                (d - a).transpose(),
            ]);
            let rhs = Vector3::new(
                (b - a).norm_squared(),
                (c - a).norm_squared(),
                (d - a).norm_squared(),
            ) / 2.0;
            if m.determinant().abs() < 1e-18 {
                return None;
            }
            let off = m.try_inverse()? * rhs;
            Some((a + off, off.norm()))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn covered(spheres: &[SphereBound], p: &Point3) -> bool {
        spheres.iter().any(|s| (p - s.center).norm() <= s.radius)
    }

    /// A random point of the hull of `pts`: a random convex combination, pushed towards
    /// the boundary half of the time (a random vertex mixed in at weight 0.9).
    fn sample_hull(pts: &[Point3], rng: &mut ChaCha8Rng) -> Point3 {
        let w: Vec<f64> = pts.iter().map(|_| rng.gen::<f64>().powi(8)).collect();
        let total: f64 = w.iter().sum();
        let inner = pts
            .iter()
            .zip(&w)
            .fold(Vector3::zeros(), |a, (p, wi)| a + p.coords * (wi / total));
        if rng.gen_bool(0.5) {
            let v = pts[rng.gen_range(0..pts.len())];
            Point3::from(v.coords * 0.9 + inner * 0.1)
        } else {
            Point3::from(inner)
        }
    }

    #[test]
    fn enclosing_ball_is_smallest_on_known_sets() {
        let cube: Vec<Point3> = (0..8)
            .map(|i| {
                let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
                Point3::new(s(1), s(2), s(4))
            })
            .collect();
        let (c, r) = enclosing_ball(&cube);
        assert!(
            c.coords.norm() < 1e-9 && (r - 3f64.sqrt()).abs() < 1e-9,
            "{c} {r}"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200 {
            let pts: Vec<Point3> = (0..rng.gen_range(1..40))
                .map(|_| Point3::new(rng.gen(), rng.gen(), rng.gen::<f64>() * 0.01))
                .collect();
            let (c, r) = enclosing_ball(&pts);
            assert!(pts.iter().all(|p| (p - c).norm() <= r));
            // Never larger than the ball about the box centre.
            let (lo, hi) = pts
                .iter()
                .fold((pts[0], pts[0]), |(l, h), p| (l.inf(p), h.sup(p)));
            let m = nalgebra::center(&lo, &hi);
            let rb = pts.iter().map(|p| (p - m).norm()).fold(0.0, f64::max);
            assert!(r <= rb + 1e-12);
        }
    }

    #[test]
    fn polytope_cover_contains_dense_samples_and_keeps_the_overshoot() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let settings = SphereCoverSettings::default();
        for trial in 0..30 {
            // Random elongated blobs of 0.05–0.6 m.
            let scale = Vector3::new(
                rng.gen_range(0.05..0.6),
                rng.gen_range(0.02..0.2),
                rng.gen_range(0.01..0.15),
            );
            let pts: Vec<Point3> = (0..rng.gen_range(8..80))
                .map(|_| {
                    let d = Vector3::new(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    );
                    Point3::from(d.component_mul(&scale))
                })
                .collect();
            let cover = cover_points(&pts, 0.0, &settings).unwrap();
            for _ in 0..4000 {
                let p = sample_hull(&pts, &mut rng);
                assert!(covered(&cover.spheres, &p), "trial {trial}: {p} uncovered");
            }
            for p in &pts {
                assert!(covered(&cover.spheres, p));
            }
            assert!(
                cover.overshoot_m <= settings.max_overshoot_m
                    || cover.spheres.len() >= settings.max_spheres_per_shape / 2,
                "trial {trial}: {} spheres, overshoot {}",
                cover.spheres.len(),
                cover.overshoot_m
            );
        }
    }

    #[test]
    fn capsule_cover_contains_its_surface_with_the_stated_overshoot() {
        let settings = SphereCoverSettings::default();
        let (p0, p1, r) = (Point3::new(0.1, 0.0, 0.0), Point3::new(0.1, 0.4, 0.3), 0.06);
        let cover = cover_capsule(&p0, &p1, r, &settings);
        assert!((cover.overshoot_m - settings.max_overshoot_m).abs() < 1e-12);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20_000 {
            // A point at distance r from a random axis point: the capsule is their union.
            let c = p0 + (p1 - p0) * rng.gen::<f64>();
            let d = Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            let p = c + d.normalize() * r;
            assert!(covered(&cover.spheres, &p), "{p}");
        }
        assert!(cover
            .spheres
            .iter()
            .all(|s| s.radius <= r + settings.max_overshoot_m + 1e-6));
    }
}
