//! The improved A* over the scene's site graph (rust/search/site_graph.rs): the key nodes of
//! §2.3, computed once per scene, searched per query.
//!
//! # A query
//! 1. *Goal visible* from the start: the straight segment is the path.
//! 2. A* from the start over the sites (`g + h`, Euclidean `h`, so the first chain to the goal
//!    is the shortest over the sites). The start and the goal are linked to the sites lazily,
//!    in A* order: every site tangent to the start is on the open list with its straight
//!    distance, untested, and its segment is tested when it comes off; a site expanded tests
//!    its segment to the goal (which then costs the least on the list). So a query tests the
//!    segments of the sites it reaches, not of all.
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

use std::collections::BinaryHeap;

use super::astar_key_nodes::{closest_on_edge, push_out};
use super::result::{SearchResult, SearchStats, SearchStatus};
use super::scene_cache::SearchCache;
use super::shortcut::shortcut_by;
use super::site_graph::{SiteGraph, NO_SITE};
use super::util::OpenEntry;
use crate::geometry::Scene;
use crate::math::Point3;

/// Sweeps of the bends' slide.
const SLIDE_SWEEPS: usize = 32;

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
    let sites = &graph.sites;
    let n = sites.len();
    let h: Vec<f64> = sites.iter().map(|s| (goal - s.pos).norm()).collect();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![NO_SITE; n];
    let mut closed = vec![false; n];
    // Ids below `n` are sites reached over links, `n + v` site `v` straight from the start.
    let mut entries: Vec<OpenEntry> = Vec::with_capacity(n);
    for (v, s) in sites.iter().enumerate() {
        if s.tangent_to(start) {
            let gs = (s.pos - start).norm();
            entries.push(OpenEntry::new(gs + h[v], h[v], v as u64, (n + v) as u32));
        }
    }
    stats.generated += entries.len();
    let mut seq = n as u64;
    let mut open = BinaryHeap::from(entries);
    let mut last = NO_SITE;
    while let Some(e) = open.pop() {
        let v = e.id as usize % n;
        if closed[v] {
            continue;
        }
        if e.id as usize >= n {
            stats.checks += 1;
            if cache.segment_collides(scene, start, &sites[v].pos) {
                continue;
            }
            let gs = (sites[v].pos - start).norm();
            if gs < g[v] {
                g[v] = gs;
                parent[v] = NO_SITE;
            }
        } else if e.f > g[v] + h[v] {
            continue; // stale
        }
        // Expand `v`: its `g` is final (it has the smallest `g + h` on the list).
        if let Some(status) = stats.limit_reached() {
            return SearchResult::failure(status, stats);
        }
        closed[v] = true;
        stats.expanded += 1;
        // The goal straight from `v` costs `g + h` of `v`, the least on the list: when that
        // segment is free no chain is shorter.
        if sites[v].tangent_to(goal) {
            stats.checks += 1;
            if !cache.segment_collides(scene, &sites[v].pos, goal) {
                last = v as u32;
                break;
            }
        }
        for link in graph.links(scene, cache, v as u32) {
            let w = link.to as usize;
            let gw = g[v] + link.len;
            if closed[w] || gw >= g[w] {
                continue;
            }
            g[w] = gw;
            parent[w] = v as u32;
            open.push(OpenEntry::new(gw + h[w], h[w], seq, w as u32));
            seq += 1;
            stats.generated += 1;
        }
    }
    if last == NO_SITE {
        return SearchResult::failure(SearchStatus::NoPath, stats);
    }
    let mut chain = Vec::new();
    let mut k = last;
    while k != NO_SITE {
        chain.push(k);
        k = parent[k as usize];
    }
    chain.reverse();
    let points = taut(scene, cache, graph, start, goal, &chain, stats);
    SearchResult::success(points, stats)
}

/// A bend of the path: where it is and the edge parts it may slide on.
#[derive(Clone)]
struct Bend {
    pos: Point3,
    parts: Vec<u32>,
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
            parts: graph.sites[s as usize].parts.clone(),
        })
        .collect();
    let mut free = |a: &Point3, b: Option<&Point3>| {
        stats.checks += 1;
        match b {
            None => cache.obstacle_containing(scene, a).is_none(),
            Some(b) => !cache.segment_collides(scene, a, b),
        }
    };
    let mut slid = slide(scene, graph, start, goal, bends.clone(), &mut |_, _| true);
    let blocked = slid.iter().any(|b| !free(&b.pos, None))
        || std::iter::once(start)
            .chain(slid.iter().map(|b| &b.pos))
            .zip(slid.iter().map(|b| &b.pos).chain(std::iter::once(goal)))
            .any(|(a, b)| !free(a, Some(b)));
    if blocked {
        slid = slide(scene, graph, start, goal, bends, &mut |q, ends| {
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
/// next])`.
fn slide(
    scene: &Scene,
    graph: &SiteGraph,
    start: &Point3,
    goal: &Point3,
    mut bends: Vec<Bend>,
    allowed: &mut dyn FnMut(&Point3, [&Point3; 2]) -> bool,
) -> Vec<Bend> {
    for _ in 0..SLIDE_SWEEPS {
        let mut moved = false;
        for i in 0..bends.len() {
            let prev = if i == 0 { *start } else { bends[i - 1].pos };
            let next = bends.get(i + 1).map_or(*goal, |b| b.pos);
            let cur = bends[i].pos;
            let old = (cur - prev).norm() + (next - cur).norm();
            // The places on the bend's parts that shorten the path, best first; the first
            // allowed is taken.
            let mut places: Vec<(f64, Point3, u32, Option<usize>)> = bends[i]
                .parts
                .iter()
                .map(|&p| {
                    let part = &graph.parts[p as usize];
                    let on = closest_on_edge(&part.a, &part.b, &prev, &next);
                    let q = push_out(&scene.obstacles()[part.obstacle].inflated, &on);
                    let end = if on == part.a {
                        Some(0)
                    } else if on == part.b {
                        Some(1)
                    } else {
                        None
                    };
                    ((q - prev).norm() + (next - q).norm(), q, p, end)
                })
                .filter(|c| c.0 < old - 1e-12 * (1.0 + old))
                .collect();
            places.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
            let Some((_, q, p, end)) = places
                .into_iter()
                .find(|(_, q, _, _)| allowed(q, [&prev, &next]))
            else {
                continue;
            };
            let part = &graph.parts[p as usize];
            // At a vertex the bend may go on along the vertex's other edges.
            bends[i].parts = match end.map(|k| part.ends[k]) {
                Some(s) if s != NO_SITE => graph.sites[s as usize].parts.clone(),
                _ => vec![p],
            };
            bends[i].pos = q;
            moved = true;
        }
        if !moved {
            break;
        }
    }
    bends
}
