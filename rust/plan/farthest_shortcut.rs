//! Deterministic shortcut of a joint path: from each kept waypoint, jump to the farthest later
//! waypoint reached by a straight motion that passes a coarse screening check (found by
//! exponential, then binary, search): `O(k log n)` cheap checks for `k` kept waypoints of `n`,
//! instead of a budget of random attempts each validated in full.
//!
//! The screening is a necessary condition only (the screened states lie on the motion and are
//! checked with the validator's clearances, but no finer than [`SCREEN_JOINT_STEP_RAD`]), so
//! the kept motions are *candidates*: the caller validates what it keeps of them at the full
//! resolution (the smoothing validates the spline through them, and each chord before it
//! repairs from it). Visibility along a path is not monotone, so the binary search finds *a*
//! far waypoint, not always the farthest.

use crate::arm::Validator;
use crate::kinematics::JointVector;

/// Joint resolution of the screening (rad): coarse, so a blocked candidate is usually refused
/// after a few states and a free one costs little more than its certified stretches.
pub const SCREEN_JOINT_STEP_RAD: f64 = 0.1;
/// Flange resolution of the screening (m).
pub const SCREEN_TOOL_STEP_M: f64 = 0.05;

/// Indices into `path` of the waypoints kept by the farthest-screened rule, first and last
/// included (every index for a path of fewer than 3 waypoints).
#[must_use]
pub fn farthest_screened_shortcut(
    validator: &mut Validator<'_>,
    path: &[JointVector],
) -> Vec<usize> {
    farthest_shortcut(validator, path, screened)
}

/// The same rule with every kept motion validated at the validator's own resolution: the
/// kept motions are valid (the next waypoint is kept when nothing farther is, its motion
/// trusted as given).
#[must_use]
pub fn farthest_visible_shortcut(
    validator: &mut Validator<'_>,
    path: &[JointVector],
) -> Vec<usize> {
    farthest_shortcut(validator, path, |v, a, b| v.motion_valid(a, b))
}

type MotionCheck = fn(&mut Validator<'_>, &JointVector, &JointVector) -> bool;

fn farthest_shortcut(
    validator: &mut Validator<'_>,
    path: &[JointVector],
    check: MotionCheck,
) -> Vec<usize> {
    let n = path.len();
    if n < 3 {
        return (0..n).collect();
    }
    let mut out = vec![0];
    let mut i = 0;
    while i + 1 < n {
        i = farthest_passing(validator, path, i, check);
        out.push(i);
    }
    out
}

/// The farthest `j > i` whose motion from `path[i]` passes `check`, by exponential then binary
/// search (`i + 1` when none beyond it does).
fn farthest_passing(
    validator: &mut Validator<'_>,
    path: &[JointVector],
    i: usize,
    check: MotionCheck,
) -> usize {
    let last = path.len() - 1;
    let mut visible = i + 1;
    let mut blocked = path.len();
    let mut step = 2;
    // Exponential: i+2, i+4, i+8, … until a blocked one or the end.
    while visible < last {
        let j = (i + step).min(last);
        if check(validator, &path[i], &path[j]) {
            visible = j;
            step *= 2;
        } else {
            blocked = j;
            break;
        }
    }
    // Binary between the farthest visible and the first blocked.
    while blocked - visible > 1 && blocked <= last {
        let mid = visible + (blocked - visible) / 2;
        if check(validator, &path[i], &path[mid]) {
            visible = mid;
        } else {
            blocked = mid;
        }
    }
    visible
}

/// The motion checked at the coarse screening resolution (same clearances).
fn screened(validator: &mut Validator<'_>, qa: &JointVector, qb: &JointVector) -> bool {
    let fine = validator.settings;
    validator.settings.joint_step_rad = fine.joint_step_rad.max(SCREEN_JOINT_STEP_RAD);
    validator.settings.tool_step_m = fine.tool_step_m.max(SCREEN_TOOL_STEP_M);
    let ok = validator.motion_valid(qa, qb);
    validator.settings = fine;
    ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmWorld, ValidationSettings};
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_q, planned_case};
    use crate::plan::PlannerSettings;

    fn planned(case: u8) -> (crate::geometry::Scene, Vec<JointVector>) {
        let mut s = PlannerSettings::default();
        s.smoothing.enabled = false;
        planned_case(case, &s)
    }

    /// On the paper cases: ends kept, far fewer waypoints, in order, each kept motion passing
    /// the screening (re-run here on a fresh validator), deterministic.
    #[test]
    fn keeps_ends_and_screened_motions_with_fewer_waypoints() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let (scene, q_path) = planned(case);
            let vs = ValidationSettings {
                clearance_m: 0.015,
                ..ValidationSettings::default()
            };
            let mut v = Validator::new(ArmWorld::new(&robot, &scene), vs);
            let kept = farthest_screened_shortcut(&mut v, &q_path);
            assert_eq!(kept.first(), Some(&0));
            assert_eq!(kept.last(), Some(&(q_path.len() - 1)));
            assert!(kept.windows(2).all(|w| w[0] < w[1]));
            assert!(
                kept.len() < q_path.len() / 4,
                "{} of {}",
                kept.len(),
                q_path.len()
            );
            let coarse = ValidationSettings {
                joint_step_rad: SCREEN_JOINT_STEP_RAD,
                tool_step_m: SCREEN_TOOL_STEP_M,
                ..vs
            };
            let mut fresh = Validator::new(ArmWorld::new(&robot, &scene), coarse);
            let path: Vec<JointVector> = kept.iter().map(|&k| q_path[k]).collect();
            assert!(fresh.path(&path).valid);
            assert_eq!(
                farthest_screened_shortcut(&mut v, &q_path),
                kept,
                "deterministic"
            );
            let visible = farthest_visible_shortcut(&mut v, &q_path);
            let path: Vec<JointVector> = visible.iter().map(|&k| q_path[k]).collect();
            let mut fine = Validator::new(ArmWorld::new(&robot, &scene), vs);
            assert!(fine.path(&path).valid);
            assert!(visible.len() < q_path.len() / 4);
        }
    }

    #[test]
    fn an_unobstructed_path_becomes_one_motion() {
        let robot = RobotModel::aubo_i10();
        let scene = crate::geometry::Scene::new(Vec::new(), 0.0).unwrap();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let (qs, qg) = case_q(1);
        let path: Vec<JointVector> = (0..=10)
            .map(|k| {
                let t = f64::from(k) / 10.0;
                std::array::from_fn(|j| qs[j] + t * (qg[j] - qs[j]))
            })
            .collect();
        assert_eq!(farthest_screened_shortcut(&mut v, &path), vec![0, 10]);
        assert_eq!(farthest_screened_shortcut(&mut v, &path[..2]), vec![0, 1]);
        assert_eq!(farthest_screened_shortcut(&mut v, &path[..1]), vec![0]);
    }
}
