//! Bindings for robots read with their collision geometry: `Robot.from_description`, the
//! checked link pairs, and clearance queries on the exact shapes.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::{invalid, PyCoreResult};
use super::geometry::PyScene;
use super::kinematics::{limits_from, pose_from, poses_to, q_from, PyRobot};
use crate::kinematics::RobotModel;
use crate::robot::{
    load_urdf, Decomposition, LinkShape, Other, PairClearance, ShapeSpec, SrdfChoice, UrdfOptions,
};

/// One clearance row: `(link, other_kind, other, distance_m, point_on_link, point_on_other,
/// exact)`; `other_kind` is "obstacle" (other = index as str) or "link" (other = name).
type ClearanceRow<'py> = (
    String,
    &'static str,
    String,
    f64,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    bool,
);

fn row<'py>(py: Python<'py>, r: &PyRobot, p: &PairClearance) -> Option<ClearanceRow<'py>> {
    let links = r.inner.collision.as_ref()?.links();
    let (kind, other) = match p.other {
        Other::Obstacle(i) => ("obstacle", i.to_string()),
        Other::Link(j) => ("link", links.get(j)?.name.clone()),
    };
    let pt = |x: &crate::math::Point3| PyArray1::from_vec(py, vec![x.x, x.y, x.z]);
    Some((
        links.get(p.link)?.name.clone(),
        kind,
        other,
        p.gap.distance_m,
        pt(&p.gap.point_a),
        pt(&p.gap.point_b),
        p.gap.exact,
    ))
}

/// Reads a robot with its collision geometry from the URDF file at `urdf_path`. See
/// `armplan.Robot.from_urdf` for the arguments; `srdf` is a path, "auto" (the same-stem
/// `.srdf` beside the URDF if any) or "compute"; `decomposition` is "hull" or "vhacd".
#[pyfunction]
#[pyo3(signature = (urdf_path, *, base_link=None, flange_link=None, package_dirs=Vec::new(), srdf="auto".to_string(), decomposition="hull", vhacd_resolution=64, vhacd_max_hulls=16, acm_samples=crate::robot::DEFAULT_ACM_SAMPLES, tcp=None, world_from_base=None, velocity_limits=None, acceleration_limits=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn robot_from_description(
    py: Python<'_>,
    urdf_path: PathBuf,
    base_link: Option<String>,
    flange_link: Option<String>,
    package_dirs: Vec<(String, PathBuf)>,
    srdf: String,
    decomposition: &str,
    vhacd_resolution: u32,
    vhacd_max_hulls: u32,
    acm_samples: usize,
    tcp: Option<PyReadonlyArray2<'_, f64>>,
    world_from_base: Option<PyReadonlyArray2<'_, f64>>,
    velocity_limits: Option<PyReadonlyArray1<'_, f64>>,
    acceleration_limits: Option<PyReadonlyArray1<'_, f64>>,
) -> PyCoreResult<PyRobot> {
    let decomposition = match decomposition {
        "hull" => Decomposition::Hull,
        "vhacd" => Decomposition::Vhacd {
            resolution: vhacd_resolution,
            max_hulls: vhacd_max_hulls,
        },
        other => return Err(invalid("decomposition", other, "must be 'hull' or 'vhacd'")),
    };
    let srdf = match srdf.as_str() {
        "auto" => SrdfChoice::Auto,
        "compute" => SrdfChoice::Compute,
        path => SrdfChoice::File(PathBuf::from(path)),
    };
    let tcp = tcp.map(|a| pose_from("tcp", &a)).transpose()?;
    let base = world_from_base
        .map(|a| pose_from("world_from_base", &a))
        .transpose()?;
    let vel = limits_from("velocity_limits", velocity_limits)?;
    let acc = limits_from("acceleration_limits", acceleration_limits)?;
    let options = UrdfOptions {
        base_link,
        flange_link,
        package_dirs,
        srdf,
        decomposition,
        acm_samples,
        ..UrdfOptions::default()
    };
    let inner = py.detach(move || -> PyCoreResult<RobotModel> {
        let mut loaded = load_urdf(&urdf_path, &options)?;
        if let Some(b) = base {
            loaded.chain.set_world_from_base(b);
        }
        if let Some(t) = tcp {
            loaded.chain = loaded.chain.with_tcp(&t)?;
        }
        Ok(RobotModel::from_description(loaded, vel, acc)?)
    })?;
    Ok(PyRobot { inner })
}

