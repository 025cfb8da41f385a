//! The improved A* over the scene's site graph (rust/search/site_graph.rs): the key nodes of
//! §2.3, computed once per scene, searched per query.
//!
//! # A query
//! 1. *Goal visible* from the start: the straight segment is the path.
//! 2. A* from the start over the sites (`g + h`, `h` a consistent lower bound on the way to the
//!    goal, so the first chain to the goal is the shortest over the sites). The start and the
//!    goal are linked to the sites lazily, in A* order: every site tangent to the start is on
//!    the open list with its straight distance, untested, and its segment is tested when it
//!    comes off; a site expanded tests its segment to the goal (which then costs the least on
//!    the list). So a query tests the segments of the sites it reaches, not of all. `h` is
//!    the straight distance until a site first comes off the list, then the largest way round
//!    the [`SHADOW_WALLS`] obstacles on the straight segment whose shadows seen from the goal
//!    it lies in (rust/search/goal_shadow.rs); when that raises the site's key, it goes back on
//!    the list with the new one. Behind walls in series this expands far fewer sites (Table I
//!    env4 74 → 9, Table III case3 35 → 13, case4 78 → 45) for the same chains.
//! 3. The chain is pulled taut as Eq. 5 and Fig. 4 do with key nodes: every bend slides along
//!    its edge part to the point minimising the length through its two neighbours (the exact
//!    1-D minimum, accepted when both new segments are free and the path gets shorter), moving
//!    on to the vertex's other edges when it stops at one, sweeping until nothing moves; then
//!    the farthest-visible shortcut ([`super::shortcut_path`]).
//!
//! `nodes_expanded` counts sites expanded (the start among them), `nodes_generated` open-list
//! entries pushed, `collision_checks` the segment and point tests of the query itself: the
//! tests that find a site's links belong to the scene (made once, by whichever query first
//! expands the site), so the counts, like the path, are the same on a new and a warm scene.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::astar_key_nodes::{closest_on_edge, push_out};
use super::goal_shadow::GoalShadows;
use super::result::{SearchResult, SearchStats, SearchStatus};
use super::scene_cache::SearchCache;
use super::shortcut::shortcut_by;
use super::site_graph::{SiteGraph, NO_SITE};
use crate::geometry::{segment_polyhedron_interval, Scene, SegmentSlab};
use crate::math::Point3;

/// Sweeps of the bends' slide.
const SLIDE_SWEEPS: usize = 32;
/// A bend moves only when the path gets shorter by more than this fraction of its two
/// segments: smaller gains are far below the search's 1% and cost sweeps (bends on nearby
/// edges creep towards each other). At 1e-7, case4's slide looked at bends 149 times; at 1e-5
/// 83, the paths at most 2e-4 longer; at 1e-4, env2 0.03% longer.
const SLIDE_MIN_GAIN: f64 = 1e-5;
/// How far past its minimiser a bend moves along the part it is on (1: to it), when that
/// gains enough: case4's slide looked at bends 83 times at 1, 60 at 1.3, 50 at 1.5 (with more
/// tests), 93 at 1.8; the paths as long or shorter by up to 1e-4.
const SLIDE_OVER: f64 = 1.3;

/// The obstacles on the straight segment whose shadows (seen from the goal) raise the
/// heuristic: the ones with the largest bound at the start.
const SHADOW_WALLS: usize = 2;

/// The obstacles nearest the start whose shadows (seen from the start) rule out start segments
/// without a segment test.
const START_SHADOW_WALLS: usize = 4;

/// The (at most [`START_SHADOW_WALLS`]) obstacles whose bounding boxes are nearest `x`,
/// nearest first (ties to the lower index).
fn nearest_obstacles(scene: &Scene, x: &Point3) -> [Option<usize>; START_SHADOW_WALLS] {
    let mut best: [Option<(f64, usize)>; START_SHADOW_WALLS] = [None; START_SHADOW_WALLS];
    for (i, o) in scene.obstacles().iter().enumerate() {
        let (lo, hi) = o.inflated.aabb();
        let d2: f64 = (0..3)
            .map(|k| (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0).powi(2))
            .sum();
        let mut item = Some((d2, i));
        for slot in &mut best {
            if slot.is_none_or(|s| item.is_some_and(|it| it.0 < s.0)) {
                std::mem::swap(slot, &mut item);
            }
        }
    }
    best.map(|b| b.map(|(_, i)| i))
}

/// An open-list entry in 16 bytes, popped smallest `f` first, ties to the smaller `h` (the
/// deeper site), then to the smaller id: `f` and `h` are non-negative, so their bits order as
/// they do; the low 32 bits of `h`'s (a relative 1e-6 of it) make way for the id. The order is
/// total, so the search is deterministic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Entry {
    f: u64,
    tie: u64,
}

