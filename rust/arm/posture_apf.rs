//! Posture adjustment by an artificial potential field on the tool orientation (§3.2-3.3,
//! Eq. 21-31).
//!
//! The repulsive potential is `U = Σ_j ½ k_r (1/d_j − 1/d_0)²` over the obstacles `j` whose
//! nearest link is within `d_0` (Eq. 21-22, `d_j` = Eq. 19). Its gradient in joint space is
//! `∂U/∂q = Σ_j k_r (1/d_0 − 1/d_j)/d_j² · n_jᵀ J_j*(q)` with `n_j` the unit vector from the
//! obstacle's closest point to the link's (Eq. 24-26; `J_j*` the point Jacobian of the
//! link's closest point). Mapped to the tool, `f^X = J_X^{-T} ∂U/∂q` (Eq. 26); only its
//! orientation part is used (Eq. 27-28): `δX = (0, 0, 0, δα, δβ, δγ)` along `−f^X_rot`,
//! scaled so that `|δα|, |δβ| ≤ ε_α, ε_β` and `|δγ| ≤ ε_γ` (Eq. 31), then `δQ = J⁻¹ δX`
//! (Eq. 30, damped near singularities). The small rotations `δα, δβ, δγ` are about the world
//! x, y, z axes (the angular rows of the geometric Jacobian). After each step the tool
//! position is restored exactly by closed-form IK on the nearest branch, so the flange stays
//! on the searched path.

use nalgebra::{Matrix6, UnitQuaternion, Vector3, Vector6};

use super::link_distance::{ArmWorld, LinkObstacleDistance};
use crate::kinematics::{JointVector, WorldCapsule, DOF};
use crate::math::{Isometry3, Point3};

/// Settings of the potential field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfSettings {
    /// Gain `k_r` (Eq. 21). The step is normalised to the bounds, so it sets only the relative
    /// weight of the obstacles' terms.
    pub k_r: f64,
    /// Repulsive range `d_0` (m).
    pub d0_m: f64,
    /// `ε_α, ε_β, ε_γ` (rad), Eq. 31.
    pub max_delta: [f64; 3],
    /// Adjustments per node before giving up.
    pub max_steps: usize,
    /// Damping λ of the least-squares inverse (rad·m scale).
    pub damping: f64,
    /// Largest joint change (rad, any joint) one adjustment may cause.
    pub max_joint_step_rad: f64,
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
}

impl Default for ApfSettings {
    fn default() -> Self {
        Self {
            k_r: 1.0,
            d0_m: 0.02,
            max_delta: [0.2, 0.2, 0.1],
            max_steps: 4,
            damping: 0.02,
            max_joint_step_rad: 0.6,
            d0_self_m: 0.03,
            node_jump_rad: 0.2,
            wrist_jump_rad: 3.2,
            max_offset_rad: 0.8,
            offset_decay: 0.8,
            offset_per_remaining_m: 8.0,
        }
    }
}

/// The outcome at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfOutcome {
    /// The adjusted configuration (the input when nothing helped).
    pub q: JointVector,
    /// Adjustments applied.
    pub steps: usize,
    /// Smallest link–obstacle distance at `q` (m; `+inf` when nothing is within `d_0`).
    pub min_distance: f64,
}

/// Reusable buffers for the iteration.
#[derive(Debug, Default, Clone)]
pub struct ApfBuffers {
    caps: Vec<WorldCapsule>,
    near: Vec<LinkObstacleDistance>,
}

fn potential(near: &[LinkObstacleDistance], s: &ApfSettings) -> (f64, f64) {
    let mut u = 0.0;
    let mut dmin = f64::INFINITY;
    for d in near {
        dmin = dmin.min(d.distance);
        if d.distance <= s.d0_m {
            let dj = d.distance.max(1e-3);
            let e = 1.0 / dj - 1.0 / s.d0_m;
            // Penetration counts more the deeper it is.
            let extra = if d.distance < 0.0 {
                -d.distance * 1e3
            } else {
                0.0
            };
            u += 0.5 * s.k_r * e * e + extra;
        }
    }
    (u, dmin)
}

/// Damped `J⁻¹ v`.
fn damped_solve(j: &Matrix6<f64>, v: &Vector6<f64>, lambda: f64) -> Vector6<f64> {
    let jjt = j * j.transpose() + Matrix6::identity() * (lambda * lambda);
    match jjt.cholesky() {
        Some(c) => j.transpose() * c.solve(v),
        None => Vector6::zeros(),
    }
}

