"""Obstacles and scenes.

Every obstacle is a convex polyhedron, built by the Rust core (the one owner of shape
construction). Boxes are exact; cylinders, cones and spheres become *conservative* polyhedra
(they contain the true shape), so a plan that clears the polyhedron clears the shape; a
half-space (a floor, a MoveIt plane) is clipped to a cube of ±``HALF_SPACE_CLIP_HALF_EXTENT_M``
around the world origin. A :class:`Scene` inflates every obstacle by ``inflation`` (each face
plane moved out, the paper's "expansion") for the searches, and keeps the raw shapes for
distances.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from os import PathLike
from typing import Any, Callable, Iterable, Sequence, Union

import numpy as np

from .. import _core
from .._validate import _show, FloatArray, as_array, as_point, as_points, as_positive
from ..errors import ArmplanError, GeometryError, InvalidInputError
from .transforms import rotation_from_rpy

__all__ = ["AllowedCollisionMatrix", "Box", "Cone", "ConvexPolyhedron", "Cylinder", "HalfSpace", "Sphere", "Obstacle", "Scene", "convex_decomposition"]

#: Side facets of the prism (cylinder) or pyramid (cone) that stands in for a round shape.
CYLINDER_FACETS: int = _core.ROUND_FACETS
#: Subdivisions of the icosphere that stands in for a sphere (1 → 80 faces).
SPHERE_SUBDIVISIONS: int = _core.SPHERE_SUBDIVISIONS
#: Half the edge (m) of the cube around the world origin that a half-space is clipped to.
HALF_SPACE_CLIP_HALF_EXTENT_M: float = _core.HALF_SPACE_CLIP_HALF_EXTENT_M


def _freeze(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _tuple(arr: FloatArray) -> tuple[Any, ...]:
    return tuple(map(tuple, arr)) if arr.ndim == 2 else tuple(float(v) for v in arr)


def _pose(center: Sequence[float], rpy: Sequence[float]) -> FloatArray:
    t = np.eye(4)
    t[:3, :3] = rotation_from_rpy(rpy)
    t[:3, 3] = center
    return t


def _built(obj: Any, what: str, build: Callable[[], Any]) -> None:
    """Stores the core's face planes of `obj`, naming the shape in a core error."""
    try:
        planes = np.asarray(build())
    except ArmplanError as exc:
        raise type(exc)(f"{what}: {exc}") from None
    planes.setflags(write=False)
    _freeze(obj, "_planes", planes)


class _Shape:
    """The face planes, shared by every obstacle kind."""

    def half_spaces(self) -> FloatArray:
        """(F, 4) rows [nx, ny, nz, d], unit normals: the shape is {x : n · x ≤ d} for every row."""
        return np.array(self._planes)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class Box(_Shape):
    """An oriented box: `center` (3,), full edge lengths `size` (3,) along its own axes, and
    `rpy` (3,) in radians (extrinsic x-y-z), lengths in the scene's unit."""

    center: Sequence[float]
    size: Sequence[float]
    rpy: Sequence[float] = (0.0, 0.0, 0.0)
    name: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "center", _tuple(as_point("Box.center", self.center)))
        size = as_array("Box.size", self.size, (3,))
        if np.any(size <= 0):
            raise GeometryError(f"Box.size must be > 0 along every axis, got {size.tolist()}")
        _freeze(self, "size", _tuple(size))
        _freeze(self, "rpy", _tuple(as_array("Box.rpy", self.rpy, (3,))))
        _built(self, f"Box(center={list(self.center)}, size={list(self.size)})",
               lambda: _core.box_half_spaces(_pose(self.center, self.rpy), np.asarray(self.size)))


