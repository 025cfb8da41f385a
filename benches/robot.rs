//! The robot's collision model on the UR5 + Robotiq (18 collision links, SRDF matrix): a
//! full-state check against 20 boxes (contact only, and clearance within 10 cm as the APF
//! asks), self-collision pairs alone, the description load, and the hull of a
//! 10⁶-triangle mesh; and the planner's validator on one state (`Validator::clearance`,
//! capsule bounds then hulls where they are near) at the default 15 mm clearance; the
//! covering spheres' build (a robot's first plan makes them).
//! Run: cargo bench --bench robot -- --warm-up-time 1 --measurement-time 3

use std::path::{Path, PathBuf};
use std::time::Instant;

use armplan::arm::{ArmWorld, ValidationSettings, Validator};
use armplan::geometry::{ConvexPolyhedron, Scene};
use armplan::kinematics::{JointVector, RobotModel};
use armplan::math::{Point3, Rotation3, Vector3};
use armplan::robot::{
    load_mesh, load_urdf, solid_hull, SphereCoverSettings, SphereModel, UrdfOptions,
};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf")
}

/// A fixed LCG in [0, 1) (no rand in the bench).
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 20 boxes of 5-30 cm around the arm (a cluttered cell: shelves, posts, a table).
fn scene() -> Scene {
    let mut next = lcg(7);
    let boxes = (0..20)
        .map(|_| {
            let c = Point3::new(-1.0 + 2.0 * next(), -1.0 + 2.0 * next(), 0.6 + 1.2 * next());
            let s = Vector3::new(
                0.05 + 0.25 * next(),
                0.05 + 0.25 * next(),
                0.05 + 0.25 * next(),
            );
            ConvexPolyhedron::from_box(&c, &s, &Rotation3::identity()).unwrap()
        })
        .collect();
    Scene::new(boxes, 0.0).unwrap()
}

