//! A bounding-volume tree over a closed mesh's triangles for the mesh queries: oriented
//! boxes on each node's principal axes with a sphere about each box's centre ([`Obb`]), one
//! triangle per leaf, the triangles stored by value in leaf order.
//!
//! The query descends two trees together *nearest first* (of a node pair's two child pairs
//! the nearer is searched first, so a near triangle pair is found early and the nearest
//! distance so far prunes the rest), in passes at growing thresholds, each resuming from
//! the pairs the last left beyond its threshold. Each node pair is bounded by
//! [`Obb::gap_to_placed`], the other tree's node placed in this one's frame once a query;
//! each leaf pair is measured by the closed-form triangle distance.
//! parry's `leaf_pairs` visits pairs in tree order and measured triangles with GJK: a folded
//! UR5 forearm against its wrist_2 cost 1.18 ms a query that way, 0.20 ms with this tree on
//! axis-aligned boxes, half that on oriented ones (criterion
//! `ur5_robotiq/mesh_pair_forearm_wrist2_folded`, AMD EPYC host: 219 and 300 µs against 118
//! and 151 µs alternating with main under load; 2 945 node pairs and 697 triangle pairs a
//! query to 1 064 and 117; placing each node once and resuming the passes took it from
//! 89-94 to 67-69 µs alternating with main). The obstacle query descends one tree against a convex solid's
//! face planes ([`MeshBvh::nearest_to`]).

use super::obb::Obb;
use super::triangle_distance::{dot, triangle_distance, P3};
use crate::math::Isometry3;

/// Growing thresholds (m; the last is the cap): a pass at `t` sees every triangle pair nearer
/// than `t`, so once one is found the minimum is exact; a small first threshold keeps the
/// descent narrow before any triangle distance is known.
const STAGES_M: [f64; 3] = [0.004, 0.016, f64::INFINITY];

/// A node: the box and sphere holding its triangles. A leaf holds triangles
/// `first..first + count`, an inner node (`count == 0`) has its children at `first` and
/// `first + 1`.
#[derive(Debug, Clone, Copy)]
struct Node {
    bound: Obb,
    first: u32,
    count: u32,
}

/// The triangle pair (indices in each tree's leaf order) nearest at the last query of two
/// meshes: measured first at the next query, its distance bounds the descent from the start
/// (the nearest pair moves little between the nearby states a motion check or a tree step
/// asks about) and skips the passes below it. The result does not depend on it.
pub(crate) type Witness = Option<(u32, u32)>;

/// How two meshes' surfaces stand, up to a cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Nearest {
    /// Two triangles within `touch_m` of each other.
    Touching,
    /// No triangle pair nearer than this (m): the nearest pair's distance, or the cap.
    Apart(f64),
}

/// The tree of one mesh (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct MeshBvh {
    nodes: Vec<Node>,
    triangles: Vec<[P3; 3]>,
    /// Each leaf triangle's index in the mesh it was built from.
    source: Vec<u32>,
}

impl MeshBvh {
    /// The tree of the triangles `triangles` (indices into `vertices`, all valid): median
    /// splits on the longest axis of the triangles' centroids.
    #[must_use]
    pub(crate) fn new(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Self {
        let tris: Vec<[P3; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| vertices[i as usize]))
            .collect();
        let centroid =
            |t: &[P3; 3]| -> P3 { std::array::from_fn(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0) };
        let mut order: Vec<(P3, usize)> = tris
            .iter()
            .enumerate()
            .map(|(i, t)| (centroid(t), i))
            .collect();
        let mut nodes = vec![leaf_node(&tris, &order, 0)];
        if !order.is_empty() {
            split(&tris, &mut order, 0, &mut nodes, 0);
        }
        let triangles = order.iter().map(|&(_, i)| tris[i]).collect();
        let source = order
            .iter()
            .map(|&(_, i)| u32::try_from(i).unwrap_or(u32::MAX))
            .collect();
        Self {
            nodes,
            triangles,
            source,
        }
    }

