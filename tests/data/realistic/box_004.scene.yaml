name: box_004
robot_model_name: ur5_robotiq85
robot_state:
  joint_state:
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint,
      wrist_3_joint]
    position: [-1.1595932045894894, 0.16367232450901628, -0.7607870143636528, -0.97368163694026,
      -1.5707963267948968, -2.9450256583628764]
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
  - id: box
    header: {frame_id: world}
    pose:
      position: [0.423455870384951, 0.7028977608979573, 0.0]
      orientation: [0.0, 0.0, -0.2677981308204865, 0.9634750443727401]
    primitives:
    - type: box
      dimensions: [0.8938246523773431, 0.8543818983048125, 0.04]
    - type: box
      dimensions: [0.4938246523773431, 0.45438189830481246, 0.02]
    - type: box
      dimensions: [0.02, 0.45438189830481246, 0.22285184563052074]
    - type: box
      dimensions: [0.02, 0.45438189830481246, 0.22285184563052074]
    - type: box
      dimensions: [0.4938246523773431, 0.02, 0.22285184563052074]
    - type: box
      dimensions: [0.4938246523773431, 0.02, 0.22285184563052074]
    primitive_poses:
    - position: [0.0, 0.0, 0.7950474637149803]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 0.8250474637149803]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [-0.23691232618867153, 0.0, 0.9264733865302406]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.23691232618867153, 0.0, 0.9264733865302406]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, -0.21719094915240622, 0.9264733865302406]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.21719094915240622, 0.9264733865302406]
      orientation: [0.0, 0.0, 0.0, 1.0]
