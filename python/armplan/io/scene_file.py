"""Scene files: the armplan schema (YAML or JSON) and MoveIt planning-scene YAML.

armplan schema (every length in ``units``, converted to metres once, here)::

    units: m                     # "m" or "mm"
    inflation: 0.0               # face-plane margin for the searches
    robot: aubo_i10              # optional: aubo_i10, ur5 or a URDF path
    start: {q: [0, 0, 0, 0, 0, 0]}                  # optional: joints (rad) ...
    goal: {xyz: [-0.9, 0.45, 0.55], rpy: [3.14159, 0, 0]}   # ... or a tool pose
    obstacles:
      - {type: box, center: [x, y, z], size: [sx, sy, sz], rpy: [r, p, y]}
      - {type: polyhedron, vertices: [[x, y, z], ...]}        # convex hull, >= 4 points
      - {type: cylinder, center: [...], radius: r, height: h, rpy: [...], facets: 16}
      - {type: sphere, center: [...], radius: r}
    meta: {}                     # free-form

A MoveIt planning scene (``world: {collision_objects: [...]}`` with box, sphere and cylinder
primitives and poses, as in the MotionBenchMaker datasets) is recognised by its ``world`` key.
Cylinders and spheres become conservative polyhedra (see :mod:`armplan.model.scene`). A malformed
file raises :class:`~armplan.errors.SceneError` naming the file, the path inside it and the value.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import ArmplanError, SceneError
from ..model.scene import Box, ConvexPolyhedron, Cylinder, Obstacle, Scene, Sphere
from ..model.transforms import pose_from_xyz_rpy

__all__ = ["LoadedScene", "load_scene_file", "parse_scene", "SceneSpec"]

Vec3 = tuple[float, float, float]
_MM = 1e-3


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BoxSpec(_Strict):
    type: Literal["box"]
    center: Vec3
    size: Annotated[tuple[Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)]], Field()]
    rpy: Vec3 = (0.0, 0.0, 0.0)
    name: str = ""


class PolyhedronSpec(_Strict):
    type: Literal["polyhedron"]
    vertices: Annotated[list[Vec3], Field(min_length=4)]
    name: str = ""


class CylinderSpec(_Strict):
    type: Literal["cylinder"]
    center: Vec3
    radius: Annotated[float, Field(gt=0)]
    height: Annotated[float, Field(gt=0)]
    rpy: Vec3 = (0.0, 0.0, 0.0)
    facets: Annotated[int, Field(ge=3, le=256)] = 16
    name: str = ""


class SphereSpec(_Strict):
    type: Literal["sphere"]
    center: Vec3
    radius: Annotated[float, Field(gt=0)]
    name: str = ""


ObstacleSpec = Annotated[Union[BoxSpec, PolyhedronSpec, CylinderSpec, SphereSpec], Field(discriminator="type")]


class TargetSpec(_Strict):
    """A start or goal: joint angles `q` (rad), or a tool pose `xyz` + `rpy`."""

    q: Optional[tuple[float, float, float, float, float, float]] = None
    xyz: Optional[Vec3] = None
    rpy: Vec3 = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _one_form(self) -> "TargetSpec":
        if (self.q is None) == (self.xyz is None):
            raise ValueError("give exactly one of q (joint angles) or xyz (+ rpy) (a tool pose)")
        return self


class SceneSpec(_Strict):
    armplan_scene: int = 1
    units: Literal["m", "mm"] = "m"
    inflation: Annotated[float, Field(ge=0)] = 0.0
    robot: Optional[str] = None
    start: Optional[TargetSpec] = None
    goal: Optional[TargetSpec] = None
    obstacles: list[ObstacleSpec] = Field(default_factory=list)
    meta: dict[str, Any] = Field(default_factory=dict)


@dataclass(frozen=True)
class LoadedScene:
    """What a scene file holds. `start`/`goal` are (6,) joint vectors or (4, 4) poses (m)."""

    scene: Scene
    robot: Optional[str] = None
    start: Optional[np.ndarray] = None
    goal: Optional[np.ndarray] = None
    meta: dict[str, Any] = field(default_factory=dict)
    source: str = ""


def load_scene_file(path: str | PathLike[str], *, mesh: str = "hull") -> LoadedScene:
    """Reads an armplan or MoveIt scene file (.yaml, .yml or .json); `mesh` ("hull" or
    "decompose") says how MoveIt mesh shapes become obstacles."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"{p}: cannot read the scene file ({exc.strerror or exc})") from exc
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        raise SceneError(f"{p}: not valid {'JSON' if p.suffix.lower() == '.json' else 'YAML'}: {exc}") from exc
    return parse_scene(data, source=str(p), mesh=mesh)


