//! The last few states the validator measured in full, kept with what decided their clearance.
//!
//! The stages check chains of motions that share their ends: the flange walk's next motion
//! starts at the state the last one ended on, the shortcut gallops from one start to ever
//! farther ends, neighbouring spline runs share a sample. A state's clearance depends only on
//! the state, the clearances asked and the margins in force, so a state asked again under the
//! same ones is answered from here instead of measured again.

use super::validate::StateClearance;
use crate::kinematics::{JointVector, DOF};
use std::sync::Arc;

/// States kept: the walk needs one, the shortcut's start and its last end two.
const KEPT: usize = 4;

/// What a state's clearance was measured under: the state (bit for bit), the obstacle and self
/// clearances, and which margins were in force (0: none).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct StateKey {
    q_bits: [u64; DOF],
    clearance_bits: u64,
    self_clearance_bits: u64,
    margins_epoch: u64,
}

impl StateKey {
    #[must_use]
    pub fn new(
        q: &JointVector,
        clearance_m: f64,
        self_clearance_m: f64,
        margins_epoch: u64,
    ) -> Self {
        Self {
            q_bits: q.map(f64::to_bits),
            clearance_bits: clearance_m.to_bits(),
            self_clearance_bits: self_clearance_m.to_bits(),
            margins_epoch,
        }
    }
}

/// The last [`KEPT`] states measured, oldest overwritten first.
#[derive(Debug, Clone, Default)]
pub(crate) struct RecentStates {
    kept: Vec<(StateKey, Arc<StateClearance>)>,
    next: usize,
}

impl RecentStates {
    /// The clearance measured under `key`, if it is still kept.
    #[must_use]
    pub fn get(&self, key: &StateKey) -> Option<&Arc<StateClearance>> {
        self.kept.iter().find(|(k, _)| k == key).map(|(_, c)| c)
    }

    /// Keeps `clearance`, measured under `key`.
    pub fn insert(&mut self, key: StateKey, clearance: Arc<StateClearance>) {
        if self.kept.len() < KEPT {
            self.kept.push((key, clearance));
        } else {
            self.kept[self.next] = (key, clearance);
            self.next = (self.next + 1) % KEPT;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point3;

    fn clearance(d: f64) -> Arc<StateClearance> {
        Arc::new(StateClearance {
            obstacle_slack: vec![d],
            nearest_obstacle: vec![0],
            self_slack: vec![],
            tool: Point3::origin(),
            min_distance: d,
        })
    }

    #[test]
    fn a_state_is_found_only_under_the_same_clearances_and_margins() {
        let mut r = RecentStates::default();
        let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        r.insert(StateKey::new(&q, 0.015, 0.0, 0), clearance(0.5));
        assert_eq!(
            r.get(&StateKey::new(&q, 0.015, 0.0, 0))
                .map(|c| c.min_distance),
            Some(0.5)
        );
        assert!(r.get(&StateKey::new(&q, 0.018, 0.0, 0)).is_none());
        assert!(r.get(&StateKey::new(&q, 0.015, 0.001, 0)).is_none());
        assert!(r.get(&StateKey::new(&q, 0.015, 0.0, 3)).is_none());
        let mut moved = q;
        moved[5] = f64::from_bits(q[5].to_bits() + 1);
        assert!(r.get(&StateKey::new(&moved, 0.015, 0.0, 0)).is_none());
    }

    #[test]
    fn the_oldest_state_goes_first() {
        let mut r = RecentStates::default();
        let key = |i: u32| StateKey::new(&[f64::from(i); DOF], 0.0, 0.0, 0);
        for i in 0..=KEPT as u32 {
            r.insert(key(i), clearance(f64::from(i)));
        }
        assert!(r.get(&key(0)).is_none());
        for i in 1..=KEPT as u32 {
            assert_eq!(r.get(&key(i)).map(|c| c.min_distance), Some(f64::from(i)));
        }
    }
}
