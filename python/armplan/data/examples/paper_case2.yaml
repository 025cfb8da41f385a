# The paper's AUBO-i10 Case 2 (Table VI); obstacles and orientation reconstructed.
armplan_scene: 1
units: mm
robot: aubo_i10
start: {xyz: [-200, 370, 290], rpy: [-1.5707963267948966, 0.0, 1.5707963267948966]}
goal: {xyz: [-900, 0, 200], rpy: [-1.5707963267948966, 0.0, 1.5707963267948966]}
obstacles:
  - {type: box, name: wall, center: [-550, 185, 150], size: [100, 500, 300]}
  - {type: box, name: pedestal, center: [-220, 420, 80], size: [200, 200, 160]}
meta:
  source: "Tang, Zhou, Xu (2023) Table VI case 2; obstacles reconstructed"
