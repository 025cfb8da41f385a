//! Geometry kernels on scenes of 1, 10, 100 and 1000 boxes: the point test (Eq. 3), the exact
//! segment test and the segment distance. Targets (issue 2): point test on 10 obstacles ≤ 50 ns,
//! segment distance ≤ 1 µs, the 1000-obstacle scene ≤ 10× the 10-obstacle one.

use armplan::geometry::{distance_segment_polyhedron, ConvexPolyhedron, Scene};
use armplan::math::{Point3, Rotation3, Vector3};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` boxes of edge 1-3 in a cube whose volume grows with `n`, so density stays constant.
fn world(n: usize, seed: u64) -> (Scene, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let side = 12.0 * (n as f64).cbrt();
    let boxes = (0..n)
        .map(|_| {
            ConvexPolyhedron::from_box(
                &Point3::new(
                    rng.gen_range(0.0..side),
                    rng.gen_range(0.0..side),
                    rng.gen_range(0.0..side),
                ),
                &Vector3::new(
                    rng.gen_range(1.0..3.0),
                    rng.gen_range(1.0..3.0),
                    rng.gen_range(1.0..3.0),
                ),
                &Rotation3::from_euler_angles(
                    rng.gen_range(-0.5..0.5),
                    0.0,
                    rng.gen_range(-0.5..0.5),
                ),
            )
            .expect("valid box")
        })
        .collect();
    (Scene::new(boxes, 0.5).expect("valid scene"), side)
}

fn queries(side: f64, seed: u64) -> Vec<(Point3, Point3)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..256)
        .map(|_| {
            let p = Point3::new(
                rng.gen_range(0.0..side),
                rng.gen_range(0.0..side),
                rng.gen_range(0.0..side),
            );
            let d = Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            (p, p + d)
        })
        .collect()
}

fn bench_scene(c: &mut Criterion) {
    let mut group = c.benchmark_group("scene");
    for n in [1usize, 10, 100, 1000] {
        let (scene, side) = world(n, 7);
        let qs = queries(side, 8);
        let mut k = 0usize;
        group.bench_with_input(BenchmarkId::new("contains_point", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) & 255;
                black_box(scene.contains_point(&qs[k].0))
            })
        });
        group.bench_with_input(BenchmarkId::new("segment_collides", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) & 255;
                black_box(scene.segment_collides(&qs[k].0, &qs[k].1))
            })
        });
        group.bench_with_input(BenchmarkId::new("distance_to_segment", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) & 255;
                black_box(scene.distance_to_segment(&qs[k].0, &qs[k].1))
            })
        });
    }
    group.finish();
}

fn bench_kernels(c: &mut Criterion) {
    let (scene, side) = world(1, 3);
    let poly = &scene.obstacles()[0].raw;
    let qs = queries(side, 4);
    let mut k = 0usize;
    c.bench_function("kernel/distance_segment_polyhedron", |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(distance_segment_polyhedron(&qs[k].0, &qs[k].1, poly))
        })
    });
}

criterion_group!(benches, bench_scene, bench_kernels);
criterion_main!(benches);