/// The bit of an entry's id that says its key has the site's shadow bound as `h`.
const TIGHT: u32 = 1 << 31;

impl Entry {
    fn new(f: f64, h: f64, id: u32, tight: bool) -> Reverse<Self> {
        let id = if tight { id | TIGHT } else { id };
        Reverse(Self {
            f: f.to_bits(),
            tie: (h.to_bits() & !u64::from(u32::MAX)) | u64::from(id),
        })
    }

    fn f(&self) -> f64 {
        f64::from_bits(self.f)
    }

    fn id(&self) -> u32 {
        self.tie as u32 & !TIGHT
    }

    fn tight(&self) -> bool {
        self.tie as u32 & TIGHT != 0
    }
}

/// What a query knows of a site; valid only when `stamp` is the query's.
#[derive(Debug, Clone, Copy, Default)]
struct SiteState {
    stamp: u32,
    closed: bool,
    /// `h` is the shadow bound ([`GoalShadows::bound`]), not just the straight distance.
    tight: bool,
    /// The shadow bound is above the straight distance (so the site is in a shadow, and
    /// entries keyed with the straight distance are out of date).
    raised: bool,
    parent: u32,
    g: f64,
    h: f64,
}

/// The per-thread working memory of the search, kept between queries so that a query costs
/// the sites it touches, not the graph's size: a site's state counts only when stamped with
/// the query's number (no clearing), and the open list keeps its allocation.
#[derive(Default)]
struct Scratch {
    stamp: u32,
    sites: Vec<SiteState>,
    open: BinaryHeap<Reverse<Entry>>,
    shadows: GoalShadows,
    /// The shadows of the obstacles nearest the start, seen from it.
    start_shadows: GoalShadows,
}

impl Scratch {
    /// Ready for a query over `n` sites.
    fn begin(&mut self, n: usize) {
        if self.sites.len() < n {
            self.sites.resize(n, SiteState::default());
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            // Wrapped: old stamps could pass for new ones.
            self.sites.fill(SiteState::default());
            self.stamp = 1;
        }
        self.open.clear();
    }

    /// The state of site `v` in this query, reset on first touch (`h` its distance to `goal`).
    #[inline]
    fn site(&mut self, v: usize, pos: &Point3, goal: &Point3) -> &mut SiteState {
        let s = &mut self.sites[v];
        if s.stamp != self.stamp {
            *s = SiteState {
                stamp: self.stamp,
                closed: false,
                tight: false,
                raised: false,
                parent: NO_SITE,
                g: f64::INFINITY,
                h: (goal - pos).norm(),
            };
        }
        s
    }
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::default();
}

/// The search of one query over `graph` (see the module doc). The start and goal are outside
/// every obstacle (the caller checked).
pub(crate) fn search(
    scene: &Scene,
    cache: &SearchCache,
    graph: &SiteGraph,
    start: &Point3,
    goal: &Point3,
    stats: &mut SearchStats<'_>,
) -> SearchResult {
    stats.checks += 1;
    stats.expanded += 1;
    if !cache.segment_collides(scene, start, goal) {
        return SearchResult::success(vec![*start, *goal], stats);
    }
    let mut run =
        |scratch: &mut Scratch| find_chain(scene, cache, graph, start, goal, stats, scratch);
    // A query nested in another on this thread (none today) gets a scratch of its own.
    let chain = SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut scratch) => run(&mut scratch),
        Err(_) => run(&mut Scratch::default()),
    });
    match chain {
        Ok(chain) => {
            let points = taut(scene, cache, graph, start, goal, &chain, stats);
            SearchResult::success(points, stats)
        }
        Err(status) => SearchResult::failure(status, stats),
    }
}

