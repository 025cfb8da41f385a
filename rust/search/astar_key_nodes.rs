//! The improved A* of §2.3: straight steps toward the goal (Eq. 4) and, where a step would
//! enter an obstacle, a jump to the key nodes on the edges of that obstacle's front faces
//! (Eq. 5), followed by the local path optimisation of Fig. 4.
//!
//! # The search
//! Nodes sit on an open list ordered by `g + w·h` (Euclidean `h`, `w` =
//! [`HEURISTIC_WEIGHT`]; ties on `h`, then on insertion order); each key node's place on its
//! edge is Eq. 5's minimiser of `F = g + h + ‖x − q‖`. Expanding a node `x`:
//! 1. *Goal visible* (the segment `x → goal` misses every inflated obstacle): the goal is the
//!    only child, with `g(x) + ‖goal − x‖`. The path therefore ends exactly at the goal, and
//!    `goal_tolerance` plays no further part here.
//! 2. *Free step*: the first obstacle on `x → goal` is entered farther than `step` away, so the
//!    child is `x' = x + v·d` (Eq. 4).
//! 3. *Blocked*: `x'` would be in (or behind) the first obstacle `O_i` on `x → goal`. For every
//!    front face of `O_i` seen from `x` (`T(Ω_j, x) > −ε`, Eq. 2) and every edge `l_k` of it,
//!    the key node `q_k = argmin_{q ∈ l_k} g(x) + h(q) + ‖x − q‖` (Eq. 5) is computed
//!    exactly (the sum of distances to two points along a line is minimised by unfolding the
//!    two points into one plane about the line; clamped to the edge since the function is
//!    convex), snapped along the edge to a multiple of [`KEY_NODE_SNAP`]` · step` (so there
//!    are finitely many key nodes and a search without a path ends in `NoPath`), then pushed
//!    [`KEY_NODE_PUSH`] outward along the sum of the normals of the faces
//!    through it, so it is strictly outside `O_i`. Every key node is a child; the best is
//!    expanded next by the A* order and the others stay open, so a dead end backs up.
//!
//! # What the paper leaves open, and the choices made
//! - *Several obstacles hit at once*: only the first obstacle along `x → goal` (smallest entry
//!   parameter, then the lower index) gives key nodes; the others are met later, from nodes
//!   closer to them.
//! - *A node already on a face* (every key node, or a start on a surface): faces with
//!   `T(Ω_j, x) > −ε` count as front faces, so a node on a face sees that face's edges; a key
//!   node closer than the dedupe tolerance to `x` is dropped.
//! - *A key node inside another obstacle `O_b`* (touching or overlapping obstacles), or *the
//!   move `x → q_k` hits another obstacle `O_b`*: the key node is dropped and `O_b`'s key
//!   nodes are generated from `x` as well (the free space's boundary there is made of `O_b`'s
//!   faces, so the way on runs over its edges) (recursively, each obstacle at most once per
//!   expansion, at most [`MAX_OBSTACLES_PER_EXPANSION`] obstacles), so the search can go
//!   around an obstacle hidden behind another. The two points where the edge enters and
//!   leaves `O_b` (vertices of the union of overlapping obstacles) are key nodes too, on the
//!   edge's free parts: a taut path round a cluster of overlapping boxes runs over them (the
//!   random overlapping-box scene of seed 33 was 3.6% long without them).
//! - *Revisits*: nodes are deduplicated by position quantised to [`DEDUPE_TOL`]; a closed node is
//!   never reopened, an open one is updated when reached more cheaply.
//!
//! # The path
//! The first path found (greedy order) is refined before it is returned: the open nodes that
//! could still lead to a shorter path (distance over the visibility graph of the nodes found,
//! plus the straight distance to the goal, below the best length so far by more than
//! `REFINE_MIN_GAIN`) are expanded too,
//! and the path is the shortest chain over all the search's nodes (that graph, segments tested
//! lazily and remembered), for a few rounds. This finds the ways round overlapping obstacles
//! that the greedy order passed by (Table III cases 2-4 were 3.5-8.8% long without it). The
//! chain is then optimised as in Fig. 4: every key node is slid along its own edge to the
//! point that minimises the length through its two neighbours (the same exact 1-D minimum as
//! Eq. 5, accepted only when both new segments are free and the path gets shorter), sweeping
//! until nothing moves, and the farthest-visible shortcut ([`super::shortcut_path`]) is
//! applied. This pulls the path taut over the obstacle edges, which the visibility-graph
//! reference in the tests measures.
//!
//! `nodes_expanded` counts nodes taken off the open list and expanded, the paper's "nodes
//! searched" (Table II); `nodes_generated` counts children pushed.
//!
//! # What a scene keeps between queries
//! The key-node search above is what produces every path; the scene's
//! [`super::SearchCache`] (built on its first search, shared read-only by later ones and by
//! other threads) only answers segment tests faster. It holds the inflated obstacles' bounds as
//! flat arrays (one slab test per box before the exact clip, no tree walk, up to 64
//! obstacles) and, on scenes of 9 or more obstacles, the answers already found between key
//! nodes: which obstacle the move from one key node to another enters first (the step
//! *Blocked* above) and whether the segment between two is free (the refinement). Key nodes
//! are fixed points of the scene once the step is (Eq. 5's minimiser snapped to the edge's
//! multiples of `KEY_NODE_SNAP · step`, or an edge's entry into another obstacle), so these
//! answers hold for any query; segments with a query's start or goal are tested every time.
//! The counters count the tests the search asks for, answered from the cache or not, so a
//! query's result (path and counters) is the same on a new scene and on a warm one.

