//! Whole-arm planning (§3, Fig. 8): link distances, APF posture adjustment on the tool
//! orientation, a joint-space fallback where the potential field is stuck, and validation of
//! every returned path; plus Jia's joint-space A* baseline (§4.2).

pub mod fallback;
pub mod jia_astar;
pub mod link_distance;
pub mod planner;
pub mod posture_apf;
pub mod smooth;
pub mod validate;

pub use link_distance::{ArmWorld, LinkObstacleDistance};
pub use validate::{PathReport, StateFault, ValidationSettings, Validator};
