"""Validation judges the meshes where the hulls touch: end states that one convex hull per mesh
refused (a self pair's hulls overlapping, the upper arm's hull inside the pedestal) plan, and what
they plan is collision-free for the independent check on the STL meshes (tests/oracle, coal)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))

import realistic  # noqa: E402  (benches/realistic.py: the bench's robot and scene)
from oracle import default_checker  # noqa: E402

import armplan as ap  # noqa: E402

DATA = Path(__file__).resolve().parent / "data" / "realistic"

# Problems of benches/realistic.py (seeded) whose ends the hulls refused before the mesh layer:
# forearm vs wrist_2 hulls (bookshelf_thin_003, table_under_pick_000), upper arm hull in the
# pedestal box (box_004).
HULL_REFUSED = ["bookshelf_thin_003", "box_004", "table_under_pick_000"]


@pytest.fixture(scope="module")
def robot() -> ap.Robot:
    return realistic.armplan_robot()


@pytest.mark.parametrize("name", HULL_REFUSED)
def test_ends_free_for_the_meshes_plan_and_the_mesh_oracle_agrees(robot, name):
    problem = json.loads((DATA / f"{name}.json").read_text())
    scene_path = DATA / problem["scene"]
    start, goal = np.array(problem["start_q"]), np.array(problem["goal_q"])
    checker = default_checker()
    for q in (start, goal):
        assert checker.check_state(q, scene_path).ok  # the problem's premise
    res = ap.plan(robot, realistic.armplan_scene(scene_path, robot), start=start, goal=goal)
    assert res, f"{name}: {res.status.name}: {res.message}"
    q = np.asarray(res.trajectory, float)
    np.testing.assert_allclose(q[0], start, atol=1e-9)
    np.testing.assert_allclose(q[-1], goal, atol=1e-9)
    rep = checker.check_path(q, scene_path, resolution_rad=0.001)
    assert rep.ok, f"{name}: {rep.first_collision or rep.limit_violation}"


def test_an_end_inside_an_obstacle_is_still_refused_naming_the_link(robot):
    """The mesh layer lowers no refusal where the mesh itself is in contact: a box around the
    flange at box_004's start is START_IN_COLLISION, naming the link."""
    problem = json.loads((DATA / "box_004.json").read_text())
    start, goal = np.array(problem["start_q"]), np.array(problem["goal_q"])
    centre = robot.fk(start)[:3, 3]
    scene = ap.Scene([ap.Box(center=tuple(centre), size=(0.3, 0.3, 0.3))])
    res = ap.plan(robot, scene, start=start, goal=goal)
    assert res.status is ap.PlanStatus.START_IN_COLLISION, res.message
    assert "collision link '" in res.message


def test_the_working_clearance_comes_from_the_mesh_distance(robot):
    """box_004's start: the upper arm's hull is inside the pedestal, its mesh 3.2 mm from it. The
    working clearance is half the mesh distance, which the coal oracle measures the same."""
    problem = json.loads((DATA / "box_004.json").read_text())
    scene_path = DATA / problem["scene"]
    start, goal = np.array(problem["start_q"]), np.array(problem["goal_q"])
    oracle = default_checker().check_state(start, scene_path)
    assert oracle.min_distance_exact and oracle.closest_pair == ("upper_arm_link", "pedestal")
    res = ap.plan(robot, realistic.armplan_scene(scene_path, robot), start=start, goal=goal)
    assert res and res.stats.requested_clearance_m == pytest.approx(0.015)
    assert res.stats.clearance_m == pytest.approx(oracle.min_distance_m / 2, abs=1e-6)
    assert "'upper_arm_link'" in res.message and "'pedestal'" in res.message
