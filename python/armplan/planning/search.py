"""End-effector searches among inflated convex obstacles (paper §2).

Two searches with one result type:

* :func:`improved_astar` — the paper's improved A*, its key nodes on the obstacles' edges
  worked out once per scene: the *sites* (vertices, points where an edge enters another
  obstacle, points along each edge's free parts) and the free segments between them on the
  obstacles' silhouettes; a query runs A* over them from the start to the goal, slides each
  bend along its edge to Eq. 5's minimiser and shortcuts (Fig. 4). Scenes of more than 48
  obstacles use the key-node search itself (straight steps, Eq. 4; key nodes on the front
  faces' edges, Eq. 5).
* :func:`grid_astar` — the paper's "traditional A*" baseline: a 26-connected lattice with
  spacing ``step`` anchored at the start, exact segment tests on every move.

Both run in the Rust core on the calling thread with the GIL released (Ctrl-C still stops
them); the arguments are checked there, and the result and status types are defined there.
The first improved A* on a scene builds the scene's search cache (flat obstacle bounds, the
sites, and the links of each site the first time a query reaches it), which later searches on
it, from any thread, reuse: the first query on a scene costs more (milliseconds on Table III),
later ones tens of microseconds. A result is the same on a new and on a warm scene. Planning outcomes are statuses, never
exceptions; only malformed arguments raise :class:`armplan.errors.InvalidInputError`.
"""

from __future__ import annotations

from typing import Any

from .. import _core
from .._core import SearchResult, SearchStatus
from ..errors import InvalidInputError
from ..model.scene import Scene

__all__ = ["SearchStatus", "SearchResult", "improved_astar", "grid_astar"]

#: Default node budget of both searches.
DEFAULT_MAX_NODES = 1_000_000
#: Default wall-clock budget of both searches, seconds.
DEFAULT_TIME_LIMIT_SECS = 10.0


def _max_nodes(value: Any) -> int:
    """`max_nodes` as the core takes it (the binding's check for what its fast path refuses)."""
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InvalidInputError(f"max_nodes must be an integer >= 1, got {value!r}")
    # The core counts in usize; anything larger is "no limit" in practice.
    return int(min(int(value), 2**62))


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
        Straight-line step ``d`` of Eq. 4 (> 0, scene unit) of the key-node search (scenes
        of more than 48 obstacles), whose key nodes are also snapped to multiples of
        ``step / 4`` along their edge; the site graph does not use it.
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
        Always a result (``points`` ``(N, 3)`` float64, read-only; ``bool(result)`` true only
        for ``SUCCESS``); raises :class:`~armplan.errors.InvalidInputError` only for bad
        arguments.
    """
    return _core.improved_astar(scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs)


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
    return _core.grid_astar(scene, start, goal, step, goal_tolerance, max_nodes, time_limit_secs, bool(shortcut))
