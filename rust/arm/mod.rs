//! The whole arm among obstacles (§3): link distances, the APF posture adjustment on the tool
//! orientation, and validation of joint paths. The planners that use them are in `plan`.

pub mod allowed_contacts;
pub mod link_distance;
pub mod pair_distance_map;
mod pair_memory;
pub mod posture_apf;
mod recent_states;
pub mod state_screen;
pub mod validate;

pub use allowed_contacts::{body_name, AllowedContacts};
pub use link_distance::{ArmWorld, LinkObstacleDistance};
pub use validate::{ClearanceMargins, PathReport, StateFault, ValidationSettings, Validator};
