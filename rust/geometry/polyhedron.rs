//! Convex polyhedra as intersections of half-spaces (paper §2.2, Eq. 2-3).
//!
//! A polyhedron keeps both views of itself: the face planes with outward unit normals, which
//! the node test and the improved A* read, and parry's vertex/edge/face topology, which the
//! distance queries and the key-node search read.

use parry3d_f64::shape::ConvexPolyhedron as ParryPolyhedron;

use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3, Rotation3, Vector3, PLANE_EPS};

/// Most point-plane tests the hull's enclosure check makes (about 50 ms).
const MAX_ENCLOSURE_CHECKS: usize = 50_000_000;

/// A face plane `{x : normal · x = offset}` with outward unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: Vector3,
    pub offset: f64,
}

impl Plane {
    /// The paper's `T(Ω_j, x) = n · (x − p)`: positive in front of the face, negative behind.
    #[inline]
    #[must_use]
    pub fn signed_distance(&self, x: &Point3) -> f64 {
        self.normal.dot(&x.coords) - self.offset
    }
}

/// A bounded convex polyhedron.
#[derive(Debug, Clone)]
pub struct ConvexPolyhedron {
    planes: Vec<Plane>,
    /// Vertex indices of each face, counter-clockwise seen from outside; parallel to `planes`.
    face_vertices: Vec<Vec<u32>>,
    /// Each edge once, as a pair of vertex indices.
    edges: Vec<[u32; 2]>,
    /// Axis-aligned bounds.
    vertices: Vec<Point3>,
    mins: Point3,
    maxs: Point3,
    shape: ParryPolyhedron,
}

