//! A boolean screen for the joint-space fallback: "is this state surely free" from the
//! covering spheres alone, and "is this motion free at a coarse resolution" by uniform
//! samples of it.
//!
//! The spheres cover every body's geometry (hulls of a mesh robot, capsules of a built-in),
//! so when every sphere is more than the clearance from every obstacle it must not skip and
//! every checked self pair's spheres are apart, the state is free: the screen answers yes
//! with squared distances only (no square root, no distance value). A self pair whose
//! spheres overlap (a mesh robot's bodies a link apart, whose spheres overshoot their hulls)
//! gets one more try, the sphere layer's own spheres-against-faces bound. For a robot read
//! with its meshes, a pair the spheres cannot clear is then measured alone by the hull query
//! the validator itself uses (and by its mesh layer where the hull is nearer than the
//! clearance; an obstacle pair as a yes/no at the clearance, the queries stopping once they
//! prove it): clear, or *blocked* (closer than the clearance, which the validator refuses
//! too). A self pair measured so is remembered with its state: at a later state whose
//! joints moved the pair's bodies less, relative to each other
//! ([`ArmWorld::pair_motion_bound`]), than its measured distance exceeds the self clearance,
//! it is clear without measuring again (the meshes lie inside the hulls the bound covers);
//! the RRT's trees grow in small steps, and in a cage's folded ways round these mesh queries
//! were most of the search. Anything else is *undecided*, and the [`Validator`]'s
//! exact state check decides. The screen never says
//! "free" where the validator would refuse (tests below), and it certifies no motion: the
//! RRT grows its trees on it, then checks the joining path with the validator.

use super::pair_memory::PairMemory;
use super::validate::HULL_MARGIN_M;
use super::{ArmWorld, Validator};
use crate::geometry::{distance_bound_spheres_polyhedron, HalfSpaces, OrientedBox, SphereSoa};
use crate::kinematics::{JointVector, RobotModel, DOF};
use crate::math::{Isometry3, RigidMatrix};
use crate::robot::{PairWitnesses, PlacedSpheres};

/// Added to every clearance the screen tests: what it calls free is this much beyond the
/// clearance on the spheres, so round-off in the exact layers (GJK) never refuses it.
pub const SCREEN_MARGIN_M: f64 = 1e-6;

/// A self pair's mesh query stops at this distance (m) beyond the self clearance: the screen
/// asks yes or no, and the distance it remembers pays off little farther out (a tree's step
/// moves a folded wrist more than that). The validator measures up to [`HULL_MARGIN_M`],
/// which its certificates need; the screen doing the same was a third of the fallback's
/// time. Realistic benchmark (rq4, 24 fallbacks, alternating runs): fallback sum 644 ms at
/// 5 cm, 597 at 1 cm, 454 at 2 mm, 451 at 0.5 mm, 506 at 0.1 mm; the same paths.
const SELF_MESH_CAP_M: f64 = 0.002;

/// What the screen makes of one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Surely free: the validator accepts it.
    Free,
    /// A pair measured closer than its clearance by the validator's own hull query.
    Blocked,
    /// Left to the validator's state check.
    Undecided,
}

/// How one obstacle is tested: boxes exactly in their own frame, other polytopes by their
/// face planes (a lower bound of the distance).
#[derive(Debug, Clone)]
enum Shape {
    Box {
        /// `box_from_world` rows.
        axes: [[f64; 3]; 3],
        center: [f64; 3],
        half: [f64; 3],
    },
    Faces(HalfSpaces),
}

/// One obstacle: its world AABB (the first cull) and its shape.
#[derive(Debug, Clone)]
struct Obstacle {
    lo: [f64; 3],
    hi: [f64; 3],
    shape: Shape,
}

