"""Exceptions of armplan.

Caller mistakes raise these, with a message that names the argument and its value. Planning
*outcomes* (no path, goal unreachable, ...) are never exceptions: they are statuses in results.
"""

from __future__ import annotations

__all__ = [
    "ArmplanError",
    "InvalidInputError",
    "GeometryError",
    "SceneError",
    "RobotModelError",
    "TimingError",
]


class ArmplanError(Exception):
    """Base class of every exception armplan raises on purpose."""


class InvalidInputError(ArmplanError, ValueError):
    """An argument is malformed: wrong shape, NaN/inf, out of its domain."""


class GeometryError(InvalidInputError):
    """A shape cannot be built: a degenerate hull, a zero-size box, ..."""


class SceneError(ArmplanError, ValueError):
    """A scene file is malformed; the message names the file, the path inside it and the value."""


class RobotModelError(ArmplanError, ValueError):
    """A robot description is not a 6R serial chain between the given links, or is malformed."""


class TimingError(ArmplanError, RuntimeError):
    """A time parameterisation could not be handed out: the limits could not be met, or the
    timed motion kept failing validation (see :mod:`armplan.planning.timing`)."""
