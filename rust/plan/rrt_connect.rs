//! RRT-Connect in joint space between two valid configurations (Kuffner and LaValle 2000),
//! seeded and deterministic, followed by shortcut smoothing. The "apf" planner repairs the
//! stretches where the potential field is stuck with it; the "rrt_connect" planner is it.
//!
//! States cost most (each one is a forward kinematics and every link against every obstacle),
//! so the trees are grown *lazily*: a new node's motion is checked by the boolean sphere
//! screen ([`StateScreen`]: uniform samples at [`RrtSettings::coarse_joint_step_rad`],
//! `coarse_tool_step_m`, each decided by the covering spheres or, where they cannot, by the
//! validator's state check). Where the trees meet, the joining path is shortcut on the
//! screen, and only its remaining motions are checked at the validator's own resolution; a
//! shortcut failing there falls back to the tree edges it spanned, and a tree edge failing is
//! cut with the subtree behind it, the trees then growing on. Every motion of a returned path
//! passed the validator's own check, so the final check does not check it again
//! ([`RrtOutcome::min_clearance_m`]).

use crate::arm::state_screen::StateScreen;
use crate::arm::Validator;
use crate::budget::{Budget, BudgetStop};
use crate::kinematics::{JointVector, DOF};
use crate::plan::nearest::KdTree;
use crate::rng::SplitMix64;

/// Samples after which the sampling box around the ends grows by another
/// `sample_margin_rad` on every side.
const WIDEN_EVERY_SAMPLES: usize = 300;

/// Settings of one RRT-Connect call. The budget's node limit counts tree nodes (memory: a
/// node holds its state, parent, edge verdict, liveness and domain radius, ~90 B, ~180 B with
/// the vectors' spare capacity, ~200 B with its share of the k-d tree, so the default 50 000
/// is ~10 MB), not samples: a sample whose extension is trapped or falls outside its nearest
/// node's domain adds nothing, and a search with time left goes on drawing them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtSettings {
    /// Largest joint step of one extension (rad, max over joints). The defaults of this and of
    /// the coarse resolution and shortcut attempts are the fewest states checked on the
    /// realistic benchmark (benches/fallback_profile.py; 0.2 rad checked ~1.5x as many; with
    /// the sphere screen, 100 shortcut attempts or a 0.05 rad / 2.5 cm screen checked no fewer).
    pub step_rad: f64,
    /// Half-width (rad) added around the box spanned by the two ends when sampling.
    pub sample_margin_rad: f64,
    /// Fraction of samples drawn within the joint limits rather than the box around the ends
    /// (the box finds most paths sooner; the limits keep the search complete).
    pub global_sample_fraction: f64,
    /// Joint and flange resolution of the screen while the trees grow (rad, m; never finer
    /// than the validator's own): uniform samples this far apart.
    pub coarse_joint_step_rad: f64,
    pub coarse_tool_step_m: f64,
    /// Try the straight motion to the goal first (off when the caller just found it invalid).
    pub try_straight: bool,
    /// Shortcut attempts after a path is found.
    pub shortcut_attempts: usize,
    /// A trapped extension is tried once more with this shorter step (rad): from a narrow
    /// pocket (an arm between a cage's bars) a full step towards almost any sample crosses
    /// a bar, a short one can still creep out; `None` for no retry.
    pub retry_step_rad: Option<f64>,
    /// Samples drawn at most (a local repair's bound; `usize::MAX` for the budget alone).
    pub max_samples: usize,
    /// Dynamic-domain sampling (Yershova et al. 2005, with the adaptive radius of Jaillet et
    /// al. 2005, as VAMP's RRT-Connect): a node whose extension is trapped gets a sampling
    /// radius (rad, Euclidean in joint space) of `domain_radius_rad`, shrunk by the factor
    /// `1 - domain_alpha` on each later trap (not below `domain_min_radius_rad`) and grown by
    /// `1 + domain_alpha` on each success; a sample farther than its nearest node's radius is
    /// dropped before any state is checked. So the samples that reach a node in a narrow
    /// pocket are the ones near it, the ones that can find the way out; `None` for plain
    /// RRT-Connect.
    pub domain: Option<DynamicDomain>,
    /// Seed.
    pub seed: u64,
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            step_rad: 0.5,
            sample_margin_rad: 1.2,
            global_sample_fraction: 0.2,
            coarse_joint_step_rad: 0.1,
            coarse_tool_step_m: 0.05,
            try_straight: true,
            shortcut_attempts: 40,
            max_samples: usize::MAX,
            retry_step_rad: Some(0.125),
            domain: Some(DynamicDomain::default()),
            seed: 0,
        }
    }
}

