"""Python-side kinematics timings (pytest-benchmark; not part of ``pytest tests``).

Run: pytest benches/test_kinematics_bench.py --benchmark-warmup=on --benchmark-columns=min,median,mean,max
Target (issue 4): batch FK of 10,000 configurations <= 5 ms.
"""

from __future__ import annotations

import numpy as np
import pytest

import armplan as ap

ROBOTS = {"aubo_i10": ap.robots.aubo_i10, "ur5": ap.robots.ur5}


def _qs(robot: ap.Robot, n: int) -> np.ndarray:
    lim = robot.joint_limits
    return np.random.default_rng(0).uniform(lim[:, 0], lim[:, 1], size=(n, 6))


@pytest.mark.parametrize("name", ROBOTS)
def test_fk_batch_10k(benchmark, name: str) -> None:  # type: ignore[no-untyped-def]
    robot = ROBOTS[name]()
    q = _qs(robot, 10_000)
    out = benchmark(robot.fk, q)
    assert out.shape == (10_000, 4, 4)


@pytest.mark.parametrize("name", ROBOTS)
def test_link_capsules_batch_10k(benchmark, name: str) -> None:  # type: ignore[no-untyped-def]
    robot = ROBOTS[name]()
    q = _qs(robot, 10_000)
    out = benchmark(robot.link_capsules, q)
    assert out.shape == (10_000, len(robot.capsules), 2, 3)


@pytest.mark.parametrize("name", ROBOTS)
def test_fk_single(benchmark, name: str) -> None:  # type: ignore[no-untyped-def]
    robot = ROBOTS[name]()
    q = _qs(robot, 1)[0]
    benchmark(robot.fk, q)


@pytest.mark.parametrize("name", ROBOTS)
def test_ik_single(benchmark, name: str) -> None:  # type: ignore[no-untyped-def]
    robot = ROBOTS[name]()
    q = _qs(robot, 1)[0]
    t = robot.fk(q)
    sols = benchmark(robot.ik, t, q)
    assert np.abs(sols[0] - q).max() < 1e-7
