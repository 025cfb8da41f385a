//! Bindings for obstacles and scenes.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::convert::{point_from, points_from, points_to, vec_to};
use super::errors::{invalid, CoreErr, PyCoreResult};
use super::kinematics::PyRobot;
use crate::arm::AllowedContacts;
use crate::geometry::{ConvexPolyhedron, Plane, Scene, SceneAcm};
use crate::math::{Point3, Vector3};

/// `moveit_msgs/AllowedCollisionMatrix` as Python passes it: entry names, entry values,
/// default entry names, default entry values.
type AcmMessage = (Vec<String>, Vec<Vec<bool>>, Vec<String>, Vec<bool>);

/// True when the allowed-collision matrix `acm` allows contact between `a` and `b`, as MoveIt
/// decides it (explicit entry, else the default entries).
#[pyfunction]
#[allow(clippy::needless_pass_by_value)]
fn acm_allows(acm: AcmMessage, a: &str, b: &str) -> PyCoreResult<bool> {
    let (n, v, dn, dv) = acm;
    Ok(SceneAcm::new(&n, &v, &dn, &dv)?.allows(a, b))
}

/// An immutable set of convex obstacles, raw and inflated, behind a BVH.
#[pyclass(frozen, module = "armplan._core", name = "Scene")]
pub struct PyScene {
    pub(crate) inner: Scene,
}

#[pymethods]
impl PyScene {
    /// Builds a scene from convex obstacles given as half-spaces: each obstacle is an `(F, 4)`
    /// array of rows `[nx, ny, nz, d]` meaning `n · x ≤ d` inside. Every obstacle is inflated by
    /// `inflation` (each plane moved out) for the searches.
    ///
    /// `names` (one per obstacle: its object's name) and `acm` (the allowed-collision
    /// matrix as `(entry_names, entry_values, default_entry_names, default_entry_values)`)
    /// say which robot links may touch which objects.
    #[new]
    #[pyo3(signature = (half_spaces, inflation, names = None, acm = None))]
    fn new(
        py: Python<'_>,
        half_spaces: Vec<PyReadonlyArray2<'_, f64>>,
        inflation: f64,
        names: Option<Vec<String>>,
        acm: Option<AcmMessage>,
    ) -> PyCoreResult<Self> {
        let acm = match acm {
            Some((n, v, dn, dv)) => SceneAcm::new(&n, &v, &dn, &dv)?,
            None => SceneAcm::default(),
        };
        let n_obstacles = half_spaces.len();
        let sets = half_spaces
            .iter()
            .enumerate()
            .map(|(i, a)| planes_from(&format!("obstacles[{i}].half_spaces"), a))
            .collect::<PyCoreResult<Vec<_>>>()?;
        let inner = py.detach(|| -> PyCoreResult<Scene> {
            let polys = sets
                .iter()
                .enumerate()
                .map(|(i, planes)| {
                    ConvexPolyhedron::from_planes(planes)
                        .map_err(|e| CoreErr(prefix_field(e, &format!("obstacles[{i}]"))))
                })
                .collect::<PyCoreResult<Vec<_>>>()?;
            let names = names.unwrap_or_else(|| vec![String::new(); n_obstacles]);
            Ok(Scene::new(polys, inflation)?.with_names_and_acm(names, acm)?)
        })?;
        Ok(Self { inner })
    }

    /// `(link, object)` and `(link, link)` name pairs the allowed-collision matrix allows
    /// for `robot` (what a plan of it in this scene does not check); an error naming the
    /// matrix's names that are neither a link of the robot nor an object of the scene.
    fn allowed_contacts(&self, robot: PyRef<'_, PyRobot>) -> PyCoreResult<Vec<(String, String)>> {
        let a = AllowedContacts::resolve(&robot.inner, &self.inner);
        a.check_names()?;
        Ok(a.named)
    }

    /// Number of obstacles.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The inflation margin.
    #[getter]
    fn inflation(&self) -> f64 {
        self.inner.inflation()
    }

    /// `(N,)` bool: inside some inflated obstacle (Eq. 3).
    fn contains_points<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray1<bool>>> {
        let pts = points_from("points", &points)?;
        let out: Vec<bool> =
            py.detach(|| pts.iter().map(|p| self.inner.contains_point(p)).collect());
        Ok(vec_to(py, out))
    }

    /// True when the segment passes through an inflated obstacle's interior (exact).
    fn segment_collides(
        &self,
        p0: PyReadonlyArray1<'_, f64>,
        p1: PyReadonlyArray1<'_, f64>,
    ) -> PyCoreResult<bool> {
        let (a, b) = (point_from("p0", &p0)?, point_from("p1", &p1)?);
        Ok(self.inner.segment_collides(&a, &b))
    }

    /// `(N,)` bool for `(N, 3)` segment starts and ends.
    fn segments_collide<'py>(
        &self,
        py: Python<'py>,
        p0: PyReadonlyArray2<'py, f64>,
        p1: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray1<bool>>> {
        let (a, b) = segment_pairs(&p0, &p1)?;
        let out: Vec<bool> = py.detach(|| {
            a.iter()
                .zip(&b)
                .map(|(x, y)| self.inner.segment_collides(x, y))
                .collect()
        });
        Ok(vec_to(py, out))
    }

