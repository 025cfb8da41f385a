//! Criterion bench of RRT-Connect's nearest-neighbour query: the k-d tree against the linear
//! scan it replaced, on trees of 1k, 10k and 100k nodes grown as an obstacle-free RRT grows
//! (each node a 0.5 rad step from its nearest node towards a uniform sample in ±π), queried
//! at fresh uniform samples.
//!
//! `cargo bench --bench nearest -- --warm-up-time 0.5 --measurement-time 3`

use armplan::kinematics::{JointVector, DOF};
use armplan::plan::nearest::{scan, KdTree};
use armplan::rng::SplitMix64;
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use std::f64::consts::PI;

fn sample(rng: &mut SplitMix64) -> JointVector {
    std::array::from_fn(|_| rng.next_f64() * 2.0 * PI - PI)
}

/// An RRT of `n` nodes without obstacles, with its index.
fn grown_tree(n: usize, rng: &mut SplitMix64) -> (Vec<JointVector>, KdTree) {
    let mut points = vec![[0.0; DOF]];
    let mut index = KdTree::new();
    index.insert(&points, 0);
    let alive = vec![true; n];
    while points.len() < n {
        let x = sample(rng);
        let q = points[index.nearest(&points, &alive, &x)];
        let m = (0..DOF).map(|k| (x[k] - q[k]).abs()).fold(0.0, f64::max);
        let s = (0.5 / m).min(1.0);
        points.push(std::array::from_fn(|k| q[k] + (x[k] - q[k]) * s));
        index.insert(&points, points.len() - 1);
    }
    (points, index)
}

fn nearest(c: &mut Criterion) {
    let mut g = c.benchmark_group("rrt_nearest");
    for n in [1_000, 10_000, 100_000] {
        let mut rng = SplitMix64::new(1);
        let (points, index) = grown_tree(n, &mut rng);
        let alive = vec![true; n];
        let queries: Vec<JointVector> = (0..256).map(|_| sample(&mut rng)).collect();
        g.bench_with_input(BenchmarkId::new("kdtree", n), &n, |b, _| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % queries.len();
                black_box(index.nearest(&points, &alive, &queries[i]))
            });
        });
        g.bench_with_input(BenchmarkId::new("scan", n), &n, |b, _| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % queries.len();
                black_box(scan(&points, &alive, &queries[i]))
            });
        });
    }
    g.finish();
}

criterion_group!(benches, nearest);
criterion_main!(benches);
