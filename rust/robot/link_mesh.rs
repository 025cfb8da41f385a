//! A link's collision mesh itself, as a closed triangle surface: the validator's last layer,
//! asked only where the mesh's convex hull (which contains it) is too near to accept a pair.
//!
//! parry's distance on a `TriMesh` is a *surface* distance: a solid wholly inside a closed
//! mesh is "apart" from its surface yet in contact. So a pair counts as touching when the
//! surfaces meet, or when a point of one solid lies inside the other — decided here by the
//! winding number, which needs a closed, consistently oriented surface. Meshes that are not
//! (open, non-manifold) get no `LinkMesh`: their hulls keep the verdict.

use std::collections::HashMap;
use std::sync::Arc;

#[cfg(test)]
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{ClosestPoints, DefaultQueryDispatcher, QueryDispatcher};
use parry3d_f64::shape::{Shape, TriMesh, Triangle};
use serde::{Deserialize, Serialize};

use super::mesh_bvh::{MeshBvh, Nearest, Witness};
use super::mesh_file::TriangleMesh;
use super::obb::{triangle_gap_to_planes, Obb, Plane};
use crate::geometry::ConvexPolyhedron;
use crate::math::{Isometry3, Point3};

/// Vertices closer than about this are welded into one before the closedness test: exported
/// meshes repeat a vertex with its last bits changed (the Robotiq 2F-85 fingertips: closed
/// when welded at 1 nm, open when welded exactly), which would leave their hulls to judge.
const WELD_GRID_M: f64 = 1e-9;

/// GJK stops within its tolerance of the true distance: subtracted so a surface distance is
/// never above the true one.
const GJK_TOLERANCE_M: f64 = 1e-9;

/// The defining data of a [`LinkMesh`] (what it serialises as).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshSpec {
    /// Welded vertex positions (mesh frame, m).
    pub vertices: Vec<[f64; 3]>,
    /// Outward-oriented triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// A closed, outward-oriented triangle mesh with its BVH (parry `TriMesh`), shared by `Arc`
/// wherever the robot model is cloned.
#[derive(Clone, Serialize, Deserialize)]
#[serde(try_from = "MeshSpec", into = "MeshSpec")]
pub struct LinkMesh(Arc<Inner>);

struct Inner {
    spec: MeshSpec,
    trimesh: TriMesh,
    /// The mesh–mesh query's own tree ([`MeshBvh`]); parry's serves the obstacle queries.
    bvh: MeshBvh,
}

impl std::fmt::Debug for LinkMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "LinkMesh({} vertices, {} triangles)",
            self.0.spec.vertices.len(),
            self.0.spec.triangles.len()
        )
    }
}

impl PartialEq for LinkMesh {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0.spec == other.0.spec
    }
}

impl From<LinkMesh> for MeshSpec {
    fn from(m: LinkMesh) -> Self {
        m.0.spec.clone()
    }
}

impl TryFrom<MeshSpec> for LinkMesh {
    type Error = String;
    fn try_from(spec: MeshSpec) -> Result<Self, String> {
        let mesh = TriangleMesh {
            vertices: spec.vertices.iter().map(|p| Point3::from(*p)).collect(),
            triangles: spec.triangles,
        };
        LinkMesh::closed(&mesh).ok_or_else(|| "a link mesh must be closed and oriented".into())
    }
}

/// How a mesh and another solid stand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MeshGap {
    /// Apart by at least this distance (m, > 0): a lower bound within GJK's tolerance.
    Apart(f64),
    /// Surfaces meet, or one solid holds a point of the other.
    Touching,
}

