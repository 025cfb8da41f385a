# A UR5 reaching from above the table into a shelf cubby with the tool horizontal (+x).
# Built for benches/peers.py (issue 8).
armplan_scene: 1
units: m
robot: ur5
start: {q: [-1.1024, -1.382, 1.5726, -1.7614, -1.5708, -2.6732]}
goal: {xyz: [0.62, 0.0, 0.25], rpy: [0.0, 1.5707963, 0.0]}
obstacles:
  - {type: box, name: shelf_bottom, center: [0.70, 0.0, 0.10], size: [0.30, 0.50, 0.02]}
  - {type: box, name: shelf_top, center: [0.70, 0.0, 0.45], size: [0.30, 0.50, 0.02]}
  - {type: box, name: shelf_back, center: [0.86, 0.0, 0.275], size: [0.02, 0.50, 0.37]}
  - {type: box, name: shelf_left, center: [0.70, -0.26, 0.275], size: [0.30, 0.02, 0.37]}
  - {type: box, name: shelf_right, center: [0.70, 0.26, 0.275], size: [0.30, 0.02, 0.37]}
meta:
  source: "armplan benches/peers.py"
  start_xyz: [0.35, -0.45, 0.35]
  goal_q: [-0.2044, -1.1861, 1.5468, -0.3607, 1.3664, -1.5708]
