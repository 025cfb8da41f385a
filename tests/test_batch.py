"""Batch planning: input order, identical results for any worker count and for Ray, one failure
never stops the batch."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest
from fakes import FakeRobot, witness_result

import armplan as ap
from armplan.batch import QueryError, as_queries, plan_many
from armplan.planning.result import PlanResult, PlanStats, PlanStatus

CALLS: list[str] = []


def fake_plan(robot, scene, *, start, goal, settings=None):
    """Deterministic stand-in for ap.plan: a straight joint path, checked against the scene."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    if start.shape != (6,):
        raise ap.InvalidInputError(f"start must be (6,), got {start.shape}")
    CALLS.append(threading.current_thread().name)
    traj = np.linspace(start, goal, 30)
    tool = np.asarray([robot.fk(q)[:3, 3] for q in traj])
    caps = np.asarray([robot.link_capsules(q) for q in traj])
    d = scene.distance_to_segments(caps[:, :, 0].reshape(-1, 3), caps[:, :, 1].reshape(-1, 3)).reshape(len(traj), -1)
    clearance = float(np.min(d - robot.capsule_radii))
    ok = clearance > (0.0 if settings is None else settings)
    return PlanResult(status=PlanStatus.SUCCESS if ok else PlanStatus.NO_PATH, message="" if ok else "straight line collides",
                      robot=robot, scene=scene, q_path=traj[[0, -1]], tool_points=tool[[0, -1]],
                      trajectory=traj if ok else np.zeros((0, 6)), trajectory_s=np.linspace(0, 1, 30) if ok else np.zeros(0),
                      tool_trajectory=tool if ok else np.zeros((0, 3)),
                      stats=PlanStats(min_clearance_m=clearance, tool_path_length_m=float(np.sum(np.linalg.norm(np.diff(tool, axis=0), axis=1)))))


def queries(n: int, seed: int = 3):
    case = ap.paper.arm_cases()["case1"]
    rng = np.random.default_rng(seed)
    return [(case.start_q + rng.normal(0, 0.3, 6), case.goal_q + rng.normal(0, 0.3, 6)) for _ in range(n)]


def untimed(stats) -> dict:
    """Stats without the wall-clock fields (which differ run to run)."""
    d = dataclasses.asdict(stats)
    d.pop("time_per_stage_secs", None)
    d.pop("total_time_secs", None)
    return d


def same(a, b) -> bool:
    if isinstance(a, QueryError) or isinstance(b, QueryError):
        return a == b
    return (a.status is b.status and a.message == b.message and untimed(a.stats) == untimed(b.stats)
            and all(np.array_equal(getattr(a, f), getattr(b, f)) for f in ("q_path", "trajectory", "tool_trajectory")))


@pytest.fixture(scope="module")
def setup():
    r = witness_result("case1")
    return r.robot, r.scene


def test_results_in_input_order_and_equal_for_any_worker_count(setup):
    robot, scene = setup
    qs = queries(40)
    one = plan_many(robot, scene, qs, workers=1, planner=fake_plan, progress=False)
    assert len(one) == 40
    for (s, g), res in zip(qs, one):
        np.testing.assert_array_equal(res.q_path[0], s)
        np.testing.assert_array_equal(res.q_path[-1], g)
    assert {r.status for r in one} == {PlanStatus.SUCCESS, PlanStatus.NO_PATH}  # a meaningful mix
    CALLS.clear()
    for workers, chunk in ((2, None), (3, 1), (8, 7)):
        many = plan_many(robot, scene, qs, workers=workers, planner=fake_plan, progress=False, chunk_size=chunk)
        assert all(same(a, b) for a, b in zip(one, many))
    assert len({c for c in CALLS if c.startswith("armplan")}) >= 2  # really ran on several threads
    procs = plan_many(robot, scene, qs, workers=2, backend="processes", planner=fake_plan, progress=False, chunk_size=6)
    assert all(same(a, b) for a, b in zip(one, procs))
    assert procs[0].robot is robot and procs[0].scene is scene  # re-attached in this process


