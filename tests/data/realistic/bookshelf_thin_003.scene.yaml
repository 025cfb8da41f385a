name: bookshelf_thin_003
robot_model_name: ur5_robotiq85
robot_state:
  joint_state:
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint,
      wrist_3_joint]
    position: [-0.7960120708788905, -1.9444613423379855, -1.8739586702062716, 0.6768273589544646,
      1.1236817622334296, -1.5707963267948968]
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
  - id: bookshelf
    header: {frame_id: world}
    pose:
      position: [-0.6788978358872676, -0.23017021666610307, 0.0]
      orientation: [0.0, 0.0, 0.8127372022364593, 0.5826304489990655]
    primitives:
    - type: box
      dimensions: [0.7055430225674564, 0.2211742939650702, 0.01]
    - type: box
      dimensions: [0.7055430225674564, 0.2211742939650702, 0.01]
    - type: box
      dimensions: [0.7055430225674564, 0.2211742939650702, 0.01]
    - type: box
      dimensions: [0.7055430225674564, 0.2211742939650702, 0.01]
    - type: box
      dimensions: [0.7055430225674564, 0.2211742939650702, 0.01]
    - type: box
      dimensions: [0.01, 0.2211742939650702, 1.6583227590095884]
    - type: box
      dimensions: [0.01, 0.2211742939650702, 1.6583227590095884]
    - type: box
      dimensions: [0.7055430225674564, 0.01, 1.6583227590095884]
    primitive_poses:
    - position: [0.0, 0.0, 0.5859815393831409]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 0.8540668442897528]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 1.1221521491963646]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 1.3902374541029765]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.0, 1.6583227590095884]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [-0.3477715112837282, 0.0, 0.8291613795047942]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.3477715112837282, 0.0, 0.8291613795047942]
      orientation: [0.0, 0.0, 0.0, 1.0]
    - position: [0.0, 0.1055871469825351, 0.8291613795047942]
      orientation: [0.0, 0.0, 0.0, 1.0]
