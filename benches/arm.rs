//! Criterion benches of whole-arm planning: a full plan of each paper case, and smoothing of the paper case 1 and case 2 joint paths
//! (the planner's own waypoints), both spline parameterisations, and the linear densification.
//!
//! `cargo bench --bench arm -- --warm-up-time 0.5 --measurement-time 3`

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

fn smoothing(c: &mut Criterion) {
    let robot = RobotModel::aubo_i10();
    for (name, boxes, qs, qg) in cases() {
        let obstacles = boxes
            .iter()
            .map(|(c, s)| {
                ConvexPolyhedron::from_box(
                    &Point3::from(*c),
                    &Vector3::from(*s),
                    &Rotation3::identity(),
                )
                .expect("a box")
            })
            .collect();
        let scene = Scene::new(obstacles, 0.0).expect("a scene");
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

criterion_group!(benches, smoothing);
criterion_main!(benches);
