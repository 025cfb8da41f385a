"""MoveIt planning scenes (``moveit_msgs/PlanningScene``) in the YAML form that MoveIt's scene
serialisers, robowflex and MotionBenchMaker write — read as MoveIt reads them, and written back.

The whole message is read. Poses come as lists (``position: [x, y, z]``, ``orientation: [x, y,
z, w]``) or mappings (``{x: .., y: ..}``). World objects are applied in message order with
MoveIt's ``operation`` semantics (ADD 0 replaces an object of the same id, REMOVE 1 deletes it —
an empty id deletes all —, APPEND 2 adds shapes to it, MOVE 3 sets its pose). Shapes:
``shape_msgs/SolidPrimitive`` box ``[x, y, z]``, sphere ``[r]``, cylinder ``[h, r]``, cone ``[h, r]``
(tip at +h/2); ``planes`` (``coef [a, b, c, d]``: solid where ``a x + b y + c z + d < 0`` in the
plane's frame, clipped to a cube of ±50 m around the world origin, see
:class:`~armplan.HalfSpace`); ``meshes`` (convex hull, or a convex decomposition on request).
A ``header.frame_id`` names the world (``""`` or `world_frame`), a frame of
``fixed_frame_transforms``, an earlier object (its id) or its subframe (``id/subframe``), or the
robot's base (`base_frame`, placed by `world_from_base`). Anything that cannot be represented
— an unknown field, a frame nobody defines, link padding, an octomap — is a
:class:`~armplan.errors.SceneError` naming the file, the path inside it and the value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
import yaml
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, model_validator

from .. import _core
from .._validate import as_pose
from ..errors import ArmplanError, SceneError
from ..model.scene import (AllowedCollisionMatrix, Box, Cone, ConvexPolyhedron, Cylinder, HalfSpace, Obstacle, Scene, Sphere,
                           convex_decomposition)

__all__ = ["AllowedCollisionMatrix", "AttachedObject", "PlanningSceneFile", "parse_planning_scene",
           "read_planning_scene", "write_planning_scene"]

MeshMode = Literal["hull", "decompose"]


# --------------------------------------------------------------------------- message models
def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"must be a number, got {v!r}")
    try:
        out = float(v)
    except OverflowError:
        raise ValueError(f"must be a finite number, got {v!r}") from None
    if not math.isfinite(out):
        raise ValueError(f"must be a finite number, got {v!r}")
    return out


Num = Annotated[float, BeforeValidator(_number)]


def _components(keys: str) -> Any:
    """A vector given as a list or as a mapping with exactly the keys `keys`."""

    def convert(v: Any) -> Any:
        if isinstance(v, Mapping):
            if set(v) != set(keys):
                raise ValueError(f"a mapping needs exactly the keys {list(keys)}, got {list(v)}")
            return [v[k] for k in keys]
        if isinstance(v, (list, tuple)) and len(v) != len(keys):
            raise ValueError(f"a list needs {len(keys)} numbers {list(keys)}, got {len(v)}")
        return v

    return BeforeValidator(convert)


Vec3 = Annotated[tuple[Num, Num, Num], _components("xyz")]
QuatXyzw = Annotated[tuple[Num, Num, Num, Num], _components("xyzw")]


def _enabled_row(v: Any) -> Any:
    """An ACM row, as ``[..]`` or as the message's ``{enabled: [..]}``."""
    if isinstance(v, Mapping) and set(v) == {"enabled"}:
        return v["enabled"]
    return v


def _vertex_indices(v: Any) -> Any:
    if isinstance(v, Mapping) and set(v) == {"vertex_indices"}:
        return v["vertex_indices"]
    return v


def _coef(v: Any) -> Any:
    if isinstance(v, Mapping) and set(v) == {"coef"}:
        return v["coef"]
    return v


class _Msg(BaseModel):
    # A field this loader does not know is an error, never silently dropped.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class HeaderMsg(_Msg):
    frame_id: str = ""
    seq: Optional[int] = None
    stamp: Any = None


class PoseMsg(_Msg):
    position: Vec3 = (0.0, 0.0, 0.0)
    orientation: QuatXyzw = (0.0, 0.0, 0.0, 1.0)

    @model_validator(mode="after")
    def _unit(self) -> "PoseMsg":
        if math.hypot(*self.orientation) < 1e-9:
            raise ValueError(f"orientation must be a non-zero quaternion [x, y, z, w], got {list(self.orientation)}")
        return self


