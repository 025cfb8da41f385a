"""ap.plan: statuses, determinism, and an independent dense re-check of every success."""

from __future__ import annotations

import numpy as np
import pytest

import armplan as ap
from oracle.capsules import CapsuleChecker, load_capsule_model, self_checked_pairs

ROBOT = ap.robots.aubo_i10()
CASES = ap.paper.arm_cases()
ORACLE_MODELS = {name: load_capsule_model(f"{name}_capsules.json") for name in ("ur5", "aubo_i10")}


def independent_min_clearance(robot: ap.Robot, boxes: tuple[ap.Box, ...], trajectory: np.ndarray) -> tuple[float, float]:
    """Re-check by oracle/capsules.py (own URDF FK, exact segment distances): smallest capsule-box
    and self clearance over the trajectory sampled at <= 0.005 rad per joint."""
    model = ORACLE_MODELS[robot.name]
    assert len(robot.capsules) == len(model.cap_links), "a robot the oracle does not model"
    q = np.asarray(trajectory, float)
    assert np.all(q >= model.joint_lower) and np.all(q <= model.joint_upper), "joint limits"
    c = CapsuleChecker(model, boxes, self_checked_pairs(model)).check_path(q, 0.005)
    return float(c.obstacle_m.min()), float(c.self_m.min())


def assert_valid_success(result: ap.PlanResult, boxes: tuple[ap.Box, ...], clearance: float) -> None:
    assert result, result
    assert result.trajectory.shape[1] == 6 and len(result.trajectory) >= 2
    assert len(result.trajectory_s) == len(result.trajectory)
    assert result.tool_trajectory.shape == (len(result.trajectory), 3)
    clr, self_clr = independent_min_clearance(result.robot, boxes, result.trajectory)
    # Exact distances at the samples: no slack below the clearance.
    assert clr >= clearance, clr
    assert self_clr >= 0.0, self_clr


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_paper_case_full_plan_is_independently_valid(case: str) -> None:
    c = CASES[case]
    s = ap.PlannerSettings()
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose, settings=s)
    assert_valid_success(r, c.obstacles, s.clearance_m)
    np.testing.assert_allclose(r.trajectory[0], c.start_q, atol=1e-12)
    np.testing.assert_allclose(ROBOT.fk(r.trajectory[-1]), c.goal_pose, atol=1e-6)
    assert set(r.stats.time_per_stage_secs) == {"search", "ik", "posture", "fallback", "smoothing", "validation"}
    assert r.stats.tool_path_length_m > 0 and r.stats.joint_path_length_rad > 0


def test_flange_geometry_and_lengths_come_from_the_core_as_fk_and_numpy_give_them() -> None:
    """The core fills waypoints, tool points, the tool trajectory and both lengths in the planning
    call (no FK in Python); re-derived here with robot.fk and numpy."""
    c = CASES["case2"]
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose)
    assert r
    np.testing.assert_array_equal(r.waypoints, ROBOT.fk(r.q_path))
    np.testing.assert_array_equal(r.tool_points, ROBOT.fk(r.q_path)[:, :3, 3])
    np.testing.assert_array_equal(r.tool_trajectory, ROBOT.fk(r.trajectory)[:, :3, 3])
    tool_len = np.sum(np.linalg.norm(np.diff(r.tool_trajectory, axis=0), axis=1))
    joint_len = np.sum(np.linalg.norm(np.diff(r.trajectory, axis=0), axis=1))
    assert r.stats.tool_path_length_m == pytest.approx(tool_len, rel=1e-12)
    assert r.stats.joint_path_length_rad == pytest.approx(joint_len, rel=1e-12)
    failed = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=np.full(6, 100.0))
    assert not failed
    assert failed.waypoints.shape == (0, 4, 4) and failed.tool_points.shape == (0, 3)
    assert failed.tool_trajectory.shape == (0, 3) and failed.stats.tool_path_length_m == 0.0


def test_endpoint_arrays_passed_straight_to_the_core_keep_the_python_messages() -> None:
    """float64 (6,) / (4, 4) arrays skip the Python checks; a bad one still gets their message."""
    c = CASES["case1"]
    bad_pose = c.goal_pose.copy()
    bad_pose[0, 1] = 1e-3
    with pytest.raises(ap.errors.InvalidInputError, match=r"goal\[:3, :3\] must be a rotation"):
        ap.plan(ROBOT, c.scene(), start=c.start_q, goal=bad_pose)
    bad_q = c.start_q.copy()
    bad_q[2] = np.nan
    with pytest.raises(ap.errors.InvalidInputError, match="start must be finite"):
        ap.plan(ROBOT, c.scene(), start=bad_q, goal=c.goal_pose)
    listed = ap.plan(ROBOT, c.scene(), start=list(c.start_q), goal=c.goal_pose.tolist())
    direct = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose)
    np.testing.assert_array_equal(listed.trajectory, direct.trajectory)


