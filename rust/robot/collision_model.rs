//! The robot's own collision geometry: per link, its convex shapes (hulls of its meshes,
//! primitives), the closed meshes those hulls came from (what validation judges where the
//! hulls touch), the bounds in front of them (a capsule and a sphere chain), and which link
//! pairs are checked for self-collision (every pair not in the allowed-collision matrix).

use serde::{Deserialize, Serialize};

use super::bounds::{fit_capsule, spheres_covering, CapsuleBound, SphereBound};
use super::link_mesh::LinkMesh;
use super::link_shape::LinkShape;
use crate::error::{CoreError, CoreResult};
use crate::kinematics::{JointVector, SerialChain, DOF};
use crate::math::{Isometry3, Point3};

/// One link with collision geometry, rigidly attached to a joint frame of the chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionLink {
    /// The URDF link name.
    pub name: String,
    /// Joint frame it rides on: 0 = base, `k` = after joint `k` (gripper links: 6).
    pub frame: usize,
    /// `frame_from_link`.
    pub frame_from_link: Isometry3,
    /// Convex shapes with their `link_from_shape`.
    pub shapes: Vec<(Isometry3, LinkShape)>,
    /// A capsule containing every shape (link frame).
    pub capsule: CapsuleBound,
    /// Spheres that together contain the capsule (link frame).
    pub spheres: Vec<SphereBound>,
    /// A sphere containing every shape (link frame): the first, cheapest test.
    pub bounding_sphere: SphereBound,
    /// The closed meshes some of `shapes` are the hull (or VHACD parts) of; shapes of open
    /// meshes and primitives are in none.
    #[serde(default)]
    pub meshes: Vec<SourceMesh>,
}

/// A closed collision mesh of a link and the convex shapes made from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceMesh {
    /// `link_from_mesh` (the `<collision>` origin, shared with its shapes).
    pub link_from_mesh: Isometry3,
    /// The mesh.
    pub mesh: LinkMesh,
    /// Indices into the link's `shapes` of the hull or parts made from it.
    pub shapes: Vec<usize>,
}

impl CollisionLink {
    /// A link from its shapes; the bounds are fitted here. `None` when `shapes` is empty.
    #[must_use]
    pub fn new(
        name: String,
        frame: usize,
        frame_from_link: Isometry3,
        shapes: Vec<(Isometry3, LinkShape)>,
    ) -> Option<Self> {
        let mut pts: Vec<(Point3, f64)> = Vec::new();
        for (link_from_shape, s) in &shapes {
            let (p, rho) = s.bounding_points();
            pts.extend(p.iter().map(|q| (link_from_shape * q, rho)));
        }
        let capsule = fit_capsule(&pts)?;
        let spheres = spheres_covering(&capsule);
        let (mut lo, mut hi) = (pts[0].0, pts[0].0);
        for (p, _) in &pts {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let center = nalgebra::center(&lo, &hi);
        let radius = pts
            .iter()
            .map(|(p, rho)| (p - center).norm() + rho)
            .fold(0.0, f64::max)
            * (1.0 + 1e-9);
        Some(CollisionLink {
            name,
            frame,
            frame_from_link,
            shapes,
            capsule,
            spheres,
            bounding_sphere: SphereBound { center, radius },
            meshes: Vec::new(),
        })
    }

    /// This link with the closed meshes its shapes were made from.
    #[must_use]
    pub fn with_meshes(mut self, meshes: Vec<SourceMesh>) -> Self {
        self.meshes = meshes;
        self
    }

    /// Indices of the shapes no closed mesh stands for (primitives, hulls of open meshes):
    /// judged on themselves by the mesh layer.
    pub fn shapes_without_mesh(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.shapes.len()).filter(|s| !self.meshes.iter().any(|m| m.shapes.contains(s)))
    }
}

/// Where the allowed-collision matrix came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AcmSource {
    /// `disable_collisions` of this SRDF file, plus rigidly joined pairs.
    Srdf(String),
    /// Computed as MoveIt's setup assistant does, from this many seeded random states.
    Sampled { samples: usize, seed: u64 },
}

/// A link pair never checked, and why (SRDF reason or `Adjacent`, `Rigid`, `Never`,
/// `Always`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AllowedPair {
    /// Link names.
    pub links: (String, String),
    /// Why the pair is not checked.
    pub reason: String,
}

/// Collision links, checked self-collision pairs and the allowed-collision matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionModel {
    links: Vec<CollisionLink>,
    /// Index pairs `(i, j)`, `i < j`, into `links`, checked for self-collision.
    pairs: Vec<(usize, usize)>,
    allowed: Vec<AllowedPair>,
    acm_source: AcmSource,
}

