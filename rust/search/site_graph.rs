//! The improved A*'s key nodes worked out once per scene: the *site graph*.
//!
//! The key nodes of §2.3 lie on the edges of the inflated obstacles' front faces, at Eq. 5's
//! minimiser or where an edge enters another obstacle. Which of them a query meets depends on
//! its start and goal, but the places they can be do not: the obstacles' vertices, the points
//! where an edge enters or leaves another obstacle (vertices of the union), and points along
//! each edge's free parts. These are the *sites*, each pushed [`KEY_NODE_PUSH`] off its
//! surface like a key node, with the free *edge part* it lies on (for the Eq. 5 slide of the
//! query's path, rust/search/astar_sites.rs).
//!
//! Two sites are *linked* when the segment between them is free and lies on the silhouette of
//! each end's obstacle seen from the other end ([`Site::tangent_to`]): a segment that would run
//! into the obstacle to reach the site is blocked, and one that would run on into it past the
//! site makes a bend that can be cut short without meeting the obstacle, so neither is part of
//! a shortest path (the reduced visibility graph of planar shortest paths, with key nodes on
//! edges for vertices). Each site's links are found the first time a query
//! expands it and kept (one [`OnceLock`] per site), so a scene pays for the sites its queries
//! reach, once, and every later query (on any thread) reads them. The links are a pure
//! function of the scene, so a query's result does not depend on which were known before.

use std::sync::OnceLock;

use super::astar_key_nodes::{push_out, KEY_NODE_PUSH};
use super::goal_shadow::Casters;
use super::scene_cache::SearchCache;
use crate::geometry::{segment_polyhedron_interval, Scene};
use crate::math::{Point3, Vector3};

/// Scenes with more obstacles than this get no site graph (the sites grow with the edges and
/// the links with their square): the key-node search serves them.
pub(crate) const MAX_OBSTACLES: usize = 48;
/// Nor do scenes whose sites would exceed this many.
const MAX_SITES: usize = 4096;
/// Sites inside a free edge part as long as its obstacle's longest edge, evenly spaced; shorter
/// parts get fewer ([`inner_sites`]; the slide of the path's bends along their parts does the
/// rest). With 2 or 3, one or two of the 98 random three-box scenes of the tests ended 1.0-1.1%
/// over the shortest path (the chain over the sites took another way round than the shortest
/// once slid); with 4, none (worst 1.0072). Spaced 1.5 or 2.5 times wider on every obstacle,
/// one or two again ended over 1%.
const INNER_SITES: usize = 4;
/// A face passes through a point when the point is this close to its plane (relative to the
/// coordinates' magnitude).
const ON_FACE_TOL: f64 = 1e-9;
/// A continuation enters a cone when it points into every face of it by more than this
/// (relative to its length): grazing segments stay linked.
const TANGENT_TOL: f64 = 1e-9;

/// Where no site is.
pub(crate) const NO_SITE: u32 = u32::MAX;

/// A free part of an inflated obstacle's edge: the stretch between two of its sites' surface
/// points outside every other obstacle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EdgePart {
    pub obstacle: usize,
    pub a: Point3,
    pub b: Point3,
    /// The sites at `a` and `b`.
    pub ends: [u32; 2],
}

/// A site (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct Site {
    pub pos: Point3,
    /// The free edge parts it lies on (three at a box's vertex, one elsewhere).
    pub parts: Vec<u32>,
    /// Outward normals of the faces through it; empty where the obstacle near it is not one
    /// convex cone (where an edge enters another obstacle), so no link is dropped there.
    cone: Vec<Vector3>,
}

impl Site {
    /// True when the line from `x` touches this site's obstacle only at the site, on its
    /// silhouette seen from `x`: some face through the site faces `x` (else the segment
    /// from `x` would run into the obstacle to reach the site) and some does not (else the
    /// segment would run on into it past the site, a bend that can be cut short). Only
    /// such segments are links, or start and goal segments.
    #[inline]
    pub fn tangent_to(&self, x: &Point3) -> bool {
        if self.cone.is_empty() {
            return true;
        }
        let d = x - self.pos;
        let tol = TANGENT_TOL * d.norm();
        let (mut facing, mut away) = (false, false);
        for n in &self.cone {
            let t = n.dot(&d);
            facing |= t > -tol;
            away |= t < tol;
        }
        facing && away
    }
}