/// Step 2 of the module doc: the sites of the shortest chain from `start` to `goal`.
fn find_chain(
    scene: &Scene,
    cache: &SearchCache,
    graph: &SiteGraph,
    start: &Point3,
    goal: &Point3,
    stats: &mut SearchStats<'_>,
    scratch: &mut Scratch,
) -> Result<Vec<u32>, SearchStatus> {
    let sites = &graph.sites;
    let n = sites.len();
    scratch.begin(n);
    let slab = SegmentSlab::new(start, goal);
    let walls = scene.obstacles().iter().enumerate().filter_map(|(i, o)| {
        let (lo, hi) = o.inflated.aabb();
        (slab.meets(&lo, &hi) && segment_polyhedron_interval(start, goal, &o.inflated).is_some())
            .then_some(i)
    });
    scratch
        .shadows
        .prepare(scene, &graph.casters, start, goal, walls, SHADOW_WALLS);
    let near_start = nearest_obstacles(scene, start).into_iter().flatten();
    scratch
        .start_shadows
        .prepare_hiding(scene, &graph.casters, start, near_start);
    // Ids below `n` are sites reached over links, `n + v` site `v` straight from the start.
    let mut entries = std::mem::take(&mut scratch.open).into_vec();
    for (v, s) in sites.iter().enumerate() {
        if s.tangent_to(start) {
            let h = scratch.site(v, &s.pos, goal).h;
            entries.push(Entry::new(
                (s.pos - start).norm() + h,
                h,
                (n + v) as u32,
                false,
            ));
        }
    }
    stats.generated += entries.len();
    scratch.open = BinaryHeap::from(entries);
    let mut last = NO_SITE;
    while let Some(Reverse(e)) = scratch.open.pop() {
        let id = e.id() as usize;
        let v = id % n;
        let sv = scratch.sites[v];
        if sv.closed {
            continue;
        }
        // The entry's key has `v`'s `h` as it is now (else the straight distance, below it).
        let key_now = e.tight() || (sv.tight && !sv.raised);
        if id >= n {
            // Straight from the start: tested first (most are blocked), then `v` is open
            // with that `g` if it is the best.
            stats.checks += 1;
            let pos = &sites[v].pos;
            if scratch.start_shadows.hides(pos) || cache.segment_collides(scene, start, pos) {
                continue;
            }
            let gs = (sites[v].pos - start).norm();
            if gs >= sv.g {
                continue; // an entry with the better `g` is on the list
            }
            let s = &mut scratch.sites[v];
            (s.g, s.parent) = (gs, NO_SITE);
        } else if !key_now && sv.tight {
            continue; // keyed before the shadow bound raised `h`: its replacement is on the list
        } else if e.f() > sv.g + sv.h {
            continue; // stale
        }
        let sv = scratch.sites[v];
        if !sv.tight || !key_now {
            // The key was a lower bound: `v` goes back on the list when its shadow bound
            // (worked out the first time it comes off) raises it.
            let s = &mut scratch.sites[v];
            if !s.tight {
                let h = scratch.shadows.bound(scene, &sites[v].pos);
                (s.tight, s.raised, s.h) = (true, h > s.h, h);
            }
            if s.raised {
                let (g, h) = (s.g, s.h);
                scratch.open.push(Entry::new(g + h, h, v as u32, true));
                stats.generated += 1;
                continue;
            }
        }
        let sv = scratch.sites[v];
        let (g, parent) = (sv.g, sv.parent);
        // Expand `v`: its `g` is final (it has the smallest `g + h` on the list).
        if let Some(status) = stats.limit_reached() {
            return Err(status);
        }
        scratch.sites[v] = SiteState {
            closed: true,
            g,
            parent,
            ..sv
        };
        stats.expanded += 1;
        // The goal straight from `v` costs `g + h` of `v`, the least on the list: when that
        // segment is free no chain is shorter (and it is not, in a shadow).
        if !sv.raised && sites[v].tangent_to(goal) {
            stats.checks += 1;
            if !cache.segment_collides(scene, &sites[v].pos, goal) {
                last = v as u32;
                break;
            }
        }
        for link in graph.links(scene, cache, v as u32) {
            let w = link.to as usize;
            let gw = g + link.len;
            let sw = scratch.site(w, &sites[w].pos, goal);
            if sw.closed || gw >= sw.g {
                continue;
            }
            sw.g = gw;
            sw.parent = v as u32;
            let (h, tight) = (sw.h, sw.tight);
            scratch.open.push(Entry::new(gw + h, h, w as u32, tight));
            stats.generated += 1;
        }
    }
    if last == NO_SITE {
        return Err(SearchStatus::NoPath);
    }
    let mut chain = Vec::new();
    let mut k = last;
    while k != NO_SITE {
        chain.push(k);
        k = scratch.sites[k as usize].parent;
    }
    chain.reverse();
    Ok(chain)
}

/// A bend of the path: where it is and the edge parts it may slide on.
#[derive(Clone, Copy)]
struct Bend {
    pos: Point3,
    on: On,
    /// Looked at by the slide, and neither it nor a neighbour moved since: it would not move.
    settled: bool,
}

/// The edge parts a bend may slide on.
#[derive(Clone, Copy)]
enum On {
    /// Those of a site (all the edges of a vertex).
    Site(u32),
    /// One part.
    Part(u32),
}

