//! Tests of the kinematics module against the DH tables of the robots' README, finite
//! differences, and IK round trips.

use nalgebra::{Matrix4, UnitQuaternion};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

use super::*;
use crate::error::CoreError;
use crate::math::{Isometry3, Point3, Vector3};

const AUBO_URDF: &str = include_str!("../../python/armplan/robots/data/aubo_i10.urdf");
const UR5_URDF: &str = include_str!("../../python/armplan/robots/data/ur5.urdf");
const UR5_LIMITED_URDF: &str =
    include_str!("../../python/armplan/robots/data/ur5_joint_limited.urdf");

fn aubo() -> SerialChain {
    SerialChain::from_urdf_str(AUBO_URDF, "base_link", "wrist3_Link").unwrap()
}
fn ur5() -> SerialChain {
    SerialChain::from_urdf_str(UR5_URDF, "base_link", "tool0").unwrap()
}

/// Independent standard-DH chain product with 4×4 matrices.
fn dh_matrix(d: [f64; 6], a: [f64; 6], theta: [f64; 6]) -> Matrix4<f64> {
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let mut t = Matrix4::identity();
    for i in 0..6 {
        let (st, ct) = theta[i].sin_cos();
        let (sa, ca) = alpha[i].sin_cos();
        #[rustfmt::skip]
        let ti = Matrix4::new(
            ct, -st * ca, st * sa, a[i] * ct,
            st, ct * ca, -ct * sa, a[i] * st,
            0.0, sa, ca, d[i],
            0.0, 0.0, 0.0, 1.0,
        );
        t *= ti;
    }
    t
}

fn random_q(rng: &mut ChaCha8Rng, chain: &SerialChain) -> JointVector {
    let lims = chain.position_limits();
    std::array::from_fn(|i| rng.gen_range(lims[i].0..=lims[i].1))
}

fn pose_err(a: &Isometry3, b: &Isometry3) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + a.rotation.angle_to(&b.rotation)
}

fn max_abs_diff(a: &JointVector, b: &JointVector) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn aubo_chain_shape_and_urdf_extras_parse() {
    let c = aubo();
    let names: Vec<&str> = c.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "shoulder_joint",
            "upperArm_joint",
            "foreArm_joint",
            "wrist1_joint",
            "wrist2_joint",
            "wrist3_joint"
        ]
    );
    let links: Vec<&str> = c.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        links,
        [
            "base_link",
            "shoulder_Link",
            "upperArm_Link",
            "foreArm_Link",
            "wrist1_Link",
            "wrist2_Link",
            "wrist3_Link"
        ]
    );
    let l = &c.joints()[2].limits;
    assert!((l.upper - 175f64.to_radians()).abs() < 1e-12 && (l.lower + l.upper).abs() < 1e-15);
    assert!((l.velocity - 2.5656).abs() < 1e-15);
    assert_eq!(l.acceleration, None);
    assert!(matches!(c.ik_solver(), IkSolver::Analytic(_)));
}

#[test]
fn ur5_chain_links_include_distinct_flange() {
    let c = ur5();
    let links: Vec<&str> = c.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        links,
        [
            "base_link",
            "shoulder_link",
            "upper_arm_link",
            "forearm_link",
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
            "tool0"
        ]
    );
    assert_eq!(c.links()[7].frame, 6);
    assert_eq!(c.flange_link_index(), 7);
    assert!(matches!(c.ik_solver(), IkSolver::Analytic(_)));
    let l = SerialChain::from_urdf_str(UR5_LIMITED_URDF, "base_link", "tool0").unwrap();
    assert!((l.joints()[0].limits.upper - PI).abs() < 1e-15);
}

