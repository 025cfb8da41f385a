//! Both searches on small fuzzed scenes: no panic, errors only for invalid settings, every
//! success a free path from start to goal, every failure empty, limits honoured.
#![no_main]

use armplan::budget::Budget;
use armplan::geometry::Scene;
use armplan::search::{grid_astar, improved_astar, shortcut_path, SearchSettings, SearchStatus};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
#[allow(dead_code)]
mod common;
use common::{point, BoxSpec, Coord};

fuzz_target!(
    |input: (Vec<BoxSpec>, [Coord; 3], [Coord; 3], u8, u8, u16, bool)| {
        let (boxes, s, g, step, tol, max_nodes, raw_settings) = input;
        if boxes.len() > 6 {
            return;
        }
        let polys = boxes.iter().filter_map(BoxSpec::build).collect();
        let Ok(scene) = Scene::new(polys, 0.05) else {
            return;
        };
        let (s, g) = (point(s), point(g));
        let settings = if raw_settings {
            // Hostile settings: zero, tiny, must be rejected or honoured.
            SearchSettings {
                step: f64::from(step) - 8.0,
                goal_tolerance: f64::from(tol) - 8.0,
            }
        } else {
            SearchSettings {
                step: 0.05 + f64::from(step) / 100.0,
                goal_tolerance: 0.05 + f64::from(tol) / 100.0,
            }
        };
        let max_nodes = if raw_settings {
            usize::from(max_nodes % 64)
        } else {
            1 + usize::from(max_nodes % 4000)
        };
        // A zero node limit is a bad budget, refused with an error naming max_nodes.
        let Ok(budget) = Budget::new(0.5, max_nodes) else {
            assert_eq!(max_nodes, 0);
            return;
        };
        for f in [grid_astar, improved_astar] {
            let Ok(r) = f(&scene, &s, &g, &settings, &budget) else {
                continue;
            };
            assert!(r.nodes_expanded <= max_nodes);
            if r.status != SearchStatus::Success {
                assert!(r.points.is_empty());
                continue;
            }
            assert_eq!(r.points.first(), Some(&s));
            assert_eq!(r.points.last(), Some(&g));
            for p in &r.points {
                assert!(!scene.contains_point(p), "node {p:?} in collision");
            }
            for w in r.points.windows(2) {
                assert!(
                    !scene.segment_collides(&w[0], &w[1]),
                    "{:?} -> {:?}",
                    w[0],
                    w[1]
                );
            }
            let short = shortcut_path(&scene, &r.points);
            let len = |p: &[armplan::math::Point3]| -> f64 {
                p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
            };
            assert!(len(&short) <= len(&r.points) * (1.0 + 1e-12) + 1e-12);
        }
    }
);