impl ConvexPolyhedron {
    /// The convex hull of `points`. Fewer than 4 points, NaN, or a flat set is an error.
    ///
    /// parry's hull collapses very thin sets (a 1 cm plate of 10 m, tilted) to a flat polygon,
    /// so the hull is taken of the points *whitened* (centred and scaled along their principal
    /// axes to unit spread: an affine map, which maps hulls to hulls) and its face planes are
    /// mapped back. The result is rebuilt from those planes and checked to enclose every input
    /// point: a set too thin even so is an error here, never a wrong shape.
    pub fn from_points(points: &[Point3]) -> CoreResult<Self> {
        if points.len() < 4 {
            return Err(CoreError::degenerate(
                "vertices",
                format!("a polyhedron needs at least 4 points, got {}", points.len()),
            ));
        }
        if let Some(i) = points.iter().position(|p| !is_valid_point(p)) {
            return Err(CoreError::invalid(
                format!("vertices[{i}]"),
                points[i],
                crate::math::POINT_RULE,
            ));
        }
        check_not_flat(points)?;
        let (centroid, whiten) = whitening(points)?;
        let whitened: Vec<Point3> = points
            .iter()
            .map(|p| Point3::from(whiten * (p - centroid)))
            .collect();
        let hull = ParryPolyhedron::from_convex_hull(&whitened).ok_or_else(|| {
            CoreError::degenerate("vertices", "the convex hull could not be built (flat set?)")
        })?;
        // The polyhedron is taken from the hull's own topology (linear in its size), not
        // rebuilt from its planes (cubic in the face count: a detailed mesh's hull would hang).
        let unwhiten = whiten.try_inverse().ok_or_else(|| {
            CoreError::degenerate("vertices", "the points span no volume (singular spread)")
        })?;
        let adj = hull.vertices_adj_to_face();
        let mut ids_of_hull_point: Vec<Option<u32>> = vec![None; hull.points().len()];
        let mut vertices: Vec<Point3> = Vec::new();
        let mut planes = Vec::with_capacity(hull.faces().len());
        let mut face_vertices = Vec::with_capacity(hull.faces().len());
        for face in hull.faces() {
            let first = face.first_vertex_or_edge as usize;
            let loop_ids = &adj[first..first + face.num_vertices_or_edges as usize];
            let ids: Vec<u32> = loop_ids
                .iter()
                .map(|&k| {
                    *ids_of_hull_point[k as usize].get_or_insert_with(|| {
                        let y = hull.points()[k as usize];
                        vertices.push(centroid + unwhiten * y.coords);
                        (vertices.len() - 1) as u32
                    })
                })
                .collect();
            // A face m · y <= o in whitened y = W (x - c) is (Wᵀ m) · x <= o + (Wᵀ m) · c.
            let m = face.normal.into_inner();
            let o = m.dot(&hull.points()[loop_ids[0] as usize].coords);
            let normal = whiten.transpose() * m;
            let n = normal.norm();
            let plane = Plane {
                normal: normal / n,
                offset: (o + normal.dot(&centroid.coords)) / n,
            };
            face_vertices.push(sort_ccw(&ids, &vertices, &plane.normal));
            planes.push(plane);
        }
        let edges = edges_of(&face_vertices);
        if vertices.len() as i64 - edges.len() as i64 + planes.len() as i64 != 2 {
            return Err(CoreError::degenerate(
                "vertices",
                "the convex hull is not a closed polyhedron",
            ));
        }
        let poly = Self::assemble(planes, face_vertices, edges, vertices, "vertices")?;
        let tol = 1e-7 * poly.scale();
        // Every input point inside the hull. That costs points × faces; for huge sets (a
        // detailed mesh) an evenly strided subset is checked, plus the extremes along the
        // principal axes, which are what a collapsed (flat) hull loses first.
        let stride = (points.len() * poly.planes.len())
            .div_ceil(MAX_ENCLOSURE_CHECKS)
            .max(1);
        let extremes = (0..3).flat_map(|axis| {
            let along = |p: &Point3| (whiten * (p - centroid))[axis];
            let lo =
                (0..points.len()).min_by(|&a, &b| along(&points[a]).total_cmp(&along(&points[b])));
            let hi =
                (0..points.len()).max_by(|&a, &b| along(&points[a]).total_cmp(&along(&points[b])));
            [lo, hi].into_iter().flatten()
        });
        let mut checked = (0..points.len()).step_by(stride).chain(extremes);
        if let Some(i) = checked.find(|&i| poly.max_plane_distance(&points[i]) > tol) {
            return Err(CoreError::degenerate(
                "vertices",
                format!(
                    "the convex hull lost vertices[{i}] = {:?}: the set is too thin for a stable hull; give the obstacle as planes or as a box",
                    points[i]
                ),
            ));
        }
        Ok(poly)
    }

