//! Bindings for robots: the serial chain, its capsules, FK, Jacobians and IK.
//!
//! Arrays in and out are float64 C-order: q `(6,)`, batches `(M, 6)`, poses `(4, 4)`
//! homogeneous, frames `(L, 4, 4)`, capsules `(K, 2, 3)`. Shape and NaN errors are
//! `InvalidInputError`s naming the argument; URDF problems are `RobotModelError`s.

use nalgebra::Matrix4;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;

use super::errors::{invalid, PyCoreResult};
use crate::kinematics::{
    check_joint_vector, isometry_from_matrix, IkSolver, JointVector, LinkCapsule, RobotModel,
    SerialChain, DOF,
};
use crate::math::{Isometry3, Point3};

/// An immutable robot: chain, link capsules and limits.
#[pyclass(frozen, module = "armplan._core", name = "Robot")]
pub struct PyRobot {
    pub(crate) inner: RobotModel,
}

pub(crate) fn q_from(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyCoreResult<JointVector> {
    let v = a.as_array();
    if v.len() != DOF {
        return Err(invalid(name, v.shape(), "must have shape (6,)"));
    }
    let q: JointVector = std::array::from_fn(|i| v[i]);
    check_joint_vector(name, &q)?;
    Ok(q)
}

fn qs_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Vec<JointVector>> {
    let v = a.as_array();
    if v.ncols() != DOF {
        return Err(invalid(name, v.shape(), "must have shape (M, 6)"));
    }
    let mut out = Vec::with_capacity(v.nrows());
    for (i, row) in v.rows().into_iter().enumerate() {
        let q: JointVector = std::array::from_fn(|k| row[k]);
        check_joint_vector(&format!("{name}[{i}]"), &q)?;
        out.push(q);
    }
    Ok(out)
}

pub(crate) fn limits_from(
    name: &str,
    a: Option<PyReadonlyArray1<'_, f64>>,
) -> PyCoreResult<Option<[f64; DOF]>> {
    let Some(a) = a else { return Ok(None) };
    let v = a.as_array();
    if v.len() != DOF {
        return Err(invalid(name, v.shape(), "must have shape (6,)"));
    }
    Ok(Some(std::array::from_fn(|i| v[i])))
}

pub(crate) fn pose_from(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyCoreResult<Isometry3> {
    let v = a.as_array();
    if v.shape() != [4, 4] {
        return Err(invalid(name, v.shape(), "must have shape (4, 4)"));
    }
    let m = Matrix4::from_fn(|r, c| v[[r, c]]);
    Ok(isometry_from_matrix(name, &m)?)
}

fn write_pose(t: &Isometry3, out: &mut [f64]) {
    let m = t.to_homogeneous();
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = m[(r, c)];
        }
    }
}

fn pose_to<'py>(py: Python<'py>, t: &Isometry3) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((4, 4));
    if let Some(s) = a.as_slice_mut() {
        write_pose(t, s);
    }
    PyArray2::from_owned_array(py, a)
}

pub(crate) fn poses_to<'py>(py: Python<'py>, ts: &[Isometry3]) -> Bound<'py, PyArray3<f64>> {
    let mut a = Array3::<f64>::zeros((ts.len(), 4, 4));
    if let Some(s) = a.as_slice_mut() {
        for (t, chunk) in ts.iter().zip(s.chunks_exact_mut(16)) {
            write_pose(t, chunk);
        }
    }
    PyArray3::from_owned_array(py, a)
}

fn matrix_to<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((R, C), |(r, c)| m[(r, c)]))
}

fn chain(r: &PyRobot) -> &SerialChain {
    &r.inner.chain
}

/// Tag in front of every pickle state: a state from another armplan version (whose model may
/// have other fields) is refused by name instead of being misread.
const STATE_TAG: &str = concat!("armplan.Robot ", env!("CARGO_PKG_VERSION"));

/// The whole model (chain, limits, capsules, base pose) as postcard bytes after [`STATE_TAG`]:
/// derive-based, so every field of `RobotModel` travels, and exact for every f64.
fn robot_state(model: &RobotModel) -> PyResult<Vec<u8>> {
    postcard::to_stdvec(&(STATE_TAG, model))
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the robot model: {e}")))
}