#[test]
fn fk_matches_readme_dh_tables() {
    let (a, u) = (aubo(), ur5());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let rz_pi = Matrix4::new(
        -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    );
    for _ in 0..500 {
        let q: JointVector = std::array::from_fn(|_| rng.gen_range(-2.0 * PI..2.0 * PI));
        let th = [
            q[0],
            q[1] - FRAC_PI_2,
            -q[2],
            q[3] - FRAC_PI_2,
            q[4],
            q[5] + PI,
        ];
        let dh = dh_matrix(
            [0.1632, 0.0, 0.0, 0.2013, 0.1025, 0.094],
            [0.0, -0.647, -0.6005, 0.0, 0.0, 0.0],
            th,
        );
        let fk = a.fk(&q).to_homogeneous();
        assert!((fk - dh).abs().max() < 1e-12, "aubo q={q:?}");
        let dh = rz_pi
            * dh_matrix(
                [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823],
                [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0],
                q,
            );
        let fk = u.fk(&q).to_homogeneous();
        assert!((fk - dh).abs().max() < 1e-12, "ur5 q={q:?}");
        // The allocation-free frames agree with fk and link_frames.
        let f = u.joint_frames(&q);
        assert!(pose_err(&(f[6] * u.joint6_from_flange()), &u.fk(&q)) < 1e-14);
        let lf = u.link_frames(&q);
        assert_eq!(lf.len(), 8);
        assert!(pose_err(&lf[7], &u.fk(&q)) < 1e-14);
    }
}

#[test]
fn detected_dh_matches_readme() {
    let a = aubo();
    let IkSolver::Analytic(ur) = a.ik_solver() else {
        panic!("aubo not analytic")
    };
    let d = ur.dh;
    for (got, want) in [
        (d.d1, 0.1632),
        (d.a2, -0.647),
        (d.a3, -0.6005),
        (d.d4, 0.2013),
        (d.d5, 0.1025),
        (d.d6, 0.094),
    ] {
        assert!((got - want).abs() < 1e-12, "aubo dh {d:?}");
    }
    let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
    let want_sign = [1.0, 1.0, -1.0, 1.0, 1.0, 1.0];
    let want_off = [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, PI];
    for i in 0..6 {
        assert_eq!(ur.sign[i], want_sign[i], "aubo sign {i}");
        assert!(
            wrap(ur.offset[i] - want_off[i]).abs() < 1e-12,
            "aubo offset {i}: {}",
            ur.offset[i]
        );
    }
    assert!(pose_err(&ur.base_from_dh0, &Isometry3::identity()) < 1e-12);
    assert!(pose_err(&ur.dh6_from_flange, &Isometry3::identity()) < 1e-12);

    let u = ur5();
    let IkSolver::Analytic(ur) = u.ik_solver() else {
        panic!("ur5 not analytic")
    };
    let d = ur.dh;
    for (got, want) in [
        (d.d1, 0.089159),
        (d.a2, -0.425),
        (d.a3, -0.39225),
        (d.d4, 0.10915),
        (d.d5, 0.09465),
        (d.d6, 0.0823),
    ] {
        assert!((got - want).abs() < 1e-12, "ur5 dh {d:?}");
    }
    for i in 0..6 {
        assert_eq!(ur.sign[i], 1.0);
        assert!(
            wrap(ur.offset[i]).abs() < 1e-12,
            "ur5 offset {i}: {}",
            ur.offset[i]
        );
    }
    let rz_pi = Isometry3::from_parts(
        Vector3::zeros().into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI),
    );
    assert!(pose_err(&ur.base_from_dh0, &rz_pi) < 1e-12);
    assert!(pose_err(&ur.dh6_from_flange, &Isometry3::identity()) < 1e-12);
}

fn check_jacobian(chain: &SerialChain, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let h = 1e-6;
    for _ in 0..200 {
        let q = random_q(&mut rng, chain);
        let j = chain.jacobian(&q);
        let t0 = chain.fk(&q);
        for i in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let (tp, tm) = (chain.fk(&qp), chain.fk(&qm));
            let dv = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let dw = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for r in 0..3 {
                assert!((j[(r, i)] - dv[r]).abs() < 1e-7, "lin {r},{i}");
                assert!((j[(3 + r, i)] - dw[r]).abs() < 1e-7, "ang {r},{i}");
            }
        }
        // Point Jacobian of a point on every link.
        let p_local = Point3::new(0.05, -0.02, 0.1);
        for link in 0..chain.links().len() {
            let pw = chain.link_frames(&q)[link] * p_local;
            let jp = chain.point_jacobian(&q, link, &pw).unwrap();
            for i in 0..6 {
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                let dv = (chain.link_frames(&qp)[link] * p_local
                    - chain.link_frames(&qm)[link] * p_local)
                    / (2.0 * h);
                for r in 0..3 {
                    assert!(
                        (jp[(r, i)] - dv[r]).abs() < 1e-7,
                        "point link {link} {r},{i}"
                    );
                }
            }
        }
        // At the flange origin the point Jacobian is the linear block.
        let last = chain.flange_link_index();
        let jp = chain
            .point_jacobian(&q, last, &Point3::from(t0.translation.vector))
            .unwrap();
        assert!((jp - j.fixed_rows::<3>(0)).abs().max() < 1e-12);
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    check_jacobian(&aubo(), 2);
    check_jacobian(&ur5(), 3);
    let c = ur5();
    assert!(matches!(
        c.point_jacobian(&[0.0; 6], 99, &Point3::origin()),
        Err(CoreError::InvalidInput { .. })
    ));
}