    /// The bounded intersection of the half-spaces `{x : normal · x ≤ offset}`. Normals need
    /// not be unit (they are normalised); redundant planes are dropped. An unbounded, empty or
    /// flat intersection is an error.
    pub fn from_planes(planes: &[Plane]) -> CoreResult<Self> {
        let mut unit = Vec::with_capacity(planes.len());
        for (j, p) in planes.iter().enumerate() {
            let n = p.normal.norm();
            if !n.is_finite()
                || n < 1e-12
                || !p.offset.is_finite()
                || (p.offset / n).abs() > crate::math::MAX_ABS_COORD
            {
                return Err(CoreError::invalid(
                    format!("planes[{j}]"),
                    (p.normal, p.offset),
                    "needs a finite non-zero normal and an offset within ±1e15",
                ));
            }
            unit.push(Plane {
                normal: p.normal / n,
                offset: p.offset / n,
            });
        }
        if unit.len() < 4 {
            return Err(CoreError::degenerate(
                "planes",
                format!(
                    "a bounded polyhedron needs at least 4 planes, got {}",
                    unit.len()
                ),
            ));
        }
        let max_offset = unit.iter().map(|p| p.offset.abs()).fold(1.0, f64::max);
        let tol = 1e-9 * max_offset;
        let vertices = half_space_vertices(&unit, tol);
        // Faces: the planes that hold at least three vertices; the others are redundant.
        let mut kept = Vec::new();
        let mut face_vertices = Vec::new();
        for plane in &unit {
            let on: Vec<u32> = (0..vertices.len() as u32)
                .filter(|&i| plane.signed_distance(&vertices[i as usize]).abs() <= 10.0 * tol)
                .collect();
            let duplicate = kept
                .iter()
                .any(|q: &Plane| (q.normal - plane.normal).norm() < 1e-9);
            if on.len() >= 3 && !duplicate {
                face_vertices.push(sort_ccw(&on, &vertices, &plane.normal));
                kept.push(*plane);
            }
        }
        let edges = edges_of(&face_vertices);
        // Euler's formula V − E + F = 2 holds only for a closed polyhedron.
        let euler = vertices.len() as i64 - edges.len() as i64 + kept.len() as i64;
        if vertices.len() < 4 || kept.len() < 4 || euler != 2 {
            // Far from the origin the relative tolerance can exceed the obstacle itself; say so
            // rather than only "not a solid" (a unit box at 1e12 is a solid).
            let far = if max_offset > 1e3 {
                format!(
                    "; its planes lie up to {max_offset:.0e} from the origin, where the vertex \
                     tolerance is {tol:.0e} (relative precision 1e-9) and smaller features \
                     collapse: move the scene's origin near the obstacles"
                )
            } else {
                String::new()
            };
            return Err(CoreError::degenerate(
                "planes",
                format!(
                    "the half-spaces do not bound a solid polyhedron ({} vertices, {} edges, {} faces){far}",
                    vertices.len(),
                    edges.len(),
                    kept.len()
                ),
            ));
        }
        Self::assemble(kept, face_vertices, edges, vertices, "planes")
    }

    /// The polyhedron of a closed convex face structure: checks it spans a volume and builds
    /// parry's shape and the bounds.
    fn assemble(
        planes: Vec<Plane>,
        face_vertices: Vec<Vec<u32>>,
        edges: Vec<[u32; 2]>,
        vertices: Vec<Point3>,
        field: &str,
    ) -> CoreResult<Self> {
        check_not_flat(&vertices)?;
        let triangles: Vec<[u32; 3]> = face_vertices
            .iter()
            .flat_map(|ids| (1..ids.len() - 1).map(move |k| [ids[0], ids[k], ids[k + 1]]))
            .collect();
        let shape = ParryPolyhedron::from_convex_mesh(vertices.clone(), &triangles)
            .ok_or_else(|| CoreError::degenerate(field, "parry rejected the polyhedron mesh"))?;
        let (mins, maxs) = bounds(&vertices);
        Ok(Self {
            planes,
            face_vertices,
            edges,
            vertices,
            mins,
            maxs,
            shape,
        })
    }

    /// An oriented box: `world_from_box` rotation, centre and full edge lengths `size`.
    pub fn from_box(center: &Point3, size: &Vector3, rotation: &Rotation3) -> CoreResult<Self> {
        if !is_valid_point(center) {
            return Err(CoreError::invalid(
                "center",
                center,
                crate::math::POINT_RULE,
            ));
        }
        if size
            .iter()
            .any(|s| !s.is_finite() || *s <= 0.0 || *s > crate::math::MAX_ABS_COORD)
        {
            return Err(CoreError::invalid(
                "size",
                size,
                "every edge must be finite and > 0",
            ));
        }
        if rotation.matrix().iter().any(|v| !v.is_finite()) {
            return Err(CoreError::invalid("rotation", rotation, "must be finite"));
        }
        let mut planes = Vec::with_capacity(6);
        for axis in 0..3 {
            let n = rotation.matrix().column(axis).into_owned();
            for sign in [1.0, -1.0] {
                let normal = n * sign;
                planes.push(Plane {
                    normal,
                    offset: normal.dot(&center.coords) + size[axis] / 2.0,
                });
            }
        }
        Self::from_planes(&planes)
    }

