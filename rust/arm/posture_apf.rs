//! Posture adjustment by an artificial potential field on the tool orientation (§3.2-3.3,
//! Eq. 21-31).
//!
//! What is implemented, per node of the flange path (Fig. 8):
//! - `U` (Eq. 21-22) sums, per link, `½ k_r (1/x − 1/d_0)²` of its nearest obstacle's
//!   slack `x` = distance − required clearance (paper: one term per obstacle, its nearest
//!   link, Eq. 19), plus the same term on the self-collision pairs the validator checks
//!   (range `d0_self_m`; not in the paper). Below `x` = 1 mm the term is continued by its
//!   tangent (the paper's is infinite at contact), so deeper violations still cost more.
//! - The link's shape: for a robot read with meshes its convex hulls (the nearest pair and
//!   its witness points, [`ArmWorld::nearest_obstacle_on_hulls`]; the bounding capsule only
//!   as the cheap bound in front), so `d_0` triggers on the real link, not on a capsule
//!   centimetres fatter; for the capsule built-ins (or `on_hulls` off) the capsule.
//! - The gradient is Eq. 24-26: `∂U/∂q = Σ dU/dx · nᵀ J*(q)` with the point Jacobian at each
//!   link's witness point (on the hull, or the capsule axis's closest point), mapped to the
//!   tool by a damped `J_X^{-T}`; its orientation rows are `∂U/∂(α, β, γ)` (small rotations
//!   about the world x, y, z axes). Self-collision terms are in `U` (so in the acceptance
//!   test) but not in this gradient. A hull's distance is not smooth where a face is
//!   parallel to the obstacle's (any tilt brings a corner nearer): there the acceptance test
//!   refuses the step and the walk moves on.
//! - The step (Eq. 27-28, 31) is `δ = −∂U/∂(α, β, γ)` in rad, so `k_r` is the step gain;
//!   it is shrunk uniformly when a component exceeds `ε_α, ε_β, ε_γ`. With the default
//!   `k_r` = 1 and `d_0` = 2 cm the gradient exceeds the bounds almost everywhere inside
//!   `d_0`, so steps are mostly capped; smaller gains give gradient-proportional steps.
//! - Departure from Eq. 29-30: instead of `δQ = J⁻¹ δX` (which drifts the flange off the
//!   path to first order), the turned orientation is solved by closed-form IK at the node's
//!   exact position on the branch nearest the previous node. A step is accepted only if `U`
//!   decreases (halved up to 5 times otherwise).
//! - The orientation is carried between nodes as an offset from the start-goal slerp,
//!   decayed each node and bounded by `cap` (zero at the goal, so the goal pose is met).
//!
//! Chosen over forward differences through the IK (the former planner variant) by
//! measurement: identical success on Table VII and the UR5 scenes, half the posture-stage
//! time (benches/RESULTS.md, "APF: Jacobian gradient vs IK finite differences").

use nalgebra::{Matrix6, UnitQuaternion, Vector3, Vector6};

use super::link_distance::ArmWorld;
use crate::geometry::distance_capsule_capsule;
use crate::kinematics::{JointVector, WorldCapsule, DOF};
use crate::math::{Isometry3, Point3};
use crate::robot::{CollisionModel, Gap};

/// Settings of the potential field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfSettings {
    /// Gain `k_r` (Eq. 21), also the step gain: a step turns the tool by `−∂U/∂(α, β, γ)` rad
    /// until Eq. 31 caps it, so a larger `k_r` takes larger steps far from the obstacles.
    pub k_r: f64,
    /// Repulsive range `d_0` (m) beyond the required clearance.
    pub d0_m: f64,
    /// `ε_α, ε_β, ε_γ` (rad), Eq. 31.
    pub max_delta: [f64; 3],
    /// Accepted steps per node before moving on.
    pub max_steps: usize,
    /// Damping λ of the least-squares `J_X^{-T}` (Eq. 26).
    pub damping: f64,
    /// Repulsive range of the self-collision pairs (m, surface to surface).
    pub d0_self_m: f64,
    /// Largest joint change (rad, any joint) between consecutive path nodes that
    /// [`adjust_orientation_offset`] accepts (keeps the IK branch continuous).
    pub node_jump_rad: f64,
    /// Largest swing of joints 4 and 6 between nodes when no solution is within
    /// `node_jump_rad` (crossing near the wrist singularity).
    pub wrist_jump_rad: f64,
    /// Bound on the orientation offset from the reference (rad, rotation angle).
    pub max_offset_rad: f64,
    /// Factor the offset is multiplied by at each new node before adjusting (decay back to
    /// the reference orientation once the links are clear).
    pub offset_decay: f64,
    /// The offset is also bounded by this × the remaining flange path length (rad/m), so it
    /// is zero at the goal and the goal pose is met exactly.
    pub offset_per_remaining_m: f64,
    /// A robot read with meshes is measured on its convex hulls (witness points of each
    /// link's nearest pair); off, on its bounding capsules. Capsule robots: no effect.
    pub on_hulls: bool,
}

