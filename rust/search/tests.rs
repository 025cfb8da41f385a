//! Tests across both searches: paper scenes, statuses, determinism, random scenes and the
//! visibility-graph reference for path length.

use super::test_support::*;
use super::*;
use crate::budget::Budget;
use crate::geometry::Scene;
use crate::math::Point3;
use proptest::prelude::*;

type SearchFn =
    fn(&Scene, &Point3, &Point3, &SearchSettings, &Budget) -> crate::CoreResult<SearchResult>;
const BOTH: [(&str, SearchFn); 2] = [("grid", grid_astar), ("improved", improved_astar)];

/// Table II, improved A*: nodes searched.
const PAPER_IMPROVED_NODES: [usize; 4] = [40, 82, 89, 138];

#[test]
fn table1_paths_are_free_short_and_cheap() {
    let settings = SearchSettings::default();
    for (env, paper_nodes) in TABLE1.iter().zip(PAPER_IMPROVED_NODES) {
        let scene = env.scene();
        let (s, g) = (env.start(), env.goal());
        let grid = grid_astar(&scene, &s, &g, &settings, &budget()).unwrap();
        let imp = improved_astar(&scene, &s, &g, &settings, &budget()).unwrap();
        assert_eq!(grid.status, SearchStatus::Success, "{}", env.name);
        assert_eq!(imp.status, SearchStatus::Success, "{}", env.name);
        assert_free_path(&scene, &grid.points, &s, &g);
        assert_free_path(&scene, &imp.points, &s, &g);
        let reference = visibility_reference(&scene, &s, &g, 40);
        eprintln!(
            "{}: grid {} nodes len {:.3}; improved {} nodes ({} gen) len {:.3}; reference {:.3}",
            env.name,
            grid.nodes_expanded,
            grid.length,
            imp.nodes_expanded,
            imp.nodes_generated,
            imp.length,
            reference
        );
        assert!(imp.nodes_expanded <= paper_nodes, "{}", env.name);
        assert!(
            imp.nodes_expanded * 10 <= grid.nodes_expanded,
            "{}",
            env.name
        );
        assert!(imp.length <= grid.length + 1e-9, "{}", env.name);
        assert!(
            imp.length <= NEAR_SHORTEST * reference,
            "{}: {} vs {reference}",
            env.name,
            imp.length
        );
    }
}

/// The improved A*'s paths are within 1% of the visibility-graph reference (issue 12).
const NEAR_SHORTEST: f64 = 1.01;

/// Table III (Table V's cases): free, within 1% of the reference, far fewer nodes than the
/// grid A*.
#[test]
fn table3_paths_are_free_and_near_shortest() {
    let settings = SearchSettings::default();
    for case in table3() {
        let (scene, s, g) = (&case.scene, case.start, case.goal);
        let imp = improved_astar(scene, &s, &g, &settings, &budget()).unwrap();
        assert_eq!(imp.status, SearchStatus::Success, "{}", case.name);
        assert_free_path(scene, &imp.points, &s, &g);
        let reference = visibility_reference(scene, &s, &g, 24);
        eprintln!(
            "{}: improved {} nodes ({} gen, {} checks, {:.1} us) len {:.4}; reference {:.4}; ratio {:.4}",
            case.name,
            imp.nodes_expanded,
            imp.nodes_generated,
            imp.collision_checks,
            imp.time_secs * 1e6,
            imp.length,
            reference,
            imp.length / reference
        );
        assert!(
            imp.length <= NEAR_SHORTEST * reference,
            "{}: {} vs {reference}",
            case.name,
            imp.length
        );
    }
}

#[test]
fn start_and_goal_in_collision() {
    let env = &TABLE1[0];
    let scene = env.scene();
    let inside = Point3::new(30.0, 25.0, 34.0);
    for (name, f) in BOTH {
        let r = f(
            &scene,
            &inside,
            &env.goal(),
            &SearchSettings::default(),
            &budget(),
        )
        .unwrap();
        assert_eq!(r.status, SearchStatus::StartInCollision, "{name}");
        assert!(r.points.is_empty());
        let r = f(
            &scene,
            &env.start(),
            &inside,
            &SearchSettings::default(),
            &budget(),
        )
        .unwrap();
        assert_eq!(r.status, SearchStatus::GoalInCollision, "{name}");
    }
}

#[test]
fn enclosed_goal_has_no_path() {
    let goal = [10.0, 10.0, 10.0];
    let scene = Scene::new(enclosure(goal, 2.0), 0.5).unwrap();
    let start = Point3::new(0.0, 0.0, 0.0);
    for (name, f) in BOTH {
        let r = f(
            &scene,
            &start,
            &Point3::from(goal),
            &SearchSettings::default(),
            &budget(),
        )
        .unwrap();
        assert_eq!(r.status, SearchStatus::NoPath, "{name}");
        assert!(r.time_secs < 2.0, "{name}: {}", r.time_secs);
    }
}

