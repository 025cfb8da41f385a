"""Files in and out: scene files (armplan YAML/JSON, MoveIt planning scenes) and trajectories
(JSON, CSV)."""

from .planning_scene import (
    AllowedCollisionMatrix,
    AttachedObject,
    PlanningSceneFile,
    read_planning_scene,
    write_planning_scene,
)

__all__ = ["AllowedCollisionMatrix", "AttachedObject", "PlanningSceneFile", "read_planning_scene", "write_planning_scene"]