#[test]
fn manipulability_vanishes_at_singularities() {
    let c = aubo();
    let q = [0.3, 0.4, 1.0, 0.2, 0.8, 0.1];
    assert!(c.manipulability(&q) > 1e-3);
    assert!(c.min_singular_value(&q) > 1e-3);
    let wrist = [0.3, 0.4, 1.0, 0.2, 0.0, 0.1];
    assert!(c.min_singular_value(&wrist) < 1e-12);
    assert!(c.manipulability(&wrist) < 1e-12);
    let elbow = [0.3, 0.4, 0.0, 0.2, 0.8, 0.1];
    assert!(c.min_singular_value(&elbow) < 1e-12);
    assert!(c.min_singular_value(&[f64::NAN; 6]).is_nan());
}

fn ik_round_trip(chain: &SerialChain, n: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut total = 0usize;
    for _ in 0..n {
        let q = random_q(&mut rng, chain);
        let t = chain.fk(&q);
        let sols = chain.ik(&t, None).unwrap();
        assert!(!sols.is_empty() && sols.len() <= 8 * 32, "q={q:?}");
        total += sols.len();
        let found = sols
            .iter()
            .map(|s| max_abs_diff(s, &q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            found < 1e-7,
            "q={q:?} not among solutions (closest {found})"
        );
        for s in &sols {
            assert!(chain.within_limits(s, 0.0));
            let e = pose_err(&chain.fk(s), &t);
            assert!(e < 1e-9, "q={q:?} sol={s:?} err={e}");
        }
        // Sorted nearest q_near first; q itself comes first.
        let near = chain.ik(&t, Some(&q)).unwrap();
        assert!(max_abs_diff(&near[0], &q) < 1e-7);
        let branches = chain.ik_branches(&t, Some(&q)).unwrap();
        assert!(branches.len() <= 8 && max_abs_diff(&branches[0], &q) < 1e-7);
        for b in &branches {
            assert!(chain.within_limits(b, 0.0) && sols.contains(b));
        }
    }
    assert!(total >= n);
}

#[test]
fn ik_round_trip_aubo() {
    ik_round_trip(&aubo(), 10_000, 10);
}

#[test]
fn ik_round_trip_ur5() {
    ik_round_trip(&ur5(), 10_000, 11);
}

/// The least-jump branch picked from all of `ik_branches` (the selection `ik_nearest` prunes).
fn least_jump_of_all(
    chain: &SerialChain,
    t: &Isometry3,
    near: &JointVector,
    weight: &[f64; 6],
    max_jump: f64,
) -> Option<JointVector> {
    let jump = |q: &JointVector| {
        (0..6)
            .map(|i| (q[i] - near[i]).abs() * weight[i])
            .fold(0.0, f64::max)
    };
    chain
        .ik_branches(t, Some(near))
        .unwrap()
        .into_iter()
        .map(|q| (jump(&q), q))
        .filter(|(j, _)| *j <= max_jump)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, q)| q)
}

/// Asserts that `ik_nearest` at `q`'s pose from `near` (weights and jump bound varied with
/// `k`) is the least-jump branch of all; true when there is one.
fn nearest_matches_all_branches(
    chain: &SerialChain,
    q: &JointVector,
    near: &JointVector,
    k: usize,
) -> bool {
    let t = chain.fk(q);
    let weight = if k % 2 == 0 {
        [1.0; 6]
    } else {
        [1.0, 1.0, 1.0, 0.25, 1.0, 0.25]
    };
    let max_jump = [0.05, 0.5, 10.0][k % 3];
    let want = least_jump_of_all(chain, &t, near, &weight, max_jump);
    let got = chain.ik_nearest(&t, near, &weight, max_jump).unwrap();
    assert_eq!(got, want, "q={q:?} near={near:?} max_jump={max_jump}");
    got.is_some()
}

