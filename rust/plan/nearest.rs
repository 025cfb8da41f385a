//! Nearest-neighbour search over an RRT tree's joint vectors: a bucketed k-d tree with
//! incremental inserts, whose answers are the linear scan's bit for bit.
//!
//! Every sample of RRT-Connect asks for the nearest live node; a linear scan makes a search of
//! `n` nodes cost `O(n²)` (100 000 nodes took ~27 s on an infeasible AUBO query), so the node
//! limit could not be reached inside any sensible time limit. Here a query visits only the
//! buckets whose boxes can hold a nearer node: in six dimensions, with samples often far from
//! the tree, that is still many (benches/nearest.rs: 14 µs at 10 000 nodes, 48 µs at 100 000,
//! against the scan's 67 and 780 µs).
//!
//! Same answers as [`scan`], not just as good ones (the planner is deterministic bit for bit):
//! distances are computed by one formula ([`dist2`]), a cell is pruned only when its lower
//! bound is *strictly* greater than the best distance so far (so equal distances are all
//! seen), and equal distances go to the lowest index, as the scan's first strict minimum does.
//! The bound is exact in floating point too: a cell's bound sums, joint by joint in the same
//! order, squares of differences no larger in magnitude than those of any point in it, and
//! rounding is monotonic, so no point's computed distance is below its cell's bound.
//!
//! Own code rather than a crate: `kiddo` (the k-d tree crate most used) breaks ties by the
//! order it happens to visit buckets, not by index, and its mutable tree panics when more
//! points than a bucket holds share one coordinate on a split axis (kiddo issue #475) — an IK
//! chain with a fixed wrist joint does. Cut (dead) nodes stay in the buckets and are skipped:
//! cuts are rare (one per tree edge that fails the fine check where the trees meet).

use crate::kinematics::{JointVector, DOF};

/// Points a bucket holds before it splits (a bucket of equal points never splits).
const BUCKET: usize = 16;

/// Squared Euclidean distance in joint space, summed over the joints in order: the one
/// formula of the tree and the scan.
#[inline]
#[must_use]
pub fn dist2(q: &JointVector, x: &JointVector) -> f64 {
    (0..DOF).map(|k| (q[k] - x[k]) * (q[k] - x[k])).sum()
}

/// The index of the nearest live point of `points` to `x` by a linear scan (lowest index on
/// ties; 0 when none is live or no distance compares): the oracle [`KdTree::nearest`] agrees
/// with.
#[must_use]
pub fn scan(points: &[JointVector], alive: &[bool], x: &JointVector) -> usize {
    let mut best = 0;
    let mut bd = f64::INFINITY;
    for (i, q) in points.iter().enumerate() {
        if !alive[i] {
            continue;
        }
        let d = dist2(q, x);
        if d < bd {
            bd = d;
            best = i;
        }
    }
    best
}

/// A cell of the tree: the bounding box of the points under it, and either the points or
/// the split.
#[derive(Debug, Clone)]
struct Node {
    lo: JointVector,
    hi: JointVector,
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// Indices into the points.
    Leaf(Vec<usize>),
    /// Points with `q[axis] < value` below, the others above.
    Split {
        axis: usize,
        value: f64,
        below: usize,
        above: usize,
    },
}

impl Node {
    fn leaf(points: &[JointVector], ids: Vec<usize>) -> Self {
        let mut node = Self {
            lo: [f64::INFINITY; DOF],
            hi: [f64::NEG_INFINITY; DOF],
            kind: Kind::Leaf(Vec::new()),
        };
        for &i in &ids {
            node.grow(&points[i]);
        }
        node.kind = Kind::Leaf(ids);
        node
    }