def parse_scene(data: Any, *, source: str = "<scene>", mesh: str = "hull") -> LoadedScene:
    """Builds a scene from already-parsed YAML/JSON data (armplan schema or MoveIt)."""
    if isinstance(data, dict) and "world" in data:
        return _parse_moveit(data, source, mesh)
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene file must hold a mapping at the top level, got {type(data).__name__}")
    try:
        spec = SceneSpec.model_validate(data)
    except ValidationError as exc:
        raise SceneError(_describe(source, exc)) from None
    k = _MM if spec.units == "mm" else 1.0
    obstacles: list[Obstacle] = []
    for i, ob in enumerate(spec.obstacles):
        try:
            obstacles.append(_obstacle(ob, k))
        except ArmplanError as exc:
            raise SceneError(f"{source}: obstacles[{i}]: {exc}") from None
    try:
        scene = Scene(obstacles, inflation=spec.inflation * k)
    except ArmplanError as exc:
        raise SceneError(f"{source}: {exc}") from None
    return LoadedScene(
        scene=scene,
        robot=spec.robot,
        start=_target(spec.start, k),
        goal=_target(spec.goal, k),
        meta=dict(spec.meta),
        source=source,
    )


def _obstacle(ob: Any, k: float) -> Obstacle:
    s = lambda v: tuple(float(x) * k for x in v)  # noqa: E731 - a unit scaling
    if isinstance(ob, BoxSpec):
        return Box(center=s(ob.center), size=s(ob.size), rpy=ob.rpy, name=ob.name)
    if isinstance(ob, PolyhedronSpec):
        return ConvexPolyhedron(vertices=np.asarray(ob.vertices, dtype=np.float64) * k, name=ob.name)
    if isinstance(ob, CylinderSpec):
        return Cylinder(center=s(ob.center), radius=ob.radius * k, height=ob.height * k, rpy=ob.rpy, facets=ob.facets, name=ob.name)
    return Sphere(center=s(ob.center), radius=ob.radius * k, name=ob.name)


def _target(t: Optional[TargetSpec], k: float) -> Optional[np.ndarray]:
    if t is None:
        return None
    if t.q is not None:
        return np.asarray(t.q, dtype=np.float64)
    assert t.xyz is not None
    return pose_from_xyz_rpy(np.asarray(t.xyz) * k, t.rpy)


_TAGS = {"box", "polyhedron", "cylinder", "sphere"}


def _describe(source: str, exc: ValidationError) -> str:
    lines = []
    for err in exc.errors(include_url=False):
        loc = err["loc"]
        parts: list[str] = []
        for j, item in enumerate(loc):
            if isinstance(item, int):
                parts.append(f"[{item}]")
            elif j > 0 and isinstance(loc[j - 1], int) and item in _TAGS:
                continue  # the union's tag, already implied by `type`
            else:
                parts.append(("." if parts else "") + str(item))
        value = err.get("input")
        shown = repr(value)
        shown = shown if len(shown) <= 80 else shown[:77] + "..."
        lines.append(f"{''.join(parts) or '<top>'}: {err['msg']} (got {shown})")
    return f"{source}: " + "; ".join(lines)


# --------------------------------------------------------------------------- MoveIt
def _parse_moveit(data: dict[str, Any], source: str, mesh: str = "hull") -> LoadedScene:
    from .planning_scene import parse_planning_scene

    loaded = parse_planning_scene(data, source=source, mesh=mesh)  # type: ignore[arg-type]
    if loaded.attached:
        ids = [(a.id, a.link_name) for a in loaded.attached]
        raise SceneError(
            f"{source}: robot_state.attached_collision_objects: objects attached to the robot {ids} belong to the"
            " robot, not to a Scene; read the file with armplan.io.read_planning_scene and plan with"
            " loaded.robot_with_attached(robot) rather than drop them"
        )
    return LoadedScene(
        scene=loaded.scene,
        meta={"format": "moveit", "name": loaded.name, "robot_model_name": loaded.robot_model_name},
        source=source,
    )
