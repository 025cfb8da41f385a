//! Criterion benches of the end-effector searches: both algorithms on the four Table I
//! environments, and the improved A* on seeded random box worlds of 10, 100 and 1000 boxes at
//! constant density with queries of the same length (scaling).
//!
//! `cargo bench --bench search -- --warm-up-time 0.5 --measurement-time 2`

use armplan::budget::Budget;
use armplan::geometry::Scene;
use armplan::math::Point3;
use armplan::search::{grid_astar, improved_astar, SearchSettings};
use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion};

#[path = "support/mod.rs"]
mod support;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Env = ([f64; 3], [f64; 3], Vec<([f64; 3], [f64; 3])>);

/// Table I (from `paper_table1.json`).
fn table1() -> Vec<(&'static str, Env)> {
    let wall = [19.0, 3.0, 11.0];
    let small = [11.0, 3.0, 9.0];
    let big = [15.0, 3.0, 15.0];
    let s = [30.0, 15.0, 34.0];
    vec![
        (
            "env1",
            (s, [30.0, 35.0, 34.0], vec![([30.0, 25.0, 34.0], wall)]),
        ),
        (
            "env2",
            (
                s,
                [30.0, 42.0, 35.0],
                vec![([30.0, 24.0, 34.25], wall), ([30.0, 33.0, 34.75], wall)],
            ),
        ),
        (
            "env3",
            (
                s,
                [28.0, 50.0, 34.0],
                vec![
                    ([29.5, 23.75, 34.0], wall),
                    ([29.0, 32.5, 34.0], wall),
                    ([28.5, 41.25, 34.0], small),
                ],
            ),
        ),
        (
            "env4",
            (
                s,
                [31.0, 50.0, 32.0],
                vec![
                    ([30.25, 22.0, 33.5], wall),
                    ([30.5, 29.0, 33.25], wall),
                    ([30.5, 36.0, 32.75], small),
                    ([30.75, 43.0, 32.5], big),
                ],
            ),
        ),
    ]
}

/// Axis-aligned boxes `(centre, size)` as a scene (inflated by 0.5, as this bench's searches need).
fn boxes_scene(boxes: &[([f64; 3], [f64; 3])]) -> Scene {
    support::boxes_scene(boxes, 0.5)
}

/// `n` boxes (sizes 1..4) in a cube whose side grows as n^(1/3) (constant density, ~10 boxes
/// per 20³), and a 20-long query through its centre with free ends whose straight segment
/// is blocked (so every world asks for a detour of similar length).
pub fn random_world(n: usize, seed: u64) -> (Scene, Point3, Point3) {
    let side = 20.0 * (n as f64 / 10.0).cbrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let boxes: Vec<_> = (0..n)
        .map(|_| {
            (
                [
                    rng.gen_range(0.0..side),
                    rng.gen_range(0.0..side),
                    rng.gen_range(0.0..side),
                ],
                [
                    rng.gen_range(1.0..4.0),
                    rng.gen_range(1.0..4.0),
                    rng.gen_range(1.0..4.0),
                ],
            )
        })
        .collect();
    let scene = boxes_scene(&boxes);
    let c = side / 2.0;
    let mut dz = 0.0;
    loop {
        let (s, g) = (
            Point3::new(c - 10.0, c, c + dz),
            Point3::new(c + 10.0, c, c + dz),
        );
        if !scene.contains_point(&s) && !scene.contains_point(&g) && scene.segment_collides(&s, &g)
        {
            return (scene, s, g);
        }
        dz += 0.37;
    }
}

fn bench_table1(c: &mut Criterion) {
    let settings = SearchSettings::default();
    let mut group = c.benchmark_group("table1");
    for (name, (s, g, boxes)) in table1() {
        let scene = boxes_scene(&boxes);
        let (s, g) = (Point3::from(s), Point3::from(g));
        let imp = improved_astar(&scene, &s, &g, &settings, &Budget::unlimited()).expect("valid");
        let grid = grid_astar(&scene, &s, &g, &settings, &Budget::unlimited()).expect("valid");
        eprintln!(
            "{name}: improved {} nodes, length {:.3}; grid {} nodes, length {:.3}",
            imp.nodes_expanded, imp.length, grid.nodes_expanded, grid.length
        );
        group.bench_function(format!("improved/{name}"), |b| {
            b.iter(|| improved_astar(black_box(&scene), &s, &g, &settings, &Budget::unlimited()))
        });
        bench_cold(&mut group, name, &scene, &s, &g);
        group.bench_function(format!("grid/{name}"), |b| {
            b.iter(|| grid_astar(black_box(&scene), &s, &g, &settings, &Budget::unlimited()))
        });
    }
    group.finish();
}