@dataclass(frozen=True)
class ConvexPolyhedron(_Shape):
    """The convex hull of `vertices` (N, 3): N ≥ 4 points, not all on one plane. Thin sets
    (a tilted plate) keep their thickness: the core hulls them along their principal axes."""

    vertices: Any
    name: str = ""

    def __post_init__(self) -> None:
        pts = as_points("ConvexPolyhedron.vertices", self.vertices)
        if len(pts) < 4:
            raise GeometryError(f"ConvexPolyhedron.vertices needs at least 4 points, got {len(pts)}")
        _freeze(self, "vertices", _tuple(pts))
        try:
            planes = np.asarray(_core.hull_half_spaces(pts))
        except GeometryError as exc:
            raise GeometryError(
                f"ConvexPolyhedron.vertices span no volume (flat, collinear or coincident) or are too thin for a"
                f" stable hull, got {_show(pts)} ({exc})"
            ) from None
        planes.setflags(write=False)
        _freeze(self, "_planes", planes)


def _check_facets(kind: str, facets: Any) -> None:
    if isinstance(facets, bool) or not isinstance(facets, (int, np.integer)) or not 3 <= facets <= 256:
        raise InvalidInputError(f"{kind}.facets must be an integer in [3, 256], got {facets!r}")


@dataclass(frozen=True)
class Cylinder(_Shape):
    """A cylinder of `radius` and `height` along its local z axis, centred at `center`, as a
    circumscribed prism of `facets` sides (conservative: it contains the cylinder)."""

    center: Sequence[float]
    radius: float
    height: float
    rpy: Sequence[float] = (0.0, 0.0, 0.0)
    facets: int = CYLINDER_FACETS
    name: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "center", _tuple(as_point("Cylinder.center", self.center)))
        _freeze(self, "radius", as_positive("Cylinder.radius", self.radius))
        _freeze(self, "height", as_positive("Cylinder.height", self.height))
        _freeze(self, "rpy", _tuple(as_array("Cylinder.rpy", self.rpy, (3,))))
        _check_facets("Cylinder", self.facets)
        _built(self, "Cylinder", lambda: _core.cylinder_half_spaces(
            _pose(self.center, self.rpy), self.radius, self.height, int(self.facets)))


@dataclass(frozen=True)
class Cone(_Shape):
    """A cone of base `radius` and `height` along its local z axis, centred at `center` as
    MoveIt defines it (tip at +height/2, base at −height/2), as the circumscribed pyramid of
    `facets` sides (conservative)."""

    center: Sequence[float]
    radius: float
    height: float
    rpy: Sequence[float] = (0.0, 0.0, 0.0)
    facets: int = CYLINDER_FACETS
    name: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "center", _tuple(as_point("Cone.center", self.center)))
        _freeze(self, "radius", as_positive("Cone.radius", self.radius))
        _freeze(self, "height", as_positive("Cone.height", self.height))
        _freeze(self, "rpy", _tuple(as_array("Cone.rpy", self.rpy, (3,))))
        _check_facets("Cone", self.facets)
        _built(self, "Cone", lambda: _core.cone_half_spaces(
            _pose(self.center, self.rpy), self.radius, self.height, int(self.facets)))


@dataclass(frozen=True)
class Sphere(_Shape):
    """A sphere, as a circumscribed icosphere (80 faces; conservative)."""

    center: Sequence[float]
    radius: float
    name: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "center", _tuple(as_point("Sphere.center", self.center)))
        _freeze(self, "radius", as_positive("Sphere.radius", self.radius))
        _built(self, "Sphere", lambda: _core.sphere_half_spaces(np.asarray(self.center), self.radius))


@dataclass(frozen=True)
class HalfSpace(_Shape):
    """The solid half-space {x : normal · x < offset} (a floor: ``normal=(0, 0, 1), offset=0``),
    clipped to the cube |x_k| ≤ `clip_half_extent_m` around the world origin so that it stays
    a bounded polyhedron. Nothing of it beyond that cube is an obstacle."""

    normal: Sequence[float]
    offset: float
    clip_half_extent_m: float = HALF_SPACE_CLIP_HALF_EXTENT_M
    name: str = ""

    def __post_init__(self) -> None:
        normal = as_array("HalfSpace.normal", self.normal, (3,))
        if np.linalg.norm(normal) < 1e-12:
            raise GeometryError(f"HalfSpace.normal must be non-zero, got {normal.tolist()}")
        _freeze(self, "normal", _tuple(normal))
        _freeze(self, "offset", float(as_array("HalfSpace.offset", self.offset, ())))
        _freeze(self, "clip_half_extent_m", as_positive("HalfSpace.clip_half_extent_m", self.clip_half_extent_m))
        _built(self, "HalfSpace", lambda: _core.half_space_half_spaces(normal, self.offset, self.clip_half_extent_m))


