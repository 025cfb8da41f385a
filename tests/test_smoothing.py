"""Smoothing on a realistic problem (benches/realistic_scenes.py, bookshelf_thin #2 of seed 0): the
spline repair there leaves straight spans meeting at angles; the corner blends round them, and the
trajectory the robot is given passes the independent mesh check (coal, tests/oracle) at 0.001 rad."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

BENCHES = Path(__file__).resolve().parents[1] / "benches"
sys.path.insert(0, str(BENCHES))

import realistic  # noqa: E402  (benches/realistic.py: the planners' robot and scene)
import realistic_scenes as rs  # noqa: E402
from oracle import default_checker  # noqa: E402

import armplan as ap  # noqa: E402


@pytest.fixture(scope="module")
def problem(tmp_path_factory: pytest.TempPathFactory) -> tuple[rs.Problem, Path]:
    p = rs.generate("bookshelf_thin", 2, 0)
    scene_path, _ = rs.write_problem(p, tmp_path_factory.mktemp("smoothing"))
    return p, scene_path


def plan(problem: tuple[rs.Problem, Path], corner_blend_tries: int) -> ap.PlanResult:
    p, scene_path = problem
    robot = realistic.armplan_robot()
    base = ap.PlannerSettings()
    settings = base.replace(smoothing=base.smoothing.replace(corner_blend_tries=corner_blend_tries))
    return ap.plan(robot, realistic.armplan_scene(scene_path, robot), start=p.start_q, goal=p.goal_q,
                   settings=settings)


def test_corners_are_there_without_blends(problem):
    """Without blends the problem keeps velocity corners (else the next test proves nothing)."""
    res = plan(problem, 0)
    assert res, res.message
    assert res.stats.smoothing_velocity_corners > 0
    assert f"smoothing left {res.stats.smoothing_velocity_corners} velocity corners" in res.message


def test_blended_trajectory_has_no_corner_and_is_independently_valid(problem):
    res = plan(problem, ap.SmoothingStage().corner_blend_tries)
    assert res, res.message
    assert res.stats.smoothing_velocity_corners == 0
    assert "velocity corners" not in res.message
    q = np.asarray(res.trajectory, float)
    assert np.all(np.abs(np.diff(q, axis=0)) <= ap.SmoothingStage().sample_step_rad + 1e-12)
    rep = default_checker().check_path(q, problem[1], resolution_rad=0.001)
    assert rep.ok, rep.first_collision or rep.limit_violation
    unblended = np.asarray(plan(problem, 0).trajectory, float)
    length = lambda p: float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))  # noqa: E731
    assert length(q) <= length(unblended) + 1e-9


def test_corner_blend_tries_is_checked():
    with pytest.raises(ap.InvalidInputError, match="corner_blend_tries"):
        ap.SmoothingStage(corner_blend_tries=-1)