/// Table III's cases (from the package's `paper_table3.json`, the scenes
/// `benches/test_search_bench.py` times from Python).
fn table3() -> Vec<(String, Env)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/python/armplan/data/paper_table3.json"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("data file")).expect("json");
    let xyz = |v: &serde_json::Value| -> [f64; 3] {
        std::array::from_fn(|k| v[k].as_f64().expect("number"))
    };
    let mut out = Vec::new();
    for env in doc["envs"].as_object().expect("envs").values() {
        let boxes: Vec<([f64; 3], [f64; 3])> = env["boxes"]
            .as_array()
            .expect("boxes")
            .iter()
            .map(|b| (xyz(&b["center"]), xyz(&b["size"])))
            .collect();
        for (name, case) in env["cases"].as_object().expect("cases") {
            out.push((
                name.clone(),
                (xyz(&case["start"]), xyz(&case["goal"]), boxes.clone()),
            ));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn bench_table3(c: &mut Criterion) {
    let settings = SearchSettings::default();
    let mut group = c.benchmark_group("table3");
    for (name, (s, g, boxes)) in table3() {
        let scene = boxes_scene(&boxes);
        let (s, g) = (Point3::from(s), Point3::from(g));
        let imp = improved_astar(&scene, &s, &g, &settings, &Budget::unlimited()).expect("valid");
        eprintln!(
            "{name}: improved {} nodes, {} checks, length {:.3}",
            imp.nodes_expanded, imp.collision_checks, imp.length
        );
        group.bench_function(format!("improved/{name}"), |b| {
            b.iter(|| improved_astar(black_box(&scene), &s, &g, &settings, &Budget::unlimited()))
        });
        bench_cold(&mut group, &name, &scene, &s, &g);
    }
    group.finish();
}

/// The first query on a scene (its search cache built during the query): each iteration
/// runs on a clone, whose cache starts empty (the clone is made and dropped outside the
/// timing). `improved/...` is every later query of the same kind on a warm scene.
fn bench_cold(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    scene: &Scene,
    s: &Point3,
    g: &Point3,
) {
    let settings = SearchSettings::default();
    group.bench_function(format!("improved_first_query/{name}"), |b| {
        b.iter_batched_ref(
            || scene.clone(),
            |fresh| improved_astar(black_box(fresh), s, g, &settings, &Budget::unlimited()),
            BatchSize::SmallInput,
        )
    });
}

fn bench_scaling(c: &mut Criterion) {
    let settings = SearchSettings::default();
    let mut group = c.benchmark_group("scaling");
    for n in [10usize, 100, 1000] {
        let (scene, s, g) = random_world(n, 7);
        let imp = improved_astar(&scene, &s, &g, &settings, &Budget::unlimited()).expect("valid");
        let grid = grid_astar(&scene, &s, &g, &settings, &Budget::unlimited()).expect("valid");
        eprintln!(
            "{n} boxes: improved {:?} {} nodes length {:.3}; grid {:?} {} nodes length {:.3}",
            imp.status,
            imp.nodes_expanded,
            imp.length,
            grid.status,
            grid.nodes_expanded,
            grid.length
        );
        group.bench_function(format!("improved/{n}"), |b| {
            b.iter(|| improved_astar(black_box(&scene), &s, &g, &settings, &Budget::unlimited()))
        });
        group.bench_function(format!("grid/{n}"), |b| {
            b.iter(|| grid_astar(black_box(&scene), &s, &g, &settings, &Budget::unlimited()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_table1, bench_table3, bench_scaling);
criterion_main!(benches);