Obstacle = Union[Box, ConvexPolyhedron, Cylinder, Cone, Sphere, HalfSpace]
_OBSTACLE_TYPES = (Box, ConvexPolyhedron, Cylinder, Cone, Sphere, HalfSpace)


def convex_decomposition(vertices: Any, triangles: Any, *, resolution: int = _core.VHACD_RESOLUTION,
                         name: str = "") -> list[ConvexPolyhedron]:
    """Convex pieces of a (non-convex) triangle mesh, by parry's VHACD.

    Parameters
    ----------
    vertices : (V, 3) array_like
        Mesh vertices, in the scene's frame and unit.
    triangles : (T, 3) array_like of int
        Vertex indices of each triangle.
    resolution : int
        Voxels along the mesh's longest axis (2 to 256): finer keeps more concavity.

    Returns
    -------
    list of ConvexPolyhedron
        Pieces whose union approximates the mesh; each is the hull of the mesh's triangles
        clipped to one voxel part.
    """
    pts = as_points("vertices", vertices)
    tris = np.asarray(triangles)
    if tris.ndim != 2 or tris.shape[1:] != (3,) or not np.issubdtype(tris.dtype, np.integer):
        raise InvalidInputError(f"triangles must be an integer array of shape (T, 3), got {_show(triangles)}")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)):
        raise InvalidInputError(f"resolution must be an integer, got {resolution!r}")
    pieces = _core.convex_decomposition_vertices(pts, np.ascontiguousarray(tris, dtype=np.int64), int(resolution))
    return [ConvexPolyhedron(vertices=np.asarray(p), name=name) for p in pieces]


@dataclass(frozen=True)
class AllowedCollisionMatrix:
    """Contacts never checked, by name (``moveit_msgs/AllowedCollisionMatrix``): names are robot
    links (attached objects by their id) or a scene's objects (an obstacle's ``name``).

    ``entry_values[i][j]`` True allows the pair (``entry_names[i]``, ``entry_names[j]``); as
    MoveIt reads the message, the upper triangle (``j > i``) sets each pair. A pair with no entry
    takes the default (``default_entry_values[k]`` of ``default_entry_names[k]``) of the name
    that has one; when both have one, it is allowed only if both allow it. A :class:`Scene`
    carrying a matrix leaves the link–object contacts it allows unchecked by every stage of a
    plan, and its link–link entries add to the robot's own matrix for that plan; the core
    decides (:meth:`is_allowed` asks it).
    """

    entry_names: tuple[str, ...] = ()
    entry_values: tuple[tuple[bool, ...], ...] = ()
    default_entry_names: tuple[str, ...] = ()
    default_entry_values: tuple[bool, ...] = ()

    def __post_init__(self) -> None:
        _freeze(self, "entry_names", tuple(str(n) for n in self.entry_names))
        _freeze(self, "entry_values", tuple(tuple(bool(v) for v in row) for row in self.entry_values))
        _freeze(self, "default_entry_names", tuple(str(n) for n in self.default_entry_names))
        _freeze(self, "default_entry_values", tuple(bool(v) for v in self.default_entry_values))
        _core.acm_allows(self.message(), "", "")  # the core refuses a matrix that is not square

    def message(self) -> tuple[list[str], list[list[bool]], list[str], list[bool]]:
        """The four fields as the core takes them."""
        return (list(self.entry_names), [list(r) for r in self.entry_values], list(self.default_entry_names),
                list(self.default_entry_values))

    def __bool__(self) -> bool:
        return any(any(r) for r in self.entry_values) or any(self.default_entry_values)

    def allowed_pairs(self) -> frozenset[tuple[str, str]]:
        """Every pair an explicit entry allows, once, as (a, b) with a < b."""
        out = set()
        for i, a in enumerate(self.entry_names):
            for j in range(i + 1, len(self.entry_names)):
                b = self.entry_names[j]
                if self.entry_values[i][j]:
                    out.add((min(a, b), max(a, b)))
        return frozenset(out)

    def is_allowed(self, a: str, b: str) -> bool:
        """True when contact between `a` and `b` is never checked (entries, then defaults)."""
        return bool(_core.acm_allows(self.message(), str(a), str(b)))