impl CollisionModel {
    /// Assembles a model: every link pair whose names are not in `allowed` is checked.
    /// Errors name an allowed pair naming no collision link... is not an error (SRDFs list
    /// geometry-less links); a link frame > 6 is.
    pub fn new(
        links: Vec<CollisionLink>,
        allowed: Vec<AllowedPair>,
        acm_source: AcmSource,
    ) -> CoreResult<Self> {
        if let Some(l) = links.iter().find(|l| l.frame > DOF) {
            return Err(CoreError::invalid(
                format!("link '{}'.frame", l.name),
                l.frame,
                "must be <= 6",
            ));
        }
        let is_allowed = |a: &str, b: &str| {
            allowed
                .iter()
                .any(|p| (p.links.0 == a && p.links.1 == b) || (p.links.0 == b && p.links.1 == a))
        };
        let mut pairs = Vec::new();
        for i in 0..links.len() {
            for j in i + 1..links.len() {
                if !is_allowed(&links[i].name, &links[j].name) {
                    pairs.push((i, j));
                }
            }
        }
        Ok(CollisionModel {
            links,
            pairs,
            allowed,
            acm_source,
        })
    }

    /// A copy with an attached object (MoveIt's `AttachedCollisionObject`): `shapes` (poses
    /// in the frame of link `link_name`, which rides on joint frame `frame` at
    /// `frame_from_link`) become a collision link called `object_name`. Its pairs with
    /// `link_name`, with `touch_links` and with the links on the same rigid body (which it
    /// never moves relative to) are allowed; every other pair, and the obstacles, are checked.
    ///
    /// Errors ([`CoreError::InvalidInput`] naming the field): no shapes, or an object name
    /// that is empty or already a link's.
    pub fn with_attached(
        &self,
        link_name: &str,
        (frame, frame_from_link): (usize, Isometry3),
        object_name: &str,
        shapes: Vec<(Isometry3, LinkShape)>,
        touch_links: &[String],
    ) -> CoreResult<Self> {
        if object_name.is_empty() || self.links.iter().any(|l| l.name == object_name) {
            return Err(CoreError::invalid(
                "name",
                object_name,
                "must be non-empty and differ from every collision link's name",
            ));
        }
        let object = CollisionLink::new(object_name.to_owned(), frame, frame_from_link, shapes)
            .ok_or_else(|| {
                CoreError::invalid("shapes", object_name, "an attached object needs a shape")
            })?;
        let mut allowed = self.allowed.clone();
        for l in &self.links {
            let reason = if l.name == link_name {
                "Attached"
            } else if touch_links.contains(&l.name) {
                "Touch"
            } else if l.frame == frame {
                "Rigid"
            } else {
                continue;
            };
            allowed.push(AllowedPair {
                links: (object_name.to_owned(), l.name.clone()),
                reason: reason.to_owned(),
            });
        }
        let mut links = self.links.clone();
        links.push(object);
        CollisionModel::new(links, allowed, self.acm_source.clone())
    }

    /// The links with geometry, in URDF order.
    #[must_use]
    pub fn links(&self) -> &[CollisionLink] {
        &self.links
    }

    /// Link index pairs checked for self-collision.
    #[must_use]
    pub fn pair_indices(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// Link name pairs checked for self-collision.
    #[must_use]
    pub fn collision_pairs(&self) -> Vec<(String, String)> {
        self.pairs
            .iter()
            .map(|&(i, j)| (self.links[i].name.clone(), self.links[j].name.clone()))
            .collect()
    }

    /// The pairs never checked, with their reasons.
    #[must_use]
    pub fn allowed_pairs(&self) -> &[AllowedPair] {
        &self.allowed
    }

    /// Where the allowed-collision matrix came from.
    #[must_use]
    pub fn acm_source(&self) -> &AcmSource {
        &self.acm_source
    }

    /// `world_from_link` of every collision link at `q`.
    #[must_use]
    pub fn link_poses(&self, chain: &SerialChain, q: &JointVector) -> Vec<Isometry3> {
        let f = chain.joint_frames(q);
        self.link_poses_from_frames(&f)
    }

    /// [`Self::link_poses`] from frames of [`SerialChain::joint_frames`].
    #[must_use]
    pub fn link_poses_from_frames(&self, f: &[Isometry3; DOF + 1]) -> Vec<Isometry3> {
        self.links
            .iter()
            .map(|l| f[l.frame.min(DOF)] * l.frame_from_link)
            .collect()
    }
}
