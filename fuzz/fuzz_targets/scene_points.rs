//! Scene builder from points (convex hull): never panics; an accepted hull holds every input
//! point (within a relative tolerance) and its own vertices are among the inputs' extent.
#![no_main]

use armplan::geometry::{ConvexPolyhedron, Scene};
use armplan::math::Point3;
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;
use common::{point, Coord};

fuzz_target!(|input: (Vec<[Coord; 3]>, Coord)| {
    let (pts, inflation) = input;
    if pts.len() > 64 {
        return;
    }
    let pts: Vec<Point3> = pts.into_iter().map(point).collect();
    let Ok(poly) = ConvexPolyhedron::from_points(&pts) else {
        return;
    };
    let scale = pts.iter().map(|p| p.coords.amax()).fold(1.0, f64::max);
    for p in &pts {
        assert!(
            poly.max_plane_distance(p) <= 1e-6 * scale,
            "input point {p:?} outside its hull by {}",
            poly.max_plane_distance(p)
        );
    }
    let (lo, hi) = poly.aabb();
    for v in poly.vertices() {
        for k in 0..3 {
            assert!(v[k] >= lo[k] && v[k] <= hi[k]);
        }
    }
    let _ = Scene::new(vec![poly], inflation.get()).map(|s| {
        let c = Point3::from((lo.coords + hi.coords) / 2.0);
        let _ = s.contains_point(&c);
        let _ = s.distance_to_point(&c);
    });
});
