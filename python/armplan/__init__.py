"""armplan: collision-free motion planning for 6-DOF robotic arms.

The method of Tang, Zhou and Xu (Robotica 2023) — an improved A* for the tool path among
inflated convex polyhedra, and an artificial potential field on the tool orientation that keeps
the links clear — with a Rust core, validation of every returned trajectory, and more.
"""

from __future__ import annotations

from . import errors, paper, robots, search
from ._core import __version__
from .errors import ArmplanError, GeometryError, InvalidInputError, RobotModelError, SceneError
from .robot import Capsule, Robot
from .scene import Box, ConvexPolyhedron, Cylinder, Scene, Sphere
from .transforms import pose_from_xyz_rpy, rotation_from_rpy, xyz_rpy_from_pose
from . import baselines
from .planner import PlannerSettings, plan
from .result import PlanResult, PlanStats, PlanStatus
from .batch import QueryError, plan_many
from .timing import TimedTrajectory

__all__ = [
    "__version__",
    "baselines",
    "plan",
    "PlannerSettings",
    "PlanResult",
    "PlanStats",
    "PlanStatus",
    "errors",
    "paper",
    "search",
    "robots",
    "ArmplanError",
    "GeometryError",
    "InvalidInputError",
    "RobotModelError",
    "SceneError",
    "Box",
    "Capsule",
    "Robot",
    "ConvexPolyhedron",
    "Cylinder",
    "Scene",
    "Sphere",
    "pose_from_xyz_rpy",
    "rotation_from_rpy",
    "xyz_rpy_from_pose",
    "plan_many",
    "QueryError",
    "TimedTrajectory",
]