class TransformMsg(_Msg):
    translation: Vec3 = (0.0, 0.0, 0.0)
    rotation: QuatXyzw = (0.0, 0.0, 0.0, 1.0)

    @model_validator(mode="after")
    def _unit(self) -> "TransformMsg":
        if math.hypot(*self.rotation) < 1e-9:
            raise ValueError(f"rotation must be a non-zero quaternion [x, y, z, w], got {list(self.rotation)}")
        return self


class TransformStampedMsg(_Msg):
    header: HeaderMsg = HeaderMsg()
    child_frame_id: Annotated[str, Field(min_length=1)]
    transform: TransformMsg = TransformMsg()


class SolidPrimitiveMsg(_Msg):
    type: Union[int, str]
    dimensions: list[Num]
    polygon: Any = None


class MeshMsg(_Msg):
    triangles: list[Annotated[tuple[int, int, int], BeforeValidator(_vertex_indices)]]
    vertices: list[Vec3]


class ObjectTypeMsg(_Msg):
    key: str = ""
    db: str = ""


_OPERATIONS = {"ADD": 0, "REMOVE": 1, "APPEND": 2, "MOVE": 3}


def _operation(v: Any) -> Any:
    if isinstance(v, str) and v.upper() in _OPERATIONS:
        return _OPERATIONS[v.upper()]
    if isinstance(v, bool) or (isinstance(v, int) and v not in _OPERATIONS.values()):
        raise ValueError(f"must be ADD 0, REMOVE 1, APPEND 2 or MOVE 3, got {v!r}")
    return v


class CollisionObjectMsg(_Msg):
    header: HeaderMsg = HeaderMsg()
    pose: Optional[PoseMsg] = None
    id: str = ""
    type: Optional[ObjectTypeMsg] = None
    primitives: list[SolidPrimitiveMsg] = []
    primitive_poses: list[PoseMsg] = []
    meshes: list[MeshMsg] = []
    mesh_poses: list[PoseMsg] = []
    planes: list[Annotated[tuple[Num, Num, Num, Num], BeforeValidator(_coef)]] = []
    plane_poses: list[PoseMsg] = []
    subframe_names: list[str] = []
    subframe_poses: list[PoseMsg] = []
    operation: Annotated[Literal[0, 1, 2, 3], BeforeValidator(_operation)] = 0

    @model_validator(mode="after")
    def _paired(self) -> "CollisionObjectMsg":
        for shapes, poses in (("primitives", "primitive_poses"), ("meshes", "mesh_poses"), ("planes", "plane_poses"),
                              ("subframe_names", "subframe_poses")):
            if len(getattr(self, shapes)) != len(getattr(self, poses)):
                raise ValueError(f"{len(getattr(self, shapes))} {shapes} but {len(getattr(self, poses))} {poses}")
        return self


class AttachedCollisionObjectMsg(_Msg):
    link_name: Annotated[str, Field(min_length=1)]
    object: CollisionObjectMsg
    touch_links: list[str] = []
    detach_posture: Any = None
    weight: Num = 0.0


class JointStateMsg(_Msg):
    header: HeaderMsg = HeaderMsg()
    name: list[str] = []
    position: list[Num] = []
    velocity: list[Num] = []
    effort: list[Num] = []

    @model_validator(mode="after")
    def _paired(self) -> "JointStateMsg":
        if len(self.position) != len(self.name):
            raise ValueError(f"{len(self.name)} names but {len(self.position)} positions")
        if len(set(self.name)) != len(self.name):
            raise ValueError(f"joint names must be unique, got {self.name}")
        return self


class MultiDofJointStateMsg(_Msg):
    header: HeaderMsg = HeaderMsg()
    joint_names: list[str] = []
    transforms: list[TransformMsg] = []
    twist: Any = None
    wrench: Any = None


class RobotStateMsg(_Msg):
    joint_state: JointStateMsg = JointStateMsg()
    multi_dof_joint_state: MultiDofJointStateMsg = MultiDofJointStateMsg()
    attached_collision_objects: list[AttachedCollisionObjectMsg] = []
    is_diff: bool = False


