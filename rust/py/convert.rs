//! numpy ⇄ core conversions. Shapes are checked here and named in the error.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::{invalid, PyCoreResult};
use crate::math::Point3;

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