    /// A length that sets the scale of tolerances: the bounding-box diagonal (at least 1).
    fn scale(&self) -> f64 {
        (self.maxs - self.mins).norm().max(1.0)
    }

    /// This polyhedron with every face plane moved outward by `margin` (the paper's
    /// "expansion"). For a box that is the box with each half-size grown by `margin`.
    pub fn inflated(&self, margin: f64) -> CoreResult<Self> {
        if !margin.is_finite() || margin < 0.0 {
            return Err(CoreError::invalid(
                "inflation",
                margin,
                "must be finite and >= 0",
            ));
        }
        if margin == 0.0 {
            return Ok(self.clone());
        }
        let planes: Vec<Plane> = self
            .planes
            .iter()
            .map(|p| Plane {
                normal: p.normal,
                offset: p.offset + margin,
            })
            .collect();
        Self::from_planes(&planes)
    }

    /// Eq. 3: `x` is inside when it is strictly behind every face plane.
    #[inline]
    #[must_use]
    pub fn contains_point(&self, x: &Point3) -> bool {
        self.planes.iter().all(|p| p.signed_distance(x) < 0.0)
    }

    /// The largest `T(Ω_j, x)` over the faces: negative inside, and a lower bound on the
    /// Euclidean distance outside.
    #[must_use]
    pub fn max_plane_distance(&self, x: &Point3) -> f64 {
        self.planes
            .iter()
            .map(|p| p.signed_distance(x))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Indices of the faces whose front area holds `x` (`T(Ω_j, x) > 0`, Eq. 2).
    pub fn front_faces<'a>(&'a self, x: &'a Point3) -> impl Iterator<Item = usize> + 'a {
        self.planes
            .iter()
            .enumerate()
            .filter(move |(_, p)| p.signed_distance(x) > PLANE_EPS)
            .map(|(j, _)| j)
    }

    /// The face planes, outward unit normals.
    #[must_use]
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }

    /// The vertices.
    #[must_use]
    pub fn vertices(&self) -> &[Point3] {
        &self.vertices
    }

    /// Vertex indices of face `j`, counter-clockwise seen from outside.
    #[must_use]
    pub fn face_vertices(&self, j: usize) -> &[u32] {
        &self.face_vertices[j]
    }

    /// Edges as vertex index pairs, each once.
    #[must_use]
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Axis-aligned bounds `(mins, maxs)`.
    #[must_use]
    pub fn aabb(&self) -> (Point3, Point3) {
        (self.mins, self.maxs)
    }

    /// The parry shape, for distance queries.
    #[must_use]
    pub fn parry_shape(&self) -> &ParryPolyhedron {
        &self.shape
    }
}

/// Each edge of the face loops once, as a sorted pair of vertex indices.
fn edges_of(face_vertices: &[Vec<u32>]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = face_vertices
        .iter()
        .flat_map(|ids| {
            (0..ids.len()).map(move |k| {
                let (a, b) = (ids[k], ids[(k + 1) % ids.len()]);
                [a.min(b), a.max(b)]
            })
        })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

fn bounds(points: &[Point3]) -> (Point3, Point3) {
    let mut mins = points[0];
    let mut maxs = points[0];
    for p in points {
        mins = mins.inf(p);
        maxs = maxs.sup(p);
    }
    (mins, maxs)
}

/// The centroid `c` and the map `W` with `W (x − c)` of unit spread along every principal axis.
fn whitening(points: &[Point3]) -> CoreResult<(Point3, nalgebra::Matrix3<f64>)> {
    let n = points.len() as f64;
    let centroid = Point3::from(
        points
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p.coords)
            / n,
    );
    let covariance = points.iter().fold(nalgebra::Matrix3::zeros(), |acc, p| {
        let d = p - centroid;
        acc + d * d.transpose()
    }) / n;
    let eigen = covariance.symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    if !largest.is_finite() || largest <= 0.0 || eigen.eigenvalues.min() <= 1e-24 * largest {
        return Err(CoreError::degenerate(
            "vertices",
            "the points span no volume (their spread across some direction is zero)",
        ));
    }
    let scale = nalgebra::Matrix3::from_diagonal(&eigen.eigenvalues.map(|l| 1.0 / l.sqrt()));
    Ok((centroid, scale * eigen.eigenvectors.transpose()))
}