impl Default for ApfSettings {
    fn default() -> Self {
        Self {
            k_r: 1.0,
            d0_m: 0.02,
            max_delta: [0.2, 0.2, 0.1],
            max_steps: 4,
            damping: 0.02,
            d0_self_m: 0.03,
            node_jump_rad: 0.2,
            wrist_jump_rad: 3.2,
            max_offset_rad: 0.8,
            offset_decay: 0.8,
            offset_per_remaining_m: 8.0,
            on_hulls: true,
        }
    }
}

/// Below this slack (m) Eq. 21 is continued by its tangent, so `U` stays finite and keeps
/// growing (linearly) with the depth of a violation.
const SLACK_FLOOR_M: f64 = 1e-3;

/// One repulsive term of Eq. 21 on a slack `x` (distance beyond the required clearance) and
/// its derivative `dU/dx` (Eq. 24's factor).
fn repulsive(x: f64, d0: f64, k_r: f64) -> (f64, f64) {
    if x >= d0 {
        return (0.0, 0.0);
    }
    let xe = x.max(SLACK_FLOOR_M);
    let e = 1.0 / xe - 1.0 / d0;
    let slope = -k_r * e / (xe * xe);
    (0.5 * k_r * e * e + slope * (x - xe), slope)
}

/// One link's term of Eq. 24 at a configuration: the witness point of its nearest obstacle
/// pair, the direction that moves it away, and `dU/dx` there.
#[derive(Debug, Clone, Copy)]
struct Pull {
    link: usize,
    point: Point3,
    outward: Vector3<f64>,
    slope: f64,
}

/// The field at one configuration: `U` (Eq. 21-22) and what its gradient differentiates,
/// measured once (a step's acceptance test measures the state the next gradient starts at).
#[derive(Debug, Clone)]
struct FieldAt {
    u: f64,
    pulls: Vec<Pull>,
    frames: [Isometry3; DOF + 1],
}

/// The potential `U` (Eq. 21-22) at `q`: per link capsule, its nearest obstacle's slack over
/// `clearance_m` within `d_0`; plus the self-collision pairs the validator checks, within
/// `d0_self_m` (surface to surface).
pub fn clearance_potential(
    world: &ArmWorld<'_>,
    q: &JointVector,
    clearance_m: f64,
    s: &ApfSettings,
    caps: &mut Vec<WorldCapsule>,
) -> f64 {
    field_at(world, q, clearance_m, s, caps).u
}

/// [`clearance_potential`] with the obstacle pulls of Eq. 24 (`caps` left at `q`).
fn field_at(
    world: &ArmWorld<'_>,
    q: &JointVector,
    clearance_m: f64,
    s: &ApfSettings,
    caps: &mut Vec<WorldCapsule>,
) -> FieldAt {
    let frames = world.robot.chain.joint_frames(q);
    caps.resize(
        world.robot.capsules.len(),
        (Point3::origin(), Point3::origin(), 0.0),
    );
    world.robot.capsules_world_from_frames(&frames, caps);
    let mut field = FieldAt {
        u: 0.0,
        pulls: Vec::new(),
        frames,
    };
    let cutoff = clearance_m + s.d0_m;
    if let Some(cm) = hull_model(world, s) {
        hull_field(world, cm, clearance_m, s, caps, &mut field);
        return field;
    }
    for (c, cap) in caps.iter().enumerate() {
        // The nearest exact distance, and the last pair found within the running bound
        // (its witnesses: the pull).
        let mut best = f64::INFINITY;
        let mut nearest = None;
        for j in 0..world.scene.len() {
            if world.contact_allowed(c, j) {
                continue;
            }
            let bound = best.min(cutoff);
            let (d, exact) = world.capsule_obstacle(c, cap, j, bound);
            if exact {
                if d.distance <= bound {
                    nearest = Some(d);
                }
                best = best.min(d.distance);
            }
        }
        if !best.is_finite() {
            continue;
        }
        let (u, slope) = repulsive(best - clearance_m, s.d0_m, s.k_r);
        field.u += u;
        let Some(d) = nearest else { continue };
        let mut n = d.point_on_link - d.point_on_obstacle;
        let len = n.norm();
        if slope == 0.0 || len < 1e-12 {
            continue;
        }
        n /= len;
        if d.distance + cap.2 < 0.0 {
            n = -n; // the capsule's axis is inside the obstacle: out is the other way
        }
        field.pulls.push(Pull {
            link: world.robot.capsules[c].link,
            point: d.point_on_link,
            outward: n,
            slope,
        });
    }
    for &(a, b) in &world.apf_self_pairs {
        field.u += repulsive(
            distance_capsule_capsule(&caps[a], &caps[b]),
            s.d0_self_m,
            s.k_r,
        )
        .0;
    }
    field
}

