//! Planner settings, nested by stage. Defaults and checks live here only: the Python classes
//! (`armplan.PlannerSettings` and its stages) wrap these structs.

use crate::budget::Budget;
use crate::error::{check_positive, CoreError, CoreResult};

/// The flange-path search (improved A*, §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchStage {
    /// Straight-line step `d` of the improved A* (Eq. 4), m.
    pub step_m: f64,
    /// The search ends within this distance of the goal (the path then ends exactly on it), m.
    pub goal_tolerance_m: f64,
}

impl Default for SearchStage {
    fn default() -> Self {
        Self {
            step_m: 0.05,
            goal_tolerance_m: 0.05,
        }
    }
}

impl SearchStage {
    /// Both lengths finite and > 0.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("search.step_m", self.step_m)?;
        check_positive("search.goal_tolerance_m", self.goal_tolerance_m)?;
        Ok(())
    }
}

/// IK along the flange path and the APF posture adjustment (§3, Eq. 21-31).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureStage {
    /// Apply the potential field (off: the orientation follows the start → goal slerp).
    pub enabled: bool,
    /// Repulsive gain (Eq. 21).
    pub k_r: f64,
    /// Repulsive range beyond the clearance, m.
    pub d0_m: f64,
    /// Eq. 31 bounds on one orientation adjustment, rad (the paper's 0.2, 0.2, 0.1).
    pub max_delta_alpha_rad: f64,
    pub max_delta_beta_rad: f64,
    pub max_delta_gamma_rad: f64,
    /// Spacing of IK nodes along the flange path, m (joint steps stay small).
    pub ik_step_m: f64,
    /// For a robot read with meshes, the field acts on each link's nearest pair on its convex
    /// hulls (witness points, Eq. 24-26); off, on its bounding capsule (the model before the
    /// hulls, kept for comparison). Capsule robots have only capsules either way.
    pub on_hulls: bool,
}

impl Default for PostureStage {
    fn default() -> Self {
        Self {
            enabled: true,
            k_r: 1.0,
            d0_m: 0.02,
            max_delta_alpha_rad: 0.2,
            max_delta_beta_rad: 0.2,
            max_delta_gamma_rad: 0.1,
            ik_step_m: 0.02,
            on_hulls: true,
        }
    }
}

impl PostureStage {
    /// Every number finite and > 0.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("posture.k_r", self.k_r)?;
        check_positive("posture.d0_m", self.d0_m)?;
        check_positive("posture.max_delta_alpha_rad", self.max_delta_alpha_rad)?;
        check_positive("posture.max_delta_beta_rad", self.max_delta_beta_rad)?;
        check_positive("posture.max_delta_gamma_rad", self.max_delta_gamma_rad)?;
        check_positive("posture.ik_step_m", self.ik_step_m)?;
        Ok(())
    }

    /// The Eq. 31 bounds as a vector (α, β, γ).
    #[must_use]
    pub fn max_delta(&self) -> [f64; 3] {
        [
            self.max_delta_alpha_rad,
            self.max_delta_beta_rad,
            self.max_delta_gamma_rad,
        ]
    }
}

/// The joint-space RRT-Connect (the fallback of "apf", and the whole of "rrt_connect").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallbackStage {
    /// Repair stretches where the potential field is stuck (planner "apf").
    pub enabled: bool,
    /// Seed of the sampler: same seed, same plan.
    pub seed: u64,
}

impl Default for FallbackStage {
    fn default() -> Self {
        Self {
            enabled: true,
            seed: 0,
        }
    }
}

/// What counts as valid, and at which resolution motions are checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidationStage {
    /// Required distance between every link and every raw obstacle, m (≥ 0). The flange path
    /// keeps the flange radius plus this.
    pub clearance_m: f64,
    /// Largest joint step between checked configurations, rad.
    pub joint_step_rad: f64,
    /// Largest flange step between checked configurations, m.
    pub tool_step_m: f64,
}

impl Default for ValidationStage {
    fn default() -> Self {
        Self {
            clearance_m: 0.015,
            joint_step_rad: 0.005,
            tool_step_m: 0.002,
        }
    }
}

