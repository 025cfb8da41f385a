//! Round primitives and half-spaces as bounded convex polyhedra.
//!
//! The core's obstacles are polyhedra, so a cylinder, cone or sphere becomes a *circumscribed*
//! polyhedron: it contains the true shape, and a plan that clears it clears the shape. A
//! half-space (a MoveIt plane, a floor) is clipped to a large cube so that it stays bounded.
//! Every shape is given in its own frame: `center` and `rotation` are `world_from_shape`.

use super::polyhedron::{ConvexPolyhedron, Plane};
use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3, Rotation3, Vector3, MAX_ABS_COORD, POINT_RULE};

/// Side facets of the prism (cylinder) or pyramid (cone) that stands in for a round shape.
pub const ROUND_FACETS: usize = 16;
/// Subdivisions of the icosphere that stands in for a sphere (1 → 80 faces).
pub const SPHERE_SUBDIVISIONS: u32 = 1;
/// Half the edge of the cube a half-space is clipped to: 50 m, a 100 m cube centred at the
/// world origin, far beyond any arm's reach and small enough for the plane tolerances.
pub const HALF_SPACE_CLIP_HALF_EXTENT_M: f64 = 50.0;
/// Most facets or subdivisions accepted: beyond this the cubic plane-vertex search is slow.
const MAX_FACETS: usize = 256;
const MAX_SUBDIVISIONS: u32 = 2;

impl ConvexPolyhedron {
    /// A cylinder of `radius` and `height` along its local z axis, centred at `center`, as the
    /// circumscribed prism of `facets` sides (its side planes are tangent to the cylinder).
    pub fn from_cylinder(
        center: &Point3,
        rotation: &Rotation3,
        radius: f64,
        height: f64,
        facets: usize,
    ) -> CoreResult<Self> {
        check_frame(center, rotation)?;
        check_length("radius", radius)?;
        check_length("height", height)?;
        check_facets(facets)?;
        let mut local: Vec<(Vector3, f64)> =
            tangent_directions(facets).map(|u| (u, radius)).collect();
        local.push((Vector3::z(), height / 2.0));
        local.push((-Vector3::z(), height / 2.0));
        Self::from_planes(&placed(center, rotation, &local))
    }

    /// A cone of base `radius` and `height` along its local z axis, as geometric_shapes (MoveIt)
    /// defines it: tip at `+height/2`, base centre at `−height/2`. The stand-in is the pyramid
    /// from the tip over the circumscribed `facets`-gon of the base disc.
    pub fn from_cone(
        center: &Point3,
        rotation: &Rotation3,
        radius: f64,
        height: f64,
        facets: usize,
    ) -> CoreResult<Self> {
        check_frame(center, rotation)?;
        check_length("radius", radius)?;
        check_length("height", height)?;
        check_facets(facets)?;
        // The side plane through the tip and the base tangent line along u: (h·u, r)·x = r·h/2.
        let slant = height.hypot(radius);
        let mut local: Vec<(Vector3, f64)> = tangent_directions(facets)
            .map(|u| {
                (
                    Vector3::new(height * u.x, height * u.y, radius) / slant,
                    radius * height / 2.0 / slant,
                )
            })
            .collect();
        local.push((-Vector3::z(), height / 2.0));
        Self::from_planes(&placed(center, rotation, &local))
    }

    /// A sphere as the circumscribed polyhedron whose faces are tangent to it along the face
    /// normals of an icosphere of `subdivisions` (0 → 20 faces, 1 → 80, 2 → 320).
    pub fn from_sphere(center: &Point3, radius: f64, subdivisions: u32) -> CoreResult<Self> {
        check_frame(center, &Rotation3::identity())?;
        check_length("radius", radius)?;
        if subdivisions > MAX_SUBDIVISIONS {
            return Err(CoreError::invalid(
                "subdivisions",
                subdivisions,
                format!("must be at most {MAX_SUBDIVISIONS}"),
            ));
        }
        let local: Vec<(Vector3, f64)> = icosphere_normals(subdivisions)
            .into_iter()
            .map(|n| (n, radius))
            .collect();
        Self::from_planes(&placed(center, &Rotation3::identity(), &local))
    }