/// Per-state sphere screen of one robot in one scene at one clearance (built per fallback
/// call; a few µs).
#[derive(Debug, Clone)]
pub struct StateScreen<'a> {
    robot: &'a RobotModel,
    /// Per body, the joint frame it rides on (`DOF + 1`: fixed in the world).
    body_frame: Vec<usize>,
    /// Per body, its spheres' indices (padded to the kernel's lanes).
    body_range: Vec<std::ops::Range<usize>>,
    /// Every body's spheres in the joint frame it rides on.
    local: SphereSoa,
    /// Per body, a sphere around its spheres (joint frame): centre, radius.
    local_bounding: Vec<([f64; 3], f64)>,
    /// Per body, the obstacles it is checked against (not allowed by the scene's matrix).
    body_obstacles: Vec<Vec<usize>>,
    obstacles: Vec<Obstacle>,
    self_pairs: Vec<(usize, usize)>,
    /// The clearances tested, [`SCREEN_MARGIN_M`] included (m).
    clearance_m: f64,
    self_clearance_m: f64,
    /// The validator's own clearances (m).
    exact_clearance_m: f64,
    exact_self_clearance_m: f64,
    /// A mesh robot's collision-link poses at the state, made when a pair needs the hulls.
    link_poses: Option<Vec<Isometry3>>,
    /// A checked body without spheres: no state can be decided.
    undecidable: bool,
    /// Resolution of the motion screen (rad per joint, m of flange travel).
    joint_step_rad: f64,
    tool_step_m: f64,
    /// Scratch: spheres and bounding centres at the state being screened.
    world: SphereSoa,
    world_bounding: Vec<[f64; 3]>,
    /// The sphere layer's own placement, made only when a self pair needs its face bound.
    placed: PlacedSpheres,
    /// Per entry of `self_pairs`, its index in [`ArmWorld::self_pairs`] (for its
    /// [`ArmWorld::pair_reach`]).
    world_pair: Vec<usize>,
    /// Per entry of `self_pairs`, its hull (then mesh) distances at recent states.
    measured_pairs: PairMemory,
    /// Per entry of `self_pairs`, its meshes' nearest triangles at the last query.
    pair_witnesses: Vec<PairWitnesses>,
    /// The joint state being judged, when the caller gave it (the memory needs it).
    state: Option<JointVector>,
    /// Self pairs found clear from an earlier measurement instead of measuring them.
    pub pairs_reused: usize,
    /// States screened, and of those the ones the screen left to the validator.
    pub screened: usize,
    pub undecided: usize,
}

impl<'a> StateScreen<'a> {
    /// The screen of `v`'s robot and scene at its clearances; motions are sampled at
    /// `joint_step_rad` / `tool_step_m`.
    #[must_use]
    pub fn new(v: &Validator<'a>, joint_step_rad: f64, tool_step_m: f64) -> Self {
        let world: &ArmWorld<'a> = &v.world;
        let robot = world.robot;
        let model = world.spheres;
        let links = robot.chain.links();
        let n = world.n_capsules().min(model.n_bodies());
        let mut local = SphereSoa::default();
        let mut body_frame = Vec::with_capacity(n);
        let mut body_range = Vec::with_capacity(n);
        let mut local_bounding = Vec::with_capacity(n);
        for (b, cap) in robot.capsules.iter().enumerate().take(n) {
            // Spheres are stored in their chain link's frame; the screen keeps them in the
            // joint frame the link rides on, so a state needs one transform per frame.
            let (frame, frame_from_link) = links.get(cap.link).map_or_else(
                || (DOF + 1, Isometry3::identity()),
                |l| (l.frame.min(DOF), l.frame_from_link),
            );
            body_frame.push(frame);
            let start = local.len();
            for s in model.local_spheres(b) {
                local.push(&(frame_from_link * s.center), s.radius);
            }
            if let Some(last) = model.local_spheres(b).last() {
                while (local.len() - start) % crate::geometry::SPHERE_LANES != 0 {
                    local.push(&(frame_from_link * last.center), last.radius);
                }
            }
            body_range.push(start..local.len());
            let bs = model.bounding_sphere(b);
            let c = frame_from_link * bs.center;
            local_bounding.push(([c.x, c.y, c.z], bs.radius));
        }
        let obstacles: Vec<Obstacle> = world
            .scene
            .obstacles()
            .iter()
            .map(|o| {
                let (lo, hi) = o.raw.aabb();
                let shape = OrientedBox::of(&o.raw).map_or_else(
                    || Shape::Faces(HalfSpaces::of(&o.raw)),
                    |b| {
                        let (axes, center, half) = b.axes_center_half();
                        Shape::Box {
                            axes: axes.map(|a| [a.x, a.y, a.z]),
                            center: [center.x, center.y, center.z],
                            half: *half,
                        }
                    },
                );
                Obstacle {
                    lo: [lo.x, lo.y, lo.z],
                    hi: [hi.x, hi.y, hi.z],
                    shape,
                }
            })
            .collect();
        let body_obstacles: Vec<Vec<usize>> = (0..n)
            .map(|b| {
                (0..obstacles.len())
                    .filter(|&j| !world.contact_allowed(b, j))
                    .collect()
            })
            .collect();
        let checked: Vec<usize> = (0..world.self_pairs.len())
            .filter(|&k| world.self_pairs[k].0 < n && world.self_pairs[k].1 < n)
            .collect();
        let self_pairs: Vec<(usize, usize)> =
            checked.iter().map(|&k| world.self_pairs[k]).collect();
        let measured_pairs = PairMemory::new(self_pairs.len());
        let pair_witnesses = vec![PairWitnesses::default(); self_pairs.len()];
        let empty = |b: usize| body_range[b].is_empty();
        let undecidable = n < world.n_capsules()
            || (0..n).any(|b| empty(b) && !body_obstacles[b].is_empty())
            || self_pairs.iter().any(|&(a, b)| empty(a) || empty(b));
        Self {
            robot,
            body_frame,
            body_range,
            local,
            local_bounding,
            body_obstacles,
            obstacles,
            self_pairs,
            clearance_m: v.settings.clearance_m + SCREEN_MARGIN_M,
            self_clearance_m: v.settings.self_clearance_m + SCREEN_MARGIN_M,
            exact_clearance_m: v.settings.clearance_m,
            exact_self_clearance_m: v.settings.self_clearance_m,
            link_poses: None,
            undecidable,
            joint_step_rad: joint_step_rad.max(1e-6),
            tool_step_m: tool_step_m.max(1e-6),
            world: SphereSoa::default(),
            world_bounding: Vec::new(),
            placed: PlacedSpheres::default(),
            world_pair: checked,
            measured_pairs,
            pair_witnesses,
            state: None,
            pairs_reused: 0,
            screened: 0,
            undecided: 0,
        }
    }

