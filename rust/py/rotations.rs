//! Bindings for rotations: roll-pitch-yaw and quaternions as the core defines them (the URDF
//! reader's `rpy`, nalgebra's), so Python has one definition and no scipy at import.
//!
//! rpy is extrinsic x-y-z in radians, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`; quaternions are
//! `quat_xyzw`. Rotation matrices are `(3, 3)` float64.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::{invalid, PyCoreResult};

fn vector_from<const N: usize>(
    name: &str,
    a: &PyReadonlyArray1<'_, f64>,
) -> PyCoreResult<[f64; N]> {
    let v = a.as_array();
    if v.len() != N {
        return Err(invalid(name, v.shape(), &format!("must have shape ({N},)")));
    }
    let out: [f64; N] = std::array::from_fn(|i| v[i]);
    if out.iter().all(|x| x.is_finite()) {
        Ok(out)
    } else {
        Err(invalid(name, out, "must be finite"))
    }
}

fn matrix_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Matrix3<f64>> {
    let v = a.as_array();
    if v.shape() != [3, 3] {
        return Err(invalid(name, v.shape(), "must have shape (3, 3)"));
    }
    let m = Matrix3::from_fn(|r, c| v[[r, c]]);
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(invalid(name, m.as_slice(), "must be finite"))
    }
}

fn matrix_to<'py>(py: Python<'py>, m: &Matrix3<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((3, 3), |(r, c)| m[(r, c)]).into_pyarray(py)
}

/// The rotation matrix of roll-pitch-yaw `rpy` (rad, extrinsic x-y-z).
#[pyfunction]
fn rotation_from_rpy<'py>(
    py: Python<'py>,
    rpy: PyReadonlyArray1<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let [r, p, y] = vector_from::<3>("rpy", &rpy)?;
    Ok(matrix_to(
        py,
        Rotation3::from_euler_angles(r, p, y).matrix(),
    ))
}

/// Roll-pitch-yaw (rad, extrinsic x-y-z; pitch in [-π/2, π/2]) of the rotation nearest
/// `rotation` (a matrix checked orthonormal by the caller, re-orthonormalised here).
#[pyfunction]
fn rpy_from_rotation<'py>(
    py: Python<'py>,
    rotation: PyReadonlyArray2<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray1<f64>>> {
    let m = matrix_from("rotation", &rotation)?;
    let rot = Rotation3::from_matrix_eps(&m, 1e-15, 100, Rotation3::identity());
    let (r, p, y) = rot.euler_angles();
    Ok(PyArray1::from_slice(py, &[r, p, y]))
}

/// The rotation matrix of quaternion `quat_xyzw` (normalised here; not zero).
#[pyfunction]
fn rotation_from_quat_xyzw<'py>(
    py: Python<'py>,
    quat_xyzw: PyReadonlyArray1<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let [x, y, z, w] = vector_from::<4>("quat_xyzw", &quat_xyzw)?;
    let q = Quaternion::new(w, x, y, z);
    if q.norm() < 1e-12 {
        return Err(invalid("quat_xyzw", [x, y, z, w], "must not be zero"));
    }
    let m = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
    Ok(matrix_to(py, m.matrix()))
}

/// The unit quaternion `quat_xyzw` (w ≥ 0) of roll-pitch-yaw `rpy` (rad, extrinsic x-y-z).
#[pyfunction]
fn quat_xyzw_from_rpy<'py>(
    py: Python<'py>,
    rpy: PyReadonlyArray1<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray1<f64>>> {
    let [r, p, y] = vector_from::<3>("rpy", &rpy)?;
    let q = UnitQuaternion::from_euler_angles(r, p, y);
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    Ok(PyArray1::from_slice(
        py,
        &[s * q.i, s * q.j, s * q.k, s * q.w],
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rotation_from_rpy, m)?)?;
    m.add_function(wrap_pyfunction!(rpy_from_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_from_quat_xyzw, m)?)?;
    m.add_function(wrap_pyfunction!(quat_xyzw_from_rpy, m)?)?;
    Ok(())
}