def test_straight_line_free_case() -> None:
    c = CASES["case1"]
    far = (ap.Box(center=[2.0, 2.0, 2.0], size=[0.1, 0.1, 0.1]),)
    goal = c.start_pose.copy()
    goal[:3, 3] += [0.0, 0.1, 0.05]
    r = ap.plan(ROBOT, ap.Scene(far), start=c.start_q, goal=goal)
    assert_valid_success(r, far, 0.015)
    assert r.stats.fallback_stretches == ()
    assert r.stats.posture_adjustments == 0
    assert r.stats.tool_path_length_m == pytest.approx(np.hypot(0.1, 0.05), rel=0.05)


def test_fixed_orientation_collides_so_adjustment_or_fallback_is_needed() -> None:
    """Paper case 1: holding the orientation along the tool path brings a link into the wall
    (the scene file's fixed_orientation_tool_path_min_link_clearance_m < 0)."""
    c = CASES["case1"]
    assert c.meta["fixed_orientation_tool_path_min_link_clearance_m"] < 0
    r_fixed = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose,
                      settings=ap.PlannerSettings(use_posture_adjustment=False, use_fallback=False))
    assert not r_fixed
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose,
                settings=ap.PlannerSettings(use_posture_adjustment=True, use_fallback=True))
    assert_valid_success(r, c.obstacles, 0.015)
    assert r.stats.posture_adjustments > 0


def test_case_that_needs_the_fallback() -> None:
    """Without posture adjustment the fixed-slerp orientation puts a link into the wall (case 1):
    the joint-space fallback repairs that stretch."""
    c = CASES["case1"]
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q,
                settings=ap.PlannerSettings(use_posture_adjustment=False))
    assert_valid_success(r, c.obstacles, 0.015)
    assert len(r.stats.fallback_stretches) >= 1
    for i, j in r.stats.fallback_stretches:
        assert 0 <= i < j < len(r.q_path)


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_paper_cases_succeed_with_posture_adjustment_alone(case: str) -> None:
    c = CASES[case]
    s = ap.PlannerSettings(use_fallback=False)
    for goal in (c.goal_q, c.goal_pose):
        r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=goal, settings=s)
        assert_valid_success(r, c.obstacles, s.clearance_m)
        assert r.stats.fallback_stretches == ()
        assert r.stats.posture_adjustments > 0
        target = ROBOT.fk(goal) if goal.shape == (6,) else goal
        np.testing.assert_allclose(ROBOT.fk(r.trajectory[-1]), target, atol=1e-6)


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_table7_subset_posture_adjustment_alone(case: str) -> None:
    """Table VII protocol, r = 5 mm, a seeded subset of 50: posture adjustment without the
    fallback succeeds on >= 49 (the paper: 99.2-99.3 %), each success independently valid."""
    c = CASES[case]
    s = ap.PlannerSettings(use_fallback=False)
    starts, goals = ap.paper.table7_queries(case, 0.005, 50)
    ok = 0
    for st, g in zip(starts, goals):
        q = ROBOT.ik(st, q_near=c.start_q)[0]
        r = ap.plan(ROBOT, c.scene(), start=q, goal=g, settings=s)
        if r:
            assert_valid_success(r, c.obstacles, s.clearance_m)
            assert r.stats.fallback_stretches == ()
            np.testing.assert_allclose(ROBOT.fk(r.trajectory[-1]), g, atol=1e-6)
            ok += 1
    assert ok >= 49, ok


def test_unreachable_goal() -> None:
    c = CASES["case1"]
    goal = c.goal_pose.copy()
    goal[:3, 3] = [3.0, 0.0, 0.5]
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=goal)
    assert r.status is ap.PlanStatus.GOAL_UNREACHABLE and not r
    assert "reach" in r.message
    assert r.trajectory.shape == (0, 6)