#[test]
fn ik_nearest_is_the_least_jump_branch() {
    // Path following asks for the pose of a configuration near the last one; the pruned
    // closed form must pick what the full set of branches would, bit for bit, also where
    // branches merge (wrist, elbow) and where no branch is near enough.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut found, mut none) = (0, 0);
    for chain in [aubo(), ur5()] {
        for k in 0..4000 {
            let mut q = random_q(&mut rng, &chain);
            match k % 4 {
                1 => q[4] = rng.gen_range(-1e-9..1e-9), // wrist singular
                2 => q[2] = rng.gen_range(-1e-7..1e-7), // elbow stretched
                _ => {}
            }
            let near: JointVector = std::array::from_fn(|i| q[i] + rng.gen_range(-0.3..0.3));
            if nearest_matches_all_branches(&chain, &q, &near, k) {
                found += 1
            } else {
                none += 1
            }
        }
    }
    assert!(found > 1000 && none > 1000, "found {found}, none {none}");
    // A non-UR arm: the numeric solver's branches, chosen by the same rule.
    let numeric = SerialChain::from_urdf_str(&non_ur_urdf(), "base_link", "wrist3_Link").unwrap();
    assert!(matches!(numeric.ik_solver(), IkSolver::Numeric(_)));
    let mut numeric_found = 0;
    for k in 0..12 {
        let q = random_q(&mut rng, &numeric);
        let near: JointVector = std::array::from_fn(|i| q[i] + rng.gen_range(-0.2..0.2));
        numeric_found += usize::from(nearest_matches_all_branches(&numeric, &q, &near, k));
    }
    assert!(numeric_found >= 4, "numeric found {numeric_found} of 12");
    let bad = [f64::NAN; 6];
    assert!(aubo()
        .ik_nearest(&aubo().fk(&[0.0; 6]), &bad, &[1.0; 6], 1.0)
        .is_err());
}

#[test]
fn ik_respects_world_from_base() {
    let base = Isometry3::from_parts(
        Vector3::new(0.3, -1.2, 0.5).into(),
        UnitQuaternion::from_euler_angles(0.2, -0.4, 1.1),
    );
    let c = aubo().with_world_from_base(base);
    let q = [0.5, -0.3, 1.2, 0.4, -0.9, 2.0];
    let t = c.fk(&q);
    assert!(pose_err(&t, &(base * aubo().fk(&q))) < 1e-14);
    let sols = c.ik(&t, Some(&q)).unwrap();
    assert!(max_abs_diff(&sols[0], &q) < 1e-9);
}

#[test]
fn ik_singular_poses_are_finite() {
    for chain in [aubo(), ur5()] {
        let cases: [JointVector; 8] = [
            [0.3, 0.4, 1.0, 0.2, 0.0, 0.1],  // wrist: sin θ5 = 0
            [0.3, 0.4, 1.0, 0.2, 1e-9, 0.1], // near wrist
            [0.3, 0.4, 1.0, 0.2, PI, 0.1],   // wrist flipped
            [0.3, 0.4, 0.0, 0.2, 0.8, 0.1],  // elbow stretched
            [0.3, 0.4, 1e-9, 0.2, 0.8, 0.1], // near elbow
            [0.0; 6],                        // home (AUBO straight up: stretched and wrist)
            [0.3, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0543261909900767, 0.0, 0.0, 0.0, 0.0, 3.0543261909900767], // home, q1/q6 at AUBO's limit
        ];
        for q in &cases {
            let t = chain.fk(q);
            for near in [None, Some(q)] {
                let sols = chain.ik(&t, near).unwrap();
                assert!(
                    !sols.is_empty() || !chain.within_limits(q, 0.0),
                    "no solution at {q:?}"
                );
                for s in &sols {
                    assert!(s.iter().all(|v| v.is_finite()));
                    let e = pose_err(&chain.fk(s), &t);
                    assert!(e < 1e-6, "q={q:?} sol={s:?} err={e}");
                }
            }
            // With q_near the original configuration comes first (when it is within limits:
            // q5 = π is outside AUBO's ±175°).
            if !chain.within_limits(q, 0.0) {
                continue;
            }
            let sols = chain.ik(&t, Some(q)).unwrap();
            assert!(
                max_abs_diff(&sols[0], q) < 1e-3,
                "q={q:?} first={:?}",
                sols[0]
            );
        }
    }
}

