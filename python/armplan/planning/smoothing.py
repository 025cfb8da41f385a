"""Cubic B-spline smoothing of joint paths (§4.1.3), re-validated and refined until valid.

The spline interpolates the waypoints in joint space, parameterised by chord length; the tool
trajectory is its forward kinematics, so position and orientation are smooth where the joints
are. If the smoothed curve fails validation, the failing span is refined (the waypoints'
piecewise-linear interpolant gets extra knots there, which pulls the spline onto the validated
polyline); after a few rounds the validated piecewise-linear path itself is used.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.interpolate import make_interp_spline

from .._validate import FloatArray

__all__ = ["smooth_joint_path", "densify_linear"]


def _param(q: FloatArray) -> FloatArray:
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)])
    return s / s[-1] if s[-1] > 0 else np.linspace(0.0, 1.0, len(q))


def densify_linear(q: FloatArray, max_step: float) -> tuple[FloatArray, FloatArray]:
    """The piecewise-linear path sampled at ≤ `max_step` rad per joint, with its parameter."""
    s = _param(q)
    out, ss = [q[:1]], [s[:1]]
    for i in range(len(q) - 1):
        n = max(1, int(np.ceil(np.max(np.abs(q[i + 1] - q[i])) / max_step)))
        t = np.arange(1, n + 1) / n
        out.append(q[i] + t[:, None] * (q[i + 1] - q[i]))
        ss.append(s[i] + t * (s[i + 1] - s[i]))
    return np.vstack(out), np.concatenate(ss)


def smooth_joint_path(
    q_path: FloatArray,
    validate: Callable[[FloatArray], tuple[bool, int | None]],
    *,
    sample_step_rad: float = 0.05,
    max_rounds: int = 3,
) -> tuple[FloatArray, FloatArray, bool]:
    """Smooth a validated piecewise-linear joint path.

    Parameters
    ----------
    q_path : (N, 6) float64
        Waypoints (rad); the straight motions between them are valid.
    validate : callable
        ``validate(dense) -> (valid, first_bad_segment)`` on a dense (M, 6) path.
    sample_step_rad : float
        Largest joint change between output samples (rad); validation interpolates between them.
    max_rounds : int
        Refinement rounds before falling back to the piecewise-linear path.

    Returns
    -------
    trajectory : (M, 6) float64
    s : (M,) float64, the normalised path parameter
    smoothed : bool, False when the piecewise-linear path was returned
    """
    q = np.asarray(q_path, dtype=np.float64)
    if len(q) < 3:
        dense, s = densify_linear(q, sample_step_rad)
        return dense, s, False
    knots_q = q
    for _ in range(max_rounds + 1):
        s = _param(knots_q)
        keep = np.concatenate([[True], np.diff(s) > 1e-12])
        kq, ks = knots_q[keep], s[keep]
        if len(kq) < 4:
            break
        spline = make_interp_spline(ks, kq, k=3)
        total = float(np.sum(np.max(np.abs(np.diff(kq, axis=0)), axis=1)))
        m = max(len(kq) * 2, int(np.ceil(1.3 * total / sample_step_rad)) + 1)
        ts = np.linspace(0.0, 1.0, m)
        dense = spline(ts)
        dense[0], dense[-1] = kq[0], kq[-1]
        ok, bad = validate(dense)
        if ok:
            return dense, ts, True
        # Refine: more knots on the polyline around the failing span.
        t_bad = ts[bad if bad is not None else 0]
        lin, lin_s = densify_linear(knots_q, sample_step_rad)
        near = np.abs(lin_s - t_bad) < 0.15
        extra = lin[near]
        merged_s = np.concatenate([_param(knots_q), lin_s[near]])
        merged = np.vstack([knots_q, extra])
        order = np.argsort(merged_s, kind="stable")
        knots_q = merged[order]
    dense, s = densify_linear(q, sample_step_rad)
    return dense, s, False