class AllowedCollisionMatrixMsg(_Msg):
    entry_names: list[str] = []
    entry_values: list[Annotated[list[bool], BeforeValidator(_enabled_row)]] = []
    default_entry_names: list[str] = []
    default_entry_values: list[bool] = []

    @model_validator(mode="after")
    def _square(self) -> "AllowedCollisionMatrixMsg":
        n = len(self.entry_names)
        if len(self.entry_values) != n or any(len(row) != n for row in self.entry_values):
            raise ValueError(f"entry_values must be {n} rows of {n} booleans (one per entry name)")
        if len(self.default_entry_values) != len(self.default_entry_names):
            raise ValueError("default_entry_values must have one boolean per default_entry_names")
        return self


class LinkPaddingMsg(_Msg):
    link_name: str
    padding: Num


class LinkScaleMsg(_Msg):
    link_name: str
    scale: Num


class ObjectColorMsg(_Msg):
    id: str
    color: Any = None


class WorldMsg(_Msg):
    collision_objects: list[CollisionObjectMsg] = []
    octomap: Any = None


class PlanningSceneMsg(_Msg):
    name: str = ""
    robot_model_name: str = ""
    robot_state: RobotStateMsg = RobotStateMsg()
    fixed_frame_transforms: list[TransformStampedMsg] = []
    allowed_collision_matrix: AllowedCollisionMatrixMsg = AllowedCollisionMatrixMsg()
    link_padding: list[LinkPaddingMsg] = []
    link_scale: list[LinkScaleMsg] = []
    object_colors: list[ObjectColorMsg] = []  # colours are for display only
    world: WorldMsg = WorldMsg()
    is_diff: bool = False


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class AttachedObject:
    """A collision object fixed to a robot link: `obstacles` are in that link's frame (m)."""

    link_name: str
    id: str
    obstacles: tuple[Obstacle, ...]
    touch_links: tuple[str, ...] = ()
    weight_kg: float = 0.0


@dataclass(frozen=True)
class PlanningSceneFile:
    """What a MoveIt planning-scene file holds.

    Attributes
    ----------
    scene : Scene
        The world's collision objects as convex obstacles in the world frame (m), inflation 0.
    name, robot_model_name : str
        As in the message.
    joint_positions : dict of str to float
        ``robot_state.joint_state``: joint name → position (rad or m), every joint named.
    start_q : (6,) ndarray or None
        The arm's joints of ``joint_positions`` in the robot's joint order, when a robot was
        given to :func:`read_planning_scene` (see :meth:`start_q_for`).
    acm : AllowedCollisionMatrix
        The scene's allowed-collision matrix (``scene`` carries it too: plans in it do not
        check the contacts it allows).
    attached : tuple of AttachedObject
        ``robot_state.attached_collision_objects``: plan with
        :meth:`robot_with_attached` (:meth:`Scene.from_file` refuses files that have them
        rather than drop them).
    frames : dict of str to (4, 4) ndarray
        ``world_from_frame`` of every frame the file defines (world, fixed frames, objects and
        their subframes, the robot base when placed).
    is_diff : bool
        The message is a diff to be applied on top of another scene.
    source : str
        The file it came from.
    """

    scene: Scene
    name: str = ""
    robot_model_name: str = ""
    joint_positions: dict[str, float] = field(default_factory=dict)
    start_q: Optional[np.ndarray] = None
    acm: AllowedCollisionMatrix = AllowedCollisionMatrix()
    attached: tuple[AttachedObject, ...] = ()
    frames: dict[str, np.ndarray] = field(default_factory=dict)
    is_diff: bool = False
    source: str = ""

    def robot_with_attached(self, robot: Any) -> Any:
        """``robot`` holding every attached object of the file (:meth:`Robot.with_attached`,
        each on its ``link_name`` with its ``touch_links``, named by its ``id``).

        Raises
        ------
        SceneError
            An object cannot be attached to this robot (unknown link, ...); names the object.
        """
        for a in self.attached:
            try:
                robot = robot.with_attached(a.link_name, a.obstacles, touch_links=a.touch_links, name=a.id)
            except ArmplanError as exc:
                raise SceneError(f"{self.source}: robot_state.attached_collision_objects {a.id!r}: {exc}") from None
        return robot

    def start_q_for(self, robot: Any) -> np.ndarray:
        """(6,) joint vector of ``robot.joint_names`` from the file's joint state (rad).

        Raises
        ------
        SceneError
            The joint state does not name every joint of the robot's arm.
        """
        names = list(robot.joint_names)
        missing = [n for n in names if n not in self.joint_positions]
        if missing:
            raise SceneError(
                f"{self.source}: robot_state.joint_state.name: no position for the robot's joints {missing}"
                f" (the file names {list(self.joint_positions)})"
            )
        return np.array([self.joint_positions[n] for n in names], dtype=np.float64)


