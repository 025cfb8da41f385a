//! The paper's traditional A* (§2.1, the baseline of Tables II and V): a 26-connected lattice
//! anchored at the start with spacing `step`, Euclidean edge costs and heuristic.
//!
//! A lattice node is free when it is outside every inflated obstacle (Eq. 3), a move when its
//! segment misses every inflated obstacle (exact clipping test, so a diagonal cannot clip a
//! corner). The search ends when a popped node is within `goal_tolerance` of the goal and the
//! segment to the goal is free; the goal is then appended. The lattice is bounded by the box
//! spanned by the start, the goal and the inflated obstacles, padded by [`PAD_STEPS`] steps, so
//! an enclosed goal ends in `NoPath` after a finite search. Ties on `f` break on `h`, then on
//! insertion order, so the result is deterministic.
//!
//! Nodes are found through a flat array indexed by lattice cell (zero-allocated, so the OS
//! maps only the pages a search touches); only a lattice too large for that falls back to a
//! hash map. (That took Table I's search times down by 10-30%; env4 still costs about 3x
//! env3 per expansion, a cause not in the cell lookup.)

use std::collections::{BinaryHeap, HashMap};

use super::result::{check_inputs, SearchResult, SearchSettings, SearchStats, SearchStatus};
use super::util::{FastHash, OpenEntry};
use crate::budget::Budget;
use crate::error::CoreResult;
use crate::geometry::Scene;
use crate::math::{Point3, Vector3};

/// Free lattice layers kept around the start, goal and obstacles.
pub const PAD_STEPS: i64 = 3;
/// Lattices up to this many cells get the flat index (4 bytes a cell, 256 MiB of address
/// space at most, touched only where the search goes).
const FLAT_MAX_CELLS: u64 = 1 << 26;

/// Lattice cell → node id: a flat array over the bounded lattice, or a hash map when the
/// lattice is too large for one.
enum CellIndex {
    /// `node id + 1` per cell, 0 for a cell not seen yet.
    Flat {
        ids: Vec<u32>,
        imin: [i64; 3],
        dims: [u64; 3],
    },
    Sparse(HashMap<[i64; 3], u32, FastHash>),
}

impl CellIndex {
    fn new(imin: [i64; 3], imax: [i64; 3]) -> Self {
        let dims: [u64; 3] = std::array::from_fn(|k| (imax[k] - imin[k] + 1) as u64);
        let cells = dims[0]
            .checked_mul(dims[1])
            .and_then(|c| c.checked_mul(dims[2]));
        match cells {
            Some(n) if n <= FLAT_MAX_CELLS => CellIndex::Flat {
                ids: vec![0; n as usize],
                imin,
                dims,
            },
            _ => CellIndex::Sparse(HashMap::default()),
        }
    }

    /// Offset of an in-bounds cell in the flat array.
    fn offset(c: &[i64; 3], imin: &[i64; 3], dims: &[u64; 3]) -> usize {
        let r: [u64; 3] = std::array::from_fn(|k| (c[k] - imin[k]) as u64);
        ((r[2] * dims[1] + r[1]) * dims[0] + r[0]) as usize
    }

    /// The node at an in-bounds cell, if seen.
    fn get(&self, c: &[i64; 3]) -> Option<u32> {
        match self {
            CellIndex::Flat { ids, imin, dims } => ids[Self::offset(c, imin, dims)].checked_sub(1),
            CellIndex::Sparse(map) => map.get(c).copied(),
        }
    }

    fn insert(&mut self, c: [i64; 3], id: u32) {
        match self {
            CellIndex::Flat { ids, imin, dims } => ids[Self::offset(&c, imin, dims)] = id + 1,
            CellIndex::Sparse(map) => {
                map.insert(c, id);
            }
        }
    }
}

#[derive(Clone, Copy)]
struct Node {
    coord: [i64; 3],
    g: f64,
    parent: u32,
    free: bool,
    closed: bool,
}

