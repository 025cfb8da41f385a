//! Robot kinematics: 6R serial chains from URDF, FK, Jacobians, closed-form IK for UR-type
//! arms with a numeric fallback, and the robot model with its link capsules.

mod ik_analytic;
mod ik_numeric;
mod robot;
mod serial_chain;

#[cfg(test)]
mod tests;

pub use ik_analytic::{DhParams, UrFamily};
pub use ik_numeric::NumericIkSettings;
pub use robot::{LinkCapsule, RobotModel, WorldCapsule};
pub use serial_chain::{
    check_isometry, check_joint_vector, isometry_from_matrix, sort_by_distance, ChainJoint,
    ChainLink, IkSolver, JointLimits, JointVector, SerialChain, DOF,
};