/// The dynamic domain's radius rule ([`RrtSettings::domain`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicDomain {
    pub domain_radius_rad: f64,
    pub domain_alpha: f64,
    pub domain_min_radius_rad: f64,
}

impl Default for DynamicDomain {
    /// VAMP's defaults (its `RRTCSettings`).
    fn default() -> Self {
        Self {
            domain_radius_rad: 4.0,
            domain_alpha: 1e-4,
            domain_min_radius_rad: 1.0,
        }
    }
}

impl DynamicDomain {
    /// The radius after an extension from a node of radius `r` was trapped.
    fn trapped(&self, r: f64) -> f64 {
        if r.is_finite() {
            (r * (1.0 - self.domain_alpha)).max(self.domain_min_radius_rad)
        } else {
            self.domain_radius_rad
        }
    }

    /// The radius after an extension from a node of radius `r` advanced.
    fn advanced(&self, r: f64) -> f64 {
        r * (1.0 + self.domain_alpha)
    }
}

/// The fallback's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtOutcome {
    /// The path from the start to `qb` inclusive, when found (every motion validated).
    pub path: Option<Vec<JointVector>>,
    /// Tree nodes added.
    pub nodes: usize,
    /// Samples drawn (iterations).
    pub samples: usize,
    /// States evaluated in this call: by the validator, and by the screen alone.
    pub states_checked: usize,
    /// States the screen evaluated, and of those the ones it left to the validator.
    pub states_screened: usize,
    pub screen_undecided: usize,
    /// Why it gave up, when it did (samples, time or cancel).
    pub stop: Option<BudgetStop>,
    /// Smallest obstacle distance (m) the validator measured over the motions of the returned
    /// path past the start chain (their ends and the states its bisection measured:
    /// [`crate::arm::PathReport::min_clearance_m`]); `+inf` without a path.
    pub min_clearance_m: f64,
}

/// One tree: nodes, parents, whether the edge to the parent passed the fine check (with the
/// smallest distance the validator measured on it), and whether the node is still connected
/// (cut subtrees stay in the arrays, dead).
struct Tree {
    q: Vec<JointVector>,
    parent: Vec<usize>,
    edge_fine: Vec<Option<f64>>,
    alive: Vec<bool>,
    /// Dynamic-domain sampling radius (rad; `inf` until an extension from it is trapped).
    radius: Vec<f64>,
    /// Nodes still connected.
    live: usize,
    /// The nodes' states indexed for [`Tree::nearest`].
    index: KdTree,
}

impl Tree {
    /// A tree whose root is `chain[0]` and which holds the rest of `chain` as one branch;
    /// every motion of `chain` must already be valid at the fine resolution.
    fn from_chain(chain: &[JointVector]) -> Self {
        let n = chain.len();
        let mut index = KdTree::new();
        for i in 0..n {
            index.insert(chain, i);
        }
        Self {
            q: chain.to_vec(),
            parent: (0..n).map(|i| i.saturating_sub(1)).collect(),
            edge_fine: vec![Some(f64::INFINITY); n],
            alive: vec![true; n],
            radius: vec![f64::INFINITY; n],
            live: n,
            index,
        }
    }

    /// Adds `q` as a child of `parent` (its edge not yet fine-checked): its index.
    fn push(&mut self, q: JointVector, parent: usize) -> usize {
        self.q.push(q);
        self.parent.push(parent);
        self.edge_fine.push(None);
        self.alive.push(true);
        self.radius.push(f64::INFINITY);
        self.live += 1;
        let id = self.q.len() - 1;
        self.index.insert(&self.q, id);
        id
    }

    /// The nearest live node to `x` (lowest index on ties).
    fn nearest(&self, x: &JointVector) -> usize {
        self.index.nearest(&self.q, &self.alive, x)
    }

    /// Node indices from `i` up to the root.
    fn to_root(&self, mut i: usize) -> Vec<usize> {
        let mut out = vec![i];
        while i != 0 {
            i = self.parent[i];
            out.push(i);
        }
        out
    }

