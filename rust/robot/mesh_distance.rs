//! The mesh layer of a collision model: link–obstacle and link–link distances on the closed
//! meshes the hulls were made from, for the pairs whose hulls are too near to accept.
//!
//! A hull contains its mesh, so the hull distance is a lower bound of the mesh distance (in
//! penetration too: separating the hull separates the mesh). Each query here takes that
//! bound and returns the larger of it and the mesh's own; parts of a link without a closed
//! mesh (primitives, hulls of open meshes) are judged on their convex shapes, as before.

use super::collision_model::{CollisionLink, CollisionModel};
use super::link_mesh::MeshGap;
use super::mesh_bvh::Witness;
use super::signed_distance_convex_convex::{signed_distance, Posed};
use crate::geometry::ConvexPolyhedron;
use crate::math::Isometry3;

/// One solid of a link as the mesh layer sees it.
enum Part<'a> {
    /// A closed mesh (standing for its hull or parts).
    Mesh(&'a super::collision_model::SourceMesh),
    /// A convex shape no closed mesh stands for (index into the link's shapes).
    Shape(usize),
}

fn parts(link: &CollisionLink) -> Vec<Part<'_>> {
    link.meshes
        .iter()
        .map(Part::Mesh)
        .chain(link.shapes_without_mesh().map(Part::Shape))
        .collect()
}

/// The smallest distance from `link` (at `world_from_link`) to `obstacle` over its parts:
/// each closed mesh by `mesh_gap` (given the mesh's world pose), each shape no mesh stands
/// for by GJK up to `shape_cap_m`; stops once below `stop_below_m`. `None` when a mesh
/// touches the obstacle.
fn nearest_part(
    link: &CollisionLink,
    world_from_link: &Isometry3,
    obstacle: &Posed<'_>,
    mesh_gap: impl Fn(&super::LinkMesh, &Isometry3) -> MeshGap,
    shape_cap_m: f64,
    stop_below_m: f64,
) -> Option<f64> {
    let mut best = f64::INFINITY;
    for part in parts(link) {
        let d = match part {
            Part::Mesh(m) => match mesh_gap(&m.mesh, &(world_from_link * m.link_from_mesh)) {
                MeshGap::Touching => return None,
                MeshGap::Apart(d) => d,
            },
            Part::Shape(s) => {
                let (link_from_shape, shape) = &link.shapes[s];
                let posed = Posed::link_shape(&(world_from_link * link_from_shape), shape);
                convex_distance(&posed, obstacle, shape_cap_m)
            }
        };
        best = best.min(d);
        if best < stop_below_m {
            break;
        }
    }
    Some(best)
}

fn shape_indices<'a>(p: &'a Part<'_>) -> &'a [usize] {
    match p {
        Part::Mesh(m) => &m.shapes,
        Part::Shape(s) => std::slice::from_ref(s),
    }
}

/// Signed distance of two posed convex shapes, never above the true one (`cutoff` as in
/// [`signed_distance`]; a value ≥ it when beyond).
fn convex_distance(a: &Posed<'_>, b: &Posed<'_>, cutoff: f64) -> f64 {
    signed_distance(a, b, cutoff).map_or(cutoff, |g| g.distance_m)
}

/// True when link `link` (one convex hull of one closed mesh) at `world_from_link` certainly
/// comes nearer than `needed_m` to `obstacle` (`obs`): the mesh has a point within δ of the
/// hull's witness point (δ = the witness's distance to the mesh surface), so the mesh distance
/// is at most the hull distance + δ; in penetration, that mesh point is inside the obstacle
/// when δ is below the witness's depth in it. `false` when the test cannot tell.
fn mesh_certainly_nearer(
    link: &CollisionLink,
    world_from_link: &Isometry3,
    obstacle: &Posed<'_>,
    obs: &ConvexPolyhedron,
    needed_m: f64,
) -> bool {
    let ([m], [(link_from_shape, shape)]) = (link.meshes.as_slice(), link.shapes.as_slice()) else {
        return false;
    };
    let posed = Posed::link_shape(&(world_from_link * link_from_shape), shape);
    let Some(gap) = signed_distance(&posed, obstacle, needed_m) else {
        return false;
    };
    if !gap.exact {
        return false;
    }
    let world_from_mesh = world_from_link * m.link_from_mesh;
    let witness = world_from_mesh.inverse_transform_point(&gap.point_a);
    let delta = m.mesh.surface_distance_to_local_point(&witness);
    if gap.distance_m >= 0.0 {
        gap.distance_m + delta < needed_m
    } else {
        // Depth of the witness inside the convex obstacle: its least distance to a face plane.
        let depth = -obs.max_plane_distance(&gap.point_a);
        delta < depth
    }
}

