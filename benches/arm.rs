//! Criterion benches of whole-arm planning: a full plan of each paper case, and smoothing of the paper case 1 and case 2 joint paths
//! (the planner's own waypoints), both spline parameterisations, and the linear densification.
//!
//! State and motion checks with and without the sphere layer, side by side: the UR5 + Robotiq
//! (meshes) by a shelf, a table and its pedestal, and the AUBO-i10 (capsules) in paper case 1.
//!
//! `cargo bench --bench arm -- --warm-up-time 0.5 --measurement-time 3`

use armplan::arm::state_screen::{StateScreen, Verdict};
use armplan::arm::{ArmWorld, ValidationSettings, Validator};
use armplan::budget::Budget;
use armplan::geometry::{ConvexPolyhedron, Scene};
use armplan::kinematics::{JointVector, RobotModel};
use armplan::math::{Point3, Rotation3, Vector3};
use armplan::plan::farthest_shortcut::farthest_screened_shortcut;
use armplan::plan::spline_smoothing::{
    densify_linear, smooth_path, SmoothingSettings, SplineParameter,
};
use armplan::plan::{plan, Endpoint, PlanStatus, PlannerKind, PlannerSettings, Problem};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

#[path = "support/mod.rs"]
mod support;

type Case = (
    &'static str,
    Vec<([f64; 3], [f64; 3])>,
    JointVector,
    JointVector,
);