impl Bend {
    fn parts<'g>(&'g self, graph: &'g SiteGraph) -> &'g [u32] {
        match &self.on {
            On::Site(s) => &graph.sites[*s as usize].parts,
            On::Part(p) => std::slice::from_ref(p),
        }
    }
}

/// The path start → sites of `chain` → goal, pulled taut (see the module doc, step 3).
///
/// The bends first slide without tests (each stays on a free edge part, outside its own
/// obstacle, and the path round convex obstacles stays free almost always); the slid path is
/// then tested once, and only when some point or segment of it is blocked is the slide done
/// again testing every move.
fn taut(
    scene: &Scene,
    cache: &SearchCache,
    graph: &SiteGraph,
    start: &Point3,
    goal: &Point3,
    chain: &[u32],
    stats: &mut SearchStats<'_>,
) -> Vec<Point3> {
    let bends: Vec<Bend> = chain
        .iter()
        .map(|&s| Bend {
            pos: graph.sites[s as usize].pos,
            on: On::Site(s),
            settled: false,
        })
        .collect();
    let mut free = |a: &Point3, b: Option<&Point3>| {
        stats.checks += 1;
        match b {
            None => cache.obstacle_containing(scene, a).is_none(),
            Some(b) => !cache.segment_collides(scene, a, b),
        }
    };
    let mut slid = bends.clone();
    slide(scene, graph, start, goal, &mut slid, &mut |_, _| true);
    let blocked = slid.iter().any(|b| !free(&b.pos, None))
        || std::iter::once(start)
            .chain(slid.iter().map(|b| &b.pos))
            .zip(slid.iter().map(|b| &b.pos).chain(std::iter::once(goal)))
            .any(|(a, b)| !free(a, Some(b)));
    if blocked {
        slid = bends;
        slide(scene, graph, start, goal, &mut slid, &mut |q, ends| {
            free(q, None) && ends.iter().all(|e| free(e, Some(q)))
        });
    }
    let mut points = Vec::with_capacity(slid.len() + 2);
    points.push(*start);
    points.extend(slid.iter().map(|b| b.pos));
    points.push(*goal);
    let (points, checks) = shortcut_by(&points, |a, b| cache.segment_collides(scene, a, b));
    stats.checks += checks;
    points
}

