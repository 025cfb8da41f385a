//! Planning (§3, Fig. 8 and the baselines): a [`Problem`] and [`PlannerSettings`] in, a
//! [`PlanReport`] out, through one interface ([`plan`] with a [`PlannerKind`]).
//!
//! The stages share one context and one early-return type ([`context`]):
//! resolve → motion (flange path → follow → fallback for "apf"; RRT-Connect; Jia's A*) →
//! smooth → finish (validation). Settings are nested by stage ([`settings`]).

mod context;
mod corner_blend;
mod fallback;
pub mod farthest_shortcut;
mod finish;
mod flange_path;
mod follow;
pub mod jia_astar;
pub mod nearest;
mod planners;
mod problem;
mod report;
mod resolve;
pub mod rrt_connect;
pub mod settings;
mod smooth;
pub mod spline_smoothing;
mod status;
pub mod time_law;

pub use flange_path::SEARCH_MARGIN_M;
pub use planners::{plan, PlannerKind, PLANNERS};
pub use problem::{Endpoint, Problem};
pub use report::{PlanReport, StageTimes};
pub use settings::{
    FallbackStage, JiaStage, PlannerSettings, PostureStage, SearchStage, SmoothingStage,
    ValidationStage,
};
pub use status::{FaultKind, PlanStatus};

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::arm::{ArmWorld, ValidationSettings, Validator};
    use crate::budget::Budget;
    use crate::geometry::{ConvexPolyhedron, Scene};
    use crate::kinematics::{JointVector, RobotModel};
    use crate::math::{Point3, Rotation3, Vector3};
    use std::time::Instant;

    pub(crate) fn case_scene(case: u8) -> Scene {
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        let boxes = if case == 1 {
            vec![
                b([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                b([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ]
        } else {
            vec![
                b([-0.55, 0.185, 0.15], [0.1, 0.5, 0.3]),
                b([-0.22, 0.42, 0.08], [0.2, 0.2, 0.16]),
            ]
        };
        Scene::new(boxes, 0.0).unwrap()
    }

    /// The AUBO-i10 planned from `case_q(case)` to its goal in `case_scene(case)` with
    /// `settings`, asserted a success: `(scene, q_path)`.
    pub(crate) fn planned_case(case: u8, settings: &PlannerSettings) -> (Scene, Vec<JointVector>) {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(case);
        let problem = case_problem(&robot, &scene, case);
        let out = plan(&problem, settings, PlannerKind::Apf, &Budget::unlimited()).unwrap();
        assert_eq!(out.status, PlanStatus::Success, "{}", out.message);
        (scene, out.q_path)
    }

    /// Case `case`'s joint start and goal ([`case_q`]) for `robot` among `scene`.
    pub(crate) fn case_problem<'a>(
        robot: &'a RobotModel,
        scene: &'a Scene,
        case: u8,
    ) -> Problem<'a> {
        let (qs, qg) = case_q(case);
        Problem {
            robot,
            scene,
            start: Endpoint::Joints(qs),
            goal: Endpoint::Joints(qg),
        }
    }

    pub(crate) fn case_q(case: u8) -> (JointVector, JointVector) {
        if case == 1 {
            (
                [
                    0.11606810254028366,
                    0.06480116445468731,
                    -2.3692110114874025,
                    0.7075804776477028,
                    1.6868644293351789,
                    0.0,
                ],
                [
                    -0.7290359175048113,
                    0.49239686686325834,
                    -1.2134270293821388,
                    1.4357687573443956,
                    0.8417604092900781,
                    0.0,
                ],
            )
        } else {
            (
                [
                    -1.842166452725018,
                    -0.1751561113134299,
                    -2.4924903983810847,
                    0.8242583665221384,
                    -0.2713701259301189,
                    0.0,
                ],
                [
                    -0.2524239868040361,
                    0.5565244598793004,
                    -1.7659599684405083,
                    0.8191082252699844,
                    1.3183723399908613,
                    0.0,
                ],
            )
        }
    }

    fn run(
        robot: &RobotModel,
        scene: &Scene,
        qs: JointVector,
        qg: JointVector,
        s: &PlannerSettings,
        planner: PlannerKind,
    ) -> PlanReport {
        let problem = Problem {
            robot,
            scene,
            start: Endpoint::Joints(qs),
            goal: Endpoint::Joints(qg),
        };
        plan(&problem, s, planner, &s.budget().unwrap()).unwrap()
    }

    #[test]
    fn paper_cases_succeed_and_validate() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let scene = case_scene(case);
            let (qs, qg) = case_q(case);
            for (fallback, posture) in [(true, true), (false, true), (true, false)] {
                let mut s = PlannerSettings::default();
                s.fallback.enabled = fallback;
                s.posture.enabled = posture;
                let t = Instant::now();
                let out = run(&robot, &scene, qs, qg, &s, PlannerKind::Apf);
                println!(
                    "case {case} fallback {fallback} posture {posture}: {:?} {} n={} adj={} stretches={:?} clr={:.4} {:?} {:.3} ms",
                    out.status, out.message, out.q_path.len(), out.posture_adjustments, out.fallback_stretches,
                    out.min_clearance_m, out.times, t.elapsed().as_secs_f64() * 1e3
                );
                if fallback {
                    assert_eq!(out.status, PlanStatus::Success);
                }
                if out.status == PlanStatus::Success {
                    assert_independently_valid(&robot, &scene, &s, &out, qs, qg);
                }
            }
        }
    }

    fn assert_independently_valid(
        robot: &RobotModel,
        scene: &Scene,
        s: &PlannerSettings,
        out: &PlanReport,
        qs: JointVector,
        qg: JointVector,
    ) {
        let mut v = Validator::new(
            ArmWorld::new(robot, scene),
            ValidationSettings {
                clearance_m: s.validation.clearance_m,
                ..ValidationSettings::default()
            },
        );
        assert!(v.path(&out.q_path).valid);
        assert_eq!(out.q_path.first(), Some(&qs));
        assert_eq!(out.q_path.last(), Some(&qg));
    }

    #[test]
    fn every_planner_runs_through_the_same_call() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let (qs, qg) = case_q(1);
        let s = PlannerSettings {
            time_limit_secs: 60.0,
            max_nodes: 2_000_000,
            ..PlannerSettings::default()
        };
        for (kind, name) in PLANNERS {
            assert_eq!(PlannerKind::from_name(name).unwrap(), kind);
            assert_eq!(kind.name(), name);
            let a = run(&robot, &scene, qs, qg, &s, kind);
            let b = run(&robot, &scene, qs, qg, &s, kind);
            assert_eq!(a.status, PlanStatus::Success, "{name}: {}", a.message);
            assert_eq!(a.q_path, b.q_path, "{name} is deterministic");
            assert_independently_valid(&robot, &scene, &s, &a, qs, qg);
        }
        assert!(PlannerKind::from_name("rrt").is_err());
    }

    /// A box `gap_m` above the highest capsule at the case-1 start (its bottom face is
    /// horizontal and above the capsule's top, so `gap_m` is that capsule's distance to it).
    fn scene_with_box_above_start(robot: &RobotModel, gap_m: f64) -> Scene {
        let (qs, _) = case_q(1);
        let mut caps = vec![(Point3::origin(), Point3::origin(), 0.0); robot.capsules.len()];
        robot.capsules_world_into(&qs, &mut caps);
        let (top, xy) = caps
            .iter()
            .map(|(p0, p1, r)| {
                let p = if p0.z > p1.z { p0 } else { p1 };
                (p.z + r, (p.x, p.y))
            })
            .fold((f64::NEG_INFINITY, (0.0, 0.0)), |a, b| {
                if b.0 > a.0 {
                    b
                } else {
                    a
                }
            });
        let mut obstacles: Vec<ConvexPolyhedron> = case_scene(1)
            .obstacles()
            .iter()
            .map(|o| o.raw.clone())
            .collect();
        obstacles.push(
            ConvexPolyhedron::from_box(
                &Point3::new(xy.0, xy.1, top + gap_m + 0.025),
                &Vector3::new(0.3, 0.3, 0.05),
                &Rotation3::identity(),
            )
            .unwrap(),
        );
        Scene::new(obstacles, 0.0).unwrap()
    }

    /// Issue 11 item 3: a start 5 mm from an obstacle under a 15 mm clearance is planned from,
    /// at a working clearance of half that, which the whole trajectory keeps (re-checked by
    /// brute-force distances, not the validator); a start in contact is refused, naming the
    /// link and the obstacle.
    #[test]
    fn a_start_closer_than_the_clearance_plans_and_contact_is_refused() {
        let robot = RobotModel::aubo_i10();
        let (qs, qg) = case_q(1);
        let scene = scene_with_box_above_start(&robot, 0.005);
        let s = PlannerSettings::default();
        assert_eq!(s.validation.clearance_m, 0.015);
        let out = run(&robot, &scene, qs, qg, &s, PlannerKind::Apf);
        assert_eq!(out.status, PlanStatus::Success, "{}", out.message);
        assert!(
            (out.clearance_m - 0.0025).abs() < 1e-6,
            "{}",
            out.clearance_m
        );
        assert!(
            out.message
                .contains("clearance lowered from 15.0 mm to 2.5 mm"),
            "{}",
            out.message
        );
        assert!(out.message.contains("obstacle 2"), "{}", out.message);
        let mut caps = Vec::new();
        let world = ArmWorld::new(&robot, &scene);
        let mut least = f64::INFINITY;
        for w in out.trajectory.windows(2) {
            for k in 0..8 {
                let t = f64::from(k) / 8.0;
                let q: JointVector = std::array::from_fn(|i| w[0][i] + t * (w[1][i] - w[0][i]));
                world.capsules_at(&q, &mut caps);
                for cap in &caps {
                    for o in scene.obstacles() {
                        least = least.min(crate::arm::link_distance::brute_capsule_distance(
                            cap, &o.raw,
                        ));
                    }
                }
            }
        }
        // Sampled distances converge from above: 1e-4 m of slack for the sampling.
        assert!(
            least >= out.clearance_m - 1e-4,
            "{least} < {}",
            out.clearance_m
        );
        assert!(
            least < 0.015,
            "the start itself is closer than the requested clearance"
        );

        // An end between the clearance and twice it keeps the requested clearance.
        let out = run(
            &robot,
            &scene_with_box_above_start(&robot, 0.02),
            qs,
            qg,
            &s,
            PlannerKind::Apf,
        );
        assert_eq!(out.status, PlanStatus::Success, "{}", out.message);
        assert_eq!(out.clearance_m, 0.015);
        assert!(
            !out.message.contains("clearance lowered"),
            "{}",
            out.message
        );

        let touching = scene_with_box_above_start(&robot, -0.002);
        let out = run(&robot, &touching, qs, qg, &s, PlannerKind::Apf);
        assert_eq!(out.status, PlanStatus::StartInCollision, "{}", out.message);
        let Some(crate::arm::StateFault::Obstacle {
            obstacle,
            distance_m,
            ..
        }) = out.fault
        else {
            panic!("{:?}", out.fault)
        };
        assert_eq!(obstacle, 2);
        assert!(distance_m < 0.0 && distance_m > -0.003, "{distance_m}");
        assert!(
            out.message.contains("in contact with obstacle 2"),
            "{}",
            out.message
        );
        assert!(out.message.contains("link "), "{}", out.message);
    }

    #[test]
    fn outcomes_name_their_culprit() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let (qs, qg) = case_q(1);
        let mut bad = qs;
        bad[1] = 4.0;
        let s = PlannerSettings::default();
        let out = run(&robot, &scene, bad, qg, &s, PlannerKind::Apf);
        assert_eq!(out.status, PlanStatus::StartOutOfLimits);
        assert!(matches!(
            out.fault,
            Some(crate::arm::StateFault::OutOfLimits { joint: 1, .. })
        ));
        assert!(out.message.contains("joint 1"), "{}", out.message);
        let cancel = crate::cancel::CancelFlag::new();
        cancel.cancel();
        for kind in [
            PlannerKind::Apf,
            PlannerKind::RrtConnect,
            PlannerKind::JiaAstar,
        ] {
            let problem = Problem {
                robot: &robot,
                scene: &scene,
                start: Endpoint::Joints(qs),
                goal: Endpoint::Joints(qg),
            };
            let budget = s.budget().unwrap().with_cancel(cancel.clone());
            let out = plan(&problem, &s, kind, &budget).unwrap();
            assert_eq!(
                out.status,
                PlanStatus::TimeLimit,
                "{kind:?}: {}",
                out.message
            );
        }
    }

    #[test]
    fn a_budget_spent_after_the_motion_stage_ends_the_plan() {
        // Joint-space RRT-Connect in an empty scene takes the straight motion without reading
        // the budget, so the first read is the one between the stages.
        let robot = RobotModel::aubo_i10();
        let scene = Scene::new(vec![], 0.0).unwrap();
        let s = PlannerSettings::default();
        let problem = case_problem(&robot, &scene, 1);
        let free = plan(&problem, &s, PlannerKind::RrtConnect, &Budget::unlimited()).unwrap();
        assert_eq!(free.status, PlanStatus::Success, "{}", free.message);
        let spent = Budget::unlimited().with_poll(std::time::Duration::ZERO, || true);
        let out = plan(&problem, &s, PlannerKind::RrtConnect, &spent).unwrap();
        assert_eq!(out.status, PlanStatus::TimeLimit, "{}", out.message);
        assert!(
            out.message.contains("before the final validation"),
            "{}",
            out.message
        );
        assert!(out.q_path.is_empty() && out.trajectory.is_empty());
        // Spent from the third read on: the two reads between the stages pass, the smoothing's
        // first round stops it.
        let reads = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = reads.clone();
        let late = Budget::unlimited().with_poll(std::time::Duration::ZERO, move || {
            counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst) >= 2
        });
        let out = plan(&problem, &s, PlannerKind::RrtConnect, &late).unwrap();
        assert_eq!(out.status, PlanStatus::TimeLimit, "{}", out.message);
        assert!(out.message.contains("while smoothing"), "{}", out.message);
        assert!(out.trajectory.is_empty());
        assert!(reads.load(std::sync::atomic::Ordering::SeqCst) >= 3);
    }
}