use std::collections::{BinaryHeap, HashMap};

use super::result::{check_inputs, SearchResult, SearchSettings, SearchStats, SearchStatus};
use super::scene_cache::{directed_key, undirected_key, PairKey, SearchCache};
use super::shortcut::shortcut_by;
use super::util::{FastHash, OpenEntry};
use crate::budget::Budget;
use crate::error::CoreResult;
use crate::geometry::{segment_polyhedron_interval, ConvexPolyhedron, Scene};
use crate::math::{Point3, Vector3};

/// Distance a key node is pushed off the inflated surface, in scene length units.
pub const KEY_NODE_PUSH: f64 = 1e-6;
/// Positions closer than this (per coordinate, after quantisation) are the same node.
pub const DEDUPE_TOL: f64 = 1e-7;
/// At most this many obstacles give key nodes in one expansion (the first one and those that
/// block the moves to its key nodes, recursively).
pub const MAX_OBSTACLES_PER_EXPANSION: usize = 8;
/// A face counts as a front face when `T(Ω_j, x)` exceeds minus this.
const ON_FACE_TOL: f64 = 1e-9;
/// Key nodes are snapped to multiples of this fraction of `step` along their edge (and to the
/// edge's ends). Eq. 5's minimiser depends continuously on `x`, so without snapping the set of
/// key nodes is infinite and a search with no path would never exhaust it; the snapping loss is
/// undone by the relaxation of the final path.
pub const KEY_NODE_SNAP: f64 = 0.25;
/// The open list is ordered by `g + w·h` with this `w` (weighted A*). The paper takes the
/// cheapest key node as the movement direction and backs up only at dead ends, a greedy order;
/// `w = 2` is close to that (Table I: 11-24 expansions against 23-268 with `w = 1`) while
/// bounding the search's own suboptimality, and the final path is pulled taut afterwards,
/// so the lengths on Table I are the same as with `w = 1`.
pub const HEURISTIC_WEIGHT: f64 = 2.0;
/// The refinement stops starting new rounds once the search has made this many times the
/// collision checks it took to find the first path (its cost stays proportional).
const REFINE_CHECKS_FACTOR: usize = 20;
/// The refinement expands only open nodes that could shorten the path by more than this
/// fraction (issue 12 asks for 1% of the shortest; the rest of the margin is the relaxation's).
const REFINE_MIN_GAIN: f64 = 0.004;
/// Rounds of expanding the open nodes that could still shorten the first path.
const MAX_REFINE_ROUNDS: usize = 8;
/// Sweeps of the key-node relaxation.
const RELAX_SWEEPS: usize = 32;

/// Which edge of which inflated obstacle a key node lies on (for the relaxation).
#[derive(Debug, Clone, Copy, PartialEq)]
struct EdgeTag {
    obstacle: usize,
    a: Point3,
    b: Point3,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pos: Point3,
    g: f64,
    parent: u32,
    closed: bool,
    edge: Option<EdgeTag>,
}

const START: u32 = 0;
const GOAL: u32 = 1;
const NONE: u32 = u32::MAX;

/// The improved A* (see the module doc), within `budget` (node limit on expansions,
/// deadline, cancel flag).
///
/// Errors only for invalid input (non-finite points, bad settings); every planning outcome is a
/// [`SearchStatus`] in the result.
pub fn improved_astar(
    scene: &Scene,
    start: &Point3,
    goal: &Point3,
    settings: &SearchSettings,
    budget: &Budget,
) -> CoreResult<SearchResult> {
    check_inputs(start, goal, settings)?;
    let cache = scene.search_cache();
    let Some(graph) = cache.site_graph(scene) else {
        return key_node_astar(scene, start, goal, settings, budget);
    };
    let mut stats = SearchStats::start(budget);
    stats.checks += 2;
    if cache.obstacle_containing(scene, start).is_some() {
        return Ok(SearchResult::failure(
            SearchStatus::StartInCollision,
            &stats,
        ));
    }
    if cache.obstacle_containing(scene, goal).is_some() {
        return Ok(SearchResult::failure(SearchStatus::GoalInCollision, &stats));
    }
    Ok(super::astar_sites::search(
        scene, cache, graph, start, goal, &mut stats,
    ))
}

