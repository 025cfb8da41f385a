name: table_under_pick_000
robot_model_name: ur5_robotiq85
robot_state:
  joint_state:
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint,
      wrist_3_joint]
    position: [-1.7436839797244783, -0.12016971004008324, -1.0034604458632446, -0.4471661708915679,
      -1.5707963267948966, 0.3613700780960367]
allowed_collision_matrix:
  entry_names: [base_link, shoulder_link, pedestal]
  entry_values:
  - [false, false, true]
  - [false, false, true]
  - [true, true, false]
fixed_frame_transforms:
- child_frame_id: world
  transform:
    rotation: [0, 0, 0, 1]
    translation: [0, 0, 0]
world:
  collision_objects:
  - id: pedestal
    header: {frame_id: world}
    pose:
      position: [0.0, 0.0, 0.0]
      orientation: [0.0, 0.0, 0.0, 1.0]
    primitives:
    - type: box
      dimensions: [0.4, 0.4, 0.9144]
    primitive_poses:
    - position: [0.0, 0.0, 0.4572]
      orientation: [0.0, 0.0, 0.0, 1.0]
  - id: table
    header: {frame_id: world}
    pose:
      position: [0.8399803349519955, 0.24926580723785188, 0.0]
      orientation: [0.0, 0.0, -0.5981262905858358, 0.8014018595623723]
    primitives:
    - type: box
      dimensions: [0.9639885420573945, 0.7457517885123813, 0.04]
    - type: box
      dimensions: [0.8639885420573945, 0.6457517885123814, 0.02]
    - type: box
      dimensions: [0.05, 0.05, 0.9512092347501555]
    - type: box
      dimensions: [0.05, 0.05, 0.9512092347501555]
    - type: box
      dimensions: [0.05, 0.05, 0.9512092347501555]
    - type: box
      dimensions: [0.05, 0.05, 0.9512092347501555]
    primitive_poses:
    - position: [0.0, 0.0, 0.9712092347501555]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 0.40266341900132074]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [-0.43199427102869725, -0.3228758942561907, 0.47560461737507775]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [-0.43199427102869725, 0.3228758942561907, 0.47560461737507775]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.43199427102869725, -0.3228758942561907, 0.47560461737507775]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.43199427102869725, 0.3228758942561907, 0.47560461737507775]
      orientation: [0.0, 0.0, 0.0, 1.0]