/// The hulls the field measures: a robot read with meshes, unless `on_hulls` is off.
fn hull_model<'w>(world: &ArmWorld<'w>, s: &ApfSettings) -> Option<&'w CollisionModel> {
    world.robot.collision.as_ref().filter(|_| s.on_hulls)
}

/// [`field_at`] on the hulls: per link its nearest obstacle on its hulls
/// ([`ArmWorld::nearest_obstacle_on_hulls`]); per self pair the hull distance where the
/// bounding capsules (which contain the hulls) are within `d0_self_m`. `caps` are at the
/// field's configuration.
fn hull_field(
    world: &ArmWorld<'_>,
    cm: &CollisionModel,
    clearance_m: f64,
    s: &ApfSettings,
    caps: &[WorldCapsule],
    field: &mut FieldAt,
) {
    let poses = cm.link_poses_from_frames(&field.frames);
    let cutoff = clearance_m + s.d0_m;
    for (c, cap) in caps.iter().enumerate() {
        if let Some(p) = world.nearest_obstacle_on_hulls(cm, &poses, c, cap, cutoff) {
            let (u, slope) = repulsive(p.gap.distance_m - clearance_m, s.d0_m, s.k_r);
            field.u += u;
            if let (Some(n), true) = (outward(&p.gap), slope != 0.0) {
                field.pulls.push(Pull {
                    link: world.robot.capsules[c].link,
                    point: p.gap.point_a,
                    outward: n,
                    slope,
                });
            }
        }
    }
    for &(a, b) in &world.apf_self_pairs {
        let bound = distance_capsule_capsule(&caps[a], &caps[b]);
        if bound < s.d0_self_m {
            let d = cm.pair_distance(&poses, a, b, s.d0_self_m);
            field.u += repulsive(d, s.d0_self_m, s.k_r).0;
        }
    }
}

/// The unit direction that moves the link's witness point away from the obstacle (the
/// signed distance's gradient): from the obstacle's witness to the link's when apart, the
/// other way when they overlap (EPA's witnesses are the deepest points). `None` at exact
/// touching, where it is undefined.
fn outward(gap: &Gap) -> Option<Vector3<f64>> {
    let v = gap.point_a - gap.point_b;
    let len = v.norm();
    if len < 1e-12 {
        return None;
    }
    Some(if gap.distance_m < 0.0 {
        -v / len
    } else {
        v / len
    })
}

/// `∂U/∂θ` (world-frame small rotation of the tool, flange position held) by Eq. 24-26:
/// `∂U/∂q = Σ_c dU/dx_c · n_cᵀ J_c*(q)` over each link's pull (its nearest obstacle point),
/// mapped to the tool by `J_X^{-T}` (damped) and restricted to its orientation rows.
fn jacobian_gradient(world: &ArmWorld<'_>, field: &FieldAt, s: &ApfSettings) -> Vector3<f64> {
    let chain = &world.robot.chain;
    let f = &field.frames;
    let mut grad_q = Vector6::zeros();
    for p in &field.pulls {
        if let Ok(jp) = chain.point_jacobian_from_frames(f, p.link, &p.point) {
            grad_q += (jp.transpose() * p.outward) * p.slope;
        }
    }
    let flange = f[DOF] * chain.joint6_from_flange();
    let jx = chain.jacobian_from_frames(f, &flange.translation.vector);
    let jtj = jx.transpose() * jx + Matrix6::identity() * (s.damping * s.damping);
    let fx = match jtj.cholesky() {
        Some(ch) => jx * ch.solve(&grad_q),
        None => return Vector3::zeros(),
    };
    Vector3::new(fx[3], fx[4], fx[5])
}

