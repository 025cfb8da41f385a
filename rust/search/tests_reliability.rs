//! Reliability properties of the searches (issue 7): limits and cancellation honoured, the
//! shortcut never lengthens a path and keeps it free, failures carry no path, and the
//! dense-sampling oracle agrees with the exact segment test on every returned path.

use super::test_support::*;
use super::*;
use crate::budget::Budget;
use crate::cancel::CancelFlag;
use crate::geometry::Scene;
use crate::math::{Point3, Vector3};
use proptest::prelude::*;

/// A scene that makes the grid A* expand many nodes: a wide wall between start and goal.
fn wall_scene() -> (Scene, Point3, Point3) {
    let scene = Scene::new(vec![aa_box([0.0, 0.0, 0.0], [200.0, 1.0, 200.0])], 0.5).unwrap();
    (
        scene,
        Point3::new(0.0, -5.0, 0.0),
        Point3::new(0.0, 5.0, 0.0),
    )
}

#[test]
fn a_set_cancel_flag_stops_both_searches() {
    let (scene, s, g) = wall_scene();
    let settings = SearchSettings {
        step: 0.25,
        ..SearchSettings::default()
    };
    let cancel = CancelFlag::new();
    cancel.cancel();
    let budget = Budget::unlimited().with_cancel(cancel);
    let r = grid_astar(&scene, &s, &g, &settings, &budget).unwrap();
    assert_eq!(r.status, SearchStatus::Cancelled);
    assert!(r.points.is_empty());
    assert!(r.nodes_expanded <= 1, "{}", r.nodes_expanded);
    let r = improved_astar(&scene, &s, &g, &settings, &budget).unwrap();
    // The improved A* may finish before its first poll; either way it must not run on.
    assert!(matches!(
        r.status,
        SearchStatus::Cancelled | SearchStatus::Success
    ));
}

#[test]
fn cancel_from_another_thread_stops_a_long_grid_search() {
    let (scene, s, g) = wall_scene();
    let settings = SearchSettings {
        step: 0.1,
        ..SearchSettings::default()
    };
    let cancel = CancelFlag::new();
    let budget = Budget::unlimited().with_cancel(cancel.clone());
    let t0 = std::time::Instant::now();
    let r = std::thread::scope(|sc| {
        let h = sc.spawn(|| grid_astar(&scene, &s, &g, &settings, &budget));
        std::thread::sleep(std::time::Duration::from_millis(100));
        cancel.cancel();
        h.join().unwrap().unwrap()
    });
    let dt = t0.elapsed().as_secs_f64();
    assert_eq!(r.status, SearchStatus::Cancelled);
    assert!(dt < 0.5, "cancel took {dt} s");
}

#[test]
/// Stops at its first budget check past the deadline: within 0.1 s (a loaded 2-core machine
/// running the other tests in parallel preempts it by tens of ms; the check itself is every few
/// expansions).
fn time_limit_is_honoured_within_a_tenth_of_a_second() {
    let (scene, s, g) = wall_scene();
    let limit = 0.3;
    let settings = SearchSettings {
        step: 0.1,
        ..SearchSettings::default()
    };
    let budget = Budget::new(limit, usize::MAX).unwrap();
    let r = grid_astar(&scene, &s, &g, &settings, &budget).unwrap();
    assert_eq!(r.status, SearchStatus::TimeLimit);
    assert!(
        // time_secs counts from the search's start, just after the deadline was set.
        r.time_secs >= limit - 1e-3 && r.time_secs < limit + 0.1,
        "{}",
        r.time_secs
    );
}

#[test]
fn node_limit_is_exact_and_leaves_no_path() {
    let (scene, s, g) = wall_scene();
    for max_nodes in [1, 2, 7, 100, 1000] {
        let settings = SearchSettings {
            step: 0.25,
            ..SearchSettings::default()
        };
        let r = grid_astar(&scene, &s, &g, &settings, &nodes(max_nodes)).unwrap();
        assert_eq!(r.status, SearchStatus::NodeLimit, "max_nodes {max_nodes}");
        assert_eq!(r.nodes_expanded, max_nodes);
        assert!(r.points.is_empty());
        assert_eq!(r.length, 0.0);
    }
}

