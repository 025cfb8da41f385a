# A UR5 in front of a two-level shelf with a cylinder bottle: all primitives of the schema.
armplan_scene: 1
units: m
robot: ur5
start: {q: [1.5707963, -1.5707963, 1.5707963, -1.5707963, -1.5707963, 0.0]}   # facing away from the shelf
goal: {xyz: [0.45, 0.35, 0.35], rpy: [3.14159265, 0.0, 0.0]}
obstacles:
  - {type: box, name: shelf_bottom, center: [0.55, 0.0, 0.20], size: [0.30, 0.80, 0.02]}
  - {type: box, name: shelf_top, center: [0.55, 0.0, 0.60], size: [0.30, 0.80, 0.02]}
  - {type: box, name: shelf_back, center: [0.71, 0.0, 0.40], size: [0.02, 0.80, 0.42]}
  - {type: cylinder, name: bottle, center: [0.50, -0.20, 0.31], radius: 0.04, height: 0.20}
  - {type: sphere, name: ball, center: [0.50, 0.25, 0.25], radius: 0.04}
meta: {source: "armplan example"}
