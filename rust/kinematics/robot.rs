//! A robot for planning: the serial chain plus its link capsules, self-collision filter and
//! joint speed limits. Immutable and `Send + Sync`, shared read-only across threads.

use serde::{Deserialize, Serialize};

use super::serial_chain::{JointVector, SerialChain, DOF};
use crate::arm::pair_distance_map::PairDistanceMap;
use crate::error::{CoreError, CoreResult};
use crate::math::{Isometry3, Point3};
use crate::robot::{CollisionModel, LinkShape, LoadedRobot, SphereCoverSettings, SphereModel};

/// A capsule (segment `p0`–`p1` swept by a sphere of `radius`) rigidly attached to a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkCapsule {
    /// Index into [`SerialChain::links`].
    pub link: usize,
    /// Segment end in the link's URDF frame (m).
    pub p0: Point3,
    /// Segment end in the link's URDF frame (m); equal to `p0` for a sphere.
    pub p1: Point3,
    /// Radius (m, > 0).
    pub radius: f64,
}

/// A world-frame capsule: `(p0, p1, radius)`.
pub type WorldCapsule = (Point3, Point3, f64);

/// Chain, collision capsules and limits of one arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotModel {
    /// The kinematic chain.
    pub chain: SerialChain,
    /// Link capsules (tool capsules ride on the flange link).
    pub capsules: Vec<LinkCapsule>,
    /// Pairs `(i, j)`, `i < j`, of capsule indices never checked against each other: capsules
    /// on the same or adjacent joint frames, and the disabled link pairs given.
    pub self_collision_ignore: Vec<(usize, usize)>,
    /// Joint speed limits (rad/s); +inf where the URDF states none (0 or missing) and none
    /// was given.
    pub velocity_limits: [f64; DOF],
    /// Joint acceleration limits (rad/s²) when known.
    pub acceleration_limits: Option<[f64; DOF]>,
    /// The exact collision model (hulls, bounds, allowed-collision matrix) of a robot read
    /// with its meshes ([`RobotModel::from_description`]); `None` for capsule-only robots.
    /// When present, `capsules` are its per-link bounding capsules (one per collision link,
    /// same order) and `self_collision_ignore` is its matrix.
    pub collision: Option<CollisionModel>,
    /// The covering spheres and the self pairs' distance maps, made on first use
    /// ([`RobotModel::sphere_model`], [`RobotModel::pair_distance_maps`]).
    #[serde(skip)]
    derived: DerivedCache,
}

/// What is made lazily from the bodies: not part of a robot's identity (equal robots compare
/// equal whether or not theirs was made yet) nor of its serialised form (rebuilt after
/// loading).
#[derive(Debug, Clone, Default)]
struct DerivedCache {
    spheres: std::sync::OnceLock<SphereModel>,
    pair_maps: std::sync::OnceLock<Vec<PairDistanceMap>>,
}

impl PartialEq for DerivedCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[derive(Deserialize)]
struct CapsuleJson {
    link: String,
    p0: [f64; 3],
    p1: [f64; 3],
    radius: f64,
}

#[derive(Deserialize)]
struct CapsuleFileJson {
    capsules: Vec<CapsuleJson>,
    #[serde(default)]
    disabled_self_collision_pairs: Vec<(String, String)>,
    joint_velocity_limits_rad_s: Option<[f64; DOF]>,
    joint_acceleration_limits_rad_s2: Option<[f64; DOF]>,
}

const AUBO_I10_URDF: &str = include_str!("../../python/armplan/robots/data/aubo_i10.urdf");
const AUBO_I10_CAPSULES: &str =
    include_str!("../../python/armplan/robots/data/aubo_i10_capsules.json");
const UR5_URDF: &str = include_str!("../../python/armplan/robots/data/ur5.urdf");
const UR5_CAPSULES: &str = include_str!("../../python/armplan/robots/data/ur5_capsules.json");

fn check_limits(field: &str, v: &[f64; DOF]) -> CoreResult<()> {
    match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            field,
            v,
            format!("entry {i} must be finite and > 0"),
        )),
    }
}