/// The traditional A* on a 26-connected lattice (see the module doc), within `budget`
/// (node limit on expansions, deadline, cancel flag).
///
/// Errors only for invalid input (non-finite points, bad settings); every planning outcome is a
/// [`SearchStatus`] in the result.
pub fn grid_astar(
    scene: &Scene,
    start: &Point3,
    goal: &Point3,
    settings: &SearchSettings,
    budget: &Budget,
) -> CoreResult<SearchResult> {
    check_inputs(start, goal, settings)?;
    let mut stats = SearchStats::start(budget);
    stats.checks += 2;
    if scene.contains_point(start) {
        return Ok(SearchResult::failure(
            SearchStatus::StartInCollision,
            &stats,
        ));
    }
    if scene.contains_point(goal) {
        return Ok(SearchResult::failure(SearchStatus::GoalInCollision, &stats));
    }
    let step = settings.step;
    let tol = settings.goal_tolerance;

    // Lattice index bounds.
    let (mut lo, mut hi) = (start.inf(goal), start.sup(goal));
    if let Some((a, b)) = scene.inflated_bounds() {
        lo = lo.inf(&a);
        hi = hi.sup(&b);
    }
    let to_index = |v: f64, round: fn(f64) -> f64| -> i64 {
        // Clamped so absurd extents cannot overflow; such a lattice hits max_nodes anyway.
        round(v / step).clamp(-1e15, 1e15) as i64
    };
    let imin: [i64; 3] =
        std::array::from_fn(|k| to_index(lo[k] - start[k], f64::floor) - PAD_STEPS);
    let imax: [i64; 3] = std::array::from_fn(|k| to_index(hi[k] - start[k], f64::ceil) + PAD_STEPS);
    let position = |c: &[i64; 3]| -> Point3 {
        start + Vector3::new(c[0] as f64, c[1] as f64, c[2] as f64) * step
    };

    let offsets: Vec<([i64; 3], f64)> = (-1..=1)
        .flat_map(|a| (-1..=1).flat_map(move |b| (-1..=1).map(move |c| [a, b, c])))
        .filter(|o| *o != [0, 0, 0])
        .map(|o| {
            let n2 = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) as f64;
            (o, n2.sqrt() * step)
        })
        .collect();

    let mut nodes: Vec<Node> = vec![Node {
        coord: [0, 0, 0],
        g: 0.0,
        parent: u32::MAX,
        free: true,
        closed: false,
    }];
    let mut index = CellIndex::new(imin, imax);
    index.insert([0, 0, 0], 0);
    let mut open = BinaryHeap::new();
    let h0 = (goal - start).norm();
    open.push(OpenEntry::new(h0, h0, 0, 0));
    stats.generated = 1;

    while let Some(entry) = open.pop() {
        let id = entry.id as usize;
        if nodes[id].closed {
            continue;
        }
        if let Some(status) = stats.limit_reached() {
            return Ok(SearchResult::failure(status, &stats));
        }
        nodes[id].closed = true;
        stats.expanded += 1;
        let here = position(&nodes[id].coord);
        if (goal - here).norm() <= tol {
            let sees_goal = here == *goal || {
                stats.checks += 1;
                !scene.segment_collides(&here, goal)
            };
            if sees_goal {
                let mut points = vec![*goal];
                if here != *goal {
                    points.push(here);
                }
                let mut k = nodes[id].parent;
                while k != u32::MAX {
                    points.push(position(&nodes[k as usize].coord));
                    k = nodes[k as usize].parent;
                }
                points.reverse();
                return Ok(SearchResult::success(points, &stats));
            }
        }
        let (coord, g) = (nodes[id].coord, nodes[id].g);
        for (off, cost) in &offsets {
            let c = [coord[0] + off[0], coord[1] + off[1], coord[2] + off[2]];
            if (0..3).any(|k| c[k] < imin[k] || c[k] > imax[k]) {
                continue;
            }
            let g_new = g + cost;
            let nid = match index.get(&c) {
                Some(nid) => {
                    let n = &nodes[nid as usize];
                    if !n.free || n.closed || g_new >= n.g {
                        continue;
                    }
                    nid
                }
                None => {
                    let nid = nodes.len() as u32;
                    stats.checks += 1;
                    let free = !scene.contains_point(&position(&c));
                    nodes.push(Node {
                        coord: c,
                        g: f64::INFINITY,
                        parent: u32::MAX,
                        free,
                        closed: false,
                    });
                    index.insert(c, nid);
                    if !free {
                        continue;
                    }
                    nid
                }
            };
            let there = position(&c);
            stats.checks += 1;
            if scene.segment_collides(&here, &there) {
                continue;
            }
            let n = &mut nodes[nid as usize];
            n.g = g_new;
            n.parent = id as u32;
            let h = (goal - there).norm();
            open.push(OpenEntry::new(g_new + h, h, stats.generated as u64, nid));
            stats.generated += 1;
        }
    }
    Ok(SearchResult::failure(SearchStatus::NoPath, &stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flat index and the hash-map fallback answer alike, corners of the lattice included.
    #[test]
    fn flat_and_sparse_cell_index_agree() {
        let (imin, imax) = ([-3, 0, 2], [4, 5, 9]);
        let mut flat = CellIndex::new(imin, imax);
        assert!(matches!(flat, CellIndex::Flat { .. }));
        let mut sparse = CellIndex::Sparse(HashMap::default());
        let cells = [
            [-3, 0, 2],
            [4, 5, 9],
            [0, 0, 2],
            [4, 0, 2],
            [-3, 5, 9],
            [1, 2, 3],
        ];
        for (id, c) in cells.iter().enumerate() {
            assert_eq!(flat.get(c), None);
            flat.insert(*c, id as u32);
            sparse.insert(*c, id as u32);
        }
        for (id, c) in cells.iter().enumerate() {
            assert_eq!(flat.get(c), Some(id as u32), "{c:?}");
            assert_eq!(sparse.get(c), Some(id as u32), "{c:?}");
        }
        assert_eq!(flat.get(&[2, 2, 2]), None);
        // Too many cells for the flat array: the fallback.
        let huge = CellIndex::new([0; 3], [1 << 20; 3]);
        assert!(matches!(huge, CellIndex::Sparse(_)));
    }
}
