"""Built-in robot models, shipped as data (URDF + capsule files, see ``data/LICENSE-NOTICE.txt``).

>>> import armplan as ap
>>> robot = ap.robots.aubo_i10()
>>> robot.fk([0, 0, 0, 0, 0, 0]).shape
(4, 4)
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

from ..model.robot import Robot

__all__ = ["aubo_i10", "ur5", "ur5_robotiq", "data_path", "data_text"]


def data_text(name: str) -> str:
    """The text of a shipped data file (e.g. ``"aubo_i10.urdf"``)."""
    return resources.files(__name__).joinpath("data").joinpath(name).read_text(encoding="utf-8")


def data_path(name: str) -> Path:
    """The path of a shipped data file or folder (e.g. ``"ur5_robotiq/ur5_robotiq.urdf"``)."""
    return Path(str(resources.files(__name__).joinpath("data").joinpath(name)))


def ur5_robotiq(*, tcp: Any = None, world_from_base: Any = None, srdf: Any = None) -> Robot:
    """The UR5 + Robotiq FT-300 sensor + 2F-85 gripper (open) of the MotionBenchMaker problems,
    with its collision meshes and SRDF (see ``data/ur5_robotiq/LICENSE-NOTICE.txt``).

    The world frame is the URDF root ``offset_link``: the base sits on a 0.9144 m pedestal.
    The flange is ``tool0``; ``tcp`` (``flange_from_tcp``, 4x4) moves FK/IK to a tool point.
    """
    return Robot.from_urdf(
        data_path("ur5_robotiq/ur5_robotiq.urdf"),
        tcp=tcp,
        world_from_base=world_from_base,
        srdf=srdf,
        name="ur5_robotiq",
    )


def _builtin(urdf: str, capsules: str, base_link: str, flange_link: str, name: str, **kwargs: Any) -> Robot:
    return Robot.from_urdf(
        data_text(urdf),
        base_link=base_link,
        flange_link=flange_link,
        capsules=json.loads(data_text(capsules)),
        name=name,
        **kwargs,
    )


def aubo_i10(*, tool_capsules: Any = None, world_from_base: Any = None) -> Robot:
    """The AUBO-i10 of the paper (standard version, all joints ±175°), flange ``wrist3_Link``.

    Parameters
    ----------
    tool_capsules : sequence, optional
        Extra capsules in the flange frame (+z points out of the flange), see
        :meth:`armplan.Robot.from_urdf`.
    world_from_base : (4, 4) array_like, optional
        Pose of ``base_link`` in the world; identity by default.
    """
    return _builtin(
        "aubo_i10.urdf",
        "aubo_i10_capsules.json",
        "base_link",
        "wrist3_Link",
        "aubo_i10",
        tool_capsules=tool_capsules,
        world_from_base=world_from_base,
    )


def ur5(*, joint_limited: bool = False, tool_capsules: Any = None, world_from_base: Any = None) -> Robot:
    """The UR5 (classic ur_description), ``base_link`` → ``tool0``.

    Parameters
    ----------
    joint_limited : bool
        False: limits ±2π (elbow ±π); True: all joints ±π.
    tool_capsules, world_from_base
        As for :func:`aubo_i10`.
    """
    return _builtin(
        "ur5_joint_limited.urdf" if joint_limited else "ur5.urdf",
        "ur5_capsules.json",
        "base_link",
        "tool0",
        "ur5_joint_limited" if joint_limited else "ur5",
        tool_capsules=tool_capsules,
        world_from_base=world_from_base,
    )