impl RobotModel {
    /// Assembles a model. `disabled_link_pairs` are link-index pairs (into
    /// [`SerialChain::links`]) whose capsules are never checked against each other, in
    /// addition to the automatic same/adjacent-frame pairs. `velocity_limits` defaults to the
    /// URDF's (+inf where it states 0 or nothing). Errors name the capsule or limit that is
    /// wrong.
    pub fn new(
        chain: SerialChain,
        capsules: Vec<LinkCapsule>,
        disabled_link_pairs: &[(usize, usize)],
        velocity_limits: Option<[f64; DOF]>,
        acceleration_limits: Option<[f64; DOF]>,
    ) -> CoreResult<Self> {
        let n_links = chain.links().len();
        for (k, c) in capsules.iter().enumerate() {
            if c.link >= n_links {
                return Err(CoreError::invalid(
                    format!("capsules[{k}].link"),
                    c.link,
                    format!("must be < {n_links} (the number of chain links)"),
                ));
            }
            if !(crate::math::is_valid_point(&c.p0) && crate::math::is_valid_point(&c.p1)) {
                return Err(CoreError::invalid(
                    format!("capsules[{k}]"),
                    (c.p0, c.p1),
                    "end points must be finite",
                ));
            }
            crate::error::check_positive(&format!("capsules[{k}].radius"), c.radius)?;
        }
        for (k, &(a, b)) in disabled_link_pairs.iter().enumerate() {
            if a >= n_links || b >= n_links {
                return Err(CoreError::invalid(
                    format!("disabled_link_pairs[{k}]"),
                    (a, b),
                    format!("link indices must be < {n_links}"),
                ));
            }
        }
        let velocity_limits = match velocity_limits {
            Some(v) => {
                check_limits("velocity_limits", &v)?;
                v
            }
            // URDFs often say velocity="0" (or leave it out) for "not stated": that is +inf
            // here, "unknown", never a made-up number.
            None => std::array::from_fn(|i| {
                let v = chain.joints()[i].limits.velocity;
                if v.is_finite() && v > 0.0 {
                    v
                } else {
                    f64::INFINITY
                }
            }),
        };
        let acceleration_limits = match acceleration_limits {
            Some(a) => Some(a),
            None => {
                let from_urdf: Vec<f64> = chain
                    .joints()
                    .iter()
                    .filter_map(|j| j.limits.acceleration)
                    .collect();
                <[f64; DOF]>::try_from(from_urdf).ok()
            }
        };
        if let Some(a) = &acceleration_limits {
            check_limits("acceleration_limits", a)?;
        }
        let links = chain.links();
        let mut ignore = Vec::new();
        for i in 0..capsules.len() {
            for j in i + 1..capsules.len() {
                let (la, lb) = (capsules[i].link, capsules[j].link);
                let (fa, fb) = (links[la].frame, links[lb].frame);
                let adjacent = fa.abs_diff(fb) <= 1;
                let disabled = disabled_link_pairs
                    .iter()
                    .any(|&(a, b)| (a == la && b == lb) || (a == lb && b == la));
                if adjacent || disabled {
                    ignore.push((i, j));
                }
            }
        }
        Ok(RobotModel {
            chain,
            capsules,
            self_collision_ignore: ignore,
            velocity_limits,
            acceleration_limits,
            collision: None,
            derived: DerivedCache::default(),
        })
    }

    /// A robot read with its collision geometry ([`crate::robot::load_urdf`]): the capsules
    /// are the collision links' bounding capsules (so capsule-based checks stay
    /// conservative), riding on the chain link of the same joint frame, and capsule pair
    /// `(i, j)` is ignored exactly when the collision model does not check links `i`, `j`.
    pub fn from_description(
        loaded: LoadedRobot,
        velocity_limits: Option<[f64; DOF]>,
        acceleration_limits: Option<[f64; DOF]>,
    ) -> CoreResult<Self> {
        let LoadedRobot {
            chain, collision, ..
        } = loaded;
        let (capsules, ignore) = bound_capsules(&chain, &collision)?;
        let mut model =
            RobotModel::new(chain, capsules, &[], velocity_limits, acceleration_limits)?;
        model.self_collision_ignore = ignore;
        model.collision = Some(collision);
        Ok(model)
    }

