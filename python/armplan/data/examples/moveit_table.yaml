# A MoveIt planning scene (the format of the MotionBenchMaker datasets).
name: table_with_box
robot_state:
  joint_state: {name: [], position: []}
world:
  collision_objects:
    - id: table
      header: {frame_id: base_link}
      primitives:
        - {type: box, dimensions: [1.0, 1.2, 0.05]}
      primitive_poses:
        - position: {x: 0.6, y: 0.0, z: -0.05}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    - id: can
      header: {frame_id: base_link}
      primitives:
        - {type: cylinder, dimensions: [0.2, 0.05]}
      primitive_poses:
        - position: {x: 0.5, y: 0.2, z: 0.1}
          orientation: {x: 0.0, y: 0.0, z: 0.3826834, w: 0.9238795}