#[test]
fn tiny_node_budget_hits_the_limit() {
    let env = &TABLE1[3];
    let scene = env.scene();
    let settings = SearchSettings::default();
    for (name, f) in BOTH {
        let r = f(&scene, &env.start(), &env.goal(), &settings, &nodes(3)).unwrap();
        assert_eq!(r.status, SearchStatus::NodeLimit, "{name}");
        assert_eq!(r.nodes_expanded, 3, "{name}");
    }
}

#[test]
fn bad_input_is_an_error_naming_the_argument() {
    let scene = TABLE1[0].scene();
    let nan = Point3::new(f64::NAN, 0.0, 0.0);
    for (_, f) in BOTH {
        let e = f(
            &scene,
            &nan,
            &TABLE1[0].goal(),
            &SearchSettings::default(),
            &budget(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("start"), "{e}");
        let bad = SearchSettings {
            step: -1.0,
            ..SearchSettings::default()
        };
        let e = f(
            &scene,
            &TABLE1[0].start(),
            &TABLE1[0].goal(),
            &bad,
            &budget(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("step"), "{e}");
    }
}

#[test]
fn same_input_same_output() {
    for env in &TABLE1 {
        let scene = env.scene();
        for (name, f) in BOTH {
            let a = f(
                &scene,
                &env.start(),
                &env.goal(),
                &SearchSettings::default(),
                &budget(),
            )
            .unwrap();
            let b = f(
                &scene,
                &env.start(),
                &env.goal(),
                &SearchSettings::default(),
                &budget(),
            )
            .unwrap();
            assert_eq!(a.points, b.points, "{name}");
            assert_eq!(a.nodes_expanded, b.nodes_expanded);
            assert_eq!(a.nodes_generated, b.nodes_generated);
            assert_eq!(a.collision_checks, b.collision_checks);
        }
    }
}

#[test]
fn empty_scene_and_start_at_goal() {
    let scene = Scene::new(vec![], 0.5).unwrap();
    let (s, g) = (Point3::new(0.0, 0.0, 0.0), Point3::new(3.5, 1.2, -2.0));
    for (name, f) in BOTH {
        let r = f(&scene, &s, &g, &SearchSettings::default(), &budget()).unwrap();
        assert_eq!(r.status, SearchStatus::Success, "{name}");
        assert_free_path(&scene, &r.points, &s, &g);
        let r = f(&scene, &s, &s, &SearchSettings::default(), &budget()).unwrap();
        assert_eq!(r.status, SearchStatus::Success, "{name}");
        assert!(r.length == 0.0);
    }
}

/// Random 3-box scenes (often overlapping) where the straight segment is blocked: the
/// improved A* is never longer than the grid A* and within 1% of the visibility-graph
/// reference on every one (issue 12).
#[test]
fn random_three_box_scenes_near_shortest() {
    let mut checked = 0;
    let mut over = Vec::new();
    let mut worst = (0, 0.0_f64);
    for seed in 0..200u64 {
        let scene = random_boxes(3, 8.0, seed);
        let (s, g) = (Point3::new(-2.0, 4.0, 4.0), Point3::new(10.0, 4.0, 4.0));
        if scene.contains_point(&s) || scene.contains_point(&g) || !scene.segment_collides(&s, &g) {
            continue;
        }
        let settings = SearchSettings::default();
        let imp = improved_astar(&scene, &s, &g, &settings, &budget()).unwrap();
        let grid = grid_astar(&scene, &s, &g, &settings, &budget()).unwrap();
        assert_eq!(imp.status, SearchStatus::Success, "seed {seed}");
        assert_free_path(&scene, &imp.points, &s, &g);
        let reference = visibility_reference(&scene, &s, &g, 24);
        let ratio = imp.length / reference;
        if ratio > worst.1 {
            worst = (seed, ratio);
        }
        if ratio > NEAR_SHORTEST {
            over.push((seed, ratio));
        }
        if grid.is_success() {
            assert!(imp.length <= grid.length + 1e-9, "seed {seed}");
        }
        checked += 1;
    }
    eprintln!("{checked} blocked scenes; worst (seed, ratio) {worst:?}; over 1%: {over:?}");
    assert!(checked >= 80, "only {checked} blocked scenes");
    assert!(over.is_empty(), "over 1%: {over:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    /// Every success on a random scene is a free path from start to goal.
    #[test]
    fn random_scene_successes_are_free(
        seed in 0u64..1_000_000,
        n in 1usize..25,
        s in prop::array::uniform3(0.0f64..15.0),
        g in prop::array::uniform3(0.0f64..15.0),
    ) {
        let scene = random_boxes(n, 15.0, seed);
        let (s, g) = (Point3::from(s), Point3::from(g));
        for (_, f) in BOTH {
            let r = f(&scene, &s, &g, &SearchSettings::default(), &nodes(200_000)).unwrap();
            if r.is_success() {
                assert_free_path(&scene, &r.points, &s, &g);
            }
        }
    }
}
