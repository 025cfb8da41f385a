"""Clearance as a preference, contact as the constraint (issue 11 item 3), on the UR5 + Robotiq's hulls:
a start closer than ``clearance_m`` is planned from at a lowered working clearance that the whole
trajectory keeps (judged by the independent mesh checker in tests/oracle, not by armplan), and a start
touching an obstacle is START_IN_COLLISION naming the link and the obstacle."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from oracle import default_checker

import armplan as ap

START = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])
GOAL = np.array([0.5, -0.8, 1.2, -1.9, -1.57, 0.3])
SLAB_SIZE_M = (4.0, 4.0, 0.1)


@pytest.fixture(scope="module")
def robot() -> ap.Robot:
    return ap.robots.ur5_robotiq()


def _slab_scene(robot: ap.Robot, gap_m: float) -> tuple[ap.Scene, dict]:
    """A wide horizontal slab whose underside is ``gap_m`` above the arm's highest hull point at START
    (a hull's extreme point is a mesh vertex, so the meshes are ``gap_m`` away too)."""
    probe = ap.Scene([ap.Box(center=[0.0, 0.0, 3.0 + SLAB_SIZE_M[2] / 2], size=list(SLAB_SIZE_M))])
    rows = [r for r in robot.clearance(START, probe, max_distance_m=5.0) if r["other_kind"] == "obstacle"]
    top_z = 3.0 - rows[0]["distance_m"]
    center = [0.0, 0.0, top_z + gap_m + SLAB_SIZE_M[2] / 2]
    spec = {"name": "slab", "world": {"collision_objects": [{
        "id": "slab", "header": {"frame_id": "world"}, "operation": "ADD",
        "pose": {"position": center, "orientation": [0.0, 0.0, 0.0, 1.0]},
        "primitives": [{"type": "box", "dimensions": list(SLAB_SIZE_M)}],
        "primitive_poses": [{"position": [0.0, 0.0, 0.0], "orientation": [0.0, 0.0, 0.0, 1.0]}],
    }]}}
    return ap.Scene([ap.Box(center=center, size=list(SLAB_SIZE_M))]), spec


def test_a_start_5mm_from_a_box_plans_at_half_that_and_the_path_keeps_it(robot: ap.Robot, tmp_path: Path):
    scene, spec = _slab_scene(robot, 0.005)
    res = ap.plan(robot, scene, start=START, goal=GOAL, settings=ap.PlannerSettings(clearance_m=0.015))
    assert res, f"{res.status.name}: {res.message}"
    assert res.stats.requested_clearance_m == 0.015
    assert res.stats.clearance_m == pytest.approx(0.0025, abs=1e-6)
    assert "clearance lowered from 15.0 mm to 2.5 mm" in res.message and "obstacle 0" in res.message
    assert res.stats.clearance_m <= res.stats.min_clearance_m <= 0.005 + 1e-6
    path = tmp_path / "slab.yaml"
    path.write_text(yaml.safe_dump(spec))
    # The oracle (meshes; obstacle distances exact up to the clearance + 5 mm) finds no state below the
    # working clearance.
    rep = default_checker().check_path(res.trajectory, path, resolution_rad=0.001,
                                       obstacle_clearance_m=res.stats.clearance_m)
    assert rep.ok, (rep.first_collision, rep.obstacle_min_distance_m, rep.obstacle_closest_pair)


def test_a_start_far_enough_keeps_the_requested_clearance(robot: ap.Robot):
    scene, _ = _slab_scene(robot, 0.05)
    res = ap.plan(robot, scene, start=START, goal=GOAL)
    assert res, res.message
    assert res.stats.clearance_m == res.stats.requested_clearance_m == ap.PlannerSettings().clearance_m
    assert "clearance lowered" not in res.message
    assert res.stats.min_clearance_m >= res.stats.clearance_m


def test_a_start_in_contact_is_start_in_collision_naming_link_and_obstacle(robot: ap.Robot):
    scene, _ = _slab_scene(robot, -0.002)
    res = ap.plan(robot, scene, start=START, goal=GOAL)
    assert res.status == ap.PlanStatus.START_IN_COLLISION
    assert "collision link 'wrist_2_link' is in contact with obstacle 0" in res.message, res.message
    assert "signed distance -0.002" in res.message, res.message
