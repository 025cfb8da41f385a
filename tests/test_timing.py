"""Time parameterisation: every sample within the joint limits, at rest at both ends, on the path."""

from __future__ import annotations

import numpy as np
import pytest
from fakes import witness_result

import armplan as ap
from armplan.planning.timing import TimedTrajectory, time_parameterize


def assert_timed_ok(t: TimedTrajectory, path: np.ndarray, dt: float) -> None:
    assert np.all(np.abs(t.qd) <= t.velocity_limits), np.max(np.abs(t.qd) / t.velocity_limits)
    assert np.all(np.abs(t.qdd) <= t.acceleration_limits), np.max(np.abs(t.qdd) / t.acceleration_limits)
    assert t.within_limits()
    assert t.times[0] == 0.0 and np.all(np.diff(t.times) > 0)
    assert np.allclose(np.diff(t.times)[:-1], dt)
    np.testing.assert_array_equal(t.q[0], path[0])
    np.testing.assert_array_equal(t.q[-1], path[-1])
    assert np.all(t.qd[0] == 0) and np.all(t.qd[-1] == 0)
    # No joint can cover its distance faster than at full speed.
    lower = float(np.max(np.sum(np.abs(np.diff(path, axis=0)), axis=0) / t.velocity_limits))
    assert t.duration >= lower


