//! A robot from its description: the 6R chain, every link's `<collision>` elements as convex
//! shapes, and the allowed-collision matrix (SRDF or computed).
//!
//! Mesh paths: plain paths are relative to the URDF's folder; `package://name/rest` resolves
//! through `package_dirs`, then `ROS_PACKAGE_PATH` (`dir/name/rest`), then the URDF's folder
//! (`urdf_dir/name/rest`, the form `package://meshes/...` of descriptions shipped with their
//! meshes beside them); `file://` paths are absolute.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::{Translation3, UnitQuaternion};
use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};
use serde::{Deserialize, Serialize};

use super::acm::{sampled_allowed_pairs, srdf_disabled_pairs, ACM_SEED, DEFAULT_ACM_SAMPLES};
use super::collision_model::{AcmSource, AllowedPair, CollisionLink, CollisionModel, SourceMesh};
use super::link_mesh::LinkMesh;
use super::link_shape::{LinkShape, ShapeSpec};
use super::mesh_file::{file_err, load_mesh};
use super::urdf_tree::{attachments, discover_chain, root_from};
use crate::error::{CoreError, CoreResult};
use crate::kinematics::SerialChain;
use crate::math::{Isometry3, Point3};

/// How a non-convex mesh becomes convex shapes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Decomposition {
    /// One convex hull per mesh (the default: conservative, fast).
    Hull,
    /// parry's VHACD: up to `max_hulls` hulls per mesh, voxel `resolution` along the longest
    /// side.
    Vhacd { resolution: u32, max_hulls: u32 },
}

/// Where the allowed-collision matrix comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum SrdfChoice {
    /// `<urdf stem>.srdf` beside the URDF when it exists, else computed.
    Auto,
    /// Computed from samples, whatever files exist.
    Compute,
    /// This SRDF file.
    File(PathBuf),
}

/// Options of [`load_urdf`].
#[derive(Debug, Clone)]
pub struct UrdfOptions {
    /// Base of the chain; found when unambiguous if `None`.
    pub base_link: Option<String>,
    /// Flange of the chain; found when unambiguous if `None`.
    pub flange_link: Option<String>,
    /// `package://name/...` → `dir/...`.
    pub package_dirs: Vec<(String, PathBuf)>,
    /// Also search the `ROS_PACKAGE_PATH` environment variable.
    pub use_ros_package_path: bool,
    /// The allowed-collision matrix.
    pub srdf: SrdfChoice,
    /// Meshes as one hull or decomposed.
    pub decomposition: Decomposition,
    /// Random states for a computed matrix.
    pub acm_samples: usize,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions {
            base_link: None,
            flange_link: None,
            package_dirs: Vec::new(),
            use_ros_package_path: true,
            srdf: SrdfChoice::Auto,
            decomposition: Decomposition::Hull,
            acm_samples: DEFAULT_ACM_SAMPLES,
        }
    }
}

/// What [`load_urdf`] reads.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    /// The 6R chain, with `world_from_base` = `root_from_base` (links fixed above the base,
    /// such as a pedestal, folded in: the world frame is the URDF root's, as in MoveIt).
    pub chain: SerialChain,
    /// The collision geometry and matrix.
    pub collision: CollisionModel,
    /// Name of the URDF's root link.
    pub root_link: String,
}

fn pose(p: &urdf_rs::Pose, file: &Path, element: &str) -> CoreResult<Isometry3> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, yaw] = p.rpy.0;
    if ![x, y, z, r, pi, yaw].iter().all(|v| v.is_finite()) {
        return Err(file_err(file, element, "non-finite origin"));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, yaw),
    ))
}

/// Resolves a mesh `filename` of the URDF at `urdf_dir`; `element` names it in errors.
pub fn resolve_mesh_path(
    filename: &str,
    urdf_file: &Path,
    options: &UrdfOptions,
    element: &str,
) -> CoreResult<PathBuf> {
    let urdf_dir = urdf_file.parent().unwrap_or(Path::new("."));
    if let Some(rest) = filename.strip_prefix("file://") {
        return Ok(PathBuf::from(rest));
    }
    let Some(rest) = filename.strip_prefix("package://") else {
        let p = Path::new(filename);
        return Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            urdf_dir.join(p)
        });
    };
    let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
    let mut tried = Vec::new();
    for (name, dir) in &options.package_dirs {
        if name == package {
            return Ok(dir.join(inner));
        }
    }
    if options.use_ros_package_path {
        if let Ok(paths) = std::env::var("ROS_PACKAGE_PATH") {
            for dir in paths.split(':').filter(|d| !d.is_empty()) {
                let dir = Path::new(dir);
                for candidate in [dir.join(package).join(inner), dir.join(inner)] {
                    let is_pkg = candidate.starts_with(dir.join(package))
                        || dir.file_name().is_some_and(|n| n == package);
                    if is_pkg && candidate.is_file() {
                        return Ok(candidate);
                    }
                    tried.push(candidate.display().to_string());
                }
            }
        }
    }
    let beside = urdf_dir.join(package).join(inner);
    if beside.is_file() {
        return Ok(beside);
    }
    tried.push(beside.display().to_string());
    if urdf_dir.file_name().is_some_and(|n| n == package) {
        let own = urdf_dir.join(inner);
        if own.is_file() {
            return Ok(own);
        }
        tried.push(own.display().to_string());
    }
    Err(file_err(
        urdf_file,
        element,
        format!(
            "cannot find the mesh '{filename}': no file at {} (package '{package}' is not in package_dirs)",
            tried.join(", ")
        ),
    ))
}

