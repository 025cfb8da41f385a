# A UR5 carrying its tool (pointing down) across two posts standing on a table.
# Built for benches/peers.py (issue 8).
armplan_scene: 1
units: m
robot: ur5
start: {q: [-0.6645, -1.0523, 1.6664, -2.1848, -1.5708, -2.2353]}
goal: {xyz: [0.56, 0.30, 0.15], rpy: [3.14159265, 0.0, 0.0]}
obstacles:
  - {type: box, name: table, center: [0.60, 0.0, -0.05], size: [0.70, 1.20, 0.10]}
  - {type: box, name: post_near, center: [0.40, 0.0, 0.225], size: [0.08, 0.08, 0.45]}
  - {type: box, name: post_far, center: [0.72, 0.0, 0.225], size: [0.08, 0.08, 0.45]}
meta:
  source: "armplan benches/peers.py"
  start_xyz: [0.56, -0.30, 0.15]
  goal_q: [0.3191, -1.0523, 1.6664, -2.1848, -1.5708, -1.2517]
