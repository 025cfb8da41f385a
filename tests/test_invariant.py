"""The validation invariant at scale (issues 7, 13): plan 2,000 random queries on 200 random scenes
(UR5 and AUBO-i10) and re-check every success with oracle/capsules.py, which shares no code with
the planner (its own URDF FK, the capsule JSON as data, exact closed-form distances). A success
whose trajectory, sampled every RECHECK_STEP_RAD, comes closer to a box than the clearance,
brings two checked capsules into contact (links >= 3 joints apart, less the file's disabled pairs), leaves the
joint limits, or does not join start to goal is a violation; zero are allowed, no slack.
On top, realistic cluttered problems (UR5 + Robotiq meshes in MoveIt scenes) are judged by the
mesh oracle (coal), the timed motion included."""

from __future__ import annotations

import time

import numpy as np
import pytest

import armplan as ap
from oracle.capsules import CapsuleChecker, load_capsule_model, self_checked_pairs
from reliability_support import random_scene_queries

CLEARANCE_M = 0.015
SETTINGS = ap.PlannerSettings(clearance_m=CLEARANCE_M, time_limit_secs=0.5, max_nodes=20_000)
SCENES_PER_ROBOT, QUERIES_PER_SCENE = 100, 10  # x 2 robots = 2,000 plans
#: Joint spacing of the re-check along the validated piecewise-linear trajectory (rad): 5x finer
#: than the planner's validation step (0.005 rad).
RECHECK_STEP_RAD = 0.001
#: The planner's default self clearance (capsules must not touch).
SELF_CLEARANCE_M = 0.0
RECHECK_STATS = {"samples": 0, "min_obstacle_m": np.inf, "min_self_m": np.inf, "secs": 0.0}
MODELS = {name: load_capsule_model(f"{name}_capsules.json") for name in ("ur5", "aubo_i10")}
#: Self-collision pairs re-checked: links >= 3 joints apart, minus the capsule file's disabled pairs
#: (the core's rule for capsule robots, spelled out independently; ``Robot.collision_pairs`` must
#: list the same pairs — test_the_listed_pairs_are_the_checked_pairs).
SELF_PAIRS = {name: self_checked_pairs(model) for name, model in MODELS.items()}


def check_success(name: str, robot: ap.Robot, boxes, start, goal, result: ap.PlanResult) -> list[str]:
    problems = []
    traj = result.trajectory
    if traj.ndim != 2 or traj.shape[1] != 6 or len(traj) < 2:
        return [f"trajectory shape {traj.shape}"]
    if not np.allclose(traj[0], start, atol=1e-9) or not np.allclose(traj[-1], goal, atol=1e-9):
        problems.append("trajectory does not join start to goal")
    model = MODELS[name]  # joint limits from the URDF text, not from the robot object
    if np.any(traj < model.joint_lower) or np.any(traj > model.joint_upper):
        problems.append("trajectory leaves the joint limits")
    checker = CapsuleChecker(model, boxes, SELF_PAIRS[name])
    clr = checker.check_path(traj, RECHECK_STEP_RAD)
    RECHECK_STATS["samples"] += len(clr.q)
    RECHECK_STATS["min_obstacle_m"] = min(RECHECK_STATS["min_obstacle_m"], float(clr.obstacle_m.min()))
    RECHECK_STATS["min_self_m"] = min(RECHECK_STATS["min_self_m"], float(clr.self_m.min()))
    problems += clr.violations(CLEARANCE_M, SELF_CLEARANCE_M)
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
                    t1 = time.perf_counter()
                    violations += [f"{name} scene {si} query {qi}: {p}" for p in check_success(name, robot, boxes, start, goal, r)]
                    RECHECK_STATS["secs"] += time.perf_counter() - t1
                    worst_clearance = min(worst_clearance, r.stats.min_clearance_m)
                else:
                    assert len(r.trajectory) == 0, "a failure carries no trajectory"
    elapsed = time.perf_counter() - t0
    print(f"\n{counts} in {elapsed:.0f} s; smallest reported clearance {worst_clearance:.4f} m; "
          f"independent re-check: {RECHECK_STATS['samples']} states at {RECHECK_STEP_RAD} rad in "
          f"{RECHECK_STATS['secs']:.0f} s, smallest obstacle clearance {RECHECK_STATS['min_obstacle_m']:.4f} m, "
          f"smallest self clearance {RECHECK_STATS['min_self_m']:.4f} m")
    assert not violations, "\n".join(violations[:20])
    for name, c in counts.items():
        assert sum(c.values()) == SCENES_PER_ROBOT * QUERIES_PER_SCENE
        # The test must exercise successes, not only failures.
        assert c.get("SUCCESS", 0) >= SCENES_PER_ROBOT * QUERIES_PER_SCENE // 2, (name, c)


