"""Poses as 4×4 homogeneous matrices (`world_from_tool`), built from position and roll-pitch-yaw.

rpy is extrinsic x-y-z in radians, R = Rz(yaw)·Ry(pitch)·Rx(roll): the URDF convention and
scipy's ``Rotation.from_euler("xyz", rpy)``. The conversions are the core's (the ones its URDF
reader uses), so there is one definition of rpy and no scipy import behind ``import armplan``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from .._validate import FloatArray, as_array, as_point, as_pose


def rotation_from_rpy(rpy: Any) -> FloatArray:
    """3×3 rotation matrix from roll-pitch-yaw (rad, extrinsic x-y-z)."""
    return _core.rotation_from_rpy(as_array("rpy", rpy, (3,)))


def pose_from_xyz_rpy(xyz: Any, rpy: Any) -> FloatArray:
    """4×4 pose from a position (m) and roll-pitch-yaw (rad, extrinsic x-y-z)."""
    pose = np.eye(4)
    pose[:3, :3] = rotation_from_rpy(rpy)
    pose[:3, 3] = as_point("xyz", xyz)
    return pose


def xyz_rpy_from_pose(pose: Any) -> tuple[FloatArray, FloatArray]:
    """Position (m) and roll-pitch-yaw (rad, extrinsic x-y-z) of a 4×4 pose."""
    t = as_pose("pose", pose)
    return t[:3, 3].copy(), _core.rpy_from_rotation(np.ascontiguousarray(t[:3, :3]))
