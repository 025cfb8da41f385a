//! Obstacles and the queries on them: convex polyhedra (half-spaces, inflation, Eq. 2-3) and
//! their construction (boxes, hulls, round primitives, clipped half-spaces, decompositions),
//! segment tests and distances, and the [`Scene`] that holds many obstacles behind a BVH.
//!
//! One file per operation and shape pair, after parry's layout.

mod convex_decomposition;
mod distance_bound_spheres_box;
mod distance_bound_spheres_polyhedron;
mod distance_bound_spheres_spheres;
mod distance_segment_box;
mod distance_segment_polyhedron;
mod distance_segment_segment;
mod intersection_test_segment_polyhedron;
mod polyhedron;
mod primitives;
mod scene;
mod scene_acm;

pub use convex_decomposition::{convex_decomposition, VHACD_RESOLUTION};
pub use distance_bound_spheres_box::{distance_bound_spheres_box, OrientedBox};
pub use distance_bound_spheres_polyhedron::{
    distance_bound_spheres_polyhedron, HalfSpaces, SphereSoa, SPHERE_LANES,
};
pub use distance_bound_spheres_spheres::distance_bound_spheres_spheres;
pub use distance_segment_box::distance_segment_box;
pub use distance_segment_polyhedron::{
    distance_point_polyhedron, distance_segment_polyhedron, SignedDistance,
};
pub use distance_segment_segment::{distance_capsule_capsule, distance_segment_segment};
pub use intersection_test_segment_polyhedron::{
    intersection_test_segment_polyhedron, segment_polyhedron_interval,
};
pub use polyhedron::{ConvexPolyhedron, Plane};
pub use primitives::{HALF_SPACE_CLIP_HALF_EXTENT_M, ROUND_FACETS, SPHERE_SUBDIVISIONS};
pub(crate) use scene::SegmentSlab;
pub use scene::{box_box_distance, Obstacle, Scene, SegmentHit};
pub use scene_acm::SceneAcm;