    /// True when the state whose joint frames are `f` is surely free (see [`Self::judge`]).
    /// `world` is the one the screen was made from.
    pub fn surely_free(&mut self, world: &ArmWorld<'_>, f: &[Isometry3; DOF + 1]) -> bool {
        self.judge(world, f) == Verdict::Free
    }

    /// The screen's verdict on the state whose joint frames are `f`: free when every sphere
    /// clears every checked obstacle by more than the clearance and every checked self pair
    /// is apart by more than the self clearance, by the spheres or, for the pairs they cannot
    /// clear, by the validator's own hull (then mesh) query; blocked when that finds a pair closer.
    pub fn judge(&mut self, world: &ArmWorld<'_>, f: &[Isometry3; DOF + 1]) -> Verdict {
        if self.undecidable {
            return Verdict::Undecided;
        }
        self.place(f);
        self.link_poses = None;
        match self.obstacles_clear(world, f) {
            Verdict::Free => self.self_pairs_clear(world, f),
            other => other,
        }
    }

    /// A pair the spheres could not clear, judged on its hull-or-mesh distance `d` (m, the
    /// validator's query) against the validator's clearance `exact` (m).
    fn by_distance(d: f64, exact: f64) -> Verdict {
        if d > exact + SCREEN_MARGIN_M {
            Verdict::Free
        } else if d < exact {
            Verdict::Blocked
        } else {
            Verdict::Undecided
        }
    }

    /// World spheres and bounding centres at frames `f`.
    fn place(&mut self, f: &[Isometry3; DOF + 1]) {
        let mut frames = [RigidMatrix::IDENTITY; DOF + 2];
        for (k, w) in f.iter().enumerate() {
            frames[k] = RigidMatrix::of(w);
        }
        let len = self.local.len();
        for v in [
            &mut self.world.x,
            &mut self.world.y,
            &mut self.world.z,
            &mut self.world.r,
        ] {
            v.resize(len, 0.0);
        }
        self.world.r.copy_from_slice(&self.local.r);
        self.world_bounding.clear();
        for (b, range) in self.body_range.iter().enumerate() {
            let frame = &frames[self.body_frame[b]];
            let (m, t) = (&frame.rotation, &frame.translation);
            let (lx, ly, lz) = (
                &self.local.x[range.clone()],
                &self.local.y[range.clone()],
                &self.local.z[range.clone()],
            );
            let (wx, wy, wz) = (
                &mut self.world.x[range.clone()],
                &mut self.world.y[range.clone()],
                &mut self.world.z[range.clone()],
            );
            for i in 0..lx.len() {
                let (x, y, z) = (lx[i], ly[i], lz[i]);
                wx[i] = m[0][0] * x + m[0][1] * y + m[0][2] * z + t[0];
                wy[i] = m[1][0] * x + m[1][1] * y + m[1][2] * z + t[1];
                wz[i] = m[2][0] * x + m[2][1] * y + m[2][2] * z + t[2];
            }
            self.world_bounding
                .push(frame.apply(self.local_bounding[b].0));
        }
    }

