"""The outcome of a whole-arm plan: status, waypoints, the validated dense trajectory, statistics.

Planning outcomes are statuses, never exceptions: ``bool(result)`` is true only for a
``SUCCESS`` whose final trajectory passed validation (every link capsule against every raw
obstacle with the required clearance, self-collision, joint limits, at the stated resolution).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._core import PlanStatus  # defined once, in the core (rust/py/plan.rs)

if TYPE_CHECKING:  # pragma: no cover
    from pathlib import Path

__all__ = ["PlanStatus", "PlanStats", "PlanResult"]

FloatArray = NDArray[np.float64]


STAGES = ("search", "ik", "posture", "fallback", "smoothing", "validation")


def _empty_stage_times() -> dict[str, float]:
    return {k: 0.0 for k in STAGES}


@dataclass(frozen=True)
class PlanStats:
    """Counters, lengths and timings of one plan.

    Attributes
    ----------
    nodes_expanded, nodes_generated : int
        Nodes of the tool-path search (plus joint-space nodes of the fallback / Jia's A*).
    tool_path_length_m : float
        Length of the flange path of the final trajectory, world frame, metres.
    joint_path_length_rad : float
        Sum over the final trajectory of the Euclidean joint step, radians.
    min_clearance_m : float
        The clearance achieved: smallest signed distance (m) between any link (its hulls for a
        robot read with its meshes, its capsule for the built-ins) and any raw obstacle over the
        states the final validation measured (``inf`` without obstacles, ``nan`` when not
        validated). Between them the motion is certified to keep ``clearance_m``, not this.
    posture_adjustments : int
        APF orientation steps applied (Eq. 27-31).
    fallback_stretches : tuple of (int, int)
        Waypoint index pairs ``(i, j)`` of the tool path repaired in joint space.
    time_per_stage_secs : dict
        Wall time of ``search``, ``ik``, ``posture``, ``fallback``, ``smoothing``, ``validation``.
    total_time_secs : float
        Wall time of the whole call.
    validation_joint_step_rad, validation_tool_step_m : float
        The resolution the trajectory was validated at.
    clearance_m : float
        The working clearance (m) every stage kept and the trajectory was validated against: the
        requested one, or half the start's or goal's obstacle distance when that is below the
        requested one (the message then says so). Contact (distance <= 0) is what refuses a start or goal.
    requested_clearance_m : float
        ``settings.clearance_m`` as given.
    smoothing_velocity_corners : int
        Velocity corners the smoothing left: knots where two straight spans of the trajectory
        meet at an angle and no blend validated, so the robot must stop there (0: the
        trajectory is C¹ throughout; the message says when it is not).
    allowed_contacts : tuple of (str, str)
        ``(link, object)`` and ``(link, link)`` pairs the scene's allowed-collision matrix
        allowed: contacts no stage measured (``scene.allowed_contacts(robot)``).
    """

    nodes_expanded: int = 0
    nodes_generated: int = 0
    tool_path_length_m: float = 0.0
    joint_path_length_rad: float = 0.0
    min_clearance_m: float = float("nan")
    posture_adjustments: int = 0
    fallback_stretches: tuple[tuple[int, int], ...] = ()
    time_per_stage_secs: dict[str, float] = field(default_factory=_empty_stage_times)
    total_time_secs: float = 0.0
    validation_joint_step_rad: float = 0.005
    validation_tool_step_m: float = 0.002
    smoothing_velocity_corners: int = 0
    clearance_m: float = 0.015
    requested_clearance_m: float = 0.015
    allowed_contacts: tuple[tuple[str, str], ...] = ()


def _empty(shape: tuple[int, ...]) -> FloatArray:
    return np.zeros(shape, dtype=np.float64)


@dataclass(frozen=True)
class PlanResult:
    """The result of :func:`armplan.plan` (and of the baselines).

    Attributes
    ----------
    status : PlanStatus
    message : str
        Human-readable reason, naming the culprit on failure.
    robot : armplan.Robot
    scene : armplan.Scene
    q_path : (N, 6) float64
        Joint waypoints, radians, URDF joint order.
    tool_points : (N, 3) float64
        Flange positions at the waypoints, world frame, metres.
    waypoints : (N, 4, 4) float64
        ``world_from_flange`` at the waypoints.
    trajectory : (M, 6) float64
        Dense, smoothed, validated joint trajectory; ``(0, 6)`` on failure.
    trajectory_s : (M,) float64
        Normalised path parameter in [0, 1] of each trajectory sample.
    tool_trajectory : (M, 3) float64
        Flange positions along ``trajectory``, world frame, metres.
    stats : PlanStats
    """

    status: PlanStatus
    message: str
    robot: Any
    scene: Any
    q_path: FloatArray = field(default_factory=lambda: _empty((0, 6)))
    tool_points: FloatArray = field(default_factory=lambda: _empty((0, 3)))
    waypoints: FloatArray = field(default_factory=lambda: _empty((0, 4, 4)))
    trajectory: FloatArray = field(default_factory=lambda: _empty((0, 6)))
    trajectory_s: FloatArray = field(default_factory=lambda: _empty((0,)))
    tool_trajectory: FloatArray = field(default_factory=lambda: _empty((0, 3)))
    stats: PlanStats = field(default_factory=PlanStats)

    def __bool__(self) -> bool:
        return self.status is PlanStatus.SUCCESS and len(self.trajectory) > 0

    def __repr__(self) -> str:
        return (
            f"PlanResult(status={self.status.name}, waypoints={len(self.q_path)}, "
            f"trajectory={len(self.trajectory)}, time={self.stats.total_time_secs * 1e3:.2f} ms, "
            f"message={self.message!r})"
        )

    # Thin delegates; the implementations live in their own modules (imported lazily).
    def plot(self, path: str | Path, **kw: Any) -> Any:
        """Write a figure of the plan (see :func:`armplan.viz.plot.plot_result`)."""
        from ..viz import plot

        return plot.plot_result(self, path, **kw)

    def to_html(self, path: str | Path, **kw: Any) -> Any:
        """Write an interactive HTML view (see :func:`armplan.viz.html.write_html`)."""
        from ..viz import html

        return html.write_html(self, path, **kw)

    def to_json(self, path: str | Path) -> Any:
        """Write the result as JSON (see :mod:`armplan.trajectory_io`)."""
        from ..io import trajectory_io

        return trajectory_io.to_json(self, path)

    @classmethod
    def from_json(cls, path: str | Path) -> PlanResult:
        """Read a result written by :meth:`to_json`."""
        from ..io import trajectory_io

        out: PlanResult = trajectory_io.from_json(path)
        return out

    def to_csv(self, path: str | Path) -> Any:
        """Write the dense trajectory as CSV (see :mod:`armplan.trajectory_io`)."""
        from ..io import trajectory_io

        return trajectory_io.to_csv(self, path)

    def timed(self, dt: float = 0.01) -> Any:
        """Time-parameterise the trajectory under the robot's limits (see :mod:`armplan.planning.timing`)."""
        from . import timing

        return timing.time_parameterize(self, dt)