def test_ik_without_solution_inside_reach() -> None:
    c = CASES["case1"]
    goal = c.goal_pose.copy()
    goal[:3, 3] = [0.0, 0.0, 0.3]  # inside the |d4| cylinder around J1: no IK
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=goal)
    assert r.status is ap.PlanStatus.IK_NO_SOLUTION, r


def test_start_in_collision_and_out_of_limits() -> None:
    c = CASES["case1"]
    q = c.start_q
    pos = ROBOT.fk(q)[:3, 3]
    blocker = (ap.Box(center=pos, size=[0.2, 0.2, 0.2]),)
    r = ap.plan(ROBOT, ap.Scene(blocker), start=q, goal=c.goal_pose)
    assert r.status is ap.PlanStatus.START_IN_COLLISION and not r
    bad = q.copy()
    bad[1] = 3.2
    r = ap.plan(ROBOT, c.scene(), start=bad, goal=c.goal_pose)
    assert r.status is ap.PlanStatus.START_OUT_OF_LIMITS
    assert "joint 1" in r.message
    r = ap.plan(ROBOT, c.scene(), start=q, goal=bad)
    assert r.status is ap.PlanStatus.GOAL_OUT_OF_LIMITS


def test_goal_in_collision() -> None:
    c = CASES["case1"]
    pos = c.goal_pose[:3, 3]
    blocker = (ap.Box(center=pos, size=[0.3, 0.3, 0.3]),)
    r = ap.plan(ROBOT, ap.Scene(blocker), start=c.start_q, goal=c.goal_pose)
    assert r.status is ap.PlanStatus.GOAL_IN_COLLISION


def test_deterministic_with_seed() -> None:
    c = CASES["case2"]
    s = ap.PlannerSettings(seed=7)
    a = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q, settings=s)
    b = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q, settings=s)
    assert a.status is b.status
    np.testing.assert_array_equal(a.q_path, b.q_path)
    np.testing.assert_array_equal(a.trajectory, b.trajectory)


def test_ur5_scene() -> None:
    ur5 = ap.robots.ur5()
    q0 = np.array([0.0, -1.2, 1.2, -1.5, -1.5, 0.0])
    p0 = ur5.fk(q0)
    goal = p0.copy()
    goal[:3, 3] += [0.0, 0.3, 0.0]
    mid = (p0[:3, 3] + goal[:3, 3]) / 2
    boxes = (ap.Box(center=mid + [0.0, 0.0, -0.05], size=[0.06, 0.03, 0.06]),)
    r = ap.plan(ur5, ap.Scene(boxes), start=q0, goal=goal)
    assert_valid_success(r, boxes, 0.015)


def test_bad_settings_raise() -> None:
    c = CASES["case1"]
    with pytest.raises(ap.InvalidInputError):
        ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_pose, settings=ap.PlannerSettings(d0_m=-1.0))
    with pytest.raises(ap.InvalidInputError):
        ap.plan(ROBOT, c.scene(), start=np.zeros(5), goal=c.goal_pose)
    with pytest.raises(ap.InvalidInputError):
        ap.plan(ROBOT, c.scene(), start=np.full(6, np.nan), goal=c.goal_pose)


def test_table7_queries_all_succeed_and_validate() -> None:
    c = CASES["case1"]
    starts, goals = ap.paper.table7_queries("case1", 0.05, 10)
    for s, g in zip(starts, goals):
        q = ROBOT.ik(s, q_near=c.start_q)[0]
        r = ap.plan(ROBOT, c.scene(), start=q, goal=g)
        assert_valid_success(r, c.obstacles, 0.015)


@pytest.mark.parametrize("planner", ap.PLANNERS)
def test_every_planner_through_the_same_call(planner: str) -> None:
    c = CASES["case1"]
    s = ap.PlannerSettings(time_limit_secs=60.0, max_nodes=2_000_000)
    r = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q, settings=s, planner=planner)
    assert_valid_success(r, c.obstacles, s.clearance_m)
    np.testing.assert_array_equal(r.q_path[0], c.start_q)
    np.testing.assert_array_equal(r.q_path[-1], c.goal_q)
    again = ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q, settings=s, planner=planner)
    np.testing.assert_array_equal(r.trajectory, again.trajectory)
    with pytest.raises(ap.InvalidInputError, match="planner"):
        ap.plan(ROBOT, c.scene(), start=c.start_q, goal=c.goal_q, planner="rrt")


