"""Bring your own robot: a URDF file plus capsules for its links (here the UR5 shipped with armplan).

Run: python examples/own_urdf.py
requires: Robot
"""

import json
from importlib import resources

import numpy as np

import armplan as ap

data = resources.files("armplan.robots") / "data"
urdf_path = data / "ur5.urdf"                      # any 6R serial chain: a path or the URDF text
capsules = json.loads((data / "ur5_capsules.json").read_text())
# A capsule file lists, per link, a segment p0-p1 in the link's own frame and a radius (metres):
#   {"capsules": [{"link": "upper_arm_link", "p0": [0, 0, 0], "p1": [0, 0, 0.425], "radius": 0.06}, ...]}
robot = ap.Robot.from_urdf(str(urdf_path), base_link="base_link", flange_link=capsules["flange_link"],
                           capsules=capsules, name="my_ur5")
q = np.array([0.0, -1.2, 1.4, -1.8, -1.57, 0.0])
pose = robot.fk(q)
print(robot)
print("flange at", pose[:3, 3].round(4), "; IK back:", np.allclose(robot.fk(robot.ik(pose, q_near=q)), pose, atol=1e-9))
print("capsules (K, 2, 3):", robot.link_capsules(q).shape, "radii:", robot.capsule_radii)

# With its own meshes and SRDF (the shipped UR5 + Robotiq 2F-85), holding a part in the gripper
# (shapes in the link's frame; the fingers may touch it, everything else is checked against it):
mesh_robot = ap.Robot.from_urdf(str(data / "ur5_robotiq" / "ur5_robotiq.urdf"))
held = mesh_robot.with_attached("tool0", [ap.Box(center=(0, 0, 0.25), size=(0.04, 0.04, 0.1))],
                                touch_links=["robotiq_85_left_finger_tip_link"], name="part")
print(f"{mesh_robot.name}: {len(mesh_robot.collision_pairs)} self-collision pairs checked, "
      f"{len(held.collision_pairs)} holding the part; ACM from {mesh_robot.acm_source}")