    fn grow(&mut self, p: &JointVector) {
        for ((lo, hi), &v) in self.lo.iter_mut().zip(&mut self.hi).zip(p) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    /// A lower bound of [`dist2`] from `x` to every point in the box: the squared gaps to
    /// the box, joint by joint in `dist2`'s order. Exact in floating point: a point's
    /// difference on each joint is at least the box's in magnitude, rounding is monotonic,
    /// so no point's computed distance is below the computed bound. `+inf` for an empty box.
    fn bound(&self, x: &JointVector) -> f64 {
        (0..DOF)
            .map(|k| {
                if x[k] < self.lo[k] {
                    (self.lo[k] - x[k]) * (self.lo[k] - x[k])
                } else if x[k] > self.hi[k] {
                    (self.hi[k] - x[k]) * (self.hi[k] - x[k])
                } else {
                    0.0
                }
            })
            .sum()
    }
}

/// A k-d tree over indices into a slice of joint vectors the caller owns and only appends to
/// (the RRT tree's nodes), so the vectors are stored once.
#[derive(Debug, Clone)]
pub struct KdTree {
    nodes: Vec<Node>,
}

impl Default for KdTree {
    fn default() -> Self {
        Self::new()
    }
}

impl KdTree {
    /// An empty tree.
    #[must_use]
    pub fn new() -> Self {
        Self {
            nodes: vec![Node::leaf(&[], Vec::new())],
        }
    }

    /// Adds point `i` of `points` (the same slice every call, grown by appending).
    ///
    /// # Panics
    /// When `i` is out of `points`' range.
    pub fn insert(&mut self, points: &[JointVector], i: usize) {
        let p = &points[i];
        let mut n = 0;
        loop {
            let node = &mut self.nodes[n];
            node.grow(p);
            match &mut node.kind {
                &mut Kind::Split {
                    axis,
                    value,
                    below,
                    above,
                } => n = if p[axis] < value { below } else { above },
                Kind::Leaf(ids) => {
                    ids.push(i);
                    if ids.len() > BUCKET {
                        self.split(points, n);
                    }
                    return;
                }
            }
        }
    }

    /// Splits leaf `n` at the median of its widest joint; a leaf whose points are all equal
    /// (or that no value divides) stays whole.
    fn split(&mut self, points: &[JointVector], n: usize) {
        let node = &self.nodes[n];
        let Kind::Leaf(ids) = &node.kind else {
            return;
        };
        let (axis, widest) = (0..DOF)
            .map(|k| (k, node.hi[k] - node.lo[k]))
            .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
        if widest <= 0.0 {
            return;
        }
        let mut values: Vec<f64> = ids.iter().map(|&i| points[i][axis]).collect();
        values.sort_by(f64::total_cmp);
        let median = values[values.len() / 2];
        // Many points at the smallest value: split just above it instead.
        let value = if median > values[0] {
            median
        } else {
            match values.iter().find(|&&v| v > values[0]) {
                Some(&v) => v,
                None => return,
            }
        };
        let (below, above): (Vec<usize>, Vec<usize>) =
            ids.iter().partition(|&&i| points[i][axis] < value);
        if below.is_empty() || above.is_empty() {
            return;
        }
        let first = self.nodes.len();
        self.nodes.push(Node::leaf(points, below));
        self.nodes.push(Node::leaf(points, above));
        self.nodes[n].kind = Kind::Split {
            axis,
            value,
            below: first,
            above: first + 1,
        };
    }