def test_the_validator_catches_a_colliding_path():
    """The oracle is not vacuous: a straight joint motion through a box is flagged, its distances
    agree with the core's at single states, and its self-collision verdict agrees with the core's
    on random states of both robots."""
    robot = ap.robots.ur5()
    checker_of = lambda boxes: CapsuleChecker(MODELS["ur5"], boxes, SELF_PAIRS["ur5"])  # noqa: E731
    q0, q1 = np.array([-0.6, -1.2, 1.3, -1.6, -1.57, 0.0]), np.array([0.6, -1.2, 1.3, -1.6, -1.57, 0.0])
    mid = robot.fk((q0 + q1) / 2)[:3, 3]
    box = ap.Box(center=mid, size=[0.1, 0.1, 0.1])
    assert checker_of((box,)).check_path(np.vstack([q0, q1]), RECHECK_STEP_RAD).violations(0.0)
    ok, bad, _ = ap.planning.planner.validate_q_path(robot, ap.Scene([box]), np.vstack([q0, q1]))
    assert not ok and bad == 0
    # Agreement with the core's capsule-box distance at single states near a tilted plate above
    # the flange: both are exact, so they agree to rounding.
    flange = robot.fk(q0)[:3, 3]
    for dz in (0.05, 0.15, 0.2, 0.3):
        plate = ap.Box(center=flange + [0, 0, dz], size=[0.1, 0.1, 0.02], rpy=[0.3, -0.2, 0.7])
        ours = float(checker_of((plate,)).clearances(q0[None]).obstacle_m[0])
        _, _, core = ap.planning.planner.validate_q_path(robot, ap.Scene([plate]), q0[None], clearance_m=0.0)
        if core > 0:  # the core reports depth only coarsely once a capsule is inside
            assert abs(ours - core) <= 1e-6, (dz, ours, core)
        else:
            assert ours < 0
    rng = np.random.default_rng(3)
    for name, robot in (("ur5", ap.robots.ur5()), ("aubo_i10", ap.robots.aubo_i10())):
        qs = rng.uniform(MODELS[name].joint_lower.clip(-np.pi), MODELS[name].joint_upper.clip(max=np.pi), (600, 6))
        ours = CapsuleChecker(MODELS[name], (), SELF_PAIRS[name]).clearances(qs).self_m >= SELF_CLEARANCE_M
        core = np.array([ap.planning.planner.validate_q_path(robot, ap.Scene([]), q[None], clearance_m=0.0)[0] for q in qs])
        assert (~ours).sum() >= 20, (name, "too few self-colliding samples to compare")
        assert np.array_equal(ours, core), (name, np.flatnonzero(ours != core)[:5])