/// Slides every bend along its edge parts to the point minimising the length through its
/// neighbours, sweeping until nothing moves; a move is made only when `allowed(q, [prev,
/// next])`. A bend's move is a function of its place and its neighbours', so a sweep passes
/// over the bends that are [`Bend::settled`] (the same path as looking at them again, for
/// fewer tests: late sweeps move one or two bends of many).
fn slide(
    scene: &Scene,
    graph: &SiteGraph,
    start: &Point3,
    goal: &Point3,
    bends: &mut [Bend],
    allowed: &mut dyn FnMut(&Point3, [&Point3; 2]) -> bool,
) {
    let through = |q: &Point3, prev: &Point3, next: &Point3| (q - prev).norm() + (next - q).norm();
    // The minimisers on the bend's parts, shortest first (length through the unpushed point,
    // part); pushed off the surface only when tried.
    let mut places: Vec<(f64, u32, Point3)> = Vec::new();
    for _ in 0..SLIDE_SWEEPS {
        let mut moved = false;
        for i in 0..bends.len() {
            if bends[i].settled {
                continue;
            }
            bends[i].settled = true;
            let prev = if i == 0 { *start } else { bends[i - 1].pos };
            let next = bends.get(i + 1).map_or(*goal, |b| b.pos);
            let old = through(&bends[i].pos, &prev, &next);
            let enough = old - SLIDE_MIN_GAIN * (1.0 + old);
            places.clear();
            places.extend(bends[i].parts(graph).iter().filter_map(|&p| {
                let part = &graph.parts[p as usize];
                let on = closest_on_edge(&part.a, &part.b, &prev, &next);
                let len = through(&on, &prev, &next);
                (len < enough).then_some((len, p, on))
            }));
            places.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, p, on) in &places {
                let part = &graph.parts[p as usize];
                let poly = &scene.obstacles()[part.obstacle].inflated;
                // Along the part it is on, the bend goes past the minimiser (neighbours that
                // move towards each other creep there in many small steps), if that still
                // gains enough; else to the minimiser.
                let past = match bends[i].on {
                    On::Part(cur) if cur == p => {
                        let e = part.b - part.a;
                        let t_of = |x: &Point3| (x - part.a).dot(&e) / e.norm_squared();
                        let t0 = t_of(&bends[i].pos);
                        let t = t0 + SLIDE_OVER * (t_of(&on) - t0);
                        let past = if t <= 0.0 {
                            part.a
                        } else if t >= 1.0 {
                            part.b
                        } else {
                            part.a + e * t
                        };
                        let q = push_out(poly, &past);
                        (through(&q, &prev, &next) < enough && allowed(&q, [&prev, &next]))
                            .then_some((past, q))
                    }
                    _ => None,
                };
                let (on, q) = match past {
                    Some(pq) => pq,
                    None => {
                        let q = push_out(poly, &on);
                        if through(&q, &prev, &next) >= enough || !allowed(&q, [&prev, &next]) {
                            continue;
                        }
                        (on, q)
                    }
                };
                // At a vertex the bend may go on along the vertex's other edges.
                let end = if on == part.a {
                    part.ends[0]
                } else if on == part.b {
                    part.ends[1]
                } else {
                    NO_SITE
                };
                bends[i] = Bend {
                    pos: q,
                    on: if end == NO_SITE {
                        On::Part(p)
                    } else {
                        On::Site(end)
                    },
                    settled: false,
                };
                for j in [i.wrapping_sub(1), i + 1] {
                    if let Some(b) = bends.get_mut(j) {
                        b.settled = false;
                    }
                }
                moved = true;
                break;
            }
        }
        if !moved {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::test_support::{assert_free_path, budget, random_boxes, table3, TABLE1};
    use crate::search::{improved_astar, path_length, SearchSettings};

    /// The slide (with its over-relaxed moves) only ever shortens: on Table I, Table III and
    /// blocked random three-box scenes the taut path is free and no longer than the chain over
    /// the sites it came from, and shorter wherever the chain bends at a site in mid-edge.
    #[test]
    fn taut_paths_are_free_and_no_longer_than_their_chains() {
        let mut cases: Vec<(Scene, Point3, Point3)> = TABLE1
            .iter()
            .map(|e| (e.scene(), e.start(), e.goal()))
            .collect();
        cases.extend(table3().into_iter().map(|c| (c.scene, c.start, c.goal)));
        for seed in 0..60u64 {
            let scene = random_boxes(3, 8.0, seed);
            let (s, g) = (Point3::new(-2.0, 4.0, 4.0), Point3::new(10.0, 4.0, 4.0));
            if !scene.contains_point(&s)
                && !scene.contains_point(&g)
                && scene.segment_collides(&s, &g)
            {
                cases.push((scene, s, g));
            }
        }
        let mut shorter = 0;
        for (k, (scene, s, g)) in cases.iter().enumerate() {
            let cache = scene.search_cache();
            let graph = cache.site_graph(scene).unwrap();
            let b = budget();
            let mut stats = SearchStats::start(&b);
            let mut scratch = Scratch::default();
            let chain = find_chain(scene, cache, graph, s, g, &mut stats, &mut scratch).unwrap();
            let over_sites: Vec<Point3> = std::iter::once(*s)
                .chain(chain.iter().map(|&v| graph.sites[v as usize].pos))
                .chain(std::iter::once(*g))
                .collect();
            let points = taut(scene, cache, graph, s, g, &chain, &mut stats);
            assert_free_path(scene, &points, s, g);
            let (len, chain_len) = (path_length(&points), path_length(&over_sites));
            assert!(
                len <= chain_len * (1.0 + 1e-12),
                "case {k}: {len} > {chain_len}"
            );
            shorter += usize::from(len < chain_len * (1.0 - 1e-6));
        }
        assert!(2 * shorter > cases.len(), "{shorter} of {}", cases.len());
    }

    /// The scratch carries nothing from one query to the next: queries on other scenes in
    /// between, and the stamp wrapping round, leave a query's result as it was.
    #[test]
    fn queries_do_not_see_each_others_state() {
        let settings = SearchSettings::default();
        let cases: Vec<(Scene, Point3, Point3)> = TABLE1
            .iter()
            .map(|e| (e.scene(), e.start(), e.goal()))
            .collect();
        let run = |(scene, s, g): &(Scene, Point3, Point3)| {
            improved_astar(scene, s, g, &settings, &budget()).unwrap()
        };
        let first: Vec<SearchResult> = cases.iter().map(run).collect();
        for stamp in [u32::MAX - 2, u32::MAX] {
            SCRATCH.with(|s| s.borrow_mut().stamp = stamp);
            for (case, r) in cases.iter().zip(&first).rev() {
                let again = run(case);
                assert_eq!(again.points, r.points);
                assert_eq!(again.nodes_expanded, r.nodes_expanded);
                assert_eq!(again.nodes_generated, r.nodes_generated);
            }
        }
    }
}