    /// Link–obstacle pairs: AABB cull of the body's bounding sphere, its spheres, then (mesh
    /// robot) the hull query.
    fn obstacles_clear(&mut self, world: &ArmWorld<'_>, f: &[Isometry3; DOF + 1]) -> Verdict {
        let c = self.clearance_m;
        for (b, range) in self.body_range.iter().enumerate() {
            let center = self.world_bounding[b];
            let reach = self.local_bounding[b].1 + c;
            for &j in &self.body_obstacles[b] {
                let o = &self.obstacles[j];
                if aabb_gap_squared(&center, &o.lo, &o.hi) > reach * reach {
                    continue;
                }
                let clear = match &o.shape {
                    Shape::Box { axes, center, half } => {
                        spheres_clear_of_box(&self.world, range.clone(), axes, center, half, c)
                    }
                    Shape::Faces(h) => {
                        distance_bound_spheres_polyhedron(&self.world, range.clone(), h) > c
                    }
                };
                if clear {
                    continue;
                }
                let Some(cm) = &world.robot.collision else {
                    return Verdict::Undecided;
                };
                let poses = self
                    .link_poses
                    .get_or_insert_with(|| cm.link_poses_from_frames(f));
                let exact = self.exact_clearance_m;
                let raw = &world.scene.obstacles()[j].raw;
                // Yes/no at the clearance: the hull's GJK and the mesh layer stop once they
                // prove `cap` (what `by_distance` calls free) instead of measuring on.
                let cap = exact + 2.0 * SCREEN_MARGIN_M;
                let hull = cm.link_obstacle_distance(poses, b, raw, cap);
                // The validator's mesh layer: a hull nearer than the clearance is not yet a
                // refusal where the closed mesh is farther.
                let d = cm.obstacle_distance_within(poses, b, raw, hull, exact, cap);
                match Self::by_distance(d, exact) {
                    Verdict::Free => continue,
                    other => return other,
                }
            }
        }
        Verdict::Free
    }

    /// Checked self pairs: bounding spheres, sphere pairs, the sphere layer's
    /// spheres-against-faces bound, then (mesh robot) the hull query.
    fn self_pairs_clear(&mut self, world: &ArmWorld<'_>, f: &[Isometry3; DOF + 1]) -> Verdict {
        let sc = self.self_clearance_m;
        let mut placed = false;
        for (k, &(a, b)) in self.self_pairs.iter().enumerate() {
            let (ca, cb) = (self.world_bounding[a], self.world_bounding[b]);
            let reach = self.local_bounding[a].1 + self.local_bounding[b].1 + sc;
            let d2: f64 = (0..3).map(|i| (ca[i] - cb[i]) * (ca[i] - cb[i])).sum();
            if d2 > reach * reach {
                continue;
            }
            // A pair one or two joints move: its distance map before the spheres, which
            // seldom clear such neighbours.
            if let Some(q) = &self.state {
                if world.pair_map_bound(self.world_pair[k], q, sc) > sc {
                    continue;
                }
            }
            let (ra, rb) = (self.body_range[a].clone(), self.body_range[b].clone());
            if spheres_apart(&self.world, ra, rb, sc) {
                continue;
            }
            if !placed {
                world.spheres.place(world.robot, f, &mut self.placed);
                placed = true;
            }
            if world
                .sphere_pair_bound(&mut self.placed, a, b, sc)
                .is_some()
            {
                continue;
            }
            let Some(cm) = &world.robot.collision else {
                return Verdict::Undecided;
            };
            let exact = self.exact_self_clearance_m;
            if let Some(q) = &self.state {
                let reach = &world.pair_reach[self.world_pair[k]];
                let remembered = self.measured_pairs.lower_bound(k, reach, q);
                if remembered > exact + SCREEN_MARGIN_M {
                    self.pairs_reused += 1;
                    continue;
                }
            }
            let poses = self
                .link_poses
                .get_or_insert_with(|| cm.link_poses_from_frames(f));
            let hull = cm.pair_distance(poses, a, b, exact + HULL_MARGIN_M);
            // The validator's mesh layer, as for obstacles, up to the screen's own cap.
            let cap = exact + SELF_MESH_CAP_M;
            let witnesses = &mut self.pair_witnesses[k];
            let d = cm.refined_pair_distance(poses, (a, b), hull, exact, cap, witnesses);
            if let Some(q) = self.state {
                self.measured_pairs.remember(k, &q, d);
            }
            match Self::by_distance(d, exact) {
                Verdict::Free => continue,
                other => return other,
            }
        }
        Verdict::Free
    }

    /// The flange pose at `q` (what the motion's tool step is measured on).
    fn tool_pose(&self, q: &JointVector) -> Isometry3 {
        self.robot.chain.joint_frames(q)[DOF] * self.robot.chain.joint6_from_flange()
    }