    /// A copy holding an attached object (MoveIt's `AttachedCollisionObject`): `shapes`
    /// (each with its `link_from_shape`, in the frame of link `link`) join the collision
    /// model as a link called `name`, rigid with `link`; pairs with `link`, `touch_links`
    /// and links on the same rigid body are allowed (see [`CollisionModel::with_attached`]).
    ///
    /// Errors ([`CoreError::InvalidInput`] naming the field and value): a robot without its
    /// collision model (capsule robots take `tool_capsules`), an unknown `link` or touch
    /// link, no shapes, a `name` that is already a link's.
    pub fn with_attached(
        &self,
        link: &str,
        name: &str,
        shapes: Vec<(Isometry3, LinkShape)>,
        touch_links: &[String],
    ) -> CoreResult<Self> {
        let Some(collision) = &self.collision else {
            return Err(CoreError::invalid(
                "robot",
                "capsule model",
                "attached objects need the mesh collision model (Robot.from_urdf with collision='mesh'); capsule robots take tool_capsules",
            ));
        };
        let known = |n: &str| {
            collision.links().iter().any(|l| l.name == n)
                || self.chain.links().iter().any(|l| l.name == n)
        };
        let known_names = || {
            let mut v: Vec<&str> = collision.links().iter().map(|l| l.name.as_str()).collect();
            v.extend(self.chain.links().iter().map(|l| l.name.as_str()));
            v.sort_unstable();
            v.dedup();
            v
        };
        let placement = collision
            .links()
            .iter()
            .find(|l| l.name == link)
            .map(|l| (l.frame, l.frame_from_link))
            .or_else(|| {
                self.chain
                    .links()
                    .iter()
                    .find(|l| l.name == link)
                    .map(|l| (l.frame, l.frame_from_link))
            })
            .ok_or_else(|| {
                CoreError::invalid(
                    "link",
                    link,
                    format!("is not a link of the robot (known: {:?})", known_names()),
                )
            })?;
        if let Some((k, t)) = touch_links.iter().enumerate().find(|(_, t)| !known(t)) {
            return Err(CoreError::invalid(
                format!("touch_links[{k}]"),
                t,
                format!("is not a link of the robot (known: {:?})", known_names()),
            ));
        }
        let collision = collision.with_attached(link, placement, name, shapes, touch_links)?;
        let (capsules, ignore) = bound_capsules(&self.chain, &collision)?;
        Ok(RobotModel {
            chain: self.chain.clone(),
            capsules,
            self_collision_ignore: ignore,
            velocity_limits: self.velocity_limits,
            acceleration_limits: self.acceleration_limits,
            collision: Some(collision),
            // The spheres and maps describe the bodies as they were: made anew (and not
            // copied first: a used robot's maps hold megabytes).
            derived: DerivedCache::default(),
        })
    }

    /// Builds a model from URDF text and a capsule file in the format of the shipped
    /// `*_capsules.json` (capsules by link name in link frames, optional disabled pairs and
    /// limits). `tool_capsules` (flange frame) are appended.
    pub fn from_urdf_and_capsule_json(
        urdf: &str,
        base_link: &str,
        flange_link: &str,
        capsule_json: &str,
    ) -> CoreResult<Self> {
        let chain = SerialChain::from_urdf_str(urdf, base_link, flange_link)?;
        let file: CapsuleFileJson = serde_json::from_str(capsule_json).map_err(|e| {
            CoreError::invalid("capsule_json", e.to_string(), "malformed capsule file")
        })?;
        let link_of = |name: &str, field: String| -> CoreResult<usize> {
            chain
                .link_index(name)
                .ok_or_else(|| CoreError::invalid(field, name, "names no link of the chain"))
        };
        let mut capsules = Vec::with_capacity(file.capsules.len());
        for (k, c) in file.capsules.iter().enumerate() {
            capsules.push(LinkCapsule {
                link: link_of(&c.link, format!("capsules[{k}].link"))?,
                p0: Point3::from(c.p0),
                p1: Point3::from(c.p1),
                radius: c.radius,
            });
        }
        let mut pairs = Vec::new();
        for (k, (a, b)) in file.disabled_self_collision_pairs.iter().enumerate() {
            pairs.push((
                link_of(a, format!("disabled_self_collision_pairs[{k}]"))?,
                link_of(b, format!("disabled_self_collision_pairs[{k}]"))?,
            ));
        }
        RobotModel::new(
            chain,
            capsules,
            &pairs,
            file.joint_velocity_limits_rad_s,
            file.joint_acceleration_limits_rad_s2,
        )
    }