impl LinkMesh {
    /// The mesh as a solid: vertices with equal coordinates welded, triangles with a repeated
    /// vertex dropped, oriented outward (by the sign of its volume). `None` unless every edge
    /// is shared by exactly two triangles that run it in opposite directions (closed and
    /// consistently oriented), which the inside test needs.
    #[must_use]
    pub fn closed(mesh: &TriangleMesh) -> Option<Self> {
        let mut index: HashMap<[i64; 3], u32> = HashMap::new();
        let mut vertices: Vec<[f64; 3]> = Vec::new();
        let mut remap = Vec::with_capacity(mesh.vertices.len());
        for p in &mesh.vertices {
            #[allow(clippy::cast_possible_truncation)]
            let key = [p.x, p.y, p.z].map(|c| (c / WELD_GRID_M).round() as i64);
            let k = *index.entry(key).or_insert_with(|| {
                vertices.push([p.x, p.y, p.z]);
                u32::try_from(vertices.len() - 1).unwrap_or(u32::MAX)
            });
            remap.push(k);
        }
        let mut triangles = Vec::with_capacity(mesh.triangles.len());
        for t in &mesh.triangles {
            let t = t.map(|i| remap.get(i as usize).copied().unwrap_or(u32::MAX));
            if t.contains(&u32::MAX) {
                return None;
            }
            if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
                triangles.push(t);
            }
        }
        if triangles.is_empty() || !is_closed_and_oriented(&triangles) {
            return None;
        }
        let p = |i: u32| Point3::from(vertices[i as usize]);
        let volume: f64 = triangles
            .iter()
            .map(|t| p(t[0]).coords.dot(&p(t[1]).coords.cross(&p(t[2]).coords)))
            .sum();
        if volume.abs() < 1e-15 {
            return None;
        }
        if volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let trimesh = TriMesh::new(
            vertices.iter().map(|v| Point3::from(*v)).collect(),
            triangles.clone(),
        )
        .ok()?;
        let bvh = MeshBvh::new(&vertices, &triangles);
        Some(LinkMesh(Arc::new(Inner {
            bvh,
            spec: MeshSpec {
                vertices,
                triangles,
            },
            trimesh,
        })))
    }

    /// The defining data.
    #[must_use]
    pub fn spec(&self) -> &MeshSpec {
        &self.0.spec
    }

    /// Number of triangles.
    #[must_use]
    pub fn n_triangles(&self) -> usize {
        self.0.spec.triangles.len()
    }

    /// True when `x` (mesh frame) is inside the solid: its winding number (the solid angle
    /// of the surface seen from `x`, over 4π) is 1 inside and 0 outside a closed mesh.
    /// Undefined on the surface itself, where callers have already found contact.
    #[must_use]
    pub fn contains_local_point(&self, x: &Point3) -> bool {
        let v = &self.0.spec.vertices;
        let mut omega = 0.0;
        for t in &self.0.spec.triangles {
            let [a, b, c] = t.map(|i| Point3::from(v[i as usize]) - x);
            let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
            let num = a.dot(&b.cross(&c));
            let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
            omega += 2.0 * num.atan2(den);
        }
        (omega / (4.0 * std::f64::consts::PI)).abs() > 0.5
    }

    /// The mesh at `world_from_mesh` against a convex solid `other` at `world_from_other`,
    /// one of whose points is `other_point` (world): touching when the surfaces meet (a
    /// triangle inside the convex solid is at distance 0 from it, so a mesh inside it is
    /// caught there) or `other_point` is inside the mesh.
    #[must_use]
    pub fn gap_to_convex(
        &self,
        world_from_mesh: &Isometry3,
        other: &dyn Shape,
        world_from_other: &Isometry3,
        other_point: &Point3,
    ) -> MeshGap {
        let d =
            parry3d_f64::query::distance(world_from_mesh, &self.0.trimesh, world_from_other, other)
                .unwrap_or(0.0);
        let local = world_from_mesh.inverse_transform_point(other_point);
        if d <= GJK_TOLERANCE_M || self.maybe_contains(&local) && self.contains_local_point(&local)
        {
            MeshGap::Touching
        } else {
            MeshGap::Apart(d - GJK_TOLERANCE_M)
        }
    }

    /// [`Self::gap_to_convex`] for the convex obstacle `obs` (world frame, its first vertex
    /// the point tested for inside), the same value bit for bit: the mesh's own tree
    /// descended nearest first against the obstacle's face planes, each triangle bounded by
    /// them before parry's GJK measures it as parry's composite query would. parry's query
    /// bounds its nodes by axis-aligned boxes in the mesh frame around the obstacle's box
    /// there, far looser for a turned obstacle or a slanted strip of triangles (criterion
    /// `ur5_robotiq/mesh_obstacle_near_boxes`: 0.56-0.68 ms that way, 29 µs here).
    #[must_use]
    pub fn gap_to_obstacle(&self, world_from_mesh: &Isometry3, obs: &ConvexPolyhedron) -> MeshGap {
        let Some(vertex) = obs.vertices().first() else {
            return MeshGap::Touching;
        };
        let planes = planes_in_mesh_frame(world_from_mesh, obs);
        // parry's pose of the obstacle in the mesh frame, so each GJK is parry's own.
        let mesh_from_obs = world_from_mesh.inv_mul(&Isometry3::identity());
        let tm = &self.0.trimesh;
        let measure = |i: u32, t: &[[f64; 3]; 3], best: f64| {
            if triangle_gap_to_planes(t, &planes) >= best {
                return f64::INFINITY;
            }
            DefaultQueryDispatcher
                .distance(&mesh_from_obs, &tm.triangle(i), obs.parry_shape())
                .unwrap_or(0.0)
        };
        let node_gap = |b: &Obb| b.gap_to_planes(&planes);
        let d = match self
            .0
            .bvh
            .nearest_to(node_gap, measure, GJK_TOLERANCE_M, f64::NEG_INFINITY)
        {
            Nearest::Touching => return MeshGap::Touching,
            Nearest::Apart(d) => d,
        };
        let local = world_from_mesh.inverse_transform_point(vertex);
        if self.maybe_contains(&local) && self.contains_local_point(&local) {
            MeshGap::Touching
        } else {
            MeshGap::Apart(d - GJK_TOLERANCE_M)
        }
    }

    /// [`Self::gap_to_convex`] asked only whether the mesh at `world_from_mesh` keeps `cap_m`
    /// from the convex obstacle `obs` (world frame): `Apart(cap_m)` when no triangle comes
    /// within it (nor holds the obstacle), else the nearest triangle's distance (a lower
    /// bound, as there), except that the search stops at the first triangle nearer than
    /// `stop_below_m` and gives its distance: then only "nearer than that". The screen's
    /// question is yes/no at the clearance: the mesh's own tree is descended nearest first
    /// against the obstacle's face planes (as [`Self::gap_to_obstacle`]), nodes and triangles
    /// beyond `cap_m` or the nearest so far culled, and each GJK left stops once it proves
    /// `cap_m`.
    #[must_use]
    pub fn gap_to_convex_within(
        &self,
        world_from_mesh: &Isometry3,
        obs: &ConvexPolyhedron,
        cap_m: f64,
        stop_below_m: f64,
    ) -> MeshGap {
        let Some(vertex) = obs.vertices().first() else {
            return MeshGap::Apart(cap_m);
        };
        let planes = planes_in_mesh_frame(world_from_mesh, obs);
        let tm = &self.0.trimesh;
        let id = Isometry3::identity();
        // GJK failed on a triangle (not expected for two support maps): the full query decides.
        let failed = std::cell::Cell::new(false);
        let measure = |i: u32, t: &[[f64; 3]; 3], best: f64| {
            let bound = triangle_gap_to_planes(t, &planes);
            if bound > cap_m || bound >= best {
                return f64::INFINITY;
            }
            let t = tm.triangle(i);
            let world = Triangle::new(
                world_from_mesh * t.a,
                world_from_mesh * t.b,
                world_from_mesh * t.c,
            );
            match parry3d_f64::query::closest_points(&id, &world, &id, obs.parry_shape(), cap_m) {
                Ok(ClosestPoints::Disjoint) => f64::INFINITY,
                Ok(ClosestPoints::WithinMargin(a, b)) => (a - b).norm(),
                Ok(ClosestPoints::Intersecting) => 0.0,
                Err(_) => {
                    failed.set(true);
                    f64::NEG_INFINITY
                }
            }
        };
        let node_gap = |b: &Obb| {
            let g = b.gap_to_planes(&planes);
            if g > cap_m {
                f64::INFINITY
            } else {
                g
            }
        };
        let best = match self
            .0
            .bvh
            .nearest_to(node_gap, measure, GJK_TOLERANCE_M, stop_below_m)
        {
            Nearest::Touching if failed.get() => {
                return self.gap_to_convex(world_from_mesh, obs.parry_shape(), &id, vertex)
            }
            Nearest::Touching => return MeshGap::Touching,
            Nearest::Apart(d) => d,
        };
        let local = world_from_mesh.inverse_transform_point(vertex);
        if self.maybe_contains(&local) && self.contains_local_point(&local) {
            MeshGap::Touching
        } else if best.is_finite() {
            MeshGap::Apart(best - GJK_TOLERANCE_M)
        } else {
            MeshGap::Apart(cap_m)
        }
    }

    /// This mesh at `world_from_a` against `other` at `world_from_b`, up to `cap_m`: both
    /// trees descended together nearest first, pruning node pairs farther apart than the
    /// nearest triangle pair found so far ([`MeshBvh::nearest`], closed-form triangle
    /// distances); touching when two triangles meet or a vertex of either is inside the
    /// other. Beyond `cap_m`: `Apart(cap_m)`.
    #[must_use]
    pub fn gap_to_mesh(
        &self,
        world_from_a: &Isometry3,
        other: &LinkMesh,
        world_from_b: &Isometry3,
        cap_m: f64,
    ) -> MeshGap {
        self.gap_to_mesh_from(world_from_a, other, world_from_b, cap_m, &mut None)
    }

    /// [`Self::gap_to_mesh`] starting from the triangle pair `witness` (the nearest at an
    /// earlier query of the same two meshes), which it leaves holding this one's: the same
    /// result, found sooner where the meshes moved little.
    #[must_use]
    pub(crate) fn gap_to_mesh_from(
        &self,
        world_from_a: &Isometry3,
        other: &LinkMesh,
        world_from_b: &Isometry3,
        cap_m: f64,
        witness: &mut Witness,
    ) -> MeshGap {
        let a_from_b = world_from_a.inv_mul(world_from_b);
        match self.0.bvh.nearest(
            &other.0.bvh,
            &a_from_b,
            cap_m.max(0.0),
            GJK_TOLERANCE_M,
            witness,
        ) {
            Nearest::Touching => MeshGap::Touching,
            Nearest::Apart(best) => self.touching_or_apart(&a_from_b, other, best),
        }
    }

    /// The end of [`Self::gap_to_mesh`]: touching when a vertex of either mesh is inside the
    /// other (a solid wholly inside the other has no surface pair within any cap), else
    /// apart by `best` less GJK's tolerance.
    fn touching_or_apart(&self, a_from_b: &Isometry3, other: &LinkMesh, best: f64) -> MeshGap {
        let b_in_a = a_from_b * other.first_vertex();
        let a_in_b = a_from_b.inverse_transform_point(&self.first_vertex());
        if self.maybe_contains(&b_in_a) && self.contains_local_point(&b_in_a)
            || other.maybe_contains(&a_in_b) && other.contains_local_point(&a_in_b)
        {
            MeshGap::Touching
        } else {
            MeshGap::Apart(best - GJK_TOLERANCE_M)
        }
    }

    /// The former [`Self::gap_to_mesh`] (every leaf pair within a threshold listed, sorted,
    /// then measured nearest first): the reference the descent must agree with.
    /// This mesh at `world_from_a` against `other` at `world_from_b`, up to `cap_m`: both
    /// BVHs descended together, pruning node pairs farther apart than the nearest triangle
    /// pair found so far (parry's composite dispatch nests one tree query per triangle: 6.6 ms
    /// for the UR5 forearm against wrist_2, against ~0.1 ms here); touching when two triangles
    /// meet or a vertex of either is inside the other. Beyond `cap_m`: `Apart(cap_m)`.
    #[cfg(test)]
    fn gap_to_mesh_listing(
        &self,
        world_from_a: &Isometry3,
        other: &LinkMesh,
        world_from_b: &Isometry3,
        cap_m: f64,
    ) -> MeshGap {
        let a_from_b = world_from_a.inv_mul(world_from_b);
        let rot = a_from_b.rotation.to_rotation_matrix().matrix().abs();
        let (ta, tb) = (&self.0.trimesh, &other.0.trimesh);
        let cap_m = cap_m.max(0.0);
        let mut best = f64::INFINITY;
        // Growing thresholds: a pass at `t` sees every triangle pair nearer than `t`, so once
        // one is found the minimum is exact; near pairs, the common case, cost few nodes.
        // Within a pass, pairs go nearest box first and stop where the boxes are farther
        // apart than the best triangle distance.
        let mut pairs: Vec<(f64, u32, u32)> = Vec::new();
        for t in [0.004, 0.016, cap_m] {
            let t = t.min(cap_m);
            let near = |na: &BvhNode, nb: &BvhNode| {
                box_gap(
                    &na.center(),
                    &((na.maxs() - na.mins()) * 0.5),
                    &a_from_b,
                    &rot,
                    nb,
                ) <= t
            };
            pairs.clear();
            for (i, j) in ta.bvh().leaf_pairs(tb.bvh(), near) {
                let (Some(na), Some(nb)) = (ta.bvh().leaf_node(i), tb.bvh().leaf_node(j)) else {
                    continue;
                };
                let gap = box_gap(
                    &na.center(),
                    &((na.maxs() - na.mins()) * 0.5),
                    &a_from_b,
                    &rot,
                    nb,
                );
                pairs.push((gap, i, j));
            }
            pairs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
            for &(gap, i, j) in &pairs {
                if gap > best {
                    break;
                }
                let d = parry3d_f64::query::distance(
                    &Isometry3::identity(),
                    &ta.triangle(i),
                    &a_from_b,
                    &tb.triangle(j),
                )
                .unwrap_or(0.0);
                if d <= GJK_TOLERANCE_M {
                    return MeshGap::Touching;
                }
                best = best.min(d);
            }
            if best <= t || t >= cap_m {
                break;
            }
        }
        let best = best.min(cap_m);
        let b_in_a = a_from_b * other.first_vertex();
        let a_in_b = a_from_b.inverse_transform_point(&self.first_vertex());
        if self.maybe_contains(&b_in_a) && self.contains_local_point(&b_in_a)
            || other.maybe_contains(&a_in_b) && other.contains_local_point(&a_in_b)
        {
            MeshGap::Touching
        } else {
            MeshGap::Apart(best - GJK_TOLERANCE_M)
        }
    }

    /// Distance (m) from `x` (mesh frame) to the mesh's surface (parry's BVH point query).
    #[must_use]
    pub fn surface_distance_to_local_point(&self, x: &Point3) -> f64 {
        use parry3d_f64::query::PointQuery;
        (self.0.trimesh.project_local_point(x, false).point - x).norm()
    }

    /// False when `x` (mesh frame) is outside the mesh's bounding box: the winding number,
    /// a sum over every triangle, is then not needed.
    fn maybe_contains(&self, x: &Point3) -> bool {
        self.0.trimesh.local_aabb().contains_local_point(x)
    }

    fn first_vertex(&self) -> Point3 {
        Point3::from(self.0.spec.vertices[0])
    }
}