/// Rejects point sets that span no volume (all on a plane, a line or a point).
fn check_not_flat(points: &[Point3]) -> CoreResult<()> {
    let (mins, maxs) = bounds(points);
    let scale = (maxs - mins).norm().max(f64::MIN_POSITIVE);
    let origin = points[0];
    // Pick the farthest point, then the point farthest from that line, then the plane test.
    let far = points
        .iter()
        .max_by(|a, b| (*a - origin).norm().total_cmp(&(*b - origin).norm()))
        .copied()
        .unwrap_or(origin);
    let axis = far - origin;
    if axis.norm() <= 1e-12 * scale.max(1.0) {
        return Err(CoreError::degenerate("vertices", "all points coincide"));
    }
    let line_dist = |p: &Point3| axis.cross(&(p - origin)).norm() / axis.norm();
    let third = points
        .iter()
        .max_by(|a, b| line_dist(a).total_cmp(&line_dist(b)))
        .copied()
        .unwrap_or(origin);
    let normal = axis.cross(&(third - origin));
    if normal.norm() <= 1e-12 * scale * scale {
        return Err(CoreError::degenerate(
            "vertices",
            "all points lie on one line",
        ));
    }
    let normal = normal.normalize();
    let thickness = points
        .iter()
        .map(|p| normal.dot(&(p - origin)).abs())
        .fold(0.0, f64::max);
    if thickness <= 1e-9 * scale {
        return Err(CoreError::degenerate(
            "vertices",
            "all points lie on one plane",
        ));
    }
    Ok(())
}

