//! The convex hull of a mesh's vertices, checked to be a solid that contains them all.
//!
//! parry's quickhull can collapse a very thin set to a flat polygon (see
//! `geometry/polyhedron.rs`); the hull is therefore checked to reach as far as the input
//! points along the principal axes and 26 fixed directions, and a hull that falls short is
//! an error, never a shape thinner than the part. Large meshes are
//! first reduced to the points outside the hull of their extreme points (Akl–Toussaint); a
//! round part finely tessellated has too many of those for an exact hull in time (every
//! vertex of a sphere is extreme), and is covered by the hull of a grid's cell corners
//! instead ([`bounded_cover`]): conservative, at most 0.7 % of its diagonal larger. A
//! 10⁶-triangle sphere loads in 1.6 s (benches/robot.rs; exact, 25 s).

use parry3d_f64::shape::ConvexPolyhedron;

use crate::error::{CoreError, CoreResult};
use crate::math::{Point3, Vector3};

/// Face planes `(unit normal, offset)` of a parry hull: inside is `n·x <= offset`.
fn planes(hull: &ConvexPolyhedron) -> Vec<(Vector3, f64)> {
    let pts = hull.points();
    let adj = hull.vertices_adj_to_face();
    hull.faces()
        .iter()
        .filter_map(|f| {
            let n = f.normal.into_inner();
            let v = adj.get(f.first_vertex_or_edge as usize)?;
            let p = pts.get(*v as usize)?;
            Some((n, n.dot(&p.coords)))
        })
        .collect()
}

