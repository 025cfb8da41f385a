//! The URDF as a tree of links: which 6-revolute chain is the arm, and where every other
//! link rides on it.
//!
//! Links fixed beyond the flange (sensor, gripper) ride on the last joint frame; links fixed
//! before the chain (a pedestal root) are folded into the base frame. Moving joints off the
//! chain (a gripper's finger joints) are held at 0 (or the limit nearest 0).

use std::collections::{HashMap, VecDeque};

use nalgebra::{Translation3, Unit, UnitQuaternion};

use crate::error::{CoreError, CoreResult};
use crate::kinematics::{SerialChain, DOF};
use crate::math::{Isometry3, Vector3};

fn robot_err(reason: impl Into<String>) -> CoreError {
    CoreError::RobotModel {
        reason: reason.into(),
    }
}

fn is_moving(j: &urdf_rs::Joint) -> bool {
    !matches!(j.joint_type, urdf_rs::JointType::Fixed)
}

/// `parent_from_child` of a joint at its rest position (0 clamped into the limits).
pub(crate) fn joint_rest_transform(j: &urdf_rs::Joint) -> CoreResult<Isometry3> {
    let [x, y, z] = j.origin.xyz.0;
    let [r, p, yaw] = j.origin.rpy.0;
    if ![x, y, z, r, p, yaw].iter().all(|v| v.is_finite()) {
        return Err(robot_err(format!(
            "joint '{}' has a non-finite origin (xyz {:?}, rpy {:?})",
            j.name, j.origin.xyz.0, j.origin.rpy.0
        )));
    }
    let origin = Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    );
    let lo = j.limit.lower;
    let hi = j.limit.upper;
    let rest = if lo.is_finite() && hi.is_finite() && lo <= hi {
        0.0_f64.clamp(lo, hi)
    } else {
        0.0
    };
    let axis = Vector3::from(j.axis.xyz.0);
    let motion = match j.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous if rest != 0.0 => {
            match Unit::try_new(axis, 1e-12) {
                Some(a) => Isometry3::rotation(a.into_inner() * rest),
                None => Isometry3::identity(),
            }
        }
        urdf_rs::JointType::Prismatic if rest != 0.0 => {
            Isometry3::translation(axis.x * rest, axis.y * rest, axis.z * rest)
        }
        _ => Isometry3::identity(),
    };
    Ok(origin * motion)
}

/// The moving joints from the root down to `joint` (inclusive), root first.
fn moving_path<'a>(
    robot: &'a urdf_rs::Robot,
    parent_joint: &HashMap<&str, &'a urdf_rs::Joint>,
    joint: &'a urdf_rs::Joint,
) -> Vec<&'a urdf_rs::Joint> {
    let mut path = vec![joint];
    let mut link = joint.parent.link.as_str();
    let mut guard = 0;
    while let Some(j) = parent_joint.get(link) {
        guard += 1;
        if guard > robot.joints.len() {
            break;
        }
        if is_moving(j) {
            path.push(j);
        }
        link = j.parent.link.as_str();
    }
    path.reverse();
    path
}