/// The step of Eq. 27-28/31: `−k·g` with `g = ∂U/∂θ` (its scale is `k_r`'s), shrunk
/// uniformly when a component would exceed its bound `ε`.
fn bounded_step(g: &Vector3<f64>, max_delta: &[f64; 3]) -> Vector3<f64> {
    let scale = (0..3)
        .filter(|&k| g[k].abs() > 0.0)
        .map(|k| max_delta[k] / g[k].abs())
        .fold(1.0, f64::min);
    -g * scale
}

/// The outcome of [`adjust_orientation_offset`] at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetOutcome {
    /// The configuration at the node (flange exactly at the node's position).
    pub q: JointVector,
    /// The orientation offset used (rotation vector, world frame; `R = exp(offset) R_ref`).
    pub offset: Vector3<f64>,
    /// Accepted APF steps.
    pub steps: usize,
    /// `U` at `q` (0: every link farther than `d_0` beyond the clearance).
    pub potential: f64,
}

/// Posture adjustment at one flange node (Fig. 8): the tool orientation is the reference
/// `r_ref` turned by an offset carried from the previous node (decayed by `offset_decay`);
/// while `U > 0`, up to `max_steps` bounded steps along `−∂U/∂(α, β, γ)` (module doc) lower
/// it. Every configuration is the IK branch nearest `q_prev` and must lie within
/// `node_jump_rad` of it. The offset norm is kept ≤ `cap`. `None` when no such IK solution
/// exists even at the carried offset.
#[allow(clippy::too_many_arguments)]
pub fn adjust_orientation_offset(
    world: &ArmWorld<'_>,
    q_prev: &JointVector,
    position: &Point3,
    r_ref: &UnitQuaternion<f64>,
    offset: &Vector3<f64>,
    cap: f64,
    clearance_m: f64,
    s: &ApfSettings,
    caps: &mut Vec<WorldCapsule>,
) -> Option<OffsetOutcome> {
    let chain = &world.robot.chain;
    let clip = |o: Vector3<f64>| {
        let n = o.norm();
        if n > cap {
            o * (cap / n)
        } else {
            o
        }
    };
    // Strict: every joint within `node_jump_rad`. Relaxed (only when the strict bound has no
    // solution even at the carried offset): joints 4 and 6 may swing by up to
    // `wrist_jump_rad`, which is what crossing close to the wrist singularity (q5 ≈ 0)
    // takes; the straight joint motion is validated like any other.
    let mut relaxed = false;
    let wrist = s.node_jump_rad / s.wrist_jump_rad;
    let jump_weight = [[1.0; DOF], [1.0, 1.0, 1.0, wrist, 1.0, wrist]];
    let eval = |o: &Vector3<f64>,
                relaxed: bool,
                caps: &mut Vec<WorldCapsule>|
     -> Option<(JointVector, FieldAt)> {
        let o = clip(*o);
        let target = Isometry3::from_parts(
            (*position).into(),
            UnitQuaternion::from_scaled_axis(o) * r_ref,
        );
        let q = chain
            .ik_nearest(
                &target,
                q_prev,
                &jump_weight[usize::from(relaxed)],
                s.node_jump_rad,
            )
            .ok()??;
        let field = field_at(world, &q, clearance_m, s, caps);
        Some((q, field))
    };
    let mut o = clip(offset * s.offset_decay);
    let mut best = None;
    for r in [false, true] {
        relaxed = r;
        best = eval(&o, relaxed, caps);
        if best.as_ref().is_none_or(|(_, f)| f.u > 0.0) {
            let o2 = clip(*offset);
            if let Some((q2, f2)) = eval(&o2, relaxed, caps) {
                if best.as_ref().is_none_or(|(_, f)| f2.u < f.u) {
                    best = Some((q2, f2));
                    o = o2;
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    let (mut q, mut field) = best?;
    let mut steps = 0;
    while field.u > 0.0 && steps < s.max_steps {
        let g = jacobian_gradient(world, &field, s);
        if !g.iter().all(|x| x.is_finite()) || g.amax() == 0.0 {
            break;
        }
        let step = bounded_step(&g, &s.max_delta);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..5 {
            let d = step * alpha;
            // Eq. 28: the orientation turned by (δα, δβ, δγ) about the world axes.
            let on = (UnitQuaternion::from_scaled_axis(d) * UnitQuaternion::from_scaled_axis(o))
                .scaled_axis();
            if let Some((q2, f2)) = eval(&on, relaxed, caps) {
                if f2.u < field.u {
                    o = on;
                    q = q2;
                    field = f2;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
        steps += 1;
    }
    Some(OffsetOutcome {
        q,
        offset: clip(o),
        steps,
        potential: field.u,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexPolyhedron, Scene};
    use crate::kinematics::RobotModel;
    use crate::plan::tests::{case_q, case_scene};

    const CLEARANCE_M: f64 = 0.015;
    /// Larger than any rotation vector: the offset is never clipped.
    const NO_CAP: f64 = 4.0;

    /// The first configuration on paper case `case`'s straight joint path with a link inside
    /// `d_0` beyond the clearance but clear of the clearance itself.
    fn near_node(world: &ArmWorld<'_>, case: u8) -> JointVector {
        let (qs, qg) = case_q(case);
        let mut caps = Vec::new();
        (0..=400)
            .map(|k| {
                let t = f64::from(k) / 400.0;
                std::array::from_fn(|i| qs[i] + (qg[i] - qs[i]) * t)
            })
            .find(|q| {
                let u =
                    clearance_potential(world, q, CLEARANCE_M, &ApfSettings::default(), &mut caps);
                u > 0.0 && world.min_obstacle_distance(&caps, f64::INFINITY) > CLEARANCE_M
            })
            .expect("the paper case passes near an obstacle")
    }

    /// [`adjust_orientation_offset`] at `q`'s own flange pose, `offset` carried into it.
    fn adjust(
        world: &ArmWorld<'_>,
        q: &JointVector,
        offset: &Vector3<f64>,
        cap: f64,
        s: &ApfSettings,
    ) -> OffsetOutcome {
        let pose = world.robot.chain.fk(q);
        let r_ref = UnitQuaternion::from_scaled_axis(-offset) * pose.rotation;
        let position = Point3::from(pose.translation.vector);
        let mut caps = Vec::new();
        adjust_orientation_offset(
            world,
            q,
            &position,
            &r_ref,
            offset,
            cap,
            CLEARANCE_M,
            s,
            &mut caps,
        )
        .expect("an IK solution at the node's own pose")
    }

    fn one_step(k_r: f64) -> ApfSettings {
        ApfSettings {
            k_r,
            max_steps: 1,
            offset_decay: 1.0,
            ..ApfSettings::default()
        }
    }

    /// The rotation one call applied (Eq. 28 composes it on the left).
    fn applied(before: &Vector3<f64>, after: &Vector3<f64>) -> Vector3<f64> {
        (UnitQuaternion::from_scaled_axis(*after)
            * UnitQuaternion::from_scaled_axis(*before).inverse())
        .scaled_axis()
    }

    #[test]
    fn every_step_keeps_the_eq31_bounds_and_lowers_u() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let scene = case_scene(case);
            let world = ArmWorld::new(&robot, &scene);
            for k_r in [1e-7, 1e-5, 1.0, 100.0] {
                let s = one_step(k_r);
                let mut q = near_node(&world, case);
                let mut caps = Vec::new();
                let mut u = clearance_potential(&world, &q, CLEARANCE_M, &s, &mut caps);
                let mut offset = Vector3::zeros();
                let mut accepted = 0;
                for _ in 0..15 {
                    let o = adjust(&world, &q, &offset, NO_CAP, &s);
                    let d = applied(&offset, &o.offset);
                    for k in 0..3 {
                        assert!(
                            d[k].abs() <= s.max_delta[k] * (1.0 + 1e-9),
                            "case {case} k_r {k_r}: step {d:?} exceeds {:?}",
                            s.max_delta
                        );
                    }
                    if o.steps == 0 {
                        assert!(d.norm() < 1e-12, "a rejected step moved: {d:?}");
                        break;
                    }
                    accepted += 1;
                    assert!(
                        o.potential < u,
                        "case {case} k_r {k_r}: U {u} -> {}",
                        o.potential
                    );
                    (q, u, offset) = (o.q, o.potential, o.offset);
                }
                assert!(accepted >= 1, "case {case} k_r {k_r}: no step accepted");
            }
        }
    }

    #[test]
    fn the_gain_scales_the_step_until_the_bound_caps_it() {
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let world = ArmWorld::new(&robot, &scene);
        let q = near_node(&world, 1);
        let step = |k_r: f64| adjust(&world, &q, &Vector3::zeros(), NO_CAP, &one_step(k_r)).offset;
        let small = step(1e-9);
        let double = step(2e-9);
        assert!(small.norm() > 1e-9, "{small:?}");
        assert!(
            (double - small * 2.0).norm() < 1e-9 * small.norm(),
            "{small:?} {double:?}"
        );
        // Large gains: the bound binds, and the step no longer depends on k_r.
        let (capped, capped_more) = (step(1.0), step(100.0));
        assert!(
            (capped - capped_more).norm() < 1e-12,
            "{capped:?} {capped_more:?}"
        );
        let max_delta = ApfSettings::default().max_delta;
        let ratio = (0..3)
            .map(|k| capped[k].abs() / max_delta[k])
            .fold(0.0, f64::max);
        assert!(
            ratio > small.norm() / max_delta[2] && ratio <= 1.0 + 1e-9,
            "ratio {ratio}"
        );
    }

    #[test]
    fn the_adjustment_pushes_the_nearest_link_away() {
        let robot = RobotModel::aubo_i10();
        for case in [1u8, 2] {
            let scene = case_scene(case);
            let world = ArmWorld::new(&robot, &scene);
            let q = near_node(&world, case);
            let mut caps = Vec::new();
            world.capsules_at(&q, &mut caps);
            let before = world.min_obstacle_distance(&caps, f64::INFINITY);
            let s = ApfSettings {
                max_steps: 20,
                ..ApfSettings::default()
            };
            let o = adjust(&world, &q, &Vector3::zeros(), s.max_offset_rad, &s);
            world.capsules_at(&o.q, &mut caps);
            let after = world.min_obstacle_distance(&caps, f64::INFINITY);
            assert!(o.steps >= 1);
            assert!(
                after > before + 1e-4,
                "case {case}: clearance {before} -> {after} m"
            );
            // The flange stays where the path puts it.
            let moved =
                robot.chain.fk(&o.q).translation.vector - robot.chain.fk(&q).translation.vector;
            assert!(moved.norm() < 1e-9, "flange moved {} m", moved.norm());
        }
    }

    #[test]
    fn a_zero_cap_meets_the_reference_orientation() {
        // At the goal the planner's cap is zero: whatever offset is carried, the tool takes
        // the reference (goal) orientation.
        let robot = RobotModel::aubo_i10();
        let scene = case_scene(1);
        let world = ArmWorld::new(&robot, &scene);
        let q = near_node(&world, 1);
        let carried = Vector3::new(0.03, -0.02, 0.01);
        let o = adjust(&world, &q, &carried, 0.0, &ApfSettings::default());
        assert_eq!(o.offset, Vector3::zeros());
        let r_ref = UnitQuaternion::from_scaled_axis(-carried) * robot.chain.fk(&q).rotation;
        assert!(robot.chain.fk(&o.q).rotation.angle_to(&r_ref) < 1e-9);
    }

    #[test]
    fn the_tangent_continuation_keeps_u_growing_with_depth() {
        let (k_r, d0) = (1.0, 0.02);
        let xs = [0.019, 0.01, 0.002, 1e-3, 5e-4, 0.0, -0.01];
        for w in xs.windows(2) {
            let (ua, sa) = repulsive(w[0], d0, k_r);
            let (ub, sb) = repulsive(w[1], d0, k_r);
            assert!(
                ub > ua && sa < 0.0 && sb < 0.0,
                "{w:?}: U {ua} {ub}, slope {sa} {sb}"
            );
        }
        assert_eq!(repulsive(d0, d0, k_r), (0.0, 0.0));
        // The slope is U's derivative (central difference, away from the kink at 1 mm).
        for x in [0.015, 0.005, -0.002] {
            let h = 1e-7;
            let fd = (repulsive(x + h, d0, k_r).0 - repulsive(x - h, d0, k_r).0) / (2.0 * h);
            let (_, slope) = repulsive(x, d0, k_r);
            assert!(
                (fd - slope).abs() < 1e-5 * slope.abs(),
                "x {x}: {fd} vs {slope}"
            );
        }
    }

    /// Bit-for-bit fingerprint (FNV-1a over the f64 bits) of the field's outcomes at 41 nodes
    /// of paper case `case`'s straight joint path, offset carried from node to node, and the
    /// accepted steps.
    fn capsule_field_fingerprint(robot: &RobotModel, case: u8) -> (u64, usize) {
        let scene = case_scene(case);
        let world = ArmWorld::new(robot, &scene);
        let (qs, qg) = case_q(case);
        let (s, mut caps, mut bits) = (ApfSettings::default(), Vec::new(), Vec::new());
        let (mut offset, mut q_prev, mut steps) = (Vector3::zeros(), qs, 0);
        for k in 0..=40 {
            let t = f64::from(k) / 40.0;
            let q: JointVector = std::array::from_fn(|i| qs[i] + (qg[i] - qs[i]) * t);
            let pose = robot.chain.fk(&q);
            let position = Point3::from(pose.translation.vector);
            let o = adjust_orientation_offset(
                &world,
                &q_prev,
                &position,
                &pose.rotation,
                &offset,
                0.8,
                CLEARANCE_M,
                &s,
                &mut caps,
            );
            let Some(o) = o else {
                bits.push(u64::MAX);
                continue;
            };
            bits.extend(o.q.iter().chain(o.offset.iter()).map(|x| x.to_bits()));
            bits.extend([o.potential.to_bits(), o.steps as u64]);
            (offset, q_prev, steps) = (o.offset, o.q, steps + o.steps);
        }
        let hash = bits.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ b).wrapping_mul(0x0100_0000_01b3)
        });
        (hash, steps)
    }

    /// The built-in capsule robots keep the field they had before it learnt the hulls: the
    /// fingerprints were recorded on commit ff5b6f3 (before the change), the AUBO's again
    /// when its capsule–box distances became closed form (`distance_segment_box`, session
    /// 10: the same steps, states within 2.4e-11 rad of the GJK-measured field's).
    #[test]
    fn capsule_robots_keep_the_field_recorded_before_the_hulls() {
        let recorded = [
            ("aubo_i10", 1, 0x79db_43db_586b_d777_u64),
            ("aubo_i10", 2, 0xbac8_e943_11e6_e42b),
            ("ur5", 1, 0x0f6f_e35b_a3ea_dbec),
            ("ur5", 2, 0x7782_116b_a6b0_5565),
        ];
        for (name, case, want) in recorded {
            let robot = if name == "ur5" {
                RobotModel::ur5()
            } else {
                RobotModel::aubo_i10()
            };
            let (hash, steps) = capsule_field_fingerprint(&robot, case);
            // The paper's scenes are the AUBO's: the UR5 only keeps its (zero) field there.
            assert!(
                name == "ur5" || steps > 0,
                "{name} case {case}: the field never acted"
            );
            assert_eq!(hash, want, "{name} case {case}: {hash:#018x}");
        }
    }

    use crate::arm::link_distance::tests::ur5_robotiq;

    /// A configuration of the UR5 + Robotiq with the wrist and gripper highest.
    const Q_MESH: JointVector = [0.0, -1.2, 1.0, -1.4, -1.57, 0.0];

    /// The smallest hull–obstacle distance at `q` (every link, every obstacle).
    fn hull_min_distance(robot: &RobotModel, scene: &Scene, q: &JointVector) -> f64 {
        let cm = robot.collision.as_ref().unwrap();
        let poses = cm.link_poses(&robot.chain, q);
        (0..cm.links().len())
            .flat_map(|li| {
                let poses = &poses;
                scene
                    .obstacles()
                    .iter()
                    .map(move |o| cm.link_obstacle_distance(poses, li, &o.raw, f64::INFINITY))
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A wide 10 cm slab, tilted (`tilt_rad` about the world x axis), whose underside is
    /// `gap_m` from the robot's hulls at `q`, above them.
    fn slab_above(robot: &RobotModel, q: &JointVector, gap_m: f64, tilt_rad: f64) -> Scene {
        let rot = crate::math::Rotation3::from_euler_angles(tilt_rad, 0.0, 0.0);
        let up = rot * Vector3::z();
        let slab = |center: Point3| {
            ConvexPolyhedron::from_box(&center, &Vector3::new(4.0, 4.0, 0.1), &rot).unwrap()
        };
        let probe = Point3::new(0.0, 0.0, 3.0);
        let d = hull_min_distance(robot, &Scene::new(vec![slab(probe)], 0.0).unwrap(), q);
        // Moving a half-space along its normal changes every distance to it by as much.
        Scene::new(vec![slab(probe - up * (d - gap_m))], 0.0).unwrap()
    }

    /// A slab tilted so that a hull vertex or edge is nearest (a face parallel to the slab's
    /// has no descent direction in orientation: every tilt brings one of its corners nearer).
    #[test]
    fn on_the_hulls_the_field_pushes_the_nearest_hull_away() {
        let robot = ur5_robotiq();
        let s = ApfSettings {
            max_steps: 20,
            ..ApfSettings::default()
        };
        let gap = CLEARANCE_M + 0.5 * s.d0_m;
        for tilt in [0.3, -0.3] {
            let scene = slab_above(&robot, &Q_MESH, gap, tilt);
            let world = ArmWorld::new(&robot, &scene);
            let before = hull_min_distance(&robot, &scene, &Q_MESH);
            assert!((before - gap).abs() < 1e-6, "{before} vs {gap}");
            let o = adjust(&world, &Q_MESH, &Vector3::zeros(), s.max_offset_rad, &s);
            let after = hull_min_distance(&robot, &scene, &o.q);
            assert!(o.steps >= 1, "tilt {tilt}: no step");
            assert!(
                after > before + 1e-3,
                "tilt {tilt}: hull clearance {before} -> {after} m"
            );
            let moved = robot.chain.fk(&o.q).translation.vector
                - robot.chain.fk(&Q_MESH).translation.vector;
            assert!(moved.norm() < 1e-9, "flange moved {} m", moved.norm());
        }
    }

    #[test]
    fn the_hull_trigger_ignores_what_only_the_bounding_capsule_reaches() {
        let robot = ur5_robotiq();
        let s = ApfSettings::default();
        // The hulls are 5 mm beyond d0 of the slab: the field on the hulls is zero.
        let scene = slab_above(&robot, &Q_MESH, CLEARANCE_M + s.d0_m + 0.005, 0.3);
        let world = ArmWorld::new(&robot, &scene);
        let mut caps = Vec::new();
        world.capsules_at(&Q_MESH, &mut caps);
        let capsule_min = world.min_obstacle_distance(&caps, f64::INFINITY);
        assert!(
            capsule_min < CLEARANCE_M + s.d0_m,
            "the bounding capsules are {capsule_min} m from the slab: not within d0"
        );
        let capsules = ApfSettings {
            on_hulls: false,
            ..s
        };
        let u_hulls = clearance_potential(&world, &Q_MESH, CLEARANCE_M, &s, &mut caps);
        let u_caps = clearance_potential(&world, &Q_MESH, CLEARANCE_M, &capsules, &mut caps);
        assert_eq!(u_hulls, 0.0);
        assert!(u_caps > 0.0);
        let o = adjust(&world, &Q_MESH, &Vector3::zeros(), s.max_offset_rad, &s);
        assert_eq!((o.steps, o.offset), (0, Vector3::zeros()));
        let o = adjust(
            &world,
            &Q_MESH,
            &Vector3::zeros(),
            s.max_offset_rad,
            &capsules,
        );
        assert!(o.steps >= 1);
    }

    /// The field's nearest pair per link is the collision model's (the same witness function
    /// `Robot.clearance` returns, checked against coal in tests/test_robot_geometry.py): the
    /// capsule pre-cull drops no pair within the cutoff.
    #[test]
    fn the_fields_nearest_pairs_are_the_collision_models() {
        use rand::{Rng, SeedableRng};
        let robot = ur5_robotiq();
        let cm = robot.collision.as_ref().unwrap();
        let lims = robot.chain.position_limits();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut caps, mut near) = (Vec::new(), 0);
        for _ in 0..60 {
            let q: JointVector =
                std::array::from_fn(|i| rng.gen_range(lims[i].0.max(-3.0)..lims[i].1.min(3.0)));
            // A 20 cm box 0-6 cm beyond a random link's hull, along world z.
            let poses = cm.link_poses(&robot.chain, &q);
            let li = rng.gen_range(0..cm.links().len());
            let c = poses[li] * cm.links()[li].bounding_sphere.center;
            let side = Point3::new(c.x, c.y, c.z + 1.5);
            let board = |z: f64| {
                ConvexPolyhedron::from_box(
                    &Point3::new(side.x, side.y, z),
                    &Vector3::new(0.2, 0.2, 0.2),
                    &crate::math::Rotation3::identity(),
                )
                .unwrap()
            };
            let probe = board(side.z);
            let d = cm.link_obstacle_distance(&poses, li, &probe, f64::INFINITY);
            let z = side.z - d + rng.gen_range(0.0..0.06);
            let scene = Scene::new(vec![board(z)], 0.0).unwrap();
            let world = ArmWorld::new(&robot, &scene);
            world.capsules_at(&q, &mut caps);
            let cutoff = 0.035;
            let all = cm.obstacle_clearances(&poses, &scene, cutoff);
            for (b, cap) in caps.iter().enumerate() {
                let ours = world.nearest_obstacle_on_hulls(cm, &poses, b, cap, cutoff);
                let theirs = all.iter().find(|p| p.link == b);
                match (ours, theirs) {
                    (None, None) => {}
                    (Some(a), Some(t)) => {
                        near += 1;
                        assert!((a.gap.distance_m - t.gap.distance_m).abs() < 1e-12);
                        assert!((a.gap.point_a - t.gap.point_a).norm() < 1e-9);
                        let span = (a.gap.point_a - a.gap.point_b).norm();
                        assert!((span - a.gap.distance_m.abs()).abs() < 1e-9);
                    }
                    other => panic!("link {b}: {other:?}"),
                }
            }
        }
        assert!(near > 40, "{near}");
    }
}