/// The shapes of one mesh file (hull or decomposition) and the mesh itself when it is closed,
/// cached by (path, scale).
type MeshCache = HashMap<(PathBuf, [u64; 3]), (Vec<LinkShape>, Option<LinkMesh>)>;

fn mesh_shapes(
    path: &Path,
    scale: [f64; 3],
    decomposition: Decomposition,
    element: &str,
    cache: &mut MeshCache,
) -> CoreResult<(Vec<LinkShape>, Option<LinkMesh>)> {
    let key = (path.to_path_buf(), scale.map(f64::to_bits));
    if let Some(s) = cache.get(&key) {
        return Ok(s.clone());
    }
    let mesh = load_mesh(path, scale, element)?;
    let in_file = |e: CoreError| match e {
        CoreError::DegenerateGeometry { reason, .. } => file_err(path, element, reason),
        other => other,
    };
    let shapes = match decomposition {
        Decomposition::Hull => {
            let shape = LinkShape::new(
                ShapeSpec::Hull {
                    points: mesh.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
                },
                element,
            )
            .map_err(in_file)?;
            vec![shape]
        }
        Decomposition::Vhacd {
            resolution,
            max_hulls,
        } => {
            let params = VHACDParameters {
                resolution: resolution.max(8),
                max_convex_hulls: max_hulls.max(1),
                ..Default::default()
            };
            // VHACD asserts on some inputs: a panic there is a bad mesh, not a crash.
            let parts = std::panic::catch_unwind(|| {
                VHACD::decompose(&params, &mesh.vertices, &mesh.triangles, true)
                    .compute_exact_convex_hulls(&mesh.vertices, &mesh.triangles)
            })
            .map_err(|_| {
                file_err(
                    path,
                    element,
                    "the convex decomposition failed on this mesh",
                )
            })?;
            let mut out = Vec::new();
            for (k, (pts, _)) in parts.into_iter().enumerate() {
                let pts: Vec<Point3> = pts;
                if pts.len() < 4 {
                    continue;
                }
                let s = LinkShape::new(
                    ShapeSpec::Hull {
                        points: pts.iter().map(|p| [p.x, p.y, p.z]).collect(),
                    },
                    &format!("{element} part {k}"),
                )
                .map_err(in_file)?;
                out.push(s);
            }
            if out.is_empty() {
                return Err(file_err(
                    path,
                    element,
                    "the decomposition produced no solid part",
                ));
            }
            out
        }
    };
    // Built once per file and shared (Arc) by every link and model clone using it.
    let closed = LinkMesh::closed(&mesh);
    cache.insert(key, (shapes.clone(), closed.clone()));
    Ok((shapes, closed))
}

/// A link's convex shapes (with `link_from_shape`) and the closed meshes they were made from.
type LinkGeometry = (Vec<(Isometry3, LinkShape)>, Vec<SourceMesh>);

fn collision_shapes(
    link: &urdf_rs::Link,
    urdf_file: &Path,
    options: &UrdfOptions,
    cache: &mut MeshCache,
) -> CoreResult<LinkGeometry> {
    let mut out = Vec::new();
    let mut meshes = Vec::new();
    for (k, c) in link.collision.iter().enumerate() {
        let element = format!("link '{}' collision[{k}]", link.name);
        let link_from_shape = pose(&c.origin, urdf_file, &element)?;
        let in_file = |e: CoreError| match e {
            CoreError::DegenerateGeometry { reason, .. } => file_err(urdf_file, &element, reason),
            other => other,
        };
        let primitive = |spec| LinkShape::new(spec, &element).map_err(in_file);
        match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let [x, y, z] = size.0;
                out.push((
                    link_from_shape,
                    primitive(ShapeSpec::Box {
                        half_extents: [x / 2.0, y / 2.0, z / 2.0],
                    })?,
                ));
            }
            urdf_rs::Geometry::Sphere { radius } => {
                out.push((
                    link_from_shape,
                    primitive(ShapeSpec::Sphere { radius: *radius })?,
                ));
            }
            urdf_rs::Geometry::Cylinder { radius, length } => out.push((
                link_from_shape,
                primitive(ShapeSpec::Cylinder {
                    radius: *radius,
                    half_length: length / 2.0,
                })?,
            )),
            urdf_rs::Geometry::Capsule { radius, length } => out.push((
                link_from_shape,
                primitive(ShapeSpec::Capsule {
                    radius: *radius,
                    half_length: length / 2.0,
                })?,
            )),
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = resolve_mesh_path(filename, urdf_file, options, &element)?;
                let scale = scale.map_or([1.0; 3], |s| s.0);
                let (shapes, closed) =
                    mesh_shapes(&path, scale, options.decomposition, &element, cache)?;
                let first = out.len();
                for s in shapes {
                    out.push((link_from_shape, s));
                }
                if let Some(mesh) = closed {
                    meshes.push(SourceMesh {
                        link_from_mesh: link_from_shape,
                        mesh,
                        shapes: (first..out.len()).collect(),
                    });
                }
            }
        }
    }
    Ok((out, meshes))
}

