"""The validation invariant at scale (issue 7): plan 2,000 random queries on 200 random scenes
(UR5 and AUBO-i10) and re-check every success with the independent numpy validator of
reliability_support.py. A success whose trajectory comes closer to a box than the clearance,
leaves the joint limits, or does not join start to goal is a violation; zero are allowed."""

from __future__ import annotations

import time

import numpy as np
import pytest

import armplan as ap
from reliability_support import capsule_clearance, densify, random_scene_queries

CLEARANCE_M = 0.015
SETTINGS = ap.PlannerSettings(clearance_m=CLEARANCE_M, time_limit_secs=0.5, max_nodes=20_000)
SCENES_PER_ROBOT, QUERIES_PER_SCENE = 100, 10  # x 2 robots = 2,000 plans
#: Joint spacing of the re-check along the validated piecewise-linear trajectory (rad).
RECHECK_STEP_RAD = 0.02


def check_success(robot: ap.Robot, boxes, start, goal, result: ap.PlanResult) -> list[str]:
    problems = []
    traj = result.trajectory
    if traj.ndim != 2 or traj.shape[1] != 6 or len(traj) < 2:
        return [f"trajectory shape {traj.shape}"]
    if not np.allclose(traj[0], start, atol=1e-9) or not np.allclose(traj[-1], goal, atol=1e-9):
        problems.append("trajectory does not join start to goal")
    lim = robot.joint_limits
    if np.any(traj < lim[:, 0] - 1e-9) or np.any(traj > lim[:, 1] + 1e-9):
        problems.append("trajectory leaves the joint limits")
    # The planner validated the piecewise-linear trajectory continuously; every configuration
    # on it must keep the clearance (sampling only over-estimates distances, so no slack).
    dense = densify(traj, RECHECK_STEP_RAD)
    clr = capsule_clearance(robot, boxes, dense)
    worst = float(clr.min())
    if worst < CLEARANCE_M - 1e-9:
        k = int(clr.argmin())
        problems.append(f"clearance {worst:.6f} m < {CLEARANCE_M} at sample {k}: q = {dense[k].tolist()}")
    return problems


@pytest.mark.slow
def test_every_success_passes_an_independent_validator():
    t0 = time.perf_counter()
    counts: dict[str, dict[str, int]] = {}
    violations: list[str] = []
    worst_clearance = np.inf
    for name, robot, seed in (("ur5", ap.robots.ur5(), 7), ("aubo_i10", ap.robots.aubo_i10(), 11)):
        c = counts.setdefault(name, {})
        for si, (boxes, scene, queries) in enumerate(random_scene_queries(
                robot, SCENES_PER_ROBOT, QUERIES_PER_SCENE, seed, clearance_m=CLEARANCE_M)):
            results = ap.plan_many(robot, scene, queries, workers=2, settings=SETTINGS, progress=False)
            for qi, ((start, goal), r) in enumerate(zip(queries, results)):
                c[r.status.name] = c.get(r.status.name, 0) + 1
                if r:
                    violations += [f"{name} scene {si} query {qi}: {p}" for p in check_success(robot, boxes, start, goal, r)]
                    worst_clearance = min(worst_clearance, r.stats.min_clearance_m)
                else:
                    assert len(r.trajectory) == 0, "a failure carries no trajectory"
    elapsed = time.perf_counter() - t0
    print(f"\n{counts} in {elapsed:.0f} s; smallest reported clearance {worst_clearance:.4f} m")
    assert not violations, "\n".join(violations[:20])
    for name, c in counts.items():
        assert sum(c.values()) == SCENES_PER_ROBOT * QUERIES_PER_SCENE
        # The test must exercise successes, not only failures.
        assert c.get("SUCCESS", 0) >= SCENES_PER_ROBOT * QUERIES_PER_SCENE // 2, (name, c)


def test_the_validator_catches_a_colliding_path():
    """The oracle is not vacuous: a straight joint motion through a box is flagged, and a path
    that grazes a box by less than the clearance is flagged too."""
    robot = ap.robots.ur5()
    q0, q1 = np.array([-0.6, -1.2, 1.3, -1.6, -1.57, 0.0]), np.array([0.6, -1.2, 1.3, -1.6, -1.57, 0.0])
    mid = robot.fk((q0 + q1) / 2)[:3, 3]
    box = ap.Box(center=mid, size=[0.1, 0.1, 0.1])
    clr = capsule_clearance(robot, (box,), densify(np.vstack([q0, q1]), RECHECK_STEP_RAD))
    assert clr.min() < 0.0
    ok, bad, _ = ap.planning.planner.validate_q_path(robot, ap.Scene([box]), np.vstack([q0, q1]))
    assert not ok and bad == 0
    # Agreement with the core's exact capsule-box distance at single states near a plate
    # above the flange (sampling at 0.5 mm over-estimates by at most 0.25 mm).
    flange = robot.fk(q0)[:3, 3]
    for dz in (0.05, 0.15, 0.2, 0.3):
        plate = ap.Box(center=flange + [0, 0, dz], size=[0.1, 0.1, 0.02])
        ours = capsule_clearance(robot, (plate,), q0[None], axis_step_m=0.0005)[0]
        _, _, core = ap.planning.planner.validate_q_path(robot, ap.Scene([plate]), q0[None], clearance_m=0.0)
        if core > 0:  # the core reports depth only coarsely once a capsule is inside
            assert core - 1e-9 <= ours <= core + 5e-4, (dz, ours, core)
        else:
            assert ours < 0
