//! Jia's joint-space A* (the paper's §4.2 comparison): A* over the six joint angles on a
//! lattice of step `δ`, each expansion changing any subset of joints by `±δ` (3⁶ − 1 = 728
//! neighbours), `G = Σ ‖q_i − q_{i−1}‖∞` (the max norm, the one `H` is consistent with), `H = max_m |q[m] − q_des[m]|`, with the same state
//! and motion checks as the planner. Edges are checked lazily, when a node is taken off the
//! open list, which gives the same path as eager checking at a fraction of the checks.

use std::collections::{BinaryHeap, HashMap};

use crate::arm::Validator;
use crate::budget::{Budget, BudgetStop};
use crate::error::{check_positive, CoreResult};
use crate::kinematics::{JointVector, DOF};

/// The search's result.
#[derive(Debug, Clone, PartialEq)]
pub struct JiaResult {
    /// Start to goal inclusive, every motion validated; `None` when none was found.
    pub q_path: Option<Vec<JointVector>>,
    /// Why the search gave up before exhausting the lattice, when it did.
    pub stop: Option<BudgetStop>,
    pub nodes_expanded: usize,
    pub nodes_generated: usize,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    id: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.f.total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&o.g))
            .then_with(|| o.id.cmp(&self.id))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

fn h(q: &JointVector, goal: &JointVector) -> f64 {
    (0..DOF).map(|m| (q[m] - goal[m]).abs()).fold(0.0, f64::max)
}

/// Runs the search from `q_start` to `q_goal` (both valid states); the budget's node limit
/// bounds the expansions, its clock and cancel flag are read at every expansion.
///
/// Errors when `step_rad` is not finite and > 0.
#[allow(clippy::too_many_lines)]
pub fn jia_astar(
    v: &mut Validator<'_>,
    q_start: &JointVector,
    q_goal: &JointVector,
    step_rad: f64,
    budget: &Budget,
) -> CoreResult<JiaResult> {
    let step = check_positive("step_rad", step_rad)?;
    let mut nodes: Vec<(JointVector, [i32; DOF], f64, usize, bool)> = Vec::new(); // q, key, g, parent, closed
    let mut index: HashMap<[i32; DOF], usize> = HashMap::new();
    let mut open = BinaryHeap::new();
    nodes.push((*q_start, [0; DOF], 0.0, 0, false));
    index.insert([0; DOF], 0);
    open.push(Open {
        f: h(q_start, q_goal),
        g: 0.0,
        id: 0,
    });
    let mut expanded = 0usize;
    let mut generated = 1usize;
    let finish = |q_path, stop, expanded, generated| {
        Ok(JiaResult {
            q_path,
            stop,
            nodes_expanded: expanded,
            nodes_generated: generated,
        })
    };
    while let Some(Open { g, id, .. }) = open.pop() {
        if nodes[id].4 || g > nodes[id].2 + 1e-12 {
            continue;
        }
        let q = nodes[id].0;
        // Lazy check of the edge from the parent (the start needs none).
        if id != 0 {
            let parent = nodes[id].3;
            if v.limit_fault(&q).is_some() || !v.motion_valid(&nodes[parent].0, &q) {
                nodes[id].4 = true;
                nodes[id].2 = f64::INFINITY;
                continue;
            }
        }
        nodes[id].4 = true;
        if let Some(stop) = budget.exhausted(expanded) {
            return finish(None, Some(stop), expanded, generated);
        }
        expanded += 1;
        if h(&q, q_goal) <= step && v.motion_valid(&q, q_goal) {
            let mut path = vec![*q_goal];
            let mut i = id;
            loop {
                path.push(nodes[i].0);
                if i == 0 {
                    break;
                }
                i = nodes[i].3;
            }
            path.reverse();
            if path.len() >= 2 && path[path.len() - 2] == *q_goal {
                path.pop();
            }
            return finish(Some(path), None, expanded, generated);
        }
        let key = nodes[id].1;
        for code in 0..729usize {
            if code == 364 {
                continue; // all zeros
            }
            let mut c = code;
            let mut d = [0i32; DOF];
            for dk in &mut d {
                #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
                let digit = (c % 3) as i32 - 1;
                *dk = digit;
                c /= 3;
            }
            let nk: [i32; DOF] = std::array::from_fn(|k| key[k] + d[k]);
            let nq: JointVector = std::array::from_fn(|k| q_start[k] + f64::from(nk[k]) * step);
            let dist = step; // ‖Δq‖∞: every lattice move changes some joint by δ
            let ng = g + dist;
            match index.get(&nk) {
                Some(&j) => {
                    if !nodes[j].4 && ng < nodes[j].2 - 1e-12 {
                        nodes[j].2 = ng;
                        nodes[j].3 = id;
                        open.push(Open {
                            f: ng + h(&nq, q_goal),
                            g: ng,
                            id: j,
                        });
                    }
                }
                None => {
                    let j = nodes.len();
                    nodes.push((nq, nk, ng, id, false));
                    index.insert(nk, j);
                    generated += 1;
                    open.push(Open {
                        f: ng + h(&nq, q_goal),
                        g: ng,
                        id: j,
                    });
                }
            }
        }
    }
    finish(None, None, expanded, generated)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmWorld, ValidationSettings};
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_q, case_scene};

    #[test]
    fn finds_a_valid_path_on_case1() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let mut v = Validator::new(
            ArmWorld::new(&robot, &scene),
            ValidationSettings {
                clearance_m: 0.015,
                ..ValidationSettings::default()
            },
        );
        let (qs, qg) = case_q(1);
        let budget = Budget::new(20.0, 200_000).unwrap();
        let r = jia_astar(&mut v, &qs, &qg, 0.1, &budget).unwrap();
        println!("{:?} exp={}", r.stop, r.nodes_expanded);
        let path = r.q_path.expect("a path");
        assert!(v.path(&path).valid);
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(jia_astar(&mut v, &qs, &qg, bad, &budget).is_err());
        }
    }

    #[test]
    fn a_cancelled_budget_stops_it() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let (qs, qg) = case_q(1);
        let flag = crate::cancel::CancelFlag::new();
        flag.cancel();
        let budget = Budget::unlimited().with_cancel(flag);
        let r = jia_astar(&mut v, &qs, &qg, 0.1, &budget).unwrap();
        assert_eq!(r.stop, Some(BudgetStop::Cancelled));
        assert!(r.q_path.is_none());
        assert_eq!(r.nodes_expanded, 0);
    }
}