/// A link from one site to another, with its length.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Link {
    pub to: u32,
    pub len: f64,
}

/// The sites of a scene and their links, found lazily (see the module doc).
#[derive(Debug)]
pub(crate) struct SiteGraph {
    pub sites: Vec<Site>,
    pub parts: Vec<EdgePart>,
    /// The obstacles' edges and faces for the query's shadow bounds.
    pub casters: Casters,
    links: Vec<OnceLock<Box<[Link]>>>,
}

impl SiteGraph {
    /// The site graph of `scene`, `None` for scenes too large for one.
    pub fn build(scene: &Scene, cache: &SearchCache) -> Option<Self> {
        if scene.len() > MAX_OBSTACLES || scene.is_empty() {
            return None;
        }
        // At least this many sites unless other obstacles hide some (hulls of meshes have
        // hundreds of edges): no graph, without clipping every edge first.
        let at_most: usize = scene
            .obstacles()
            .iter()
            .map(|o| o.inflated.vertices().len() + INNER_SITES * o.inflated.edges().len())
            .sum();
        if at_most > 2 * MAX_SITES {
            return None;
        }
        let mut b = Builder {
            scene,
            cache,
            sites: Vec::new(),
            parts: Vec::new(),
        };
        for i in 0..scene.len() {
            b.add_obstacle(i);
            if b.sites.len() > MAX_SITES {
                return None;
            }
        }
        let links = (0..b.sites.len()).map(|_| OnceLock::new()).collect();
        Some(Self {
            sites: b.sites,
            parts: b.parts,
            casters: Casters::new(scene),
            links,
        })
    }

    /// The links of site `u`, found now if no query has before.
    pub fn links(&self, scene: &Scene, cache: &SearchCache, u: u32) -> &[Link] {
        self.links[u as usize].get_or_init(|| self.find_links(scene, cache, u))
    }

    fn find_links(&self, scene: &Scene, cache: &SearchCache, u: u32) -> Box<[Link]> {
        let su = &self.sites[u as usize];
        let mut out = Vec::new();
        for (v, sv) in self.sites.iter().enumerate() {
            if v == u as usize {
                continue;
            }
            if !sv.tangent_to(&su.pos) || !su.tangent_to(&sv.pos) {
                continue;
            }
            if !cache.segment_collides(scene, &su.pos, &sv.pos) {
                out.push(Link {
                    to: v as u32,
                    len: (sv.pos - su.pos).norm(),
                });
            }
        }
        out.into_boxed_slice()
    }
}

/// Inner sites of a free edge part `len` long on an obstacle whose longest edge is `longest`:
/// [`INNER_SITES`] on a part as long as that edge, fewer on shorter parts in proportion (at
/// least one), so the sites are about as far apart on every part of the obstacle. The spacing
/// is what limits how far the chain over the sites can be from the path it stands for.
fn inner_sites(len: f64, longest: f64) -> usize {
    ((INNER_SITES as f64 * len / longest).ceil() as usize).clamp(1, INNER_SITES)
}

struct Builder<'a> {
    scene: &'a Scene,
    cache: &'a SearchCache,
    sites: Vec<Site>,
    parts: Vec<EdgePart>,
}