def test_one_failure_never_stops_the_batch(setup):
    robot, scene = setup
    qs = queries(6)
    qs[2] = (np.zeros(5), qs[2][1])  # malformed start: the planner raises
    out = plan_many(robot, scene, qs, workers=2, planner=fake_plan, progress=False)
    assert isinstance(out[2], QueryError) and not out[2]
    assert out[2].index == 2 and out[2].error_type == "InvalidInputError" and "(5,)" in out[2].message
    assert all(isinstance(r, PlanResult) for i, r in enumerate(out) if i != 2)


def test_settings_and_query_forms(setup, capsys):
    robot, scene = setup
    qs = queries(4)
    starts, goals = np.asarray([s for s, _ in qs]), np.asarray([g for _, g in qs])
    a = plan_many(robot, scene, (starts, goals), workers=2, planner=fake_plan, progress=False)
    b = plan_many(robot, scene, [{"start": s, "goal": g} for s, g in qs], workers=1, planner=fake_plan, progress=True)
    assert all(same(x, y) for x, y in zip(a, b))
    assert "plan" in capsys.readouterr().err  # the tqdm bar went to stderr
    strict = plan_many(robot, scene, qs, planner=fake_plan, settings=1e9, progress=False)
    assert all(r.status is PlanStatus.NO_PATH for r in strict)  # settings reach the planner
    assert plan_many(robot, scene, [], planner=fake_plan) == []
    with pytest.raises(ap.InvalidInputError, match="workers"):
        plan_many(robot, scene, qs, workers=0, planner=fake_plan)
    with pytest.raises(ap.InvalidInputError, match="backend"):
        plan_many(robot, scene, qs, backend="mpi", planner=fake_plan)
    with pytest.raises(ap.InvalidInputError, match=r"queries\[0\]"):
        as_queries([{"start": 1}])