/// Brute-force oracle for "this polyline is free": sample every segment every `res` and test
/// each sample point against the inflated obstacles (Eq. 3).
fn dense_samples_free(scene: &Scene, points: &[Point3], res: f64) -> bool {
    points.windows(2).all(|w| {
        let d: Vector3 = w[1] - w[0];
        let n = (d.norm() / res).ceil().max(1.0) as usize;
        (0..=n).all(|k| !scene.contains_point(&(w[0] + d * (k as f64 / n as f64))))
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The shortcut keeps endpoints, never lengthens, keeps a free path free, and its result
    /// passes the dense-sampling oracle; search successes pass the oracle too.
    #[test]
    fn shortcut_never_lengthens_and_successes_pass_the_oracle(
        seed in 0u64..1_000_000,
        n in 1usize..20,
        s in prop::array::uniform3(0.0f64..15.0),
        g in prop::array::uniform3(0.0f64..15.0),
    ) {
        let scene = random_boxes(n, 15.0, seed);
        let (s, g) = (Point3::from(s), Point3::from(g));
        let settings = SearchSettings::default();
        for r in [
            grid_astar(&scene, &s, &g, &settings, &nodes(50_000)).unwrap(),
            improved_astar(&scene, &s, &g, &settings, &nodes(50_000)).unwrap(),
        ] {
            if !r.is_success() {
                prop_assert!(r.points.is_empty());
                continue;
            }
            prop_assert!(dense_samples_free(&scene, &r.points, 0.01));
            prop_assert!(r.length + 1e-9 >= (g - s).norm());
            let short = shortcut_path(&scene, &r.points);
            prop_assert_eq!(short.first(), r.points.first());
            prop_assert_eq!(short.last(), r.points.last());
            prop_assert!(path_length(&short) <= path_length(&r.points) + 1e-9);
            assert_free_path(&scene, &short, &s, &g);
            prop_assert!(dense_samples_free(&scene, &short, 0.01));
        }
    }

    /// Limits are honoured on random scenes: never more expansions than `max_nodes`.
    #[test]
    fn expansions_never_exceed_max_nodes(
        seed in 0u64..1_000_000,
        n in 1usize..20,
        max_nodes in 1usize..200,
        s in prop::array::uniform3(0.0f64..15.0),
        g in prop::array::uniform3(0.0f64..15.0),
    ) {
        let scene = random_boxes(n, 15.0, seed);
        let (s, g) = (Point3::from(s), Point3::from(g));
        let settings = SearchSettings { step: 0.5, ..SearchSettings::default() };
        for r in [
            grid_astar(&scene, &s, &g, &settings, &nodes(max_nodes)).unwrap(),
            improved_astar(&scene, &s, &g, &settings, &nodes(max_nodes)).unwrap(),
        ] {
            prop_assert!(r.nodes_expanded <= max_nodes);
            if r.status == SearchStatus::NodeLimit {
                prop_assert_eq!(r.nodes_expanded, max_nodes);
            }
        }
    }

    /// Shortcutting an arbitrary free polyline (a random walk kept only where free) never
    /// lengthens it and stays free.
    #[test]
    fn shortcut_of_any_free_polyline(
        seed in 0u64..1_000_000,
        n in 1usize..15,
        walk in prop::collection::vec(prop::array::uniform3(-2.0f64..2.0), 2..30),
    ) {
        let scene = random_boxes(n, 15.0, seed);
        let mut pts = vec![Point3::new(7.5, 7.5, -3.0)];
        for d in &walk {
            let q = pts[pts.len() - 1] + Vector3::from(*d);
            if !scene.contains_point(&q) && !scene.segment_collides(&pts[pts.len() - 1], &q) {
                pts.push(q);
            }
        }
        let short = shortcut_path(&scene, &pts);
        prop_assert!(path_length(&short) <= path_length(&pts) + 1e-9);
        prop_assert!(short.len() <= pts.len());
        prop_assert!(dense_samples_free(&scene, &short, 0.01));
        for w in short.windows(2) {
            prop_assert!(!scene.segment_collides(&w[0], &w[1]));
        }
    }
}

/// Regression (tests/test_bad_input.py, "search-at-1e12"): past 9e11 the dedupe key saturated,
/// every key node looked like its parent, and the improved A* returned NO_PATH after one
/// expansion around a single box.
#[test]
fn improved_astar_works_far_from_the_origin() {
    // Up to the core's coordinate bound (±1e15, `math::MAX_ABS_COORD`); beyond it the scene
    // builder refuses the obstacle instead of overflowing.
    assert!(crate::geometry::ConvexPolyhedron::from_box(
        &Point3::new(1e30, 0.0, 0.0),
        &crate::math::Vector3::new(1e25, 1e25, 1e25),
        &crate::math::Rotation3::identity(),
    )
    .is_err());
    for (c, size) in [(1e12, 1e9), (-1e12, 1e8), (9e14, 1e13)] {
        let scene = Scene::new(vec![aa_box([c, 0.0, 0.0], [size; 3])], 0.0).unwrap();
        let (s, g) = (
            Point3::new(c - size, 0.0, 0.0),
            Point3::new(c + size, 0.0, 0.0),
        );
        let settings = SearchSettings {
            step: size / 10.0,
            goal_tolerance: size / 10.0,
        };
        let r = improved_astar(&scene, &s, &g, &settings, &budget()).unwrap();
        assert_eq!(r.status, SearchStatus::Success, "box {size} at {c}");
        assert_free_path(&scene, &r.points, &s, &g);
    }
}