/// Inverse of [`robot_state`]; any other bytes are an `InvalidInputError` naming `state`.
fn robot_from_state_bytes(state: &[u8]) -> PyCoreResult<RobotModel> {
    let size = format!("{} bytes", state.len());
    let (tag, rest) = postcard::take_from_bytes::<String>(state)
        .map_err(|_| invalid("state", &size, "is not an armplan Robot pickle state"))?;
    if tag != STATE_TAG {
        return Err(invalid(
            "state",
            tag,
            &format!("was written by another armplan; this is '{STATE_TAG}'"),
        ));
    }
    match postcard::take_from_bytes::<RobotModel>(rest) {
        Ok((model, [])) => Ok(model),
        Ok((_, extra)) => Err(invalid(
            "state",
            &size,
            &format!("has {} trailing bytes after the robot model", extra.len()),
        )),
        Err(e) => Err(invalid(
            "state",
            &size,
            &format!("does not hold a robot model ({e})"),
        )),
    }
}

/// Rebuilds a pickled robot (the callable `Robot.__reduce__` names).
#[pyfunction(name = "_robot_from_state")]
fn robot_from_state(state: &[u8]) -> PyCoreResult<PyRobot> {
    Ok(PyRobot {
        inner: robot_from_state_bytes(state)?,
    })
}

#[pymethods]
impl PyRobot {
    /// Builds a robot from URDF text, the chain's end links, and capsules given by link name
    /// in that link's frame: `capsule_links` (K names), `capsule_p0`/`capsule_p1` `(K, 3)`,
    /// `capsule_radii` `(K,)`. `disabled_pairs` lists link-name pairs never checked for self
    /// collision (adjacent links are always skipped).
    #[new]
    #[pyo3(signature = (urdf, base_link, flange_link, capsule_links, capsule_p0, capsule_p1, capsule_radii, disabled_pairs, velocity_limits=None, acceleration_limits=None, world_from_base=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        urdf: &str,
        base_link: &str,
        flange_link: &str,
        capsule_links: Vec<String>,
        capsule_p0: PyReadonlyArray2<'_, f64>,
        capsule_p1: PyReadonlyArray2<'_, f64>,
        capsule_radii: PyReadonlyArray1<'_, f64>,
        disabled_pairs: Vec<(String, String)>,
        velocity_limits: Option<PyReadonlyArray1<'_, f64>>,
        acceleration_limits: Option<PyReadonlyArray1<'_, f64>>,
        world_from_base: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyCoreResult<Self> {
        let p0 = super::convert::points_from("capsule_p0", &capsule_p0)?;
        let p1 = super::convert::points_from("capsule_p1", &capsule_p1)?;
        let radii = capsule_radii.as_array().to_vec();
        let k = capsule_links.len();
        if p0.len() != k || p1.len() != k || radii.len() != k {
            return Err(invalid(
                "capsules",
                (k, p0.len(), p1.len(), radii.len()),
                "capsule_links, capsule_p0, capsule_p1 and capsule_radii must have the same length",
            ));
        }
        let vel = limits_from("velocity_limits", velocity_limits)?;
        let acc = limits_from("acceleration_limits", acceleration_limits)?;
        let base = world_from_base
            .map(|a| pose_from("world_from_base", &a))
            .transpose()?;
        let urdf = urdf.to_owned();
        let (base_link, flange_link) = (base_link.to_owned(), flange_link.to_owned());
        let inner = py.detach(move || -> PyCoreResult<RobotModel> {
            let mut ch = SerialChain::from_urdf_str(&urdf, &base_link, &flange_link)?;
            if let Some(b) = base {
                ch.set_world_from_base(b);
            }
            let link_of = |name: &str, field: String| {
                ch.link_index(name).ok_or_else(|| {
                    let names: Vec<&str> = ch.links().iter().map(|l| l.name.as_str()).collect();
                    invalid(
                        &field,
                        name,
                        &format!("must name a link of the chain ({})", names.join(", ")),
                    )
                })
            };
            let mut caps = Vec::with_capacity(k);
            for i in 0..k {
                caps.push(LinkCapsule {
                    link: link_of(&capsule_links[i], format!("capsules[{i}].link"))?,
                    p0: p0[i],
                    p1: p1[i],
                    radius: radii[i],
                });
            }
            let mut pairs = Vec::with_capacity(disabled_pairs.len());
            for (i, (a, b)) in disabled_pairs.iter().enumerate() {
                pairs.push((
                    link_of(a, format!("disabled_pairs[{i}][0]"))?,
                    link_of(b, format!("disabled_pairs[{i}][1]"))?,
                ));
            }
            Ok(RobotModel::new(ch, caps, &pairs, vel, acc)?)
        })?;
        Ok(Self { inner })
    }

