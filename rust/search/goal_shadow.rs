//! A lower bound on the distance to the goal behind an obstacle: the improved A*'s heuristic
//! where the straight line runs into a wall (rust/search/astar_sites.rs).
//!
//! The *shadow* of a convex obstacle `W` seen from the goal `g` is the set of points `p` whose
//! segment to `g` passes through `W`. A path from a point `v` in the shadow to `g` that stays
//! out of `W` leaves the shadow through its side: at a point `p` on a ray from `g` that grazes
//! `W` at a point `q` of its silhouette (seen from `g`), `p` beyond `q`. So the path is at
//! least `|v - p| + |p - q| + |q - g| ≥ |v - q| + |q - g|`, and
//!
//! ```text
//! h_W(v) = min over q on W's silhouette edges of |v - q| + |q - g|   (v in the shadow)
//!        = |v - g|                                                    (v outside it)
//! ```
//!
//! is a lower bound on every free path from `v` to `g`. It is also consistent (`h_W(u) ≤
//! |u - w| + h_W(w)` for a free segment `u w`: from inside the shadow to outside, the segment
//! crosses its side; inside, `h_W(w)`'s silhouette point serves `u` too by the triangle
//! inequality), so the maximum over several obstacles is one too, and A* with it still finds
//! the shortest chain first. On one edge the minimum is Eq. 5's (the key node's) point
//! (`closest_on_edge` in rust/search/astar_key_nodes.rs): with the edge unfolded into the
//! plane, the straight line from `v` to `g` ([`Edge::around`]).

use crate::geometry::{segment_polyhedron_interval, ConvexPolyhedron, Scene};
use crate::math::{Point3, Vector3};

/// A face passes through the goal when the goal is this close to its plane (relative to the
/// coordinates' magnitude).
const SILHOUETTE_TOL: f64 = 1e-9;
/// [`GoalShadows::hides`] a point only this far inside a shadow (relative to the coordinates'
/// magnitude; the half-spaces have unit normals), so that the segment test it stands for
/// would find the segment blocked too.
const HIDDEN_MARGIN: f64 = 1e-6;
/// The bound is lowered by this fraction of itself, far above the rounding of the two
/// distances it sums, so that it stays below every path length.
const ROUNDING_MARGIN: f64 = 1e-12;

/// The shadows of some obstacles seen from one goal, ready for many points (see the module doc).
#[derive(Debug, Default)]
pub(crate) struct GoalShadows {
    goal: Point3,
    walls: Vec<Wall>,
    edges: Vec<Edge>,
    /// Half-spaces `n · p < c` whose intersection is a wall's shadow.
    sides: Vec<(Vector3, f64)>,
    /// The walls ranked by their bound at the start (kept for its allocation).
    ranked: Vec<(f64, Wall)>,
}

/// An obstacle casting a shadow: its index, its silhouette edges' range in `edges`, and the
/// range in `sides` of the half-spaces whose intersection is its shadow (empty where the
/// silhouette has border edges: then the segment to the goal is clipped instead).
#[derive(Debug, Clone, Copy)]
struct Wall {
    obstacle: usize,
    edges: (usize, usize),
    sides: (usize, usize),
}

/// A silhouette edge `a b` with what the goal's way round it needs, worked out once.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: Point3,
    b: Point3,
    /// Unit direction `a → b` and length.
    u: Vector3,
    len: f64,
    /// The goal along the edge's line (from `a`) and away from it.
    goal_along: f64,
    goal_off: f64,
    /// `|a - g|`, `|b - g|`.
    goal_a: f64,
    goal_b: f64,
}

impl Edge {
    fn new(edge: &CasterEdge, goal: &Point3) -> Self {
        let CasterEdge { a, b, u, len, .. } = *edge;
        let w = goal - a;
        Self {
            a,
            b,
            u,
            len,
            goal_along: w.dot(&u),
            goal_off: w.cross(&u).norm(),
            goal_a: w.norm(),
            goal_b: (goal - b).norm(),
        }
    }

