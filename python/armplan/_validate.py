"""Argument checks shared by the public API: shapes, dtypes and finiteness, named in errors."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError

FloatArray = NDArray[np.float64]


def _show(value: Any) -> str:
    try:
        text = np.array2string(np.asarray(value), threshold=12) if _is_arraylike(value) else repr(value)
    except (TypeError, ValueError):  # ragged nested lists: numpy cannot make an array of them
        text = repr(value)
    return text if len(text) <= 120 else text[:117] + "..."


def _is_arraylike(value: Any) -> bool:
    return isinstance(value, (list, tuple, np.ndarray))


def as_array(name: str, value: Any, shape: tuple[int | None, ...]) -> FloatArray:
    """`value` as a C-ordered float64 array of `shape` (None = any length), all finite."""
    if _is_complex(value):
        # float64 casting would drop the imaginary part (with only a ComplexWarning).
        raise InvalidInputError(f"{name} must be real, got complex values {_show(value)}")
    try:
        arr = np.array(value, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric with shape {_fmt(shape)}, got {_show(value)}") from exc
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        raise InvalidInputError(f"{name} must have shape {_fmt(shape)}, got shape {arr.shape}: {_show(value)}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {_show(value)}")
    return arr


def _is_complex(value: Any) -> bool:
    try:
        return bool(np.iscomplexobj(value))
    except (TypeError, ValueError):  # ragged input: as_array reports it
        return False


def as_point(name: str, value: Any) -> FloatArray:
    """A finite point, shape (3,)."""
    return as_array(name, value, (3,))


def as_points(name: str, value: Any) -> FloatArray:
    """Finite points, shape (N, 3)."""
    return as_array(name, value, (None, 3))


def as_positive(name: str, value: Any, *, allow_zero: bool = False, allow_inf: bool = False) -> float:
    """A real number > 0 (or ≥ 0), finite unless `allow_inf`."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from exc
    if np.isnan(x) or (np.isinf(x) and not allow_inf) or x < 0 or (x == 0 and not allow_zero):
        rule = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{name} must be {'' if allow_inf else 'finite and '}{rule}, got {value!r}")
    return x


def as_rotation(name: str, value: Any) -> FloatArray:
    """A 3×3 rotation matrix (orthonormal, det +1 within 1e-6)."""
    r = as_array(name, value, (3, 3))
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise InvalidInputError(f"{name} must be a rotation (orthonormal, det +1), got {_show(r)}")
    return r


def as_pose(name: str, value: Any) -> FloatArray:
    """A 4×4 homogeneous rigid transform: rotation block, translation, last row [0, 0, 0, 1]."""
    t = as_array(name, value, (4, 4))
    if not np.allclose(t[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise InvalidInputError(f"{name} must have last row [0, 0, 0, 1], got {_show(t[3])}")
    as_rotation(f"{name}[:3, :3]", t[:3, :3])
    return t


def _fmt(shape: tuple[int | None, ...]) -> str:
    return "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