/// The key-node search itself (the module doc), without the scene's site graph: what a scene
/// searched once wants (the planner's, built per plan), and scenes too large for the graph.
pub fn key_node_astar(
    scene: &Scene,
    start: &Point3,
    goal: &Point3,
    settings: &SearchSettings,
    budget: &Budget,
) -> CoreResult<SearchResult> {
    check_inputs(start, goal, settings)?;
    let cache = scene.search_cache();
    let mut search = Search {
        scene,
        cache,
        fresh_free: Vec::new(),
        fresh_hit: Vec::new(),
        goal: *goal,
        settings,
        stats: SearchStats::start(budget),
        nodes: Vec::with_capacity(64),
        index: HashMap::default(),
        open: BinaryHeap::new(),
        visible: HashMap::default(),
        prune_at: f64::INFINITY,
    };
    search.stats.checks += 2;
    if cache.obstacle_containing(scene, start).is_some() {
        return Ok(SearchResult::failure(
            SearchStatus::StartInCollision,
            &search.stats,
        ));
    }
    if cache.obstacle_containing(scene, goal).is_some() {
        return Ok(SearchResult::failure(
            SearchStatus::GoalInCollision,
            &search.stats,
        ));
    }
    let result = search.run(start);
    cache.remember(&search.fresh_free, &search.fresh_hit);
    result
}

struct Search<'a> {
    scene: &'a Scene,
    /// The scene's flat bounds and stored answers between key nodes (rust/search/scene_cache.rs).
    cache: &'a SearchCache,
    /// This query's new answers between key nodes, stored in `cache` when it ends.
    fresh_free: Vec<(PairKey, bool)>,
    fresh_hit: Vec<(PairKey, Option<usize>)>,
    goal: Point3,
    settings: &'a SearchSettings,
    stats: SearchStats<'a>,
    nodes: Vec<Node>,
    index: HashMap<[i64; 3], u32, FastHash>,
    open: BinaryHeap<OpenEntry>,
    /// Segment tests between nodes made by the final refinement.
    visible: HashMap<(u32, u32), bool, FastHash>,
    /// During the refinement, children whose `g + h` (a lower bound on any path through them)
    /// reaches this are not generated: they cannot shorten the path enough. Infinite before.
    prune_at: f64,
}

fn quantise(p: &Point3) -> [i64; 3] {
    std::array::from_fn(|k| quantise_coord(p[k]))
}

/// Coordinates below this magnitude are quantised in steps of [`DEDUPE_TOL`] (keys up to 9e18).
const QUANTISE_LINEAR_MAX: f64 = 9e11;
/// Keys of larger coordinates start here, above every linear key and below `i64::MAX`.
const QUANTISE_FAR_BASE: i64 = 9_050_000_000_000_000_000;

/// The dedupe key of one coordinate. Near the origin: `round(v / DEDUPE_TOL)`. Beyond
/// [`QUANTISE_LINEAR_MAX`] that would overflow `i64` (it used to saturate, so every position
/// past 9e11 had one key, every key node was taken for its parent and the search ended with
/// NO_PATH after one expansion — the 1e12 entry of `tests/test_bad_input.py`); there the key is
/// the coordinate's float bits in steps of 32 ulps (a relative 7e-15), monotone and disjoint
/// from the linear keys. Finite input only (the searches reject non-finite points).
fn quantise_coord(v: f64) -> i64 {
    if v.abs() < QUANTISE_LINEAR_MAX {
        return (v / DEDUPE_TOL).round() as i64;
    }
    // ≤ (bits(f64::MAX) − bits(9e11)) >> 5 ≈ 1.4e17, so the sum stays below i64::MAX.
    let above = (v.abs().to_bits() - QUANTISE_LINEAR_MAX.to_bits()) >> 5;
    let key = QUANTISE_FAR_BASE + above as i64;
    if v < 0.0 {
        -key
    } else {
        key
    }
}