impl Builder<'_> {
    /// The sites and edge parts of obstacle `i`.
    fn add_obstacle(&mut self, i: usize) {
        let poly = &self.scene.obstacles()[i].inflated;
        let verts = poly.vertices();
        let longest = poly
            .edges()
            .iter()
            .map(|e| (verts[e[1] as usize] - verts[e[0] as usize]).norm())
            .fold(0.0_f64, f64::max);
        let vertex_sites: Vec<u32> = verts.iter().map(|p| self.add_site(i, p, true)).collect();
        for e in poly.edges() {
            let (ua, ub) = (e[0] as usize, e[1] as usize);
            let (a, b) = (verts[ua], verts[ub]);
            let len = (b - a).norm();
            if len <= f64::MIN_POSITIVE {
                continue;
            }
            let dt = KEY_NODE_PUSH / len;
            for (t0, t1) in self.free_parts(i, &a, &b) {
                // A part's end is the vertex when it starts or ends there, else a clip point
                // just outside the obstacle the edge enters.
                let (ta, tb) = (
                    if t0 > 0.0 { t0 + dt } else { 0.0 },
                    if t1 < 1.0 { t1 - dt } else { 1.0 },
                );
                if tb <= ta {
                    continue;
                }
                let end_site = |this: &mut Self, t: f64, vertex: usize| -> u32 {
                    if t == 0.0 || t == 1.0 {
                        vertex_sites[vertex]
                    } else {
                        this.add_site(i, &(a + (b - a) * t), false)
                    }
                };
                let sa = end_site(self, ta, ua);
                let sb = end_site(self, tb, ub);
                let part = self.parts.len() as u32;
                self.parts.push(EdgePart {
                    obstacle: i,
                    a: a + (b - a) * ta,
                    b: a + (b - a) * tb,
                    ends: [sa, sb],
                });
                for s in [sa, sb] {
                    if s != NO_SITE {
                        self.sites[s as usize].parts.push(part);
                    }
                }
                let inner = inner_sites((tb - ta) * len, longest);
                for k in 1..=inner {
                    let t = ta + (tb - ta) * (k as f64 / (inner + 1) as f64);
                    let s = self.add_site(i, &(a + (b - a) * t), true);
                    if s != NO_SITE {
                        self.sites[s as usize].parts.push(part);
                    }
                }
            }
        }
    }

    /// The parts of the edge `a b` of obstacle `i` outside every other obstacle, as
    /// parameter intervals.
    fn free_parts(&self, i: usize, a: &Point3, b: &Point3) -> Vec<(f64, f64)> {
        let mut inside: Vec<(f64, f64)> = self
            .scene
            .obstacles()
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .filter_map(|(_, o)| segment_polyhedron_interval(a, b, &o.inflated))
            .collect();
        inside.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let mut free = Vec::new();
        let mut t = 0.0;
        for (t_in, t_out) in inside {
            if t_in > t {
                free.push((t, t_in));
            }
            t = t.max(t_out);
        }
        if t < 1.0 {
            free.push((t, 1.0));
        }
        free
    }

    /// A site on obstacle `i` at the surface point `p` (pushed off it), or [`NO_SITE`] when
    /// that lies in another obstacle. `convex`: the obstacle near `p` is the cone of the
    /// faces through it (false at a clip point, where another obstacle is as near).
    fn add_site(&mut self, i: usize, p: &Point3, convex: bool) -> u32 {
        let poly = &self.scene.obstacles()[i].inflated;
        let pos = push_out(poly, p);
        if self.cache.obstacle_containing(self.scene, &pos).is_some() {
            return NO_SITE;
        }
        let scale = 1.0 + p.coords.amax();
        let cone = if convex {
            poly.planes()
                .iter()
                .filter(|pl| pl.signed_distance(p).abs() <= ON_FACE_TOL * scale)
                .map(|pl| pl.normal)
                .collect()
        } else {
            Vec::new()
        };
        self.sites.push(Site {
            pos,
            parts: Vec::new(),
            cone,
        });
        (self.sites.len() - 1) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every part's sites are closer together than a quarter of the obstacle's longest edge,
    /// a part never gets more sites than [`INNER_SITES`] or fewer than one, and a longer part
    /// never fewer than a shorter one.
    #[test]
    fn inner_sites_keep_the_spacing() {
        let longest = 19.0;
        let mut before = 0;
        for k in 1..=1000 {
            let len = longest * f64::from(k) / 1000.0;
            let inner = inner_sites(len, longest);
            assert!((1..=INNER_SITES).contains(&inner), "{len}: {inner}");
            assert!(inner >= before, "{len}: {inner} < {before}");
            assert!(
                len / (inner + 1) as f64 <= longest / INNER_SITES as f64,
                "{len}: {inner}"
            );
            before = inner;
        }
        assert_eq!(inner_sites(longest, longest), INNER_SITES);
        assert_eq!(inner_sites(0.01 * longest, longest), 1);
    }
}
