//! What several criterion benches build alike (each bench is its own crate: `#[path]`-included).

use armplan::geometry::{ConvexPolyhedron, Scene};
use armplan::math::{Point3, Rotation3, Vector3};

/// Axis-aligned boxes `(centre, size)` as a scene inflated by `inflation`.
pub fn boxes_scene(boxes: &[([f64; 3], [f64; 3])], inflation: f64) -> Scene {
    let obstacles = boxes
        .iter()
        .map(|(c, s)| {
            ConvexPolyhedron::from_box(
                &Point3::from(*c),
                &Vector3::from(*s),
                &Rotation3::identity(),
            )
            .expect("a box")
        })
        .collect();
    Scene::new(obstacles, inflation).expect("a scene")
}
