//! Scene builder from half-spaces: never panics; every accepted polyhedron is a closed convex
//! solid whose vertices satisfy every plane, and a scene of them answers queries.
#![no_main]

use armplan::geometry::{ConvexPolyhedron, Plane, Scene};
use armplan::math::Vector3;
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;
use common::{point, Coord};

fuzz_target!(|input: (Vec<([Coord; 3], Coord)>, Coord, [Coord; 3])| {
    let (rows, inflation, q) = input;
    if rows.len() > 40 {
        return;
    }
    let planes: Vec<Plane> = rows
        .iter()
        .map(|(n, d)| Plane {
            normal: Vector3::new(n[0].get(), n[1].get(), n[2].get()),
            offset: d.get(),
        })
        .collect();
    let Ok(poly) = ConvexPolyhedron::from_planes(&planes) else {
        return;
    };
    let scale = poly
        .vertices()
        .iter()
        .map(|v| v.coords.amax())
        .fold(1.0, f64::max);
    assert!(poly.vertices().len() >= 4);
    assert!(poly.planes().len() >= 4);
    for v in poly.vertices() {
        assert!(v.coords.iter().all(|x| x.is_finite()));
        for p in poly.planes() {
            assert!(
                p.signed_distance(v) <= 1e-6 * scale,
                "vertex {v:?} outside {p:?}"
            );
        }
    }
    let Ok(scene) = Scene::new(vec![poly], inflation.get()) else {
        return;
    };
    let q = point(q);
    let inside = scene.contains_point(&q);
    let _ = scene.distance_to_point(&q);
    if inside && q.coords.iter().all(|x| x.is_finite()) {
        // Inflation moves every raw face plane out by the margin (sharp corners move further,
        // so the Euclidean distance is unbounded): inside the inflated shape means behind
        // every raw plane shifted by the margin.
        let raw = &scene.obstacles()[0].raw;
        let t = raw.max_plane_distance(&q);
        assert!(
            t <= scene.inflation() + 1e-6 * scale.max(q.coords.amax()).max(scene.inflation()),
            "{t} > inflation {}",
            scene.inflation()
        );
    }
});