impl CollisionModel {
    /// True when link `li` has a closed mesh the mesh layer can measure.
    #[must_use]
    pub fn has_mesh(&self, li: usize) -> bool {
        !self.links()[li].meshes.is_empty()
    }

    /// The mesh layer as the validator and the sphere screen apply it: `hull_distance_m`
    /// itself where it already reaches `needed_m` (the clearance the pair must keep), else
    /// [`Self::mesh_obstacle_distance`] (with its shortcut at `needed_m` when `shortcut`).
    #[must_use]
    pub fn refined_obstacle_distance(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        hull_distance_m: f64,
        needed_m: f64,
        shortcut: bool,
    ) -> f64 {
        if hull_distance_m >= needed_m {
            return hull_distance_m;
        }
        let shortcut_below_m = shortcut.then_some(needed_m);
        self.mesh_obstacle_distance(poses, li, obs, hull_distance_m, shortcut_below_m)
    }

    /// [`Self::refined_obstacle_distance`] for the self pair `(i, j)`:
    /// [`Self::mesh_pair_distance`] only where the hull distance is below `needed_m`.
    /// `witnesses` carries the pair's nearest triangles from query to query
    /// ([`Self::mesh_pair_distance_from`]).
    #[must_use]
    pub fn refined_pair_distance(
        &self,
        poses: &[Isometry3],
        (i, j): (usize, usize),
        hull_distance_m: f64,
        needed_m: f64,
        max_distance_m: f64,
        witnesses: &mut PairWitnesses,
    ) -> f64 {
        if hull_distance_m >= needed_m {
            return hull_distance_m;
        }
        self.mesh_pair_distance_from(poses, i, j, hull_distance_m, max_distance_m, witnesses)
    }