/// True when the robot carries its exact collision model (read with its meshes).
#[pyfunction]
pub(crate) fn robot_has_collision_model(robot: &PyRobot) -> bool {
    robot.inner.collision.is_some()
}

/// Names of the links with collision geometry (each has one bounding capsule, same
/// order), empty for capsule-only robots.
#[pyfunction]
pub(crate) fn robot_collision_link_names(robot: &PyRobot) -> Vec<String> {
    robot
        .inner
        .collision
        .as_ref()
        .map(|c| c.links().iter().map(|l| l.name.clone()).collect())
        .unwrap_or_default()
}

/// Link name pairs the validator checks for self-collision: the mesh model's non-allowed
/// pairs, or for capsule robots the links of the capsule pairs it checks (`ArmWorld::self_pairs`:
/// one definition, so what is listed is what is checked).
#[pyfunction]
pub(crate) fn robot_collision_pairs(robot: &PyRobot) -> Vec<(String, String)> {
    let model = &robot.inner;
    if let Some(c) = &model.collision {
        return c.collision_pairs();
    }
    let scene = match crate::geometry::Scene::new(Vec::new(), 0.0) {
        Ok(s) => s,
        Err(_) => return Vec::new(),
    };
    let world = crate::arm::ArmWorld::new(model, &scene);
    let links = model.chain.links();
    let mut out: Vec<(String, String)> = Vec::new();
    for &(i, j) in &world.self_pairs {
        let pair = (
            links[model.capsules[i].link].name.clone(),
            links[model.capsules[j].link].name.clone(),
        );
        if !out.contains(&pair) {
            out.push(pair);
        }
    }
    out
}

/// One body's surface for drawing: name, vertices `(V, 3)` in its frame, triangles `(T, 3)`.
type BodyMesh<'py> = (String, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<u32>>);

/// Per collision body (what validation judges): its [`BodyMesh`].
#[pyfunction]
pub(crate) fn robot_collision_meshes<'py>(py: Python<'py>, robot: &PyRobot) -> Vec<BodyMesh<'py>> {
    let meshes = py.detach(|| robot.inner.collision_body_meshes());
    meshes
        .into_iter()
        .map(|(name, v, t)| {
            let verts = Array2::from_shape_fn((v.len(), 3), |(i, k)| v[i][k]).into_pyarray(py);
            let tris = Array2::from_shape_fn((t.len(), 3), |(i, k)| t[i][k]).into_pyarray(py);
            (name, verts, tris)
        })
        .collect()
}

/// `(B, 4, 4)` `world_from_body` of the bodies of `robot_collision_meshes` at q `(6,)`.
#[pyfunction]
pub(crate) fn robot_collision_poses<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: PyReadonlyArray1<'py, f64>,
) -> PyCoreResult<Bound<'py, PyArray3<f64>>> {
    let q = q_from("q", &q)?;
    Ok(poses_to(py, &robot.inner.collision_body_poses(&q)))
}

/// `(link1, link2, reason)` pairs never checked (the allowed-collision matrix).
#[pyfunction]
pub(crate) fn robot_allowed_collision_pairs(robot: &PyRobot) -> Vec<(String, String, String)> {
    robot
        .inner
        .collision
        .as_ref()
        .map(|c| {
            c.allowed_pairs()
                .iter()
                .map(|p| (p.links.0.clone(), p.links.1.clone(), p.reason.clone()))
                .collect()
        })
        .unwrap_or_default()
}

/// Where the allowed-collision matrix came from: "srdf:<path>",
/// "sampled:<n>:<seed>", or None for capsule robots.
#[pyfunction]
pub(crate) fn robot_acm_source(robot: &PyRobot) -> Option<String> {
    use crate::robot::AcmSource;
    robot
        .inner
        .collision
        .as_ref()
        .map(|c| match c.acm_source() {
            AcmSource::Srdf(p) => format!("srdf:{p}"),
            AcmSource::Sampled { samples, seed } => format!("sampled:{samples}:{seed}"),
        })
}