/// Paper cases 1 and 2 (`examples/paper_case{1,2}.yaml`): boxes (centre, size) in m, start and goal.
fn cases() -> Vec<Case> {
    vec![
        (
            "case1",
            vec![
                ([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                ([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ],
            [
                0.116_068_102_540_283_66,
                0.064_801_164_454_687_31,
                -2.369_211_011_487_402_5,
                0.707_580_477_647_802_8,
                1.686_864_429_335_178_9,
                0.0,
            ],
            [
                -0.729_035_917_504_811_3,
                0.492_396_866_863_258_34,
                -1.213_427_029_382_138_8,
                1.435_768_757_344_395_6,
                0.841_760_409_290_078_1,
                0.0,
            ],
        ),
        (
            "case2",
            vec![
                ([-0.55, 0.185, 0.15], [0.1, 0.5, 0.3]),
                ([-0.22, 0.42, 0.08], [0.2, 0.2, 0.16]),
            ],
            [
                -1.842_166_452_725_018,
                -0.175_156_111_313_429_9,
                -2.492_490_398_381_084_7,
                0.824_258_366_522_138_4,
                -0.271_370_125_930_118_9,
                0.0,
            ],
            [
                -0.252_423_986_804_036_1,
                0.556_524_459_879_300_4,
                -1.765_959_968_440_508_3,
                0.819_108_225_269_984_4,
                1.318_372_339_990_861_3,
                0.0,
            ],
        ),
    ]
}

/// Axis-aligned boxes `(centre, size)` as a scene (inflated by 0.0, as this bench's searches need).
fn boxes_scene(boxes: &[([f64; 3], [f64; 3])]) -> Scene {
    support::boxes_scene(boxes, 0.0)
}

fn smoothing(c: &mut Criterion) {
    let robot = RobotModel::aubo_i10();
    for (name, boxes, qs, qg) in cases() {
        let scene = boxes_scene(&boxes);
        let ps = PlannerSettings::default();
        let problem = Problem {
            robot: &robot,
            scene: &scene,
            start: Endpoint::Joints(qs),
            goal: Endpoint::Joints(qg),
        };
        let out = plan(&problem, &ps, PlannerKind::Apf, &Budget::unlimited()).expect("a plan");
        assert_eq!(out.status, PlanStatus::Success);
        let vs = ps.validation.validator_settings();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
        for (label, parameter) in [
            ("centripetal", SplineParameter::Centripetal),
            ("chord", SplineParameter::ChordLength),
        ] {
            let settings = SmoothingSettings {
                parameter,
                ..SmoothingSettings::default()
            };
            let r = smooth_path(&out.q_path, &settings, &mut v).expect("smoothed");
            eprintln!(
                "{name}/{label}: {} waypoints, {} after shortcut, {} knots, {} samples, repaired {}, linear {}, margin {:.4} m, valid {}",
                out.q_path.len(), r.shortcut_waypoints, r.knots, r.samples.len(), r.repaired_spans, r.linear_spans, r.margin_m, r.report.valid
            );
            c.bench_function(&format!("smooth_path/{name}/{label}"), |b| {
                b.iter(|| black_box(smooth_path(black_box(&out.q_path), &settings, &mut v)))
            });
        }
        // The two parts of the default: the shortcut alone, and fit + validate without it.
        let d = SmoothingSettings::default();
        let mut raised = Validator::new(
            ArmWorld::new(&robot, &scene),
            ValidationSettings {
                clearance_m: vs.clearance_m + d.shortcut_margin_m,
                ..vs
            },
        );
        c.bench_function(&format!("shortcut/{name}"), |b| {
            b.iter(|| {
                black_box(farthest_screened_shortcut(
                    &mut raised,
                    black_box(&out.q_path),
                ))
            })
        });
        c.bench_function(&format!("plan/{name}"), |b| {
            b.iter(|| {
                black_box(plan(
                    black_box(&problem),
                    &ps,
                    PlannerKind::Apf,
                    &Budget::unlimited(),
                ))
            })
        });
        let no_shortcut = SmoothingSettings {
            shortcut: false,
            ..d
        };
        let r = smooth_path(&out.q_path, &no_shortcut, &mut v).expect("smoothed");
        eprintln!(
            "{name}/no_shortcut: {} knots, {} samples, repaired {}, linear {}, valid {}",
            r.knots,
            r.samples.len(),
            r.repaired_spans,
            r.linear_spans,
            r.report.valid
        );
        c.bench_function(&format!("smooth_path/{name}/no_shortcut"), |b| {
            b.iter(|| black_box(smooth_path(black_box(&out.q_path), &no_shortcut, &mut v)))
        });
        c.bench_function(&format!("densify_linear/{name}"), |b| {
            b.iter(|| black_box(densify_linear(black_box(&out.q_path), 0.05)))
        });
        // What Python's smoothing validates: the planner's waypoints densified.
        let (dense, _) = densify_linear(&out.q_path, 0.05).expect("dense");
        c.bench_function(&format!("validate_dense_polyline/{name}"), |b| {
            b.iter(|| black_box(v.path(black_box(&dense))))
        });
    }
}

/// A bookshelf (7 boards, 0.8 m wide, 0.3 m deep, 0.6–1.6 m high) 0.6 m from the UR5 +
/// Robotiq's base, a table beside it and the pedestal column up to 11 cm below the base
/// (world = `offset_link`, base at z = 0.9144 m).
fn shelf_scene() -> Scene {
    let b = |c: [f64; 3], s: [f64; 3]| {
        ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
            .expect("a box")
    };
    let (y0, depth, width, t) = (0.6, 0.3, 0.8, 0.02);
    let yc = y0 + depth / 2.0;
    let mut boxes: Vec<ConvexPolyhedron> = [0.6, 0.93, 1.26, 1.59]
        .iter()
        .map(|&z| b([0.0, yc, z], [width, depth, t]))
        .collect();
    boxes.push(b([-width / 2.0, yc, 1.1], [t, depth, 1.0]));
    boxes.push(b([width / 2.0, yc, 1.1], [t, depth, 1.0]));
    boxes.push(b([0.0, y0 + depth, 1.1], [width, t, 1.0]));
    boxes.push(b([0.75, -0.1, 0.37], [0.6, 0.9, 0.74]));
    boxes.push(b([0.0, 0.0, 0.4], [0.2, 0.2, 0.8]));
    Scene::new(boxes, 0.0).expect("a scene")
}

/// A fixed LCG in [0, 1).
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn validation_case(c: &mut Criterion, name: &str, robot: &RobotModel, scene: &Scene) {
    let lims = robot.chain.position_limits();
    let mut next = lcg(17);
    let qs: Vec<JointVector> = (0..256)
        .map(|_| {
            std::array::from_fn(|i| {
                let (lo, hi) = (lims[i].0.max(-3.2), lims[i].1.min(3.2));
                lo + (hi - lo) * next()
            })
        })
        .collect();
    let vs = ValidationSettings::default();
    let mut with = Validator::new(ArmWorld::new(robot, scene), vs);
    let mut without = Validator::new(ArmWorld::new(robot, scene), vs).without_spheres();
    let valid_with = qs.iter().filter(|q| with.state_valid(q)).count();
    let valid_without = qs.iter().filter(|q| without.state_valid(q)).count();
    println!(
        "{name}: {} spheres; {valid_with} of 256 random states valid with spheres, {valid_without} without",
        robot.sphere_model().total_spheres()
    );
    let mut k = 0usize;
    let mut g = c.benchmark_group(format!("state_check/{name}"));
    for (label, v) in [("spheres", &mut with), ("no_spheres", &mut without)] {
        g.bench_function(label, |b| {
            b.iter(|| {
                k = (k + 1) & 255;
                black_box(v.state_valid(black_box(&qs[k])))
            })
        });
    }
    g.finish();
    // The RRT's sphere screen on the same states: FK, spheres, per-pair hull queries where
    // the spheres cannot clear a pair.
    let mut screen = StateScreen::new(&with, 0.1, 0.05);
    let verdicts: Vec<Verdict> = qs
        .iter()
        .map(|q| screen.judge(&with.world, &robot.chain.joint_frames(q)))
        .collect();
    let count = |v: Verdict| verdicts.iter().filter(|&&x| x == v).count();
    println!(
        "{name}: screen: {} free, {} blocked, {} undecided of 256 (the validator accepts {valid_with})",
        count(Verdict::Free),
        count(Verdict::Blocked),
        count(Verdict::Undecided)
    );
    let mut g = c.benchmark_group(format!("state_screen/{name}"));
    g.bench_function("judge", |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            let f = robot.chain.joint_frames(black_box(&qs[k]));
            black_box(screen.judge(&with.world, &f))
        })
    });
    g.finish();
    // Motions of up to 0.3 rad per joint from the valid states that the reference accepts.
    let free: Vec<JointVector> = qs
        .iter()
        .copied()
        .filter(|q| without.state_valid(q))
        .collect();
    let motions: Vec<(JointVector, JointVector)> = free
        .iter()
        .map(|q| {
            let qb: JointVector = std::array::from_fn(|i| {
                (q[i] + 0.3 * (2.0 * next() - 1.0)).clamp(lims[i].0, lims[i].1)
            });
            (*q, qb)
        })
        .filter(|(a, b)| without.motion_valid(a, b))
        .take(32)
        .collect();
    let states = |v: &mut Validator| -> f64 {
        motions
            .iter()
            .map(|(a, b)| v.path(&[*a, *b]).states_checked as f64)
            .sum::<f64>()
            / motions.len().max(1) as f64
    };
    println!(
        "{name}: {} free motions; states per motion {:.1} with spheres, {:.1} without; all valid with spheres: {}",
        motions.len(),
        states(&mut with),
        states(&mut without),
        motions.iter().all(|(a, b)| with.motion_valid(a, b))
    );
    let mut g = c.benchmark_group(format!("motion_check/{name}"));
    for (label, v) in [("spheres", &mut with), ("no_spheres", &mut without)] {
        g.bench_function(label, |b| {
            b.iter(|| {
                k = (k + 1) % motions.len().max(1);
                let (qa, qb) = &motions[k];
                black_box(v.motion_valid(black_box(qa), black_box(qb)))
            })
        });
    }
    g.finish();
    // The same motions on the screen at the RRT's coarse resolution (0.1 rad, 5 cm).
    screen.screened = 0;
    let screened_free = motions
        .iter()
        .filter(|(a, b)| screen.motion_free(&mut with, a, b))
        .count();
    println!(
        "{name}: screen: {screened_free} of {} motions free at 0.1 rad / 5 cm, {:.1} states per motion",
        motions.len(),
        screen.screened as f64 / motions.len().max(1) as f64
    );
    let mut g = c.benchmark_group(format!("motion_screen/{name}"));
    g.bench_function("coarse", |b| {
        b.iter(|| {
            k = (k + 1) % motions.len().max(1);
            let (qa, qb) = &motions[k];
            black_box(screen.motion_free(&mut with, black_box(qa), black_box(qb)))
        })
    });
    g.finish();
}

fn validation(c: &mut Criterion) {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
    let loaded = armplan::robot::load_urdf(&urdf, &armplan::robot::UrdfOptions::default())
        .expect("the shipped UR5 + Robotiq");
    let ur5 = RobotModel::from_description(loaded, None, None).expect("a robot");
    let t0 = std::time::Instant::now();
    let _ = ur5.sphere_model();
    println!(
        "ur5_robotiq spheres made in {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    validation_case(c, "ur5_robotiq_shelf", &ur5, &shelf_scene());
    let aubo = RobotModel::aubo_i10();
    let (_, boxes, ..) = &cases()[0];
    let case1 = boxes_scene(boxes);
    validation_case(c, "aubo_case1", &aubo, &case1);
}

criterion_group!(benches, validation, smoothing);
criterion_main!(benches);
