//! The robot's own collision model, read from its description: every link's `<collision>`
//! geometry as convex shapes (hulls of meshes, primitives), conservative bounds in front of
//! them (a sphere, a capsule and a sphere chain per link), links fixed beyond the flange
//! (sensor, gripper) riding on the last joint, and the allowed-collision matrix (SRDF, or
//! computed as MoveIt's setup assistant does). Queries are pure functions of
//! (model, chain, q, scene): signed distances with witness points on the exact shapes.
//!
//! ```no_run
//! use std::path::Path;
//! use armplan::robot::{load_urdf, UrdfOptions};
//!
//! let robot = load_urdf(Path::new("ur5_robotiq.urdf"), &UrdfOptions::default()).unwrap();
//! let q = [0.0, -1.2, 1.0, -1.4, -1.57, 0.0];
//! let poses = robot.collision.link_poses(&robot.chain, &q);
//! let self_gaps = robot.collision.self_clearances(&poses, 0.05);
//! assert!(self_gaps.iter().all(|g| g.gap.distance_m > 0.0));
//! ```

mod acm;
mod bounds;
mod clearance;
mod collision_model;
mod convex_hull;
mod link_mesh;
mod link_shape;
mod mesh_bvh;
mod mesh_distance;
mod mesh_file;
mod obb;
mod signed_distance_convex_convex;
mod sphere_cover;
mod sphere_model;
mod support_map_hull;
mod triangle_distance;
mod urdf_collision;
mod urdf_tree;

#[cfg(test)]
mod tests;

pub use acm::{sampled_allowed_pairs, srdf_disabled_pairs, ACM_SEED, DEFAULT_ACM_SAMPLES};
pub use bounds::{fit_capsule, spheres_covering, CapsuleBound, SphereBound};
pub use clearance::{Other, PairClearance, StateClearance};
pub use collision_model::{AcmSource, AllowedPair, CollisionLink, CollisionModel, SourceMesh};
pub use convex_hull::solid_hull;
pub use link_mesh::{LinkMesh, MeshGap, MeshSpec};
pub use link_shape::{LinkShape, ShapeSpec};
pub use mesh_distance::PairWitnesses;
pub use mesh_file::{load_mesh, TriangleMesh};
pub use signed_distance_convex_convex::{signed_distance, Gap, Posed};
pub use sphere_cover::{
    cover_capsule, cover_points, enclosing_ball, PointHull, SphereCover, SphereCoverSettings,
};
pub use sphere_model::{BodyReach, PlacedSpheres, SphereModel, COARSE_PLANES};
pub use urdf_collision::{
    load_urdf, load_urdf_str, resolve_mesh_path, Decomposition, LoadedRobot, SrdfChoice,
    UrdfOptions,
};
pub use urdf_tree::{attachments, discover_chain, Attachment};
