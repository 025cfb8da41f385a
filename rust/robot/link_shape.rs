//! One convex collision shape of a link: a URDF primitive or the convex hull of a mesh.
//!
//! A shape keeps the data it was defined by (serialised, compared) next to the parry shape
//! the queries run on (rebuilt from that data when deserialised).

use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, SupportMap};
use serde::{Deserialize, Serialize};

use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3, Vector3};

/// What a [`LinkShape`] is, in its own frame (m). Cylinders and capsules run along z, as in
/// URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ShapeSpec {
    /// An axis-aligned box centred on the origin.
    Box { half_extents: [f64; 3] },
    /// A sphere centred on the origin.
    Sphere { radius: f64 },
    /// A cylinder along z, centred on the origin.
    Cylinder { radius: f64, half_length: f64 },
    /// A capsule along z (segment of `2 half_length` swept by `radius`), centred.
    Capsule { radius: f64, half_length: f64 },
    /// The convex hull of these points (already the hull's vertices after construction).
    Hull { points: Vec<[f64; 3]> },
}

#[derive(Debug, Clone)]
enum Parry {
    Box(Cuboid),
    Sphere(Ball),
    Cylinder(Cylinder),
    Capsule(Capsule),
    /// The hull as its edge graph, for support points by hill climbing.
    Hull(super::support_map_hull::ClimbingHull),
}

/// A convex shape in its own frame, ready for GJK/EPA.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "ShapeSpec", into = "ShapeSpec")]
pub struct LinkShape {
    spec: ShapeSpec,
    parry: Parry,
    /// Vertices of boxes and hulls, in the shape frame (empty for round shapes).
    vertices: Vec<Point3>,
    /// Radius of a ball about the shape origin that contains the shape.
    radius: f64,
}

impl PartialEq for LinkShape {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
    }
}

impl From<LinkShape> for ShapeSpec {
    fn from(s: LinkShape) -> Self {
        s.spec
    }
}

impl TryFrom<ShapeSpec> for LinkShape {
    type Error = CoreError;
    fn try_from(spec: ShapeSpec) -> CoreResult<Self> {
        LinkShape::new(spec, "shape")
    }
}

fn positive(element: &str, what: &str, v: f64) -> CoreResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CoreError::degenerate(
            element,
            format!("{what} must be finite and > 0, got {v}"),
        ))
    }
}

impl LinkShape {
    /// Builds the shape; `element` names it in errors. Zero or non-finite sizes, and hulls
    /// of flat or too-thin point sets, are errors (never a shape thinner than the input).
    pub fn new(spec: ShapeSpec, element: &str) -> CoreResult<Self> {
        let (parry, vertices, spec) = match spec {
            ShapeSpec::Box { half_extents } => {
                for (axis, h) in ["x", "y", "z"].iter().zip(half_extents) {
                    positive(element, &format!("box size {axis}"), h)?;
                }
                let [x, y, z] = half_extents;
                let corners = (0..8)
                    .map(|i| {
                        let s = |bit: usize, h: f64| if i & bit == 0 { -h } else { h };
                        Point3::new(s(1, x), s(2, y), s(4, z))
                    })
                    .collect();
                let spec = ShapeSpec::Box { half_extents };
                (
                    Parry::Box(Cuboid::new(Vector3::new(x, y, z))),
                    corners,
                    spec,
                )
            }
            ShapeSpec::Sphere { radius } => {
                positive(element, "sphere radius", radius)?;
                (Parry::Sphere(Ball::new(radius)), Vec::new(), spec)
            }
            ShapeSpec::Cylinder {
                radius,
                half_length,
            } => {
                positive(element, "cylinder radius", radius)?;
                positive(element, "cylinder length", half_length)?;
                // parry's cylinder runs along y; the frame rotation is applied by the caller
                // through `Self::parry_frame_fix`.
                (
                    Parry::Cylinder(Cylinder::new(half_length, radius)),
                    Vec::new(),
                    spec,
                )
            }
            ShapeSpec::Capsule {
                radius,
                half_length,
            } => {
                positive(element, "capsule radius", radius)?;
                if !(half_length.is_finite() && half_length >= 0.0) {
                    return Err(CoreError::degenerate(
                        element,
                        format!("capsule length must be finite and >= 0, got {half_length}"),
                    ));
                }
                (
                    Parry::Capsule(Capsule::new_z(half_length, radius)),
                    Vec::new(),
                    spec,
                )
            }
            ShapeSpec::Hull { points } => {
                let pts: Vec<Point3> = points.iter().map(|p| Point3::from(*p)).collect();
                let hull = super::convex_hull::solid_hull(&pts, element)?;
                let vertices = hull.points().to_vec();
                let spec = ShapeSpec::Hull {
                    points: vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
                };
                let climbing = super::support_map_hull::ClimbingHull::of(&hull);
                (Parry::Hull(climbing), vertices, spec)
            }
        };
        let mut shape = LinkShape {
            spec,
            parry,
            vertices,
            radius: 0.0,
        };
        let (pts, rounding) = shape.bounding_points();
        shape.radius = pts.iter().map(|p| p.coords.norm()).fold(0.0, f64::max) + rounding;
        Ok(shape)
    }

