"""Time parameterisation of a planned joint path under joint velocity and acceleration limits,
validated as it will be executed.

The geometric path is the plan's dense, validated trajectory (``PlanResult.trajectory``,
(M, 6) radians). The core times it by **TOPP-RA** (Pham & Pham 2018, time-optimal path
parameterisation by reachability analysis; rust/plan/time_law.rs), the fastest traversal s(t) of a
C² cubic spline through the samples (parameterised by joint-space chord length; path speed zero at
both ends: the arm starts and stops at rest) with |q̇ⱼ| ≤ v_maxⱼ and |q̈ⱼ| ≤ a_maxⱼ. (The ``toppra``
package did this before; it stays as the independent check of the tests.)

What is handed out is checked, not hoped:

* **limits** — they are shrunk by ``margin`` (2 %) before solving (TOPP-RA enforces them on its
  grid only); after sampling every ``dt`` a common time scaling t → k·t (q̇ scales by 1/k, q̈ by
  1/k²) is applied until every returned sample is within them; if that does not converge the
  call raises :class:`~armplan.errors.TimingError` — never arrays from different scalings;
* **geometry** — for a :class:`~armplan.PlanResult`, the timed motion *as executed* (the
  straight joint motions between consecutive ``dt`` samples, which is what a controller
  interpolating the samples drives) is validated against the result's scene with the plan's
  clearance and resolution (:func:`armplan.planning.planner.validate_q_path`, the planner's own
  validator). Where it fails — the spline strays from the validated polyline between its
  samples — the input is refined (the midpoints of the validated segments, which lie on them,
  are added, so the spline hugs the validated path four times closer per round) and retimed;
  after :data:`MAX_REFINEMENTS` rounds the call raises :class:`~armplan.errors.TimingError`.
* **deviation** — :attr:`TimedTrajectory.path_deviation_rad` is the exact maximum, over the
  whole spline, of the per-joint distance between the spline and the validated polyline at the
  same path parameter (each cubic piece minus its chord, maximised in closed form).

A bare (M, 6) path has no scene: it is timed within the limits, and its geometry is not checked.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import FloatArray
from ..errors import InvalidInputError, TimingError

__all__ = ["TimedTrajectory", "time_parameterize"]

#: Fraction the limits are shrunk by before TOPP-RA (it enforces them on its grid only).
DEFAULT_MARGIN = 0.02
#: Rounds of refining the input path where the timed motion fails validation.
MAX_REFINEMENTS = 4
#: Rounds of the common time scaling before giving up (each one overshoots by 1e-6).
MAX_RESCALINGS = 8


@dataclass(frozen=True)
class TimedTrajectory:
    """A trajectory sampled at fixed time steps, starting and ending at rest.

    Attributes
    ----------
    times : (T,) float64
        Seconds from the start; ``times[0] == 0``, steps of ``dt`` (the last one may be shorter).
    q, qd, qdd : (T, 6) float64
        Joint positions (rad), velocities (rad/s) and accelerations (rad/s²), URDF joint order.
    velocity_limits, acceleration_limits : (6,) float64
        The limits the trajectory respects (rad/s, rad/s²).
    path_deviation_rad : float
        Exact largest per-joint distance (rad) between the timed spline and the validated
        piecewise-linear path at the same path parameter.
    validated : bool
        True when the executed motion (straight joint motions between the samples) was
        validated against a scene (a :class:`~armplan.PlanResult` was timed).
    refinements : int
        Rounds of input refinement the validation needed (0 when the first timing passed).
    method : str
        ``"toppra"``, or ``"static"`` for a path with a single configuration.
    """

    times: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    velocity_limits: FloatArray
    acceleration_limits: FloatArray
    path_deviation_rad: float = 0.0
    method: str = "toppra"
    validated: bool = False
    refinements: int = 0

    @property
    def duration(self) -> float:
        """Total time, seconds."""
        return float(self.times[-1]) if len(self.times) else 0.0

    @property
    def dt(self) -> float:
        """The sampling step, seconds (0 for a single sample)."""
        return float(self.times[1] - self.times[0]) if len(self.times) > 1 else 0.0

    def within_limits(self, *, rtol: float = 1e-9) -> bool:
        """True when every sample respects the velocity and acceleration limits."""
        return bool(
            np.all(np.abs(self.qd) <= self.velocity_limits * (1 + rtol))
            and np.all(np.abs(self.qdd) <= self.acceleration_limits * (1 + rtol))
        )

    def __repr__(self) -> str:
        return f"TimedTrajectory({len(self.times)} samples, duration={self.duration:.3f} s, method={self.method})"


def _limits(name: str, value: Any, fallback: Any) -> FloatArray:
    arr = np.asarray(fallback if value is None else value, dtype=np.float64)
    if arr.shape != (6,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InvalidInputError(f"{name} must be 6 finite values > 0, got {np.asarray(arr).tolist()}")
    return arr


def time_parameterize(
    result_or_path: Any,
    dt: float = 0.01,
    *,
    velocity_limits: Any = None,
    acceleration_limits: Any = None,
    margin: float = DEFAULT_MARGIN,
    clearance_m: float | None = None,
) -> TimedTrajectory:
    """Time-optimal parameterisation of a joint path, sampled every `dt` seconds.

    Parameters
    ----------
    result_or_path
        A :class:`~armplan.PlanResult` (its ``trajectory`` and its robot's limits are used, and
        the timed motion is validated against its scene) or a joint path (M, 6) in radians
        (then both limits must be given, and nothing but the limits is checked).
    dt
        Sampling step, seconds (> 0).
    velocity_limits, acceleration_limits
        (6,) rad/s and rad/s²; default: the robot's ``velocity_limits`` / ``acceleration_limits``.
    margin
        Fraction in [0, 0.5) by which the limits are shrunk for the solver.
    clearance_m
        Clearance (m) the executed motion must keep; default: the one the plan was validated
        with (``result.stats.clearance_m``).

    Returns
    -------
    TimedTrajectory
        Starts and ends at rest; every sample within the limits; for a result, the executed
        motion validated (``validated`` is True).

    Raises
    ------
    InvalidInputError
        Malformed arguments.
    TimingError
        The limits could not be met by time scaling, or the executed motion kept failing
        validation after :data:`MAX_REFINEMENTS` refinements.
    """
    robot = getattr(result_or_path, "robot", None)
    scene = getattr(result_or_path, "scene", None)
    is_result = hasattr(result_or_path, "trajectory")
    if is_result:
        path = np.asarray(result_or_path.trajectory, dtype=np.float64)
        if len(path) == 0:
            status = getattr(getattr(result_or_path, "status", None), "name", "?")
            raise InvalidInputError(f"result has no trajectory to time (status {status})")
    else:
        path = np.asarray(result_or_path, dtype=np.float64)
    if path.ndim != 2 or path.shape[1] != 6 or len(path) == 0 or not np.all(np.isfinite(path)):
        raise InvalidInputError(f"path must be a finite (M, 6) joint array with M >= 1, got shape {path.shape}")
    if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise InvalidInputError(f"dt must be a finite number > 0 (seconds), got {dt!r}")
    if not 0 <= margin < 0.5:
        raise InvalidInputError(f"margin must be in [0, 0.5), got {margin!r}")
    vmax = _limits("velocity_limits", velocity_limits, getattr(robot, "velocity_limits", None) if velocity_limits is None else velocity_limits)
    amax = _limits("acceleration_limits", acceleration_limits, getattr(robot, "acceleration_limits", None) if acceleration_limits is None else acceleration_limits)
    check = _motion_check(result_or_path, clearance_m) if is_result and robot is not None and scene is not None else None

    # Drop repeated samples: the spline needs a strictly increasing parameter.
    step = np.linalg.norm(np.diff(path, axis=0), axis=1)
    path = path[np.r_[True, step > 1e-12]]
    if len(path) == 1:
        z = np.zeros((1, 6))
        return TimedTrajectory(np.zeros(1), path.copy(), z, z.copy(), vmax, amax, 0.0, "static", check is not None)

    knots = path
    for refinements in range(MAX_REFINEMENTS + 1):
        times, q, qd, qdd, deviation = _time_optimal(knots, dt, vmax, amax, margin)
        bad = None if check is None else check(q)
        if bad is None:
            return TimedTrajectory(times, q, qd, qdd, vmax, amax, deviation, "toppra", check is not None, refinements)
        # The spline strayed from the validated polyline: add the midpoints of the validated
        # segments (they lie on them), so it hugs the polyline more tightly, and retime.
        mid = 0.5 * (knots[:-1] + knots[1:])
        dense = np.empty((2 * len(knots) - 1, 6))
        dense[0::2], dense[1::2] = knots, mid
        knots = dense
    raise TimingError(
        f"the timed motion failed validation at sample {bad} (t = {times[bad]:.4f} s) after "
        f"{MAX_REFINEMENTS} refinements of the path; it is not handed out")


def _motion_check(result: Any, clearance_m: float | None) -> Any:
    """``check(q) -> first bad segment or None`` for the executed motion of `result`."""
    from .planner import validate_q_path

    stats = result.stats
    clearance = getattr(stats, "clearance_m", None) if clearance_m is None else clearance_m
    if clearance is None or not np.isfinite(clearance) or clearance < 0:
        raise InvalidInputError(f"clearance_m must be given (finite, >= 0) to validate the timed motion, got {clearance!r}")

    def check(q: FloatArray) -> int | None:
        # Only the verdict is needed: far pairs decided by their bounds, as in planning.
        ok, bad, _ = validate_q_path(result.robot, result.scene, q, clearance_m=float(clearance),
                                     joint_step_rad=stats.validation_joint_step_rad,
                                     tool_step_m=stats.validation_tool_step_m, exact_clearance=False)
        return None if ok else int(bad if bad is not None else 0)

    return check


def _time_optimal(path: FloatArray, dt: float, vmax: FloatArray, amax: FloatArray,
                  margin: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float]:
    """The core's TOPP-RA through `path` (rust/plan/time_law.rs): times, q, q̇, q̈, deviation."""
    from .. import _core

    return _core.time_optimal(np.ascontiguousarray(path), float(dt), np.ascontiguousarray(vmax),
                              np.ascontiguousarray(amax), float(margin), MAX_RESCALINGS)
