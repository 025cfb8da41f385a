//! What the improved A* keeps per scene, built on the scene's first search and shared
//! read-only by every later one (on any thread): the inflated obstacles' bounds as flat arrays
//! (a slab test per box, no tree walk, for the small scenes of the paper), and the answers to
//! the segment tests between key nodes.
//!
//! Key nodes are fixed points of the scene once the step is: Eq. 5's minimiser is snapped to a
//! multiple of `KEY_NODE_SNAP · step` along its edge and pushed off the surface, and the clip
//! points sit where an edge enters another obstacle. So whether the segment between two key
//! nodes is free, and which obstacle the move from one to another hits first, do not depend on
//! the query; a later query that meets the same key nodes reads the answer instead of clipping
//! the segment again. Segments with a query's own start or goal are never stored (they would
//! only fill the table). The answers are pure functions of the two positions, so a search
//! reads the same values with or without the table: its result is the same bit for bit on a
//! first and a cached query and on any thread.

use std::collections::HashMap;
use std::fmt;
use std::sync::{OnceLock, RwLock};

use super::site_graph::SiteGraph;
use super::util::FastHash;
use crate::geometry::{segment_polyhedron_interval, Scene, SegmentHit, SegmentSlab};
use crate::math::Point3;

/// Up to this many obstacles the segment tests scan the flat bounds; above, the scene's BVH.
const FLAT_SCAN_MAX: usize = 64;
/// Up to this many obstacles the stored answers are not used: a lookup (a lock and a hash of
/// two positions) costs as much as testing a segment against so few boxes (Table I's scenes
/// of 1-4 boxes were 5-15% slower with it).
const REMEMBER_MIN_OBSTACLES: usize = 9;
/// The tables stop growing at this many entries each (a few MB), so a long-lived scene that
/// serves many steps or queries stays bounded; past it, queries test what is not stored.
const MAX_ENTRIES: usize = 1 << 18;

/// The exact bits of two positions, a table key.
pub(crate) type PairKey = [u64; 6];

/// The key of the segment `p → q` (directed: `p`'s bits first).
#[must_use]
pub(crate) fn directed_key(p: &Point3, q: &Point3) -> PairKey {
    [
        p.x.to_bits(),
        p.y.to_bits(),
        p.z.to_bits(),
        q.x.to_bits(),
        q.y.to_bits(),
        q.z.to_bits(),
    ]
}

/// The key of the segment between `p` and `q`, whichever way round.
#[must_use]
pub(crate) fn undirected_key(p: &Point3, q: &Point3) -> PairKey {
    let (a, b) = (directed_key(p, q), directed_key(q, p));
    a.min(b)
}

/// The per-scene search cache (see the module doc).
pub struct SearchCache {
    /// Per inflated obstacle, its bounds `[lo; 3]`, `[hi; 3]`; empty above [`FLAT_SCAN_MAX`].
    lo: Vec<[f64; 3]>,
    hi: Vec<[f64; 3]>,
    /// Whether answers between key nodes are stored and read (scenes of at least
    /// [`REMEMBER_MIN_OBSTACLES`]).
    remembers: bool,
    /// Between key nodes: is the segment free (undirected key)?
    free: RwLock<HashMap<PairKey, bool, FastHash>>,
    /// From one key node to another: the first obstacle entered, `u32::MAX` when none
    /// (directed key).
    first_hit: RwLock<HashMap<PairKey, u32, FastHash>>,
    /// The scene's site graph (rust/search/site_graph.rs), built on the first query that
    /// wants it; `None` inside for scenes too large for one.
    sites: OnceLock<Option<SiteGraph>>,
}

impl fmt::Debug for SearchCache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let len = |m: &RwLock<HashMap<PairKey, _, FastHash>>| m.read().map_or(0, |m| m.len());
        f.debug_struct("SearchCache")
            .field("flat_bounds", &self.lo.len())
            .field("free_entries", &len(&self.free))
            .finish_non_exhaustive()
    }
}

/// A value meaning "free" in the first-hit table.
const NO_HIT: u32 = u32::MAX;

impl SearchCache {
    fn build(scene: &Scene) -> Self {
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        if scene.len() <= FLAT_SCAN_MAX {
            for o in scene.obstacles() {
                let (a, b) = o.inflated.aabb();
                lo.push([a.x, a.y, a.z]);
                hi.push([b.x, b.y, b.z]);
            }
        }
        Self {
            lo,
            hi,
            remembers: scene.len() >= REMEMBER_MIN_OBSTACLES,
            free: RwLock::default(),
            first_hit: RwLock::default(),
            sites: OnceLock::new(),
        }
    }

    fn flat(&self, scene: &Scene) -> bool {
        !scene.is_empty() && self.lo.len() == scene.len()
    }