    /// The best lower bound of the signed distance between link `li` at `poses` and the
    /// convex obstacle `obs`, given `hull_distance_m` (a lower bound from its convex shapes,
    /// [`Self::link_obstacle_distance`]): the larger of that and the distance measured on
    /// the link's closed meshes (`min(hull, 0)` when a mesh touches the obstacle).
    ///
    /// With `shortcut_below_m = Some(c)` the hull bound is returned unimproved where a cheap
    /// test shows the mesh itself nearer than `c` (a point of the mesh within `c` of the
    /// obstacle, from the hull's witness point): a pair refused either way skips the mesh
    /// query, the dear part of this layer.
    #[must_use]
    pub fn mesh_obstacle_distance(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        hull_distance_m: f64,
        shortcut_below_m: Option<f64>,
    ) -> f64 {
        let link = &self.links()[li];
        if link.meshes.is_empty() {
            return hull_distance_m;
        }
        let obstacle = Posed::obstacle(obs);
        if obs.vertices().is_empty() {
            return hull_distance_m;
        }
        if let Some(needed) = shortcut_below_m {
            if mesh_certainly_nearer(link, &poses[li], &obstacle, obs, needed) {
                return hull_distance_m;
            }
        }
        let best = nearest_part(
            link,
            &poses[li],
            &obstacle,
            |mesh, pose| mesh.gap_to_obstacle(pose, obs),
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        best.map_or(hull_distance_m.min(0.0), |d| d.max(hull_distance_m))
    }

    /// [`Self::mesh_obstacle_distance`] (with its shortcut) for a caller that only asks
    /// whether link `li` keeps `needed_m` from `obs`: where the hull distance is below it,
    /// the meshes are asked that alone ([`LinkMesh::gap_to_convex_within`] up to `cap_m`,
    /// `cap_m >= needed_m`). The value is `>= cap_m` when the link keeps `cap_m`, `< needed_m`
    /// only when it is nearer than `needed_m`, else the distance itself (a lower bound).
    ///
    /// [`LinkMesh::gap_to_convex_within`]: super::LinkMesh::gap_to_convex_within
    #[must_use]
    pub fn obstacle_distance_within(
        &self,
        poses: &[Isometry3],
        li: usize,
        obs: &ConvexPolyhedron,
        hull_distance_m: f64,
        needed_m: f64,
        cap_m: f64,
    ) -> f64 {
        let link = &self.links()[li];
        if hull_distance_m >= needed_m || link.meshes.is_empty() {
            return hull_distance_m;
        }
        let obstacle = Posed::obstacle(obs);
        if mesh_certainly_nearer(link, &poses[li], &obstacle, obs, needed_m) {
            return hull_distance_m;
        }
        let best = nearest_part(
            link,
            &poses[li],
            &obstacle,
            |mesh, pose| mesh.gap_to_convex_within(pose, obs, cap_m, needed_m),
            cap_m,
            needed_m,
        );
        best.map_or(hull_distance_m.min(0.0), |d| d.max(hull_distance_m))
    }

    /// The best lower bound of the signed distance between links `i` and `j` at `poses`,
    /// given `hull_distance_m` ([`Self::pair_distance`]): mesh against mesh where both parts
    /// have one (`min(hull, 0)` when they touch; measured up to `max_distance_m`, a value
    /// that is still a lower bound beyond it), convex shapes against each other where either
    /// has none.
    #[must_use]
    pub fn mesh_pair_distance(
        &self,
        poses: &[Isometry3],
        i: usize,
        j: usize,
        hull_distance_m: f64,
        max_distance_m: f64,
    ) -> f64 {
        let mut cold = PairWitnesses::default();
        self.mesh_pair_distance_from(poses, i, j, hull_distance_m, max_distance_m, &mut cold)
    }

    /// [`Self::mesh_pair_distance`] with each mesh–mesh query started from the triangle pair
    /// nearest at the last query of the same links (`witnesses`, updated): the same value.
    #[must_use]
    pub fn mesh_pair_distance_from(
        &self,
        poses: &[Isometry3],
        i: usize,
        j: usize,
        hull_distance_m: f64,
        max_distance_m: f64,
        witnesses: &mut PairWitnesses,
    ) -> f64 {
        let (a, b) = (&self.links()[i], &self.links()[j]);
        if a.meshes.is_empty() && b.meshes.is_empty() {
            return hull_distance_m;
        }
        let mut best = f64::INFINITY;
        let mut slot = 0;
        for pa in parts(a) {
            for pb in parts(b) {
                let d = match (&pa, &pb) {
                    (Part::Mesh(ma), Part::Mesh(mb)) => match ma.mesh.gap_to_mesh_from(
                        &(poses[i] * ma.link_from_mesh),
                        &mb.mesh,
                        &(poses[j] * mb.link_from_mesh),
                        max_distance_m,
                        witnesses.slot(slot),
                    ) {
                        MeshGap::Touching => return hull_distance_m.min(0.0),
                        MeshGap::Apart(d) => d,
                    },
                    _ => {
                        let mut d = f64::INFINITY;
                        for &sa in shape_indices(&pa) {
                            let (fa, shape_a) = &a.shapes[sa];
                            let posed_a = Posed::link_shape(&(poses[i] * fa), shape_a);
                            for &sb in shape_indices(&pb) {
                                let (fb, shape_b) = &b.shapes[sb];
                                let posed_b = Posed::link_shape(&(poses[j] * fb), shape_b);
                                d = d.min(convex_distance(&posed_a, &posed_b, f64::INFINITY));
                            }
                        }
                        d
                    }
                };
                best = best.min(d);
                slot += 1;
            }
        }
        best.max(hull_distance_m)
    }
}

/// Per mesh–mesh part pair of two links (in the order [`CollisionModel::mesh_pair_distance`]
/// visits them), the nearest triangle pair of its last query: what a caller asking about the
/// same two links again keeps between queries. The distances do not depend on it.
#[derive(Debug, Clone, Default)]
pub struct PairWitnesses(Vec<Witness>);

impl PairWitnesses {
    fn slot(&mut self, k: usize) -> &mut Witness {
        if self.0.len() <= k {
            self.0.resize(k + 1, None);
        }
        &mut self.0[k]
    }
}