    /// `q` (within the limits) is free: the screen, else the validator's state check.
    fn state_ok(&mut self, exact: &mut Validator<'_>, q: &JointVector) -> (bool, Isometry3) {
        let f = self.robot.chain.joint_frames(q);
        let tool = f[DOF] * self.robot.chain.joint6_from_flange();
        self.screened += 1;
        self.state = Some(*q);
        let verdict = self.judge(&exact.world, &f);
        self.state = None;
        self.measured_pairs.next_state();
        match verdict {
            Verdict::Free => (true, tool),
            Verdict::Blocked => (false, tool),
            Verdict::Undecided => {
                self.undecided += 1;
                (exact.state_valid(q), tool)
            }
        }
    }

    /// True when the straight motion `qa → qb` is free at the screen's resolution: its ends
    /// within the limits, and free (screen, else `exact`'s state check) at uniform samples no
    /// more than the joint step apart nor farther than the tool step along the flange chord;
    /// ends first, then in bisection order, stopping at the first invalid one. Not a
    /// certificate: between samples nothing is checked.
    pub fn motion_free(
        &mut self,
        exact: &mut Validator<'_>,
        qa: &JointVector,
        qb: &JointVector,
    ) -> bool {
        exact.limit_fault(qa).is_none()
            && self.state_ok(exact, qa).0
            && self.motion_free_from(exact, qa, qb, false)
    }

    /// [`Self::motion_free`] from `qa`, a state already found free (a tree node: the RRT
    /// asks every motion from one), and so not judged again; likewise `qb` when `qb_free`.
    /// A tree's extension re-screened its known node every time (a sixth of its states).
    pub fn motion_free_from(
        &mut self,
        exact: &mut Validator<'_>,
        qa: &JointVector,
        qb: &JointVector,
        qb_free: bool,
    ) -> bool {
        if exact.limit_fault(qa).is_some() || exact.limit_fault(qb).is_some() {
            return false;
        }
        let tool_a = self.tool_pose(qa);
        let (ok_b, tool_b) = if qb_free {
            (true, self.tool_pose(qb))
        } else {
            self.state_ok(exact, qb)
        };
        if !ok_b {
            return false;
        }
        let max_dq = (0..DOF).map(|k| (qb[k] - qa[k]).abs()).fold(0.0, f64::max);
        let chord = (tool_b.translation.vector - tool_a.translation.vector).norm();
        let steps = (max_dq / self.joint_step_rad)
            .max(chord / self.tool_step_m)
            .ceil()
            .clamp(1.0, 1e6);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = steps as usize;
        bisection_order(n).all(|i| {
            #[allow(clippy::cast_precision_loss)]
            let t = i as f64 / n as f64;
            let q: JointVector = std::array::from_fn(|k| qa[k] + t * (qb[k] - qa[k]));
            self.state_ok(exact, &q).0
        })
    }
}

/// The interior indices `1..n` of `n` uniform steps, coarsest first: `n/2`-ish, then the
/// quarters, ... (each `i = odd · 2^k` once, larger `k` first), so a blocked stretch is found
/// after few samples.
fn bisection_order(n: usize) -> impl Iterator<Item = usize> {
    let top = n.next_power_of_two();
    std::iter::successors(Some(top / 2), |&s| (s > 1).then_some(s / 2))
        .filter(|&s| s > 0)
        .flat_map(move |s| (s..n).step_by(2 * s))
}

/// Squared distance from `p` to the box `[lo, hi]` (0 inside).
#[inline]
fn aabb_gap_squared(p: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let g = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
            g * g
        })
        .sum()
}

#[inline(always)]
fn pos(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        0.0
    }
}

/// Every sphere of `range` farther than `c` from the box (in its frame: the clamp, squared).
#[inline]
fn spheres_clear_of_box(
    s: &SphereSoa,
    range: std::ops::Range<usize>,
    axes: &[[f64; 3]; 3],
    center: &[f64; 3],
    half: &[f64; 3],
    c: f64,
) -> bool {
    let (xs, ys, zs, rs) = (
        &s.x[range.clone()],
        &s.y[range.clone()],
        &s.z[range.clone()],
        &s.r[range],
    );
    let [a0, a1, a2] = axes;
    for (((x, y), z), r) in xs
        .chunks_exact(4)
        .zip(ys.chunks_exact(4))
        .zip(zs.chunks_exact(4))
        .zip(rs.chunks_exact(4))
    {
        let mut all = true;
        for k in 0..4 {
            let (dx, dy, dz) = (x[k] - center[0], y[k] - center[1], z[k] - center[2]);
            let o0 = pos((a0[0] * dx + a0[1] * dy + a0[2] * dz).abs() - half[0]);
            let o1 = pos((a1[0] * dx + a1[1] * dy + a1[2] * dz).abs() - half[1]);
            let o2 = pos((a2[0] * dx + a2[1] * dy + a2[2] * dz).abs() - half[2]);
            let reach = r[k] + c;
            all &= o0 * o0 + o1 * o1 + o2 * o2 > reach * reach;
        }
        if !all {
            return false;
        }
    }
    true
}