@pytest.mark.parametrize("case", ["case1", "case2"])
@pytest.mark.parametrize("dt", [0.01, 0.004])
def test_witness_paths_are_timed_within_limits(case, dt):
    result = witness_result(case)
    t = result.timed(dt)
    assert isinstance(t, TimedTrajectory) and t.method == "toppra"
    assert_timed_ok(t, result.trajectory, dt)
    # The timed samples stay on the geometric path (the spline through the validated samples).
    seg_a, seg_b = result.trajectory[:-1], result.trajectory[1:]
    d = seg_b - seg_a
    for q in t.q[:: max(1, len(t.q) // 50)]:
        u = np.clip(np.einsum("ij,ij->i", q - seg_a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
        dist = np.min(np.linalg.norm(seg_a + u[:, None] * d - q, axis=1))
        assert dist <= t.path_deviation_rad + 1e-3


def test_single_joint_rest_to_rest_is_near_the_bang_coast_bang_optimum():
    v, a, dist = 2.0, 8.0, 1.5
    path = np.zeros((200, 6))
    path[:, 2] = np.linspace(0.0, dist, 200)
    t = time_parameterize(path, 0.002, velocity_limits=np.full(6, v), acceleration_limits=np.full(6, a))
    assert_timed_ok(t, path, 0.002)
    optimum = dist / v + v / a  # trapezoid: accelerate to v, coast, decelerate
    assert optimum <= t.duration <= optimum * 1.06
    assert np.max(np.abs(t.qd[:, 2])) > 0.95 * v  # it does reach (near) full speed
    assert np.all(t.q[:, [0, 1, 3, 4, 5]] == 0)


def test_random_paths_stay_within_limits():
    rng = np.random.default_rng(7)
    vmax, amax = rng.uniform(0.5, 3, 6), rng.uniform(2, 30, 6)
    for _ in range(5):
        knots = np.cumsum(rng.normal(0, 0.3, (6, 6)), axis=0)
        s = np.linspace(0, 1, 300)
        path = np.stack([np.interp(s, np.linspace(0, 1, 6), knots[:, j]) for j in range(6)], axis=1)
        t = time_parameterize(path, 0.01, velocity_limits=vmax, acceleration_limits=amax)
        assert_timed_ok(t, path, 0.01)


def test_a_static_path_is_one_sample_at_rest():
    path = np.tile(np.linspace(0, 1, 6), (4, 1))
    t = time_parameterize(path, 0.01, velocity_limits=np.ones(6), acceleration_limits=np.ones(6))
    assert t.method == "static" and t.duration == 0.0 and len(t.times) == 1


def test_bad_input_is_a_typed_error():
    result = witness_result("case1")
    with pytest.raises(ap.InvalidInputError, match="dt"):
        result.timed(0.0)
    with pytest.raises(ap.InvalidInputError, match="velocity_limits"):
        time_parameterize(result.trajectory, 0.01, velocity_limits=[1, 1, 1, 1, 1, -1], acceleration_limits=np.ones(6))
    with pytest.raises(ap.InvalidInputError, match="velocity_limits"):
        time_parameterize(result.trajectory, 0.01)  # a bare path has no robot to take limits from
    import dataclasses

    failed = dataclasses.replace(result, status=ap.planning.result.PlanStatus.NO_PATH, trajectory=np.zeros((0, 6)))
    with pytest.raises(ap.InvalidInputError, match="NO_PATH"):
        failed.timed()


# --- Timing on real plans: what is handed out is what was validated (issue 13 item 1) ---------

def _real_plan(case: str = "case1") -> ap.PlanResult:
    c = ap.paper.arm_cases()[case]
    result = ap.plan(ap.robots.aubo_i10(), c.scene(), start=c.start_q, goal=c.goal_pose)
    assert result, result.message
    return result


def test_a_real_plan_is_timed_and_its_executed_motion_keeps_the_clearance():
    from reliability_support import capsule_clearance, densify

    result = _real_plan("case1")
    t = result.timed(0.01)
    assert t.validated and t.within_limits()
    assert_timed_ok(t, result.trajectory, 0.01)
    # Independent re-check (numpy capsules vs boxes, not the core validator) of the executed
    # motion: straight joint motions between the 10 ms samples, densified to 0.001 rad.
    boxes = ap.paper.arm_cases()["case1"].obstacles
    clr = capsule_clearance(result.robot, boxes, densify(t.q, 0.001))
    assert clr.min() >= result.stats.clearance_m - 1e-9, clr.min()


def test_the_timed_motion_check_gives_the_exact_checks_verdict():
    """Timing validates the executed motion with far pairs decided by their bounds (not every
    distance computed exactly): the same verdict as the exact check, on a path that passes and on
    one that does not, with a clearance that is a lower bound of the exact one."""
    from armplan.planning.planner import validate_q_path

    result = _real_plan("case1")
    q = result.timed(0.01).q
    scene, clearance = result.scene, result.stats.clearance_m
    exact = validate_q_path(result.robot, scene, q, clearance_m=clearance)
    fast = validate_q_path(result.robot, scene, q, clearance_m=clearance, exact_clearance=False)
    assert exact[0] and fast[0]
    assert fast[2] <= exact[2] + 1e-12
    # Asked for more clearance than the path keeps, both refuse it at the same segment.
    more = exact[2] + 0.01
    refused = [validate_q_path(result.robot, scene, q, clearance_m=more, exact_clearance=e) for e in (True, False)]
    assert not refused[0][0] and not refused[1][0]
    assert refused[0][1] == refused[1][1]


def test_the_reported_deviation_bounds_the_samples_distance_from_the_polyline():
    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(0, 0.2, (12, 6)), axis=0)
    t = time_parameterize(path, 0.001, velocity_limits=np.ones(6), acceleration_limits=np.full(6, 4.0))
    # each sample against the polyline at the nearest parameter: no farther than the deviation
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
    dense = np.linspace(0.0, s[-1], 400_001)
    chord = np.stack([np.interp(dense, s, path[:, j]) for j in range(6)], axis=1)
    worst = 0.0
    for q in t.q[::7]:
        worst = max(worst, float(np.min(np.max(np.abs(chord - q), axis=1))))
    assert 0.0 < t.path_deviation_rad and worst <= t.path_deviation_rad + 1e-6, (worst, t.path_deviation_rad)


def test_durations_match_the_toppra_package_on_random_paths():
    """The independent check: the toppra package (Pham & Pham's own implementation) on the same spline
    kind and limits gives the same time-optimal duration to within its grid's discretisation."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(5)
    for _ in range(4):
        path = np.cumsum(rng.normal(0, 0.3, (8, 6)), axis=0)
        vmax, amax = rng.uniform(0.5, 3, 6), rng.uniform(2, 30, 6)
        ours = time_parameterize(path, 0.002, velocity_limits=vmax, acceleration_limits=amax, margin=0.0)
        s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
        spline = toppra.SplineInterpolator(s, path, bc_type="natural")
        assert isinstance(spline.cspl, CubicSpline)
        grid = np.unique(np.r_[np.linspace(0.0, s[-1], 2000), s])
        theirs = algo.TOPPRA([constraint.JointVelocityConstraint(np.stack([-vmax, vmax], 1)),
                              constraint.JointAccelerationConstraint(np.stack([-amax, amax], 1))],
                             spline, gridpoints=grid, parametrizer="ParametrizeConstAccel").compute_trajectory(0.0, 0.0)
        assert abs(ours.duration - float(theirs.duration)) <= 0.03 * float(theirs.duration), (ours.duration, theirs.duration)


def test_a_timed_motion_that_fails_validation_is_refined_then_refused(monkeypatch):
    import armplan.planning.timing as timing

    result = _real_plan("case1")
    calls = []

    def failing_twice(_result, _clearance):
        def check(q):
            calls.append(len(q))
            return 3 if len(calls) <= 2 else None
        return check

    monkeypatch.setattr(timing, "_motion_check", failing_twice)
    t = result.timed(0.01)
    assert t.refinements == 2 and len(calls) == 3

    monkeypatch.setattr(timing, "_motion_check", lambda _r, _c: (lambda q: 5))
    with pytest.raises(ap.TimingError, match="failed validation at sample 5"):
        result.timed(0.01)


def test_time_scaling_that_does_not_converge_is_an_error_not_stale_arrays(monkeypatch):
    import armplan.planning.timing as timing

    monkeypatch.setattr(timing, "MAX_RESCALINGS", 0)
    with pytest.raises(ap.TimingError, match="time scaling"):
        _real_plan("case1").timed(0.01)