class Scene:
    """An immutable set of convex obstacles, inflated by `inflation` for the searches.

    Parameters
    ----------
    obstacles
        Boxes, polyhedra, cylinders, cones, spheres and half-spaces, in one length unit (metres for arm scenes).
    inflation
        Margin (≥ 0, same unit) every face plane is moved out by: the tool radius plus a
        clearance for arm planning, the paper's 0.5 for its grid scenes.
    allowed_collision_matrix
        Robot links allowed to touch objects (by the obstacles' ``name``: a base resting on its
        pedestal), and link pairs added to the robot's own matrix; what a MoveIt scene's
        ``allowed_collision_matrix`` says. Plans in this scene measure none of those contacts
        (``result.stats.allowed_contacts`` lists them); a name that allows something but is
        neither a link of the robot nor an object here makes ``plan`` raise.
    """

    def __init__(self, obstacles: Iterable[Obstacle] = (), *, inflation: float = 0.0,
                 allowed_collision_matrix: AllowedCollisionMatrix | None = None) -> None:
        self._obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self._inflation = as_positive("inflation", inflation, allow_zero=True)
        acm = AllowedCollisionMatrix() if allowed_collision_matrix is None else allowed_collision_matrix
        if not isinstance(acm, AllowedCollisionMatrix):
            raise InvalidInputError(
                f"allowed_collision_matrix must be an AllowedCollisionMatrix, got {type(acm).__name__}")
        self._acm = acm
        half_spaces = []
        for i, ob in enumerate(self._obstacles):
            if not isinstance(ob, _OBSTACLE_TYPES):
                raise InvalidInputError(
                    f"obstacles[{i}] must be a Box, ConvexPolyhedron, Cylinder, Cone, Sphere or HalfSpace, got {type(ob).__name__}")
            try:
                half_spaces.append(ob.half_spaces())
            except InvalidInputError as exc:
                raise type(exc)(f"obstacles[{i}]: {exc}") from None
        names = [ob.name for ob in self._obstacles]
        self._core = _core.Scene(half_spaces, self._inflation, names, acm.message() if acm else None)

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_file(cls, path: str | PathLike[str], *, mesh: str = "hull") -> "Scene":
        """Loads a scene file (.yaml/.yml/.json, armplan schema or MoveIt planning scene).

        `mesh` is how MoveIt mesh shapes become obstacles: "hull" (their convex hull) or
        "decompose" (convex pieces by VHACD). For a MoveIt file's start state, ACM and attached
        objects use :func:`armplan.io.read_planning_scene`.
        """
        from ..io.scene_file import load_scene_file

        return load_scene_file(path, mesh=mesh).scene

    # ----------------------------------------------------------------- properties
    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        return self._obstacles

    @property
    def inflation(self) -> float:
        return self._inflation

    @property
    def allowed_collision_matrix(self) -> AllowedCollisionMatrix:
        return self._acm

    def allowed_contacts(self, robot: Any) -> list[tuple[str, str]]:
        """``(link, object)`` and ``(link, link)`` name pairs the allowed-collision matrix allows
        for `robot`: the contacts a plan of it here does not measure (resolved by the core).

        Raises
        ------
        InvalidInputError
            The matrix allows something for a name that is neither a link of `robot` (its
            collision links, chain links, attached objects) nor an object of this scene.
        """
        return list(self._core.allowed_contacts(robot._core))

    def __len__(self) -> int:
        return len(self._obstacles)

    def __repr__(self) -> str:
        return f"Scene({len(self)} obstacles, inflation={self._inflation:g})"

    def with_inflation(self, inflation: float) -> "Scene":
        """The same obstacles with another inflation margin."""
        return Scene(self._obstacles, inflation=inflation, allowed_collision_matrix=self._acm)

    def bounds(self) -> FloatArray | None:
        """(2, 3) min/max corners of the inflated obstacles, None when empty."""
        b = self._core.inflated_bounds()
        return None if b is None else np.asarray(b)

    def obstacle_mesh(self, index: int, *, inflated: bool = False) -> tuple[FloatArray, list[list[int]]]:
        """Vertices (V, 3) and counter-clockwise face loops of obstacle `index`."""
        if not 0 <= int(index) < len(self):
            raise InvalidInputError(f"index must be in [0, {len(self)}), got {index!r}")
        return np.asarray(self._core.obstacle_vertices(int(index), inflated)), self._core.obstacle_faces(int(index), inflated)

    def digest(self) -> str:
        """SHA-256 of the obstacle half-spaces and inflation: identifies a scene in result files."""
        h = hashlib.sha256(json.dumps({"inflation": self._inflation}).encode())
        for ob in self._obstacles:
            h.update(np.ascontiguousarray(ob.half_spaces()).tobytes())
        if self._acm:  # names matter only when a matrix refers to them
            h.update(json.dumps({"names": [ob.name for ob in self._obstacles], "acm": self._acm.message()}).encode())
        return h.hexdigest()

    # ----------------------------------------------------------------- queries
    def contains_points(self, points: Any) -> np.ndarray:
        """(N,) bool: inside some inflated obstacle (strict half-space test, Eq. 2-3)."""
        return np.asarray(self._core.contains_points(as_points("points", points)))

    def contains_point(self, point: Any) -> bool:
        """True when `point` (3,) is inside some inflated obstacle."""
        return bool(self.contains_points(as_point("point", point)[None])[0])

    def segment_collides(self, p0: Any, p1: Any) -> bool:
        """True when the segment p0→p1 passes through an inflated obstacle (exact test)."""
        return bool(self._core.segment_collides(as_point("p0", p0), as_point("p1", p1)))

    def segments_collide(self, p0: Any, p1: Any) -> np.ndarray:
        """(N,) bool for segment starts `p0` (N, 3) and ends `p1` (N, 3)."""
        return np.asarray(self._core.segments_collide(as_points("p0", p0), as_points("p1", p1)))

    def path_collides(self, points: Any) -> bool:
        """True when any segment of the polyline `points` (N, 3) hits an inflated obstacle."""
        pts = as_points("points", points)
        if len(pts) < 2:
            return bool(len(pts) == 1 and self.contains_point(pts[0]))
        return bool(np.any(self.segments_collide(pts[:-1], pts[1:])))

    def distance_to_segment(self, p0: Any, p1: Any) -> float:
        """Signed distance (+ apart, − penetration) from the segment to the nearest raw obstacle;
        +inf for an empty scene."""
        return float(self._core.nearest_to_segment(as_point("p0", p0), as_point("p1", p1))[0])

    def nearest_to_segment(self, p0: Any, p1: Any) -> tuple[float, int, FloatArray]:
        """Signed distance, obstacle index (−1 if none) and closest points (2, 3)
        [on the segment, on the obstacle]."""
        d, i, pts = self._core.nearest_to_segment(as_point("p0", p0), as_point("p1", p1))
        return float(d), int(i), np.asarray(pts)

    def distance_to_points(self, points: Any) -> np.ndarray:
        """(N,) signed distances from points (N, 3) to the nearest raw obstacle."""
        return np.asarray(self._core.distance_to_points(as_points("points", points)))

    def distance_to_segments(self, p0: Any, p1: Any) -> np.ndarray:
        """(N,) signed distances from segments (N, 3)→(N, 3) to the nearest raw obstacle."""
        return np.asarray(self._core.distance_to_segments(as_points("p0", p0), as_points("p1", p1)))

