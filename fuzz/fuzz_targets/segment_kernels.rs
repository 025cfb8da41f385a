//! Segment kernels against each other and a sampling oracle: the exact segment test, the
//! segment interval and the signed segment distance of one polyhedron must agree.
#![no_main]

use armplan::geometry::{
    distance_segment_polyhedron, intersection_test_segment_polyhedron, segment_polyhedron_interval,
    Scene,
};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;
use common::{point, BoxSpec, Coord};

fuzz_target!(|input: (BoxSpec, [Coord; 3], [Coord; 3])| {
    let (spec, a, b) = input;
    let Some(poly) = spec.build() else {
        return;
    };
    let (p0, p1) = (point(a), point(b));
    let finite = p0
        .coords
        .iter()
        .chain(p1.coords.iter())
        .all(|x| x.is_finite());
    let hit = intersection_test_segment_polyhedron(&p0, &p1, &poly);
    let interval = segment_polyhedron_interval(&p0, &p1, &poly);
    assert_eq!(hit, interval.is_some());
    let d = distance_segment_polyhedron(&p0, &p1, &poly);
    if !finite {
        return;
    }
    let len = (p1 - p0).norm();
    if !(len.is_finite() && len < 1e6) {
        return;
    }
    if let Some((t0, t1)) = interval {
        assert!((0.0..=1.0).contains(&t0) && (0.0..=1.0).contains(&t1) && t0 < t1);
        // The interval's midpoint is inside (strictly, up to rounding).
        let m = p0 + (p1 - p0) * (0.5 * (t0 + t1));
        assert!(poly.max_plane_distance(&m) <= 1e-9 * (1.0 + len), "{m:?}");
        assert!(
            d.distance <= 1e-9 * (1.0 + len),
            "hit but distance {}",
            d.distance
        );
    } else {
        // No hit: no sample of the segment is deeper than rounding inside.
        for k in 0..=64 {
            let x = p0 + (p1 - p0) * (f64::from(k) / 64.0);
            assert!(
                poly.max_plane_distance(&x) >= -1e-9 * (1.0 + len),
                "sample {x:?} inside"
            );
        }
        assert!(
            d.distance >= -1e-9 * (1.0 + len),
            "no hit but distance {}",
            d.distance
        );
    }
    // When apart the reported distance never exceeds the gap of the reported points (it is
    // never farther than the truth); near the obstacle (GJK) the points realise it. Far away
    // the kernel returns a conservative plane bound on purpose (found: 2.3e105 vs 3.1e105).
    // (Below 1e150 so the oracle's own norm cannot overflow: a 6.7e294 gap once did.)
    if d.distance > 0.0 && d.distance < 1e150 {
        let gap = (d.point_on_query - d.point_on_obstacle).norm();
        assert!(
            d.distance <= gap * (1.0 + 1e-9) + 1e-7 * (1.0 + len),
            "{gap} vs {}",
            d.distance
        );
        let reach = p0.coords.amax().max(p1.coords.amax());
        if reach < 1e3 {
            assert!(
                (gap - d.distance).abs() <= 1e-7 * (1.0 + len),
                "{gap} vs {}",
                d.distance
            );
        }
    }
    // The scene wrapper agrees with the kernel.
    if let Ok(scene) = Scene::new(vec![poly], 0.0) {
        assert_eq!(scene.segment_collides(&p0, &p1), hit);
    }
});
