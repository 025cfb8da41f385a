"""Trajectory files: a plan as JSON (round trip) and the timed trajectory as CSV.

JSON schema ``armplan-trajectory``, version 1 (SI units: metres, radians, seconds; arrays
row-major lists; non-finite statistics as the strings ``"inf"``, ``"-inf"``, ``"nan"`` so the
file is strict JSON)::

    {
      "format": "armplan-trajectory",
      "schema_version": 1,
      "armplan_version": "0.1.0",
      "status": "SUCCESS",                      # a PlanStatus name
      "message": "...",
      "robot": {
        "name": "aubo_i10",                     # built-in name, or the URDF's robot name
        "joint_names": ["shoulder_joint", ...], # 6, URDF order: the column order of every q
        "joint_limits_rad": [[lo, hi], ...],    # (6, 2)
        "velocity_limits_rad_s": [...],         # (6,)
        "acceleration_limits_rad_s2": [...]     # (6,)
      },
      "scene": {"digest": "<sha256 of Scene.digest()>", "n_obstacles": 2, "inflation_m": 0.0},
      "waypoints": {                            # the planner's nodes, N of them
        "q": [[...6...], ...],                  # (N, 6) rad
        "tool_xyz": [[x, y, z], ...],           # (N, 3) m, flange positions, world frame
        "world_from_flange": [[[...4...] x4], ...]   # (N, 4, 4)
      },
      "trajectory": {                           # the dense validated path, M samples
        "s": [...],                             # (M,) path parameter in [0, 1]
        "q": [[...6...], ...],                  # (M, 6) rad
        "tool_xyz": [[x, y, z], ...]            # (M, 3) m
      },
      "timed": null | {                         # present when written with a timing
        "dt_s": 0.01, "method": "toppra", "duration_s": 2.31,
        "t": [...], "q": [...], "qd": [...], "qdd": [...]   # (T,), (T, 6) rad, rad/s, rad/s²
      },
      "stats": {"nodes_expanded": 412, ..., "time_per_stage_secs": {"search": 0.001, ...}}
    }

:func:`from_json` reads it back into a :class:`~armplan.PlanResult` (robot rebuilt from a
built-in name when possible, else a :class:`RobotInfo`; scene only when you pass it, checked
against the digest); :func:`read_timed` gives the ``timed`` block as a
:class:`~armplan.planning.timing.TimedTrajectory`. CSV (:func:`to_csv`): header
``time_s,<joint names...>``, one row per timed sample (the plan is timed at ``dt`` first).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, fields
from os import PathLike
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..errors import InvalidInputError
from ..planning.result import PlanResult, PlanStats, PlanStatus
from ..planning.timing import TimedTrajectory, time_parameterize

__all__ = [
    "FORMAT",
    "SCHEMA_VERSION",
    "RobotInfo",
    "to_dict",
    "to_json",
    "write_json",
    "from_dict",
    "from_json",
    "read_json",
    "read_timed",
    "to_csv",
    "write_csv",
]

FORMAT = "armplan-trajectory"
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class RobotInfo:
    """What a trajectory file says about its robot, when the robot cannot be rebuilt."""

    name: str
    joint_names: tuple[str, ...]
    joint_limits: np.ndarray
    velocity_limits: np.ndarray
    acceleration_limits: np.ndarray


def _num(x: float) -> Any:
    x = float(x)
    if math.isfinite(x):
        return x
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")


def _unnum(x: Any) -> float:
    return float(x) if not isinstance(x, str) else float({"inf": "inf", "-inf": "-inf", "nan": "nan"}[x])


def _arr(a: Any) -> list[Any]:
    out: list[Any] = np.asarray(a, dtype=np.float64).tolist()
    return out


def _robot_dict(robot: Any) -> dict[str, Any]:
    def opt(name: str) -> Optional[list[Any]]:
        v = getattr(robot, name, None)
        return None if v is None else _arr(v)

    return {
        "name": str(getattr(robot, "name", "") or ""),
        "joint_names": [str(n) for n in getattr(robot, "joint_names", [f"joint{i + 1}" for i in range(6)])],
        "joint_limits_rad": opt("joint_limits"),
        "velocity_limits_rad_s": opt("velocity_limits"),
        "acceleration_limits_rad_s2": opt("acceleration_limits"),
    }


def _stats_dict(stats: PlanStats) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in fields(stats):
        v = getattr(stats, f.name)
        if isinstance(v, dict):
            out[f.name] = {str(k): _num(x) for k, x in v.items()}
        elif isinstance(v, (tuple, list)):
            out[f.name] = [[x if isinstance(x, str) else int(x) for x in p] for p in v]  # index or name pairs
        elif isinstance(v, (bool, int, np.integer)) and not isinstance(v, float):
            out[f.name] = int(v)
        else:
            out[f.name] = _num(v)
    return out


def _timed_dict(timed: TimedTrajectory) -> dict[str, Any]:
    return {
        "dt_s": timed.dt,
        "method": timed.method,
        "duration_s": timed.duration,
        "path_deviation_rad": timed.path_deviation_rad,
        "t": _arr(timed.times),
        "q": _arr(timed.q),
        "qd": _arr(timed.qd),
        "qdd": _arr(timed.qdd),
    }


def to_dict(result: PlanResult, *, timed: Any = None) -> dict[str, Any]:
    """The JSON document of `result` (see the module docstring). `timed` is a
    :class:`TimedTrajectory`, a step ``dt`` in seconds to time the plan with, or None."""
    from .. import __version__

    if timed is not None and not isinstance(timed, TimedTrajectory):
        timed = time_parameterize(result, float(timed))
    scene = result.scene
    return {
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "armplan_version": __version__,
        "status": result.status.name,
        "message": result.message,
        "robot": _robot_dict(result.robot),
        "scene": {
            "digest": scene.digest() if scene is not None else None,
            "n_obstacles": len(scene) if scene is not None else None,
            "inflation_m": float(scene.inflation) if scene is not None else None,
        },
        "waypoints": {
            "q": _arr(result.q_path),
            "tool_xyz": _arr(result.tool_points),
            "world_from_flange": _arr(result.waypoints),
        },
        "trajectory": {
            "s": _arr(result.trajectory_s),
            "q": _arr(result.trajectory),
            "tool_xyz": _arr(result.tool_trajectory),
        },
        "timed": None if timed is None else _timed_dict(timed),
        "stats": _stats_dict(result.stats),
    }


def to_json(result: PlanResult, path: str | PathLike[str], *, timed: Any = None) -> Path:
    """Write `result` as JSON to `path` (strict JSON, floats round-trip exactly); returns the path."""
    out = Path(path)
    out.write_text(json.dumps(to_dict(result, timed=timed), allow_nan=False, separators=(",", ":")) + "\n", encoding="utf-8")
    return out


write_json = to_json


def _load(path: str | PathLike[str]) -> dict[str, Any]:
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidInputError(f"{p}: no such trajectory file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"{p}: not a JSON trajectory file ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InvalidInputError(f"{p}: not an armplan trajectory file (format must be {FORMAT!r})")
    if doc.get("schema_version") != SCHEMA_VERSION:
        raise InvalidInputError(f"{p}: schema_version {doc.get('schema_version')!r} is not supported (this armplan reads {SCHEMA_VERSION})")
    return doc


def _matrix(doc: dict[str, Any], where: str, key: str, shape_tail: tuple[int, ...]) -> np.ndarray:
    try:
        a = np.asarray(doc[key], dtype=np.float64)
    except (KeyError, TypeError, ValueError):
        raise InvalidInputError(f"{where}.{key} is missing or not numeric") from None
    if a.size == 0:
        a = a.reshape((0, *shape_tail))
    if a.shape[1:] != shape_tail:
        raise InvalidInputError(f"{where}.{key} must have shape (N, {', '.join(map(str, shape_tail))}), got {a.shape}")
    return a


def _rebuild_robot(info: dict[str, Any]) -> Any:
    name = info.get("name") or ""
    try:
        from .. import robots  # type: ignore[attr-defined]

        factory = getattr(robots, name, None) if name in getattr(robots, "__all__", ()) and name != "data_text" else None
        if callable(factory):
            return factory()
    except ImportError:
        pass

    def arr(key: str, shape: tuple[int, ...]) -> np.ndarray:
        v = info.get(key)
        return np.full(shape, np.nan) if v is None else np.asarray(v, dtype=np.float64)

    return RobotInfo(name, tuple(info.get("joint_names", ())), arr("joint_limits_rad", (6, 2)),
                     arr("velocity_limits_rad_s", (6,)), arr("acceleration_limits_rad_s2", (6,)))


def from_dict(doc: dict[str, Any], *, robot: Any = None, scene: Any = None, source: str = "<dict>") -> PlanResult:
    """A :class:`PlanResult` from a JSON document (see :func:`from_json`)."""
    digest = (doc.get("scene") or {}).get("digest")
    if scene is not None and digest is not None and scene.digest() != digest:
        raise InvalidInputError(f"{source}: the trajectory was planned in another scene (digest {digest[:16]}…, given {scene.digest()[:16]}…)")
    try:
        status = PlanStatus.from_name(doc["status"])
    except (KeyError, TypeError):
        raise InvalidInputError(f"{source}: status {doc.get('status')!r} is not a PlanStatus name") from None
    wp, tr = doc.get("waypoints") or {}, doc.get("trajectory") or {}
    q_path = _matrix(wp, "waypoints", "q", (6,))
    traj = _matrix(tr, "trajectory", "q", (6,))
    s = np.asarray(tr.get("s", []), dtype=np.float64)
    if len(s) != len(traj):
        raise InvalidInputError(f"{source}: trajectory.s has {len(s)} values for {len(traj)} samples")
    stats_doc = dict(doc.get("stats") or {})
    kwargs: dict[str, Any] = {}
    for f in fields(PlanStats):
        if f.name not in stats_doc:
            continue
        v = stats_doc[f.name]
        if isinstance(v, dict):
            kwargs[f.name] = {str(k): _unnum(x) for k, x in v.items()}
        elif isinstance(v, list):
            kwargs[f.name] = tuple(tuple(i if isinstance(i, str) else int(i) for i in p) for p in v)
        elif isinstance(v, int) and not isinstance(v, bool) and f.type in ("int", int):
            kwargs[f.name] = v
        else:
            kwargs[f.name] = _unnum(v)
    robot_doc = doc.get("robot") or {}
    if robot is not None:
        names = robot_doc.get("joint_names")
        if names and list(getattr(robot, "joint_names", names)) != list(names):
            raise InvalidInputError(f"{source}: joint names {names} differ from the given robot's {list(robot.joint_names)}")
    return PlanResult(
        status=status,
        message=str(doc.get("message", "")),
        robot=robot if robot is not None else _rebuild_robot(robot_doc),
        scene=scene,
        q_path=q_path,
        tool_points=_matrix(wp, "waypoints", "tool_xyz", (3,)),
        waypoints=_matrix(wp, "waypoints", "world_from_flange", (4, 4)),
        trajectory=traj,
        trajectory_s=s,
        tool_trajectory=_matrix(tr, "trajectory", "tool_xyz", (3,)),
        stats=PlanStats(**kwargs),
    )


def from_json(path: str | PathLike[str], *, robot: Any = None, scene: Any = None) -> PlanResult:
    """Read a file written by :func:`to_json`.

    Parameters
    ----------
    robot
        The robot to attach; default: the built-in model named in the file, else a
        :class:`RobotInfo` (names and limits only).
    scene
        The scene to attach; it must have the file's digest (:class:`InvalidInputError` if not).
        Default None: trajectory files do not carry the obstacles.
    """
    return from_dict(_load(path), robot=robot, scene=scene, source=str(path))


read_json = from_json


def read_timed(path: str | PathLike[str]) -> Optional[TimedTrajectory]:
    """The ``timed`` block of a trajectory file, or None when it was written without one."""
    doc = _load(path)
    t = doc.get("timed")
    if t is None:
        return None
    r = doc.get("robot") or {}
    nan6 = [math.nan] * 6
    return TimedTrajectory(
        times=np.asarray(t["t"], dtype=np.float64),
        q=_matrix(t, "timed", "q", (6,)),
        qd=_matrix(t, "timed", "qd", (6,)),
        qdd=_matrix(t, "timed", "qdd", (6,)),
        velocity_limits=np.asarray(r.get("velocity_limits_rad_s") or nan6, dtype=np.float64),
        acceleration_limits=np.asarray(r.get("acceleration_limits_rad_s2") or nan6, dtype=np.float64),
        path_deviation_rad=float(t.get("path_deviation_rad", 0.0)),
        method=str(t.get("method", "toppra")),
    )


def to_csv(result: Any, path: str | PathLike[str], *, dt: float = 0.01, timed: Optional[TimedTrajectory] = None) -> Path:
    """Write ``time_s`` + the six joint angles (rad), one row per sample every `dt` seconds.

    `result` is a :class:`PlanResult`, timed here with :func:`armplan.planning.timing.time_parameterize`
    unless `timed` is given (or `result` is itself a :class:`TimedTrajectory`).
    """
    if timed is None:
        timed = result if isinstance(result, TimedTrajectory) else time_parameterize(result, dt)
    names = list(getattr(getattr(result, "robot", None), "joint_names", None) or [f"joint{i + 1}" for i in range(6)])
    out = Path(path)
    with out.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", *names])
        for t, q in zip(timed.times, timed.q):
            w.writerow([repr(float(t)), *(repr(float(v)) for v in q)])
    return out


write_csv = to_csv