    /// The half-space `{x : normal · x ≤ offset}` clipped to the cube `|x_k| ≤ clip_half_extent`
    /// around the world origin (see [`HALF_SPACE_CLIP_HALF_EXTENT_M`]). A half-space that misses
    /// the cube is an error, not an empty obstacle.
    pub fn from_half_space(
        normal: &Vector3,
        offset: f64,
        clip_half_extent: f64,
    ) -> CoreResult<Self> {
        check_length("clip_half_extent", clip_half_extent)?;
        let n = normal.norm();
        if !n.is_finite() || n < 1e-12 || !offset.is_finite() {
            return Err(CoreError::invalid(
                "half_space",
                (normal, offset),
                "needs a finite non-zero normal and a finite offset",
            ));
        }
        // The cube corner deepest into the half-space: if even it is in front, nothing is solid.
        let deepest = -normal
            .map(f64::signum)
            .component_mul(&Vector3::repeat(clip_half_extent));
        if normal.dot(&deepest) >= offset {
            return Err(CoreError::degenerate(
                "half_space",
                format!(
                    "the half-space {normal:?} · x <= {offset} lies entirely outside the clipping cube |x_k| <= {clip_half_extent} m around the world origin"
                ),
            ));
        }
        let mut planes = vec![Plane {
            normal: *normal,
            offset,
        }];
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut n = Vector3::zeros();
                n[axis] = sign;
                planes.push(Plane {
                    normal: n,
                    offset: clip_half_extent,
                });
            }
        }
        Self::from_planes(&planes)
    }
}

/// Unit outward directions in the xy plane, at the facet midpoints `2π (k + ½) / n`.
fn tangent_directions(facets: usize) -> impl Iterator<Item = Vector3> {
    (0..facets).map(move |k| {
        let a = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / facets as f64;
        Vector3::new(a.cos(), a.sin(), 0.0)
    })
}

/// Local planes `(unit normal, offset from the shape's origin)` moved into the world.
fn placed(center: &Point3, rotation: &Rotation3, local: &[(Vector3, f64)]) -> Vec<Plane> {
    local
        .iter()
        .map(|(n, reach)| {
            let normal = rotation * n;
            Plane {
                normal,
                offset: normal.dot(&center.coords) + reach,
            }
        })
        .collect()
}