/// The face planes of the convex obstacle `obs` (world frame) in the frame of a mesh at
/// `world_from_mesh`.
fn planes_in_mesh_frame(world_from_mesh: &Isometry3, obs: &ConvexPolyhedron) -> Vec<Plane> {
    obs.planes()
        .iter()
        .map(|p| {
            let n = world_from_mesh.rotation.inverse_transform_vector(&p.normal);
            Plane {
                normal: [n.x, n.y, n.z],
                offset: p.offset - p.normal.dot(&world_from_mesh.translation.vector),
            }
        })
        .collect()
}

/// Distance between the box (centre `ca`, half-extents `ha`, frame A) and BVH node `nb` of
/// frame B, through the box of `nb` turned into frame A (`rot_abs` = |rotation of a_from_b|):
/// a lower bound of the distance between anything inside them.
#[cfg(test)]
fn box_gap(
    ca: &Point3,
    ha: &nalgebra::Vector3<f64>,
    a_from_b: &Isometry3,
    rot_abs: &nalgebra::Matrix3<f64>,
    nb: &BvhNode,
) -> f64 {
    let cb = a_from_b * nb.center();
    let hb = rot_abs * (nb.maxs() - nb.mins()) * 0.5;
    ((ca - cb).abs() - ha - hb)
        .sup(&nalgebra::Vector3::zeros())
        .norm()
}