/// Within 1e-9 rad of the wrist singularity with the elbow stretched (found by hypothesis):
/// the J4 origin is known to ~1e-8 m only, so the original branch may be dropped as
/// inexact; whatever is returned is exact.
#[test]
fn ik_double_corner_returns_only_exact_solutions() {
    for chain in [aubo(), ur5()] {
        for q in [
            [0.0, 0.0, 0.0, 1.0, 1e-9, 0.0],
            [0.0, 0.0, 0.0, 3.0, 1e-7, 0.0],
        ] {
            let t = chain.fk(&q);
            for near in [None, Some(&q)] {
                let sols = chain.ik(&t, near).unwrap();
                for s in &sols {
                    assert!(pose_err(&chain.fk(s), &t) < 1e-8, "q={q:?} sol={s:?}");
                }
            }
        }
    }
}

#[test]
fn ik_unreachable_and_invalid() {
    let c = aubo();
    let far = Isometry3::translation(5.0, 0.0, 0.0);
    assert!(c.ik(&far, None).unwrap().is_empty());
    // Inside the |d4| cylinder around J1.
    let inside = Isometry3::translation(0.0, 0.0, 0.8);
    assert!(c
        .ik(&inside, None)
        .unwrap()
        .iter()
        .all(|s| pose_err(&c.fk(s), &inside) < 1e-9));
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert!(
        matches!(c.ik(&nan, None), Err(CoreError::InvalidInput { field, .. }) if field == "world_from_flange")
    );
    let qn = [0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0];
    assert!(
        matches!(c.ik(&Isometry3::identity(), Some(&qn)), Err(CoreError::InvalidInput { field, .. }) if field == "q_near")
    );
}

#[test]
fn matrix_to_isometry_checks_rigidity() {
    let t = aubo().fk(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let back = isometry_from_matrix("pose", &t.to_homogeneous()).unwrap();
    assert!(pose_err(&back, &t) < 1e-14);
    let mut m = t.to_homogeneous();
    m[(0, 0)] *= 2.0;
    assert!(
        matches!(isometry_from_matrix("pose", &m), Err(CoreError::InvalidInput { field, .. }) if field == "pose")
    );
    let mut m = t.to_homogeneous();
    m[(3, 0)] = 0.1;
    assert!(isometry_from_matrix("pose", &m).is_err());
    let mut m = t.to_homogeneous();
    m[(1, 3)] = f64::NAN;
    assert!(isometry_from_matrix("pose", &m).is_err());
    // A reflection is not a rotation.
    let m = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, 1.0, -1.0, 1.0));
    assert!(isometry_from_matrix("pose", &m).is_err());
}

// --- numeric fallback -------------------------------------------------------------------

/// AUBO with the wrist2 joint moved 3 cm along x: J4 and J5 no longer intersect.
fn non_ur_urdf() -> String {
    AUBO_URDF.replace(
        r#"<origin xyz="0 0.1025 0""#,
        r#"<origin xyz="0.03 0.1025 0""#,
    )
}

#[test]
fn numeric_ik_for_non_ur_arm() {
    let xml = non_ur_urdf();
    assert_ne!(xml, AUBO_URDF);
    let c = SerialChain::from_urdf_str(&xml, "base_link", "wrist3_Link").unwrap();
    assert!(matches!(c.ik_solver(), IkSolver::Numeric(_)));
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let mut found = 0;
    for _ in 0..10 {
        let q = random_q(&mut rng, &c);
        let t = c.fk(&q);
        let sols = c.ik(&t, None).unwrap();
        assert!(!sols.is_empty());
        for s in &sols {
            assert!(c.within_limits(s, 0.0));
            assert!(pose_err(&c.fk(s), &t) < 1e-9);
        }
        if sols.iter().any(|s| max_abs_diff(s, &q) < 1e-6) {
            found += 1;
        }
        // Seeded from q_near, the original comes first.
        let near = c.ik(&t, Some(&q)).unwrap();
        assert!(max_abs_diff(&near[0], &q) < 1e-6);
        // Deterministic.
        assert_eq!(sols, c.ik(&t, None).unwrap());
    }
    assert!(
        found >= 5,
        "numeric IK found the original q only {found}/10 times"
    );
}