impl ValidationStage {
    /// Clearance finite and ≥ 0, both steps finite and > 0.
    pub fn validate(&self) -> CoreResult<()> {
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(CoreError::invalid(
                "validation.clearance_m",
                self.clearance_m,
                "must be finite and >= 0",
            ));
        }
        check_positive("validation.joint_step_rad", self.joint_step_rad)?;
        check_positive("validation.tool_step_m", self.tool_step_m)?;
        Ok(())
    }

    /// The validator's settings (no self-collision margin).
    #[must_use]
    pub fn validator_settings(&self) -> crate::arm::ValidationSettings {
        crate::arm::ValidationSettings {
            joint_step_rad: self.joint_step_rad,
            tool_step_m: self.tool_step_m,
            clearance_m: self.clearance_m,
            self_clearance_m: 0.0,
        }
    }
}

/// Smoothing of the joint path into the final trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingStage {
    /// Cubic B-spline smoothing (re-validated; off: the piecewise-linear path).
    pub enabled: bool,
    /// Largest joint change between trajectory samples, rad.
    pub sample_step_rad: f64,
    /// Tries to round a velocity corner the spline repair left (two straight spans at an
    /// angle) with a validated parabolic blend, halving it after each failure; 0 keeps the
    /// corners.
    pub corner_blend_tries: u32,
}

impl Default for SmoothingStage {
    fn default() -> Self {
        Self {
            enabled: true,
            sample_step_rad: 0.05,
            corner_blend_tries: 10,
        }
    }
}

impl SmoothingStage {
    /// The sample step finite and > 0.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("smoothing.sample_step_rad", self.sample_step_rad)?;
        Ok(())
    }
}

/// Jia's joint-space A* (planner "jia_astar").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JiaStage {
    /// Lattice step of every joint, rad.
    pub step_rad: f64,
}

impl Default for JiaStage {
    fn default() -> Self {
        Self { step_rad: 0.1 }
    }
}

impl JiaStage {
    /// The step finite and > 0.
    pub fn validate(&self) -> CoreResult<()> {
        check_positive("jia.step_rad", self.step_rad)?;
        Ok(())
    }
}

/// Everything a planner call needs besides the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerSettings {
    /// Wall-clock budget of the whole call, s (> 0; `inf` for none).
    pub time_limit_secs: f64,
    /// Node limit of each search, ≥ 1: a memory bound. For the flange searches and Jia's A*
    /// their nodes; for RRT-Connect (the fallback, the "rrt_connect" planner) the nodes of its
    /// trees, not its samples (~200 B a node with its k-d tree share: the default is ~10 MB),
    /// so a search with time left is not stopped by samples that were trapped or dropped.
    /// The default 50 000 is where an infeasible fallback whose trees grow (test_threads'
    /// AUBO query) ends NODE_LIMIT inside the default 10 s with room for load: 4.5 s at a
    /// load of ~6 on 2 cores (30 000: 1.9 s, 100 000: 11 s, over the time limit).
    pub max_nodes: usize,
    pub search: SearchStage,
    pub posture: PostureStage,
    pub fallback: FallbackStage,
    pub validation: ValidationStage,
    pub smoothing: SmoothingStage,
    pub jia: JiaStage,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            time_limit_secs: 10.0,
            max_nodes: 50_000,
            search: SearchStage::default(),
            posture: PostureStage::default(),
            fallback: FallbackStage::default(),
            validation: ValidationStage::default(),
            smoothing: SmoothingStage::default(),
            jia: JiaStage::default(),
        }
    }
}

impl PlannerSettings {
    /// Checks every field, naming the culprit (`stage.field`).
    pub fn validate(&self) -> CoreResult<()> {
        self.budget()?;
        self.search.validate()?;
        self.posture.validate()?;
        self.validation.validate()?;
        self.smoothing.validate()?;
        self.jia.validate()
    }

    /// A budget of `time_limit_secs` from now and `max_nodes` (no cancel flag yet).
    pub fn budget(&self) -> CoreResult<Budget> {
        Budget::new(self.time_limit_secs, self.max_nodes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_fields_are_named() {
        assert!(PlannerSettings::default().validate().is_ok());
        let mut s = PlannerSettings::default();
        s.posture.d0_m = -1.0;
        match s.validate() {
            Err(CoreError::InvalidInput { field, .. }) => assert_eq!(field, "posture.d0_m"),
            other => panic!("{other:?}"),
        }
        let mut s = PlannerSettings::default();
        s.validation.clearance_m = f64::NAN;
        assert!(s.validate().is_err());
        let s = PlannerSettings {
            time_limit_secs: f64::INFINITY,
            ..PlannerSettings::default()
        };
        assert!(s.validate().is_ok());
    }
}
