//! Approximate convex decomposition of a triangle mesh (parry's VHACD), for non-convex meshes
//! whose convex hull would fill too much space (a shelf, a bowl).

use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};

use super::polyhedron::ConvexPolyhedron;
use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3, POINT_RULE};

/// Voxels along the mesh's longest axis by default (parry's own default).
pub const VHACD_RESOLUTION: u32 = 64;
const MAX_RESOLUTION: u32 = 256;

/// Convex pieces whose union approximates the mesh `vertices` `(V, 3)` with `triangles`
/// (vertex indices). Each piece is the hull of the mesh's triangles clipped to one voxel part,
/// so the pieces keep the mesh's surface rather than the voxels' staircase.
pub fn convex_decomposition(
    vertices: &[Point3],
    triangles: &[[u32; 3]],
    resolution: u32,
) -> CoreResult<Vec<ConvexPolyhedron>> {
    if let Some(i) = vertices.iter().position(|p| !is_valid_point(p)) {
        return Err(CoreError::invalid(
            format!("vertices[{i}]"),
            vertices[i],
            POINT_RULE,
        ));
    }
    if triangles.is_empty() {
        return Err(CoreError::degenerate(
            "triangles",
            "the mesh has no triangles",
        ));
    }
    if let Some(i) = triangles
        .iter()
        .position(|t| t.iter().any(|&k| k as usize >= vertices.len()))
    {
        return Err(CoreError::invalid(
            format!("triangles[{i}]"),
            triangles[i],
            format!("vertex indices must be < {}", vertices.len()),
        ));
    }
    if !(2..=MAX_RESOLUTION).contains(&resolution) {
        return Err(CoreError::invalid(
            "resolution",
            resolution,
            format!("must be in [2, {MAX_RESOLUTION}]"),
        ));
    }
    // VHACD voxelises the bounds; a mesh that spans no volume has no voxels to split.
    ConvexPolyhedron::from_points(vertices)?;
    let params = VHACDParameters {
        resolution,
        ..VHACDParameters::default()
    };
    // VHACD asserts on some inputs it cannot voxelise (degenerate triangles, ...): a caller's
    // mesh must give an error, not a panic.
    let pieces = std::panic::catch_unwind(|| {
        VHACD::decompose(&params, vertices, triangles, true)
            .compute_exact_convex_hulls(vertices, triangles)
    })
    .map_err(|_| {
        CoreError::degenerate(
            "triangles",
            "parry's VHACD could not decompose this mesh (degenerate or self-intersecting triangles?)",
        )
    })?;
    let mut out = Vec::with_capacity(pieces.len());
    for (k, (points, _)) in pieces.iter().enumerate() {
        // A piece may hold a sliver of one triangle only; the hull of such a flat set is no
        // solid, and the neighbouring pieces cover its surface.
        match ConvexPolyhedron::from_points(points) {
            Ok(p) => out.push(p),
            Err(CoreError::DegenerateGeometry { .. }) if pieces.len() > 1 => {}
            Err(e) => return Err(prefix(e, k)),
        }
    }
    if out.is_empty() {
        return Err(CoreError::degenerate(
            "triangles",
            "the convex decomposition produced no solid piece",
        ));
    }
    Ok(out)
}

fn prefix(e: CoreError, piece: usize) -> CoreError {
    match e {
        CoreError::DegenerateGeometry { field, reason } => CoreError::DegenerateGeometry {
            field: format!("decomposition piece {piece}: {field}"),
            reason,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L-shaped prism (two 1×1 blocks beside one another plus one on top of the first), a
    /// closed, consistently wound mesh: its hull would fill the empty corner.
    fn l_shape() -> (Vec<Point3>, Vec<[u32; 3]>) {
        // Outline in the xz plane, extruded along y from 0 to 1.
        let outline = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let mut v = Vec::new();
        for y in [0.0, 1.0] {
            for (x, z) in outline {
                v.push(Point3::new(x, y, z));
            }
        }
        let n = outline.len() as u32;
        let mut t = Vec::new();
        // Caps: the L split into two convex quads (0,1,2,3) and (0,3,4,5), fanned.
        for quad in [[0, 1, 2, 3], [0, 3, 4, 5]] {
            t.push([quad[0], quad[2], quad[1]]);
            t.push([quad[0], quad[3], quad[2]]);
            t.push([quad[0] + n, quad[1] + n, quad[2] + n]);
            t.push([quad[0] + n, quad[2] + n, quad[3] + n]);
        }
        for i in 0..n {
            let j = (i + 1) % n;
            t.push([i, j, j + n]);
            t.push([i, j + n, i + n]);
        }
        (v, t)
    }

    #[test]
    fn an_l_shape_splits_and_leaves_its_corner_free() {
        let (v, t) = l_shape();
        let hull = ConvexPolyhedron::from_points(&v).unwrap();
        let corner = Point3::new(1.3, 0.5, 1.3);
        assert!(hull.contains_point(&corner), "the hull fills the corner");
        let pieces = convex_decomposition(&v, &t, 32).unwrap();
        assert!(pieces.len() >= 2, "{} pieces", pieces.len());
        assert!(pieces.iter().all(|p| !p.contains_point(&corner)));
        // Every vertex of the mesh lies in (or on) some piece, and the solid's inside is covered.
        for x in v.iter().copied().chain([
            Point3::new(0.5, 0.5, 0.5),
            Point3::new(1.5, 0.5, 0.5),
            Point3::new(0.5, 0.5, 1.5),
        ]) {
            let d = pieces
                .iter()
                .map(|p| p.max_plane_distance(&x))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.05, "{x:?} is {d} outside every piece");
        }
    }

    #[test]
    fn bad_meshes_are_errors() {
        let (v, t) = l_shape();
        assert!(matches!(
            convex_decomposition(&v, &[], 32),
            Err(CoreError::DegenerateGeometry { .. })
        ));
        assert!(matches!(
            convex_decomposition(&v, &[[0, 1, 99]], 32),
            Err(CoreError::InvalidInput { field, .. }) if field == "triangles[0]"
        ));
        assert!(matches!(
            convex_decomposition(&v, &t, 0),
            Err(CoreError::InvalidInput { field, .. }) if field == "resolution"
        ));
        let flat: Vec<Point3> = v.iter().map(|p| Point3::new(p.x, 0.0, p.z)).collect();
        assert!(convex_decomposition(&flat, &t, 32).is_err());
    }
}