/// Adjacent link pairs as MoveIt's setup assistant defines them: each link with geometry and
/// its nearest ancestor with geometry (links without geometry are looked through).
fn adjacent_pairs(
    robot: &urdf_rs::Robot,
    with_geometry: &HashSet<String>,
) -> Vec<(String, String)> {
    let parent: HashMap<&str, &str> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j.parent.link.as_str()))
        .collect();
    let mut out = Vec::new();
    for l in &robot.links {
        if !with_geometry.contains(&l.name) {
            continue;
        }
        let mut cur = l.name.as_str();
        for _ in 0..robot.links.len() {
            let Some(p) = parent.get(cur) else { break };
            if with_geometry.contains(*p) {
                out.push((l.name.clone(), (*p).to_string()));
                break;
            }
            cur = p;
        }
    }
    out
}

/// Reads a robot from the URDF file at `urdf_file` (meshes relative to its folder).
pub fn load_urdf(urdf_file: &Path, options: &UrdfOptions) -> CoreResult<LoadedRobot> {
    let xml = std::fs::read_to_string(urdf_file)
        .map_err(|e| file_err(urdf_file, "file", format!("cannot read the URDF: {e}")))?;
    load_urdf_str(&xml, urdf_file, options)
}

/// [`load_urdf`] from URDF text; `urdf_file` locates relative meshes and names errors.
pub fn load_urdf_str(
    xml: &str,
    urdf_file: &Path,
    options: &UrdfOptions,
) -> CoreResult<LoadedRobot> {
    let robot = urdf_rs::read_from_string(xml)
        .map_err(|e| file_err(urdf_file, "robot", format!("malformed URDF: {e}")))?;
    let (base, flange) = match (&options.base_link, &options.flange_link) {
        (Some(b), Some(f)) => (b.clone(), f.clone()),
        (b, f) => {
            let (db, df) = discover_chain(&robot)?;
            (b.clone().unwrap_or(db), f.clone().unwrap_or(df))
        }
    };
    let mut chain = SerialChain::from_urdf_str(xml, &base, &flange)?;
    let (root_link, root_from_base) = root_from(&robot, &base)?;
    chain.set_world_from_base(root_from_base);
    let attach = attachments(&robot, &chain)?;
    let mut cache = MeshCache::new();
    let mut links = Vec::new();
    for l in &robot.links {
        if l.collision.is_empty() {
            continue;
        }
        let Some(&(frame, frame_from_link)) = attach.get(&l.name) else {
            // Not connected to the arm (a second tree in the file): not part of this robot.
            continue;
        };
        let (shapes, meshes) = collision_shapes(l, urdf_file, options, &mut cache)?;
        if let Some(cl) = CollisionLink::new(l.name.clone(), frame, frame_from_link, shapes) {
            links.push(cl.with_meshes(meshes));
        }
    }
    let srdf_path = match &options.srdf {
        SrdfChoice::File(p) => Some(p.clone()),
        SrdfChoice::Compute => None,
        SrdfChoice::Auto => Some(urdf_file.with_extension("srdf")).filter(|p| p.is_file()),
    };
    let (allowed, source) = match srdf_path {
        Some(p) => {
            let text = std::fs::read_to_string(&p)
                .map_err(|e| file_err(&p, "file", format!("cannot read the SRDF: {e}")))?;
            let known: HashSet<String> = robot.links.iter().map(|l| l.name.clone()).collect();
            let mut allowed = srdf_disabled_pairs(&text, &p, &known)?;
            // Links on one rigid body never move relative to each other: checking them
            // would report the same contact in every state.
            for i in 0..links.len() {
                for j in i + 1..links.len() {
                    if links[i].frame == links[j].frame {
                        allowed.push(AllowedPair {
                            links: (links[i].name.clone(), links[j].name.clone()),
                            reason: "Rigid".into(),
                        });
                    }
                }
            }
            (allowed, AcmSource::Srdf(p.display().to_string()))
        }
        None => {
            let with_geometry: HashSet<String> = links.iter().map(|l| l.name.clone()).collect();
            let adjacent = adjacent_pairs(&robot, &with_geometry);
            let allowed =
                sampled_allowed_pairs(&links, &adjacent, &chain, options.acm_samples, ACM_SEED);
            (
                allowed,
                AcmSource::Sampled {
                    samples: options.acm_samples,
                    seed: ACM_SEED,
                },
            )
        }
    };
    let collision = CollisionModel::new(links, allowed, source)?;
    Ok(LoadedRobot {
        chain,
        collision,
        root_link,
    })
}