    /// The shortest way from `v` to the goal through a point of the edge: the two distances'
    /// sum is convex along the edge, least where the edge unfolded into the plane meets the
    /// straight line (or at the nearer end when that is off the edge).
    fn around(&self, v: &Point3) -> f64 {
        let w = v - self.a;
        let along = w.dot(&self.u);
        let off = w.cross(&self.u).norm();
        let sum_off = off + self.goal_off;
        let t = if sum_off <= 1e-300 {
            along
        } else {
            along + (self.goal_along - along) * (off / sum_off)
        };
        if t <= 0.0 {
            w.norm() + self.goal_a
        } else if t >= self.len {
            (v - self.b).norm() + self.goal_b
        } else {
            let d = self.goal_along - along;
            (sum_off * sum_off + d * d).sqrt() // not `hypot`: libm's is many times slower
        }
    }
}

impl GoalShadows {
    /// The shadows seen from `goal` of at most `keep` of the obstacles `walls` of `scene`:
    /// those whose bound at `start` is largest (the ties to the lower index), for the query
    /// from `start`. Replaces any before; the allocations are kept.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        casters: &Casters,
        start: &Point3,
        goal: &Point3,
        walls: impl Iterator<Item = usize>,
        keep: usize,
    ) {
        self.add_walls(scene, casters, goal, walls, true);
        if self.walls.len() > keep {
            let mut ranked = std::mem::take(&mut self.ranked);
            ranked.clear();
            ranked.extend(
                self.walls
                    .iter()
                    .map(|w| (self.wall_bound(scene, w, start).unwrap_or(0.0), *w)),
            );
            ranked.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.obstacle.cmp(&y.1.obstacle)));
            self.walls.clear();
            self.walls.extend(ranked.iter().take(keep).map(|&(_, w)| w));
            self.ranked = ranked;
        }
    }

    /// The shadows seen from `eye` of the obstacles `walls`, for [`Self::hides`] only (no
    /// bounds).
    pub fn prepare_hiding(
        &mut self,
        scene: &Scene,
        casters: &Casters,
        eye: &Point3,
        walls: impl Iterator<Item = usize>,
    ) {
        self.add_walls(scene, casters, eye, walls, false);
    }

    fn add_walls(
        &mut self,
        scene: &Scene,
        casters: &Casters,
        eye: &Point3,
        walls: impl Iterator<Item = usize>,
        bounds: bool,
    ) {
        self.goal = *eye;
        self.walls.clear();
        self.edges.clear();
        self.sides.clear();
        for i in walls {
            let (edges, sides) = (self.edges.len(), self.sides.len());
            let poly = &scene.obstacles()[i].inflated;
            let out = bounds.then_some(&mut self.edges);
            if !silhouette(poly, &casters.edges[i], eye, out, &mut self.sides) {
                self.sides.truncate(sides);
            }
            self.walls.push(Wall {
                obstacle: i,
                edges: (edges, self.edges.len()),
                sides: (sides, self.sides.len()),
            });
        }
    }

    /// True when `v` is inside some obstacle's shadow by [`HIDDEN_MARGIN`]: its segment to the
    /// point the shadows are seen from surely runs through that obstacle.
    #[must_use]
    pub fn hides(&self, v: &Point3) -> bool {
        let margin = HIDDEN_MARGIN * (1.0 + v.coords.amax());
        self.walls.iter().any(|w| {
            let sides = &self.sides[w.sides.0..w.sides.1];
            !sides.is_empty() && sides.iter().all(|(n, c)| n.dot(&v.coords) < *c - margin)
        })
    }

    /// The largest `h_W(v)` over the obstacles (module doc), at least `|v - g|`.
    #[must_use]
    pub fn bound(&self, scene: &Scene, v: &Point3) -> f64 {
        let straight = (v - self.goal).norm();
        self.walls
            .iter()
            .filter_map(|w| self.wall_bound(scene, w, v))
            .fold(straight, f64::max)
    }

    /// `h_W(v)` of one obstacle, `None` outside its shadow.
    fn wall_bound(&self, scene: &Scene, wall: &Wall, v: &Point3) -> Option<f64> {
        let sides = &self.sides[wall.sides.0..wall.sides.1];
        if sides.is_empty() {
            let poly = &scene.obstacles()[wall.obstacle].inflated;
            segment_polyhedron_interval(v, &self.goal, poly)?;
        } else if !sides.iter().all(|(n, c)| n.dot(&v.coords) < *c) {
            return None;
        }
        let around = self.edges[wall.edges.0..wall.edges.1]
            .iter()
            .map(|e| e.around(v))
            .fold(f64::INFINITY, f64::min);
        Some(around * (1.0 - ROUNDING_MARGIN))
    }
}

