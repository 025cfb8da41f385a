//! Numeric IK for 6R arms outside the UR family: damped least squares (Levenberg-Marquardt
//! damping schedule) from `q_near`, q = 0 and a fixed, seeded set of restarts.
//!
//! Deterministic: the restarts come from a SplitMix64 stream seeded by
//! [`NumericIkSettings::seed`], so the same inputs give the same solutions bit for bit.

use nalgebra::{Matrix6, Vector6};

use crate::rng::SplitMix64;

use super::ik_analytic::wrap;
use super::serial_chain::{push_limit_copies, JointVector, SerialChain, DOF};
use crate::math::Isometry3;

/// Knobs of the numeric solver.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericIkSettings {
    /// Number of random restarts after `q_near` and q = 0.
    pub restarts: usize,
    /// Iterations per start.
    pub max_iters: usize,
    /// Converged when position error (m) and rotation error (rad) are both below this.
    pub tol: f64,
    /// Seed of the restart stream.
    pub seed: u64,
    /// Two solutions closer than this (rad, Euclidean) are one.
    pub distinct_rad: f64,
}

impl Default for NumericIkSettings {
    fn default() -> Self {
        NumericIkSettings {
            restarts: 32,
            max_iters: 200,
            tol: 1e-11,
            seed: 0x5eed_a4f1_a2b0_0001,
            distinct_rad: 1e-6,
        }
    }
}

/// 6-vector pose error `[p_target − p; rotation vector of R_target·Rᵀ]`, world frame.
fn error(target: &Isometry3, current: &Isometry3) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn converged(e: &Vector6<f64>, tol: f64) -> bool {
    e.fixed_rows::<3>(0).norm() < tol && e.fixed_rows::<3>(3).norm() < tol
}

fn descend(
    chain: &SerialChain,
    target: &Isometry3,
    q0: JointVector,
    s: &NumericIkSettings,
) -> Option<JointVector> {
    let mut q = q0;
    let mut e = error(target, &chain.fk(&q));
    let mut cost = e.norm_squared();
    let mut lambda = 1e-2;
    for _ in 0..s.max_iters {
        if converged(&e, s.tol) {
            return Some(q);
        }
        let j = chain.jacobian(&q);
        let jjt = j * j.transpose();
        let a = jjt + Matrix6::identity() * (lambda * lambda);
        let Some(chol) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let dq = j.transpose() * chol.solve(&e);
        let trial: JointVector = std::array::from_fn(|i| q[i] + dq[i]);
        let e_trial = error(target, &chain.fk(&trial));
        let c_trial = e_trial.norm_squared();
        if c_trial.is_finite() && c_trial < cost {
            q = trial;
            e = e_trial;
            cost = c_trial;
            lambda = (lambda * 0.3).max(1e-9);
        } else {
            lambda *= 4.0;
            if lambda > 1e6 {
                return None;
            }
        }
    }
    converged(&e, s.tol).then_some(q)
}

/// All distinct converged solutions within limits (with their 2π copies), unsorted.
pub fn solve(
    chain: &SerialChain,
    world_from_flange: &Isometry3,
    q_near: Option<&JointVector>,
    s: &NumericIkSettings,
) -> Vec<JointVector> {
    let mut starts: Vec<JointVector> = Vec::with_capacity(s.restarts + 2);
    if let Some(qn) = q_near {
        starts.push(*qn);
    }
    starts.push([0.0; DOF]);
    let mut rng = SplitMix64::from_state(s.seed);
    let lims = chain.position_limits();
    for _ in 0..s.restarts {
        starts.push(std::array::from_fn(|i| {
            let lo = lims[i].0.max(-std::f64::consts::PI);
            let hi = lims[i].1.min(std::f64::consts::PI);
            lo + (hi - lo) * rng.next_f64()
        }));
    }
    let mut principal: Vec<JointVector> = Vec::new();
    for q0 in starts {
        if let Some(q) = descend(chain, world_from_flange, q0, s) {
            let qw: JointVector = std::array::from_fn(|i| {
                if lims[i].0.is_finite() && lims[i].1.is_finite() {
                    wrap(q[i])
                } else {
                    q[i]
                }
            });
            let dup = principal.iter().any(|p| {
                p.iter()
                    .zip(&qw)
                    .map(|(a, b)| wrap(a - b).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    < s.distinct_rad
            });
            if !dup {
                principal.push(qw);
            }
        }
    }
    let mut out = Vec::new();
    for q in &principal {
        push_limit_copies(chain, q, &mut out);
    }
    out
}