    /// [`Scene::obstacle_containing`], the lowest index when several hold `x`.
    #[must_use]
    pub(crate) fn obstacle_containing(&self, scene: &Scene, x: &Point3) -> Option<usize> {
        if !self.flat(scene) {
            return scene.obstacle_containing(x);
        }
        (0..self.lo.len()).find(|&i| {
            let (lo, hi) = (&self.lo[i], &self.hi[i]);
            (0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
                && scene.obstacles()[i].inflated.contains_point(x)
        })
    }

    /// [`Scene::segment_collides`]: the exact clip, only for the boxes the segment meets.
    #[must_use]
    pub(crate) fn segment_collides(&self, scene: &Scene, p0: &Point3, p1: &Point3) -> bool {
        if !self.flat(scene) {
            return scene.segment_collides(p0, p1);
        }
        let slab = SegmentSlab::new(p0, p1);
        (0..self.lo.len()).any(|i| {
            slab.meets(&self.lo[i], &self.hi[i])
                && segment_polyhedron_interval(p0, p1, &scene.obstacles()[i].inflated).is_some()
        })
    }

    /// [`Scene::first_segment_hit`]; on equal entry parameters the lower index.
    #[must_use]
    pub(crate) fn first_segment_hit(
        &self,
        scene: &Scene,
        p0: &Point3,
        p1: &Point3,
    ) -> Option<SegmentHit> {
        if !self.flat(scene) {
            return scene.first_segment_hit(p0, p1);
        }
        let slab = SegmentSlab::new(p0, p1);
        let mut best: Option<SegmentHit> = None;
        for i in 0..self.lo.len() {
            if !slab.meets(&self.lo[i], &self.hi[i]) {
                continue;
            }
            if let Some((t_in, _)) =
                segment_polyhedron_interval(p0, p1, &scene.obstacles()[i].inflated)
            {
                if best.is_none_or(|b| t_in < b.t_enter) {
                    best = Some(SegmentHit {
                        obstacle: i,
                        t_enter: t_in,
                    });
                }
            }
        }
        best
    }

    /// The scene's site graph, built now if no query has before; `None` for scenes too large.
    pub(crate) fn site_graph(&self, scene: &Scene) -> Option<&SiteGraph> {
        self.sites
            .get_or_init(|| SiteGraph::build(scene, self))
            .as_ref()
    }

    /// Whether this scene stores answers between key nodes at all (else the search tests
    /// every segment itself).
    #[must_use]
    pub(crate) fn remembers(&self) -> bool {
        self.remembers
    }

    /// The stored answer for the segment between two key nodes, if any.
    #[must_use]
    pub(crate) fn known_free(&self, key: &PairKey) -> Option<bool> {
        self.free.read().ok()?.get(key).copied()
    }

    /// The stored first obstacle on a move between two key nodes: `Some(None)` for a free
    /// move, `None` when not stored.
    #[must_use]
    pub(crate) fn known_first_hit(&self, key: &PairKey) -> Option<Option<usize>> {
        let v = *self.first_hit.read().ok()?.get(key)?;
        Some((v != NO_HIT).then_some(v as usize))
    }

    /// Stores a query's new answers (one write lock per query, not per test).
    pub(crate) fn remember(
        &self,
        free: &[(PairKey, bool)],
        first_hit: &[(PairKey, Option<usize>)],
    ) {
        if !free.is_empty() {
            if let Ok(mut m) = self.free.write() {
                for (k, v) in free {
                    if m.len() >= MAX_ENTRIES {
                        break;
                    }
                    m.insert(*k, *v);
                }
            }
        }
        if !first_hit.is_empty() {
            if let Ok(mut m) = self.first_hit.write() {
                for (k, v) in first_hit {
                    if m.len() >= MAX_ENTRIES {
                        break;
                    }
                    m.insert(*k, v.map_or(NO_HIT, |i| i as u32));
                }
            }
        }
    }

    /// Entries stored (segment tests, first-hit moves): for tests and benches.
    #[must_use]
    pub fn entries(&self) -> (usize, usize) {
        (
            self.free.read().map_or(0, |m| m.len()),
            self.first_hit.read().map_or(0, |m| m.len()),
        )
    }
}

/// The scene's slot for its [`SearchCache`]: empty until the first search, then fixed. A
/// cloned scene starts with an empty slot (it rebuilds its own on its first search).
#[derive(Default)]
pub struct SearchCacheSlot(OnceLock<SearchCache>);

impl SearchCacheSlot {
    /// The cache of `scene` (whose slot this is), built on first use.
    pub(crate) fn get_or_build(&self, scene: &Scene) -> &SearchCache {
        self.0.get_or_init(|| SearchCache::build(scene))
    }
}

impl Clone for SearchCacheSlot {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl fmt::Debug for SearchCacheSlot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.get() {
            Some(c) => c.fmt(f),
            None => f.write_str("SearchCache(unbuilt)"),
        }
    }
}
