"""Whole-arm planning: ``plan(robot, scene, start=..., goal=...)`` (the paper's Fig. 8, plus a
joint-space fallback, smoothing and validation of the final trajectory).

The per-node work (search, IK, potential field, fallback, validation) runs in the Rust core
with the GIL released; this module holds the policy: settings, smoothing, the result.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import _core
from .._validate import FloatArray, as_array, as_pose
from ..errors import InvalidInputError
from .result import PlanResult, PlanStats, PlanStatus
from .smoothing import densify_linear, smooth_joint_path

__all__ = ["PlannerSettings", "plan", "validate_q_path"]


@dataclass(frozen=True)
class PlannerSettings:
    """Settings of :func:`plan` (SI units: metres, radians, seconds).

    Attributes
    ----------
    step_m : float
        Improved-A* straight-line step of the flange path search (m).
    goal_tolerance_m : float
        The search ends within this distance of the goal (the path then ends exactly on it).
    clearance_m : float
        Required distance between every link capsule and every raw obstacle (m). The flange
        path keeps the flange capsule radius plus this from the obstacles.
    k_r : float
        Repulsive gain of the potential field (Eq. 21).
    d0_m : float
        Repulsive range d0 (m) beyond ``clearance_m``: links closer than clearance + d0 are
        pushed away by orientation changes (self-collision pairs: a fixed 0.03 m).
    max_delta_alpha, max_delta_beta, max_delta_gamma : float
        Eq. 31 bounds on one orientation adjustment (rad; the paper's 0.2, 0.2, 0.1).
    validation_joint_step_rad, validation_tool_step_m : float
        Resolution of the final validation (rad per joint, m of flange travel).
    max_nodes : int
        Node limit of the flange search and of the fallback.
    time_limit_secs : float
        Wall-clock budget of the core.
    seed : int
        Seed of the fallback (same seed, same plan).
    use_fallback : bool
        Repair stretches where the potential field is stuck with RRT-Connect in joint space.
    use_posture_adjustment : bool
        Apply the potential field (off: orientation follows the start-goal slerp).
    ik_step_m : float
        Spacing of IK nodes along the flange path (m), so joint steps stay small.
    smoothing : bool
        Cubic B-spline smoothing of the joint path (re-validated; else piecewise linear).
    trajectory_step_rad : float
        Largest joint change between trajectory samples (rad).
    """

    step_m: float = 0.05
    goal_tolerance_m: float = 0.05
    clearance_m: float = 0.015
    k_r: float = 1.0
    d0_m: float = 0.02
    max_delta_alpha: float = 0.2
    max_delta_beta: float = 0.2
    max_delta_gamma: float = 0.1
    validation_joint_step_rad: float = 0.005
    validation_tool_step_m: float = 0.002
    max_nodes: int = 100_000
    time_limit_secs: float = 10.0
    seed: int = 0
    use_fallback: bool = True
    use_posture_adjustment: bool = True
    ik_step_m: float = 0.02
    smoothing: bool = True
    trajectory_step_rad: float = 0.05

    def _core_dict(self) -> dict[str, Any]:
        d = asdict(self)
        for k in ("max_nodes", "seed"):
            if not isinstance(d[k], (int, np.integer)) or isinstance(d[k], bool) or d[k] < 0:
                raise InvalidInputError(f"{k} must be a non-negative int, got {d[k]!r}")
        for k in ("use_fallback", "use_posture_adjustment", "smoothing"):
            if not isinstance(d[k], (bool, np.bool_)):
                raise InvalidInputError(f"{k} must be a bool, got {d[k]!r}")
        for k, v in d.items():
            if isinstance(v, float) and not np.isfinite(v) and k != "time_limit_secs":
                raise InvalidInputError(f"{k} must be finite, got {v!r}")
        # Used in Python only (smoothing): checked here, or 0 was a ZeroDivisionError.
        if not (isinstance(self.trajectory_step_rad, (int, float, np.floating)) and self.trajectory_step_rad > 0):
            raise InvalidInputError(f"trajectory_step_rad must be finite and > 0, got {self.trajectory_step_rad!r}")
        d["max_delta"] = [float(self.max_delta_alpha), float(self.max_delta_beta), float(self.max_delta_gamma)]
        d["time_limit_secs"] = float(min(self.time_limit_secs, 1e6))
        d["max_nodes"] = int(self.max_nodes)
        d["seed"] = int(self.seed)
        for k in ("step_m", "goal_tolerance_m", "clearance_m", "k_r", "d0_m", "validation_joint_step_rad",
                  "validation_tool_step_m", "ik_step_m"):
            d[k] = float(d[k])
        d["use_fallback"] = bool(d["use_fallback"])
        d["use_posture_adjustment"] = bool(d["use_posture_adjustment"])
        return d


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
                    joint_step_rad: float = 0.005, tool_step_m: float = 0.002) -> tuple[bool, int | None, float]:
    """Validate a piecewise-linear joint path (every capsule vs every raw obstacle with the
    clearance, self-collision, joint limits, at the stated resolution).

    Returns ``(valid, first_bad_segment, min_clearance_m)``; the clearance is exact (every
    capsule–obstacle distance computed, however far).
    """
    q = as_array("q_path", q_path, (None, 6))
    ok, bad, clr, _n, _fault = _core.validate_q_path(robot._core, scene._core, q, float(clearance_m),
                                                     float(joint_step_rad), float(tool_step_m), True)
    return bool(ok), bad, float(clr)


def _fk_points(robot: Any, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    if len(q) == 0:
        return np.zeros((0, 4, 4)), np.zeros((0, 3))
    poses = np.asarray(robot.fk(q))
    return poses, poses[:, :3, 3].copy()


def plan(robot: Any, scene: Any, *, start: Any, goal: Any, settings: PlannerSettings | None = None) -> PlanResult:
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

    Returns
    -------
    PlanResult
        ``bool(result)`` is true only when the final trajectory passed validation.
    """
    t0 = time.perf_counter()
    s = settings if settings is not None else PlannerSettings()
    if not isinstance(s, PlannerSettings):
        raise InvalidInputError(f"settings must be a PlannerSettings, got {type(s).__name__}")
    core_settings = s._core_dict()
    a = _endpoint("start", start)
    b = _endpoint("goal", goal)
    out = _core.plan_arm(robot._core, scene._core, a, b, core_settings)
    status = PlanStatus[out["status"]]
    times = dict(out["times"])
    times.setdefault("smoothing", 0.0)
    q_path = np.asarray(out["q_path"], dtype=np.float64).reshape(-1, 6)
    stats_kw: dict[str, Any] = dict(
        nodes_expanded=int(out["nodes_expanded"]),
        nodes_generated=int(out["nodes_generated"]),
        posture_adjustments=int(out["posture_adjustments"]),
        fallback_stretches=tuple((int(i), int(j)) for i, j in out["fallback_stretches"]),
        validation_joint_step_rad=s.validation_joint_step_rad,
        validation_tool_step_m=s.validation_tool_step_m,
        clearance_m=s.clearance_m,
    )
    message = str(out["message"])
    trajectory = np.zeros((0, 6))
    traj_s = np.zeros((0,))
    min_clearance = float("nan")
    if status is PlanStatus.SUCCESS:
        ts = time.perf_counter()

        # The last report of the core validator, keyed by the exact array it checked: the
        # accepted spline is not validated twice (same function, same input, same answer).
        last: dict[str, Any] = {}

        def check(dense: FloatArray) -> tuple[bool, int | None]:
            rep = _core.validate_q_path(robot._core, scene._core, dense, s.clearance_m,
                                        s.validation_joint_step_rad, s.validation_tool_step_m)
            last["array"], last["report"] = dense, rep
            return bool(rep[0]), rep[1]

        if s.smoothing:
            trajectory, traj_s, smoothed = smooth_joint_path(q_path, check, sample_step_rad=s.trajectory_step_rad)
            if not smoothed:
                message += "; smoothing fell back to the piecewise-linear path"
        else:
            trajectory, traj_s = densify_linear(q_path, s.trajectory_step_rad)
        times["smoothing"] = time.perf_counter() - ts
        tv = time.perf_counter()
        if last.get("array") is trajectory:
            ok, bad, min_clearance, _n, fault = last["report"]
        else:
            ok, bad, min_clearance, _n, fault = _core.validate_q_path(
                robot._core, scene._core, trajectory, s.clearance_m, s.validation_joint_step_rad,
                s.validation_tool_step_m)
        times["validation"] = times.get("validation", 0.0) + time.perf_counter() - tv
        if not ok:
            status = PlanStatus.VALIDATION_FAILED
            message = f"final trajectory failed validation at sample {bad}: {fault}"
            trajectory, traj_s = np.zeros((0, 6)), np.zeros((0,))
    waypoints, tool_points = _fk_points(robot, q_path)
    _, tool_traj = _fk_points(robot, trajectory)
    tool_len = float(np.sum(np.linalg.norm(np.diff(tool_traj, axis=0), axis=1))) if len(tool_traj) > 1 else 0.0
    joint_len = float(np.sum(np.linalg.norm(np.diff(trajectory, axis=0), axis=1))) if len(trajectory) > 1 else 0.0
    stats = PlanStats(tool_path_length_m=tool_len, joint_path_length_rad=joint_len, min_clearance_m=float(min_clearance),
                      time_per_stage_secs={k: float(times.get(k, 0.0)) for k in
                                           ("search", "ik", "posture", "fallback", "smoothing", "validation")},
                      total_time_secs=time.perf_counter() - t0, **stats_kw)
    return PlanResult(status=status, message=message, robot=robot, scene=scene, q_path=q_path, tool_points=tool_points,
                      waypoints=waypoints, trajectory=trajectory, trajectory_s=traj_s, tool_trajectory=tool_traj,
                      stats=stats)