/// `(base_link, flange_link)` of the arm when one 6-joint chain is unambiguous.
///
/// The chain ends at the unique moving joint with exactly six moving joints from the root
/// down to it (inclusive); the base is the parent link of the first of them. The flange is a
/// link named `tool0` or `flange` fixed directly to the last joint's child (the
/// ROS-Industrial convention), else that child itself. Several candidate chains (a two-arm
/// robot) or none is a [`CoreError::RobotModel`] listing what was found.
pub fn discover_chain(robot: &urdf_rs::Robot) -> CoreResult<(String, String)> {
    let parent_joint: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let mut candidates: Vec<Vec<&urdf_rs::Joint>> = Vec::new();
    let mut longest: Vec<&urdf_rs::Joint> = Vec::new();
    for j in robot.joints.iter().filter(|j| is_moving(j)) {
        let path = moving_path(robot, &parent_joint, j);
        if path.len() == DOF {
            candidates.push(path);
        } else if path.len() > longest.len() {
            longest = path;
        }
    }
    let names = |p: &[&urdf_rs::Joint]| -> String {
        p.iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>()
            .join(" → ")
    };
    let chain = match candidates.len() {
        1 => candidates.remove(0),
        0 => {
            return Err(robot_err(format!(
                "robot '{}' has no chain of 6 moving joints (longest: {} joints: {}); this library plans for 6R arms",
                robot.name,
                longest.len(),
                names(&longest)
            )))
        }
        _ => {
            let list: Vec<String> = candidates
                .iter()
                .map(|c| {
                    format!(
                        "'{}' → '{}' ({})",
                        c[0].parent.link,
                        c[DOF - 1].child.link,
                        names(c)
                    )
                })
                .collect();
            return Err(robot_err(format!(
                "robot '{}' has {} candidate 6-joint chains; give base_link and flange_link: {}",
                robot.name,
                candidates.len(),
                list.join("; ")
            )));
        }
    };
    let base = chain[0].parent.link.clone();
    let last = chain[DOF - 1].child.link.clone();
    let flange = robot
        .joints
        .iter()
        .filter(|j| !is_moving(j) && j.parent.link == last)
        .map(|j| j.child.link.clone())
        .find(|c| c == "tool0" || c == "flange")
        .unwrap_or(last);
    Ok((base, flange))
}

/// Where a link rides: joint frame index (0 = base, `k` = after joint `k`) and
/// `frame_from_link`.
pub type Attachment = (usize, Isometry3);

/// The attachment of every link of `robot` connected to `chain`'s base, by link name.
///
/// Walks the tree both ways from the base: down through the chain's joints (frame `k`), and
/// through every other joint at its rest pose (so fixed links and off-chain joints ride on
/// the frame of the nearest chain joint above them, and links above the base fold into it).
pub fn attachments(
    robot: &urdf_rs::Robot,
    chain: &SerialChain,
) -> CoreResult<HashMap<String, Attachment>> {
    let base = chain
        .links()
        .first()
        .map(|l| l.name.clone())
        .unwrap_or_default();
    let chain_frame: HashMap<&str, usize> = chain
        .joints()
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.as_str(), k + 1))
        .collect();
    let mut out: HashMap<String, Attachment> = HashMap::new();
    out.insert(base.clone(), (0, Isometry3::identity()));
    let mut queue = VecDeque::from([base]);
    while let Some(link) = queue.pop_front() {
        let Some(&(frame, frame_from_link)) = out.get(&link) else {
            continue;
        };
        for j in &robot.joints {
            if j.parent.link == link && !out.contains_key(&j.child.link) {
                let att = match chain_frame.get(j.name.as_str()) {
                    Some(&k) => (k, Isometry3::identity()),
                    None => (frame, frame_from_link * joint_rest_transform(j)?),
                };
                out.insert(j.child.link.clone(), att);
                queue.push_back(j.child.link.clone());
            } else if j.child.link == link && !out.contains_key(&j.parent.link) {
                if chain_frame.contains_key(j.name.as_str()) {
                    continue;
                }
                let att = (frame, frame_from_link * joint_rest_transform(j)?.inverse());
                out.insert(j.parent.link.clone(), att);
                queue.push_back(j.parent.link.clone());
            }
        }
    }
    Ok(out)
}

/// The root link of the URDF tree above `link` and `root_from_link` at rest.
pub fn root_from(robot: &urdf_rs::Robot, link: &str) -> CoreResult<(String, Isometry3)> {
    let mut t = Isometry3::identity();
    let mut cur = link.to_string();
    for _ in 0..=robot.joints.len() {
        match robot.joints.iter().find(|j| j.child.link == cur) {
            None => return Ok((cur, t)),
            Some(j) => {
                t = joint_rest_transform(j)? * t;
                cur = j.parent.link.clone();
            }
        }
    }
    Err(robot_err(format!(
        "the joints above link '{link}' form a cycle"
    )))
}
