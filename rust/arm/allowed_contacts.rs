//! The scene's allowed-collision matrix resolved against one robot, once per plan: which
//! (body, obstacle) pairs no stage checks (a base resting on its pedestal), and which body
//! pairs it adds to the robot's own matrix. A body is what the validator measures: a
//! collision link of a robot read with its meshes (attached objects included, by their id),
//! else a capsule, named by its chain link.

use crate::error::{CoreError, CoreResult};
use crate::geometry::Scene;
use crate::kinematics::RobotModel;

/// What the scene's matrix allows for one robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AllowedContacts {
    n_obstacles: usize,
    /// Body-major, `body * n_obstacles + obstacle`: true where contact is allowed; empty when
    /// the matrix allows no body–obstacle contact (the common case costs one branch).
    obstacle: Vec<bool>,
    /// Body pairs `(i, j)`, `i < j`, the scene's matrix allows.
    pub self_pairs: Vec<(usize, usize)>,
    /// `(body or link, object or link)` name pairs allowed, each once, in body order: what a
    /// report says was allowed.
    pub named: Vec<(String, String)>,
    /// Names that allow something but are neither a link of the robot nor an object of the
    /// scene.
    pub unknown: Vec<String>,
}

/// The name of body `b`: its collision link, or for a capsule robot its chain link.
#[must_use]
pub fn body_name(robot: &RobotModel, b: usize) -> &str {
    match &robot.collision {
        Some(cm) => cm.links().get(b).map_or("", |l| l.name.as_str()),
        None => robot
            .capsules
            .get(b)
            .and_then(|c| robot.chain.links().get(c.link))
            .map_or("", |l| l.name.as_str()),
    }
}

impl AllowedContacts {
    /// Resolves `scene`'s matrix for `robot`.
    #[must_use]
    pub fn resolve(robot: &RobotModel, scene: &Scene) -> Self {
        let acm = scene.acm();
        let n_obstacles = scene.len();
        if acm.is_empty() {
            return Self {
                n_obstacles,
                ..Self::default()
            };
        }
        let bodies: Vec<&str> = (0..robot.capsules.len())
            .map(|b| body_name(robot, b))
            .collect();
        let names = scene.names();
        let mut named = Vec::new();
        let mut obstacle = vec![false; bodies.len() * n_obstacles];
        for (b, body) in bodies.iter().enumerate() {
            for (j, object) in names.iter().enumerate() {
                if acm.allows(body, object) {
                    obstacle[b * n_obstacles + j] = true;
                    let pair = ((*body).to_owned(), object.clone());
                    if !named.contains(&pair) {
                        named.push(pair);
                    }
                }
            }
        }
        let mut self_pairs = Vec::new();
        for i in 0..bodies.len() {
            for j in i + 1..bodies.len() {
                if bodies[i] != bodies[j] && acm.allows(bodies[i], bodies[j]) {
                    self_pairs.push((i, j));
                    let pair = (bodies[i].to_owned(), bodies[j].to_owned());
                    if !named.contains(&pair) {
                        named.push(pair);
                    }
                }
            }
        }
        let chain_links = robot.chain.links();
        let unknown = acm
            .names_allowing()
            .into_iter()
            .filter(|n| {
                !bodies.contains(n)
                    && !names.iter().any(|o| o == n)
                    && !chain_links.iter().any(|l| l.name == *n)
            })
            .map(str::to_owned)
            .collect();
        if !obstacle.iter().any(|&a| a) {
            obstacle.clear();
        }
        Self {
            n_obstacles,
            obstacle,
            self_pairs,
            named,
            unknown,
        }
    }

    /// True when the contact of body `b` with obstacle `j` is never checked.
    #[must_use]
    #[inline]
    pub fn obstacle_allowed(&self, b: usize, j: usize) -> bool {
        !self.obstacle.is_empty() && self.obstacle[b * self.n_obstacles + j]
    }

    /// True when body pair `(a, b)` (`a < b`) is allowed by the scene's matrix.
    #[must_use]
    pub fn self_pair_allowed(&self, a: usize, b: usize) -> bool {
        self.self_pairs.contains(&(a, b))
    }