# --------------------------------------------------------------------------- reading
def read_planning_scene(
    path: str | PathLike[str],
    *,
    mesh: MeshMode = "hull",
    robot: Any = None,
    world_from_base: Any = None,
    base_frame: str = "base_link",
    world_frame: str = "world",
) -> PlanningSceneFile:
    """Reads a MoveIt planning-scene YAML file.

    Parameters
    ----------
    path : str or path-like
        A ``.yaml``/``.yml`` (or ``.json``) file holding one ``moveit_msgs/PlanningScene``.
    mesh : {"hull", "decompose"}
        How a mesh shape becomes obstacles: its convex hull (one obstacle, conservative), or a
        convex decomposition by VHACD (several obstacles, keeps concavities such as a bowl's).
    robot : Robot, optional
        When given, ``start_q`` is the joint state in this robot's joint order and
        `world_from_base` defaults to ``robot.world_from_base``.
    world_from_base : (4, 4) array_like, optional
        Pose of the robot's base in the world, where a ``frame_id`` of `base_frame` is; identity
        (the base at the world origin, as for a Robot) by default.
    base_frame : str
        The name objects use for the robot's base frame.
    world_frame : str
        The name of the world (planning) frame; ``""`` always names it too.

    Raises
    ------
    SceneError
        The file is unreadable or malformed, or holds something armplan cannot represent; the
        message names the file, the path inside it and the value.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"{p}: cannot read the planning scene ({exc.strerror or exc})") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SceneError(f"{p}: not valid YAML: {exc}") from exc
    return parse_planning_scene(data, source=str(p), mesh=mesh, robot=robot, world_from_base=world_from_base,
                                base_frame=base_frame, world_frame=world_frame)


def parse_planning_scene(
    data: Any,
    *,
    source: str = "<planning scene>",
    mesh: MeshMode = "hull",
    robot: Any = None,
    world_from_base: Any = None,
    base_frame: str = "base_link",
    world_frame: str = "world",
) -> PlanningSceneFile:
    """As :func:`read_planning_scene`, from already-parsed YAML data."""
    from .scene_file import _describe

    if mesh not in ("hull", "decompose"):
        raise SceneError(f"{source}: mesh must be 'hull' or 'decompose', got {mesh!r}")
    if not isinstance(data, Mapping):
        raise SceneError(f"{source}: a planning scene must be a mapping at the top level, got {type(data).__name__}")
    try:
        msg = PlanningSceneMsg.model_validate(data)
    except ValidationError as exc:
        raise SceneError(_describe(source, exc)) from None
    _refuse_unrepresentable(msg, source)
    frames: dict[str, np.ndarray] = {"": np.eye(4), world_frame: np.eye(4)}
    if world_from_base is None and robot is not None:
        world_from_base = robot.world_from_base
    # As for a Robot, the base sits at the world origin unless placed.
    try:
        frames[base_frame] = np.eye(4) if world_from_base is None else as_pose("world_from_base", world_from_base)
    except ArmplanError as exc:
        raise SceneError(f"{source}: {exc}") from None
    for i, tf in enumerate(msg.fixed_frame_transforms):
        where = f"fixed_frame_transforms[{i}]"
        if tf.child_frame_id in (world_frame, ""):
            if not np.allclose(_matrix(tf.transform.translation, tf.transform.rotation), np.eye(4), atol=1e-9):
                raise SceneError(f"{source}: {where}: the world frame {tf.child_frame_id!r} must be the identity, got {tf.transform}")
            continue
        frames[tf.child_frame_id] = _frame(frames, tf.header.frame_id, f"{where}.header.frame_id", source) @ _matrix(
            tf.transform.translation, tf.transform.rotation)
    world = _World(frames, source, mesh)
    for i, obj in enumerate(msg.world.collision_objects):
        world.apply(obj, f"world.collision_objects[{i}]")
    acm_msg = msg.allowed_collision_matrix
    acm = AllowedCollisionMatrix(
        entry_names=tuple(acm_msg.entry_names),
        entry_values=tuple(tuple(r) for r in acm_msg.entry_values),
        default_entry_names=tuple(acm_msg.default_entry_names),
        default_entry_values=tuple(acm_msg.default_entry_values),
    )
    try:
        # The scene carries the matrix: every plan in it leaves the contacts it allows unchecked.
        scene = Scene(world.obstacles(), allowed_collision_matrix=acm)
    except ArmplanError as exc:
        raise SceneError(f"{source}: {exc}") from None
    attached = tuple(_attached(a, f"robot_state.attached_collision_objects[{i}]", source, mesh)
                     for i, a in enumerate(msg.robot_state.attached_collision_objects))
    loaded = PlanningSceneFile(
        scene=scene,
        name=msg.name,
        robot_model_name=msg.robot_model_name,
        joint_positions=dict(zip(msg.robot_state.joint_state.name, msg.robot_state.joint_state.position)),
        acm=acm,
        attached=attached,
        frames=world.frames,
        is_diff=msg.is_diff,
        source=source,
    )
    if robot is not None:
        object.__setattr__(loaded, "start_q", loaded.start_q_for(robot))
    return loaded


def _refuse_unrepresentable(msg: PlanningSceneMsg, source: str) -> None:
    for i, pad in enumerate(msg.link_padding):
        if pad.padding != 0.0:
            raise SceneError(f"{source}: link_padding[{i}]: padding of link {pad.link_name!r} is {pad.padding}; armplan"
                             " cannot pad robot links (use clearance_m)")
    for i, sc in enumerate(msg.link_scale):
        if sc.scale != 1.0:
            raise SceneError(f"{source}: link_scale[{i}]: scale of link {sc.link_name!r} is {sc.scale}; armplan cannot scale robot links")
    if msg.world.octomap not in (None, {}) and _octomap_has_data(msg.world.octomap):
        raise SceneError(f"{source}: world.octomap: octomaps are not supported (give the occupied space as boxes)")
    if msg.robot_state.multi_dof_joint_state.joint_names:
        raise SceneError(f"{source}: robot_state.multi_dof_joint_state.joint_names: multi-DOF joints"
                         f" {msg.robot_state.multi_dof_joint_state.joint_names} are not supported (give world_from_base)")


def _octomap_has_data(octomap: Any) -> bool:
    inner = octomap.get("octomap", octomap) if isinstance(octomap, Mapping) else octomap
    return not (isinstance(inner, Mapping) and not inner.get("data"))


def _matrix(position: tuple[float, float, float], quat_xyzw: tuple[float, float, float, float]) -> np.ndarray:
    t = np.eye(4)
    q = np.asarray(quat_xyzw, dtype=np.float64)
    t[:3, :3] = _core.rotation_from_quat_xyzw(q)
    t[:3, 3] = position
    return t


def _pose_matrix(pose: Optional[PoseMsg]) -> np.ndarray:
    return np.eye(4) if pose is None else _matrix(pose.position, pose.orientation)


def _frame(frames: Mapping[str, np.ndarray], frame_id: str, where: str, source: str) -> np.ndarray:
    key = frame_id.lstrip("/") if frame_id.lstrip("/") in frames else frame_id
    if key not in frames:
        known = sorted(f for f in frames if f)
        raise SceneError(f"{source}: {where}: unknown frame {frame_id!r} (known frames: {known}; the robot's base is"
                         " base_frame, placed by world_from_base; other robot links are not frames here)")
    return frames[key]


@dataclass
class _Object:
    """A world object while the message is applied: its pose and its shapes in its frame."""

    world_from_object: np.ndarray
    shapes: list[tuple[str, Any, np.ndarray]]  # (kind, (message, path in the file), object_from_shape)
    subframes: dict[str, np.ndarray]


class _World:
    """The world's objects, changed in message order with MoveIt's operation semantics."""

    def __init__(self, frames: dict[str, np.ndarray], source: str, mesh: MeshMode) -> None:
        self.fixed = dict(frames)
        self.objects: dict[str, _Object] = {}
        self.source = source
        self.mesh = mesh

    @property
    def frames(self) -> dict[str, np.ndarray]:
        out = dict(self.fixed)
        for oid, ob in self.objects.items():
            out[oid] = ob.world_from_object
            for sub, t in ob.subframes.items():
                out[f"{oid}/{sub}"] = ob.world_from_object @ t
        return out

    def apply(self, obj: CollisionObjectMsg, where: str) -> None:
        src = self.source
        shapes = _shapes(obj, where, src)
        if obj.operation == 1:  # REMOVE
            if not obj.id:
                self.objects.clear()
            elif obj.id in self.objects:
                del self.objects[obj.id]
            else:
                raise SceneError(f"{src}: {where}.id: REMOVE of {obj.id!r}, which is not in the scene")
            return
        if not obj.id:
            raise SceneError(f"{src}: {where}.id: an object needs an id to be added, appended to or moved")
        world_from_object = _frame(self.frames, obj.header.frame_id, f"{where}.header.frame_id", src) @ _pose_matrix(obj.pose)
        if obj.operation == 3:  # MOVE: a new pose, the shapes kept
            if obj.id not in self.objects:
                raise SceneError(f"{src}: {where}.id: MOVE of {obj.id!r}, which is not in the scene")
            if shapes:
                raise SceneError(f"{src}: {where}: MOVE of {obj.id!r} carries shapes, which MoveIt ignores; use ADD or APPEND")
            self.objects[obj.id].world_from_object = world_from_object
            return
        subframes = {n: _pose_matrix(p) for n, p in zip(obj.subframe_names, obj.subframe_poses)}
        if obj.operation == 2 and obj.id in self.objects:  # APPEND to an existing object
            existing = self.objects[obj.id]
            object_from_new = np.linalg.inv(existing.world_from_object) @ world_from_object
            existing.shapes += [(k, d, object_from_new @ t) for k, d, t in shapes]
            existing.subframes.update({n: object_from_new @ t for n, t in subframes.items()})
            return
        if not shapes:
            raise SceneError(f"{src}: {where}: object {obj.id!r} has no primitives, meshes or planes")
        # ADD (replacing an object of the same id), or APPEND to a new object.
        self.objects.pop(obj.id, None)
        self.objects[obj.id] = _Object(world_from_object, shapes, subframes)

    def obstacles(self) -> list[Obstacle]:
        out: list[Obstacle] = []
        for oid, ob in self.objects.items():
            out += _obstacles(oid, ob.world_from_object, ob.shapes, self.source, self.mesh)
        return out


def _shapes(obj: CollisionObjectMsg, where: str, source: str) -> list[tuple[str, Any, np.ndarray]]:
    out: list[tuple[str, Any, np.ndarray]] = []
    for j, (prim, pose) in enumerate(zip(obj.primitives, obj.primitive_poses)):
        out.append(("primitive", (prim, f"{where}.primitives[{j}]"), _pose_matrix(pose)))
    for j, (m, pose) in enumerate(zip(obj.meshes, obj.mesh_poses)):
        out.append(("mesh", (m, f"{where}.meshes[{j}]"), _pose_matrix(pose)))
    for j, (coef, pose) in enumerate(zip(obj.planes, obj.plane_poses)):
        out.append(("plane", (coef, f"{where}.planes[{j}]"), _pose_matrix(pose)))
    return out


_PRIMITIVE_TYPES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone", 5: "prism"}
_DIMENSIONS = {"box": 3, "sphere": 1, "cylinder": 2, "cone": 2}


def _obstacles(oid: str, world_from_object: np.ndarray, shapes: list[tuple[str, Any, np.ndarray]], source: str,
               mesh: MeshMode) -> list[Obstacle]:
    out: list[Obstacle] = []
    for kind, (data, path), object_from_shape in shapes:
        t = world_from_object @ object_from_shape
        try:
            out += _obstacle(kind, data, t, oid, path, source, mesh)
        except SceneError:
            raise
        except ArmplanError as exc:
            raise SceneError(f"{source}: {path}: {exc}") from None
    return out


def _obstacle(kind: str, data: Any, t: np.ndarray, name: str, path: str, source: str, mesh: MeshMode) -> list[Obstacle]:
    center = t[:3, 3]
    if kind == "plane":
        a, b, c, d = data
        n_local = np.array([a, b, c])
        if np.linalg.norm(n_local) < 1e-12:
            raise SceneError(f"{source}: {path}.coef: the normal [a, b, c] must be non-zero, got {list(data)}")
        # Solid where n·x_local + d < 0, x_local = R^T (x - t): (R n)·x < (R n)·t - d.
        normal = t[:3, :3] @ n_local
        return [HalfSpace(normal=normal, offset=float(normal @ center - d), name=name)]
    if kind == "mesh":
        if not data.vertices or not data.triangles:
            raise SceneError(f"{source}: {path}: a mesh needs vertices and triangles")
        local = np.asarray(data.vertices, dtype=np.float64)
        tris = np.asarray(data.triangles, dtype=np.int64)
        if tris.min() < 0 or tris.max() >= len(local):
            raise SceneError(f"{source}: {path}.triangles: vertex indices must be in [0, {len(local)}), got {tris.min()}..{tris.max()}")
        world = local @ t[:3, :3].T + center
        if mesh == "hull":
            return [ConvexPolyhedron(vertices=world, name=name)]
        return list(convex_decomposition(world, tris, name=name))
    prim = data
    kind_name = _PRIMITIVE_TYPES.get(prim.type) if isinstance(prim.type, int) else str(prim.type).lower()
    dims = prim.dimensions
    if kind_name not in _DIMENSIONS or len(dims) != _DIMENSIONS[kind_name]:
        raise SceneError(f"{source}: {path}: unsupported primitive type {prim.type!r} with dimensions {dims!r}"
                         " (box [x, y, z], sphere [r], cylinder [h, r], cone [h, r])")
    rpy = _rpy(t[:3, :3])
    if kind_name == "box":
        return [Box(center=center, size=dims, rpy=rpy, name=name)]
    if kind_name == "sphere":
        return [Sphere(center=center, radius=dims[0], name=name)]
    if kind_name == "cylinder":
        return [Cylinder(center=center, radius=dims[1], height=dims[0], rpy=rpy, name=name)]
    return [Cone(center=center, radius=dims[1], height=dims[0], rpy=rpy, name=name)]


def _rpy(rotation: np.ndarray) -> np.ndarray:
    return _core.rpy_from_rotation(np.ascontiguousarray(rotation, dtype=np.float64))


def _attached(a: AttachedCollisionObjectMsg, where: str, source: str, mesh: MeshMode) -> AttachedObject:
    obj = a.object
    if obj.operation != 0:
        raise SceneError(f"{source}: {where}.object.operation: only ADD is meaningful in a full scene, got {obj.operation}")
    if obj.header.frame_id not in ("", a.link_name):
        raise SceneError(f"{source}: {where}.object.header.frame_id: an attached object must be given in its link's frame"
                         f" {a.link_name!r}, got {obj.header.frame_id!r}")
    shapes = _shapes(obj, f"{where}.object", source)
    if not shapes:
        raise SceneError(f"{source}: {where}.object: attached object {obj.id!r} has no shapes")
    obstacles = _obstacles(obj.id, _pose_matrix(obj.pose), shapes, source, mesh)
    return AttachedObject(link_name=a.link_name, id=obj.id, obstacles=tuple(obstacles),
                          touch_links=tuple(a.touch_links), weight_kg=a.weight)


# --------------------------------------------------------------------------- writing
def write_planning_scene(
    path: str | PathLike[str],
    scene: Union[Scene, PlanningSceneFile],
    *,
    name: Optional[str] = None,
    robot_model_name: Optional[str] = None,
    joint_positions: Optional[Mapping[str, float]] = None,
    acm: Optional[AllowedCollisionMatrix] = None,
    world_frame: str = "world",
) -> None:
    """Writes a MoveIt planning-scene YAML file (poses as lists) that :func:`read_planning_scene`
    and MoveIt read back.

    Obstacles become collision objects in `world_frame`: consecutive obstacles of one name form
    one object of several shapes. Boxes, spheres, cylinders and cones are written as MoveIt
    primitives (MoveIt models them exactly; armplan reads them back as its default conservative
    polyhedra), half-spaces as planes, polyhedra as meshes of their hull.

    Parameters
    ----------
    path : str or path-like
        The ``.yaml`` file to write.
    scene : Scene or PlanningSceneFile
        What to write; a PlanningSceneFile also gives its name, robot model, joint state, ACM
        and attached objects (the keyword arguments override them).
    name, robot_model_name : str, optional
    joint_positions : mapping of str to float, optional
        ``robot_state.joint_state`` (joint name → position).
    acm : AllowedCollisionMatrix, optional
    world_frame : str
        The ``header.frame_id`` of every world object.
    """
    loaded = scene if isinstance(scene, PlanningSceneFile) else PlanningSceneFile(
        scene=scene, acm=scene.allowed_collision_matrix)
    joints = dict(loaded.joint_positions if joint_positions is None else joint_positions)
    matrix = loaded.acm if acm is None else acm
    doc: dict[str, Any] = {
        "name": loaded.name if name is None else name,
        "robot_model_name": loaded.robot_model_name if robot_model_name is None else robot_model_name,
        "robot_state": {
            "joint_state": {"name": list(joints), "position": [float(v) for v in joints.values()]},
            "attached_collision_objects": [
                {"link_name": a.link_name, "object": _object_doc(a.id, a.obstacles, a.link_name),
                 "touch_links": list(a.touch_links), "weight": float(a.weight_kg)}
                for a in loaded.attached
            ],
        },
        "allowed_collision_matrix": {
            "entry_names": list(matrix.entry_names),
            "entry_values": [list(r) for r in matrix.entry_values],
            "default_entry_names": list(matrix.default_entry_names),
            "default_entry_values": list(matrix.default_entry_values),
        },
        "world": {"collision_objects": []},
        "is_diff": bool(loaded.is_diff),
    }
    groups: list[tuple[str, list[Obstacle]]] = []
    for i, ob in enumerate(loaded.scene.obstacles):
        key = ob.name or f"obstacle{i}"
        if groups and groups[-1][0] == key and ob.name:
            groups[-1][1].append(ob)
        else:
            groups.append((key, [ob]))
    ids = [g[0] for g in groups]
    for oid, obs in groups:
        if ids.count(oid) > 1:
            oid = f"{oid}_{ids.index(oid)}"  # noqa: PLW2901 - ids must be unique in MoveIt
        doc["world"]["collision_objects"].append(_object_doc(oid, obs, world_frame))
    Path(path).write_text(yaml.safe_dump(doc, default_flow_style=None, sort_keys=False), encoding="utf-8")


def _pose_doc(center: Any, rpy: Any = (0.0, 0.0, 0.0)) -> dict[str, list[float]]:
    quat_xyzw = _core.quat_xyzw_from_rpy(np.asarray(rpy, dtype=np.float64))
    return {"position": [float(v) for v in center], "orientation": [float(v) for v in quat_xyzw]}


def _object_doc(oid: str, obstacles: Any, frame_id: str) -> dict[str, Any]:
    doc: dict[str, Any] = {"id": oid, "header": {"frame_id": frame_id}, "pose": _pose_doc((0, 0, 0)),
                           "primitives": [], "primitive_poses": [], "meshes": [], "mesh_poses": [],
                           "planes": [], "plane_poses": [], "operation": 0}
    for ob in obstacles:
        if isinstance(ob, Box):
            doc["primitives"].append({"type": 1, "dimensions": [float(v) for v in ob.size]})
            doc["primitive_poses"].append(_pose_doc(ob.center, ob.rpy))
        elif isinstance(ob, Sphere):
            doc["primitives"].append({"type": 2, "dimensions": [float(ob.radius)]})
            doc["primitive_poses"].append(_pose_doc(ob.center))
        elif isinstance(ob, (Cylinder, Cone)):
            doc["primitives"].append({"type": 3 if isinstance(ob, Cylinder) else 4,
                                      "dimensions": [float(ob.height), float(ob.radius)]})
            doc["primitive_poses"].append(_pose_doc(ob.center, ob.rpy))
        elif isinstance(ob, HalfSpace):
            # normal · x < offset  ⇔  a x + b y + c z + d < 0 with [a, b, c] = normal, d = −offset.
            doc["planes"].append({"coef": [float(v) for v in ob.normal] + [-float(ob.offset)]})
            doc["plane_poses"].append(_pose_doc((0, 0, 0)))
        else:
            verts, faces = Scene([ob]).obstacle_mesh(0)
            tris = [[int(f[0]), int(f[k]), int(f[k + 1])] for f in faces for k in range(1, len(f) - 1)]
            doc["meshes"].append({"triangles": [{"vertex_indices": t} for t in tris],
                                  "vertices": [[float(v) for v in p] for p in verts]})
            doc["mesh_poses"].append(_pose_doc((0, 0, 0)))
    return doc
