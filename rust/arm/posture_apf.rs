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

use nalgebra::{Matrix6, Vector6};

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
}

impl Default for ApfSettings {
    fn default() -> Self {
        Self {
            k_r: 1.0,
            d0_m: 0.05,
            max_delta: [0.2, 0.2, 0.1],
            max_steps: 12,
            damping: 0.02,
            max_joint_step_rad: 0.6,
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