    /// The least of `measure` over the triangles of the tree whose nodes `node_gap` (a
    /// lower bound of a node's distance to the other solid) does not put beyond the least
    /// so far: nearest child first, each triangle measured as `measure(source index, its
    /// vertices, least so far)` (which may answer anything at or above that least for a
    /// triangle it can bound beyond it). `Touching` at the first at or below `touch_m`;
    /// `Apart` of the first below `stop_below_m` (a yes/no question needs no nearer one).
    pub(crate) fn nearest_to(
        &self,
        node_gap: impl Fn(&Obb) -> f64,
        mut measure: impl FnMut(u32, &[P3; 3], f64) -> f64,
        touch_m: f64,
        stop_below_m: f64,
    ) -> Nearest {
        let mut best = f64::INFINITY;
        if self.triangles.is_empty() {
            return Nearest::Apart(best);
        }
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, node_gap(&self.nodes[0].bound)));
        while let Some((i, g)) = stack.pop() {
            if g >= best {
                continue;
            }
            let node = &self.nodes[i as usize];
            if node.count > 0 {
                let t = node.first as usize;
                let d = measure(self.source[t], &self.triangles[t], best);
                if d <= touch_m {
                    return Nearest::Touching;
                }
                best = best.min(d);
                if best < stop_below_m {
                    break;
                }
                continue;
            }
            let (c1, c2) = (node.first, node.first + 1);
            let g1 = node_gap(&self.nodes[c1 as usize].bound);
            let g2 = node_gap(&self.nodes[c2 as usize].bound);
            let ((n1, h1), (n2, h2)) = if g1 <= g2 {
                ((c1, g1), (c2, g2))
            } else {
                ((c2, g2), (c1, g1))
            };
            if h2 < best {
                stack.push((n2, h2));
            }
            if h1 < best {
                stack.push((n1, h1));
            }
        }
        Nearest::Apart(best)
    }

    /// The nearest triangle pair of `self` and `other` (whose frame is `a_from_b` in this
    /// one's) below `cap_m` (≥ 0): `Touching` when two triangles come within `touch_m`,
    /// else `Apart(min(nearest distance, cap_m))`. `witness` is measured first and left
    /// holding the nearest pair found ([`Witness`]).
    #[must_use]
    pub(crate) fn nearest(
        &self,
        other: &MeshBvh,
        a_from_b: &Isometry3,
        cap_m: f64,
        touch_m: f64,
        witness: &mut Witness,
    ) -> Nearest {
        if self.triangles.is_empty() || other.triangles.is_empty() {
            return Nearest::Apart(cap_m);
        }
        let m = a_from_b.rotation.to_rotation_matrix();
        let m = m.matrix();
        let rot: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        let tr = a_from_b.translation.vector;
        let tr = [tr.x, tr.y, tr.z];
        let to_a = |p: &P3| -> P3 { std::array::from_fn(|r| dot(&rot[r], p) + tr[r]) };
        let mut placed = Placed::new(&other.nodes, rot, tr);
        let mut best = cap_m;
        let pair = |i: u32, j: u32| {
            let t = other.triangles[j as usize].map(|p| to_a(&p));
            triangle_distance(&self.triangles[i as usize], &t)
        };
        if let Some((i, j)) = *witness {
            if (i as usize) < self.triangles.len() && (j as usize) < other.triangles.len() {
                let d = pair(i, j);
                if d <= touch_m {
                    return Nearest::Touching;
                }
                best = best.min(d);
            }
        }
        let known = best < cap_m;
        let mut stack: Vec<(u32, u32, f64)> = Vec::with_capacity(64);
        // The pairs a pass left beyond its threshold yet within the nearest so far: the next
        // pass starts from them, not from the root (the pairs within the threshold are done).
        let root = self.nodes[0].bound.gap_to_placed(placed.get(0), best);
        let mut deferred: Vec<(u32, u32, f64)> = vec![(0, 0, root)];
        for stage in STAGES_M {
            let limit = stage.min(cap_m);
            if known && limit < best {
                // A pass below a known pair's distance finds nothing the next one does not.
                continue;
            }
            let mut bound = limit.min(best);
            // Farthest first onto the stack: the nearest is searched first.
            deferred.sort_unstable_by(|x, y| {
                y.2.total_cmp(&x.2).then(y.0.cmp(&x.0)).then(y.1.cmp(&x.1))
            });
            stack.clear();
            deferred.retain(|&p| {
                if p.2 <= bound {
                    stack.push(p);
                    false
                } else {
                    p.2 <= best
                }
            });
            while let Some((i, j, g)) = stack.pop() {
                // Pairs queued before the bound shrank are pruned here.
                if g > bound {
                    continue;
                }
                let (na, nb) = (&self.nodes[i as usize], &other.nodes[j as usize]);
                if na.count > 0 && nb.count > 0 {
                    // Leaf pair: one triangle each, the node bounds being theirs.
                    let d = pair(na.first, nb.first);
                    if d <= touch_m {
                        *witness = Some((na.first, nb.first));
                        return Nearest::Touching;
                    }
                    if d < best {
                        best = d;
                        *witness = Some((na.first, nb.first));
                    }
                    bound = limit.min(best);
                    continue;
                }
                // Split the inner node with the larger sphere (the only inner one, if one is a leaf).
                let split_a = nb.count > 0 || (na.count == 0 && na.bound.radius >= nb.bound.radius);
                let (c1, c2) = if split_a {
                    ((na.first, j), (na.first + 1, j))
                } else {
                    ((i, nb.first), (i, nb.first + 1))
                };
                let g1 = self.nodes[c1.0 as usize]
                    .bound
                    .gap_to_placed(placed.get(c1.1), bound);
                let g2 = self.nodes[c2.0 as usize]
                    .bound
                    .gap_to_placed(placed.get(c2.1), bound);
                // The nearer pair goes on top: searched first.
                let ((n1, h1), (n2, h2)) = if g1 <= g2 {
                    ((c1, g1), (c2, g2))
                } else {
                    ((c2, g2), (c1, g1))
                };
                for (n, h) in [(n2, h2), (n1, h1)] {
                    if h <= bound {
                        stack.push((n.0, n.1, h));
                    } else if h <= best {
                        deferred.push((n.0, n.1, h));
                    }
                }
            }
            if best <= limit || limit >= cap_m {
                break;
            }
        }
        Nearest::Apart(best)
    }
}