    /// Signed distance from the segment to the nearest raw obstacle, its index and the two
    /// closest points; index −1 and +inf for an empty scene.
    fn nearest_to_segment<'py>(
        &self,
        py: Python<'py>,
        p0: PyReadonlyArray1<'py, f64>,
        p1: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<(f64, i64, Bound<'py, PyArray2<f64>>)> {
        let (a, b) = (point_from("p0", &p0)?, point_from("p1", &p1)?);
        Ok(match self.inner.nearest_to_segment(&a, &b, f64::INFINITY) {
            Some((i, d)) => (
                d.distance,
                i as i64,
                points_to(py, &[d.point_on_query, d.point_on_obstacle]),
            ),
            None => (f64::INFINITY, -1, points_to(py, &[a, a])),
        })
    }

    /// `(N,)` signed distances from points to the nearest raw obstacle.
    fn distance_to_points<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray1<f64>>> {
        let pts = points_from("points", &points)?;
        let out: Vec<f64> = py.detach(|| {
            pts.iter()
                .map(|p| self.inner.distance_to_point(p))
                .collect()
        });
        Ok(vec_to(py, out))
    }

    /// `(N,)` signed distances from segments to the nearest raw obstacle.
    fn distance_to_segments<'py>(
        &self,
        py: Python<'py>,
        p0: PyReadonlyArray2<'py, f64>,
        p1: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray1<f64>>> {
        let (a, b) = segment_pairs(&p0, &p1)?;
        let out: Vec<f64> = py.detach(|| {
            a.iter()
                .zip(&b)
                .map(|(x, y)| self.inner.distance_to_segment(x, y))
                .collect()
        });
        Ok(vec_to(py, out))
    }

    /// Vertices `(V, 3)` of obstacle `index`, raw or inflated.
    #[pyo3(signature = (index, inflated=false))]
    fn obstacle_vertices<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        inflated: bool,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let o =
            self.inner.obstacles().get(index).ok_or_else(|| {
                invalid("index", index, &format!("must be < {}", self.inner.len()))
            })?;
        let poly = if inflated { &o.inflated } else { &o.raw };
        Ok(points_to(py, poly.vertices()))
    }

    /// Face loops of obstacle `index` as lists of vertex indices (counter-clockwise from outside).
    #[pyo3(signature = (index, inflated=false))]
    fn obstacle_faces(&self, index: usize, inflated: bool) -> PyCoreResult<Vec<Vec<u32>>> {
        let o =
            self.inner.obstacles().get(index).ok_or_else(|| {
                invalid("index", index, &format!("must be < {}", self.inner.len()))
            })?;
        let poly = if inflated { &o.inflated } else { &o.raw };
        Ok((0..poly.planes().len())
            .map(|j| poly.face_vertices(j).to_vec())
            .collect())
    }

    /// Bounds `(2, 3)` of the inflated obstacles, or None for an empty scene.
    fn inflated_bounds<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner
            .inflated_bounds()
            .map(|(lo, hi)| points_to(py, &[lo, hi]))
    }
}

fn prefix_field(e: crate::error::CoreError, prefix: &str) -> crate::error::CoreError {
    use crate::error::CoreError;
    match e {
        CoreError::InvalidInput {
            field,
            value,
            reason,
        } => CoreError::InvalidInput {
            field: format!("{prefix}.{field}"),
            value,
            reason,
        },
        CoreError::DegenerateGeometry { field, reason } => CoreError::DegenerateGeometry {
            field: format!("{prefix}.{field}"),
            reason,
        },
        other => other,
    }
}

/// Segment starts and ends, `(N, 3)` each with the same N.
fn segment_pairs(
    p0: &PyReadonlyArray2<'_, f64>,
    p1: &PyReadonlyArray2<'_, f64>,
) -> PyCoreResult<(Vec<Point3>, Vec<Point3>)> {
    let (a, b) = (points_from("p0", p0)?, points_from("p1", p1)?);
    if a.len() != b.len() {
        return Err(invalid(
            "p1",
            b.len(),
            &format!("must have as many rows as p0 ({})", a.len()),
        ));
    }
    Ok((a, b))
}

/// `(F, 4)` rows `[nx, ny, nz, d]` → planes; every entry finite.
fn planes_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Vec<Plane>> {
    let view = a.as_array();
    if view.ncols() != 4 {
        return Err(invalid(
            name,
            view.shape(),
            "must have shape (F, 4): rows [nx, ny, nz, d]",
        ));
    }
    view.rows()
        .into_iter()
        .enumerate()
        .map(|(j, r)| {
            if r.iter().all(|v| v.is_finite()) {
                Ok(Plane {
                    normal: Vector3::new(r[0], r[1], r[2]),
                    offset: r[3],
                })
            } else {
                Err(invalid(
                    &format!("{name}[{j}]"),
                    r.to_vec(),
                    "must be finite",
                ))
            }
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(acm_allows, m)?)?;
    Ok(())
}
