"""Jia's joint-space A* baseline."""

from __future__ import annotations

import numpy as np

import armplan as ap
from test_planner import CASES, ROBOT, assert_valid_success


def test_jia_astar_case1_is_valid() -> None:
    c = CASES["case1"]
    r = ap.baselines.jia_astar(ROBOT, c.scene(), c.start_q, c.goal_q, step_rad=0.1)
    assert_valid_success(r, c.obstacles, 0.015)
    np.testing.assert_allclose(r.q_path[0], c.start_q)
    np.testing.assert_allclose(r.q_path[-1], c.goal_q)
    assert r.stats.nodes_expanded > 0


def test_jia_astar_statuses() -> None:
    c = CASES["case1"]
    pos = ROBOT.fk(c.start_q)[:3, 3]
    blocker = (ap.Box(center=pos, size=[0.2, 0.2, 0.2]),)
    r = ap.baselines.jia_astar(ROBOT, ap.Scene(blocker), c.start_q, c.goal_q)
    assert r.status is ap.PlanStatus.START_IN_COLLISION
    r = ap.baselines.jia_astar(ROBOT, c.scene(), c.start_q, c.goal_q,
                               settings=ap.PlannerSettings(max_nodes=3))
    assert r.status is ap.PlanStatus.NODE_LIMIT and not r
