//! RRT-Connect in joint space between two valid configurations (Kuffner and LaValle 2000),
//! seeded and deterministic, followed by shortcut smoothing. The "apf" planner repairs the
//! stretches where the potential field is stuck with it; the "rrt_connect" planner is it.

use crate::arm::Validator;
use crate::budget::{Budget, BudgetStop};
use crate::kinematics::{JointVector, DOF};
use crate::rng::SplitMix64;

/// Settings of one RRT-Connect call (its sample limit is the budget's node limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtSettings {
    /// Largest joint step of one extension (rad, max over joints).
    pub step_rad: f64,
    /// Half-width (rad) added around the box spanned by the two ends when sampling.
    pub sample_margin_rad: f64,
    /// Shortcut attempts after a path is found.
    pub shortcut_attempts: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            step_rad: 0.2,
            sample_margin_rad: 1.2,
            shortcut_attempts: 60,
            seed: 0,
        }
    }
}

/// The fallback's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtOutcome {
    /// The path from `qa` to `qb` inclusive, when found (every motion validated).
    pub path: Option<Vec<JointVector>>,
    /// Tree nodes added.
    pub nodes: usize,
    /// Why it gave up, when it did (samples, time or cancel).
    pub stop: Option<BudgetStop>,
}

struct Tree {
    q: Vec<JointVector>,
    parent: Vec<usize>,
}

impl Tree {
    fn nearest(&self, x: &JointVector) -> usize {
        let mut best = 0;
        let mut bd = f64::INFINITY;
        for (i, q) in self.q.iter().enumerate() {
            let d: f64 = (0..DOF).map(|k| (q[k] - x[k]) * (q[k] - x[k])).sum();
            if d < bd {
                bd = d;
                best = i;
            }
        }
        best
    }
    fn path_to_root(&self, mut i: usize) -> Vec<JointVector> {
        let mut out = vec![self.q[i]];
        while i != 0 {
            i = self.parent[i];
            out.push(self.q[i]);
        }
        out
    }
}

fn steer(from: &JointVector, to: &JointVector, step: f64) -> (JointVector, bool) {
    let m = (0..DOF)
        .map(|k| (to[k] - from[k]).abs())
        .fold(0.0, f64::max);
    if m <= step {
        (*to, true)
    } else {
        let s = step / m;
        (
            std::array::from_fn(|k| from[k] + (to[k] - from[k]) * s),
            false,
        )
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

fn extend(t: &mut Tree, x: &JointVector, v: &mut Validator<'_>, step: f64) -> Extend {
    let n = t.nearest(x);
    let (qn, reached) = steer(&t.q[n], x, step);
    if v.limit_fault(&qn).is_some() || !v.motion_valid(&t.q[n], &qn) {
        return Extend::Trapped;
    }
    t.q.push(qn);
    t.parent.push(n);
    let id = t.q.len() - 1;
    if reached {
        Extend::Reached(id)
    } else {
        Extend::Advanced(id)
    }
}

/// Connects `qa` to `qb` (both valid states) in joint space. One sample per budget node;
/// the budget's clock and cancel flag are read every sample.
pub fn rrt_connect(
    v: &mut Validator<'_>,
    qa: &JointVector,
    qb: &JointVector,
    settings: &RrtSettings,
    budget: &Budget,
) -> RrtOutcome {
    if v.motion_valid(qa, qb) {
        return RrtOutcome {
            path: Some(vec![*qa, *qb]),
            nodes: 0,
            stop: None,
        };
    }
    let lim = v.world.robot.chain.position_limits();
    let lo: JointVector =
        std::array::from_fn(|k| (qa[k].min(qb[k]) - settings.sample_margin_rad).max(lim[k].0));
    let hi: JointVector =
        std::array::from_fn(|k| (qa[k].max(qb[k]) + settings.sample_margin_rad).min(lim[k].1));
    let mut rng = SplitMix64::new(settings.seed);
    let mut ta = Tree {
        q: vec![*qa],
        parent: vec![0],
    };
    let mut tb = Tree {
        q: vec![*qb],
        parent: vec![0],
    };
    let mut a_is_start = true;
    let mut it = 0usize;
    let stop = loop {
        if let Some(stop) = budget.exhausted(it) {
            break stop;
        }
        it += 1;
        let x: JointVector = std::array::from_fn(|k| lo[k] + (hi[k] - lo[k]) * rng.next_f64());
        if let Extend::Advanced(new) | Extend::Reached(new) =
            extend(&mut ta, &x, v, settings.step_rad)
        {
            let target = ta.q[new];
            // Connect: extend tb towards the new node until reached or trapped.
            loop {
                match extend(&mut tb, &target, v, settings.step_rad) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(bid) => {
                        let mut pa = ta.path_to_root(new);
                        pa.reverse();
                        let pb = tb.path_to_root(bid);
                        pa.extend(pb.into_iter().skip(1));
                        if !a_is_start {
                            pa.reverse();
                        }
                        let nodes = ta.q.len() + tb.q.len();
                        let path = shortcut(v, pa, settings, &mut rng);
                        return RrtOutcome {
                            path: Some(path),
                            nodes,
                            stop: None,
                        };
                    }
                }
            }
        }
        std::mem::swap(&mut ta, &mut tb);
        a_is_start = !a_is_start;
    };
    RrtOutcome {
        path: None,
        nodes: ta.q.len() + tb.q.len(),
        stop: Some(stop),
    }
}

/// Random shortcutting: replace `path[i..=j]` by the straight motion when it is valid.
pub fn shortcut(
    v: &mut Validator<'_>,
    mut path: Vec<JointVector>,
    settings: &RrtSettings,
    rng: &mut SplitMix64,
) -> Vec<JointVector> {
    for _ in 0..settings.shortcut_attempts {
        if path.len() < 3 {
            break;
        }
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            clippy::cast_precision_loss
        )]
        let pick = |r: &mut SplitMix64, n: usize| ((r.next_f64() * n as f64) as usize).min(n - 1);
        let mut i = pick(rng, path.len());
        let mut j = pick(rng, path.len());
        if i > j {
            std::mem::swap(&mut i, &mut j);
        }
        if j < i + 2 {
            continue;
        }
        if v.motion_valid(&path[i], &path[j]) {
            path.drain(i + 1..j);
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmWorld, ValidationSettings};
    use crate::geometry::{ConvexPolyhedron, Scene};
    use crate::kinematics::RobotModel;
    use crate::math::{Point3, Rotation3, Vector3};

    #[test]
    fn connects_case1_ends_deterministically() {
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        let scene = Scene::new(
            vec![
                b([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                b([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ],
            0.0,
        )
        .unwrap();
        let robot = RobotModel::aubo_i10();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let qa = [0.116, 0.0648, -2.3692, 0.7076, 1.6869, 0.0];
        let qb = [-0.7290, 0.4924, -1.2134, 1.4358, 0.8418, 0.0];
        let s = RrtSettings::default();
        let budget = Budget::new(f64::INFINITY, 4000).unwrap();
        let r1 = rrt_connect(&mut v, &qa, &qb, &s, &budget);
        let r2 = rrt_connect(&mut v, &qa, &qb, &s, &budget);
        let p = r1.path.clone().expect("a path");
        assert_eq!(r1, r2);
        assert_eq!(p.first(), Some(&qa));
        assert_eq!(p.last(), Some(&qb));
        assert!(v.path(&p).valid);
    }
}
