"""Smoke test of an installed wheel, run by .ci/run from a fresh venv with no Rust on PATH.

It checks that armplan and its compiled core come from that venv (not the source tree) and that the
paper's Case 1 plans to a validated success through the Python API, as the README shows it.
"""

import sys
from importlib import resources
from pathlib import Path

import numpy as np

import armplan as ap
from armplan import _core

venv = Path(sys.prefix).resolve()
for module in (ap, _core):
    where = Path(module.__file__).resolve()
    if venv not in where.parents:
        raise SystemExit(f"{module.__name__} imported from {where}, not from the wheel's venv {venv}")

robot = ap.robots.aubo_i10()
scene = ap.Scene.from_file(resources.files("armplan.data") / "examples" / "paper_case1.yaml")
case = ap.paper.arm_cases()["case1"]
goal = ap.pose_from_xyz_rpy([-0.90, 0.45, 0.55], [-np.pi / 2, 0.0, np.pi / 2])
result = ap.plan(robot, scene, start=case.start_q, goal=goal)
if not result:
    raise SystemExit(f"paper Case 1 did not plan from the wheel: {result.status.name}: {result.message}")
print(f"wheel smoke: armplan {ap.__version__} from {Path(ap.__file__).parent}, "
      f"Case 1 {result.status.name}, {len(result.q_path)} waypoints")