/// Every sphere of `ra` apart from every sphere of `rb` by more than `sc` (squared).
#[inline]
fn spheres_apart(
    s: &SphereSoa,
    ra: std::ops::Range<usize>,
    rb: std::ops::Range<usize>,
    sc: f64,
) -> bool {
    let (bx, by, bz, br) = (
        &s.x[rb.clone()],
        &s.y[rb.clone()],
        &s.z[rb.clone()],
        &s.r[rb],
    );
    for i in ra {
        let (x, y, z, r) = (s.x[i], s.y[i], s.z[i], s.r[i] + sc);
        for (((bx, by), bz), br) in bx
            .chunks_exact(4)
            .zip(by.chunks_exact(4))
            .zip(bz.chunks_exact(4))
            .zip(br.chunks_exact(4))
        {
            let mut all = true;
            for k in 0..4 {
                let (dx, dy, dz) = (x - bx[k], y - by[k], z - bz[k]);
                let reach = r + br[k];
                all &= dx * dx + dy * dy + dz * dz > reach * reach;
            }
            if !all {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::ValidationSettings;
    use crate::geometry::{ConvexPolyhedron, Scene, SceneAcm};
    use crate::math::{Point3, Rotation3, Vector3};
    use rand::{Rng, SeedableRng};

    use crate::arm::link_distance::tests::ur5_robotiq;

    fn board(c: [f64; 3], s: [f64; 3], yaw: f64) -> ConvexPolyhedron {
        ConvexPolyhedron::from_box(
            &Point3::from(c),
            &Vector3::from(s),
            &Rotation3::from_euler_angles(0.0, 0.0, yaw),
        )
        .unwrap()
    }

    /// Scenes of the realistic benchmark's kinds around the UR5 base (a bookshelf, a table
    /// with a shelf under it, a rotated cage), each with the pedestal column under the base
    /// that the scene's matrix lets the base touch (the upper arm passes it a few cm away).
    fn realistic_scenes(robot: &RobotModel) -> Vec<(&'static str, Scene)> {
        let z0 = robot.chain.joint_frames(&[0.0; DOF])[0].translation.z;
        let board = |c: [f64; 3], s: [f64; 3], yaw: f64| board([c[0], c[1], c[2] + z0], s, yaw);
        let mut shelf: Vec<ConvexPolyhedron> = [0.1, 0.4, 0.7, 1.0]
            .iter()
            .map(|&z| board([0.0, 0.7, z], [0.8, 0.3, 0.02], 0.0))
            .collect();
        shelf.push(board([-0.4, 0.7, 0.55], [0.02, 0.3, 1.1], 0.0));
        shelf.push(board([0.4, 0.7, 0.55], [0.02, 0.3, 1.1], 0.0));
        let table = vec![
            board([0.6, 0.0, -0.05], [0.7, 1.2, 0.04], 0.0),
            board([0.6, 0.0, -0.35], [0.7, 1.2, 0.02], 0.0),
            board([0.55, 0.2, 0.05], [0.06, 0.06, 0.16], 0.4),
        ];
        let yaw: f64 = -0.31;
        let (cx, cy) = (0.3, -0.6);
        let at = |dx: f64, dy: f64| {
            let (s, c) = yaw.sin_cos();
            [cx + c * dx - s * dy, cy + s * dx + c * dy]
        };
        let mut cage = vec![board([cx, cy, -0.1], [0.9, 0.84, 0.04], yaw)];
        for (dx, dy) in [(-0.3, -0.4), (0.3, -0.4), (-0.3, 0.4), (0.3, 0.4)] {
            let [x, y] = at(dx, dy);
            cage.push(board([x, y, 0.16], [0.03, 0.03, 0.48], yaw));
        }
        for dy in [-0.4, 0.4] {
            let [x, y] = at(0.0, dy);
            cage.push(board([x, y, 0.4], [0.6, 0.03, 0.03], yaw));
        }
        let base = crate::arm::body_name(robot, 0).to_owned();
        [("bookshelf", shelf), ("table", table), ("cage", cage)]
            .into_iter()
            .map(|(name, mut boxes)| {
                boxes.push(board([0.0, 0.0, -0.46], [0.4, 0.4, 0.92], 0.0));
                let n = boxes.len();
                let mut names: Vec<String> = (0..n - 1).map(|i| format!("o{i}")).collect();
                names.push("pedestal".to_owned());
                let acm = SceneAcm::new(
                    &[base.clone(), "pedestal".to_owned()],
                    &[vec![false, true], vec![true, false]],
                    &[],
                    &[],
                )
                .unwrap();
                let scene = Scene::new(boxes, 0.0)
                    .unwrap()
                    .with_names_and_acm(names, acm)
                    .unwrap();
                (name, scene)
            })
            .collect()
    }

    /// Over `n` random states within the limits (and within ±3.2 rad): asserts the screen
    /// says "free" only where `v` accepts and "blocked" only where it refuses; returns (states `v` accepts, of them the ones the
    /// screen decided).
    fn screen_against_validator(
        robot: &RobotModel,
        v: &mut Validator<'_>,
        n: usize,
        seed: u64,
    ) -> (usize, usize) {
        let mut screen = StateScreen::new(v, 0.1, 0.05);
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut free, mut decided) = (0, 0);
        for _ in 0..n {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.2)..lims[i].1.min(3.2)));
            let verdict = screen.judge(&v.world, &robot.chain.joint_frames(&q));
            let fault = v.state_fault(&q);
            let says_free = verdict == Verdict::Free;
            assert!(
                !says_free || fault.is_none(),
                "{q:?}: screened free, {fault:?}"
            );
            assert!(
                verdict != Verdict::Blocked || fault.is_some(),
                "{q:?}: blocked, but valid"
            );
            free += usize::from(fault.is_none());
            decided += usize::from(says_free);
        }
        (free, decided)
    }

    /// The screen never calls free a state the validator refuses (nor blocked one it
    /// accepts), on the UR5 + Robotiq with its meshes in realistic scenes at two clearances,
    /// and decides most free states (all 2,079 of 9,000 random states here).
    #[test]
    fn never_free_where_the_validator_refuses_realistic() {
        let robot = ur5_robotiq();
        for (name, scene) in realistic_scenes(&robot) {
            for clearance_m in [0.0, 0.02] {
                screened_soundly(&robot, &scene, clearance_m, name, 1500, 7);
            }
        }
    }

    /// [`screen_against_validator`] on `n` states of `scene` at `clearance_m`, asserting
    /// that a tenth of them are free and the screen decides at least half of those.
    fn screened_soundly(
        robot: &RobotModel,
        scene: &Scene,
        clearance_m: f64,
        name: &str,
        n: usize,
        seed: u64,
    ) {
        let settings = ValidationSettings {
            clearance_m,
            ..ValidationSettings::default()
        };
        let mut v = Validator::new(ArmWorld::new(robot, scene), settings);
        let (free, decided) = screen_against_validator(robot, &mut v, n, seed);
        eprintln!("{name} c={clearance_m}: screen decided {decided} of {free} free states");
        assert!(free * 10 > n, "{name}: only {free} free states");
        assert!(
            decided * 10 >= free * 5,
            "{name}: decided {decided} of {free}"
        );
    }

    /// bookshelf_thin_003's end where the forearm and wrist_2 hulls overlap but their closed
    /// meshes are apart: the validator accepts it, so the screen must not call it blocked
    /// (the RRT could not leave it), and the motions leaving it screen as free.
    #[test]
    fn hulls_touching_where_the_meshes_do_not_is_not_blocked() {
        let robot = ur5_robotiq();
        let empty = Scene::new(Vec::new(), 0.0).unwrap();
        let mut v = Validator::new(ArmWorld::new(&robot, &empty), ValidationSettings::default());
        let mut screen = StateScreen::new(&v, 0.1, 0.05);
        let ends = crate::arm::validate::mesh_tests::BOOKSHELF_THIN_003_ENDS;
        let mut seen_overlap = false;
        for q in ends {
            let cm = robot.collision.as_ref().unwrap();
            let poses = cm.link_poses(&robot.chain, &q);
            let hull_overlap = cm
                .pair_indices()
                .iter()
                .any(|&(a, b)| cm.pair_distance(&poses, a, b, 1.0) < 0.0);
            seen_overlap |= hull_overlap;
            assert!(v.state_fault(&q).is_none(), "{q:?}");
            let verdict = screen.judge(&v.world, &robot.chain.joint_frames(&q));
            assert_ne!(verdict, Verdict::Blocked, "{q:?}");
        }
        assert!(seen_overlap, "one end's hulls overlap");
        assert!(screen.motion_free(&mut v, &ends[0], &ends[0]));
    }

    /// Along random walks of 0.02-0.1 rad steps from bookshelf_thin_003's ends (where the
    /// forearm and wrist_2 hulls overlap and only their meshes are apart), in an empty scene
    /// and a shelf: the screen (its remembered self pairs included) says free exactly where the
    /// validator accepts, and it does reuse measured pairs.
    #[test]
    fn remembered_self_pairs_keep_the_validators_verdict() {
        let robot = ur5_robotiq();
        let ends = crate::arm::validate::mesh_tests::BOOKSHELF_THIN_003_ENDS;
        let empty = Scene::new(Vec::new(), 0.0).unwrap();
        let (_, shelf) = realistic_scenes(&robot).swap_remove(0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(43);
        let lims = robot.chain.position_limits();
        let (mut reused, mut valid, mut invalid) = (0, 0, 0);
        for scene in [&empty, &shelf] {
            let mut v = Validator::new(ArmWorld::new(&robot, scene), ValidationSettings::default());
            let mut screen = StateScreen::new(&v, 0.1, 0.05);
            for q0 in ends {
                let mut q = q0;
                for step in 0..300 {
                    let len = [0.02, 0.05, 0.1][step % 3];
                    q = std::array::from_fn(|i| {
                        (q[i] + len * rng.gen_range(-1.0..1.0)).clamp(lims[i].0, lims[i].1)
                    });
                    let by_screen = screen.state_ok(&mut v, &q).0;
                    let by_validator = v.state_fault(&q).is_none();
                    assert_eq!(by_screen, by_validator, "{q:?}");
                    valid += usize::from(by_validator);
                    invalid += usize::from(!by_validator);
                    if !by_validator {
                        q = q0;
                    }
                }
            }
            reused += screen.pairs_reused;
        }
        eprintln!("{valid} valid, {invalid} invalid, {reused} pairs reused");
        assert!(
            valid > 300 && invalid > 0 && reused > 100,
            "{valid} {invalid} {reused}"
        );
    }

    /// The same on the AUBO-i10's capsules in the paper's two case scenes.
    #[test]
    fn never_free_where_the_validator_refuses_paper_cases() {
        let robot = RobotModel::aubo_i10();
        for case in [1, 2] {
            let scene = crate::plan::tests::case_scene(case);
            let name = format!("paper case {case}");
            screened_soundly(&robot, &scene, 0.0, &name, 3000, 8);
        }
    }

    /// Near an obstacle the screen is undecided, not "free"; far from everything it decides.
    #[test]
    fn undecided_at_contact_decided_far_away() {
        let robot = RobotModel::aubo_i10();
        let q: JointVector = [0.3, -0.4, 1.2, 0.2, 1.0, 0.0];
        let f = robot.chain.joint_frames(&q);
        let tool = (f[DOF] * robot.chain.joint6_from_flange())
            .translation
            .vector;
        let at_tool = Scene::new(
            vec![board([tool.x, tool.y, tool.z], [0.05, 0.05, 0.05], 0.0)],
            0.0,
        )
        .unwrap();
        let far = Scene::new(vec![board([5.0, 5.0, 5.0], [0.1, 0.1, 0.1], 0.0)], 0.0).unwrap();
        let s = ValidationSettings::default();
        let v = Validator::new(ArmWorld::new(&robot, &at_tool), s);
        let mut v_far = Validator::new(ArmWorld::new(&robot, &far), s);
        assert!(!StateScreen::new(&v, 0.1, 0.05).surely_free(&v.world, &f));
        assert!(v_far.state_valid(&q));
        assert!(StateScreen::new(&v_far, 0.1, 0.05).surely_free(&v_far.world, &f));
    }

    /// A motion through an obstacle is refused after few samples (bisection order), a free
    /// one is sampled at the joint step, and ends out of the limits are refused.
    #[test]
    fn motions_sample_uniformly_and_stop_early() {
        let robot = RobotModel::aubo_i10();
        let scene = crate::plan::tests::case_scene(1);
        let (qa, qb) = crate::plan::tests::case_q(1);
        let mut v = Validator::new(ArmWorld::new(&robot, &scene), ValidationSettings::default());
        let mut screen = StateScreen::new(&v, 0.1, 0.05);
        assert!(!screen.motion_free(&mut v, &qa, &qb));
        let blocked = screen.screened;
        let max_dq = (0..DOF).map(|k| (qb[k] - qa[k]).abs()).fold(0.0, f64::max);
        assert!(blocked < (max_dq / 0.1).ceil() as usize, "{blocked} states");
        let mut near = qa;
        near[0] += 0.35;
        screen.screened = 0;
        assert!(screen.motion_free(&mut v, &qa, &near));
        assert!(screen.screened >= 5, "{} states", screen.screened);
        let mut out = qa;
        out[1] = 10.0;
        assert!(!screen.motion_free(&mut v, &qa, &out));
    }

    #[test]
    fn bisection_order_visits_each_interior_index_once() {
        for n in 1..70 {
            let order: Vec<usize> = bisection_order(n).collect();
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (1..n).collect::<Vec<_>>(), "n = {n}");
            if n > 2 {
                assert_eq!(order[0], n.next_power_of_two() / 2);
            }
        }
    }
}
