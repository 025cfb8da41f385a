"""URDF + SRDF reading and batched forward kinematics, on xml.etree and numpy alone.

Written apart from armplan on purpose: a re-check must not reuse the planner's kinematics.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FloatArray = np.ndarray


def rotation_from_rpy(rpy: FloatArray) -> FloatArray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def pose_from_origin(elem: ET.Element | None) -> FloatArray:
    """The 4x4 ``parent_from_child`` of an ``<origin xyz rpy>`` element (identity when absent)."""
    pose = np.eye(4)
    if elem is None:
        return pose
    pose[:3, :3] = rotation_from_rpy(np.array(elem.get("rpy", "0 0 0").split(), float))
    pose[:3, 3] = np.array(elem.get("xyz", "0 0 0").split(), float)
    return pose


def read_binary_stl(path: Path) -> tuple[FloatArray, np.ndarray]:
    """Vertices (V, 3) and triangles (T, 3) of a binary STL, duplicate vertices merged."""
    data = path.read_bytes()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL ({len(data)} bytes)")
    n = int(np.frombuffer(data, np.uint32, 1, 80)[0])
    if len(data) < 84 + 50 * n:
        raise ValueError(f"{path}: header says {n} triangles, file holds {(len(data) - 84) // 50}")
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    tris = np.frombuffer(data, rec, n, 84)["v"].astype(np.float64).reshape(-1, 3)
    verts, inverse = np.unique(tris, axis=0, return_inverse=True)
    return verts, inverse.reshape(-1, 3).astype(np.int64)


@dataclass
class Geometry:
    """One ``<collision>`` element: a mesh or a primitive, at ``link_from_geometry``."""

    link: str
    kind: str  # "mesh", "box", "cylinder", "sphere"
    link_from_geometry: FloatArray
    vertices: FloatArray | None = None  # mesh only, geometry frame (m)
    triangles: np.ndarray | None = None
    size: tuple[float, ...] = ()  # box (x, y, z) full sides; cylinder (radius, length); sphere (radius,)


@dataclass
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    parent_from_joint: FloatArray
    axis: FloatArray


@dataclass
class RobotModel:
    """A kinematic tree with its collision geometry; ``q`` drives ``joint_names`` in order."""

    root: str
    joints: list[Joint]  # parents before children
    joint_names: list[str]  # the actuated (revolute/continuous) joints, in q order
    geometries: list[Geometry]
    parent_of: dict[str, str]
    disabled_pairs: set[frozenset[str]] = field(default_factory=set)

    def link_poses(self, q: FloatArray, world_from_root: FloatArray | None = None) -> dict[str, FloatArray]:
        """``world_from_link`` (M, 4, 4) for every link, for q of shape (M, n_joints)."""
        q = np.atleast_2d(np.asarray(q, float))
        m = q.shape[0]
        root = np.eye(4) if world_from_root is None else np.asarray(world_from_root, float)
        poses = {self.root: np.broadcast_to(root, (m, 4, 4))}
        index = {n: i for i, n in enumerate(self.joint_names)}
        for j in self.joints:
            t = poses[j.parent] @ j.parent_from_joint
            if j.name in index:
                t = t @ axis_rotations(j.axis, q[:, index[j.name]])
            poses[j.child] = t
        return poses


def axis_rotations(axis: FloatArray, angles: FloatArray) -> FloatArray:
    """(M, 4, 4) rotations by `angles` (rad) about the unit `axis` (Rodrigues)."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    out = np.zeros((len(angles), 4, 4))
    out[:, :3, :3] = np.eye(3) + s * kx + (1 - c) * (kx @ kx)
    out[:, 3, 3] = 1.0
    return out


def _mesh_path(urdf_dir: Path, filename: str) -> Path:
    """``package://x/y`` and plain ``x/y`` both resolve against the URDF's folder (this robot's layout)."""
    rel = filename[len("package://"):] if filename.startswith("package://") else filename
    path = urdf_dir / rel
    if not path.is_file():
        raise FileNotFoundError(f"mesh {filename!r} not found at {path}")
    return path


def load_robot(urdf_path: Path, srdf_path: Path | None = None) -> RobotModel:
    """Reads the tree, every link's collision elements (meshes loaded), and the SRDF's disabled pairs."""
    urdf_path = Path(urdf_path)
    tree = ET.parse(urdf_path).getroot()
    joints: dict[str, Joint] = {}
    for el in tree.findall("joint"):
        axis_el = el.find("axis")
        axis = np.array((axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split(), float)
        parent, child = el.find("parent"), el.find("child")
        assert parent is not None and child is not None, f"joint {el.get('name')} lacks parent/child"
        joints[child.get("link", "")] = Joint(el.get("name", ""), el.get("type", ""), parent.get("link", ""),
                                             child.get("link", ""), pose_from_origin(el.find("origin")), axis)
    links = [link.get("name", "") for link in tree.findall("link")]
    roots = [n for n in links if n not in joints]
    if len(roots) != 1:
        raise ValueError(f"{urdf_path}: expected one root link, found {roots}")
    ordered: list[Joint] = []
    frontier = [roots[0]]
    while frontier:
        parent_link = frontier.pop(0)
        for j in joints.values():
            if j.parent == parent_link:
                ordered.append(j)
                frontier.append(j.child)
    actuated = [el.get("name", "") for el in tree.findall("joint") if el.get("type") in ("revolute", "continuous")]
    geoms: list[Geometry] = []
    for link in tree.findall("link"):
        for col in link.findall("collision"):
            g = col.find("geometry")
            if g is None or len(g) == 0:
                continue
            shape = g[0]
            pose = pose_from_origin(col.find("origin"))
            name = link.get("name", "")
            if shape.tag == "mesh":
                path = _mesh_path(urdf_path.parent, shape.get("filename", ""))
                verts, tris = read_binary_stl(path)
                scale = np.array(shape.get("scale", "1 1 1").split(), float)
                geoms.append(Geometry(name, "mesh", pose, verts * scale, tris))
            elif shape.tag == "box":
                geoms.append(Geometry(name, "box", pose, size=tuple(float(v) for v in shape.get("size", "").split())))
            elif shape.tag == "cylinder":
                geoms.append(Geometry(name, "cylinder", pose,
                                      size=(float(shape.get("radius", "0")), float(shape.get("length", "0")))))
            elif shape.tag == "sphere":
                geoms.append(Geometry(name, "sphere", pose, size=(float(shape.get("radius", "0")),)))
            else:
                raise ValueError(f"{urdf_path}: link {name}: unsupported collision geometry <{shape.tag}>")
    model = RobotModel(roots[0], ordered, actuated, geoms, {j.child: j.parent for j in ordered})
    if srdf_path is not None:
        for d in ET.parse(srdf_path).getroot().findall("disable_collisions"):
            model.disabled_pairs.add(frozenset((d.get("link1", ""), d.get("link2", ""))))
    return model