    /// The built-in AUBO-i10 (base `base_link`, flange `wrist3_Link`), the paper's arm.
    ///
    /// # Panics
    /// Never in practice: the data is compiled in and checked by the tests.
    #[must_use]
    #[allow(clippy::missing_panics_doc)]
    pub fn aubo_i10() -> Self {
        #[allow(clippy::expect_used)]
        Self::from_urdf_and_capsule_json(
            AUBO_I10_URDF,
            "base_link",
            "wrist3_Link",
            AUBO_I10_CAPSULES,
        )
        .expect("built-in AUBO-i10 data is valid")
    }

    /// The built-in UR5 (base `base_link`, flange `tool0`, joint limits ±2π, elbow ±π).
    #[must_use]
    #[allow(clippy::missing_panics_doc)]
    pub fn ur5() -> Self {
        #[allow(clippy::expect_used)]
        Self::from_urdf_and_capsule_json(UR5_URDF, "base_link", "tool0", UR5_CAPSULES)
            .expect("built-in UR5 data is valid")
    }

    /// World-frame capsules at `q`, in the order of [`RobotModel::capsules`].
    #[must_use]
    pub fn capsules_world(&self, q: &JointVector) -> Vec<WorldCapsule> {
        let mut out = vec![(Point3::origin(), Point3::origin(), 0.0); self.capsules.len()];
        self.capsules_world_into(q, &mut out);
        out
    }

    /// Allocation-free [`RobotModel::capsules_world`]: writes the first
    /// `min(out.len(), capsules.len())` capsules into `out`.
    pub fn capsules_world_into(&self, q: &JointVector, out: &mut [WorldCapsule]) {
        let f = self.chain.joint_frames(q);
        self.capsules_world_from_frames(&f, out);
    }

    /// [`RobotModel::capsules_world_into`] from frames of [`SerialChain::joint_frames`].
    pub fn capsules_world_from_frames(&self, f: &[Isometry3; DOF + 1], out: &mut [WorldCapsule]) {
        let links = self.chain.links();
        for (c, o) in self.capsules.iter().zip(out.iter_mut()) {
            // `new` checked the index; a caller who edited the pub field gets no panic either.
            let Some(l) = links.get(c.link) else {
                continue;
            };
            let w = f[l.frame] * l.frame_from_link;
            *o = (w * c.p0, w * c.p1, c.radius);
        }
    }

    /// What validation judges, for drawing: per collision body its name and a surface mesh
    /// (vertices in the body's frame, triangles) — a mesh robot's collision links with their
    /// shapes' hulls and primitives, a capsule robot's capsules. Poses:
    /// [`RobotModel::collision_body_poses`].
    #[must_use]
    pub fn collision_body_meshes(&self) -> Vec<(String, Vec<Point3>, Vec<[u32; 3]>)> {
        let links = self.chain.links();
        if let Some(cm) = &self.collision {
            return cm
                .links()
                .iter()
                .map(|l| {
                    let (mut verts, mut tris) = (Vec::new(), Vec::new());
                    for (link_from_shape, shape) in &l.shapes {
                        let (v, t) = shape.surface_mesh();
                        let base = verts.len() as u32;
                        verts.extend(v.iter().map(|p| link_from_shape * p));
                        tris.extend(t.iter().map(|f| f.map(|i| i + base)));
                    }
                    (l.name.clone(), verts, tris)
                })
                .collect();
        }
        self.capsules
            .iter()
            .map(|c| {
                let (v, t) =
                    parry3d_f64::shape::Capsule::new(c.p0, c.p1, c.radius).to_trimesh(16, 6);
                let name = links
                    .get(c.link)
                    .map_or_else(String::new, |l| l.name.clone());
                (name, v, t)
            })
            .collect()
    }