def test_the_posture_field_acts_on_the_hulls_of_a_mesh_robot_unless_asked_otherwise() -> None:
    """Default: each link's nearest pair on its convex hulls; ``on_hulls=False``: its bounding
    capsule (the field before the hulls). The bounding capsules of the UR5 + Robotiq are centimetres
    fatter, so on a start 3 cm below a slab the two fields turn the tool differently; both plans are
    validated successes."""
    assert ap.PostureStage().on_hulls is True
    robot = ap.robots.ur5_robotiq()
    start = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])
    goal = np.array([0.5, -0.8, 1.2, -1.9, -1.57, 0.3])
    probe = ap.Scene([ap.Box(center=[0.0, 0.0, 3.05], size=[4.0, 4.0, 0.1])])
    top = 3.0 - min(r["distance_m"] for r in robot.clearance(start, probe, max_distance_m=5.0)
                    if r["other_kind"] == "obstacle")
    scene = ap.Scene([ap.Box(center=[0.0, 0.0, top + 0.03 + 0.05], size=[4.0, 4.0, 0.1])])
    base = ap.PlannerSettings()
    capsules = base.replace(posture=base.posture.replace(on_hulls=False))
    assert capsules.posture.on_hulls is False and "on_hulls=False" in repr(capsules)
    on_hulls, on_capsules = (ap.plan(robot, scene, start=start, goal=goal, settings=s) for s in (base, capsules))
    assert on_hulls and on_capsules, (on_hulls.message, on_capsules.message)
    assert not np.array_equal(np.asarray(on_hulls.q_path), np.asarray(on_capsules.q_path))


def test_settings_are_the_core_class_nested_by_stage() -> None:
    import pickle

    s = ap.PlannerSettings(clearance_m=0.01, use_fallback=False, posture=ap.PostureStage(d0_m=0.03))
    assert type(s) is ap._core.PlannerSettings
    assert s.validation.clearance_m == s.clearance_m == 0.01
    assert s.fallback.enabled is False and s.use_fallback is False
    assert s.posture.d0_m == 0.03 and s.posture.k_r == ap.PostureStage().k_r
    assert pickle.loads(pickle.dumps(s)) == s
    assert s.replace(seed=5) != s and s.replace(seed=5).fallback.seed == 5 and s.fallback.seed == 0
    assert s.replace(smoothing=False).smoothing.enabled is False
    assert "clearance_m=0.01" in repr(s) and "enabled=False" in repr(s)
    with pytest.raises(ap.InvalidInputError, match="posture.d0_m"):
        ap.PlannerSettings(d0_m=-1.0)
    with pytest.raises(ap.InvalidInputError, match="max_nodes"):
        ap.PlannerSettings(max_nodes=True)
    with pytest.raises(ap.InvalidInputError, match="no_such"):
        ap.PlannerSettings(no_such=1)


def test_statuses_and_faults_are_core_classes() -> None:
    import pickle

    assert ap.PlanStatus is ap._core.PlanStatus
    assert pickle.loads(pickle.dumps(ap.PlanStatus.NO_PATH)) is ap.PlanStatus.NO_PATH
    assert ap.PlanStatus.from_name("TIME_LIMIT") is ap.PlanStatus.TIME_LIMIT
    assert [m.name for m in ap.PlanStatus.members()][:2] == ["SUCCESS", "START_IN_COLLISION"]
    c = CASES["case1"]
    bad = c.start_q.copy()
    bad[1] = 3.2
    s = ap.PlannerSettings()
    report = ap._core.plan(ROBOT._core, c.scene()._core, bad.reshape(1, 6), c.goal_q.reshape(1, 6), s)
    assert report.status is ap.PlanStatus.START_OUT_OF_LIMITS
    f = report.fault
    assert f.kind is ap._core.FaultKind.OUT_OF_LIMITS and f.joint == 1 and f.position_rad == 3.2
    lo, hi = ROBOT.joint_limits[1]
    assert f.limits_rad == (lo, hi)
    pos = ROBOT.fk(c.start_q)[:3, 3]
    scene = ap.Scene((ap.Box(center=pos, size=[0.2, 0.2, 0.2]),))
    report = ap._core.plan(ROBOT._core, scene._core, c.start_q.reshape(1, 6), c.goal_q.reshape(1, 6), s)
    assert report.status is ap.PlanStatus.START_IN_COLLISION
    assert report.fault.kind is ap._core.FaultKind.OBSTACLE and report.fault.obstacle == 0
    assert report.fault.distance_m < s.clearance_m and len(report.fault.links) == 1