/// A binary STL of a UV sphere with about `n` triangles, written to a temp file.
fn big_stl(n: usize) -> PathBuf {
    let rings = ((n / 2) as f64).sqrt() as usize;
    let (nu, nv) = (rings, rings);
    let p = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / nu as f64;
        let ph = 2.0 * std::f64::consts::PI * j as f64 / nv as f64;
        [
            (0.1 * th.sin() * ph.cos()) as f32,
            (0.1 * th.sin() * ph.sin()) as f32,
            (0.1 * th.cos()) as f32,
        ]
    };
    let mut tris = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    let mut bytes = vec![0u8; 80];
    bytes.extend((tris.len() as u32).to_le_bytes());
    for t in &tris {
        bytes.extend([0u8; 12]);
        for v in t {
            for x in v {
                bytes.extend(x.to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    let path = std::env::temp_dir().join(format!("armplan_bench_{}.stl", tris.len()));
    std::fs::write(&path, bytes).unwrap();
    path
}

fn bench(c: &mut Criterion) {
    let t0 = Instant::now();
    let robot = load_urdf(&urdf(), &UrdfOptions::default()).unwrap();
    println!(
        "load ur5_robotiq (URDF + SRDF + 13 STL, hulls): {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let scene = scene();
    let lims = robot.chain.position_limits();
    let mut next = lcg(11);
    let qs: Vec<JointVector> = (0..256)
        .map(|_| std::array::from_fn(|i| lims[i].0 + (lims[i].1 - lims[i].0) * next()))
        .collect();
    let m = &robot.collision;
    let chain = &robot.chain;
    let contacts = qs
        .iter()
        .filter(|q| m.contact(chain, q, &scene).is_some())
        .count();
    println!("{contacts} of 256 random states in contact (obstacles or self)");
    let mut k = 0usize;
    c.bench_function("ur5_robotiq/contact_20_boxes", |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(m.contact(chain, black_box(&qs[k]), &scene))
        })
    });
    c.bench_function("ur5_robotiq/clearance_10cm_20_boxes", |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(m.state_clearance(chain, black_box(&qs[k]), &scene, 0.1))
        })
    });
    c.bench_function("ur5_robotiq/self_pairs_contact", |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            let poses = m.link_poses(chain, black_box(&qs[k]));
            black_box(m.self_clearances(&poses, 0.0))
        })
    });
    // The folded forearm–wrist_2 pair (bookshelf_thin_003's first end and 64 states within
    // 0.05 rad of it): hulls overlap, meshes 3-15 mm apart, so every state asks the
    // mesh–mesh query (what the validator's fine checks spend most on there).
    let name = |n: &str| m.links().iter().position(|l| l.name == n).unwrap();
    let (fa, w2) = (name("forearm_link"), name("wrist_2_link"));
    let folded: JointVector = [
        -0.7960120708788905,
        -1.9444613423379855,
        -1.8739586702062716,
        0.6768273589544646,
        1.1236817622334296,
        -1.5707963267948968,
    ];
    let mut jitter = lcg(13);
    let near_folded: Vec<_> = (0..64)
        .map(|_| {
            let q: JointVector = std::array::from_fn(|i| folded[i] + 0.1 * (jitter() - 0.5));
            let poses = m.link_poses(chain, &q);
            let hull = m.pair_distance(&poses, fa, w2, 0.05);
            (poses, hull)
        })
        .collect();
    c.bench_function("ur5_robotiq/mesh_pair_forearm_wrist2_folded", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            let (poses, hull) = &near_folded[k];
            black_box(m.mesh_pair_distance(poses, fa, w2, *hull, 0.05))
        })
    });
    // Link meshes against the boxes their hulls come within 15 mm of (the validator's mesh
    // layer on obstacles): the random states' near (link, box) pairs, full distance and the
    // screen's yes/no query at 15 mm.
    let near_box: Vec<_> = qs
        .iter()
        .flat_map(|q| {
            let poses = m.link_poses(chain, q);
            let scene = &scene;
            (0..m.links().len())
                .filter(|&li| m.has_mesh(li))
                .flat_map(move |li| {
                    let poses = poses.clone();
                    scene.obstacles().iter().filter_map(move |o| {
                        let hull = m.link_obstacle_distance(&poses, li, &o.raw, 0.05);
                        (-0.01..0.015)
                            .contains(&hull)
                            .then(|| (poses.clone(), li, o.raw.clone(), hull))
                    })
                })
        })
        .take(64)
        .collect();
    println!("{} near (link mesh, box) pairs", near_box.len());
    let mut g = c.benchmark_group("ur5_robotiq");
    g.bench_function("mesh_obstacle_near_boxes", |b| {
        b.iter(|| {
            k = (k + 1) % near_box.len();
            let (poses, li, obs, hull) = &near_box[k];
            black_box(m.mesh_obstacle_distance(poses, *li, obs, *hull, None))
        })
    });
    g.bench_function("mesh_obstacle_within_15mm_near_boxes", |b| {
        b.iter(|| {
            k = (k + 1) % near_box.len();
            let (poses, li, obs, hull) = &near_box[k];
            black_box(m.obstacle_distance_within(poses, *li, obs, *hull, 0.015, 0.02))
        })
    });
    g.finish();
    let model = RobotModel::from_description(robot.clone(), None, None).unwrap();
    // The covering spheres, made on a robot's first plan (its first-plan latency).
    c.bench_function("ur5_robotiq/sphere_model", |b| {
        b.iter(|| {
            black_box(SphereModel::of_robot(
                &model,
                &SphereCoverSettings::default(),
            ))
        })
    });
    let settings = ValidationSettings {
        clearance_m: 0.015,
        ..ValidationSettings::default()
    };
    let mut v = Validator::new(ArmWorld::new(&model, &scene), settings);
    // States a planner asks about are mostly free: the random states without contact.
    let free: Vec<&JointVector> = qs
        .iter()
        .filter(|q| m.contact(chain, q, &scene).is_none())
        .collect();
    c.bench_function("ur5_robotiq/validator_free_state_15mm_20_boxes", |b| {
        b.iter(|| {
            k = (k + 1) % free.len();
            black_box(v.clearance(black_box(free[k])))
        })
    });
    let stl = big_stl(1_000_000);
    // Where the time goes, once: the STL read (with vertex dedup), then the checked hull.
    let t0 = Instant::now();
    let mesh = load_mesh(&stl, [1.0; 3], "bench").unwrap();
    let t_read = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let hull = solid_hull(&mesh.vertices, "bench").unwrap();
    println!(
        "1e6-triangle sphere: read {t_read:.2} s ({} unique vertices), hull {:.2} s ({} hull vertices)",
        mesh.vertices.len(),
        t1.elapsed().as_secs_f64(),
        hull.points().len()
    );
    let mut g = c.benchmark_group("mesh");
    g.sample_size(10);
    g.bench_function("load_and_hull_1e6_triangles", |b| {
        b.iter(|| {
            let mesh = load_mesh(&stl, [1.0; 3], "bench").unwrap();
            black_box(solid_hull(&mesh.vertices, "bench").unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
