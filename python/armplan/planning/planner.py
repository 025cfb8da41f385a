"""Whole-arm planning: ``plan(robot, scene, start=..., goal=..., planner="apf")`` (the paper's
Fig. 8, plus a joint-space fallback, smoothing and validation of the final trajectory; or a
baseline planner through the same call).

Every stage — resolve, motion, validation, smoothing into the final trajectory validated as a
curve — runs in the Rust core in one call with the GIL released; this module wraps the report.

``PlannerSettings`` is the core's class (``armplan._core.PlannerSettings``), nested by stage
(``search``, ``posture``, ``fallback``, ``validation``, ``smoothing``, ``jia``; see
``rust/plan/settings.rs`` for every default). The common settings also have flat keyword names,
accepted by the constructor and ``replace`` and readable as attributes::

    PlannerSettings(clearance_m=0.01, use_fallback=False)   # validation.clearance_m, fallback.enabled
    PlannerSettings(posture=PostureStage(d0_m=0.03))

Flat names: step_m, goal_tolerance_m (search); clearance_m, validation_joint_step_rad,
validation_tool_step_m (validation); k_r, d0_m, max_delta_alpha/beta/gamma, ik_step_m,
use_posture_adjustment (posture); use_fallback, seed (fallback); smoothing (a bool),
trajectory_step_rad (smoothing); jia_step_rad (jia).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .. import _core
from .._core import (FallbackStage, JiaStage, PlannerSettings, PostureStage, SearchStage, SmoothingStage,
                     ValidationStage)
from .._validate import FloatArray, as_array, as_pose
from ..errors import InvalidInputError
from .result import PlanResult, PlanStats, PlanStatus

__all__ = ["PlannerSettings", "SearchStage", "PostureStage", "FallbackStage", "ValidationStage", "SmoothingStage",
           "JiaStage", "PLANNERS", "plan", "validate_q_path"]

#: The planners ``plan(..., planner=...)`` accepts.
PLANNERS = ("apf", "rrt_connect", "jia_astar")


def _endpoint(name: str, value: Any) -> FloatArray:
    try:
        complex_values = np.iscomplexobj(value)
        arr = np.asarray(value, dtype=np.float64) if not isinstance(value, np.ndarray) else value
    except (TypeError, ValueError):  # ragged or non-numeric: as_array names it
        return as_array(name, value, (6,)).reshape(1, 6)
    if complex_values:
        return as_array(name, value, (6,)).reshape(1, 6)  # raises: complex values
    if arr.shape == (6,):
        return as_array(name, arr, (6,)).reshape(1, 6)
    if arr.shape == (4, 4):
        return as_pose(name, arr)
    raise InvalidInputError(f"{name} must be a joint vector (6,) or a pose (4, 4), got shape {arr.shape}")


def validate_q_path(robot: Any, scene: Any, q_path: Any, *, clearance_m: float = 0.015,
                    joint_step_rad: float = 0.005, tool_step_m: float = 0.002,
                    exact_clearance: bool = True) -> tuple[bool, int | None, float]:
    """Validate a piecewise-linear joint path with the planner's validator: every link against
    every obstacle with the clearance (less the scene's allowed contacts), self-collision, joint
    limits, every motion at the stated resolution.

    Returns ``(valid, first_bad_segment, min_clearance_m)``. With ``exact_clearance`` (default)
    the clearance is exact (every link–obstacle distance computed, however far); without it the
    verdict is the same but far pairs are decided by their bounds, so the clearance is only a
    lower bound beyond the clearance + a few cm — several times faster on long paths.
    """
    q = as_array("q_path", q_path, (None, 6))
    ok, bad, clr, _n, _fault = _core.validate_q_path(robot._core, scene._core, q, float(clearance_m),
                                                     float(joint_step_rad), float(tool_step_m),
                                                     bool(exact_clearance))
    return bool(ok), bad, float(clr)


def plan(robot: Any, scene: Any, *, start: Any, goal: Any, settings: PlannerSettings | None = None,
         planner: str = "apf") -> PlanResult:
    """Plan a collision-free, validated motion of the whole arm.

    Parameters
    ----------
    robot : armplan.Robot
    scene : armplan.Scene
        Obstacles (their own inflation is ignored: clearances come from ``settings``).
    start : (6,) joint vector (rad) or (4, 4) ``world_from_flange`` pose
        With a pose, the first collision-free IK solution (nearest q = 0) is used.
    goal : (4, 4) ``world_from_flange`` pose or (6,) joint vector
        With a pose, the collision-free IK solution nearest the start configuration.
    settings : PlannerSettings, optional
    planner : {"apf", "rrt_connect", "jia_astar"}
        The paper's Fig. 8 planner, plain joint-space RRT-Connect, or Jia's joint-space A*.

    Returns
    -------
    PlanResult
        ``bool(result)`` is true only when the final trajectory passed validation.
    """
    t0 = time.perf_counter()
    s = _settings(settings, planner)
    a, b = _endpoints(start, goal)
    try:
        report = _core.plan(robot._core, scene._core, a, b, s, planner)
    except InvalidInputError:
        named = _endpoint_error(start, goal)
        if named is not None:
            raise named
        raise
    return _result(robot, scene, s, report, t0)


def plan_batch(robot: Any, scene: Any, pairs: list[tuple[Any, Any]], *, settings: PlannerSettings | None = None,
               planner: str = "apf", workers: int = 1, progress: Any = None) -> list[PlanResult | Exception]:
    """:func:`plan` for every ``(start, goal)`` of `pairs` on `workers` native threads (the core's
    rayon pool, the GIL released for the whole batch): what :func:`armplan.plan_many`'s threads
    backend runs for the default planner. Returns, in input order, a :class:`PlanResult` — the
    same as :func:`plan` would return — or the exception :func:`plan` would have raised for that
    query. `progress(n_finished)` is called about every 50 ms. Ctrl-C cancels the whole batch.
    """
    s = _settings(settings, planner)
    ends: list[tuple[FloatArray, FloatArray] | Exception] = []
    for start, goal in pairs:
        try:
            ends.append(_endpoints(start, goal))
        except InvalidInputError as exc:
            ends.append(exc)
    ready = [e for e in ends if not isinstance(e, Exception)]
    reports = iter(_core.plan_batch(robot._core, scene._core, [a for a, _ in ready], [b for _, b in ready], s,
                                    planner, workers, progress))
    out: list[PlanResult | Exception] = []
    for (start, goal), e in zip(pairs, ends):
        if isinstance(e, Exception):
            out.append(e)
            continue
        report = next(reports)
        if isinstance(report, InvalidInputError):
            report = _endpoint_error(start, goal) or report
        # The plan's time: its core wall time, then the wrapping below.
        out.append(report if isinstance(report, Exception)
                   else _result(robot, scene, s, report, time.perf_counter() - report.wall_secs))
    return out


def _endpoint_error(start: Any, goal: Any) -> InvalidInputError | None:
    """Where the core refused an endpoint (or a setting), the Python checks' error naming the
    endpoint, as :func:`plan` has always raised it; None when they find nothing (the core's
    message stands)."""
    try:
        _endpoint("start", start)
        _endpoint("goal", goal)
    except InvalidInputError as exc:
        return exc
    return None


def _settings(settings: PlannerSettings | None, planner: str) -> PlannerSettings:
    s = settings if settings is not None else PlannerSettings()
    if not isinstance(s, PlannerSettings):
        raise InvalidInputError(f"settings must be a PlannerSettings, got {type(s).__name__}")
    if planner not in PLANNERS:
        raise InvalidInputError(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    return s


def _endpoints(start: Any, goal: Any) -> tuple[FloatArray, FloatArray]:
    """`start` and `goal` as the core takes them: float64 (1, 6) joints or (4, 4) poses."""
    a, b = _passed_through(start), _passed_through(goal)
    if a is None or b is None:
        a, b = _endpoint("start", start), _endpoint("goal", goal)
    return a, b


def _passed_through(value: Any) -> FloatArray | None:
    """A float64 joint vector (6,) or pose (4, 4) as the core takes it, unchecked (the core
    checks finiteness and the rotation); None for anything else, which `_endpoint` converts."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        if value.shape == (6,):
            return value.reshape(1, 6)
        if value.shape == (4, 4):
            return value
    return None


def _result(robot: Any, scene: Any, s: PlannerSettings, report: Any, t0: float) -> PlanResult:
    """The core's report as a PlanResult; `t0`: the plan's start (``time.perf_counter``)."""
    status = report.status
    times = dict(report.time_per_stage_secs)
    q_path = report.q_path
    message = report.message
    # Smoothed (or sampled) and validated as a curve in the core, in the same call.
    # ... and so are the flange poses, the flange path and the lengths.
    trajectory, traj_s, min_clearance = report.trajectory, report.trajectory_s, report.min_clearance_m
    waypoints, tool_points, tool_traj = report.waypoint_poses, report.tool_points, report.tool_trajectory
    tool_len, joint_len = report.tool_path_length_m, report.joint_path_length_rad
    stats = PlanStats(nodes_expanded=report.nodes_expanded, nodes_generated=report.nodes_generated,
                      posture_adjustments=report.posture_adjustments,
                      fallback_stretches=tuple(report.fallback_stretches),
                      validation_joint_step_rad=s.validation.joint_step_rad,
                      validation_tool_step_m=s.validation.tool_step_m, clearance_m=report.clearance_m,
                      requested_clearance_m=s.validation.clearance_m,
                      tool_path_length_m=tool_len, joint_path_length_rad=joint_len, min_clearance_m=min_clearance,
                      time_per_stage_secs=times, total_time_secs=time.perf_counter() - t0,
                      allowed_contacts=tuple(report.allowed_contacts),
                      smoothing_velocity_corners=report.smoothing_velocity_corners)
    return PlanResult(status=status, message=message, robot=robot, scene=scene, q_path=q_path, tool_points=tool_points,
                      waypoints=waypoints, trajectory=trajectory, trajectory_s=traj_s, tool_trajectory=tool_traj,
                      stats=stats)
