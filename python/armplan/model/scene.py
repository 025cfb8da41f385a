"""Obstacles and scenes.

Every obstacle is a convex polyhedron. Boxes are exact; cylinders and spheres become
*conservative* polyhedra (they contain the true shape), so a plan that clears the polyhedron
clears the shape. A :class:`Scene` inflates every obstacle by ``inflation`` (each face plane
moved out, the paper's "expansion") for the searches, and keeps the raw shapes for distances.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from os import PathLike
from typing import Any, Iterable, Sequence, Union

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .. import _core
from .._validate import _show, FloatArray, as_array, as_point, as_points, as_positive
from ..errors import GeometryError, InvalidInputError
from .transforms import rotation_from_rpy

__all__ = ["Box", "ConvexPolyhedron", "Cylinder", "Sphere", "Obstacle", "Scene"]

#: Side facets of the prism that stands in for a cylinder.
CYLINDER_FACETS = 16
#: Subdivisions of the icosphere that stands in for a sphere (1 → 80 faces).
SPHERE_SUBDIVISIONS = 1


def _freeze(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _tuple(arr: FloatArray) -> tuple[Any, ...]:
    return tuple(map(tuple, arr)) if arr.ndim == 2 else tuple(float(v) for v in arr)


@dataclass(frozen=True)
class Box:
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

    def half_spaces(self) -> FloatArray:
        """(6, 4) rows [nx, ny, nz, d]: the box is {x : n · x ≤ d} for every row."""
        rot = rotation_from_rpy(self.rpy)
        return _planes_around(np.asarray(self.center), np.concatenate([rot.T, -rot.T]), np.tile(np.asarray(self.size) / 2.0, 2))


@dataclass(frozen=True)
class ConvexPolyhedron:
    """The convex hull of `vertices` (N, 3): N ≥ 4 points, not all on one plane."""

    vertices: Any
    name: str = ""

    def __post_init__(self) -> None:
        pts = as_points("ConvexPolyhedron.vertices", self.vertices)
        if len(pts) < 4:
            raise GeometryError(f"ConvexPolyhedron.vertices needs at least 4 points, got {len(pts)}")
        _freeze(self, "vertices", _tuple(pts))
        _freeze(self, "_planes", self._hull_planes(pts))

    def half_spaces(self) -> FloatArray:
        """(F, 4) face planes of the hull (Qhull), coplanar facets merged."""
        return np.array(self._planes)  # type: ignore[attr-defined]

    @staticmethod
    def _hull_planes(pts: FloatArray) -> FloatArray:
        try:
            eq = ConvexHull(pts).equations
        except (QhullError, ValueError) as exc:
            raise GeometryError(
                f"ConvexPolyhedron.vertices span no volume (flat, collinear or coincident), got {_show(pts)}"
                f" (qhull: {str(exc).splitlines()[0]})"
            ) from None
        planes = np.c_[eq[:, :3], -eq[:, 3]]
        keep: list[np.ndarray] = []
        for p in planes:
            if not any(np.allclose(p, q, atol=1e-9 * (1 + abs(p[3]))) for q in keep):
                keep.append(p)
        return np.asarray(keep)


@dataclass(frozen=True)
class Cylinder:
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
        if isinstance(self.facets, bool) or not isinstance(self.facets, (int, np.integer)) or self.facets < 3:
            raise InvalidInputError(f"Cylinder.facets must be an integer >= 3, got {self.facets!r}")

    def half_spaces(self) -> FloatArray:
        """(facets + 2, 4): side planes tangent to the cylinder, and the two caps."""
        n = int(self.facets)
        ang = 2 * np.pi * (np.arange(n) + 0.5) / n
        local = np.concatenate([np.c_[np.cos(ang), np.sin(ang), np.zeros(n)], [[0, 0, 1], [0, 0, -1]]])
        reach = np.r_[np.full(n, self.radius), self.height / 2.0, self.height / 2.0]
        return _planes_around(np.asarray(self.center), local @ rotation_from_rpy(self.rpy).T, reach)


@dataclass(frozen=True)
class Sphere:
    """A sphere, as a circumscribed icosphere (80 faces; conservative)."""

    center: Sequence[float]
    radius: float
    name: str = ""

    def __post_init__(self) -> None:
        _freeze(self, "center", _tuple(as_point("Sphere.center", self.center)))
        _freeze(self, "radius", as_positive("Sphere.radius", self.radius))

    def half_spaces(self) -> FloatArray:
        """(80, 4): planes tangent to the sphere along the facet normals of an icosphere."""
        normals = ConvexHull(_icosphere(SPHERE_SUBDIVISIONS)).equations[:, :3]
        return _planes_around(np.asarray(self.center), normals, np.full(len(normals), self.radius))


def _planes_around(center: FloatArray, normals: FloatArray, reach: FloatArray) -> FloatArray:
    """Rows [n, n · center + reach]: planes at distance `reach` from `center` along unit `normals`."""
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return np.c_[normals, normals @ center + reach]


Obstacle = Union[Box, ConvexPolyhedron, Cylinder, Sphere]


class Scene:
    """An immutable set of convex obstacles, inflated by `inflation` for the searches.

    Parameters
    ----------
    obstacles
        Boxes, polyhedra, cylinders and spheres, in one length unit (metres for arm scenes).
    inflation
        Margin (≥ 0, same unit) every face plane is moved out by: the tool radius plus a
        clearance for arm planning, the paper's 0.5 for its grid scenes.
    """

    def __init__(self, obstacles: Iterable[Obstacle] = (), *, inflation: float = 0.0) -> None:
        self._obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self._inflation = as_positive("inflation", inflation, allow_zero=True)
        half_spaces = []
        for i, ob in enumerate(self._obstacles):
            if not isinstance(ob, (Box, ConvexPolyhedron, Cylinder, Sphere)):
                raise InvalidInputError(f"obstacles[{i}] must be a Box, ConvexPolyhedron, Cylinder or Sphere, got {type(ob).__name__}")
            try:
                half_spaces.append(ob.half_spaces())
            except InvalidInputError as exc:
                raise type(exc)(f"obstacles[{i}]: {exc}") from None
        self._core = _core.Scene(half_spaces, self._inflation)

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_file(cls, path: str | PathLike[str]) -> "Scene":
        """Loads a scene file (.yaml/.yml/.json, armplan schema or MoveIt planning scene)."""
        from ..io.scene_file import load_scene_file

        return load_scene_file(path).scene

    # ----------------------------------------------------------------- properties
    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        return self._obstacles

    @property
    def inflation(self) -> float:
        return self._inflation

    def __len__(self) -> int:
        return len(self._obstacles)

    def __repr__(self) -> str:
        return f"Scene({len(self)} obstacles, inflation={self._inflation:g})"

    def with_inflation(self, inflation: float) -> "Scene":
        """The same obstacles with another inflation margin."""
        return Scene(self._obstacles, inflation=inflation)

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


def _icosphere(subdivisions: int) -> FloatArray:
    t = (1.0 + 5**0.5) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    pts = np.array(verts, dtype=np.float64)
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    for _ in range(subdivisions):
        try:
            faces = ConvexHull(pts).simplices
        except QhullError as exc:  # pragma: no cover - the icosahedron is never degenerate
            raise GeometryError(str(exc)) from exc
        mids = {}
        new = list(pts)
        for f in faces:
            for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
                key = (min(a, b), max(a, b))
                if key not in mids:
                    m = (pts[a] + pts[b]) / 2.0
                    mids[key] = len(new)
                    new.append(m / np.linalg.norm(m))
        pts = np.array(new)
    return pts
