//! The per-scene search cache (scene_cache.rs): a query gives the same result on a fresh
//! scene, on one warmed by itself or by other queries, and on threads sharing one scene; its
//! flat segment tests agree with the scene's; and the paths stay clear of the boxes by an
//! independent dense check.

use super::test_support::*;
use super::*;
use crate::geometry::Scene;
use crate::math::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Table I, Table III and blocked random three-box scenes, with their queries.
fn cases() -> Vec<(String, Scene, Point3, Point3)> {
    let mut out: Vec<(String, Scene, Point3, Point3)> = TABLE1
        .iter()
        .map(|e| (e.name.to_string(), e.scene(), e.start(), e.goal()))
        .collect();
    for c in table3() {
        out.push((c.name, c.scene, c.start, c.goal));
    }
    for seed in 0..40u64 {
        let scene = random_boxes(3, 8.0, seed);
        let (s, g) = (Point3::new(-2.0, 4.0, 4.0), Point3::new(10.0, 4.0, 4.0));
        if !scene.contains_point(&s) && !scene.contains_point(&g) && scene.segment_collides(&s, &g)
        {
            out.push((format!("random{seed}"), scene, s, g));
        }
    }
    out
}

/// Everything but the wall-clock time.
fn same(a: &SearchResult, b: &SearchResult, what: &str) {
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.points, b.points, "{what}");
    assert_eq!(a.nodes_expanded, b.nodes_expanded, "{what}");
    assert_eq!(a.nodes_generated, b.nodes_generated, "{what}");
    assert_eq!(a.collision_checks, b.collision_checks, "{what}");
    assert_eq!(a.length.to_bits(), b.length.to_bits(), "{what}");
}

/// The improved A* (over the scene's site graph on these scenes).
fn run(scene: &Scene, s: &Point3, g: &Point3) -> SearchResult {
    improved_astar(scene, s, g, &SearchSettings::default(), &budget()).unwrap()
}

/// The key-node search, which stores segment answers in the cache.
fn run_key_nodes(scene: &Scene, s: &Point3, g: &Point3) -> SearchResult {
    key_node_astar(scene, s, g, &SearchSettings::default(), &budget()).unwrap()
}

/// A search of a scene from a start to a goal.
type Run = fn(&Scene, &Point3, &Point3) -> SearchResult;

/// Both, as (name, search).
const SEARCHES: [(&str, Run); 2] = [("sites", run), ("key nodes", run_key_nodes)];

/// A scene with the same obstacles and an empty cache.
fn fresh(scene: &Scene) -> Scene {
    let raw = scene.obstacles().iter().map(|o| o.raw.clone()).collect();
    Scene::new(raw, scene.inflation()).unwrap()
}

#[test]
fn first_and_cached_queries_agree() {
    let mut stored_somewhere = false;
    for (name, scene, s, g) in cases() {
        for (search, run) in SEARCHES {
            let what = format!("{name} ({search})");
            let first = run(&scene, &s, &g);
            let entries = scene.search_cache().entries();
            stored_somewhere |= entries.0 + entries.1 > 0;
            let cached = run(&scene, &s, &g);
            same(&first, &cached, &what);
            // A clone starts with an empty cache and still agrees.
            same(&first, &run(&scene.clone(), &s, &g), &what);
            // Nothing is stored twice: a repeated query finds all it needs.
            assert_eq!(scene.search_cache().entries(), entries, "{what}");
        }
    }
    assert!(stored_somewhere, "the cache was never used");
}

/// Answers stored by other queries (other start, other goal) change nothing.
#[test]
fn a_cache_warmed_by_other_queries_gives_the_same_result() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for ((name, scene, s, g), (_, run)) in
        cases().into_iter().step_by(3).zip(SEARCHES.iter().cycle())
    {
        let cold = run(&fresh(&scene), &s, &g);
        for _ in 0..4 {
            let jitter = Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            let _ = run(&scene, &(s + jitter), &(g - jitter));
        }
        same(&cold, &run(&scene, &s, &g), &name);
    }
}

