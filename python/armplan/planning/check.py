"""An independent check of a trajectory (``armplan validate``): joint limits, continuity,
clearance of every link capsule from every raw obstacle, and velocity/acceleration limits of
the timed block.

It shares no code with the planner's validation stage beyond the geometry kernels: it uses the
robot's capsule model (``link_capsules``) and the scene's signed distances, and subdivides any
joint step larger than `joint_step_rad` so that the check is continuous at that resolution.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

__all__ = ["CheckReport", "check_trajectory"]


@dataclass
class CheckReport:
    """What :func:`check_trajectory` found. ``ok`` is true when ``problems`` is empty."""

    samples_checked: int = 0
    min_clearance_m: float = float("inf")
    worst_sample: int = -1
    max_joint_step_rad: float = 0.0
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def _densify(q: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples no more than `step` apart (max-norm) along the polyline; and each sample's source index."""
    out, src = [q[:1]], [np.zeros(1, int)]
    for i in range(1, len(q)):
        d = float(np.max(np.abs(q[i] - q[i - 1])))
        n = max(1, int(np.ceil(d / step)))
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(q[i - 1] + t * (q[i] - q[i - 1]))
        src.append(np.full(n, i))
    return np.concatenate(out), np.concatenate(src)


def check_trajectory(
    robot: Any,
    scene: Any,
    q: Any,
    *,
    clearance_m: float = 0.0,
    joint_step_rad: float = 0.005,
    timed: Any = None,
    max_step_rad: Optional[float] = 0.1,
) -> CheckReport:
    """Check the joint path `q` (M, 6, radians) of `robot` in `scene`.

    Parameters
    ----------
    clearance_m
        Required distance between every capsule surface and every raw obstacle, metres.
    joint_step_rad
        Resolution: consecutive samples farther apart than this are subdivided linearly.
    timed
        A :class:`~armplan.planning.timing.TimedTrajectory` whose velocities and accelerations are
        checked against its limits, and whose positions are checked like `q`.
    max_step_rad
        Flag a jump between consecutive samples larger than this (a discontinuity); None: off.
    """
    rep = CheckReport()
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 6 or len(q) == 0:
        rep.problems.append(f"trajectory must be (M, 6) with M >= 1, got shape {q.shape}")
        return rep
    if not np.all(np.isfinite(q)):
        rep.problems.append("trajectory has non-finite joint values")
        return rep
    paths = [("trajectory", q)]
    if timed is not None and len(timed.q):
        paths.append(("timed", np.asarray(timed.q, dtype=np.float64)))
    limits = np.asarray(getattr(robot, "joint_limits", np.tile([-np.inf, np.inf], (6, 1))), dtype=np.float64)
    names = list(getattr(robot, "joint_names", [f"joint{i + 1}" for i in range(6)]))
    radii = np.asarray(robot.capsule_radii, dtype=np.float64)
    for label, path in paths:
        lo_bad = path < limits[:, 0] - 1e-9
        hi_bad = path > limits[:, 1] + 1e-9
        if lo_bad.any() or hi_bad.any():
            i, j = np.argwhere(lo_bad | hi_bad)[0]
            rep.problems.append(f"{label}[{i}]: joint {names[j]} = {path[i, j]:.4f} rad outside [{limits[j, 0]:.4f}, {limits[j, 1]:.4f}]")
        if len(path) > 1:
            steps = np.max(np.abs(np.diff(path, axis=0)), axis=1)
            rep.max_joint_step_rad = max(rep.max_joint_step_rad, float(steps.max()))
            if max_step_rad is not None and steps.max() > max_step_rad:
                i = int(np.argmax(steps))
                rep.problems.append(f"{label}: jump of {steps[i]:.4f} rad between samples {i} and {i + 1} (> {max_step_rad} rad)")
        dense, src = _densify(path, joint_step_rad)
        rep.samples_checked += len(dense)
        if scene is None or len(scene) == 0:
            continue
        caps = np.asarray([robot.link_capsules(qi) for qi in dense])
        k = caps.shape[1]
        d = np.asarray(scene.distance_to_segments(caps[:, :, 0].reshape(-1, 3), caps[:, :, 1].reshape(-1, 3))).reshape(len(dense), k)
        clear = d - radii[None, :]
        worst = np.unravel_index(int(np.argmin(clear)), clear.shape)
        if clear[worst] < rep.min_clearance_m:
            rep.min_clearance_m = float(clear[worst])
            rep.worst_sample = int(src[worst[0]])
        if clear[worst] < clearance_m:
            rep.problems.append(f"{label}: link capsule {int(worst[1])} is {clear[worst] * 1e3:.2f} mm from an obstacle near sample "
                                f"{int(src[worst[0]])} (required {clearance_m * 1e3:.2f} mm)")
    if timed is not None and len(timed.q):
        for what, arr, lim in (("velocity", timed.qd, timed.velocity_limits), ("acceleration", timed.qdd, timed.acceleration_limits)):
            lim = np.asarray(lim, dtype=np.float64)
            if not np.all(np.isfinite(lim)):
                continue
            ratio = np.abs(np.asarray(arr)) / lim
            if ratio.max() > 1 + 1e-9:
                i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
                rep.problems.append(f"timed[{i}]: joint {names[j]} {what} {arr[i, j]:.4f} exceeds its limit {lim[j]:.4f}")
        if len(timed.times) > 1 and np.any(np.diff(timed.times) <= 0):
            rep.problems.append("timed: times are not strictly increasing")
    return rep