    /// Radius (m) of a ball about the shape origin that contains the shape.
    #[must_use]
    pub fn radius_about_origin(&self) -> f64 {
        self.radius
    }

    /// The defining data.
    #[must_use]
    pub fn spec(&self) -> &ShapeSpec {
        &self.spec
    }

    /// The shape for parry's support-map queries (GJK/EPA), in the parry frame: equal to the
    /// shape frame except for cylinders, whose parry frame is [`Self::shape_from_parry`].
    #[must_use]
    pub fn support_map(&self) -> &dyn SupportMap {
        match &self.parry {
            Parry::Box(s) => s,
            Parry::Sphere(s) => s,
            Parry::Cylinder(s) => s,
            Parry::Capsule(s) => s,
            // The scan over hundreds of vertices would dominate GJK; same maximum.
            Parry::Hull(climbing) => climbing,
        }
    }

    /// `shape_from_parry`: identity except for cylinders (parry's run along y, URDF's
    /// along z: a quarter turn about x).
    #[must_use]
    pub fn shape_from_parry(&self) -> crate::math::Isometry3 {
        match self.parry {
            Parry::Cylinder(_) => {
                crate::math::Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
            }
            _ => crate::math::Isometry3::identity(),
        }
    }

    /// A triangle mesh of the shape's surface in the shape frame, for drawing (round shapes
    /// as parry discretises them, a hull as its facets).
    #[must_use]
    pub fn surface_mesh(&self) -> (Vec<Point3>, Vec<[u32; 3]>) {
        match &self.parry {
            Parry::Box(s) => s.to_trimesh(),
            Parry::Sphere(s) => s.to_trimesh(12, 8),
            Parry::Cylinder(s) => {
                let (v, t) = s.to_trimesh(24);
                let w = self.shape_from_parry();
                (v.iter().map(|p| w * p).collect(), t)
            }
            Parry::Capsule(s) => s.to_trimesh(16, 6),
            Parry::Hull(_) => {
                parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&self.vertices)
                    .map_or_else(|| (Vec::new(), Vec::new()), |h| h.to_trimesh())
            }
        }
    }

    /// Points whose convex hull, grown by [`Self::rounding`], contains the shape (shape
    /// frame). Used to fit conservative bounds.
    #[must_use]
    pub fn bounding_points(&self) -> (Vec<Point3>, f64) {
        match &self.spec {
            ShapeSpec::Sphere { radius } => (vec![Point3::origin()], *radius),
            ShapeSpec::Capsule {
                radius,
                half_length,
            } => (
                vec![
                    Point3::new(0.0, 0.0, -half_length),
                    Point3::new(0.0, 0.0, *half_length),
                ],
                *radius,
            ),
            // A cylinder is inside the capsule of its axis and radius, but that overshoots
            // by the radius at each end; the 16-gon prism scaled by 1/cos(π/16) contains it
            // exactly.
            ShapeSpec::Cylinder {
                radius,
                half_length,
            } => {
                let n = 16;
                let r = radius / (std::f64::consts::PI / f64::from(n)).cos();
                let mut pts = Vec::with_capacity(2 * n as usize);
                for k in 0..n {
                    let a = 2.0 * std::f64::consts::PI * f64::from(k) / f64::from(n);
                    for z in [-half_length, *half_length] {
                        pts.push(Point3::new(r * a.cos(), r * a.sin(), z));
                    }
                }
                (pts, 0.0)
            }
            _ => (self.vertices.clone(), 0.0),
        }
    }
}

/// Checks a point list from a caller is usable.
pub(crate) fn check_points(element: &str, pts: &[Point3]) -> CoreResult<()> {
    match pts.iter().position(|p| !is_valid_point(p)) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            format!("{element}.points[{i}]"),
            pts[i],
            crate::math::POINT_RULE,
        )),
    }
}
