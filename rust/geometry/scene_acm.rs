//! The allowed-collision matrix a planning scene carries (`moveit_msgs/AllowedCollisionMatrix`):
//! pairs of names — robot links or scene objects — whose contact is never checked. Kept by
//! name, as the message gives it, because the scene does not know the robot; the planner
//! resolves it against the robot once per plan ([`crate::arm::AllowedContacts`]).

use std::collections::HashMap;

use crate::error::{CoreError, CoreResult};

/// A scene's allowed-collision matrix, answering as MoveIt's `getAllowedCollision` does: an
/// explicit entry decides a pair; a pair without one takes the default entry of the name that
/// has one, or, when both do, allowed only if both defaults allow; a pair with neither is
/// checked.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneAcm {
    /// Explicit entries, keyed by the name pair in sorted order.
    entries: HashMap<(String, String), bool>,
    defaults: HashMap<String, bool>,
}

fn key(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_owned(), b.to_owned())
    } else {
        (b.to_owned(), a.to_owned())
    }
}

impl SceneAcm {
    /// The matrix of a message: `entry_values[i][j]` true allows (`entry_names[i]`,
    /// `entry_names[j]`); as MoveIt reads it, the upper triangle (`j > i`) sets each pair.
    /// `default_entry_values[k]` is the default of `default_entry_names[k]`.
    ///
    /// Errors name the field: a matrix that is not square in the names, or defaults of
    /// another length than their names.
    pub fn new(
        entry_names: &[String],
        entry_values: &[Vec<bool>],
        default_entry_names: &[String],
        default_entry_values: &[bool],
    ) -> CoreResult<Self> {
        let n = entry_names.len();
        if entry_values.len() != n {
            return Err(CoreError::invalid(
                "allowed_collision_matrix.entry_values",
                entry_values.len(),
                format!("needs one row per entry name ({n})"),
            ));
        }
        if let Some(i) = entry_values.iter().position(|r| r.len() != n) {
            return Err(CoreError::invalid(
                format!("allowed_collision_matrix.entry_values[{i}]"),
                entry_values[i].len(),
                format!("needs one boolean per entry name ({n})"),
            ));
        }
        if default_entry_values.len() != default_entry_names.len() {
            return Err(CoreError::invalid(
                "allowed_collision_matrix.default_entry_values",
                default_entry_values.len(),
                format!(
                    "needs one boolean per default entry name ({})",
                    default_entry_names.len()
                ),
            ));
        }
        let mut entries = HashMap::new();
        for (i, row) in entry_values.iter().enumerate() {
            for j in i + 1..n {
                entries.insert(key(&entry_names[i], &entry_names[j]), row[j]);
            }
        }
        let defaults = default_entry_names
            .iter()
            .cloned()
            .zip(default_entry_values.iter().copied())
            .collect();
        Ok(Self { entries, defaults })
    }

    /// True for a matrix that allows nothing.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !self.entries.values().any(|&v| v) && !self.defaults.values().any(|&v| v)
    }

    /// True when contact between `a` and `b` is never checked.
    #[must_use]
    pub fn allows(&self, a: &str, b: &str) -> bool {
        if let Some(&v) = self.entries.get(&key(a, b)) {
            return v;
        }
        match (self.defaults.get(a), self.defaults.get(b)) {
            (Some(&x), Some(&y)) => x && y,
            (Some(&x), None) | (None, Some(&x)) => x,
            (None, None) => false,
        }
    }

    /// Every name that allows some contact (in a true entry, or with a true default), sorted:
    /// the names the robot or the scene must know.
    #[must_use]
    pub fn names_allowing(&self) -> Vec<&str> {
        let mut out: Vec<&str> = self
            .entries
            .iter()
            .filter(|(_, &v)| v)
            .flat_map(|((a, b), _)| [a.as_str(), b.as_str()])
            .chain(
                self.defaults
                    .iter()
                    .filter(|(_, &v)| v)
                    .map(|(n, _)| n.as_str()),
            )
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn entries_decide_then_defaults_as_moveit_does() {
        let acm = SceneAcm::new(
            &names(&["base_link", "pedestal", "forearm_link"]),
            &[
                vec![false, true, false],
                vec![true, false, false],
                vec![false, false, false],
            ],
            &names(&["table", "forearm_link", "camera"]),
            &[true, false, true],
        )
        .unwrap();
        assert!(acm.allows("base_link", "pedestal") && acm.allows("pedestal", "base_link"));
        // An explicit false entry is not overridden by defaults.
        assert!(!acm.allows("forearm_link", "pedestal"));
        // No entry: the one default found decides; both found: both must allow.
        assert!(acm.allows("table", "wrist_1_link"));
        assert!(!acm.allows("table", "forearm_link"));
        assert!(acm.allows("table", "camera"));
        assert!(!acm.allows("wrist_1_link", "shoulder_link"));
        assert_eq!(
            acm.names_allowing(),
            vec!["base_link", "camera", "pedestal", "table"]
        );
        assert!(!acm.is_empty());
        assert!(SceneAcm::default().is_empty());
    }

    #[test]
    fn the_upper_triangle_sets_each_pair() {
        let acm = SceneAcm::new(
            &names(&["a", "b"]),
            &[vec![false, true], vec![false, false]],
            &[],
            &[],
        )
        .unwrap();
        assert!(acm.allows("b", "a"));
    }

    #[test]
    fn a_matrix_that_is_not_square_names_the_row() {
        let e = SceneAcm::new(
            &names(&["a", "b"]),
            &[vec![false, true], vec![false]],
            &[],
            &[],
        )
        .unwrap_err();
        assert!(e.to_string().contains("entry_values[1]"), "{e}");
        let e = SceneAcm::new(&names(&["a"]), &[], &[], &[]).unwrap_err();
        assert!(e.to_string().contains("entry_values"), "{e}");
        let e = SceneAcm::new(&[], &[], &names(&["a"]), &[]).unwrap_err();
        assert!(e.to_string().contains("default_entry_values"), "{e}");
    }
}