    /// `world_from_body` of each body of [`RobotModel::collision_body_meshes`] at `q`.
    #[must_use]
    pub fn collision_body_poses(&self, q: &JointVector) -> Vec<Isometry3> {
        if let Some(cm) = &self.collision {
            return cm.link_poses(&self.chain, q);
        }
        let f = self.chain.joint_frames(q);
        let links = self.chain.links();
        self.capsules
            .iter()
            .map(|c| {
                links
                    .get(c.link)
                    .map_or_else(Isometry3::identity, |l| f[l.frame] * l.frame_from_link)
            })
            .collect()
    }

    /// Spheres covering every collision body (the capsules, or the collision links' shapes of
    /// a robot read with its meshes) at the default overshoot, made on the first call. Made
    /// from the bodies as they are then: edit `capsules` or `collision` before checking.
    #[must_use]
    pub fn sphere_model(&self) -> &SphereModel {
        self.derived
            .spheres
            .get_or_init(|| SphereModel::of_robot(self, &SphereCoverSettings::default()))
    }

    /// The distance maps of the self pairs (checked in an empty scene) that one or two joints
    /// move, for a robot read with its meshes ([`crate::arm::pair_distance_map`]); made
    /// empty on the first call, their cells measured as plans ask and kept with the robot.
    #[must_use]
    pub fn pair_distance_maps(&self) -> &[PairDistanceMap] {
        self.derived.pair_maps.get_or_init(|| {
            let Ok(empty) = crate::geometry::Scene::new(Vec::new(), 0.0) else {
                return Vec::new();
            };
            let world = crate::arm::ArmWorld::without_pair_maps(self, &empty);
            (world.self_pairs.iter().zip(&world.pair_reach))
                .filter_map(|(&pair, reach)| PairDistanceMap::new(self, pair, reach))
                .collect()
        })
    }

    /// The radii of [`RobotModel::capsules`] (m).
    #[must_use]
    pub fn capsule_radii(&self) -> Vec<f64> {
        self.capsules.iter().map(|c| c.radius).collect()
    }
}

/// Bounding capsules (one per collision link) and the capsule pairs never checked.
type CapsuleBounds = (Vec<LinkCapsule>, Vec<(usize, usize)>);

/// The bounding capsule of every collision link (on the chain link of the same joint frame,
/// so capsule-based checks stay conservative) and the capsule pairs `(i, j)` ignored exactly
/// when the collision model does not check links `i`, `j`.
fn bound_capsules(chain: &SerialChain, collision: &CollisionModel) -> CoreResult<CapsuleBounds> {
    let mut capsules = Vec::with_capacity(collision.links().len());
    for cl in collision.links() {
        // The last chain link on the same frame (the flange for frame 6).
        let Some(m) = chain.links().iter().rposition(|l| l.frame == cl.frame) else {
            return Err(CoreError::RobotModel {
                reason: format!(
                    "collision link '{}' rides on joint frame {} which has no chain link",
                    cl.name, cl.frame
                ),
            });
        };
        let chain_link_from_link = chain.links()[m].frame_from_link.inverse() * cl.frame_from_link;
        capsules.push(LinkCapsule {
            link: m,
            p0: chain_link_from_link * cl.capsule.p0,
            p1: chain_link_from_link * cl.capsule.p1,
            radius: cl.capsule.radius,
        });
    }
    let n = collision.links().len();
    let checked = collision.pair_indices();
    let ignore = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .filter(|p| !checked.contains(p))
        .collect();
    Ok((capsules, ignore))
}
