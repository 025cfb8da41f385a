"""The fallback's node limit (tree nodes): an infeasible problem, the UR5 + Robotiq's gripper walled in a
closed box at the goal (the wrist through a hole in its lid narrower than the open fingers), ends
NODE_LIMIT, and its message says which limit ran out and how far the search got."""

from __future__ import annotations

import re

import numpy as np

import armplan as ap

GOAL = np.array([0.0, -1.2, 1.6, -1.97, -1.5708, 0.0])  # tool down, gripper at x -0.18..-0.04, y 0.57..0.65
START = np.array([1.5, -1.2, 1.6, -1.97, -1.5708, 0.0])


def bottle(wall_m: float = 0.02) -> list[ap.Box]:
    """A closed box round the gripper at GOAL whose lid (z 1.12-1.14) has a hole 2 cm wider than the
    wrist and the gripper's base on each side: the fingers (14 cm across) cannot pass it."""
    t = wall_m
    x0, x1, y0, y1, z0 = -0.22, 0.002, 0.533, 0.693, 0.93
    lid0, lid1 = 1.12, 1.14
    hx0, hx1, hy0, hy1 = -0.171, -0.046, 0.552, 0.673

    def box(lo, hi):
        return ap.Box(center=((np.add(lo, hi)) / 2).tolist(), size=np.subtract(hi, lo).tolist())

    return [
        box((x0 - t, y0 - t, z0 - t), (x1 + t, y1 + t, z0)),
        box((x0 - t, y0 - t, z0), (x0, y1 + t, lid1)),
        box((x1, y0 - t, z0), (x1 + t, y1 + t, lid1)),
        box((x0, y0 - t, z0), (x1, y0, lid1)),
        box((x0, y1, z0), (x1, y1 + t, lid1)),
        box((x0, y0, lid0), (hx0, y1, lid1)),
        box((hx1, y0, lid0), (x1, y1, lid1)),
        box((hx0, y0, lid0), (hx1, hy0, lid1)),
        box((hx0, hy1, lid0), (hx1, y1, lid1)),
    ]


def test_a_walled_in_goal_ends_at_the_node_limit_and_says_so():
    robot = ap.robots.ur5_robotiq()
    scene = ap.Scene(bottle())
    assert min(r["distance_m"] for r in robot.clearance(GOAL, scene) if r["other_kind"] == "obstacle") > 0.015
    for planner in ("apf", "rrt_connect"):
        settings = ap.PlannerSettings(time_limit_secs=600.0, max_nodes=40)
        r = ap.plan(robot, scene, start=START, goal=GOAL, settings=settings, planner=planner)
        assert r.status is ap.PlanStatus.NODE_LIMIT, (planner, r.status, r.message)
        m = re.search(r"node limit reached after (\d+) tree nodes, (\d+) samples", r.message)
        assert m is not None, r.message
        assert int(m.group(1)) >= 40 and int(m.group(2)) >= 1, r.message
