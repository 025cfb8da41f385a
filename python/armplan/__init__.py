"""armplan: collision-free motion planning for 6-DOF robotic arms.

The method of Tang, Zhou and Xu (Robotica 2023) — an improved A* for the tool path among
inflated convex polyhedra, and an artificial potential field on the tool orientation that keeps
the links clear — with a Rust core, validation of every returned trajectory, and more.
"""

from __future__ import annotations

import sys as _sys

from . import errors, paper, robots
from ._core import __version__
from .errors import ArmplanError, GeometryError, InvalidInputError, RobotModelError, SceneError, TimingError
from .model.robot import Capsule, Robot
from .model.scene import AllowedCollisionMatrix, Box, Cone, ConvexPolyhedron, Cylinder, HalfSpace, Scene, Sphere
from .model.transforms import pose_from_xyz_rpy, rotation_from_rpy, xyz_rpy_from_pose
from .planning import baselines, search
from .planning.planner import (PLANNERS, FallbackStage, JiaStage, PlannerSettings, PostureStage, SearchStage,
                               SmoothingStage, ValidationStage, plan)
from .planning.result import PlanResult, PlanStats, PlanStatus
from .planning.timing import TimedTrajectory
from . import io
from .io import trajectory_io
from .batch import QueryError, plan_many

# The modules that were public before the subpackages (model/, planning/, io/, viz/) keep their
# import paths: `from armplan.search import improved_astar` and `armplan.trajectory_io.to_json`.
for _name, _module in (("search", search), ("baselines", baselines), ("trajectory_io", trajectory_io)):
    _sys.modules[f"{__name__}.{_name}"] = _module
del _name, _module

__all__ = [
    "__version__",
    "baselines",
    "trajectory_io",
    "plan",
    "PlannerSettings",
    "PLANNERS",
    "SearchStage",
    "PostureStage",
    "FallbackStage",
    "ValidationStage",
    "SmoothingStage",
    "JiaStage",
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
    "TimingError",
    "SceneError",
    "AllowedCollisionMatrix",
    "Box",
    "Capsule",
    "Robot",
    "ConvexPolyhedron",
    "Cone",
    "Cylinder",
    "HalfSpace",
    "io",
    "Scene",
    "Sphere",
    "pose_from_xyz_rpy",
    "rotation_from_rpy",
    "xyz_rpy_from_pose",
    "plan_many",
    "QueryError",
    "TimedTrajectory",
]