def test_ray_backend_equals_threads(setup):
    import sys

    import fakes
    import ray  # the [ray] extra: when it is installed, this test must run

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ray.cloudpickle.register_pickle_by_value(fakes)
    robot, scene = setup
    qs = queries(24, seed=11)
    threads = plan_many(robot, scene, qs, workers=2, planner=fake_plan, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        distributed = plan_many(robot, scene, qs, backend="ray", workers=2, planner=fake_plan, progress=False, chunk_size=5)
    finally:
        ray.shutdown()
    assert len(distributed) == len(qs)
    assert all(same(a, b) for a, b in zip(threads, distributed))
    assert distributed[0].robot is robot and distributed[0].scene is scene  # re-attached on the driver




def test_real_planner_is_deterministic_across_workers_and_ray():
    import ray

    robot = ap.robots.aubo_i10()
    case = ap.paper.arm_cases()["case1"]
    scene = case.scene()
    starts, goals = ap.paper.table7_queries("case1", 0.05, 8)
    one = plan_many(robot, scene, (starts, goals), workers=1, progress=False)
    two = plan_many(robot, scene, (starts, goals), workers=2, progress=False)
    procs = plan_many(robot, scene, (starts, goals), workers=2, backend="processes", progress=False)
    assert all(same(a, b) for a, b in zip(one, procs))
    assert all(isinstance(r, PlanResult) for r in one)
    assert sum(bool(r) for r in one) >= 4
    assert all(same(a, b) for a, b in zip(one, two))
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        distributed = plan_many(robot, scene, (starts, goals), backend="ray", workers=2, progress=False, chunk_size=3)
    finally:
        ray.shutdown()
    assert all(same(a, b) for a, b in zip(one, distributed))


def test_processes_take_a_urdf_robot_whose_files_are_gone(tmp_path):
    """The robot reaches spawned workers pickled whole (chain, limits, capsules), not by a path."""
    from armplan.robots import data_text

    (tmp_path / "arm.urdf").write_text(data_text("aubo_i10.urdf"))
    (tmp_path / "arm_capsules.json").write_text(data_text("aubo_i10_capsules.json"))
    robot = ap.Robot.from_urdf(tmp_path / "arm.urdf", base_link="base_link", flange_link="wrist3_Link",
                               capsules=tmp_path / "arm_capsules.json", name="my_arm")
    (tmp_path / "arm.urdf").unlink()
    (tmp_path / "arm_capsules.json").unlink()
    scene = ap.paper.arm_cases()["case1"].scene()
    starts, goals = ap.paper.table7_queries("case1", 0.05, 4)
    here = plan_many(robot, scene, (starts, goals), workers=1, progress=False)
    procs = plan_many(robot, scene, (starts, goals), workers=2, backend="processes", progress=False, chunk_size=2)
    assert sum(bool(r) for r in here) >= 2
    assert all(same(a, b) for a, b in zip(here, procs))
    assert procs[0].robot is robot


class _NoPickle:
    def __reduce__(self):
        raise TypeError("this object stays in its process")


def test_unpicklable_arguments_are_named(setup):
    robot, scene = setup
    qs = queries(2)
    with pytest.raises(ap.InvalidInputError, match=r"robot must pickle to reach backend='processes'.*stays in its process"):
        plan_many(_NoPickle(), scene, qs, backend="processes", planner=fake_plan)
    with pytest.raises(ap.InvalidInputError, match=r"settings must pickle to reach backend='processes'"):
        plan_many(robot, scene, qs, backend="processes", planner=fake_plan, settings=_NoPickle())


def test_default_planner_batch_in_the_core_equals_plan_one_by_one():
    """plan_many's threads backend runs ap.plan's batch in the core (planner.plan_batch); each
    slot is what ap.plan returns or raises for that query, for any worker count."""
    robot = ap.robots.aubo_i10()
    scene = ap.paper.arm_cases()["case2"].scene()
    starts, goals = ap.paper.table7_queries("case2", 0.05, 6)
    pairs = list(zip(starts, goals)) + [(np.zeros(5), goals[0]), (np.zeros(6), goals[1]), (starts[2], np.full(6, np.nan))]
    settings = ap.PlannerSettings(clearance_m=0.01)
    expected = []
    for s, g in pairs:
        try:
            expected.append(ap.plan(robot, scene, start=s, goal=g, settings=settings))
        except ap.InvalidInputError as exc:
            expected.append(QueryError(len(expected), type(exc).__name__, str(exc)))
    assert sum(isinstance(e, QueryError) for e in expected) == 2  # a malformed start, a NaN goal
    assert sum(bool(e) for e in expected) >= 4
    for workers in (1, 2):
        got = plan_many(robot, scene, pairs, workers=workers, settings=settings, progress=False)
        assert all(same(a, b) for a, b in zip(expected, got)), workers
        assert all(r.stats.total_time_secs > 0 for r in got if isinstance(r, PlanResult))


def test_core_batch_gives_every_plan_its_own_time_limit_and_reports_progress():
    from armplan.planning.planner import plan_batch

    robot = ap.robots.ur5()
    goal = robot.fk(np.array([0.3, -1.2, 1.3, -1.6, -1.57, 0.0]))
    start = np.array([-0.5, -1.0, 1.0, -1.5, -1.5, 0.0])  # IK steps this fine take minutes
    settings = ap.PlannerSettings(ik_step_m=5e-7, max_nodes=10**9, time_limit_secs=0.3)
    seen: list[int] = []
    results = plan_batch(robot, ap.Scene([]), [(start, goal)] * 4, settings=settings, workers=2, progress=seen.append)
    assert [r.status for r in results] == [PlanStatus.TIME_LIMIT] * 4
    # A budget made once for the batch would leave the later plans no time at all.
    assert all(r.stats.total_time_secs >= 0.25 for r in results), [r.stats.total_time_secs for r in results]
    # Polled while the plans ran (~0.6 s on 2 workers), not only at the end.
    assert seen == sorted(seen) and len(seen) >= 3 and seen[0] < 4, seen


def test_core_batch_refuses_malformed_arguments_by_name():
    from armplan import _core

    robot, scene = ap.robots.ur5(), ap.Scene([])
    q = np.zeros((1, 6))
    with pytest.raises(ap.InvalidInputError, match="goals"):
        _core.plan_batch(robot._core, scene._core, [q, q], [q], ap.PlannerSettings())
    with pytest.raises(ap.InvalidInputError, match="workers"):
        _core.plan_batch(robot._core, scene._core, [q], [q], ap.PlannerSettings(), "apf", 0)
    with pytest.raises(ap.InvalidInputError, match="planner"):
        _core.plan_batch(robot._core, scene._core, [q], [q], ap.PlannerSettings(), "rrt")