/// The other tree's node bounds placed in this tree's frame as the descent first meets
/// them: a node is in many pairs (each of its pairs with this tree's nodes down a branch),
/// and turning its box was most of a pair's bound.
struct Placed<'a> {
    nodes: &'a [Node],
    rot: [[f64; 3]; 3],
    tr: P3,
    /// Each node's index in `placed`, `u32::MAX` until placed.
    slot: Vec<u32>,
    placed: Vec<Obb>,
}

impl<'a> Placed<'a> {
    fn new(nodes: &'a [Node], rot: [[f64; 3]; 3], tr: P3) -> Self {
        Self {
            nodes,
            rot,
            tr,
            slot: vec![u32::MAX; nodes.len()],
            placed: Vec::with_capacity(256),
        }
    }

    /// Node `j`'s bound in this tree's frame.
    #[inline]
    fn get(&mut self, j: u32) -> &Obb {
        let s = self.slot[j as usize];
        if s != u32::MAX {
            return &self.placed[s as usize];
        }
        let s = self.placed.len();
        self.slot[j as usize] = u32::try_from(s).unwrap_or(u32::MAX);
        self.placed
            .push(self.nodes[j as usize].bound.placed(&self.rot, &self.tr));
        &self.placed[s]
    }
}

/// Splits node `at`, which holds the triangles of `order` (its range of the leaf order from
/// `start`), until each leaf holds one triangle.
fn split(
    tris: &[[P3; 3]],
    order: &mut [(P3, usize)],
    start: usize,
    nodes: &mut Vec<Node>,
    at: usize,
) {
    if order.len() <= 1 {
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (c, _) in order.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(0);
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |x, y| {
        x.0[axis].total_cmp(&y.0[axis]).then(x.1.cmp(&y.1))
    });
    let first = nodes.len();
    let (left, right) = order.split_at_mut(mid);
    nodes.push(leaf_node(tris, left, start));
    nodes.push(leaf_node(tris, right, start + mid));
    nodes[at].first = u32::try_from(first).unwrap_or(u32::MAX);
    nodes[at].count = 0;
    split(tris, left, start, nodes, first);
    split(tris, right, start + mid, nodes, first + 1);
}

/// The node bounding the triangles of `order` as a leaf starting at triangle `start`.
fn leaf_node(tris: &[[P3; 3]], order: &[(P3, usize)], start: usize) -> Node {
    let points: Vec<P3> = order.iter().flat_map(|&(_, i)| tris[i]).collect();
    let bound = if points.is_empty() {
        Obb::fit(&[[0.0; 3]])
    } else {
        Obb::fit(&points)
    };
    Node {
        bound,
        first: u32::try_from(start).unwrap_or(u32::MAX),
        count: u32::try_from(order.len()).unwrap_or(u32::MAX),
    }
}
