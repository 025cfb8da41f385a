//! numpy ⇄ core conversions. Shapes are checked here and named in the error.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::{invalid, PyCoreResult};
use crate::kinematics::{isometry_from_matrix, JointVector, DOF};
use crate::math::Point3;
use crate::plan::Endpoint;

/// `(N, 3)` float64 → points; every coordinate must be finite.
pub(crate) fn points_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Vec<Point3>> {
    let view = a.as_array();
    if view.ncols() != 3 {
        return Err(invalid(name, view.shape(), "must have shape (N, 3)"));
    }
    let mut out = Vec::with_capacity(view.nrows());
    for (i, row) in view.rows().into_iter().enumerate() {
        let p = Point3::new(row[0], row[1], row[2]);
        if !crate::math::is_valid_point(&p) {
            return Err(invalid(
                &format!("{name}[{i}]"),
                [row[0], row[1], row[2]],
                crate::math::POINT_RULE,
            ));
        }
        out.push(p);
    }
    Ok(out)
}

/// `(3,)` float64 → a finite point.
pub(crate) fn point_from(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyCoreResult<Point3> {
    let view = a.as_array();
    if view.len() != 3 {
        return Err(invalid(name, view.shape(), "must have shape (3,)"));
    }
    let p = Point3::new(view[0], view[1], view[2]);
    if !crate::math::is_valid_point(&p) {
        return Err(invalid(
            name,
            [view[0], view[1], view[2]],
            crate::math::POINT_RULE,
        ));
    }
    Ok(p)
}

/// Points → `(N, 3)` float64.
pub(crate) fn points_to<'py>(py: Python<'py>, points: &[Point3]) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((points.len(), 3));
    for (i, p) in points.iter().enumerate() {
        for k in 0..3 {
            a[[i, k]] = p[k];
        }
    }
    PyArray2::from_owned_array(py, a)
}

/// A vector → `(N,)` float64.
pub(crate) fn vec_to<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

/// `(N, 6)` float64 → joint vectors; every angle must be finite.
pub(crate) fn joints_from(
    name: &str,
    a: &PyReadonlyArray2<'_, f64>,
) -> PyCoreResult<Vec<JointVector>> {
    let v = a.as_array();
    if v.ncols() != DOF {
        return Err(invalid(name, v.shape(), "must have shape (N, 6)"));
    }
    let mut out = Vec::with_capacity(v.nrows());
    for (i, row) in v.rows().into_iter().enumerate() {
        let q: JointVector = std::array::from_fn(|k| row[k]);
        if !q.iter().all(|x| x.is_finite()) {
            return Err(invalid(&format!("{name}[{i}]"), q, "must be finite"));
        }
        out.push(q);
    }
    Ok(out)
}

/// Joint vectors → `(N, 6)` float64.
pub(crate) fn joints_to<'py>(py: Python<'py>, qs: &[JointVector]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = qs.iter().flatten().copied().collect();
    let a =
        Array2::from_shape_vec((qs.len(), DOF), flat).unwrap_or_else(|_| Array2::zeros((0, DOF)));
    PyArray2::from_owned_array(py, a)
}

/// A `(1, 6)` joint vector or a `(4, 4)` `world_from_flange` pose.
pub(crate) fn endpoint_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Endpoint> {
    let v = a.as_array();
    match v.shape() {
        [1, 6] => Ok(Endpoint::Joints(std::array::from_fn(|i| v[[0, i]]))),
        [4, 4] => {
            let m = nalgebra::Matrix4::from_fn(|r, c| v[[r, c]]);
            Ok(Endpoint::Pose(isometry_from_matrix(name, &m)?))
        }
        s => Err(invalid(
            name,
            s,
            "must be a (1, 6) joint vector or a (4, 4) pose",
        )),
    }
}
