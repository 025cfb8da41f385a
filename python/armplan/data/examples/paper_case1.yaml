# The paper's AUBO-i10 Case 1 (Table VI). Start and goal positions are the paper's (mm);
# the obstacles and the tool orientation are reconstructions (see armplan/data/SCENES.md).
armplan_scene: 1
units: mm
robot: aubo_i10
start: {xyz: [-500, -250, 250], rpy: [-1.5707963267948966, 0.0, 1.5707963267948966]}
goal: {xyz: [-900, 450, 550], rpy: [-1.5707963267948966, 0.0, 1.5707963267948966]}
obstacles:
  - {type: box, name: wall, center: [-720, 120, 225], size: [500, 100, 450]}
  - {type: box, name: pedestal, center: [-950, 500, 160], size: [300, 300, 320]}
meta:
  source: "Tang, Zhou, Xu (2023) Table VI case 1; obstacles reconstructed"