impl Search<'_> {
    fn run(&mut self, start: &Point3) -> CoreResult<SearchResult> {
        let h0 = (self.goal - start).norm();
        self.nodes.push(Node {
            pos: *start,
            g: 0.0,
            parent: NONE,
            closed: false,
            edge: None,
        });
        self.nodes.push(Node {
            pos: self.goal,
            g: f64::INFINITY,
            parent: NONE,
            closed: false,
            edge: None,
        });
        self.index.insert(quantise(start), START);
        self.open.push(OpenEntry::new(h0, h0, 0, START));
        self.stats.generated = 1;

        while let Some(entry) = self.open.pop() {
            let id = entry.id;
            if self.nodes[id as usize].closed {
                continue;
            }
            if let Some(status) = self.stats.limit_reached() {
                return Ok(SearchResult::failure(status, &self.stats));
            }
            self.nodes[id as usize].closed = true;
            self.stats.expanded += 1;
            if id == GOAL {
                // The tree's own path bounds the chain (its moves were tested free).
                let tree_length = self.nodes[GOAL as usize].g;
                let (mut points, dist) = self.finish(tree_length * (1.0 + 1e-9) + 1e-12);
                if points.is_empty() {
                    points = self.tree_path(); // rounding cut the tree's path off
                }
                let points = self.explore_shorter(points, dist);
                return Ok(SearchResult::success(points, &self.stats));
            }
            self.expand(id);
        }
        Ok(SearchResult::failure(SearchStatus::NoPath, &self.stats))
    }

    /// After the first path (length `L`): the open nodes that could still lead to a shorter
    /// one (`d + h < L`, `d` their distance over the visibility graph of the nodes found,
    /// `h` the straight distance to the goal, a lower bound) are expanded too, so the ways
    /// round the obstacles that the greedy order passed by are looked at; then the shortest
    /// chain over all nodes is taken again, until no open node can help (at most
    /// [`MAX_REFINE_ROUNDS`] rounds). Stops early, keeping the best path, when the budget
    /// runs out.
    ///
    /// `dist` are the distances of the pass that found `best` (with a bound at least its
    /// length: pruning by a larger bound keeps every node a smaller one keeps, so they serve).
    fn explore_shorter(&mut self, mut best: Vec<Point3>, mut dist: Vec<f64>) -> Vec<Point3> {
        let mut bound = super::shortcut::path_length(&best);
        let check_cap = self.stats.checks.saturating_mul(REFINE_CHECKS_FACTOR);
        for _ in 0..MAX_REFINE_ROUNDS {
            if self.stats.checks >= check_cap || self.stats.budget_stop().is_some() {
                break;
            }
            let hopeful: Vec<u32> = (0..self.nodes.len() as u32)
                .filter(|&v| {
                    let node = &self.nodes[v as usize];
                    !node.closed
                        && dist[v as usize] + (self.goal - node.pos).norm()
                            < bound * (1.0 - REFINE_MIN_GAIN)
                })
                .collect();
            if hopeful.is_empty() {
                break;
            }
            self.prune_at = bound;
            for v in hopeful {
                if self.stats.limit_reached().is_some() {
                    return best;
                }
                let node = &mut self.nodes[v as usize];
                node.g = node.g.min(dist[v as usize]);
                node.closed = true;
                self.stats.expanded += 1;
                self.expand(v);
            }
            let (again, again_dist) = self.finish(bound);
            dist = again_dist;
            let len = super::shortcut::path_length(&again);
            if !again.is_empty() && len < bound {
                best = again;
                bound = len;
            }
        }
        best
    }

    fn expand(&mut self, id: u32) {
        let x = self.nodes[id as usize].pos;
        let g = self.nodes[id as usize].g;
        self.stats.checks += 1;
        let Some(hit) = self.cache.first_segment_hit(self.scene, &x, &self.goal) else {
            let g_goal = g + (self.goal - x).norm();
            self.offer_goal(id, g_goal);
            return;
        };
        let to_goal = self.goal - x;
        let dist = to_goal.norm();
        let step = self.settings.step;
        if hit.t_enter * dist > step * (1.0 + 1e-9) {
            // Eq. 4: the child one step toward the goal is before the first obstacle.
            let child = x + to_goal * (step / dist);
            self.offer(id, child, g + step, None);
            return;
        }
        self.key_node_children(id, x, g, hit.obstacle);
    }

    /// Generates and offers the key nodes of `first` (and of the obstacles blocking the moves
    /// to them) as seen from `x`.
    fn key_node_children(&mut self, id: u32, x: Point3, g: f64, first: usize) {
        let snap = self.settings.step * KEY_NODE_SNAP;
        let mut visited: Vec<usize> = vec![first];
        let mut k = 0;
        while k < visited.len() {
            let obstacle = visited[k];
            k += 1;
            let poly = &self.scene.obstacles()[obstacle].inflated;
            for (q, edge) in key_nodes(poly, &x, &self.goal, snap) {
                let tag = EdgeTag {
                    obstacle,
                    a: edge.0,
                    b: edge.1,
                };
                if quantise(&q) == quantise(&x) || self.hopeless(&q) {
                    continue;
                }
                self.stats.checks += 1;
                let blocker = match self.cache.obstacle_containing(self.scene, &q) {
                    Some(b) => Some(b),
                    None => {
                        self.stats.checks += 1;
                        self.first_obstacle_on_move(id, &x, &q)
                    }
                };
                match blocker {
                    None => {
                        let g_new = g + (q - x).norm();
                        self.offer(id, q, g_new, Some(tag));
                    }
                    Some(b) => {
                        if b != obstacle {
                            self.clip_children(id, x, g, tag, b);
                            if !visited.contains(&b) && visited.len() < MAX_OBSTACLES_PER_EXPANSION
                            {
                                visited.push(b);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Where the edge of `tag` runs into obstacle `b` (overlapping obstacles): the two ends of
    /// the stretch inside `b` are vertices of the union's boundary, over which a taut path
    /// may run, so each end that is free and visible from `x` is offered as a key node on the
    /// edge's free part.
    fn clip_children(&mut self, id: u32, x: Point3, g: f64, tag: EdgeTag, b: usize) {
        let (ea, eb) = (tag.a, tag.b);
        let len = (eb - ea).norm();
        if len <= f64::MIN_POSITIVE {
            return;
        }
        self.stats.checks += 1;
        let inside = &self.scene.obstacles()[b].inflated;
        let Some((t_in, t_out)) = segment_polyhedron_interval(&ea, &eb, inside) else {
            return;
        };
        let poly = &self.scene.obstacles()[tag.obstacle].inflated;
        let dt = KEY_NODE_PUSH / len;
        // Just before the stretch (the edge's free part from `a`) and just after it (to `b`).
        for (t, before) in [(t_in - dt, true), (t_out + dt, false)] {
            if !(0.0..=1.0).contains(&t) {
                continue;
            }
            let on_edge = ea + (eb - ea) * t;
            let q = push_out(poly, &on_edge);
            if quantise(&q) == quantise(&x) || self.hopeless(&q) {
                continue;
            }
            self.stats.checks += 2;
            if self.cache.obstacle_containing(self.scene, &q).is_some()
                || !self.move_is_free(id, &x, &q)
            {
                continue;
            }
            let (a, b_end) = if before { (ea, on_edge) } else { (on_edge, eb) };
            let clipped = EdgeTag {
                obstacle: tag.obstacle,
                a,
                b: b_end,
            };
            self.offer(id, q, g + (q - x).norm(), Some(clipped));
        }
    }

    /// The first obstacle on the move from node `id` (at `x`) to the key node `q`; read from
    /// and stored in the scene cache when `id` is a key node too.
    fn first_obstacle_on_move(&mut self, id: u32, x: &Point3, q: &Point3) -> Option<usize> {
        if self.nodes[id as usize].edge.is_none() || !self.cache.remembers() {
            return self
                .cache
                .first_segment_hit(self.scene, x, q)
                .map(|h| h.obstacle);
        }
        let key = directed_key(x, q);
        if let Some(known) = self.cache.known_first_hit(&key) {
            return known;
        }
        let hit = self
            .cache
            .first_segment_hit(self.scene, x, q)
            .map(|h| h.obstacle);
        self.fresh_hit.push((key, hit));
        hit
    }

    /// Whether the move from node `id` (at `x`) to the key node `q` is free; read from and
    /// stored in the scene cache when `id` is a key node too.
    fn move_is_free(&mut self, id: u32, x: &Point3, q: &Point3) -> bool {
        if self.nodes[id as usize].edge.is_none() || !self.cache.remembers() {
            return !self.cache.segment_collides(self.scene, x, q);
        }
        self.key_nodes_see(x, q)
    }

    /// Whether the segment between two key nodes is free, from the scene cache if stored.
    fn key_nodes_see(&mut self, p: &Point3, q: &Point3) -> bool {
        let key = undirected_key(p, q);
        if let Some(free) = self.cache.known_free(&key) {
            return free;
        }
        let free = !self.cache.segment_collides(self.scene, p, q);
        self.fresh_free.push((key, free));
        free
    }

    /// True when every path through `q` is at least [`Search::prune_at`] long (the straight
    /// distances from the start and to the goal bound it: `q` may join the refinement's
    /// visibility graph through any node, not only the one it was generated from).
    fn hopeless(&self, q: &Point3) -> bool {
        (q - self.nodes[START as usize].pos).norm() + (self.goal - q).norm() >= self.prune_at
    }

    /// Offers the goal, seen from `parent` (a tested move).
    fn offer_goal(&mut self, parent: u32, g_new: f64) {
        self.visible
            .insert((parent.min(GOAL), parent.max(GOAL)), true);
        let goal = &mut self.nodes[GOAL as usize];
        if goal.closed || g_new >= goal.g {
            return;
        }
        goal.g = g_new;
        goal.parent = parent;
        self.open.push(OpenEntry::new(
            g_new,
            0.0,
            self.stats.generated as u64,
            GOAL,
        ));
        self.stats.generated += 1;
    }

    /// Offers the child at `pos`, reached from `parent` by a move the caller tested free (so
    /// the refinement's visibility graph knows that segment without testing it again).
    fn offer(&mut self, parent: u32, pos: Point3, g_new: f64, edge: Option<EdgeTag>) {
        let key = quantise(&pos);
        let id = match self.index.get(&key) {
            Some(&id) => {
                let n = &mut self.nodes[id as usize];
                if n.pos == pos {
                    self.visible.insert((parent.min(id), parent.max(id)), true);
                }
                if n.closed || g_new >= n.g {
                    return;
                }
                n.g = g_new;
                n.parent = parent;
                n.edge = edge;
                id
            }
            None => {
                let id = self.nodes.len() as u32;
                self.nodes.push(Node {
                    pos,
                    g: g_new,
                    parent,
                    closed: false,
                    edge,
                });
                self.index.insert(key, id);
                self.visible.insert((parent.min(id), parent.max(id)), true);
                id
            }
        };
        let h = (self.goal - pos).norm();
        self.open.push(OpenEntry::new(
            g_new + HEURISTIC_WEIGHT * h,
            h,
            self.stats.generated as u64,
            id,
        ));
        self.stats.generated += 1;
    }

    /// The path to the goal: the shortest chain through the search's own nodes (a visibility
    /// graph on the key nodes found, which holds the ways round each obstacle the A* looked at,
    /// not only the one it took), relaxed over its edges and shortcut.
    /// Also returns the distances over the nodes that the chain was taken from.
    fn finish(&mut self, bound: f64) -> (Vec<Point3>, Vec<f64>) {
        let (chain, dist) = self.shortest_over_nodes(bound);
        if chain.is_empty() {
            return (Vec::new(), dist);
        }
        let chain = self.relax(chain);
        let points: Vec<Point3> = chain.iter().map(|c| c.0).collect();
        let (scene, cache) = (self.scene, self.cache);
        let (points, checks) = shortcut_by(&points, |a, b| cache.segment_collides(scene, a, b));
        self.stats.checks += checks;
        (points, dist)
    }

    /// The search tree's path to the goal (every move on it was tested free).
    fn tree_path(&self) -> Vec<Point3> {
        let mut points = Vec::new();
        let mut k = GOAL;
        while k != NONE {
            points.push(self.nodes[k as usize].pos);
            k = self.nodes[k as usize].parent;
        }
        points.reverse();
        points
    }

    /// The shortest chain from the start to the goal over every node the search generated,
    /// any two joined when the segment between them is free; empty when none is shorter than
    /// `bound`.
    fn shortest_over_nodes(&mut self, bound: f64) -> (Vec<(Point3, Option<EdgeTag>)>, Vec<f64>) {
        let (dist, parent) = self.distances_over_nodes(bound);
        let mut chain = Vec::new();
        let mut k = GOAL;
        while k != NONE {
            let node = &self.nodes[k as usize];
            chain.push((node.pos, node.edge));
            k = parent[k as usize];
        }
        if chain.last().map(|c| c.0) != Some(self.nodes[START as usize].pos) {
            // Nothing below the bound.
            return (Vec::new(), dist);
        }
        chain.reverse();
        (chain, dist)
    }

    /// Distances from the start over the visibility graph of the generated nodes, and the
    /// parents, for the nodes whose distance plus straight distance to the goal is below
    /// `bound` (the rest stay infinite). Lazy: a node keeps its best candidate parent untested
    /// and the segment is tested when the node comes off the queue; when it is blocked the
    /// next-best finished node that sees it takes over. So a pass tests about one segment per
    /// node reached, not one per pair (case 4 of Table III made 31 328 tests eagerly).
    fn distances_over_nodes(&mut self, bound: f64) -> (Vec<f64>, Vec<u32>) {
        let n = self.nodes.len();
        let mut g = vec![f64::INFINITY; n];
        let mut parent = vec![NONE; n];
        let mut done = vec![false; n];
        let mut finished: Vec<u32> = Vec::with_capacity(n);
        // Contiguous copies for the all-nodes loop below.
        let pos: Vec<Point3> = self.nodes.iter().map(|v| v.pos).collect();
        let h: Vec<f64> = pos.iter().map(|p| (self.goal - p).norm()).collect();
        // Nodes no chain below `bound` can reach: the straight distances from the start and to
        // the goal bound every chain through them (with a margin for rounding, so the pass
        // is the same as over all nodes).
        let start = pos[START as usize];
        let mut reachable: Vec<usize> = (0..n)
            .filter(|&w| (pos[w] - start).norm() + h[w] < bound * (1.0 + 1e-9) + 1e-12)
            .collect();
        let mut open = BinaryHeap::new();
        g[START as usize] = 0.0;
        open.push(OpenEntry::new(0.0, 0.0, 0, START));
        let mut seq = 1u64;
        while let Some(e) = open.pop() {
            let v = e.id as usize;
            if done[v] || e.f != g[v] {
                continue; // finished, or a stale entry
            }
            if v != START as usize && !self.sees(parent[v], v as u32) {
                match self.best_visible_parent(v, &finished, &g, bound - h[v]) {
                    Some((gv, u)) => {
                        g[v] = gv;
                        parent[v] = u;
                        open.push(OpenEntry::new(gv, h[v], seq, v as u32));
                        seq += 1;
                    }
                    None => {
                        g[v] = f64::INFINITY;
                        parent[v] = NONE;
                    }
                }
                continue;
            }
            done[v] = true;
            finished.push(v as u32);
            // Only after the first path: a stopped budget then keeps the best path so far.
            if bound.is_finite() && finished.len() % 32 == 0 && self.stats.budget_stop().is_some() {
                break;
            }
            // Finished nodes drop out of the loop below now and then (in order, so the
            // relaxations and their ties are the same).
            if finished.len() % 16 == 0 {
                reachable.retain(|&w| !done[w]);
            }
            let (pv, gv) = (pos[v], g[v]);
            for &w in &reachable {
                if done[w] {
                    continue;
                }
                // `gw` must beat `g[w]` and keep `gw + h[w]` below the bound: first on the
                // squared distance, without the square root (a margin keeps it conservative).
                let cap = g[w].min(bound - h[w]) - gv;
                let d2 = (pos[w] - pv).norm_squared();
                if cap <= 0.0 || d2 > cap * cap * (1.0 + 1e-9) {
                    continue;
                }
                let gw = gv + d2.sqrt();
                if gw >= g[w] || gw + h[w] >= bound || self.known_blocked(v as u32, w as u32) {
                    continue;
                }
                g[w] = gw;
                parent[w] = v as u32;
                // Dijkstra order (not A*): every node's distance is final when it is finished.
                open.push(OpenEntry::new(gw, h[w], seq, w as u32));
                seq += 1;
            }
        }
        for v in 0..n {
            if !done[v] {
                g[v] = f64::INFINITY;
                parent[v] = NONE;
            }
        }
        (g, parent)
    }

    /// The finished node through which `v` is nearest (below `limit`) among those that see it,
    /// tried nearest first.
    fn best_visible_parent(
        &mut self,
        v: usize,
        finished: &[u32],
        g: &[f64],
        limit: f64,
    ) -> Option<(f64, u32)> {
        let pv = self.nodes[v].pos;
        let mut candidates: Vec<Candidate> = finished
            .iter()
            .map(|&u| Candidate(g[u as usize] + (self.nodes[u as usize].pos - pv).norm(), u))
            .filter(|c| c.0 < limit)
            .collect();
        // Nearest first: the nearest few (selected in linear time, then sorted) usually hold
        // the answer; only when they are all blocked is the rest sorted too. The order is the
        // same as one full sort (the ids break ties).
        let few = NEAREST_FIRST.min(candidates.len());
        if candidates.len() > few {
            candidates.select_nth_unstable(few);
        }
        candidates[..few].sort_unstable();
        for k in 0..candidates.len() {
            if k == few {
                candidates[few..].sort_unstable();
            }
            let Candidate(d, u) = candidates[k];
            // The search's own parent of `v` (a tested move) is among the candidates.
            if self.sees(u, v as u32) {
                return Some((d, u));
            }
        }
        None
    }

    /// True when the segment between nodes `a` and `b` was tested and found blocked.
    fn known_blocked(&self, a: u32, b: u32) -> bool {
        self.visible.get(&(a.min(b), a.max(b))) == Some(&false)
    }

    /// Whether the segment between nodes `a` and `b` is free, remembered across the
    /// refinement rounds (nodes never move, so neither does the answer).
    fn sees(&mut self, a: u32, b: u32) -> bool {
        let key = (a.min(b), a.max(b));
        if let Some(&free) = self.visible.get(&key) {
            return free;
        }
        self.stats.checks += 1;
        let (na, nb) = (self.nodes[a as usize], self.nodes[b as usize]);
        let free = if na.edge.is_some() && nb.edge.is_some() && self.cache.remembers() {
            self.key_nodes_see(&na.pos, &nb.pos)
        } else {
            !self.cache.segment_collides(self.scene, &na.pos, &nb.pos)
        };
        self.visible.insert(key, free);
        free
    }

    /// Slides each key node along its edge to the shortest free position between its
    /// neighbours, until no sweep improves the length by more than a relative 1e-12.
    fn relax(
        &mut self,
        mut chain: Vec<(Point3, Option<EdgeTag>)>,
    ) -> Vec<(Point3, Option<EdgeTag>)> {
        for _ in 0..RELAX_SWEEPS {
            let mut moved = false;
            for i in 1..chain.len().saturating_sub(1) {
                let Some(tag) = chain[i].1 else { continue };
                let (prev, cur, next) = (chain[i - 1].0, chain[i].0, chain[i + 1].0);
                let poly = &self.scene.obstacles()[tag.obstacle].inflated;
                let q = push_out(poly, &closest_on_edge(&tag.a, &tag.b, &prev, &next));
                let old = (cur - prev).norm() + (next - cur).norm();
                let new = (q - prev).norm() + (next - q).norm();
                if new >= old - 1e-12 * (1.0 + old) {
                    continue;
                }
                self.stats.checks += 3;
                if self.cache.obstacle_containing(self.scene, &q).is_some()
                    || self.cache.segment_collides(self.scene, &prev, &q)
                    || self.cache.segment_collides(self.scene, &q, &next)
                {
                    continue;
                }
                chain[i].0 = q;
                moved = true;
            }
            if !moved {
                break;
            }
        }
        chain
    }
}

/// How many parent candidates are selected and sorted before the rest.
const NEAREST_FIRST: usize = 8;

/// A parent candidate in the visibility graph: distance through it, then its id.
#[derive(Debug, Clone, Copy)]
struct Candidate(f64, u32);

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// The key nodes of `poly` seen from `x` toward `goal`: one per edge of every front face (each
/// edge once), pushed off the surface, with the edge they lie on.
fn key_nodes(
    poly: &ConvexPolyhedron,
    x: &Point3,
    goal: &Point3,
    snap: f64,
) -> Vec<(Point3, (Point3, Point3))> {
    let verts = poly.vertices();
    let mut seen: Vec<[u32; 2]> = Vec::new();
    let mut out = Vec::new();
    for (j, plane) in poly.planes().iter().enumerate() {
        if plane.signed_distance(x) <= -ON_FACE_TOL {
            continue;
        }
        let loop_ = poly.face_vertices(j);
        for k in 0..loop_.len() {
            let (u, v) = (loop_[k], loop_[(k + 1) % loop_.len()]);
            let key = [u.min(v), u.max(v)];
            if seen.contains(&key) {
                continue;
            }
            seen.push(key);
            let (a, b) = (verts[key[0] as usize], verts[key[1] as usize]);
            let q = snap_on_edge(&a, &b, &closest_on_edge(&a, &b, x, goal), snap);
            out.push((push_out(poly, &q), (a, b)));
        }
    }
    out
}

/// The point `q` of segment `ab` minimising `‖x − q‖ + ‖q − y‖`: unfold `y` about the line
/// into `x`'s plane, on the other side, and cross the line straight; clamp (convexity).
#[must_use]
pub(super) fn closest_on_edge(a: &Point3, b: &Point3, x: &Point3, y: &Point3) -> Point3 {
    let e = b - a;
    let len = e.norm();
    if len <= f64::MIN_POSITIVE {
        return *a;
    }
    let u = e / len;
    let tx = (x - a).dot(&u);
    let ty = (y - a).dot(&u);
    let rx = ((x - a) - u * tx).norm();
    let ry = ((y - a) - u * ty).norm();
    let s = if rx + ry <= 1e-300 {
        tx
    } else {
        tx + (ty - tx) * (rx / (rx + ry))
    };
    a + u * s.clamp(0.0, len)
}

/// `q` (a point of segment `ab`) moved to the nearest multiple of `h` along the edge from
/// `a` (or to `b`), so that an edge holds finitely many key nodes.
#[must_use]
fn snap_on_edge(a: &Point3, b: &Point3, q: &Point3, h: f64) -> Point3 {
    let len = (b - a).norm();
    if len <= f64::MIN_POSITIVE {
        return *a;
    }
    let s = (q - a).norm();
    let snapped = ((s / h).round() * h).min(len);
    // The far vertex is a snap point too.
    let snapped = if len - s < (s - snapped).abs() {
        len
    } else {
        snapped
    };
    a + (b - a) * (snapped / len)
}

/// `q` (on the surface of `poly`) moved [`KEY_NODE_PUSH`] outward along the sum of the normals
/// of the faces through it; far from the origin at least 16 ulps of `q`, or the push would be
/// rounded away and the key node would stay on the surface (found by the 1e12 entry of
/// `tests/test_bad_input.py`: every key node "in collision", NO_PATH after one expansion).
#[must_use]
pub(super) fn push_out(poly: &ConvexPolyhedron, q: &Point3) -> Point3 {
    let scale = 1.0 + q.coords.amax();
    let mut n = Vector3::zeros();
    let mut best = (f64::NEG_INFINITY, Vector3::zeros());
    for plane in poly.planes() {
        let t = plane.signed_distance(q);
        if t.abs() <= 1e-9 * scale {
            n += plane.normal;
        }
        if t > best.0 {
            best = (t, plane.normal);
        }
    }
    if n.norm() <= 1e-12 {
        n = best.1;
    }
    q + n.normalize() * KEY_NODE_PUSH.max(16.0 * f64::EPSILON * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dedupe_keys_stay_distinct_far_from_the_origin() {
        for &(a, b) in &[
            (0.0, 1e-6),
            (1e12, 1e12 + 1.0),
            (-1e12, -1e12 - 1.0),
            (1e300, 1.0001e300),
        ] {
            assert_ne!(quantise_coord(a), quantise_coord(b), "{a} vs {b}");
        }
        assert_eq!(quantise_coord(1e12), quantise_coord(1e12 + 1e-4)); // one ulp apart
                                                                       // Monotone across the switch and at the extremes; no overflow.
        let xs = [
            -f64::MAX,
            -1e12,
            -9e11,
            -8.99e11,
            0.0,
            8.99e11,
            9e11,
            1e12,
            f64::MAX,
        ];
        for w in xs.windows(2) {
            assert!(quantise_coord(w[0]) < quantise_coord(w[1]), "{w:?}");
        }
    }

    #[test]
    fn closest_on_edge_matches_dense_sampling() {
        let a = Point3::new(0.0, 0.0, 0.0);
        let b = Point3::new(4.0, 0.0, 0.0);
        for (x, y) in [
            (Point3::new(1.0, 2.0, 0.0), Point3::new(3.0, 0.0, 1.0)),
            (Point3::new(-3.0, 1.0, 1.0), Point3::new(-1.0, -2.0, 0.5)),
            (Point3::new(2.0, 0.0, 0.0), Point3::new(2.0, 5.0, 5.0)),
        ] {
            let q = closest_on_edge(&a, &b, &x, &y);
            let f = |p: &Point3| (x - p).norm() + (p - y).norm();
            let best = (0..=40000)
                .map(|k| a + (b - a) * (k as f64 / 40000.0))
                .map(|p| f(&p))
                .fold(f64::INFINITY, f64::min);
            assert!(f(&q) <= best + 1e-9, "{} vs {best}", f(&q));
        }
    }
}