/// Where an edge does not join exactly two faces.
const NO_FACE: u32 = u32::MAX;

/// An obstacle's edge, its unit direction and length, and the two faces it joins.
#[derive(Debug, Clone, Copy)]
struct CasterEdge {
    a: Point3,
    b: Point3,
    u: Vector3,
    len: f64,
    faces: [u32; 2],
}

/// Per obstacle of a scene, its edges and the faces they join, worked out once per scene:
/// the silhouette seen from a point is then the edges between a face that faces the point
/// and one that does not.
#[derive(Debug, Default)]
pub(crate) struct Casters {
    edges: Vec<Vec<CasterEdge>>,
}

impl Casters {
    pub fn new(scene: &Scene) -> Self {
        let edges = scene
            .obstacles()
            .iter()
            .map(|o| {
                let poly = &o.inflated;
                let verts = poly.vertices();
                poly.edges()
                    .iter()
                    .map(|&[i, j]| {
                        let (a, b) = (verts[i as usize], verts[j as usize]);
                        let mut joined = (0..poly.planes().len()).filter(|&f| {
                            let fv = poly.face_vertices(f);
                            fv.contains(&i) && fv.contains(&j)
                        });
                        let faces = match (joined.next(), joined.next(), joined.next()) {
                            (Some(f), Some(g), None) => [f as u32, g as u32],
                            _ => [NO_FACE; 2],
                        };
                        let len = (b - a).norm();
                        let u = if len > 0.0 {
                            (b - a) / len
                        } else {
                            Vector3::zeros()
                        };
                        CasterEdge {
                            a,
                            b,
                            u,
                            len,
                            faces,
                        }
                    })
                    .collect()
            })
            .collect();
        Self { edges }
    }
}