/// Every directed edge appears once and its reverse once: a closed, consistently oriented
/// 2-manifold edge structure.
fn is_closed_and_oriented(triangles: &[[u32; 3]]) -> bool {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * triangles.len());
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *directed.entry((a, b)).or_insert(0) += 1;
        }
    }
    directed
        .iter()
        .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector3;

    /// A closed box mesh of half-extents `h` centred at the origin (12 triangles).
    pub(crate) fn box_mesh(h: [f64; 3]) -> TriangleMesh {
        let vertices = (0..8)
            .map(|i| {
                let s = |bit: usize, h: f64| if i & bit == 0 { -h } else { h };
                Point3::new(s(1, h[0]), s(2, h[1]), s(4, h[2]))
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// The yes/no query against the full one, on random boards around a box mesh (outside,
    /// crossing, holding it, inside it) and caps: `Apart(>= cap)` only where the full
    /// distance is at least the cap, a distance below the stop only where the full one is
    /// below it too, otherwise the same distance, and touching where the full query touches.
    #[test]
    fn the_query_within_a_cap_agrees_with_the_full_distance() {
        use rand::{Rng, SeedableRng};
        let mesh = LinkMesh::closed(&box_mesh([0.1, 0.05, 0.2])).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut far, mut near, mut between, mut touching) = (0, 0, 0, 0);
        for _ in 0..3000 {
            let size = Vector3::new(
                rng.gen_range(0.01..0.6),
                rng.gen_range(0.01..0.6),
                rng.gen_range(0.005..0.05),
            );
            let rot = crate::math::Rotation3::from_euler_angles(
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
            );
            let c = Point3::new(
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.4..0.4),
            );
            let obs = ConvexPolyhedron::from_box(&c, &size, &rot).unwrap();
            let pose = Isometry3::new(
                Vector3::new(rng.gen_range(-0.05..0.05), 0.0, 0.0),
                Vector3::new(0.0, rng.gen_range(-1.0..1.0), 0.0),
            );
            let cap = rng.gen_range(0.0..0.05);
            let stop = cap * rng.gen_range(0.0..1.0);
            let id = Isometry3::identity();
            let full = mesh.gap_to_convex(&pose, obs.parry_shape(), &id, &obs.vertices()[0]);
            let within = mesh.gap_to_convex_within(&pose, &obs, cap, stop);
            match (within, full) {
                (MeshGap::Touching, MeshGap::Touching) => touching += 1,
                (MeshGap::Apart(d), MeshGap::Touching) => {
                    assert!(d < stop, "full touches, within {d} (stop {stop})");
                    near += 1;
                }
                (MeshGap::Touching, MeshGap::Apart(f)) => panic!("within touches, full {f}"),
                (MeshGap::Apart(d), MeshGap::Apart(f)) => {
                    if d >= cap {
                        assert!(f >= cap - 1e-8, "within >= cap {cap}, full {f}");
                        far += 1;
                    } else if d < stop {
                        assert!(f < stop + 1e-8, "within {d} < stop {stop}, full {f}");
                        near += 1;
                    } else {
                        assert!((d - f).abs() < 1e-6, "within {d}, full {f}");
                        between += 1;
                    }
                }
            }
        }
        eprintln!("far {far} near {near} between {between} touching {touching}");
        assert!(far > 100 && near > 10 && between > 0 && touching > 100);
    }

    /// The nearest-first descent against the former listing query (parry's BVH and GJK) on
    /// the UR5 + Robotiq's own meshes (forearm against wrist_2 and against the gripper's
    /// closed meshes) at random relative poses and caps: the same answer (distances within
    /// 1e-8 m), far, near, touching (surfaces crossing) and nested alike; started from a
    /// witness (any, or the nearest pair at a nearby pose), exactly the cold answer.
    #[test]
    fn the_pruning_descent_agrees_with_the_listing_query() {
        use rand::{Rng, SeedableRng};
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let robot = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default()).unwrap();
        let links = robot.collision.links();
        let mesh_of = |name: &str| {
            let l = links.iter().find(|l| l.name == name).unwrap();
            l.meshes[0].mesh.clone()
        };
        let forearm = mesh_of("forearm_link");
        let others: Vec<LinkMesh> = links
            .iter()
            .filter(|l| l.name != "forearm_link")
            .flat_map(|l| l.meshes.iter().map(|m| m.mesh.clone()))
            .collect();
        assert!(others.len() >= 3, "{} other closed meshes", others.len());
        let (lo, hi) = {
            let a = forearm.0.trimesh.local_aabb();
            (a.mins, a.maxs)
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (mut far, mut near, mut touching) = (0, 0, 0);
        let (mut witness, mut witnessed): (Witness, usize) = (None, 0);
        for n in 0..2000 {
            let other = if n % 2 == 0 {
                &others[0]
            } else {
                &others[rng.gen_range(0..others.len())]
            };
            let at = Vector3::from_fn(|i, _| rng.gen_range(lo[i] - 0.1..hi[i] + 0.1));
            let world_from_b =
                Isometry3::new(at, Vector3::from_fn(|_, _| rng.gen_range(-3.0..3.0)));
            let world_from_a = Isometry3::identity();
            let cap = [0.0, 0.01, 0.065, 1.0][rng.gen_range(0..4)];
            let new = forearm.gap_to_mesh(&world_from_a, other, &world_from_b, cap);
            let old = forearm.gap_to_mesh_listing(&world_from_a, other, &world_from_b, cap);
            // Started from the last query's witness (another pose, often another mesh), then
            // from this one's at a nearby pose: the cold answer exactly.
            let warm =
                forearm.gap_to_mesh_from(&world_from_a, other, &world_from_b, cap, &mut witness);
            assert_eq!(warm, new, "pair {n}: warm");
            let nudged = world_from_b
                * Isometry3::new(
                    Vector3::new(0.002, -0.001, 0.0),
                    Vector3::new(0.0, 0.01, 0.0),
                );
            let cold = forearm.gap_to_mesh(&world_from_a, other, &nudged, cap);
            let warm = forearm.gap_to_mesh_from(&world_from_a, other, &nudged, cap, &mut witness);
            assert_eq!(warm, cold, "pair {n}: nudged");
            witnessed += usize::from(witness.is_some());
            match (new, old) {
                (MeshGap::Touching, MeshGap::Touching) => touching += 1,
                (MeshGap::Apart(d), MeshGap::Apart(e)) => {
                    // Closed-form triangle distances against GJK's.
                    assert!((d - e).abs() < 1e-8, "pair {n}: {d} vs {e}");
                    if d >= cap - 2.0 * GJK_TOLERANCE_M {
                        far += 1;
                    } else {
                        near += 1;
                    }
                }
                _ => panic!("pair {n}: {new:?} vs {old:?}"),
            }
        }
        eprintln!("far {far} near {near} touching {touching} witnessed {witnessed}");
        assert!(far > 100 && near > 100 && touching > 100 && witnessed > 1000);
    }

    /// The obstacle query on the mesh's own tree against parry's composite query it
    /// replaces, on the UR5 + Robotiq's meshes and random turned boxes around them (apart,
    /// near, crossing, holding the mesh): the same answer bit for bit.
    #[test]
    fn the_obstacle_descent_is_parrys_composite_query_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("python/armplan/robots/data/ur5_robotiq/ur5_robotiq.urdf");
        let robot = crate::robot::load_urdf(&urdf, &crate::robot::UrdfOptions::default()).unwrap();
        let meshes: Vec<LinkMesh> = robot
            .collision
            .links()
            .iter()
            .flat_map(|l| l.meshes.iter().map(|m| m.mesh.clone()))
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let (mut near, mut far, mut touching) = (0, 0, 0);
        for n in 0..1500 {
            let mesh = &meshes[n % meshes.len()];
            let aabb = mesh.0.trimesh.local_aabb();
            let at = Point3::from(Vector3::from_fn(|i, _| {
                rng.gen_range(aabb.mins[i] - 0.1..aabb.maxs[i] + 0.1)
            }));
            let size = Vector3::from_fn(|_, _| rng.gen_range(0.005..0.4));
            let rot = crate::math::Rotation3::from_euler_angles(
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
                rng.gen_range(-3.0..3.0),
            );
            let pose = Isometry3::new(
                Vector3::from_fn(|_, _| rng.gen_range(-0.5..0.5)),
                Vector3::from_fn(|_, _| rng.gen_range(-3.0..3.0)),
            );
            let obs = ConvexPolyhedron::from_box(&(pose * at), &size, &rot).unwrap();
            let id = Isometry3::identity();
            let parry = mesh.gap_to_convex(&pose, obs.parry_shape(), &id, &obs.vertices()[0]);
            let ours = mesh.gap_to_obstacle(&pose, &obs);
            match (ours, parry) {
                (MeshGap::Touching, MeshGap::Touching) => touching += 1,
                (MeshGap::Apart(d), MeshGap::Apart(e)) => {
                    assert_eq!(d.to_bits(), e.to_bits(), "{n}: {d} vs {e}");
                    if d < 0.05 {
                        near += 1;
                    } else {
                        far += 1;
                    }
                }
                _ => panic!("{n}: {ours:?} vs {parry:?}"),
            }
        }
        eprintln!("near {near} far {far} touching {touching}");
        assert!(near > 200 && far > 100 && touching > 200);
    }

    #[test]
    fn a_box_is_closed_and_an_open_box_is_not() {
        let mut m = box_mesh([0.1, 0.2, 0.3]);
        let closed = LinkMesh::closed(&m).unwrap();
        assert_eq!(closed.n_triangles(), 12);
        assert!(closed.contains_local_point(&Point3::new(0.09, -0.19, 0.29)));
        assert!(!closed.contains_local_point(&Point3::new(0.11, 0.0, 0.0)));
        // Inside-out winding is turned outward.
        for t in &mut m.triangles {
            t.swap(0, 1);
        }
        assert!(LinkMesh::closed(&m).is_some());
        m.triangles.pop();
        assert!(LinkMesh::closed(&m).is_none());
    }

    #[test]
    fn a_vertex_repeated_with_its_last_bits_changed_is_welded() {
        // One triangle refers to a copy of vertex 7 that differs by 1e-13 m, as exported meshes
        // have (the Robotiq fingertips): still closed; a copy 1 mm off is a hole.
        let mut m = box_mesh([0.1, 0.2, 0.3]);
        for (offset, closed) in [(1e-13, true), (1e-3, false)] {
            let mut copy = m.clone();
            copy.vertices
                .push(m.vertices[7] + Vector3::new(offset, -offset, offset));
            let t = copy.triangles.iter().position(|t| t.contains(&7)).unwrap();
            for v in &mut copy.triangles[t] {
                if *v == 7 {
                    *v = 8;
                }
            }
            assert_eq!(LinkMesh::closed(&copy).is_some(), closed, "offset {offset}");
        }
        m.triangles.pop();
        assert!(LinkMesh::closed(&m).is_none());
    }

    #[test]
    fn a_solid_inside_the_mesh_touches_it() {
        let mesh = LinkMesh::closed(&box_mesh([0.2, 0.2, 0.2])).unwrap();
        let small = parry3d_f64::shape::Cuboid::new(Vector3::new(0.01, 0.01, 0.01));
        let id = Isometry3::identity();
        let at = |x: f64| Isometry3::translation(x, 0.0, 0.0);
        // Wholly inside: the surfaces are 0.17 m apart, yet in contact.
        assert_eq!(
            mesh.gap_to_convex(&id, &small, &at(0.02), &Point3::new(0.03, 0.01, 0.01)),
            MeshGap::Touching
        );
        // Outside: apart by the gap.
        let MeshGap::Apart(d) =
            mesh.gap_to_convex(&id, &small, &at(0.3), &Point3::new(0.29, 0.0, 0.0))
        else {
            panic!()
        };
        assert!((d - 0.09).abs() < 1e-6, "{d}");
        // The mesh inside a big solid box: its triangles are at distance 0 from it.
        let big = parry3d_f64::shape::Cuboid::new(Vector3::new(1.0, 1.0, 1.0));
        assert_eq!(
            mesh.gap_to_convex(&id, &big, &id, &Point3::new(1.0, 1.0, 1.0)),
            MeshGap::Touching
        );
        // Mesh in mesh, either way round.
        let inner = LinkMesh::closed(&box_mesh([0.05, 0.05, 0.05])).unwrap();
        assert_eq!(
            mesh.gap_to_mesh(&id, &inner, &at(0.1), 1.0),
            MeshGap::Touching
        );
        assert_eq!(
            inner.gap_to_mesh(&at(0.1), &mesh, &id, 1.0),
            MeshGap::Touching
        );
        let MeshGap::Apart(d) = inner.gap_to_mesh(&at(0.5), &mesh, &id, 1.0) else {
            panic!()
        };
        assert!((d - 0.25).abs() < 1e-6, "{d}");
    }
}
