//! Bindings for shape construction: the core builds every obstacle polyhedron, Python only
//! keeps the result as its face planes `(F, 4)`, rows `[nx, ny, nz, d]` meaning `n · x ≤ d`.

use nalgebra::Matrix4;
use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::convert::{point_from, points_from, points_to};
use super::errors::{invalid, PyCoreResult};
use crate::geometry::{
    convex_decomposition, ConvexPolyhedron, HALF_SPACE_CLIP_HALF_EXTENT_M, ROUND_FACETS,
    SPHERE_SUBDIVISIONS, VHACD_RESOLUTION,
};
use crate::kinematics::isometry_from_matrix;
use crate::math::{Point3, Rotation3, Vector3};

/// `(F, 4)` face planes of a polyhedron.
fn half_spaces_to<'py>(py: Python<'py>, poly: &ConvexPolyhedron) -> Bound<'py, PyArray2<f64>> {
    let planes = poly.planes();
    let mut a = Array2::<f64>::zeros((planes.len(), 4));
    for (i, p) in planes.iter().enumerate() {
        a[[i, 0]] = p.normal.x;
        a[[i, 1]] = p.normal.y;
        a[[i, 2]] = p.normal.z;
        a[[i, 3]] = p.offset;
    }
    PyArray2::from_owned_array(py, a)
}

/// A `(4, 4)` rigid pose → centre and rotation.
fn frame_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<(Point3, Rotation3)> {
    let v = a.as_array();
    if v.shape() != [4, 4] {
        return Err(invalid(name, v.shape(), "must have shape (4, 4)"));
    }
    let m = Matrix4::from_fn(|r, c| v[[r, c]]);
    let iso = isometry_from_matrix(name, &m)?;
    Ok((
        Point3::from(iso.translation.vector),
        iso.rotation.to_rotation_matrix(),
    ))
}

/// An oriented box of full edge lengths `size` (3,) in the frame `world_from_box` (4, 4).
#[pyfunction]
fn box_half_spaces<'py>(
    py: Python<'py>,
    world_from_box: PyReadonlyArray2<'py, f64>,
    size: PyReadonlyArray1<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let (center, rotation) = frame_from("world_from_box", &world_from_box)?;
    let s = size.as_array();
    if s.len() != 3 {
        return Err(invalid("size", s.shape(), "must have shape (3,)"));
    }
    let size = Vector3::new(s[0], s[1], s[2]);
    let poly = ConvexPolyhedron::from_box(&center, &size, &rotation)?;
    Ok(half_spaces_to(py, &poly))
}

/// The convex hull of `points` (N, 3), N ≥ 4, spanning a volume.
#[pyfunction]
fn hull_half_spaces<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let pts = points_from("vertices", &points)?;
    let poly = py.detach(|| ConvexPolyhedron::from_points(&pts))?;
    Ok(half_spaces_to(py, &poly))
}

/// The circumscribed prism of a cylinder along the local z axis of `world_from_cylinder`.
#[pyfunction]
#[pyo3(signature = (world_from_cylinder, radius, height, facets=ROUND_FACETS))]
fn cylinder_half_spaces<'py>(
    py: Python<'py>,
    world_from_cylinder: PyReadonlyArray2<'py, f64>,
    radius: f64,
    height: f64,
    facets: usize,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let (c, r) = frame_from("world_from_cylinder", &world_from_cylinder)?;
    let poly = ConvexPolyhedron::from_cylinder(&c, &r, radius, height, facets)?;
    Ok(half_spaces_to(py, &poly))
}

/// The circumscribed pyramid of a cone (tip at local `+height/2`) in `world_from_cone`.
#[pyfunction]
#[pyo3(signature = (world_from_cone, radius, height, facets=ROUND_FACETS))]
fn cone_half_spaces<'py>(
    py: Python<'py>,
    world_from_cone: PyReadonlyArray2<'py, f64>,
    radius: f64,
    height: f64,
    facets: usize,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let (c, r) = frame_from("world_from_cone", &world_from_cone)?;
    let poly = ConvexPolyhedron::from_cone(&c, &r, radius, height, facets)?;
    Ok(half_spaces_to(py, &poly))
}

/// The circumscribed icosphere polyhedron of a sphere.
#[pyfunction]
#[pyo3(signature = (center, radius, subdivisions=SPHERE_SUBDIVISIONS))]
fn sphere_half_spaces<'py>(
    py: Python<'py>,
    center: PyReadonlyArray1<'py, f64>,
    radius: f64,
    subdivisions: u32,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let c = point_from("center", &center)?;
    let poly = ConvexPolyhedron::from_sphere(&c, radius, subdivisions)?;
    Ok(half_spaces_to(py, &poly))
}

/// The half-space `normal · x ≤ offset` clipped to the cube `|x_k| ≤ clip_half_extent`.
#[pyfunction]
#[pyo3(signature = (normal, offset, clip_half_extent=HALF_SPACE_CLIP_HALF_EXTENT_M))]
fn half_space_half_spaces<'py>(
    py: Python<'py>,
    normal: PyReadonlyArray1<'py, f64>,
    offset: f64,
    clip_half_extent: f64,
) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
    let n = normal.as_array();
    if n.len() != 3 {
        return Err(invalid("normal", n.shape(), "must have shape (3,)"));
    }
    let poly = ConvexPolyhedron::from_half_space(
        &Vector3::new(n[0], n[1], n[2]),
        offset,
        clip_half_extent,
    )?;
    Ok(half_spaces_to(py, &poly))
}

/// Convex pieces of the mesh `vertices` (V, 3), `triangles` (T, 3), by VHACD: the vertices
/// `(P, 3)` of each piece, to be built as hulls like any other point set.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, resolution=VHACD_RESOLUTION))]
fn convex_decomposition_vertices<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    triangles: PyReadonlyArray2<'py, i64>,
    resolution: u32,
) -> PyCoreResult<Vec<Bound<'py, PyArray2<f64>>>> {
    let pts = points_from("vertices", &vertices)?;
    let t = triangles.as_array();
    if t.ncols() != 3 {
        return Err(invalid("triangles", t.shape(), "must have shape (T, 3)"));
    }
    let mut tris = Vec::with_capacity(t.nrows());
    for (i, row) in t.rows().into_iter().enumerate() {
        let ids: Option<Vec<u32>> = row.iter().map(|&k| u32::try_from(k).ok()).collect();
        match ids {
            Some(ids) => tris.push([ids[0], ids[1], ids[2]]),
            None => {
                return Err(invalid(
                    &format!("triangles[{i}]"),
                    row.to_vec(),
                    "vertex indices must be >= 0",
                ))
            }
        }
    }
    let pieces = py.detach(|| convex_decomposition(&pts, &tris, resolution))?;
    Ok(pieces.iter().map(|p| points_to(py, p.vertices())).collect())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ROUND_FACETS", ROUND_FACETS)?;
    m.add("SPHERE_SUBDIVISIONS", SPHERE_SUBDIVISIONS)?;
    m.add(
        "HALF_SPACE_CLIP_HALF_EXTENT_M",
        HALF_SPACE_CLIP_HALF_EXTENT_M,
    )?;
    m.add("VHACD_RESOLUTION", VHACD_RESOLUTION)?;
    m.add_function(wrap_pyfunction!(box_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(hull_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(cylinder_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(cone_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(sphere_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(half_space_half_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(convex_decomposition_vertices, m)?)?;
    Ok(())
}
