"""The shipped reconstructions of the paper's scenes load and satisfy their stated rules."""

from __future__ import annotations

import numpy as np

import armplan as ap


def test_point_problems_are_blocked_straight_lines_with_free_ends():
    problems = ap.paper.point_problems()
    assert set(problems) == {"env1", "env2", "env3", "env4", "case1", "case2", "case3", "case4"}
    for p in problems.values():
        assert not p.scene.contains_point(p.start) and not p.scene.contains_point(p.goal)
        assert p.scene.segment_collides(p.start, p.goal), p.name
        assert len(p.paper["improved_astar"]) == 3


def test_arm_cases_and_table7_protocol():
    cases = ap.paper.arm_cases()
    for name, case in cases.items():
        np.testing.assert_allclose(case.start_pose[:3, 2], [-1, 0, 0], atol=1e-12)  # tool z along -x
        assert case.witness_q_path.shape[1] == 6
        starts, goals = ap.paper.table7_queries(name, 0.05, n_pairs=200)
        assert starts.shape == (200, 4, 4)
        d = np.linalg.norm(starts[:, :3, 3] - case.start_pose[:3, 3], axis=1)
        assert d.max() <= 0.05 + 1e-12 and d.min() >= 0
        np.testing.assert_allclose(goals[:, :3, :3], np.broadcast_to(case.goal_pose[:3, :3], (200, 3, 3)))
        again, _ = ap.paper.table7_queries(name, 0.05, n_pairs=200)
        np.testing.assert_array_equal(starts, again)
