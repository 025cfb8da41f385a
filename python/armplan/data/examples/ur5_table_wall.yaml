# A UR5 moving its tool (pointing down) from one side of a wall on a table to the other:
# the arm must lift over the wall. Built for benches/peers.py (issue 8).
armplan_scene: 1
units: m
robot: ur5
start: {q: [-0.8537, -1.1296, 1.8929, -2.3341, -1.5708, -2.4245]}
goal: {xyz: [0.45, 0.35, 0.12], rpy: [3.14159265, 0.0, 0.0]}
obstacles:
  - {type: box, name: table, center: [0.60, 0.0, -0.05], size: [0.70, 1.20, 0.10]}
  - {type: box, name: wall, center: [0.55, 0.0, 0.175], size: [0.30, 0.04, 0.35]}
meta:
  source: "armplan benches/peers.py"
  start_xyz: [0.45, -0.35, 0.12]
  goal_q: [0.4684, -1.1296, 1.8929, -2.3341, -1.5708, -1.1024]