/// Clearance rows of state `q` on the exact shapes, within `max_distance_m`: each
/// link's nearest obstacle, then each checked self pair. Rows are `(link, other_kind,
/// other, distance_m, point_on_link (3,), point_on_other (3,), exact)`, world frame.
#[pyfunction]
#[pyo3(signature = (robot, q, scene, max_distance_m))]
pub(crate) fn robot_state_clearance<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: PyReadonlyArray1<'_, f64>,
    scene: &PyScene,
    max_distance_m: f64,
) -> PyCoreResult<Vec<ClearanceRow<'py>>> {
    let q = q_from("q", &q)?;
    if max_distance_m.is_nan() || max_distance_m < 0.0 {
        return Err(invalid("max_distance_m", max_distance_m, "must be >= 0"));
    }
    let Some(c) = robot.inner.collision.as_ref() else {
        return Err(invalid(
            "robot",
            "capsule model",
            "has no collision meshes: read it with Robot.from_urdf(..., collision='mesh')",
        ));
    };
    let chain = &robot.inner.chain;
    let sc = &scene.inner;
    let result = py.detach(|| c.state_clearance(chain, &q, sc, max_distance_m));
    Ok(result
        .obstacles
        .iter()
        .chain(&result.self_pairs)
        .filter_map(|p| row(py, robot, p))
        .collect())
}

/// `(base_link, flange_link)` of the URDF text's 6-joint chain when it is unambiguous.
#[pyfunction]
pub(crate) fn urdf_discover_chain(urdf: &str) -> PyCoreResult<(String, String)> {
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| {
        super::errors::CoreErr(crate::CoreError::RobotModel {
            reason: format!("malformed URDF: {e}"),
        })
    })?;
    Ok(crate::robot::discover_chain(&robot)?)
}

/// A copy of `robot` holding an attached object called `name`: the convex hulls of
/// `hull_points` (each `(N, 3)`, metres, in the frame of `link`), rigid with `link`; its pairs
/// with `link` and `touch_links` are allowed. See `armplan.Robot.with_attached`.
#[pyfunction]
#[pyo3(signature = (robot, link, name, hull_points, touch_links=Vec::new()))]
pub(crate) fn robot_with_attached(
    py: Python<'_>,
    robot: &PyRobot,
    link: String,
    name: String,
    hull_points: Vec<PyReadonlyArray2<'_, f64>>,
    touch_links: Vec<String>,
) -> PyCoreResult<PyRobot> {
    let mut clouds = Vec::with_capacity(hull_points.len());
    for (k, a) in hull_points.iter().enumerate() {
        clouds.push(super::convert::points_from(&format!("shapes[{k}]"), a)?);
    }
    let model = &robot.inner;
    let inner = py.detach(move || -> PyCoreResult<RobotModel> {
        let mut shapes = Vec::with_capacity(clouds.len());
        for (k, pts) in clouds.into_iter().enumerate() {
            let spec = ShapeSpec::Hull {
                points: pts.iter().map(|p| [p.x, p.y, p.z]).collect(),
            };
            let shape = LinkShape::new(spec, &format!("attached object '{name}' shapes[{k}]"))?;
            shapes.push((crate::math::Isometry3::identity(), shape));
        }
        Ok(model.with_attached(&link, &name, shapes, &touch_links)?)
    })?;
    Ok(PyRobot { inner })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(urdf_discover_chain, m)?)?;
    m.add_function(wrap_pyfunction!(robot_from_description, m)?)?;
    m.add_function(wrap_pyfunction!(robot_has_collision_model, m)?)?;
    m.add_function(wrap_pyfunction!(robot_collision_link_names, m)?)?;
    m.add_function(wrap_pyfunction!(robot_collision_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(robot_collision_meshes, m)?)?;
    m.add_function(wrap_pyfunction!(robot_collision_poses, m)?)?;
    m.add_function(wrap_pyfunction!(robot_allowed_collision_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(robot_acm_source, m)?)?;
    m.add_function(wrap_pyfunction!(robot_state_clearance, m)?)?;
    m.add_function(wrap_pyfunction!(robot_with_attached, m)?)?;
    Ok(())
}