/// Outward unit face normals of the icosahedron subdivided `subdivisions` times, its new
/// vertices pushed out onto the unit sphere.
fn icosphere_normals(subdivisions: u32) -> Vec<Vector3> {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let v: Vec<Vector3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vector3::from(*p).normalize())
    .collect();
    let faces: [[usize; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut tris: Vec<[Vector3; 3]> = faces.iter().map(|f| [v[f[0]], v[f[1]], v[f[2]]]).collect();
    for _ in 0..subdivisions {
        tris = tris
            .iter()
            .flat_map(|[a, b, c]| {
                let (ab, bc, ca) = (
                    (a + b).normalize(),
                    (b + c).normalize(),
                    (c + a).normalize(),
                );
                [[*a, ab, ca], [ab, *b, bc], [ca, bc, *c], [ab, bc, ca]]
            })
            .collect();
    }
    tris.iter()
        .map(|[a, b, c]| {
            let n = (b - a).cross(&(c - a)).normalize();
            if n.dot(&(a + b + c)) < 0.0 {
                -n
            } else {
                n
            }
        })
        .collect()
}

fn check_frame(center: &Point3, rotation: &Rotation3) -> CoreResult<()> {
    if !is_valid_point(center) {
        return Err(CoreError::invalid("center", center, POINT_RULE));
    }
    if rotation.matrix().iter().any(|v| !v.is_finite()) {
        return Err(CoreError::invalid("rotation", rotation, "must be finite"));
    }
    Ok(())
}

fn check_length(field: &str, value: f64) -> CoreResult<()> {
    if value.is_finite() && value > 0.0 && value <= MAX_ABS_COORD {
        Ok(())
    } else {
        Err(CoreError::invalid(
            field,
            value,
            "must be finite, > 0 and <= 1e15",
        ))
    }
}

fn check_facets(facets: usize) -> CoreResult<()> {
    if (3..=MAX_FACETS).contains(&facets) {
        Ok(())
    } else {
        Err(CoreError::invalid(
            "facets",
            facets,
            format!("must be in [3, {MAX_FACETS}]"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense samples of the surface of a unit-radius, unit-height round shape in its frame.
    fn samples(n: usize) -> impl Iterator<Item = (f64, f64)> {
        (0..n).flat_map(move |i| {
            (0..n).map(move |j| (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64))
        })
    }

    fn tilted() -> (Point3, Rotation3) {
        (
            Point3::new(0.3, -1.2, 0.8),
            Rotation3::from_euler_angles(0.4, -0.7, 1.1),
        )
    }

    #[test]
    fn cylinder_prism_contains_the_cylinder_and_stays_close() {
        let (c, r) = tilted();
        let (radius, height) = (0.2, 0.5);
        let p = ConvexPolyhedron::from_cylinder(&c, &r, radius, height, 16).unwrap();
        assert_eq!(p.planes().len(), 18);
        for (s, t) in samples(40) {
            let a = 2.0 * std::f64::consts::PI * s;
            let local = Vector3::new(radius * a.cos(), radius * a.sin(), height * (t - 0.5));
            let x = c + r * local;
            assert!(p.max_plane_distance(&x) <= 1e-12, "{x:?} outside");
        }
        let circumradius = radius / (std::f64::consts::PI / 16.0).cos();
        for v in p.vertices() {
            let local = r.inverse() * (v - c);
            assert!((local.xy().norm() - circumradius).abs() < 1e-9);
            assert!((local.z.abs() - height / 2.0).abs() < 1e-9);
        }
    }

    #[test]
    fn cone_pyramid_contains_the_cone_with_tip_up() {
        let (c, r) = tilted();
        let (radius, height) = (0.3, 0.6);
        let p = ConvexPolyhedron::from_cone(&c, &r, radius, height, 12).unwrap();
        assert_eq!(p.planes().len(), 13);
        assert_eq!(p.vertices().len(), 13);
        for (s, t) in samples(40) {
            let a = 2.0 * std::f64::consts::PI * s;
            // Height t up the cone: radius shrinks linearly to 0 at the tip.
            let local = Vector3::new(
                radius * (1.0 - t) * a.cos(),
                radius * (1.0 - t) * a.sin(),
                height * (t - 0.5),
            );
            assert!(p.max_plane_distance(&(c + r * local)) <= 1e-12);
        }
        let tip = c + r * Vector3::new(0.0, 0.0, height / 2.0);
        assert!(p.vertices().iter().any(|v| (v - tip).norm() < 1e-9));
        assert!(!p.contains_point(&(c + r * Vector3::new(0.0, 0.0, height / 2.0 + 1e-6))));
    }

    #[test]
    fn sphere_polyhedron_contains_the_sphere() {
        let c = Point3::new(1.0, 2.0, -3.0);
        for (subdivisions, faces) in [(0, 20), (1, 80), (2, 320)] {
            let p = ConvexPolyhedron::from_sphere(&c, 0.5, subdivisions).unwrap();
            assert_eq!(p.planes().len(), faces);
            for (s, t) in samples(30) {
                let (a, b) = (2.0 * std::f64::consts::PI * s, std::f64::consts::PI * t);
                let d = Vector3::new(b.sin() * a.cos(), b.sin() * a.sin(), b.cos());
                assert!(p.max_plane_distance(&(c + d * 0.5)) <= 1e-12);
            }
            for plane in p.planes() {
                assert!((plane.signed_distance(&c) + 0.5).abs() < 1e-12, "tangent");
            }
        }
    }

    #[test]
    fn floor_is_a_clipped_half_space() {
        let floor =
            ConvexPolyhedron::from_half_space(&Vector3::new(0.0, 0.0, 2.0), 0.0, 50.0).unwrap();
        assert!(floor.contains_point(&Point3::new(3.0, -4.0, -0.01)));
        assert!(!floor.contains_point(&Point3::new(3.0, -4.0, 0.01)));
        let (lo, hi) = floor.aabb();
        assert_eq!(
            (lo, hi),
            (
                Point3::new(-50.0, -50.0, -50.0),
                Point3::new(50.0, 50.0, 0.0)
            )
        );
        let tilted =
            ConvexPolyhedron::from_half_space(&Vector3::new(1.0, 1.0, 1.0), 0.5, 50.0).unwrap();
        assert_eq!(tilted.planes().len(), 7);
        assert!(matches!(
            ConvexPolyhedron::from_half_space(&Vector3::z(), -60.0, 50.0),
            Err(CoreError::DegenerateGeometry { .. })
        ));
    }

    #[test]
    fn bad_arguments_name_the_argument() {
        let (c, r) = tilted();
        let field = |e: CoreError| match e {
            CoreError::InvalidInput { field, .. } => field,
            other => panic!("{other:?}"),
        };
        let e = ConvexPolyhedron::from_cylinder(&c, &r, 0.0, 1.0, 16).unwrap_err();
        assert_eq!(field(e), "radius");
        let e = ConvexPolyhedron::from_cone(&c, &r, 1.0, f64::NAN, 16).unwrap_err();
        assert_eq!(field(e), "height");
        let e = ConvexPolyhedron::from_cylinder(&c, &r, 1.0, 1.0, 2).unwrap_err();
        assert_eq!(field(e), "facets");
        let e =
            ConvexPolyhedron::from_sphere(&Point3::new(f64::NAN, 0.0, 0.0), 1.0, 1).unwrap_err();
        assert_eq!(field(e), "center");
        let e = ConvexPolyhedron::from_half_space(&Vector3::zeros(), 1.0, 50.0).unwrap_err();
        assert_eq!(field(e), "half_space");
    }
}