/// The vertices of `{x : n_i · x ≤ o_i}`: every triple of planes meeting in one point that
/// satisfies all the others (within `tol`). Cubic in the face count, which stays small for
/// obstacles; near-duplicates (several planes through one vertex) are merged.
fn half_space_vertices(planes: &[Plane], tol: f64) -> Vec<Point3> {
    let mut out: Vec<Point3> = Vec::new();
    let n = planes.len();
    for i in 0..n {
        for j in i + 1..n {
            let nij = planes[i].normal.cross(&planes[j].normal);
            if nij.norm_squared() < 1e-20 {
                continue;
            }
            for k in j + 1..n {
                let (a, b, c) = (&planes[i], &planes[j], &planes[k]);
                let det = a.normal.dot(&b.normal.cross(&c.normal));
                if det.abs() < 1e-12 {
                    continue;
                }
                let x = (b.normal.cross(&c.normal) * a.offset
                    + c.normal.cross(&a.normal) * b.offset
                    + a.normal.cross(&b.normal) * c.offset)
                    / det;
                let x = Point3::from(x);
                if planes.iter().all(|p| p.signed_distance(&x) <= tol)
                    && !out.iter().any(|q| (q - x).norm() <= 10.0 * tol)
                {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// Orders the vertex ids of one face counter-clockwise seen from outside (along `normal`).
fn sort_ccw(ids: &[u32], vertices: &[Point3], normal: &Vector3) -> Vec<u32> {
    let centroid = ids.iter().fold(Vector3::zeros(), |acc, &i| {
        acc + vertices[i as usize].coords
    }) / ids.len() as f64;
    let u = (vertices[ids[0] as usize].coords - centroid).normalize();
    let v = normal.cross(&u);
    let mut keyed: Vec<(f64, u32)> = ids
        .iter()
        .map(|&i| {
            let d = vertices[i as usize].coords - centroid;
            (d.dot(&v).atan2(d.dot(&u)), i)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn unit_box() -> ConvexPolyhedron {
        ConvexPolyhedron::from_box(
            &Point3::new(1.0, 2.0, 3.0),
            &Vector3::new(2.0, 4.0, 6.0),
            &Rotation3::identity(),
        )
        .unwrap()
    }

    #[test]
    fn box_has_six_faces_twelve_edges_eight_vertices() {
        let b = unit_box();
        assert_eq!(b.planes().len(), 6);
        assert_eq!(b.edges().len(), 12);
        assert_eq!(b.vertices().len(), 8);
        for j in 0..6 {
            assert_eq!(b.face_vertices(j).len(), 4);
        }
    }

    #[test]
    fn contains_point_is_strict_half_space_test() {
        let b = unit_box();
        assert!(b.contains_point(&Point3::new(1.0, 2.0, 3.0)));
        assert!(b.contains_point(&Point3::new(1.99, 3.99, 5.99)));
        assert!(
            !b.contains_point(&Point3::new(2.0, 2.0, 3.0)),
            "on a face is outside"
        );
        assert!(!b.contains_point(&Point3::new(2.01, 2.0, 3.0)));
    }

    #[test]
    fn inflating_a_box_grows_each_half_size() {
        let b = unit_box().inflated(0.5).unwrap();
        let (mins, maxs) = b.aabb();
        assert_relative_eq!(mins, Point3::new(-0.5, -0.5, -0.5), epsilon = 1e-12);
        assert_relative_eq!(maxs, Point3::new(2.5, 4.5, 6.5), epsilon = 1e-12);
        assert_eq!(b.planes().len(), 6);
    }

    #[test]
    fn inflating_a_pyramid_moves_every_plane() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        let t = ConvexPolyhedron::from_points(&pts).unwrap();
        let inflated = t.inflated(0.1).unwrap();
        assert_eq!(inflated.planes().len(), 4);
        for (p, q) in t.planes().iter().zip(inflated.planes()) {
            let matching = inflated
                .planes()
                .iter()
                .find(|r| (r.normal - p.normal).norm() < 1e-9)
                .expect("same normals");
            assert_relative_eq!(matching.offset, p.offset + 0.1, epsilon = 1e-9);
            let _ = q;
        }
    }

    #[test]
    fn degenerate_sets_are_errors() {
        let flat = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ];
        assert!(matches!(
            ConvexPolyhedron::from_points(&flat),
            Err(CoreError::DegenerateGeometry { .. })
        ));
        assert!(ConvexPolyhedron::from_points(&flat[..3]).is_err());
        let nan = [
            Point3::new(f64::NAN, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        assert!(matches!(
            ConvexPolyhedron::from_points(&nan),
            Err(CoreError::InvalidInput { .. })
        ));
        let zero = ConvexPolyhedron::from_box(
            &Point3::origin(),
            &Vector3::new(1.0, 0.0, 1.0),
            &Rotation3::identity(),
        );
        assert!(matches!(zero, Err(CoreError::InvalidInput { .. })));
    }

    /// A 1 cm plate of 7 × 10 m, tilted: parry's hull alone collapses it to a flat polygon.
    #[test]
    fn tiny_box_far_away_is_rejected_with_the_reason() {
        // Regression (tests/test_bad_input.py "tiny-box-at-1e12"): the error only said "not a
        // solid", which is false for a unit box; it must name the precision limit.
        let e = ConvexPolyhedron::from_box(
            &Point3::new(1e12, 0.0, 0.0),
            &Vector3::new(1.0, 1.0, 1.0),
            &Rotation3::identity(),
        )
        .unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("1e12") && text.contains("precision"),
            "{text}"
        );
        // Big enough for the tolerance there: fine.
        assert!(ConvexPolyhedron::from_box(
            &Point3::new(1e12, 0.0, 0.0),
            &Vector3::new(1e5, 1e5, 1e5),
            &Rotation3::identity()
        )
        .is_ok());
    }

    #[test]
    fn thin_tilted_plate_keeps_its_volume() {
        let rot = Rotation3::from_euler_angles(0.0, 1.0, 0.0);
        let plate =
            ConvexPolyhedron::from_box(&Point3::origin(), &Vector3::new(7.0, 0.01, 10.0), &rot)
                .unwrap();
        assert_eq!(plate.planes().len(), 6);
        assert!(plate.contains_point(&Point3::origin()));
        assert_relative_eq!(
            plate.max_plane_distance(&Point3::origin()),
            -0.005,
            epsilon = 1e-12
        );
        // From its corners, the hull is the plate again: six faces, 5 mm either side.
        let hull = ConvexPolyhedron::from_points(plate.vertices()).unwrap();
        assert_eq!(hull.planes().len(), 6);
        assert_relative_eq!(
            hull.max_plane_distance(&Point3::origin()),
            -0.005,
            epsilon = 1e-9
        );
        // Thinner still (10 µm of 10 m): whitened, parry's hull keeps it too.
        let foil =
            ConvexPolyhedron::from_box(&Point3::origin(), &Vector3::new(7.0, 1e-5, 10.0), &rot)
                .unwrap();
        let hull = ConvexPolyhedron::from_points(foil.vertices()).unwrap();
        assert_eq!(hull.planes().len(), 6);
    }

    #[test]
    fn unbounded_or_empty_half_spaces_are_errors() {
        let open_box: Vec<Plane> = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
        ]
        .iter()
        .map(|n| Plane {
            normal: *n,
            offset: 1.0,
        })
        .collect();
        assert!(ConvexPolyhedron::from_planes(&open_box).is_err());
        let mut empty = open_box.clone();
        empty.push(Plane {
            normal: -Vector3::z(),
            offset: -2.0,
        });
        assert!(ConvexPolyhedron::from_planes(&empty).is_err());
        let mut closed = open_box;
        closed.push(Plane {
            normal: -Vector3::z() * 3.0,
            offset: 3.0,
        });
        let cube = ConvexPolyhedron::from_planes(&closed).unwrap();
        assert_eq!(cube.vertices().len(), 8);
        let nan = [Plane {
            normal: Vector3::new(f64::NAN, 0.0, 0.0),
            offset: 1.0,
        }; 4];
        assert!(matches!(
            ConvexPolyhedron::from_planes(&nan),
            Err(CoreError::InvalidInput { .. })
        ));
    }

    /// 5 000 points on a sphere: a hull of thousands of faces, built from parry's topology
    /// (rebuilding it from its planes is cubic in the face count and would not finish).
    #[test]
    fn detailed_hull_is_built_and_encloses_its_points() {
        let n = 5_000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let pts: Vec<Point3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = golden * i as f64;
                Point3::new(r * a.cos(), r * a.sin(), z)
            })
            .collect();
        let hull = ConvexPolyhedron::from_points(&pts).unwrap();
        assert!(hull.planes().len() > 5_000, "{}", hull.planes().len());
        assert!(pts.iter().all(|p| hull.max_plane_distance(p) <= 1e-9));
        assert!(hull.contains_point(&Point3::new(0.0, 0.0, 0.999)));
        assert!(!hull.contains_point(&Point3::new(0.0, 0.0, 1.001)));
    }

    #[test]
    fn front_faces_of_a_point_beside_a_box() {
        let b = unit_box();
        let x = Point3::new(5.0, 2.0, 10.0);
        let fronts: Vec<_> = b.front_faces(&x).collect();
        assert_eq!(fronts.len(), 2);
        for j in fronts {
            assert!(b.planes()[j].signed_distance(&x) > 0.0);
        }
    }
}
