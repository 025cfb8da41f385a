//! Numeric aliases and tolerances shared by every module. SI units: metres, radians, seconds
//! (the paper's point scenes are unit-agnostic grid units).

/// A position in 3D space.
pub type Point3 = nalgebra::Point3<f64>;
/// A direction or displacement in 3D space.
pub type Vector3 = nalgebra::Vector3<f64>;
/// A rigid-body motion (rotation then translation), named `<to>_from_<from>` in code.
pub type Isometry3 = nalgebra::Isometry3<f64>;
/// A 3×3 rotation matrix (orthonormal, det = +1).
pub type Rotation3 = nalgebra::Rotation3<f64>;

/// Geometric tolerance on plane tests, in the scene's length unit. Values of `T(Ω, x)` within
/// this band of zero count as "on the face" rather than in front of or behind it.
pub const PLANE_EPS: f64 = 1e-9;

/// Largest coordinate magnitude accepted from a caller. Beyond it, sums and products inside
/// the kernels (plane offsets, bounding boxes, GJK) overflow to ±inf; 1e15 m is still far
/// beyond any workcell, and 1e12-sized scenes keep working.
pub const MAX_ABS_COORD: f64 = 1e15;

/// The rule [`is_valid_point`] enforces, for error messages.
pub const POINT_RULE: &str = "must be finite and within ±1e15";

/// Returns true when every coordinate is finite and within ±[`MAX_ABS_COORD`].
#[must_use]
pub fn is_valid_point(p: &Point3) -> bool {
    p.coords
        .iter()
        .all(|c| c.is_finite() && c.abs() <= MAX_ABS_COORD)
}