    /// Cuts node `i` and everything below it (children always come after their parent).
    fn cut(&mut self, i: usize) {
        if self.alive[i] {
            self.live -= 1;
        }
        self.alive[i] = false;
        for j in i + 1..self.q.len() {
            if self.alive[j] && !self.alive[self.parent[j]] {
                self.alive[j] = false;
                self.live -= 1;
            }
        }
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

/// The validator and the sphere screen: the trees grow on the screen, a motion is accepted
/// only by the validator's own check.
struct Graded<'v, 'a> {
    screen: StateScreen<'a>,
    fine: &'v mut Validator<'a>,
    /// Screened states already added to the validator's count.
    settled: usize,
}

impl<'v, 'a> Graded<'v, 'a> {
    fn new(fine: &'v mut Validator<'a>, settings: &RrtSettings) -> Self {
        let screen = StateScreen::new(
            fine,
            fine.settings
                .joint_step_rad
                .max(settings.coarse_joint_step_rad),
            fine.settings.tool_step_m.max(settings.coarse_tool_step_m),
        );
        Self {
            screen,
            fine,
            settled: 0,
        }
    }

    /// The motion on the screen (its undecided states by the validator's state check) from
    /// `a`, a tree node (free: not judged again), to `b`, also one when `b_free`.
    fn coarse_motion(&mut self, a: &JointVector, b: &JointVector, b_free: bool) -> bool {
        self.screen.motion_free_from(self.fine, a, b, b_free)
    }

    /// The motion at the validator's own resolution: the smallest distance it measured on
    /// it (ends included), `None` when refused.
    fn fine_motion(&mut self, a: &JointVector, b: &JointVector) -> Option<f64> {
        let r = self.fine.path(&[*a, *b]);
        r.valid.then_some(r.min_clearance_m)
    }

    /// Adds the states the screen decided alone to the validator's count (the undecided
    /// ones the validator counted itself).
    fn settle(&mut self) {
        let decided = self.screen.screened - self.screen.undecided;
        self.fine.states_checked += decided - self.settled;
        self.settled = decided;
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

/// One extension of `t` towards `x`, its motion checked on the screen.
fn extend(t: &mut Tree, x: &JointVector, g: &mut Graded<'_, '_>, step: f64) -> Extend {
    let n = t.nearest(x);
    extend_from(t, n, x, g, step)
}

/// One extension of node `n` of `t` towards `x`.
fn extend_from(
    t: &mut Tree,
    n: usize,
    x: &JointVector,
    g: &mut Graded<'_, '_>,
    step: f64,
) -> Extend {
    let (qn, reached) = steer(&t.q[n], x, step);
    if qn == t.q[n] || g.fine.limit_fault(&qn).is_some() || !g.coarse_motion(&t.q[n], &qn, false) {
        return Extend::Trapped;
    }
    let id = t.push(qn, n);
    if reached {
        Extend::Reached(id)
    } else {
        Extend::Advanced(id)
    }
}

/// A path through both trees where they met: its states, and for each motion the tree edge
/// it is (`(in the start tree, node)`, the node whose parent edge it is).
struct Junction {
    q: Vec<JointVector>,
    edge: Vec<(bool, usize)>,
}

impl Junction {
    fn new(start: &Tree, s_id: usize, goal: &Tree, g_id: usize) -> Self {
        let mut s_nodes = start.to_root(s_id);
        s_nodes.reverse();
        let g_nodes = goal.to_root(g_id);
        let mut q: Vec<JointVector> = s_nodes.iter().map(|&k| start.q[k]).collect();
        let mut edge: Vec<(bool, usize)> = s_nodes[1..].iter().map(|&k| (true, k)).collect();
        q.extend(g_nodes[1..].iter().map(|&k| goal.q[k]));
        edge.extend(g_nodes[..g_nodes.len() - 1].iter().map(|&k| (false, k)));
        Self { q, edge }
    }

    /// Shortcuts the path on the screen, then checks each of its motions at the fine
    /// resolution; a shortcut that fails there is replaced by the tree edges it spanned, and
    /// a tree edge that fails is cut (with its subtree): `None`, the trees grow on.
    fn confirm(
        &self,
        start: &mut Tree,
        goal: &mut Tree,
        settings: &RrtSettings,
        rng: &mut SplitMix64,
        g: &mut Graded<'_, '_>,
    ) -> Option<(Vec<JointVector>, f64)> {
        let keep = shortcut_with((0..self.q.len()).collect(), settings, rng, |&a, &b| {
            g.coarse_motion(&self.q[a], &self.q[b], true)
        });
        let mut out = vec![self.q[0]];
        let mut min_d = f64::INFINITY;
        for w in keep.windows(2) {
            let (i, j) = (w[0], w[1]);
            if j > i + 1 {
                if let Some(d) = g.fine_motion(&self.q[i], &self.q[j]) {
                    min_d = min_d.min(d);
                    out.push(self.q[j]);
                    continue;
                }
            }
            for m in i..j {
                let (in_start, node) = self.edge[m];
                let tree = if in_start { &mut *start } else { &mut *goal };
                let d = match tree.edge_fine[node] {
                    Some(d) => d,
                    None => {
                        let Some(d) = g.fine_motion(&self.q[m], &self.q[m + 1]) else {
                            tree.cut(node);
                            return None;
                        };
                        tree.edge_fine[node] = Some(d);
                        d
                    }
                };
                min_d = min_d.min(d);
                out.push(self.q[m + 1]);
            }
        }
        Some((out, min_d))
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
    rrt_connect_from(v, &[*qa], qb, settings, budget)
}

/// RRT-Connect whose start tree begins as the valid path `start_chain` (its motions already
/// validated by `v`, its first state the start): the result may leave that path anywhere.
/// An empty chain is no start: no path.
pub fn rrt_connect_from(
    v: &mut Validator<'_>,
    start_chain: &[JointVector],
    qb: &JointVector,
    settings: &RrtSettings,
    budget: &Budget,
) -> RrtOutcome {
    let states_before = v.states_checked;
    let Some(qa) = start_chain.first().copied() else {
        return RrtOutcome {
            path: None,
            nodes: 0,
            samples: 0,
            states_checked: 0,
            states_screened: 0,
            screen_undecided: 0,
            stop: None,
            min_clearance_m: f64::INFINITY,
        };
    };
    let last = start_chain[start_chain.len() - 1];
    let lim = v.world.robot.chain.position_limits();
    let mut g = Graded::new(v, settings);
    // The straight motion first (unless the caller just found it invalid).
    let straight = (settings.try_straight && g.coarse_motion(&last, qb, true))
        .then(|| g.fine_motion(&last, qb))
        .flatten();
    if let Some(d) = straight {
        let mut path = start_chain.to_vec();
        path.push(*qb);
        g.settle();
        return RrtOutcome {
            path: Some(path),
            nodes: 0,
            samples: 0,
            states_checked: g.fine.states_checked - states_before,
            states_screened: g.screen.screened,
            screen_undecided: g.screen.undecided,
            stop: None,
            min_clearance_m: d,
        };
    }
    // The box around the ends widens with the samples drawn (by `sample_margin_rad` every
    // WIDEN_EVERY_SAMPLES): most problems connect inside the first box, and those whose way
    // round swings a joint far past both ends (an elbow flipping over, in a cage) are
    // reached well before the global samples alone would find them.
    let local_box = |it: usize| -> (JointVector, JointVector) {
        let margin = settings.sample_margin_rad * (1.0 + (it / WIDEN_EVERY_SAMPLES) as f64);
        (
            std::array::from_fn(|k| (qa[k].min(qb[k]) - margin).max(lim[k].0)),
            std::array::from_fn(|k| (qa[k].max(qb[k]) + margin).min(lim[k].1)),
        )
    };
    let mut rng = SplitMix64::new(settings.seed);
    let mut ta = Tree::from_chain(start_chain);
    let mut tb = Tree::from_chain(&[*qb]);
    let mut a_is_start = true;
    let mut it = 0usize;
    let nodes_added = |ta: &Tree, tb: &Tree| ta.q.len() + tb.q.len() - start_chain.len() - 1;
    let outcome = |found: Option<(Vec<JointVector>, f64)>,
                   ta: &Tree,
                   tb: &Tree,
                   it,
                   stop,
                   g: &mut Graded<'_, '_>| {
        let (path, min_clearance_m) = found.map_or((None, f64::INFINITY), |(p, d)| (Some(p), d));
        g.settle();
        RrtOutcome {
            path,
            min_clearance_m,
            nodes: nodes_added(ta, tb),
            samples: it,
            states_checked: g.fine.states_checked - states_before,
            states_screened: g.screen.screened,
            screen_undecided: g.screen.undecided,
            stop,
        }
    };
    let stop = loop {
        if let Some(stop) = budget.exhausted(nodes_added(&ta, &tb)) {
            break stop;
        }
        if it >= settings.max_samples {
            break BudgetStop::NodeLimit;
        }
        it += 1;
        let global = rng.next_f64() < settings.global_sample_fraction;
        let (local_lo, local_hi) = local_box(it);
        let x: JointVector = std::array::from_fn(|k| {
            let (lo, hi) = if global {
                lim[k]
            } else {
                (local_lo[k], local_hi[k])
            };
            lo + (hi - lo) * rng.next_f64()
        });
        let near = ta.nearest(&x);
        if settings.domain.is_some() {
            let d2: f64 = (0..DOF).map(|k| (ta.q[near][k] - x[k]).powi(2)).sum();
            if d2 > ta.radius[near] * ta.radius[near] {
                continue; // outside the nearest node's domain: no state checked
            }
        }
        let mut grown = extend_from(&mut ta, near, &x, &mut g, settings.step_rad);
        if let (Extend::Trapped, Some(short)) = (&grown, settings.retry_step_rad) {
            grown = extend_from(&mut ta, near, &x, &mut g, short);
        }
        if let Some(dd) = &settings.domain {
            ta.radius[near] = match grown {
                Extend::Trapped => dd.trapped(ta.radius[near]),
                _ => dd.advanced(ta.radius[near]),
            };
        }
        if let Extend::Advanced(new) | Extend::Reached(new) = grown {
            let target = ta.q[new];
            // Connect: extend tb towards the new node until reached or trapped.
            loop {
                match extend(&mut tb, &target, &mut g, settings.step_rad) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(bid) => {
                        let (s_id, g_id) = if a_is_start { (new, bid) } else { (bid, new) };
                        let (st, gt) = if a_is_start {
                            (&mut ta, &mut tb)
                        } else {
                            (&mut tb, &mut ta)
                        };
                        let joined = Junction::new(st, s_id, gt, g_id);
                        let Some(found) = joined.confirm(st, gt, settings, &mut rng, &mut g) else {
                            break; // an edge failed the fine check and was cut: grow on
                        };
                        return outcome(Some(found), &ta, &tb, it, None, &mut g);
                    }
                }
            }
        }
        if !ta.alive[0] || !tb.alive[0] {
            // Unreachable: a root is never cut (and a tree with its root has a live node).
            // Refuse rather than loop on nothing.
            break BudgetStop::NodeLimit;
        }
        // Balanced growth (as VAMP's and OMPL's RRT-Connect): the next sample extends the
        // smaller tree. An end in a narrow pocket (a cage's bars around the arm) keeps a tree
        // of a few nodes that alternation gave only half the samples while the other tree
        // filled the free space: cage100 solved 96 -> 98 of 100 (benches: fallback_profile).
        if ta.live > tb.live {
            std::mem::swap(&mut ta, &mut tb);
            a_is_start = !a_is_start;
        }
    };
    outcome(None, &ta, &tb, it, Some(stop), &mut g)
}

/// Random shortcutting: replace `path[i..=j]` by the straight motion when it is valid.
pub fn shortcut(
    v: &mut Validator<'_>,
    path: Vec<JointVector>,
    settings: &RrtSettings,
    rng: &mut SplitMix64,
) -> Vec<JointVector> {
    shortcut_with(path, settings, rng, |a, b| v.motion_valid(a, b))
}

/// [`shortcut`] of any sequence, with `valid` deciding each straight motion.
fn shortcut_with<T>(
    mut path: Vec<T>,
    settings: &RrtSettings,
    rng: &mut SplitMix64,
    mut valid: impl FnMut(&T, &T) -> bool,
) -> Vec<T> {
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
        if valid(&path[i], &path[j]) {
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

    fn case1() -> Scene {
        let b = |c: [f64; 3], s: [f64; 3]| {
            ConvexPolyhedron::from_box(&Point3::from(c), &Vector3::from(s), &Rotation3::identity())
                .unwrap()
        };
        Scene::new(
            vec![
                b([-0.72, 0.12, 0.225], [0.5, 0.1, 0.45]),
                b([-0.95, 0.5, 0.16], [0.3, 0.3, 0.32]),
            ],
            0.0,
        )
        .unwrap()
    }

    const QA: JointVector = [0.116, 0.0648, -2.3692, 0.7076, 1.6869, 0.0];
    const QB: JointVector = [-0.7290, 0.4924, -1.2134, 1.4358, 0.8418, 0.0];

    #[test]
    fn connects_case1_ends_deterministically() {
        let scene = case1();
        let robot = RobotModel::aubo_i10();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        assert!(!v.motion_valid(&QA, &QB), "the straight motion collides");
        let s = RrtSettings::default();
        let budget = Budget::new(f64::INFINITY, 4000).unwrap();
        let r1 = rrt_connect(&mut v, &QA, &QB, &s, &budget);
        // A fresh validator: the first one keeps its last states measured.
        let mut fresh =
            Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let r2 = rrt_connect(&mut fresh, &QA, &QB, &s, &budget);
        let p = r1.path.clone().expect("a path");
        assert_eq!(r1, r2);
        assert!(r1.samples > 0 && r1.states_checked > 0, "{r1:?}");
        assert_eq!(p.first(), Some(&QA));
        assert_eq!(p.last(), Some(&QB));
        // A fresh validator (no state shared with the search) accepts every motion.
        let mut fresh =
            Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        assert!(fresh.path(&p).valid);
    }

    #[test]
    fn stops_at_the_node_and_sample_limits() {
        let scene = case1();
        let robot = RobotModel::aubo_i10();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        // Short steps: a few nodes cannot get round the wall.
        let s = RrtSettings {
            step_rad: 0.05,
            ..RrtSettings::default()
        };
        let budget = Budget::new(f64::INFINITY, 2).unwrap();
        let r = rrt_connect(&mut v, &QA, &QB, &s, &budget);
        assert_eq!(r.path, None);
        assert_eq!(r.stop, Some(BudgetStop::NodeLimit));
        assert!(r.nodes >= 2, "{r:?}");
        let capped = RrtSettings {
            max_samples: 2,
            ..s
        };
        let r = rrt_connect(&mut v, &QA, &QB, &capped, &Budget::unlimited());
        assert_eq!(
            (r.path, r.stop, r.samples),
            (None, Some(BudgetStop::NodeLimit), 2)
        );
    }

    #[test]
    fn the_domain_radius_is_set_on_a_trap_shrinks_and_grows() {
        let dd = DynamicDomain {
            domain_radius_rad: 4.0,
            domain_alpha: 0.5,
            domain_min_radius_rad: 1.5,
        };
        assert_eq!(dd.trapped(f64::INFINITY), 4.0);
        assert_eq!(dd.trapped(4.0), 2.0);
        assert_eq!(dd.trapped(2.0), 1.5);
        assert_eq!(dd.advanced(2.0), 3.0);
        assert_eq!(dd.advanced(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn samples_outside_a_vanishing_domain_check_nothing() {
        // A domain of 1e-9 rad: once every node's extension has been trapped once, no sample
        // lands in any domain, so more samples check no state and add no node; without the
        // domain they go on checking.
        let robot = RobotModel::aubo_i10();
        let scene = case1();
        let tiny = DynamicDomain {
            domain_radius_rad: 1e-9,
            domain_alpha: 0.0,
            domain_min_radius_rad: 1e-9,
        };
        let s = |domain, max_samples| RrtSettings {
            domain,
            max_samples,
            try_straight: false,
            retry_step_rad: None,
            ..RrtSettings::default()
        };
        let budget = Budget::unlimited();
        let run = |v: &mut Validator<'_>, st: RrtSettings| rrt_connect(v, &QA, &QB, &st, &budget);
        let fresh = || Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let dd_a = run(&mut fresh(), s(Some(tiny), 2000));
        let dd_b = run(&mut fresh(), s(Some(tiny), 4000));
        assert_eq!(dd_a.path, None, "{dd_a:?}");
        assert_eq!(
            (dd_a.states_checked, dd_a.nodes),
            (dd_b.states_checked, dd_b.nodes)
        );
        assert_eq!(dd_b.samples, 4000);
        let plain_a = run(&mut fresh(), s(None, 20));
        let plain_b = run(&mut fresh(), s(None, 40));
        assert!(
            plain_b.path.is_some() || plain_b.states_checked > plain_a.states_checked,
            "{plain_a:?} {plain_b:?}"
        );
    }

    #[test]
    fn a_start_chain_is_kept_up_to_where_the_path_leaves_it() {
        let scene = case1();
        let robot = RobotModel::aubo_i10();
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let mut q1 = QA;
        q1[0] += 0.05;
        let chain = [QA, q1];
        assert!(v.path(&chain).valid);
        let s = RrtSettings {
            shortcut_attempts: 0,
            ..RrtSettings::default()
        };
        let budget = Budget::new(f64::INFINITY, 4000).unwrap();
        let r = rrt_connect_from(&mut v, &chain, &QB, &s, &budget);
        let p = r.path.expect("a path");
        assert_eq!(p.first(), Some(&QA));
        assert_eq!(p.last(), Some(&QB));
        assert!(v.path(&p).valid);
        assert_eq!(
            rrt_connect_from(&mut v, &[], &QB, &s, &budget).path,
            None,
            "no start, no path"
        );
    }
}