/// Two threads filling one scene's cache at once, in opposite orders, get the results a
/// fresh scene gives.
#[test]
fn threads_sharing_a_scene_agree() {
    for (name, scene, s, g) in cases().into_iter().take(8) {
        let queries: Vec<(Point3, Point3)> = (0..6)
            .map(|k| {
                let d = Vector3::new(0.3 * k as f64, -0.2 * k as f64, 0.1 * k as f64);
                (s + d, g - d)
            })
            .collect();
        let expected: Vec<SearchResult> = queries
            .iter()
            .map(|(a, b)| run(&fresh(&scene), a, b))
            .collect();
        std::thread::scope(|t| {
            let forward = t.spawn(|| {
                queries
                    .iter()
                    .map(|(a, b)| run(&scene, a, b))
                    .collect::<Vec<_>>()
            });
            let backward = t.spawn(|| {
                let mut r: Vec<_> = queries
                    .iter()
                    .rev()
                    .map(|(a, b)| run(&scene, a, b))
                    .collect();
                r.reverse();
                r
            });
            for got in [forward.join().unwrap(), backward.join().unwrap()] {
                for (k, (e, r)) in expected.iter().zip(&got).enumerate() {
                    same(e, r, &format!("{name} query {k}"));
                }
            }
        });
    }
}

/// The cache's flat scan answers as the scene's BVH does.
#[test]
fn flat_segment_tests_match_the_scene() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for seed in 0..6u64 {
        let scene = random_boxes(20, 15.0, seed);
        let cache = scene.search_cache();
        for _ in 0..2000 {
            let p = Point3::new(
                rng.gen_range(-2.0..17.0),
                rng.gen_range(-2.0..17.0),
                rng.gen_range(-2.0..17.0),
            );
            let q = p + Vector3::new(
                rng.gen_range(-8.0..8.0),
                rng.gen_range(-8.0..8.0),
                rng.gen_range(-8.0..8.0),
            );
            assert_eq!(
                cache.segment_collides(&scene, &p, &q),
                scene.segment_collides(&p, &q)
            );
            assert_eq!(
                cache.obstacle_containing(&scene, &p),
                scene.obstacle_containing(&p)
            );
            let (a, b) = (
                cache.first_segment_hit(&scene, &p, &q),
                scene.first_segment_hit(&p, &q),
            );
            assert_eq!(a.map(|h| h.t_enter), b.map(|h| h.t_enter));
        }
    }
}

/// Dense samples along every path segment (spacing 1e-3) are outside every box grown by the
/// margin, judged from the raw boxes' corners alone (no plane, clip or BVH of the planner).
#[test]
fn paths_clear_the_boxes_by_dense_sampling() {
    for (name, scene, s, g) in cases() {
        let r = run(&scene, &s, &g);
        assert!(r.is_success(), "{name}: {:?}", r.status);
        assert_eq!(r.points.first(), Some(&s), "{name}");
        assert_eq!(r.points.last(), Some(&g), "{name}");
        let m = scene.inflation();
        let boxes: Vec<([f64; 3], [f64; 3])> = scene
            .obstacles()
            .iter()
            .map(|o| {
                let v = o.raw.vertices();
                let lo = std::array::from_fn(|k| v.iter().map(|p| p[k]).fold(f64::MAX, f64::min));
                let hi = std::array::from_fn(|k| v.iter().map(|p| p[k]).fold(f64::MIN, f64::max));
                (lo, hi)
            })
            .collect();
        for w in r.points.windows(2) {
            let n = ((w[1] - w[0]).norm() / 1e-3).ceil().max(1.0) as usize;
            for k in 0..=n {
                let p = w[0] + (w[1] - w[0]) * (k as f64 / n as f64);
                for (lo, hi) in &boxes {
                    let depth = (0..3)
                        .map(|a| (p[a] - (lo[a] - m)).min((hi[a] + m) - p[a]))
                        .fold(f64::INFINITY, f64::min);
                    assert!(depth <= 1e-9, "{name}: {p:?} is {depth} inside a box");
                }
            }
        }
    }
}

/// Scenes of up to 48 obstacles have a site graph; larger ones none, and there the improved
/// A* is the key-node search, result for result.
#[test]
fn large_scenes_use_the_key_node_search() {
    let small = random_boxes(20, 15.0, 3);
    assert!(small.search_cache().site_graph(&small).is_some());
    let (s, g) = (Point3::new(-5.0, -5.0, -5.0), Point3::new(36.0, 36.0, 36.0));
    let large = random_boxes(60, 30.0, 3);
    assert!(large.search_cache().site_graph(&large).is_none());
    let (a, b) = (run(&large, &s, &g), run_key_nodes(&fresh(&large), &s, &g));
    assert!(a.is_success(), "{:?}", a.status);
    same(&a, &b, "60 boxes");
}