def test_the_oracle_distances_are_exact():
    """Closed forms against dense brute force (never below it, within its sampling error), degenerate
    segments (points) included."""
    from oracle.capsules import OrientedBox, point_box_signed, segment_box_signed, segment_segment_distance

    rng = np.random.default_rng(5)
    n = 300
    a = rng.uniform(-1, 1, (n, 3))
    b = a + rng.normal(0, 0.5, (n, 3))
    b[:30] = a[:30]
    t = np.linspace(0.0, 1.0, 20_001)
    box = OrientedBox(rng.uniform(-0.3, 0.3, 3), ap.rotation_from_rpy(rng.uniform(-3, 3, 3)), rng.uniform(0.05, 0.5, 3))
    exact = segment_box_signed(a, b, box)
    la, d = (a - box.center) @ box.rotation, (b - a) @ box.rotation
    brute = np.array([point_box_signed(la[i] + t[:, None] * d[i], box.half).min() for i in range(n)])
    assert np.all(exact <= brute + 1e-12) and np.all(brute - exact <= 1e-4), (brute - exact).max()
    assert (exact < 0).sum() >= 10  # some segments pass through the box
    p2 = rng.uniform(-1, 1, (n, 3))
    q2 = p2 + rng.normal(0, 0.5, (n, 3))
    q2[15:45] = p2[15:45]
    exact = segment_segment_distance(a, b, p2, q2)
    s = t[::40]
    brute = np.array([np.linalg.norm((a[i] + s[:, None] * (b[i] - a[i]))[:, None] - (p2[i] + s[:, None] * (q2[i] - p2[i]))[None],
                                     axis=2).min() for i in range(n)])
    assert np.all(exact <= brute + 1e-12) and np.all(brute - exact <= 5e-3), (brute - exact).max()


def test_the_listed_pairs_are_the_checked_pairs():
    """``Robot.collision_pairs`` (from the core's validator) and the oracle's independent
    spelling of the rule name the same link pairs for both capsule robots."""
    for name, robot in (("ur5", ap.robots.ur5()), ("aubo_i10", ap.robots.aubo_i10())):
        listed = {frozenset(p) for p in robot.collision_pairs}
        assert listed == {frozenset(p) for p in SELF_PAIRS[name]}, name


#: Realistic cluttered problems of benches/realistic_scenes.py planned on top of the 2,000 above
#: (the UR5 + Robotiq with its meshes in MoveIt scenes): per family, problems 1..REALISTIC_PER_FAMILY
#: (the smoke test plans problem 0).
REALISTIC_PER_FAMILY = 2


@pytest.mark.slow
def test_realistic_successes_pass_the_mesh_oracle(tmp_path):
    """Every success on realistic scenes, trajectory densified to 0.001 rad, and the motion a
    controller executes (``result.timed`` at 1 ms, straight motions between samples densified the
    same way), judged by tests/oracle's coal checker on the STL meshes (own URDF/SRDF parsing and
    FK, self-collision included): no contact anywhere, and no robot body nearer an obstacle than the
    clearance the result states (the requested one unless an end state is nearer, see
    tests/test_clearance.py)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))
    import realistic
    import realistic_scenes as rs
    from oracle import default_checker

    robot = realistic.armplan_robot()
    checker = default_checker()
    solved, violations = 0, []
    for family in rs.FAMILIES:
        for index in range(1, REALISTIC_PER_FAMILY + 1):
            p = rs.generate(family, index, 7)
            scene_path, _ = rs.write_problem(p, tmp_path)
            res = ap.plan(robot, realistic.armplan_scene(scene_path, robot), start=p.start_q, goal=p.goal_q)
            if not res:
                continue
            solved += 1
            timed = ap.planning.timing.time_parameterize(
                res, 0.001, acceleration_limits=realistic.TIMED_ACCELERATION_LIMITS_RAD_S2)
            for what, q in (("trajectory", res.trajectory), ("timed", timed.q)):
                rep = checker.check_path(np.asarray(q, float), scene_path, resolution_rad=0.001,
                                         obstacle_clearance_m=res.stats.clearance_m)
                if not rep.ok:
                    why = rep.first_collision or rep.limit_violation or (
                        f"{rep.obstacle_closest_pair} {rep.obstacle_min_distance_m * 1e3:.2f} mm from an obstacle"
                        f" < {res.stats.clearance_m * 1e3:.2f} mm")
                    violations.append(f"{p.name} {what}: {why}")
    assert not violations, violations
    # Most must plan, else this checks little (the benchmark's figures say how many).
    assert solved >= len(rs.FAMILIES) * REALISTIC_PER_FAMILY // 2, solved
