//! Robot kinematics: 6R serial chains from URDF, FK, Jacobians, closed-form IK for UR-type
//! arms with a numeric fallback, and the robot model with its link capsules.
//!
//! ```
//! use armplan::kinematics::RobotModel;
//!
//! let robot = RobotModel::aubo_i10();
//! let q = [0.1, -0.4, 1.2, 0.3, -0.8, 0.5];
//! let world_from_flange = robot.chain.fk(&q);
//! // All in-limit solutions, nearest to q first: q itself.
//! let sols = robot.chain.ik(&world_from_flange, Some(&q)).unwrap();
//! assert!(sols[0].iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
//! // Link capsules in the world frame, for collision checks.
//! assert_eq!(robot.capsules_world(&q).len(), 7);
//! ```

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