    /// An error naming the matrix's names that are neither a robot link nor a scene object
    /// (a typo would otherwise silently check a contact the user meant to allow).
    pub fn check_names(&self) -> CoreResult<()> {
        if self.unknown.is_empty() {
            return Ok(());
        }
        Err(CoreError::invalid(
            "scene.allowed_collision_matrix",
            &self.unknown,
            "these names allow contacts but are neither a link of the robot nor an object \
             of the scene",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexPolyhedron, SceneAcm};
    use crate::math::{Point3, Rotation3, Vector3};

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| (*s).to_owned()).collect()
    }

    fn scene(acm: SceneAcm) -> Scene {
        let b = |x: f64| {
            ConvexPolyhedron::from_box(
                &Point3::new(x, 0.0, 0.0),
                &Vector3::new(0.1, 0.1, 0.1),
                &Rotation3::identity(),
            )
            .unwrap()
        };
        Scene::new(vec![b(1.0), b(2.0), b(3.0)], 0.0)
            .unwrap()
            .with_names_and_acm(names(&["pedestal", "pedestal", "table"]), acm)
            .unwrap()
    }

    #[test]
    fn pairs_resolve_by_link_and_object_name() {
        let robot = RobotModel::aubo_i10();
        let links: Vec<String> = robot.chain.links().iter().map(|l| l.name.clone()).collect();
        let (base, wrist) = (links[0].clone(), links[5].clone());
        let mut entry_names = vec![base.clone(), wrist.clone(), "pedestal".to_owned()];
        entry_names.push(links[1].clone());
        let t = |a: usize, b: usize| (a == 0 && b == 2) || (a == 2 && b == 0) || (a + b == 4);
        let values: Vec<Vec<bool>> = (0..4)
            .map(|i| (0..4).map(|j| i != j && t(i, j)).collect())
            .collect();
        // Rows: base–pedestal allowed; wrist (1) – link1 (3) allowed (1 + 3 = 4).
        let acm = SceneAcm::new(&entry_names, &values, &[], &[]).unwrap();
        let s = scene(acm);
        let a = AllowedContacts::resolve(&robot, &s);
        assert!(a.unknown.is_empty(), "{:?}", a.unknown);
        for b in 0..robot.capsules.len() {
            let on_base = body_name(&robot, b) == base;
            assert_eq!(a.obstacle_allowed(b, 0), on_base);
            assert_eq!(a.obstacle_allowed(b, 1), on_base);
            assert!(!a.obstacle_allowed(b, 2));
        }
        assert!(a.named.contains(&(base.clone(), "pedestal".to_owned())));
        assert!(a.self_pairs.iter().all(|&(i, j)| {
            [body_name(&robot, i), body_name(&robot, j)].contains(&wrist.as_str())
        }));
        assert!(!a.self_pairs.is_empty());
    }

    #[test]
    fn an_unknown_name_is_an_error_naming_it() {
        let robot = RobotModel::aubo_i10();
        let acm = SceneAcm::new(
            &names(&["base_lnik", "pedestal"]),
            &[vec![false, true], vec![true, false]],
            &[],
            &[],
        )
        .unwrap();
        let a = AllowedContacts::resolve(&robot, &scene(acm));
        let e = a.check_names().unwrap_err().to_string();
        assert!(
            e.contains("base_lnik") && e.contains("allowed_collision_matrix"),
            "{e}"
        );
        // A name that allows nothing is harmless.
        let acm = SceneAcm::new(
            &names(&["base_lnik", "pedestal"]),
            &[vec![false, false], vec![false, false]],
            &[],
            &[],
        )
        .unwrap();
        assert!(AllowedContacts::resolve(&robot, &scene(acm))
            .check_names()
            .is_ok());
    }

    #[test]
    fn a_default_entry_allows_an_object_against_every_link() {
        let robot = RobotModel::aubo_i10();
        let acm = SceneAcm::new(&[], &[], &names(&["table"]), &[true]).unwrap();
        let a = AllowedContacts::resolve(&robot, &scene(acm));
        for b in 0..robot.capsules.len() {
            assert!(a.obstacle_allowed(b, 2) && !a.obstacle_allowed(b, 0));
        }
        assert!(a.self_pairs.is_empty());
    }
}