// --- bad URDFs ----------------------------------------------------------------------------

fn robot_model_reason(r: Result<SerialChain, CoreError>) -> String {
    match r {
        Err(CoreError::RobotModel { reason }) => reason,
        other => panic!("expected RobotModel error, got {other:?}"),
    }
}

#[test]
fn bad_urdfs_name_the_culprit() {
    // Malformed XML.
    let r = robot_model_reason(SerialChain::from_urdf_str(
        "<robot name='x'><link",
        "a",
        "b",
    ));
    assert!(r.contains("malformed URDF"), "{r}");
    // Missing links.
    let r = robot_model_reason(SerialChain::from_urdf_str(AUBO_URDF, "base_link", "tool0"));
    assert!(r.contains("flange_link 'tool0'"), "{r}");
    let r = robot_model_reason(SerialChain::from_urdf_str(AUBO_URDF, "nope", "wrist3_Link"));
    assert!(r.contains("base_link 'nope'"), "{r}");
    // Not below the base.
    let r = robot_model_reason(SerialChain::from_urdf_str(
        AUBO_URDF,
        "wrist1_Link",
        "upperArm_Link",
    ));
    assert!(
        r.contains("upperArm_Link") && r.contains("not below"),
        "{r}"
    );
    // Too few joints.
    let r = robot_model_reason(SerialChain::from_urdf_str(
        AUBO_URDF,
        "base_link",
        "wrist2_Link",
    ));
    assert!(r.contains("has 5 revolute joints"), "{r}");
    // Prismatic.
    let xml = AUBO_URDF.replacen(
        r#"<joint name="foreArm_joint" type="revolute">"#,
        r#"<joint name="foreArm_joint" type="prismatic">"#,
        1,
    );
    let r = robot_model_reason(SerialChain::from_urdf_str(&xml, "base_link", "wrist3_Link"));
    assert!(
        r.contains("foreArm_joint") && r.contains("Prismatic"),
        "{r}"
    );
    // Seven joints: one more revolute joint after the flange.
    let extra = r#"<link name="extra_Link"/>
  <joint name="extra_joint" type="revolute">
    <origin xyz="0 0 0.05" rpy="0 0 0" />
    <parent link="wrist3_Link" />
    <child link="extra_Link" />
    <axis xyz="0 0 1" />
    <limit lower="-3" upper="3" effort="1" velocity="1" />
  </joint>
</robot>"#;
    let xml = AUBO_URDF.replace("</robot>", extra);
    let r = robot_model_reason(SerialChain::from_urdf_str(&xml, "base_link", "extra_Link"));
    assert!(
        r.contains("has 7 revolute joints") && r.contains("extra_joint"),
        "{r}"
    );
    // Zero axis.
    let xml = AUBO_URDF.replacen(r#"<axis xyz="0 0 1" />"#, r#"<axis xyz="0 0 0" />"#, 1);
    let r = robot_model_reason(SerialChain::from_urdf_str(&xml, "base_link", "wrist3_Link"));
    assert!(r.contains("shoulder_joint") && r.contains("axis"), "{r}");
    // Inverted limits.
    let xml = AUBO_URDF.replacen(
        r#"lower="-3.054326190990076759616458844855""#,
        r#"lower="3.1""#,
        1,
    );
    let r = robot_model_reason(SerialChain::from_urdf_str(&xml, "base_link", "wrist3_Link"));
    assert!(r.contains("shoulder_joint") && r.contains("limits"), "{r}");
}

// --- robot model ----------------------------------------------------------------------------

#[test]
#[allow(clippy::approx_constant)] // the data files state 3.14 rad/s
fn builtin_models_and_capsules() {
    for (m, n_caps) in [(RobotModel::aubo_i10(), 7), (RobotModel::ur5(), 7)] {
        assert_eq!(m.capsules.len(), n_caps);
        let q = [0.2, -0.5, 0.9, 0.1, -0.7, 1.3];
        let caps = m.capsules_world(&q);
        let frames = m.chain.link_frames(&q);
        for (c, w) in m.capsules.iter().zip(&caps) {
            assert!(((frames[c.link] * c.p0) - w.0).norm() < 1e-14);
            assert!(((frames[c.link] * c.p1) - w.1).norm() < 1e-14);
            assert_eq!(c.radius, w.2);
        }
        // Adjacent capsules are never checked.
        for i in 0..6 {
            assert!(m.self_collision_ignore.contains(&(i, i + 1)));
        }
    }
    let a = RobotModel::aubo_i10();
    assert_eq!(a.velocity_limits, [3.14, 3.14, 2.5656, 2.6, 2.6, 2.6]);
    assert_eq!(RobotModel::ur5().velocity_limits, [3.14159; 6]);
    assert!(a.self_collision_ignore.contains(&(1, 4))); // shoulder–wrist1, a disabled pair
    assert!(!a.self_collision_ignore.contains(&(0, 4)));
    assert_eq!(
        a.acceleration_limits,
        Some([30.0, 30.0, 30.0, 25.0, 25.0, 25.0])
    );
    assert_eq!(RobotModel::ur5().acceleration_limits, None);
}

#[test]
fn robot_model_rejects_bad_capsules() {
    let chain = aubo();
    let bad = |c: LinkCapsule| RobotModel::new(chain.clone(), vec![c], &[], None, None);
    let ok = LinkCapsule {
        link: 1,
        p0: Point3::origin(),
        p1: Point3::new(0.0, 0.0, 0.1),
        radius: 0.05,
    };
    assert!(bad(ok.clone()).is_ok());
    let e = bad(LinkCapsule {
        link: 9,
        ..ok.clone()
    })
    .unwrap_err();
    assert!(
        matches!(e, CoreError::InvalidInput { ref field, .. } if field == "capsules[0].link"),
        "{e}"
    );
    let e = bad(LinkCapsule {
        radius: -1.0,
        ..ok.clone()
    })
    .unwrap_err();
    assert!(
        matches!(e, CoreError::InvalidInput { ref field, .. } if field == "capsules[0].radius"),
        "{e}"
    );
    let e = bad(LinkCapsule {
        p0: Point3::new(f64::NAN, 0.0, 0.0),
        ..ok
    })
    .unwrap_err();
    assert!(matches!(e, CoreError::InvalidInput { .. }));
    let e = RobotModel::from_urdf_and_capsule_json(AUBO_URDF, "base_link", "wrist3_Link", "{")
        .unwrap_err();
    assert!(matches!(e, CoreError::InvalidInput { ref field, .. } if field == "capsule_json"));
}

#[test]
fn urdf_without_velocities_gives_infinite_limits() {
    let xml = AUBO_URDF.replace(r#"velocity="3.1416""#, r#"velocity="0""#);
    let chain = SerialChain::from_urdf_str(&xml, "base_link", "wrist3_Link").unwrap();
    let m = RobotModel::new(chain.clone(), vec![], &[], None, None).unwrap();
    assert_eq!(m.velocity_limits[0], f64::INFINITY);
    assert!((m.velocity_limits[2] - 2.5656).abs() < 1e-15);
    assert!(RobotModel::new(chain, vec![], &[], Some([0.0; 6]), None).is_err());
}

#[test]
fn model_is_send_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<RobotModel>();
    assert_send_sync::<SerialChain>();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The parser never panics on mangled URDF text.
    #[test]
    fn urdf_parser_never_panics(cut in 0usize..AUBO_URDF.len(), junk in "[<>/=\" a-z0-9]{0,12}") {
        let mut s = AUBO_URDF.to_string();
        let cut = (0..=cut).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
        s.insert_str(cut, &junk);
        let _ = SerialChain::from_urdf_str(&s, "base_link", "wrist3_Link");
        let _ = SerialChain::from_urdf_str(&AUBO_URDF[..cut], "base_link", "wrist3_Link");
    }

    /// IK of any finite pose returns finite, pose-reproducing solutions.
    #[test]
    fn ik_any_pose_is_finite(x in -1.5f64..1.5, y in -1.5f64..1.5, z in -1.0f64..1.8,
                              r in -PI..PI, p in -PI..PI, w in -PI..PI) {
        let t = Isometry3::from_parts(Vector3::new(x, y, z).into(), UnitQuaternion::from_euler_angles(r, p, w));
        for c in [aubo(), ur5()] {
            let sols = c.ik(&t, None).unwrap();
            for s in &sols {
                prop_assert!(s.iter().all(|v| v.is_finite()));
                prop_assert!(pose_err(&c.fk(s), &t) < 1e-8);
            }
        }
    }
}
