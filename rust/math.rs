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

/// A rigid motion as a row-major rotation matrix and a translation: what code that moves many
/// points by one pose multiplies (9 products a point, against nalgebra's quaternion's ~18).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMatrix {
    /// Rotation, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Translation.
    pub translation: [f64; 3],
}

impl RigidMatrix {
    /// The identity motion.
    pub const IDENTITY: Self = Self {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// `iso` as a matrix.
    #[must_use]
    pub fn of(iso: &Isometry3) -> Self {
        let m = iso.rotation.to_rotation_matrix();
        let m = m.matrix();
        Self {
            rotation: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
            translation: [iso.translation.x, iso.translation.y, iso.translation.z],
        }
    }

    /// `self⁻¹ · other`: `other` seen from this motion's frame (`a_from_b` from
    /// `world_from_a` and `world_from_b`).
    #[must_use]
    pub fn inverse_times(&self, other: &Self) -> Self {
        let (r, t) = (&self.rotation, &self.translation);
        let d: [f64; 3] = std::array::from_fn(|i| other.translation[i] - t[i]);
        // Rᵀ·R' and Rᵀ·(t' − t).
        Self {
            rotation: std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| r[k][i] * other.rotation[k][j]).sum())
            }),
            translation: std::array::from_fn(|i| (0..3).map(|k| r[k][i] * d[k]).sum()),
        }
    }

    /// The point `(x, y, z)` moved.
    #[must_use]
    #[inline]
    pub fn apply(&self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        let (m, t) = (&self.rotation, &self.translation);
        std::array::from_fn(|r| m[r][0] * x + m[r][1] * y + m[r][2] * z + t[r])
    }
}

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
