"""Time parameterisation of a planned joint path under joint velocity and acceleration limits.

The geometric path is the plan's dense, validated trajectory (``PlanResult.trajectory``,
(M, 6) radians). We hand it to **TOPP-RA** (Pham & Pham 2018, the ``toppra`` package: the
time-optimal parameterisation used by MoveIt's ``TimeOptimalTrajectoryGeneration`` peers and
Drake), which finds the fastest traversal s(t) of a C² cubic spline through the samples
(parameterised by joint-space arc length; path speed zero at both ends: the arm starts and stops at rest)
with |q̇ⱼ| ≤ v_maxⱼ and |q̈ⱼ| ≤ a_maxⱼ.

Two safety measures on top of TOPP-RA:

* limits are shrunk by ``margin`` (2 %) before solving, because TOPP-RA enforces them on its
  grid only;
* after sampling every ``dt`` seconds, a common time scaling t → k·t (q̇ scales by 1/k, q̈ by
  1/k²) is applied if any sample still exceeds a limit, so the returned samples are *always*
  within limits — the tests assert it.

The spline passes through every sample of the validated path; between samples it deviates by
at most :attr:`TimedTrajectory.path_deviation_rad` (measured at segment midpoints), which is
far below the validation resolution for the planner's dense output.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import FloatArray
from ..errors import InvalidInputError

__all__ = ["TimedTrajectory", "time_parameterize"]

#: Fraction the limits are shrunk by before TOPP-RA (it enforces them on its grid only).
DEFAULT_MARGIN = 0.02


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
        Largest joint-space distance between the timed spline and the piecewise-linear input
        path, measured at the input segments' midpoints.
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
) -> TimedTrajectory:
    """Time-optimal parameterisation of a joint path, sampled every `dt` seconds.

    Parameters
    ----------
    result_or_path
        A :class:`~armplan.PlanResult` (its ``trajectory`` and its robot's limits are used) or
        a joint path (M, 6) in radians (then both limits must be given).
    dt
        Sampling step, seconds (> 0).
    velocity_limits, acceleration_limits
        (6,) rad/s and rad/s²; default: the robot's ``velocity_limits`` / ``acceleration_limits``.
    margin
        Fraction in [0, 0.5) by which the limits are shrunk for the solver.

    Returns
    -------
    TimedTrajectory
        Starts and ends at rest; every sample within the limits.
    """
    robot = getattr(result_or_path, "robot", None)
    if hasattr(result_or_path, "trajectory"):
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

    # Drop repeated samples: the spline needs a strictly increasing parameter.
    step = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.r_[True, step > 1e-12]
    path = path[keep]
    if len(path) == 1:
        z = np.zeros((1, 6))
        return TimedTrajectory(np.zeros(1), path.copy(), z, z.copy(), vmax, amax, 0.0, "static")
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]

    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.WARNING)
    spline = ta.SplineInterpolator(s, path, bc_type="not-a-knot")
    shrink = 1.0 - margin
    vlim = np.stack([-vmax * shrink, vmax * shrink], axis=1)
    alim = np.stack([-amax * shrink, amax * shrink], axis=1)
    n_grid = int(min(max(100, 2 * len(path)), 2000))
    grid = np.linspace(0.0, s[-1], n_grid)
    instance = algo.TOPPRA(
        [constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)],
        spline,
        gridpoints=grid,
        parametrizer="ParametrizeConstAccel",
    )
    traj = instance.compute_trajectory(0.0, 0.0)
    if traj is None:  # pragma: no cover - only for infeasible constraints, which ours never are
        raise InvalidInputError("toppra found no feasible time parameterisation of the path")
    duration = float(traj.duration)
    # Common time scaling t -> k t (q̇ scales by 1/k, q̈ by 1/k²) so that the trajectory is within
    # the limits everywhere, judged on a grid ten times finer than the output (plus the output).
    fine = np.linspace(0.0, duration, max(2, int(np.ceil(10 * duration / dt)) + 1))
    k = max(1.0, float(np.max(np.abs(traj(fine, 1)) / vmax)), float(np.sqrt(np.max(np.abs(traj(fine, 2)) / amax))))
    total = duration * k
    times = np.arange(0.0, total, dt)
    if total - times[-1] > 1e-9 * max(1.0, total):
        times = np.r_[times, total]
    for _ in range(8):
        tau = np.minimum(times / k, duration)
        qd = np.asarray(traj(tau, 1), dtype=np.float64) / k
        qdd = np.asarray(traj(tau, 2), dtype=np.float64) / k**2
        over = max(float(np.max(np.abs(qd) / vmax)), float(np.sqrt(np.max(np.abs(qdd) / amax))))
        if over <= 1.0:
            break
        k *= over * (1 + 1e-6)
        total = duration * k
        times = np.arange(0.0, total, dt)
        if total - times[-1] > 1e-9 * max(1.0, total):
            times = np.r_[times, total]
    q = np.asarray(traj(tau), dtype=np.float64)
    q[0], q[-1] = path[0], path[-1]
    qd[0] = qd[-1] = 0.0
    qdd[0] = qdd[-1] = 0.0

    mid = 0.5 * (s[:-1] + s[1:])
    deviation = float(np.max(np.linalg.norm(spline(mid) - 0.5 * (path[:-1] + path[1:]), axis=1)))
    return TimedTrajectory(times, q, qd, qdd, vmax, amax, deviation, "toppra")