fn max_plane_distance(planes: &[(Vector3, f64)], p: &Point3) -> f64 {
    planes
        .iter()
        .map(|(n, o)| n.dot(&p.coords) - o)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The points of `points` that may be hull vertices: those not strictly inside the hull of
/// the extreme points along 13 axis pairs (a safe reduction: anything strictly inside a
/// sub-hull is inside the hull).
fn outer_candidates(points: &[Point3]) -> Vec<Point3> {
    if points.len() < 1000 {
        return points.to_vec();
    }
    let mut dirs = Vec::with_capacity(26);
    for x in -1i8..=1 {
        for y in -1i8..=1 {
            for z in -1i8..=1 {
                if (x, y, z) != (0, 0, 0) {
                    dirs.push(Vector3::new(f64::from(x), f64::from(y), f64::from(z)));
                }
            }
        }
    }
    let extremes: Vec<Point3> = dirs
        .iter()
        .filter_map(|d| {
            points
                .iter()
                .max_by(|a, b| d.dot(&a.coords).total_cmp(&d.dot(&b.coords)))
                .copied()
        })
        .collect();
    let Some(inner) = ConvexPolyhedron::from_convex_hull(&extremes) else {
        return points.to_vec();
    };
    let inner_planes = planes(&inner);
    let scale = bbox_diagonal(points);
    let margin = -1e-9 * scale.max(1e-300);
    let mut out: Vec<Point3> = points
        .iter()
        .filter(|p| max_plane_distance(&inner_planes, p) >= margin)
        .copied()
        .collect();
    out.extend(extremes);
    out
}

/// Candidate hull vertices beyond which the exact hull is not attempted: parry's quickhull
/// takes ~25 s on 10⁶ extreme points (a finely tessellated round part), ~0.1 s on this many.
pub const MAX_EXACT_HULL_POINTS: usize = 20_000;

/// Cells per bounding-box diagonal of the grid [`bounded_cover`] snaps to: the hull grows by
/// at most one cell diagonal, `√3 / 256 ≈ 0.7 %` of the part's diagonal (1.4 mm on a 20 cm
/// gripper), and only for meshes with more than [`MAX_EXACT_HULL_POINTS`] candidates.
const COVER_CELLS_PER_DIAGONAL: f64 = 256.0;

/// `candidates` itself when there are at most [`MAX_EXACT_HULL_POINTS`]; otherwise the
/// corners of the grid cells that hold them (cell side `scale / COVER_CELLS_PER_DIAGONAL`),
/// reduced like the input. Each point lies in its cell, the convex hull of the cell's
/// corners, so the hull of the corners contains the hull of the points: conservative, as
/// validation needs, and with far fewer vertices (lattice points on a round surface).
fn bounded_cover(candidates: Vec<Point3>, scale: f64) -> Vec<Point3> {
    if candidates.len() <= MAX_EXACT_HULL_POINTS || scale.is_nan() || scale <= 0.0 {
        return candidates;
    }
    let cell = scale / COVER_CELLS_PER_DIAGONAL;
    let origin = candidates.iter().fold(candidates[0], |lo, p| lo.inf(p));
    let mut cells: Vec<[i64; 3]> = candidates
        .iter()
        .map(|p| {
            let c = (p - origin) / cell;
            // Non-negative and bounded by COVER_CELLS_PER_DIAGONAL: the casts cannot wrap.
            [c.x.floor() as i64, c.y.floor() as i64, c.z.floor() as i64]
        })
        .collect();
    cells.sort_unstable();
    cells.dedup();
    let mut corners: Vec<[i64; 3]> = Vec::with_capacity(cells.len() * 8);
    for [i, j, k] in cells {
        for (di, dj, dk) in [
            (0, 0, 0),
            (1, 0, 0),
            (0, 1, 0),
            (1, 1, 0),
            (0, 0, 1),
            (1, 0, 1),
            (0, 1, 1),
            (1, 1, 1),
        ] {
            corners.push([i + di, j + dj, k + dk]);
        }
    }
    corners.sort_unstable();
    corners.dedup();
    let points: Vec<Point3> = corners
        .into_iter()
        .map(|[i, j, k]| origin + Vector3::new(i as f64, j as f64, k as f64) * cell)
        .collect();
    outer_candidates(&points)
}

fn bbox_diagonal(points: &[Point3]) -> f64 {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (hi - lo).norm()
}

/// Unit directions for the reach check: ±(axis combinations) and ± the principal axes.
fn test_directions(points: &[Point3]) -> Vec<Vector3> {
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let mut cov = nalgebra::Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut dirs = Vec::with_capacity(32);
    for k in 0..3 {
        let v = eig.eigenvectors.column(k).into_owned();
        if v.norm() > 1e-12 && v.iter().all(|x| x.is_finite()) {
            dirs.push(v.normalize());
            dirs.push(-v.normalize());
        }
    }
    for x in -1i8..=1 {
        for y in -1i8..=1 {
            for z in -1i8..=1 {
                if (x, y, z) != (0, 0, 0) {
                    dirs.push(Vector3::new(f64::from(x), f64::from(y), f64::from(z)).normalize());
                }
            }
        }
    }
    dirs
}

/// The convex hull of `points` as a parry polyhedron that contains every point.
///
/// Errors ([`CoreError::DegenerateGeometry`] naming `element`): fewer than 4 points, all
/// points on a plane or a line, or a set too thin for a stable hull.
pub fn solid_hull(points: &[Point3], element: &str) -> CoreResult<ConvexPolyhedron> {
    super::link_shape::check_points(element, points)?;
    if points.len() < 4 {
        return Err(CoreError::degenerate(
            element,
            format!(
                "the mesh is degenerate: a hull needs at least 4 points, got {}",
                points.len()
            ),
        ));
    }
    let scale = bbox_diagonal(points);
    let candidates = bounded_cover(outer_candidates(points), scale);
    let hull = ConvexPolyhedron::from_convex_hull(&candidates).ok_or_else(|| {
        CoreError::degenerate(
            element,
            "the vertices span no volume (all on one plane or line): the mesh is degenerate",
        )
    })?;
    let hull_planes = planes(&hull);
    if hull_planes.len() < 4 {
        return Err(CoreError::degenerate(
            element,
            "the convex hull is flat: the mesh is degenerate",
        ));
    }
    let tol = 1e-7 * scale;
    // The hull must reach as far as the points in every test direction: the 26 axis
    // combinations and the principal axes (a thin part's normal is its least principal
    // axis, the direction a collapsed hull loses). O(directions × points), unlike a check of
    // every point against every face.
    let hull_points = hull.points();
    for d in test_directions(points) {
        let reach = |pts: &[Point3]| {
            pts.iter()
                .map(|p| d.dot(&p.coords))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (want, got) = (reach(points), reach(hull_points));
        if want > got + tol {
            return Err(CoreError::degenerate(
                element,
                format!(
                    "the convex hull falls {:.3e} m short of the vertices along {:?}: the part is too thin for a stable hull; give it as a box",
                    want - got,
                    [d.x, d.y, d.z]
                ),
            ));
        }
    }
    Ok(hull)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_cube_points_keeps_corners_and_drops_inner_points() {
        let mut pts = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                for k in 0..11 {
                    pts.push(Point3::new(
                        f64::from(i) * 0.1,
                        f64::from(j) * 0.1,
                        f64::from(k) * 0.1,
                    ));
                }
            }
        }
        let hull = solid_hull(&pts, "cube").unwrap();
        assert_eq!(hull.points().len(), 8);
    }

    /// A noisy blob (many interior points, so the extreme-point prefilter drops most) plus
    /// points on a sphere: the hull holds every input point within 1e-9 m, and each of its
    /// vertices is an input point.
    #[test]
    fn hull_contains_every_point_and_its_vertices_are_input_points() {
        let mut state = 12_345u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut pts = Vec::new();
        for k in 0..20_000 {
            let p = Vector3::new(next(), next(), next());
            let r = if k % 10 == 0 { 0.3 } else { 0.3 * next().abs() };
            pts.push(Point3::from(
                p.normalize() * r + Vector3::new(0.5, -0.2, 1.0),
            ));
        }
        let hull = solid_hull(&pts, "blob").unwrap();
        let faces = planes(&hull);
        let worst = pts
            .iter()
            .map(|p| max_plane_distance(&faces, p))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst <= 1e-9, "a point is {worst:e} m outside the hull");
        assert!(hull.points().len() < pts.len() / 2);
        for v in hull.points() {
            assert!(pts.contains(v), "hull vertex {v:?} is not an input point");
        }
    }

    #[test]
    fn too_many_extreme_points_get_a_bounded_conservative_hull() {
        // Every point of a finely sampled sphere is a hull vertex: far beyond the exact limit.
        let (n, r) = (60_000usize, 0.1);
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let pts: Vec<Point3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let (s, a) = ((1.0 - z * z).sqrt(), golden * i as f64);
                Point3::new(r * s * a.cos(), r * s * a.sin(), r * z)
            })
            .collect();
        let hull = solid_hull(&pts, "sphere").unwrap();
        let faces = planes(&hull);
        let worst_inside = pts
            .iter()
            .map(|p| max_plane_distance(&faces, p))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            worst_inside <= 1e-9,
            "a point is {worst_inside:e} m outside"
        );
        let cell = bbox_diagonal(&pts) / COVER_CELLS_PER_DIAGONAL;
        let overshoot = hull
            .points()
            .iter()
            .map(|v| v.coords.norm() - r)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            overshoot <= 3f64.sqrt() * cell + 1e-12,
            "{overshoot} > a cell diagonal"
        );
        assert!(
            hull.points().len() < MAX_EXACT_HULL_POINTS,
            "{}",
            hull.points().len()
        );
    }

    #[test]
    fn flat_points_are_a_degenerate_error_naming_the_element() {
        let pts: Vec<Point3> = (0..10)
            .map(|i| Point3::new(f64::from(i), f64::from(i * i % 7), 0.0))
            .collect();
        let e = solid_hull(&pts, "link 'plate' collision[0]").unwrap_err();
        assert!(
            matches!(&e, CoreError::DegenerateGeometry { field, .. } if field.contains("plate")),
            "{e}"
        );
    }
}