    /// Pickle support: the whole model as bytes, so a robot reaches process and Ray workers
    /// without the files it was read from.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let rebuild = py.import("armplan._core")?.getattr("_robot_from_state")?;
        let state = robot_state(&self.inner)?;
        Ok((rebuild, (PyBytes::new(py, &state),)))
    }

    /// Names of the six joints, base first.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        chain(self)
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// Names of the chain links, base first (the flange last).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        chain(self).links().iter().map(|l| l.name.clone()).collect()
    }

    /// `(6, 2)` lower and upper position limits (rad).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = chain(self).position_limits();
        PyArray2::from_owned_array(
            py,
            Array2::from_shape_fn((DOF, 2), |(i, k)| if k == 0 { l[i].0 } else { l[i].1 }),
        )
    }

    /// `(6,)` speed limits (rad/s).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_owned_array(py, Array1::from(self.inner.velocity_limits.to_vec()))
    }

    /// `(6,)` acceleration limits (rad/s²) or None.
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .acceleration_limits
            .map(|a| PyArray1::from_owned_array(py, Array1::from(a.to_vec())))
    }

    /// `(K,)` capsule radii (m).
    #[getter]
    fn capsule_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.capsule_radii())
    }

    /// Link index (into `link_names`) of each capsule.
    #[getter]
    fn capsule_links(&self) -> Vec<usize> {
        self.inner.capsules.iter().map(|c| c.link).collect()
    }

    /// Capsule index pairs `(i, j)`, i < j, never checked for self collision.
    #[getter]
    fn self_collision_ignore(&self) -> Vec<(usize, usize)> {
        self.inner.self_collision_ignore.clone()
    }

    /// `(4, 4)` pose of the base in the world.
    #[getter]
    fn world_from_base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to(py, chain(self).world_from_base())
    }

    /// "analytic" (UR-type closed form) or "numeric" (damped least squares).
    #[getter]
    fn ik_solver(&self) -> &'static str {
        match chain(self).ik_solver() {
            IkSolver::Analytic(_) => "analytic",
            IkSolver::Numeric(_) => "numeric",
        }
    }

    /// The fitted UR-style DH lengths `(d1, a2, a3, d4, d5, d6)` (m), or None for a numeric chain.
    #[getter]
    fn dh_parameters(&self) -> Option<(f64, f64, f64, f64, f64, f64)> {
        match chain(self).ik_solver() {
            IkSolver::Analytic(ur) => {
                let d = ur.dh;
                Some((d.d1, d.a2, d.a3, d.d4, d.d5, d.d6))
            }
            IkSolver::Numeric(_) => None,
        }
    }

    /// `(4, 4)` world_from_flange at q `(6,)`.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let q = q_from("q", &q)?;
        Ok(pose_to(py, &chain(self).fk(&q)))
    }

    /// `(M, 4, 4)` world_from_flange for each row of `q` `(M, 6)`; the GIL is released.
    fn fk_batch<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray3<f64>>> {
        let qs = qs_from("q", &q)?;
        let ch = chain(self);
        let mut out = vec![0.0f64; qs.len() * 16];
        py.detach(|| {
            out.par_chunks_mut(16 * 256)
                .zip(qs.par_chunks(256))
                .for_each(|(o, qc)| {
                    for (q, slot) in qc.iter().zip(o.chunks_exact_mut(16)) {
                        write_pose(&ch.fk(q), slot);
                    }
                });
        });
        let a = Array3::from_shape_vec((qs.len(), 4, 4), out)
            .map_err(|e| invalid("q", e.to_string(), "internal shape error"))?;
        Ok(PyArray3::from_owned_array(py, a))
    }

    /// `(L, 4, 4)` world_from_link for each chain link at q `(6,)`, base first.
    fn link_frames<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray3<f64>>> {
        let q = q_from("q", &q)?;
        Ok(poses_to(py, &chain(self).link_frames(&q)))
    }

    /// `(K, 2, 3)` capsule end points in the world frame at q `(6,)`.
    fn link_capsules<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray3<f64>>> {
        let q = q_from("q", &q)?;
        let caps = self.inner.capsules_world(&q);
        let a = Array3::from_shape_fn((caps.len(), 2, 3), |(i, e, k)| {
            if e == 0 {
                caps[i].0[k]
            } else {
                caps[i].1[k]
            }
        });
        Ok(PyArray3::from_owned_array(py, a))
    }

    /// `(M, K, 2, 3)` capsule end points for each row of `q` `(M, 6)`; the GIL is released.
    fn link_capsules_batch<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyCoreResult<Bound<'py, numpy::PyArray4<f64>>> {
        let qs = qs_from("q", &q)?;
        let k = self.inner.capsules.len();
        let mut out = vec![0.0f64; qs.len() * k * 6];
        let per_q = (k * 6).max(1);
        py.detach(|| {
            out.par_chunks_mut(per_q * 256)
                .zip(qs.par_chunks(256))
                .for_each(|(o, qc)| {
                    let mut caps = vec![(Point3::origin(), Point3::origin(), 0.0); k];
                    for (q, slot) in qc.iter().zip(o.chunks_exact_mut(per_q)) {
                        self.inner.capsules_world_into(q, &mut caps);
                        for (c, s) in caps.iter().zip(slot.chunks_exact_mut(6)) {
                            s[..3].copy_from_slice(c.0.coords.as_slice());
                            s[3..].copy_from_slice(c.1.coords.as_slice());
                        }
                    }
                });
        });
        let a = numpy::ndarray::Array4::from_shape_vec((qs.len(), k, 2, 3), out)
            .map_err(|e| invalid("q", e.to_string(), "internal shape error"))?;
        Ok(numpy::PyArray4::from_owned_array(py, a))
    }

    /// `(6, 6)` geometric Jacobian at the flange origin, world frame, rows linear then angular.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let q = q_from("q", &q)?;
        Ok(matrix_to(py, &chain(self).jacobian(&q)))
    }

    /// `(3, 6)` linear-velocity Jacobian of the world point `point` `(3,)` rigidly attached to
    /// link `link` (index into `link_names`); columns of later joints are zero.
    fn point_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        link: usize,
        point: PyReadonlyArray1<'py, f64>,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let q = q_from("q", &q)?;
        let p = super::convert::point_from("point", &point)?;
        Ok(matrix_to(py, &chain(self).point_jacobian(&q, link, &p)?))
    }

    /// Yoshikawa manipulability at q `(6,)` (0 at a singularity).
    fn manipulability(&self, q: PyReadonlyArray1<'_, f64>) -> PyCoreResult<f64> {
        Ok(chain(self).manipulability(&q_from("q", &q)?))
    }

    /// Smallest singular value of the flange Jacobian at q `(6,)`.
    fn min_singular_value(&self, q: PyReadonlyArray1<'_, f64>) -> PyCoreResult<f64> {
        Ok(chain(self).min_singular_value(&q_from("q", &q)?))
    }

    /// `(S, 6)` all IK solutions within limits (with ±2π copies), nearest `q_near` first.
    #[pyo3(signature = (world_from_flange, q_near=None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        world_from_flange: PyReadonlyArray2<'py, f64>,
        q_near: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let t = pose_from("world_from_flange", &world_from_flange)?;
        let qn = q_near.map(|a| q_from("q_near", &a)).transpose()?;
        let sols = py.detach(|| chain(self).ik(&t, qn.as_ref()))?;
        Ok(super::convert::joints_to(py, &sols))
    }

    /// `(S, 6)` one IK solution per branch (the 2π copy nearest `q_near`), nearest first.
    #[pyo3(signature = (world_from_flange, q_near=None))]
    fn ik_branches<'py>(
        &self,
        py: Python<'py>,
        world_from_flange: PyReadonlyArray2<'py, f64>,
        q_near: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyCoreResult<Bound<'py, PyArray2<f64>>> {
        let t = pose_from("world_from_flange", &world_from_flange)?;
        let qn = q_near.map(|a| q_from("q_near", &a)).transpose()?;
        let sols = py.detach(|| chain(self).ik_branches(&t, qn.as_ref()))?;
        Ok(super::convert::joints_to(py, &sols))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_function(wrap_pyfunction!(robot_from_state, m)?)?;
    Ok(())
}