    /// The index of the nearest point to `x` among those inserted that are `alive`: exactly
    /// [`scan`]'s answer over the inserted points. A cell is skipped only when its bound is
    /// strictly above the best distance, so every tie is seen.
    ///
    /// # Panics
    /// When an inserted index is out of `points`' or `alive`'s range.
    #[must_use]
    pub fn nearest(&self, points: &[JointVector], alive: &[bool], x: &JointVector) -> usize {
        let mut best = 0;
        let mut bd = f64::INFINITY;
        // Cells to visit, with their bounds; the nearer child is visited first.
        let mut stack: Vec<(usize, f64)> = Vec::with_capacity(64);
        stack.push((0, self.nodes[0].bound(x)));
        while let Some((n, b)) = stack.pop() {
            if b > bd {
                continue;
            }
            match &self.nodes[n].kind {
                Kind::Leaf(ids) => {
                    for &i in ids {
                        if !alive[i] {
                            continue;
                        }
                        let d = dist2(&points[i], x);
                        if d < bd || (d == bd && i < best) {
                            bd = d;
                            best = i;
                        }
                    }
                }
                &Kind::Split { below, above, .. } => {
                    let (bb, ba) = (self.nodes[below].bound(x), self.nodes[above].bound(x));
                    let (near, far) = if ba < bb {
                        ((above, ba), (below, bb))
                    } else {
                        ((below, bb), (above, ba))
                    };
                    for c in [far, near] {
                        if c.1 <= bd {
                            stack.push(c);
                        }
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_points(rng: &mut SplitMix64, n: usize, grid: Option<f64>) -> Vec<JointVector> {
        (0..n)
            .map(|_| {
                std::array::from_fn(|_| {
                    let v = rng.next_f64() * 6.0 - 3.0;
                    grid.map_or(v, |g| (v / g).round() * g)
                })
            })
            .collect()
    }

    /// Random trees, with a fraction of their points dead, built one insert at a time and
    /// queried between inserts: every answer is the scan's.
    #[test]
    fn agrees_with_the_scan_on_random_trees_with_cuts() {
        let mut rng = SplitMix64::new(7);
        // On a coarse grid many distances tie exactly and many points share coordinates.
        for (n, grid) in [
            (300, None),
            (2000, None),
            (2000, Some(1.0)),
            (500, Some(3.0)),
        ] {
            let points = random_points(&mut rng, n, grid);
            let alive: Vec<bool> = (0..n).map(|_| rng.next_f64() > 0.2).collect();
            let mut tree = KdTree::new();
            for i in 0..n {
                tree.insert(&points, i);
                if i % 7 == 0 {
                    let x = random_points(&mut rng, 1, grid)[0];
                    let inserted = &points[..=i];
                    assert_eq!(
                        tree.nearest(inserted, &alive, &x),
                        scan(inserted, &alive, &x)
                    );
                }
            }
            for _ in 0..500 {
                let x = random_points(&mut rng, 1, grid)[0];
                assert_eq!(tree.nearest(&points, &alive, &x), scan(&points, &alive, &x));
            }
            // A query at a live point finds it or a lower-index copy of it; at a dead one, not it.
            for k in [n / 3, n / 2] {
                let at = tree.nearest(&points, &alive, &points[k]);
                if alive[k] {
                    assert!(at <= k && dist2(&points[at], &points[k]) == 0.0);
                } else {
                    assert_ne!(at, k);
                }
            }
        }
    }

    #[test]
    fn ties_go_to_the_lowest_index_and_equal_points_do_not_split() {
        // 100 copies of one point and 100 of another: a bucket of equals grows past BUCKET.
        let a = [0.0; DOF];
        let b = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let points: Vec<JointVector> = (0..200).map(|i| if i % 2 == 0 { a } else { b }).collect();
        let mut alive = vec![true; 200];
        let mut tree = KdTree::new();
        for i in 0..points.len() {
            tree.insert(&points, i);
        }
        assert_eq!(tree.nearest(&points, &alive, &a), 0);
        assert_eq!(tree.nearest(&points, &alive, &b), 1);
        // Half-way between: every point ties, the lowest index wins.
        let mid = [0.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(tree.nearest(&points, &alive, &mid), 0);
        alive[0] = false;
        alive[1] = false;
        assert_eq!(tree.nearest(&points, &alive, &mid), 2);
        assert_eq!(tree.nearest(&points, &alive, &b), 3);
    }

    #[test]
    fn an_empty_or_dead_tree_answers_index_zero_as_the_scan() {
        let tree = KdTree::new();
        assert_eq!(tree.nearest(&[], &[], &[0.0; DOF]), 0);
        let points = vec![[1.0; DOF], [2.0; DOF]];
        let mut tree = KdTree::new();
        tree.insert(&points, 0);
        tree.insert(&points, 1);
        let dead = [false, false];
        assert_eq!(tree.nearest(&points, &dead, &[2.0; DOF]), 0);
        let nan = [f64::NAN; DOF];
        let alive = [true, true];
        assert_eq!(
            tree.nearest(&points, &alive, &nan),
            scan(&points, &alive, &nan)
        );
    }
}
