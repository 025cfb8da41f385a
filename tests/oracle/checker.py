"""Mesh-exact path checking: coal (FCL's successor) distances on the robot's collision meshes.

How one path is judged, and why it is fast enough for thousands of paths:

1. the joint polyline is densified so no joint moves more than ``resolution_rad`` between states;
2. forward kinematics for all states at once (numpy, ``urdf.RobotModel.link_poses``);
3. for every (state, pair) a lower bound on the distance: the pair's boxes (each geometry's box in
   its own frame, expressed in the other's frame) — exact-enough, vectorised, conservative;
4. exact coal distances in increasing order of that bound until the bound exceeds the best distance
   found: the result is the true minimum over all states and pairs, usually after a few calls;
5. if that minimum is not positive, the first colliding state along the path (coal ``collide``).

Pairs: every robot geometry against every obstacle (less the scene's allowed-collision matrix, read
as MoveIt reads it: entries, then default entries), and every pair of robot links that can move
relative to each other, less the SRDF's disable_collisions and the scene matrix's link-link entries.
Objects attached to a link (``robot_state.attached_collision_objects``) are robot bodies too: checked
against obstacles and against every link but their own, their touch links and their link's rigid body.
Meshes are triangle soups (as in MoveIt/FCL): an obstacle wholly inside a closed link mesh, touching
no triangle, is not seen — the links here are far larger than any gap this matters for.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np

from .scene import Attached, Primitive, attached_from_moveit, load_scene_spec, primitives_from_moveit
from .urdf import Geometry, RobotModel, load_robot

FloatArray = np.ndarray



def robot_dir() -> Path:
    """The UR5 + Robotiq 2F-85 of issue 11 (root link ``offset_link`` = world): ``$ARMPLAN_SHARED``,
    else the copy the package ships (``python/armplan/robots/data/ur5_robotiq``, the same files as
    ``shared/robots/ur5_robotiq``; read as files, no armplan code), else the nearest ``shared/``
    beside the repository or one of its parents."""
    import os

    env = os.environ.get("ARMPLAN_SHARED")
    repo = Path(__file__).resolve().parents[2]
    candidates = [Path(env) / "robots" / "ur5_robotiq"] if env else []
    candidates.append(repo / "python" / "armplan" / "robots" / "data" / "ur5_robotiq")
    candidates += [parent / "shared" / "robots" / "ur5_robotiq" for parent in Path(__file__).resolve().parents[2:]]
    for c in candidates:
        if (c / "ur5_robotiq.urdf").is_file() and (c / "ur5_robotiq.srdf").is_file():
            return c
    raise FileNotFoundError(f"ur5_robotiq not found in any of {[str(c) for c in candidates]}")


@dataclass(frozen=True)
class Collision:
    """The first colliding state of a path."""

    state_index: int  # in the densified path
    q: FloatArray  # (6,) rad
    pair: tuple[str, str]  # (robot link, obstacle id or second link)
    distance_m: float  # coal's signed distance there (<= 0)


@dataclass(frozen=True)
class CheckReport:
    """The verdict on one path: ``ok`` when no state collides, all are within the joint limits and no
    obstacle is nearer than the clearance asked for."""

    ok: bool
    min_distance_m: float  # smallest distance over all states and pairs (negative: penetration) ...
    min_distance_exact: bool  # ... exact when below MeshChecker.exact_below_m, else a lower bound
    closest_pair: tuple[str, str]
    closest_q: FloatArray
    first_collision: Collision | None
    limit_violation: str | None
    n_states: int
    resolution_rad: float
    exact_queries: int  # coal calls made (cost figure)
    obstacle_min_distance_m: float  # smallest robot-obstacle distance (self pairs left out) ...
    obstacle_min_exact: bool  # ... exact when below max(exact_below_m, obstacle_clearance_m + 5 mm)
    obstacle_closest_pair: tuple[str, str]
    obstacle_clearance_m: float  # what obstacle distances were judged against (0: contact only)

    def __bool__(self) -> bool:
        return self.ok


def densify(q_path: FloatArray, resolution_rad: float) -> FloatArray:
    """The polyline resampled so no joint moves more than ``resolution_rad`` between states."""
    q = np.atleast_2d(np.asarray(q_path, float))
    if len(q) < 2:
        return q.copy()
    steps = np.maximum(1, np.ceil(np.max(np.abs(np.diff(q, axis=0)), axis=1) / resolution_rad)).astype(int)
    parts = [q[:1]]
    for a, b, n in zip(q[:-1], q[1:], steps):
        parts.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.vstack(parts)


def _coal_transform(pose: FloatArray) -> Any:
    return coal.Transform3s(np.ascontiguousarray(pose[:3, :3]), np.ascontiguousarray(pose[:3, 3]))


def _mesh_bvh(vertices: FloatArray, triangles: np.ndarray) -> Any:
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(len(triangles), len(vertices))
    bvh.addVertices(np.ascontiguousarray(vertices))
    bvh.addTriangles(np.ascontiguousarray(triangles, dtype=np.int64))
    bvh.endModel()
    return bvh


def _shape(kind: str, size: tuple[float, ...]) -> tuple[Any, FloatArray, FloatArray]:
    """A coal primitive with its local box (centre, half extents). Cylinder sizes are (radius, length)."""
    if kind == "box":
        return coal.Box(*size), np.zeros(3), np.asarray(size, float) / 2
    if kind == "sphere":
        return coal.Sphere(size[0]), np.zeros(3), np.full(3, size[0])
    if kind == "cylinder":
        r, length = size
        return coal.Cylinder(r, length), np.zeros(3), np.array([r, r, length / 2])
    raise ValueError(f"unsupported shape {kind!r}")


@dataclass
class _Body:
    """One collision geometry placed on a link: coal object, its local box, its pose on the link."""

    name: str  # link name, or obstacle id
    obj: Any
    box_center: FloatArray  # in the geometry frame
    box_half: FloatArray
    link_from_geometry: FloatArray
    hull: Any = None  # convex hull (meshes) or the primitive itself: a cheap lower bound
    link: str = ""  # the link it rides on when that is not `name` (an attached object)

    @property
    def on_link(self) -> str:
        return self.link or self.name


def _convex_hull(vertices: FloatArray) -> Any:
    points = coal.StdVec_Vec3s()
    for p in np.asarray(vertices, float):
        points.append(p)
    return coal.Convex.convexHull(points, False, "")


def _robot_body(g: Geometry) -> _Body:
    if g.kind == "mesh":
        assert g.vertices is not None and g.triangles is not None
        lo, hi = g.vertices.min(axis=0), g.vertices.max(axis=0)
        return _Body(g.link, _mesh_bvh(g.vertices, g.triangles), (lo + hi) / 2, (hi - lo) / 2, g.link_from_geometry,
                     _convex_hull(g.vertices))
    obj, c, h = _shape(g.kind, g.size)  # URDF cylinder: (radius, length), as coal's
    return _Body(g.link, obj, c, h, g.link_from_geometry, obj)


def _box_gap(a_from_b: FloatArray, center_a: FloatArray, half_a: FloatArray,
             center_b: FloatArray, half_b: FloatArray) -> FloatArray:
    """Lower bound on the distance between box a (in frame a) and box b (in frame b), for (M, 4, 4) poses.

    Box b is bounded in frame a by the axis-aligned box of its rotated extents; the gap between two
    axis-aligned boxes is a lower bound on the distance of anything inside them.
    """
    rot = a_from_b[:, :3, :3]
    c = rot @ center_b + a_from_b[:, :3, 3]
    h = np.abs(rot) @ half_b
    gap = np.maximum(np.abs(c - center_a) - half_a - h, 0.0)
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def _inverse(poses: FloatArray) -> FloatArray:
    out = np.zeros_like(poses)
    rt = np.swapaxes(poses[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, poses[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


class MeshChecker:
    """The robot's meshes, loaded once; ``check_path`` judges any path in any scene."""

    def __init__(self, urdf_path: Path, srdf_path: Path | None = None, exact_below_m: float = 0.01) -> None:
        #: distances below this are computed exactly; above it the report gives a lower bound (cost)
        self.exact_below_m = exact_below_m
        self.model: RobotModel = load_robot(urdf_path, srdf_path)
        self.bodies = [_robot_body(g) for g in self.model.geometries]
        limits = {}
        for el in ET.parse(urdf_path).getroot().findall("joint"):
            lim = el.find("limit")
            if el.get("type") == "revolute" and lim is not None:
                limits[el.get("name", "")] = (float(lim.get("lower", "-inf")), float(lim.get("upper", "inf")))
        self.joint_limits = np.array([limits.get(n, (-np.inf, np.inf)) for n in self.model.joint_names])
        moving = self._moving_body_of_links()
        self.self_pairs: list[tuple[int, int]] = []
        for i, a in enumerate(self.bodies):
            for j in range(i + 1, len(self.bodies)):
                b = self.bodies[j]
                if a.name == b.name or moving[a.name] == moving[b.name]:
                    continue  # rigidly attached: their distance never changes
                if frozenset((a.name, b.name)) in self.model.disabled_pairs:
                    continue
                self.self_pairs.append((i, j))

    def _moving_body_of_links(self) -> dict[str, str]:
        """For each link, the actuated joint that last moves it (root: ""): equal values = one rigid body."""
        out = {self.model.root: ""}
        actuated = set(self.model.joint_names)
        for j in self.model.joints:
            out[j.child] = j.name if j.name in actuated else out[j.parent]
        return out

    @property
    def self_pair_names(self) -> list[tuple[str, str]]:
        return sorted({(self.bodies[i].name, self.bodies[j].name) for i, j in self.self_pairs})

    def body_poses(self, q: FloatArray, bodies: list[_Body] | None = None) -> FloatArray:
        """(B, M, 4, 4) ``world_from_geometry`` of every robot geometry (or of `bodies`) for q (M, 6)."""
        links = self.model.link_poses(q)
        return np.stack([links[b.on_link] @ b.link_from_geometry for b in (self.bodies if bodies is None else bodies)])

    def _with_attached(self, attached: list[Attached]) -> tuple[list[_Body], list[tuple[int, int]]]:
        """The robot's bodies plus the attached objects' primitives, and the self pairs to check: an
        object against every body but its link's, its touch links' and those on the same rigid body."""
        bodies, pairs = list(self.bodies), list(self.self_pairs)
        moving = self._moving_body_of_links()
        for a in attached:
            if a.link not in moving:
                raise ValueError(f"attached object {a.object_id!r}: unknown link {a.link!r}")
            for p in a.primitives:
                ob = self._obstacle_body(p)
                k = len(bodies)
                for i, b in enumerate(bodies):
                    if b.on_link in (a.link, *a.touch_links) or moving[b.on_link] == moving[a.link]:
                        continue
                    pairs.append((i, k))
                bodies.append(_Body(a.object_id, ob.obj, ob.box_center, ob.box_half, p.world_from_shape, ob.hull,
                                    a.link))
        return bodies, pairs

    def check_path(self, q_path: Any, scene_spec: Any, resolution_rad: float = 0.001,
                   obstacle_clearance_m: float = 0.0) -> CheckReport:
        """Judge a joint path (N, 6) against a MoveIt PlanningScene (mapping or YAML path).

        States are densified to at most ``resolution_rad`` per joint between neighbours (so the
        report covers the motion, not just the given waypoints), self-collision included. A path is
        ``ok`` when no state is in contact (obstacle or self pair), none is outside the joint limits
        and no robot body comes closer than ``obstacle_clearance_m`` to an obstacle (self pairs are
        judged on contact only).
        """
        if not resolution_rad > 0:
            raise ValueError(f"resolution_rad must be positive, got {resolution_rad!r}")
        if not obstacle_clearance_m >= 0:
            raise ValueError(f"obstacle_clearance_m must be >= 0, got {obstacle_clearance_m!r}")
        q_arr = np.atleast_2d(np.asarray(q_path, float))
        if q_arr.ndim != 2 or q_arr.shape[1] != len(self.model.joint_names) or not np.all(np.isfinite(q_arr)):
            raise ValueError(f"q_path must be a finite (N, {len(self.model.joint_names)}) array, got {q_arr.shape}")
        spec = load_scene_spec(scene_spec)  # a YAML path is read and parsed once
        primitives, allowed = primitives_from_moveit(spec)
        bodies, self_pairs = self._with_attached(attached_from_moveit(spec))
        # the scene's ACM adds link-link pairs to the SRDF's, as MoveIt merges them
        self_pairs = [(i, j) for i, j in self_pairs if frozenset((bodies[i].name, bodies[j].name)) not in allowed]
        q = densify(q_arr, resolution_rad)
        limit = None
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        bad = np.argwhere((q < lo - 1e-9) | (q > hi + 1e-9))
        if len(bad):
            s, j = bad[0]
            limit = f"state {s}: {self.model.joint_names[j]} = {q[s, j]:.6f} outside [{lo[j]:.6f}, {hi[j]:.6f}]"
        poses = self.body_poses(q, bodies)  # (B, M, 4, 4)
        obstacles = [self._obstacle_body(p) for p in primitives]
        world_from_obstacle = [p.world_from_shape for p in primitives]

        # (pair key, lower bounds over states)
        keys: list[tuple[str, int, int]] = []
        bounds: list[FloatArray] = []
        for oi, (ob, w_o) in enumerate(zip(obstacles, world_from_obstacle)):
            o_from_w = _inverse(w_o[None])[0]
            for bi, body in enumerate(bodies):
                if frozenset((body.name, ob.name)) in allowed:
                    continue
                keys.append(("obstacle", bi, oi))
                bounds.append(_box_gap(o_from_w @ poses[bi], ob.box_center, ob.box_half, body.box_center, body.box_half))
        inverse = _inverse(poses)
        for i, j in self_pairs:
            keys.append(("self", i, j))
            bounds.append(_box_gap(inverse[i] @ poses[j], bodies[i].box_center, bodies[i].box_half,
                                   bodies[j].box_center, bodies[j].box_half))
        if not keys:
            return CheckReport(limit is None, np.inf, True, ("", ""), q[0], None, limit, len(q), resolution_rad, 0,
                               np.inf, True, ("", ""), obstacle_clearance_m)
        lb = np.stack(bounds)  # (P, M)

        queries = 0

        def pair_objects(key: tuple[str, int, int], s: int, hulls: bool = False) -> tuple[Any, Any, Any, Any, tuple[str, str]]:
            """The pair's coal objects at state s: the meshes, or (hulls=True) their convex hulls,
            whose distance is a lower bound on the meshes' (a hull contains its mesh)."""
            kind, a, b = key
            body = bodies[a]
            o1 = body.hull if hulls else body.obj
            if kind == "obstacle":
                return (o1, _coal_transform(poses[a, s]), obstacles[b].obj, _coal_transform(world_from_obstacle[b]),
                        (body.name, obstacles[b].name))
            other = bodies[b]
            o2 = other.hull if hulls else other.obj
            return (o1, _coal_transform(poses[a, s]), o2, _coal_transform(poses[b, s]), (body.name, other.name))

        memo: dict[tuple[int, int, bool], tuple[float, tuple[str, str]]] = {}

        def coal_distance(p: int, s: int, hulls: bool = False) -> tuple[float, tuple[str, str]]:
            """coal's distance of pair ``p`` at state ``s`` (meshes, or their hulls), computed once."""
            nonlocal queries
            if (p, s, hulls) not in memo:
                queries += 1
                o1, t1, o2, t2, names = pair_objects(keys[p], s, hulls)
                memo[p, s, hulls] = float(coal.distance(o1, t1, o2, t2, coal.DistanceRequest(),
                                                        coal.DistanceResult())), names
            return memo[p, s, hulls]

        def smallest(rows: np.ndarray, exact_below_m: float) -> tuple[float, bool, tuple[str, str], int]:
            """The least distance over the pairs ``rows`` of ``keys`` and every state: exact
            distances in increasing order of their bound, until the bound passes the best distance
            found or ``exact_below_m``; exact when below that, else a lower bound.
            Returns (distance, exact, pair names, state)."""
            if len(rows) == 0:
                return np.inf, True, ("", ""), 0
            sub = lb[rows]
            best, best_pair, best_state = np.inf, ("", ""), 0
            unresolved = np.inf  # smallest lower bound of a pair not computed exactly, and where
            unresolved_at: tuple[tuple[str, int, int], int] = (keys[int(rows[0])], 0)
            for f in np.argsort(sub, axis=None, kind="stable"):
                r, s = (int(v) for v in np.unravel_index(f, sub.shape))
                p = int(rows[r])
                bound = float(sub[r, s])
                if bound >= best:
                    break
                if bound >= exact_below_m:
                    if bound < unresolved:
                        unresolved, unresolved_at = bound, (keys[p], s)
                    break
                hull_d, _ = coal_distance(p, s, hulls=True)
                if hull_d >= best:
                    continue
                if hull_d >= exact_below_m:
                    if hull_d < unresolved:
                        unresolved, unresolved_at = hull_d, (keys[p], s)
                    continue
                d, names = coal_distance(p, s)
                if d < best:
                    best, best_pair, best_state = d, names, s
            if best <= unresolved:
                return best, True, best_pair, best_state
            (kind, a, b), s = unresolved_at
            return unresolved, False, (bodies[a].name, obstacles[b].name if kind == "obstacle" else bodies[b].name), s

        best, exact, best_pair, best_state = smallest(np.arange(len(keys)), self.exact_below_m)
        # obstacle pairs alone, exact at least up to the clearance they are judged against
        obstacle_rows = np.array([i for i, k in enumerate(keys) if k[0] == "obstacle"], dtype=int)
        obstacle_best, obstacle_exact, obstacle_pair, _ = smallest(
            obstacle_rows, max(self.exact_below_m, obstacle_clearance_m + 0.005))
        first = None
        if best <= 0.0:
            creq = coal.CollisionRequest()
            touching = np.argwhere(lb.T <= 0.0)  # (state, pair) rows, in state order
            for s, p in touching:
                o1, t1, o2, t2, names = pair_objects(keys[int(p)], int(s))
                queries += 1
                if coal.collide(o1, t1, o2, t2, creq, coal.CollisionResult()):
                    d, _ = coal_distance(int(p), int(s))
                    first = Collision(int(s), q[int(s)].copy(), names, min(d, 0.0))
                    break
            if first is None:  # coal's distance said contact but collide did not: report it as contact
                first = Collision(best_state, q[best_state].copy(), best_pair, best)
        below_clearance = obstacle_clearance_m > 0 and obstacle_best < obstacle_clearance_m
        return CheckReport(first is None and limit is None and not below_clearance, best, exact, best_pair,
                           q[best_state].copy(), first, limit, len(q), resolution_rad, queries,
                           obstacle_best, obstacle_exact, obstacle_pair, obstacle_clearance_m)

    @staticmethod
    def _obstacle_body(p: Primitive) -> _Body:
        size = p.size if p.kind != "cylinder" else (p.size[1], p.size[0])  # MoveIt: (height, radius)
        obj, c, h = _shape(p.kind, size)
        return _Body(p.object_id, obj, c, h, np.eye(4), obj)

    def check_state(self, q: Any, scene_spec: Any, obstacle_clearance_m: float = 0.0) -> CheckReport:
        """One configuration (6,): a path of one state."""
        return self.check_path(np.asarray(q, float).reshape(1, -1), scene_spec,
                               obstacle_clearance_m=obstacle_clearance_m)


@functools.lru_cache(maxsize=1)
def default_checker() -> MeshChecker:
    """The UR5 + Robotiq checker (meshes loaded once per process)."""
    d = robot_dir()
    return MeshChecker(d / "ur5_robotiq.urdf", d / "ur5_robotiq.srdf")


def check_path(q_path: Any, scene_spec: Any, resolution_rad: float = 0.001, obstacle_clearance_m: float = 0.0) -> CheckReport:
    """Judge a UR5 + Robotiq joint path (N, 6) in a MoveIt PlanningScene at ``resolution_rad``."""
    return default_checker().check_path(q_path, scene_spec, resolution_rad, obstacle_clearance_m)
