//! Kinematics kernels per call: FK, Jacobian, all-solutions IK, for the two built-in arms.
//! Run: cargo bench --bench kinematics -- --warm-up-time 1 --measurement-time 3

use armplan::kinematics::{IkSolver, JointVector, RobotModel, WorldCapsule};
use armplan::math::{Isometry3, Point3};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

/// 256 in-limit configurations from a fixed LCG (no rand in the bench).
fn configs(model: &RobotModel) -> Vec<JointVector> {
    let lims = model.chain.position_limits();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..256)
        .map(|_| std::array::from_fn(|i| lims[i].0 + (lims[i].1 - lims[i].0) * next()))
        .collect()
}

fn bench_robot(c: &mut Criterion, name: &str, model: &RobotModel) {
    let qs = configs(model);
    let poses: Vec<Isometry3> = qs.iter().map(|q| model.chain.fk(q)).collect();
    let chain = &model.chain;
    let mut k = 0usize;
    c.bench_function(&format!("{name}/fk"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.fk(black_box(&qs[k])))
        })
    });
    c.bench_function(&format!("{name}/joint_frames"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.joint_frames(black_box(&qs[k])))
        })
    });
    c.bench_function(&format!("{name}/jacobian"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.jacobian(black_box(&qs[k])))
        })
    });
    c.bench_function(&format!("{name}/point_jacobian"), |b| {
        let p = Point3::new(0.1, 0.2, 0.3);
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.point_jacobian(black_box(&qs[k]), 4, &p))
        })
    });
    if let IkSolver::Analytic(ur) = chain.ik_solver() {
        c.bench_function(&format!("{name}/ik_principal_branches"), |b| {
            b.iter(|| {
                k = (k + 1) & 255;
                black_box(ur.solve(black_box(&poses[k]), None))
            })
        });
    }
    c.bench_function(&format!("{name}/ik_branches_nearest"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.ik_branches(black_box(&poses[k]), Some(&qs[k])))
        })
    });
    c.bench_function(&format!("{name}/ik_all_sorted"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(chain.ik(black_box(&poses[k]), Some(&qs[k])))
        })
    });
    let mut out: Vec<WorldCapsule> =
        vec![(Point3::origin(), Point3::origin(), 0.0); model.capsules.len()];
    c.bench_function(&format!("{name}/capsules_world_into"), |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            model.capsules_world_into(black_box(&qs[k]), &mut out);
            black_box(&out);
        })
    });
}

fn kinematics(c: &mut Criterion) {
    bench_robot(c, "aubo_i10", &RobotModel::aubo_i10());
    bench_robot(c, "ur5", &RobotModel::ur5());
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
