"""The README's Python example: plan the paper's AUBO-i10 Case 1, look at it, time it, save it.

Run: python examples/quickstart.py   (writes case1.png, case1.html, case1.json, case1.csv here)
requires: plan, Robot
"""

from importlib import resources

import numpy as np

import armplan as ap

robot = ap.robots.aubo_i10()
scene = ap.Scene.from_file(resources.files("armplan.data") / "examples" / "paper_case1.yaml")
case = ap.paper.arm_cases()["case1"]                       # start/goal of the paper's Table VI
goal = ap.pose_from_xyz_rpy([-0.90, 0.45, 0.55], [-np.pi / 2, 0.0, np.pi / 2])
result = ap.plan(robot, scene, start=case.start_q, goal=goal)
if not result:
    raise SystemExit(f"no plan: {result.status.name}: {result.message}")
print(result.stats)                                         # nodes, lengths, clearance, time per stage

result.plot("case1.png")                                    # front/side views + joints over time
result.to_html("case1.html")                                # interactive 3D, works offline
timed = result.timed(dt=0.01)                               # TOPP-RA under the joint limits
print(f"duration {timed.duration:.2f} s, peak |qd|/limit {np.max(np.abs(timed.qd) / timed.velocity_limits):.2f}")
result.to_json("case1.json")
result.to_csv("case1.csv")                                  # time_s + six joints, every 10 ms
assert ap.PlanResult.from_json("case1.json").trajectory.shape == result.trajectory.shape
