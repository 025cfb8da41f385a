//! The support point of a convex hull by hill climbing on its edges.
//!
//! parry's `ConvexPolyhedron` finds a support point by scanning every vertex; a mesh link's
//! hull has hundreds, and GJK asks for a support point a few dozen times per query. A linear
//! function on a convex polytope has no local maximum on its edge graph that is not global,
//! so walking to a better neighbour until none is better finds the same maximum after a few
//! steps. The walk starts from the best of the six axis-extreme vertices.

use parry3d_f64::shape::{ConvexPolyhedron, SupportMap};

use crate::math::{Point3, Vector3};

/// A hull's vertices with their edge neighbours (compressed rows), for [`SupportMap`].
#[derive(Debug, Clone)]
pub struct ClimbingHull {
    points: Vec<Point3>,
    /// Vertex `v`'s neighbours are `neighbours[first[v]..first[v + 1]]`.
    first: Vec<u32>,
    neighbours: Vec<u32>,
    /// The vertices extreme along ±x, ±y, ±z: where walks start.
    seeds: [u32; 6],
    /// False when the edge graph does not reach every vertex (never for a valid hull): the
    /// support is then the scan over every vertex.
    climbable: bool,
}

impl ClimbingHull {
    /// The edge graph of `hull`.
    #[must_use]
    pub fn of(hull: &ConvexPolyhedron) -> Self {
        let points = hull.points().to_vec();
        let n = points.len();
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); n];
        for e in hull.edges() {
            let (a, b) = (e.vertices.x, e.vertices.y);
            if (a as usize) < n && (b as usize) < n && a != b {
                lists[a as usize].push(b);
                lists[b as usize].push(a);
            }
        }
        let mut first = Vec::with_capacity(n + 1);
        let mut neighbours = Vec::new();
        first.push(0);
        for mut l in lists {
            l.sort_unstable();
            l.dedup();
            neighbours.extend(l);
            first.push(neighbours.len() as u32);
        }
        let extreme = |dir: Vector3| {
            (0..n)
                .max_by(|&i, &j| {
                    dir.dot(&points[i].coords)
                        .total_cmp(&dir.dot(&points[j].coords))
                })
                .unwrap_or(0) as u32
        };
        let seeds = [
            extreme(Vector3::x()),
            extreme(-Vector3::x()),
            extreme(Vector3::y()),
            extreme(-Vector3::y()),
            extreme(Vector3::z()),
            extreme(-Vector3::z()),
        ];
        // Every vertex reachable from the first: otherwise a walk could stop short.
        let mut seen = vec![false; n];
        let mut stack = vec![0usize];
        while let Some(v) = stack.pop() {
            if n == 0 || seen[v] {
                continue;
            }
            seen[v] = true;
            stack.extend(
                neighbours[first[v] as usize..first[v + 1] as usize]
                    .iter()
                    .map(|&u| u as usize),
            );
        }
        let climbable = seen.iter().all(|&s| s);
        Self {
            points,
            first,
            neighbours,
            seeds,
            climbable,
        }
    }

    /// The index of a vertex maximising `dir · v`.
    #[must_use]
    pub fn support_index(&self, dir: &Vector3) -> usize {
        let value = |i: u32| dir.dot(&self.points[i as usize].coords);
        if !self.climbable {
            return (0..self.points.len() as u32)
                .max_by(|&i, &j| value(i).total_cmp(&value(j)))
                .unwrap_or(0) as usize;
        }
        let mut best = self.seeds[0];
        let mut best_value = value(best);
        for &s in &self.seeds[1..] {
            let v = value(s);
            if v > best_value {
                best = s;
                best_value = v;
            }
        }
        // Strict improvement only: the walk ends (finitely many vertices, values rising).
        loop {
            let (lo, hi) = (
                self.first[best as usize] as usize,
                self.first[best as usize + 1] as usize,
            );
            let mut moved = false;
            for &nb in &self.neighbours[lo..hi] {
                let v = value(nb);
                if v > best_value {
                    best = nb;
                    best_value = v;
                    moved = true;
                }
            }
            if !moved {
                return best as usize;
            }
        }
    }
}

impl SupportMap for ClimbingHull {
    #[inline]
    fn local_support_point(&self, dir: &Vector3) -> Point3 {
        self.points[self.support_index(dir)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// On noisy blobs and spheres of points the climb reaches the linear scan's maximum in
    /// every direction tried.
    #[test]
    fn climb_finds_the_scan_maximum() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for shape in 0..20 {
            let pts: Vec<Point3> = (0..400)
                .map(|_| {
                    let d = Vector3::new(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    );
                    let d = if shape % 2 == 0 { d.normalize() } else { d };
                    Point3::from(d.component_mul(&Vector3::new(0.3, 0.05, 0.12)))
                })
                .collect();
            let hull = ConvexPolyhedron::from_convex_hull(&pts).unwrap();
            let climbing = ClimbingHull::of(&hull);
            assert!(climbing.climbable);
            for _ in 0..2000 {
                let dir = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                let scan = hull.local_support_point(&dir);
                let climb = climbing.local_support_point(&dir);
                assert!(dir.dot(&climb.coords) >= dir.dot(&scan.coords) - 1e-15);
            }
        }
    }

    /// Every collision shape of the UR5 + Robotiq (hulls of up to ~4000 vertices): the
    /// support map validation uses reaches the maximum over the shape's vertices.
    #[test]
    fn ur5_robotiq_shapes_support_the_vertex_maximum() {
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let loaded = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default()).unwrap();
        let robot = crate::kinematics::RobotModel::from_description(loaded, None, None).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut hulls = 0;
        for link in robot.collision.as_ref().unwrap().links() {
            for (_, shape) in &link.shapes {
                let (pts, rounding) = shape.bounding_points();
                if rounding != 0.0 || pts.len() < 9 {
                    continue;
                }
                hulls += 1;
                for _ in 0..500 {
                    let dir = Vector3::new(
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                        rng.gen_range(-1.0..1.0),
                    );
                    let scan = pts
                        .iter()
                        .map(|p| dir.dot(&p.coords))
                        .fold(f64::MIN, f64::max);
                    let got = shape.support_map().local_support_point(&dir);
                    assert!(dir.dot(&got.coords) >= scan - 1e-15, "{}", link.name);
                }
            }
        }
        assert!(hulls >= 10, "{hulls}");
    }
}
