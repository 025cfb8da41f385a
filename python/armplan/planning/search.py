"""End-effector searches among inflated convex obstacles (paper §2).

Two searches with one result type:

* :func:`improved_astar` — the paper's improved A*: straight steps toward the goal (Eq. 4);
  where a step would enter an obstacle, key nodes on the edges of its front faces (Eq. 5);
  then the local path optimisation of Fig. 4 (farthest-visible shortcut) and a relaxation of
  each key node along its edge.
* :func:`grid_astar` — the paper's "traditional A*" baseline: a 26-connected lattice with
  spacing ``step`` anchored at the start, exact segment tests on every move.

Both run in the Rust core with the GIL released. Planning outcomes are statuses, never
exceptions; only malformed arguments raise :class:`armplan.errors.InvalidInputError`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .._validate import as_point, as_positive
from ..errors import InvalidInputError
from ..model.scene import Scene

__all__ = ["SearchStatus", "SearchResult", "improved_astar", "grid_astar"]

#: Default node budget of both searches.
DEFAULT_MAX_NODES = 1_000_000
#: Default wall-clock budget of both searches, seconds.
DEFAULT_TIME_LIMIT_SECS = 10.0


class SearchStatus(enum.Enum):
    """How a search ended."""

    SUCCESS = "SUCCESS"
    START_IN_COLLISION = "START_IN_COLLISION"
    GOAL_IN_COLLISION = "GOAL_IN_COLLISION"
    NO_PATH = "NO_PATH"
    NODE_LIMIT = "NODE_LIMIT"
    TIME_LIMIT = "TIME_LIMIT"
    #: Stopped by Ctrl-C (the call then raises KeyboardInterrupt, so callers rarely see it).
    CANCELLED = "CANCELLED"


@dataclass(frozen=True)
class SearchResult:
    """The outcome of an end-effector search.

    Attributes
    ----------
    status
        How the search ended; ``bool(result)`` is true only for ``SUCCESS``.
    points
        ``(N, 3)`` float64 path points from start to goal, in the scene's frame and unit
        (read-only); ``(0, 3)`` unless ``SUCCESS``.
    nodes_expanded
        Nodes taken off the open list and expanded (the paper's "nodes searched").
    nodes_generated
        Nodes pushed onto the open list.
    collision_checks
        Point and segment queries made on the scene.
    length
        Euclidean length of ``points`` (0 without a path).
    turns
        Interior points where the path changes direction.
    time_secs
        Wall-clock time of the search in the core, seconds.
    """

    status: SearchStatus
    points: NDArray[np.float64]
    nodes_expanded: int
    nodes_generated: int
    collision_checks: int
    length: float
    turns: int
    time_secs: float

    def __bool__(self) -> bool:
        return self.status is SearchStatus.SUCCESS

    @classmethod
    def _from_core(cls, r: _core.SearchResult) -> "SearchResult":
        points = np.ascontiguousarray(r.points, dtype=np.float64).reshape(-1, 3)
        points.flags.writeable = False
        return cls(
            status=SearchStatus(r.status),
            points=points,
            nodes_expanded=int(r.nodes_expanded),
            nodes_generated=int(r.nodes_generated),
            collision_checks=int(r.collision_checks),
            length=float(r.length),
            turns=int(r.turns),
            time_secs=float(r.time_secs),
        )


def _common(
    scene: Any, start: Any, goal: Any, step: Any, goal_tolerance: Any, max_nodes: Any, time_limit_secs: Any
) -> tuple[Any, NDArray[np.float64], NDArray[np.float64], float, float, int, float]:
    if not isinstance(scene, Scene):
        raise InvalidInputError(f"scene must be an armplan.Scene, got {type(scene).__name__}")
    s = as_point("start", start)
    g = as_point("goal", goal)
    step_f = as_positive("step", step)
    tol_f = as_positive("goal_tolerance", goal_tolerance)
    if isinstance(max_nodes, bool) or not isinstance(max_nodes, (int, np.integer)) or max_nodes < 1:
        raise InvalidInputError(f"max_nodes must be an integer >= 1, got {max_nodes!r}")
    limit = as_positive("time_limit_secs", time_limit_secs, allow_inf=True)
    # The core counts in usize; anything larger is "no limit" in practice.
    nodes = int(min(int(max_nodes), 2**62))
    return scene._core, s, g, step_f, tol_f, nodes, (math.inf if math.isinf(limit) else limit)


def improved_astar(
    scene: Scene,
    start: Any,
    goal: Any,
    *,
    step: float = 1.0,
    goal_tolerance: float = 1.0,
    max_nodes: int = DEFAULT_MAX_NODES,
    time_limit_secs: float = DEFAULT_TIME_LIMIT_SECS,
) -> SearchResult:
    """The paper's improved A* from `start` to `goal` among the scene's inflated obstacles.

    Parameters
    ----------
    scene
        The obstacles; the search avoids their inflated shapes.
    start, goal
        ``(3,)`` points in the scene's frame and unit.
    step
        Straight-line step ``d`` of Eq. 4 (> 0, scene unit); key nodes are also snapped to
        multiples of ``step / 4`` along their edge.
    goal_tolerance
        Kept for symmetry with :func:`grid_astar`; the improved A* connects to the goal
        exactly as soon as it sees it (> 0).
    max_nodes
        Expansion budget (≥ 1); exhausted → ``NODE_LIMIT``.
    time_limit_secs
        Wall-clock budget (> 0, ``math.inf`` for none) → ``TIME_LIMIT``.

    Returns
    -------
    SearchResult
        Always a result; raises :class:`~armplan.errors.InvalidInputError` only for bad
        arguments.
    """
    core_scene, s, g, st, tol, nodes, limit = _common(
        scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs
    )
    return SearchResult._from_core(_core.improved_astar(core_scene, s, g, st, tol, nodes, limit))


def grid_astar(
    scene: Scene,
    start: Any,
    goal: Any,
    *,
    step: float = 1.0,
    goal_tolerance: float = 1.0,
    max_nodes: int = DEFAULT_MAX_NODES,
    time_limit_secs: float = DEFAULT_TIME_LIMIT_SECS,
    shortcut: bool = False,
) -> SearchResult:
    """The traditional A* on a 26-connected lattice (the paper's baseline).

    Parameters
    ----------
    scene, start, goal
        As for :func:`improved_astar`.
    step
        Lattice spacing (> 0, scene unit); the lattice is anchored at `start`.
    goal_tolerance
        A popped node this close to the goal that sees it ends the search; the goal is
        appended (> 0).
    max_nodes, time_limit_secs
        As for :func:`improved_astar`.
    shortcut
        Apply the line-of-sight shortcut to the lattice path (off by default, so the baseline
        is the paper's).
    """
    core_scene, s, g, st, tol, nodes, limit = _common(
        scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs
    )
    return SearchResult._from_core(_core.grid_astar(core_scene, s, g, st, tol, nodes, limit, bool(shortcut)))