/// Damped `J^{-T} g`.
fn damped_solve_t(j: &Matrix6<f64>, g: &Vector6<f64>, lambda: f64) -> Vector6<f64> {
    let jtj = j.transpose() * j + Matrix6::identity() * (lambda * lambda);
    match jtj.cholesky() {
        Some(c) => j * c.solve(g),
        None => Vector6::zeros(),
    }
}

/// Adjusts the orientation at the tool position `tool_position` until every link is farther
/// than `accept_m` from every obstacle, or until no bounded step lowers the potential.
/// `q` must put the flange at `tool_position`.
pub fn adjust_posture(
    world: &ArmWorld<'_>,
    q: &JointVector,
    tool_position: &Point3,
    accept_m: f64,
    settings: &ApfSettings,
    buf: &mut ApfBuffers,
) -> ApfOutcome {
    let chain = &world.robot.chain;
    let cutoff = settings.d0_m.max(accept_m);
    let mut q = *q;
    world.capsules_at(&q, &mut buf.caps);
    world.per_obstacle_nearest(&buf.caps, cutoff, &mut buf.near);
    let (mut u, mut dmin) = potential(&buf.near, settings);
    let mut steps = 0;
    while steps < settings.max_steps && dmin < accept_m.max(settings.d0_m) {
        if dmin >= accept_m && u <= 0.0 {
            break;
        }
        // ∂U/∂q (Eq. 24-26).
        let f = chain.joint_frames(&q);
        let mut grad = Vector6::zeros();
        for d in &buf.near {
            if d.distance > settings.d0_m {
                continue;
            }
            let dj = d.distance.max(1e-3);
            let mut n = d.point_on_link - d.point_on_obstacle;
            let len = n.norm();
            if len < 1e-12 {
                continue;
            }
            n /= len;
            if d.distance + world.robot.capsules[d.capsule].radius < 0.0 {
                n = -n; // the link's axis itself is inside: push it back out
            }
            let coef = settings.k_r * (1.0 / settings.d0_m - 1.0 / dj) / (dj * dj);
            let link = world.robot.capsules[d.capsule].link;
            let Ok(jp) = chain.point_jacobian_from_frames(&f, link, &d.point_on_link) else {
                continue;
            };
            grad += (jp.transpose() * n) * coef;
        }
        let flange = f[DOF] * chain.joint6_from_flange();
        let jx = chain.jacobian_from_frames(&f, &flange.translation.vector);
        let fx = damped_solve_t(&jx, &grad, settings.damping);
        let frot = [fx[3], fx[4], fx[5]];
        let scale = (0..3)
            .filter(|&k| frot[k].abs() > 1e-15)
            .map(|k| settings.max_delta[k] / frot[k].abs())
            .fold(f64::INFINITY, f64::min);
        if !scale.is_finite() {
            break;
        }
        let mut accepted = false;
        let mut alpha = 1.0;
        for _ in 0..5 {
            let dx = Vector6::new(
                0.0,
                0.0,
                0.0,
                -frot[0] * scale * alpha,
                -frot[1] * scale * alpha,
                -frot[2] * scale * alpha,
            );
            let mut dq = damped_solve(&jx, &dx, settings.damping);
            let big = dq.amax();
            if big > settings.max_joint_step_rad {
                dq *= settings.max_joint_step_rad / big;
            }
            let trial: JointVector = std::array::from_fn(|i| q[i] + dq[i]);
            // Restore the exact tool position on the nearest IK branch.
            let pose = chain.fk(&trial);
            let target = Isometry3::from_parts((*tool_position).into(), pose.rotation);
            let restored = match chain.ik_branches(&target, Some(&trial)) {
                Ok(sols) => sols.into_iter().next(),
                Err(_) => None,
            };
            let Some(qn) = restored else {
                alpha *= 0.5;
                continue;
            };
            let jump = (0..DOF).map(|i| (qn[i] - q[i]).abs()).fold(0.0, f64::max);
            if jump > 2.0 * settings.max_joint_step_rad {
                alpha *= 0.5;
                continue;
            }
            world.capsules_at(&qn, &mut buf.caps);
            let mut near = std::mem::take(&mut buf.near);
            world.per_obstacle_nearest(&buf.caps, cutoff, &mut near);
            let (un, dn) = potential(&near, settings);
            if un < u - 1e-12 || dn > dmin + 1e-6 {
                q = qn;
                u = un;
                dmin = dn;
                buf.near = near;
                accepted = true;
                break;
            }
            buf.near = near;
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
        steps += 1;
    }
    ApfOutcome {
        q,
        steps,
        min_distance: dmin,
    }
}

/// One repulsive term of Eq. 21 on a slack `x` (distance beyond the required clearance), with
/// a steep linear penalty for negative slack so deeper violations always cost more.
fn repulsive(x: f64, d0: f64, k_r: f64) -> f64 {
    if x >= d0 {
        return 0.0;
    }
    let xe = x.max(1e-3);
    let e = 1.0 / xe - 1.0 / d0;
    0.5 * k_r * e * e + (-x).max(0.0) * 1e3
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
    world.capsules_at(q, caps);
    let cutoff = clearance_m + s.d0_m;
    let mut u = 0.0;
    for (c, cap) in caps.iter().enumerate() {
        let mut best = f64::INFINITY;
        for j in 0..world.scene.len() {
            let (d, exact) = world.capsule_obstacle(c, cap, j, best.min(cutoff));
            if exact {
                best = best.min(d.distance);
            }
        }
        if best.is_finite() {
            u += repulsive(best - clearance_m, s.d0_m, s.k_r);
        }
    }
    for &(a, b) in &world.apf_self_pairs {
        let d = super::link_distance::capsule_capsule_distance(&caps[a], &caps[b]);
        u += repulsive(d, s.d0_self_m, s.k_r);
    }
    u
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
/// while `U > 0`, bounded steps (Eq. 27-31) along `−∂U/∂(α, β, γ)` lower it. The derivative is
/// taken through the closed-form IK with the flange position held fixed, i.e. the
/// orientation rows of Eq. 23-26 (`∂U/∂q · J_X^{-1}` restricted to `δX = (0, 0, 0, δα, δβ,
/// δγ)`), by forward differences, so that self-collision pairs, joint limits and the IK
/// branch enter exactly. Every configuration is the IK branch nearest `q_prev` and must lie
/// within `node_jump_rad` of it. The offset norm is kept ≤ `cap`. `None` when no such IK
/// solution exists even at the carried offset.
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
    const FAIL: f64 = 1e9;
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
    let eval = |o: &Vector3<f64>,
                relaxed: bool,
                caps: &mut Vec<WorldCapsule>|
     -> Option<(JointVector, f64)> {
        let o = clip(*o);
        let target = Isometry3::from_parts(
            (*position).into(),
            UnitQuaternion::from_scaled_axis(o) * r_ref,
        );
        let sols = chain.ik_branches(&target, Some(q_prev)).ok()?;
        let jump = |q: &JointVector| {
            (0..DOF)
                .map(|i| {
                    let d = (q[i] - q_prev[i]).abs();
                    if relaxed && (i == 3 || i == 5) {
                        d * s.node_jump_rad / s.wrist_jump_rad
                    } else {
                        d
                    }
                })
                .fold(0.0, f64::max)
        };
        let q = sols
            .into_iter()
            .map(|q| (jump(&q), q))
            .filter(|(j, _)| *j <= s.node_jump_rad)
            .min_by(|a, b| a.0.total_cmp(&b.0))?
            .1;
        let u = clearance_potential(world, &q, clearance_m, s, caps);
        Some((q, u))
    };
    let mut o = clip(offset * s.offset_decay);
    let mut best = None;
    for r in [false, true] {
        relaxed = r;
        best = eval(&o, relaxed, caps);
        if best.is_none_or(|(_, u)| u > 0.0) {
            let o2 = clip(*offset);
            if let Some((q2, u2)) = eval(&o2, relaxed, caps) {
                if best.is_none_or(|(_, u)| u2 < u) {
                    best = Some((q2, u2));
                    o = o2;
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    let (mut q, mut u) = best?;
    let mut steps = 0;
    while u > 0.0 && steps < s.max_steps {
        // Forward differences: three IK + potential evaluations per step.
        let h = 1e-3;
        let mut g = Vector3::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let up = eval(&(o + e), relaxed, caps).map_or(FAIL, |r| r.1);
            g[k] = (up - u) / h;
        }
        if !g.iter().all(|x| x.is_finite()) || g.amax() < 1e-12 {
            break;
        }
        let scale = (0..3)
            .filter(|&k| g[k].abs() > 1e-15)
            .map(|k| s.max_delta[k] / g[k].abs())
            .fold(f64::INFINITY, f64::min);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..5 {
            let on = o - g * (scale * alpha);
            if let Some((q2, u2)) = eval(&on, relaxed, caps) {
                if u2 < u {
                    o = on;
                    q = q2;
                    u = u2;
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
        potential: u,
    })
}
