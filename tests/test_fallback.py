"""The joint-space fallback (issue 11 item 6): where the potential field is stuck in a narrow passage,
RRT-Connect finishes the motion; seeded (bit-identical paths), within the one budget, and every success
independently valid.

The problem is one of the realistic benchmark's (benches/realistic_scenes.py): the UR5 + Robotiq moving
its gripper under a table, which the field alone cannot do.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest

BENCHES = Path(__file__).resolve().parents[1] / "benches"
sys.path.insert(0, str(BENCHES))

import realistic  # noqa: E402  (benches/realistic.py: the planners' robot and scene)
import realistic_scenes as rs  # noqa: E402
from oracle import default_checker  # noqa: E402

import armplan as ap  # noqa: E402

FAMILY, INDEX, SEED = "table_under_pick", 1, 0


@pytest.fixture(scope="module")
def narrow(tmp_path_factory: pytest.TempPathFactory):
    p = rs.generate(FAMILY, INDEX, SEED)
    scene_path, _ = rs.write_problem(p, tmp_path_factory.mktemp("fallback"))
    robot = realistic.armplan_robot()
    return p, scene_path, robot, realistic.armplan_scene(scene_path, robot)


def plan(narrow, **settings):
    p, _, robot, scene = narrow
    return ap.plan(robot, scene, start=p.start_q, goal=p.goal_q, settings=ap.PlannerSettings(clearance_m=0.0, **settings))


def test_the_field_alone_is_stuck_and_the_fallback_solves_it(narrow):
    alone = plan(narrow, use_fallback=False)
    assert alone.status == ap.PlanStatus.NO_PATH, alone.message
    assert "stuck" in alone.message
    r = plan(narrow)
    assert r, f"{r.status.name}: {r.message}"
    assert len(r.stats.fallback_stretches) >= 1
    p, scene_path, _, _ = narrow
    rep = default_checker().check_path(np.asarray(r.trajectory, float), scene_path, resolution_rad=0.001)
    assert rep.ok, rep.first_collision or rep.limit_violation


def test_same_seed_same_path_bit_for_bit(narrow):
    a, b = plan(narrow, seed=3), plan(narrow, seed=3)
    assert a and b
    assert a.q_path.tobytes() == b.q_path.tobytes()
    assert a.trajectory.tobytes() == b.trajectory.tobytes()
    others = [plan(narrow, seed=s) for s in (4, 5)]
    assert all(others)
    assert any(o.q_path.shape != a.q_path.shape or not np.array_equal(o.q_path, a.q_path) for o in others), \
        "the seed reaches the sampler"


def test_the_budget_stops_the_fallback(narrow):
    """A time limit far below what the problem needs ends the plan as TIME_LIMIT soon after it (the
    clock is read every sample; one motion check, ~1000 states on this machine, is not cut); the node
    limit bounds the samples of plain RRT-Connect. The plan needs ~70 ms once the robot's bounds are
    built (an earlier test in this module builds them), but its trees, grown on the sphere screen, can
    meet within 10 ms (the fine checks and smoothing after that are not cut), so the limit is 1 ms."""
    t0 = time.perf_counter()
    r = plan(narrow, time_limit_secs=0.001)
    elapsed = time.perf_counter() - t0
    assert r.status == ap.PlanStatus.TIME_LIMIT, r.message
    assert elapsed < 2.0, elapsed
    p, _, robot, scene = narrow
    s = ap.PlannerSettings(clearance_m=0.0, max_nodes=3)
    r = ap.plan(robot, scene, start=p.start_q, goal=p.goal_q, settings=s, planner="rrt_connect")
    assert r.status == ap.PlanStatus.NODE_LIMIT, r.message
