"""Baselines with the same inputs and result type as :func:`armplan.plan`.

``jia_astar``: Jia's joint-space A* (the paper's §4.2 comparison): A* over the six joint angles
on a lattice of step ``step_rad`` (every subset of joints moved by ±step: 728 neighbours),
``G = Σ‖Δq‖∞``, ``H = max_m |q[m] − q_goal[m]|``, with the planner's state and motion checks.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .. import _core
from ..errors import InvalidInputError
from .planner import PlannerSettings, _endpoint, _fk_points
from .result import PlanResult, PlanStats, PlanStatus
from .smoothing import densify_linear

__all__ = ["jia_astar"]


def _resolve(robot: Any, scene: Any, name: str, value: Any, near: Any, s: PlannerSettings) -> tuple[Any, PlanStatus | None, str]:
    arr = _endpoint(name, value)
    start = name == "start"
    if arr.shape == (1, 6):
        q = arr[0]
        cands = [q]
    else:
        cands = list(robot.ik(arr, q_near=near))
        if not cands:
            return None, PlanStatus.IK_NO_SOLUTION, f"{name} pose has no IK solution within the joint limits"
    last = ""
    for q in cands:
        ok, _bad, _clr, _n, fault = _core.validate_q_path(robot._core, scene._core, np.asarray([q], float), s.clearance_m,
                                                         s.validation_joint_step_rad, s.validation_tool_step_m)
        if ok:
            return np.asarray(q, float), None, ""
        last = fault
    if "OutOfLimits" in last:
        st = PlanStatus.START_OUT_OF_LIMITS if start else PlanStatus.GOAL_OUT_OF_LIMITS
    else:
        st = PlanStatus.START_IN_COLLISION if start else PlanStatus.GOAL_IN_COLLISION
    return None, st, f"{name} is invalid: {last}"


def jia_astar(robot: Any, scene: Any, start: Any, goal: Any, *, step_rad: float = 0.1,
              settings: PlannerSettings | None = None) -> PlanResult:
    """Jia's joint-space A* from `start` to `goal` (joint vectors or flange poses).

    Parameters
    ----------
    robot, scene : armplan.Robot, armplan.Scene
    start, goal : (6,) joints (rad) or (4, 4) ``world_from_flange``
        Poses go through IK (goal: nearest the start configuration).
    step_rad : float
        Lattice step of every joint (rad).
    settings : PlannerSettings, optional
        Clearance, validation resolution, node and time limits are taken from it.

    Returns
    -------
    PlanResult
        The trajectory is the piecewise-linear path sampled finely, validated.
    """
    t0 = time.perf_counter()
    s = settings if settings is not None else PlannerSettings()
    if not (np.isfinite(step_rad) and step_rad > 0):
        raise InvalidInputError(f"step_rad must be finite and > 0, got {step_rad!r}")
    qs, st, msg = _resolve(robot, scene, "start", start, None, s)
    if st is not None:
        return PlanResult(status=st, message=msg, robot=robot, scene=scene)
    qg, st, msg = _resolve(robot, scene, "goal", goal, qs, s)
    if st is not None:
        return PlanResult(status=st, message=msg, robot=robot, scene=scene)
    status, q_path, expanded, generated, secs = _core.jia_astar_q(
        robot._core, scene._core, qs.reshape(1, 6), qg.reshape(1, 6), float(step_rad), s.clearance_m,
        s.validation_joint_step_rad, s.validation_tool_step_m, int(s.max_nodes), float(s.time_limit_secs))
    q_path = np.asarray(q_path, float).reshape(-1, 6)
    result_status = PlanStatus[status]
    trajectory, traj_s = np.zeros((0, 6)), np.zeros((0,))
    clr = float("nan")
    tv = time.perf_counter()
    if result_status is PlanStatus.SUCCESS:
        trajectory, traj_s = densify_linear(q_path, s.trajectory_step_rad)
        ok, bad, clr, _n, fault = _core.validate_q_path(robot._core, scene._core, trajectory, s.clearance_m,
                                                        s.validation_joint_step_rad, s.validation_tool_step_m)
        if not ok:
            result_status, trajectory, traj_s = PlanStatus.VALIDATION_FAILED, np.zeros((0, 6)), np.zeros((0,))
    tv = time.perf_counter() - tv
    waypoints, tool_points = _fk_points(robot, q_path)
    _, tool_traj = _fk_points(robot, trajectory)
    stats = PlanStats(
        nodes_expanded=int(expanded), nodes_generated=int(generated),
        tool_path_length_m=float(np.sum(np.linalg.norm(np.diff(tool_traj, axis=0), axis=1))) if len(tool_traj) > 1 else 0.0,
        joint_path_length_rad=float(np.sum(np.linalg.norm(np.diff(trajectory, axis=0), axis=1))) if len(trajectory) > 1 else 0.0,
        min_clearance_m=float(clr),
        time_per_stage_secs={"search": float(secs), "ik": 0.0, "posture": 0.0, "fallback": 0.0, "smoothing": 0.0,
                             "validation": tv},
        total_time_secs=time.perf_counter() - t0,
        validation_joint_step_rad=s.validation_joint_step_rad, validation_tool_step_m=s.validation_tool_step_m,
        clearance_m=s.clearance_m)
    return PlanResult(status=result_status, message=f"Jia joint-space A*: {status}", robot=robot, scene=scene,
                      q_path=q_path, tool_points=tool_points, waypoints=waypoints, trajectory=trajectory,
                      trajectory_s=traj_s, tool_trajectory=tool_traj, stats=stats)