/// Pushes the edges of `poly` on its silhouette seen from `eye` (outside it): those joining
/// a face that faces `eye` and one that does not. Faces through `eye` (to within a
/// tolerance) count both ways, an edge of more or fewer than two faces is always taken, and a
/// polyhedron of more than 64 faces gives all its edges: extra edges can only lower the
/// bound. Pushes to `sides` the half-spaces whose intersection is the shadow: inside the
/// cone from `eye` over the silhouette (a plane through `eye` and each edge) and behind every
/// face facing `eye` (a ray from `eye` through the cone enters `poly` through those faces).
/// Returns whether those are the shadow: false when some edge was taken only to be safe.
fn silhouette(
    poly: &ConvexPolyhedron,
    edges: &[CasterEdge],
    eye: &Point3,
    mut out: Option<&mut Vec<Edge>>,
    sides: &mut Vec<(Vector3, f64)>,
) -> bool {
    let planes = poly.planes();
    let tol = SILHOUETTE_TOL * (1.0 + eye.coords.amax());
    let (mut facing, mut border) = (0_u64, 0_u64);
    if planes.len() <= 64 {
        for (f, pl) in planes.iter().enumerate() {
            let d = pl.signed_distance(eye);
            facing |= u64::from(d > tol) << f;
            border |= u64::from(d.abs() <= tol) << f;
        }
    } else {
        border = u64::MAX;
    }
    let mut exact = border == 0;
    let verts = poly.vertices();
    let inside =
        verts.iter().fold(Vector3::zeros(), |c, p| c + p.coords) / verts.len() as f64 - eye.coords;
    for e in edges {
        let taken = match e.faces {
            [f, g] if f != NO_FACE => {
                let bit = |m: u64, f: u32| (m >> f) & 1 == 1;
                bit(border, f) || bit(border, g) || bit(facing, f) != bit(facing, g)
            }
            _ => {
                exact = false;
                true
            }
        };
        if taken {
            if let Some(out) = out.as_mut() {
                out.push(Edge::new(e, eye));
            }
            let n = (e.a - eye).cross(&(e.b - eye));
            let n_len = n.norm();
            if n_len <= 1e-300 {
                exact = false;
                continue;
            }
            let n = if n.dot(&inside) > 0.0 { -n } else { n } / n_len;
            sides.push((n, n.dot(&eye.coords)));
        }
    }
    for (f, pl) in planes.iter().enumerate() {
        if (facing >> f) & 1 == 1 {
            sides.push((pl.normal, pl.offset));
        }
    }
    exact
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::test_support::{aa_box, random_boxes, random_point, visibility_reference};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A box's silhouette seen from off a face's centre is that face's four edges; from off
    /// a corner, off all three coordinates, six edges.
    #[test]
    fn a_boxs_silhouette_has_four_or_six_edges() {
        let scene = Scene::new(vec![aa_box([0.0, 0.0, 0.0], [2.0, 2.0, 2.0])], 0.0).unwrap();
        let (cube, casters) = (&scene.obstacles()[0].inflated, Casters::new(&scene));
        assert!(casters.edges[0].iter().all(|e| e.faces[0] != NO_FACE));
        // (exact, silhouette edges, shadow sides) seen from `goal`.
        let seen_from = |goal: [f64; 3]| {
            let (mut out, mut sides) = (Vec::new(), Vec::new());
            let goal = Point3::new(goal[0], goal[1], goal[2]);
            let exact = silhouette(cube, &casters.edges[0], &goal, Some(&mut out), &mut sides);
            (exact, out, sides)
        };
        let (exact, out, sides) = seen_from([0.0, 0.0, 5.0]);
        assert!(exact);
        assert_eq!(sides.len(), 5);
        assert_eq!(out.len(), 4);
        assert!(out.iter().all(|e| e.a.z == 1.0 && e.b.z == 1.0));
        let (exact, out, _) = seen_from([4.0, 5.0, 6.0]);
        assert!(exact);
        assert_eq!(out.len(), 6);
        // In a face's plane: the four edges of that (border) face.
        let (exact, out, _) = seen_from([0.5, 0.5, 1.0]);
        assert!(!exact);
        assert_eq!(out.len(), 4);
        assert!(out.iter().all(|e| e.a.z == 1.0 && e.b.z == 1.0));
    }

    /// A point is in a box's shadow by the half-spaces exactly when its segment to the goal
    /// passes through the box.
    #[test]
    fn the_shadow_is_where_the_segment_to_the_goal_is_blocked() {
        let scene = Scene::new(vec![aa_box([1.0, 2.0, 3.0], [3.0, 1.0, 2.0])], 0.0).unwrap();
        let (poly, casters) = (&scene.obstacles()[0].inflated, Casters::new(&scene));
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut p = || random_point(&mut rng, -6.0..8.0);
        let (mut blocked, mut tried, mut hidden) = (0, 0, 0);
        for _ in 0..40 {
            let eye = p();
            if poly.contains_point(&eye) {
                continue;
            }
            let (mut edges, mut sides) = (Vec::new(), Vec::new());
            assert!(silhouette(
                poly,
                &casters.edges[0],
                &eye,
                Some(&mut edges),
                &mut sides
            ));
            let mut shadows = GoalShadows::default();
            shadows.prepare_hiding(&scene, &casters, &eye, 0..1);
            for _ in 0..200 {
                let v = p();
                if poly.contains_point(&v) {
                    continue;
                }
                let by_sides = sides.iter().all(|(n, c)| n.dot(&v.coords) < *c);
                let by_clip = segment_polyhedron_interval(&v, &eye, poly).is_some();
                assert_eq!(by_sides, by_clip, "eye {eye:?} v {v:?}");
                assert!(!shadows.hides(&v) || by_clip, "eye {eye:?} v {v:?}");
                hidden += usize::from(shadows.hides(&v));
                blocked += usize::from(by_clip);
                tried += 1;
            }
        }
        assert!(
            blocked > 100 && tried - blocked > 100,
            "{blocked} of {tried}"
        );
        assert!(hidden * 10 > blocked * 9, "{hidden} of {blocked}");
    }

    /// An edge's way round is the least of the two distances' sum over dense samples of the
    /// edge (to the sampling's resolution), never above it.
    #[test]
    fn the_way_round_an_edge_matches_dense_sampling() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut p = || random_point(&mut rng, -5.0..5.0);
        for _ in 0..500 {
            let (a, b, v, g) = (p(), p(), p(), p());
            let len = (b - a).norm();
            let caster = CasterEdge {
                a,
                b,
                u: (b - a) / len,
                len,
                faces: [NO_FACE; 2],
            };
            let edge = Edge::new(&caster, &g);
            let sampled = (0..=4000)
                .map(|k| {
                    let q = a + (b - a) * (f64::from(k) / 4000.0);
                    (q - v).norm() + (g - q).norm()
                })
                .fold(f64::INFINITY, f64::min);
            let got = edge.around(&v);
            assert!(got <= sampled + 1e-12, "{got} > {sampled}");
            assert!(got >= sampled - 1e-5, "{got} < {sampled}");
        }
    }

    /// Behind a wall the bound is the way to the goal through the nearest point of the edges
    /// facing the goal, below the way round; beside it, the straight distance.
    #[test]
    fn behind_a_wall_the_bound_is_the_way_round() {
        let scene = Scene::new(vec![aa_box([0.0, 0.0, 0.0], [10.0, 1.0, 4.0])], 0.0).unwrap();
        let goal = Point3::new(0.0, 3.0, 0.0);
        let mut shadows = GoalShadows::default();
        shadows.prepare(&scene, &Casters::new(&scene), &goal, &goal, 0..1, 1);
        let v = Point3::new(0.0, -3.0, 0.0);
        // Through (0, 0.5, ±2) on the goal's face; the way round crosses the top (z = 2).
        let expect = (3.5_f64.powi(2) + 4.0).sqrt() + (2.5_f64.powi(2) + 4.0).sqrt();
        let round = 2.0 * (2.5_f64.powi(2) + 4.0).sqrt() + 1.0;
        let got = shadows.bound(&scene, &v);
        assert!(got <= expect && got > expect - 1e-9, "{got} vs {expect}");
        assert!(got < round && got > (v - goal).norm() + 1.0);
        let beside = Point3::new(0.0, 3.0, 8.0);
        assert_eq!(shadows.bound(&scene, &beside), (beside - goal).norm());
    }

    /// On random scenes the bound never exceeds the shortest free path (the visibility-graph
    /// reference) from random points to the goal, and often beats the straight distance.
    #[test]
    fn the_bound_is_below_the_shortest_path() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (mut tight, mut tried) = (0, 0);
        for seed in 0..12u64 {
            let scene = random_boxes(4, 8.0, seed);
            let goal = Point3::new(10.0, 4.0, 4.0);
            if scene.contains_point(&goal) {
                continue;
            }
            let mut shadows = GoalShadows::default();
            shadows.prepare(
                &scene,
                &Casters::new(&scene),
                &goal,
                &goal,
                0..scene.len(),
                scene.len(),
            );
            for _ in 0..6 {
                let v = Point3::new(
                    rng.gen_range(-3.0..0.0),
                    rng.gen_range(0.0..8.0),
                    rng.gen_range(0.0..8.0),
                );
                if scene.contains_point(&v) {
                    continue;
                }
                let bound = shadows.bound(&scene, &v);
                let shortest = visibility_reference(&scene, &v, &goal, 24);
                assert!(bound <= shortest, "seed {seed}: {bound} > {shortest}");
                tried += 1;
                tight += usize::from(bound > (v - goal).norm() * (1.0 + 1e-6));
            }
        }
        assert!(tried >= 40 && 4 * tight > tried, "{tight} of {tried}");
    }
}
