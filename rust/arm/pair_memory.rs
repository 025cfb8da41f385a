//! Self-pair distances measured at recent states, and the lower bound they give at a new one.
//!
//! Two bodies' distance changes along a motion by at most how far they move relative to each
//! other ([`ArmWorld::pair_motion_bound`](super::ArmWorld::pair_motion_bound)), so a distance `d0` measured at `q0` proves at least
//! `d0 − bound(q0, q)` at `q`. Paths are checked in small steps and the same stretches are
//! checked again (the RRT's confirmation, the shortcut, the spline), while neighbouring links'
//! hull and mesh queries are the dearest a state asks: a remembered distance answers most of
//! them without measuring.

use super::link_distance::reach_motion;
use crate::kinematics::{JointVector, DOF};

/// States remembered per pair: motions are checked in bisection order, so the state nearest
/// the next one is seldom the last.
const REMEMBERED_STATES: usize = 8;

/// Per checked self pair, the distances (lower bounds, m) measured at its last
/// [`REMEMBERED_STATES`] measured states.
#[derive(Debug, Clone)]
pub struct PairMemory {
    measured: Vec<[Option<(JointVector, f64)>; REMEMBERED_STATES]>,
    /// The slot the state being judged writes (one per state, shared by its pairs).
    next: usize,
}

impl PairMemory {
    /// An empty memory for `n_pairs` pairs.
    #[must_use]
    pub fn new(n_pairs: usize) -> Self {
        Self {
            measured: vec![[None; REMEMBERED_STATES]; n_pairs],
            next: 0,
        }
    }

    /// The best lower bound on pair `k`'s distance at `q` that a remembered state gives
    /// (−∞ when none); `pair_reach` is the pair's [`ArmWorld::pair_reach`](super::ArmWorld).
    #[must_use]
    pub fn lower_bound(&self, k: usize, pair_reach: &[f64; DOF], q: &JointVector) -> f64 {
        self.measured[k]
            .iter()
            .flatten()
            .map(|(q0, d0)| d0 - reach_motion(pair_reach, q0, q))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Remembers that pair `k` is at least `distance_m` apart at `q`, the state being judged.
    pub fn remember(&mut self, k: usize, q: &JointVector, distance_m: f64) {
        self.measured[k][self.next % REMEMBERED_STATES] = Some((*q, distance_m));
    }

    /// Moves on to the next state: its measurements take the next slot.
    pub fn next_state(&mut self) {
        self.next = self.next.wrapping_add(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_is_the_best_remembered_distance_less_the_motion() {
        let mut m = PairMemory::new(2);
        let reach = [0.0, 0.0, 0.0, 0.5, 0.2, 0.1];
        let q = [0.0; DOF];
        assert_eq!(m.lower_bound(0, &reach, &q), f64::NEG_INFINITY);
        m.remember(0, &[0.0, 0.0, 0.0, 0.1, 0.0, 0.0], 0.03);
        m.next_state();
        m.remember(0, &[9.0, 9.0, 9.0, 0.0, 0.05, 0.0], 0.02);
        // Joints whose reach is 0 (below the inner body) cost nothing.
        let from_first: f64 = 0.03 - 0.1 * 0.5;
        let from_second = 0.02 - 0.05 * 0.2;
        assert!((m.lower_bound(0, &reach, &q) - from_first.max(from_second)).abs() < 1e-15);
        assert_eq!(m.lower_bound(1, &reach, &q), f64::NEG_INFINITY);
    }

    #[test]
    fn old_states_are_forgotten_in_turn() {
        let mut m = PairMemory::new(1);
        let reach = [1.0; DOF];
        for i in 0..=REMEMBERED_STATES {
            m.remember(0, &[i as f64; DOF], 1.0 + i as f64);
            m.next_state();
        }
        // The first state (0, distance 1) was overwritten by the last: at q = 0 the best
        // is state 1 (distance 2, six joints moved by 1 rad at reach 1 m each).
        assert!((m.lower_bound(0, &reach, &[0.0; DOF]) - (2.0 - 6.0)).abs() < 1e-12);
    }
}
