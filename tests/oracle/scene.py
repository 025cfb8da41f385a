"""Obstacle primitives from a moveit_msgs/PlanningScene (YAML lists form), read independently of armplan."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

FloatArray = np.ndarray

REMOVE = (1, "1", "REMOVE", "remove")


@dataclass(frozen=True)
class Primitive:
    """A solid obstacle: ``kind`` box (sides x, y, z), sphere (radius,), cylinder (height, radius) along z."""

    object_id: str
    kind: str
    world_from_shape: FloatArray
    size: tuple[float, ...]


def pose_matrix(pose: Any) -> FloatArray:
    """4x4 from a geometry_msgs/Pose with ``position`` [x, y, z] and ``orientation`` [x, y, z, w] (lists or mappings)."""
    pose = pose or {}
    p = pose.get("position", [0, 0, 0])
    o = pose.get("orientation", [0, 0, 0, 1])
    if isinstance(p, dict):
        p = [p.get("x", 0), p.get("y", 0), p.get("z", 0)]
    if isinstance(o, dict):
        o = [o.get("x", 0), o.get("y", 0), o.get("z", 0), o.get("w", 1)]
    x, y, z, w = (float(v) for v in o)
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    out = np.eye(4)
    out[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    out[:3, 3] = [float(v) for v in p]
    return out


def load_scene_spec(spec: Any) -> dict[str, Any]:
    """A PlanningScene mapping, or the path of its YAML file."""
    if isinstance(spec, (str, Path)):
        return yaml.safe_load(Path(spec).read_text(encoding="utf-8"))  # type: ignore[no-any-return]
    return dict(spec)


def primitives_from_moveit(spec: Any) -> tuple[list[Primitive], "SceneAcm"]:
    """The scene's obstacles (after ADD/REMOVE) and its allowed-collision matrix (``pair in acm``
    for a frozenset of two names: link/object or link/link).

    Only frame ``world`` (or none) and box / sphere / cylinder primitives are read; anything else
    raises ValueError rather than being dropped.
    """
    scene = load_scene_spec(spec)
    objects: dict[str, list[Primitive]] = {}
    for obj in (scene.get("world") or {}).get("collision_objects") or []:
        oid = str(obj.get("id", ""))
        if obj.get("operation", 0) in REMOVE:
            objects.pop(oid, None)
            continue
        frame = (obj.get("header") or {}).get("frame_id", "world")
        if frame not in ("world", "", "/world"):
            raise ValueError(f"object {oid!r}: frame_id {frame!r} is not supported by the oracle (world only)")
        for key in ("planes", "meshes"):
            if obj.get(key):
                raise ValueError(f"object {oid!r}: {key} are not supported by the oracle")
        world_from_object = pose_matrix(obj["pose"]) if "pose" in obj else np.eye(4)
        prims = obj.get("primitives") or []
        poses = obj.get("primitive_poses") or []
        if len(prims) != len(poses):
            raise ValueError(f"object {oid!r}: {len(prims)} primitives but {len(poses)} primitive_poses")
        out = objects.setdefault(oid, [])
        for prim, pose in zip(prims, poses):
            kind = str(prim.get("type", "")).lower()
            kind = {"1": "box", "2": "sphere", "3": "cylinder"}.get(kind, kind)  # shape_msgs/SolidPrimitive
            dims = tuple(float(v) for v in prim.get("dimensions", []))
            want = {"box": 3, "sphere": 1, "cylinder": 2}.get(kind)
            if want is None or len(dims) != want:
                raise ValueError(f"object {oid!r}: primitive {kind!r} with dimensions {dims} is not supported")
            out.append(Primitive(oid, kind, world_from_object @ pose_matrix(pose), dims))
    allowed = SceneAcm.from_message(scene.get("allowed_collision_matrix") or {})
    return [p for prims in objects.values() for p in prims], allowed


@dataclass(frozen=True)
class SceneAcm:
    """moveit_msgs/AllowedCollisionMatrix as MoveIt's collision_detection::AllowedCollisionMatrix
    answers it: the message's upper triangle sets each pair's entry; a pair without an entry takes
    the default of the one name that has a default, or (both have one) the AND of the two."""

    entries: dict[frozenset[str], bool]
    defaults: dict[str, bool]

    @staticmethod
    def from_message(acm: Any) -> "SceneAcm":
        names = [str(n) for n in acm.get("entry_names") or []]
        entries: dict[frozenset[str], bool] = {}
        for i, row in enumerate(acm.get("entry_values") or []):
            if isinstance(row, dict):  # moveit_msgs/AllowedCollisionEntry
                row = row.get("enabled") or []
            if len(row) != len(names):
                raise ValueError(f"allowed_collision_matrix row {i}: {len(row)} values for {len(names)} names")
            for j in range(i + 1, len(names)):
                entries[frozenset((names[i], names[j]))] = bool(row[j])
        dn, dv = acm.get("default_entry_names") or [], acm.get("default_entry_values") or []
        if len(dn) != len(dv):
            raise ValueError(f"allowed_collision_matrix: {len(dn)} default names but {len(dv)} values")
        return SceneAcm(entries, {str(n): bool(v) for n, v in zip(dn, dv)})

    def allows(self, a: str, b: str) -> bool:
        key = frozenset((a, b))
        if key in self.entries:
            return self.entries[key]
        da, db = self.defaults.get(a), self.defaults.get(b)
        if da is not None and db is not None:
            return da and db
        return bool(da if da is not None else db)

    def __contains__(self, pair: frozenset[str]) -> bool:
        names = sorted(pair)
        return self.allows(names[0], names[-1])


@dataclass(frozen=True)
class Attached:
    """An object fixed to a robot link (``robot_state.attached_collision_objects``): primitives in the link's frame."""

    object_id: str
    link: str
    primitives: tuple[Primitive, ...]  # world_from_shape here is link_from_shape
    touch_links: frozenset[str]


def attached_from_moveit(spec: Any) -> list[Attached]:
    """The scene's attached objects; box / sphere / cylinder primitives given in their link's frame only."""
    scene = load_scene_spec(spec)
    out = []
    for a in (scene.get("robot_state") or {}).get("attached_collision_objects") or []:
        obj = a.get("object") or {}
        oid, link = str(obj.get("id", "")), str(a.get("link_name", ""))
        frame = (obj.get("header") or {}).get("frame_id", link)
        if frame not in ("", link):
            raise ValueError(f"attached object {oid!r}: frame_id {frame!r} is not its link {link!r} (unsupported)")
        prims, _ = primitives_from_moveit({"world": {"collision_objects": [dict(obj, header={"frame_id": ""})]}})
        out.append(Attached(oid, link, tuple(prims), frozenset(str(t) for t in a.get("touch_links") or [])))
    return out
