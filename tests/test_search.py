"""End-effector searches from Python: paper scenes, statuses, errors, determinism, random scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import armplan as ap
from armplan.errors import InvalidInputError
from armplan.search import SearchStatus

SEARCHES = {"improved": ap.search.improved_astar, "grid": ap.search.grid_astar}


def assert_free(scene: ap.Scene, res: ap.search.SearchResult, start, goal) -> None:
    pts = res.points
    assert pts.ndim == 2 and pts.shape[1] == 3 and pts.dtype == np.float64
    np.testing.assert_array_equal(pts[0], start)
    np.testing.assert_array_equal(pts[-1], goal)
    assert not scene.contains_points(pts).any()
    for a, b in zip(pts[:-1], pts[1:]):
        assert not scene.segment_collides(a, b), (a, b)
    assert res.length == pytest.approx(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()))


@pytest.mark.parametrize("name", ["env1", "env2", "env3", "env4", "case1", "case2", "case3", "case4"])
def test_paper_scenes_free_and_cheaper_than_grid(name):
    p = ap.paper.point_problems()[name]
    imp = ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
    grid = ap.search.grid_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
    assert imp and grid, (imp.status, grid.status)
    assert_free(p.scene, imp, p.start, p.goal)
    assert_free(p.scene, grid, p.start, p.goal)
    assert imp.length <= grid.length + 1e-9
    assert imp.nodes_expanded < grid.nodes_expanded
    if name.startswith("env"):
        assert imp.nodes_expanded <= p.paper["improved_astar"][0]


@pytest.mark.parametrize("search", SEARCHES.values(), ids=SEARCHES.keys())
def test_statuses(search):
    p = ap.paper.point_problems()["env1"]
    inside = np.array([30.0, 25.0, 34.0])
    assert search(p.scene, inside, p.goal).status is SearchStatus.START_IN_COLLISION
    assert search(p.scene, p.start, inside).status is SearchStatus.GOAL_IN_COLLISION
    r = search(p.scene, p.start, p.goal, max_nodes=2)
    assert r.status is SearchStatus.NODE_LIMIT and not r
    assert r.points.shape == (0, 3)
    # Goal enclosed by six walls: no path, quickly.
    c, t, rad = np.array([10.0, 10.0, 10.0]), 1.0, 2.0
    walls = []
    for axis in range(3):
        for sign in (-1, 1):
            centre = c.copy()
            centre[axis] += sign * (rad + t / 2)
            size = np.full(3, 2 * (rad + t))
            size[axis] = t
            walls.append(ap.Box(center=centre, size=size))
    box_scene = ap.Scene(walls, inflation=0.5)
    r = search(box_scene, [0.0, 0.0, 0.0], c)
    assert r.status is SearchStatus.NO_PATH
    assert r.time_secs < 2.0


@pytest.mark.parametrize("search", SEARCHES.values(), ids=SEARCHES.keys())
def test_bad_input_names_the_argument(search):
    p = ap.paper.point_problems()["env1"]
    cases = [
        (dict(start=[0.0, math.nan, 0.0]), "start"),
        (dict(goal=[1.0, 2.0]), "goal"),
        (dict(step=0.0), "step"),
        (dict(step=-1.0), "step"),
        (dict(goal_tolerance=math.inf), "goal_tolerance"),
        (dict(max_nodes=0), "max_nodes"),
        (dict(max_nodes=1.5), "max_nodes"),
        (dict(time_limit_secs=0.0), "time_limit_secs"),
        (dict(time_limit_secs=math.nan), "time_limit_secs"),
    ]
    for override, name in cases:
        kw = dict(start=p.start, goal=p.goal)
        kw.update(override)
        start, goal = kw.pop("start"), kw.pop("goal")
        with pytest.raises(InvalidInputError, match=name):
            search(p.scene, start, goal, **kw)
    with pytest.raises(InvalidInputError, match="scene"):
        search("not a scene", p.start, p.goal)
    assert search(p.scene, p.start, p.goal, time_limit_secs=math.inf)


@pytest.mark.parametrize("search", SEARCHES.values(), ids=SEARCHES.keys())
def test_deterministic(search):
    p = ap.paper.point_problems()["env4"]
    a = search(p.scene, p.start, p.goal)
    b = search(p.scene, p.start, p.goal)
    np.testing.assert_array_equal(a.points, b.points)
    assert (a.nodes_expanded, a.nodes_generated, a.collision_checks) == (
        b.nodes_expanded,
        b.nodes_generated,
        b.collision_checks,
    )


def test_result_is_frozen_and_points_read_only():
    p = ap.paper.point_problems()["env1"]
    r = ap.search.improved_astar(p.scene, p.start, p.goal)
    with pytest.raises(AttributeError):
        r.length = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        r.points[0, 0] = 1.0


def test_grid_shortcut_is_shorter_and_free():
    p = ap.paper.point_problems()["env2"]
    plain = ap.search.grid_astar(p.scene, p.start, p.goal)
    short = ap.search.grid_astar(p.scene, p.start, p.goal, shortcut=True)
    assert_free(p.scene, short, p.start, p.goal)
    assert short.length <= plain.length and len(short.points) < len(plain.points)


coord = st.floats(0.0, 12.0, allow_nan=False)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    boxes=st.lists(
        st.tuples(st.tuples(coord, coord, coord), st.tuples(*[st.floats(0.5, 4.0)] * 3)), min_size=0, max_size=12
    ),
    start=st.tuples(coord, coord, coord),
    goal=st.tuples(coord, coord, coord),
)
def test_random_scenes_every_success_is_free(boxes, start, goal):
    scene = ap.Scene([ap.Box(center=c, size=s) for c, s in boxes], inflation=0.5)
    for search in SEARCHES.values():
        r = search(scene, start, goal, max_nodes=100_000)
        if r:
            assert_free(scene, r, np.asarray(start), np.asarray(goal))
        else:
            assert r.status is not SearchStatus.TIME_LIMIT


def _fresh(scene: ap.Scene) -> ap.Scene:
    """The same obstacles in a new scene (whose search cache is empty)."""
    return ap.Scene(scene.obstacles, inflation=scene.inflation)


def _same(a: ap.search.SearchResult, b: ap.search.SearchResult) -> None:
    assert a.status is b.status
    np.testing.assert_array_equal(a.points, b.points)
    assert (a.nodes_expanded, a.nodes_generated, a.collision_checks, a.length) == (
        b.nodes_expanded,
        b.nodes_generated,
        b.collision_checks,
        b.length,
    )


@pytest.mark.parametrize("name", ["case2", "case4", "env3"])
def test_first_cached_and_threaded_queries_agree(name):
    """The scene keeps a search cache built by its first query (rust/search/scene_cache.rs):
    a repeated query, queries warmed by other queries, and queries on threads sharing the
    scene give what a fresh scene gives."""
    from concurrent.futures import ThreadPoolExecutor

    p = ap.paper.point_problems()[name]
    queries = [(p.start + d, p.goal - d) for d in np.linspace([0.0, 0.0, 0.0], [0.6, -0.4, 0.3], 6)]
    expected = [ap.search.improved_astar(_fresh(p.scene), s, g) for s, g in queries]
    assert all(expected), [r.status for r in expected]
    shared = _fresh(p.scene)
    first = ap.search.improved_astar(shared, *queries[0])
    _same(first, expected[0])
    _same(ap.search.improved_astar(shared, *queries[0]), first)
    with ThreadPoolExecutor(max_workers=2) as pool:
        got = list(pool.map(lambda q: ap.search.improved_astar(shared, *q), queries[::-1] * 2))
    for k, r in enumerate(got):
        _same(r, expected[::-1][k % len(queries)])


def test_points_array_is_built_once():
    p = ap.paper.point_problems()["env1"]
    r = ap.search.improved_astar(p.scene, p.start, p.goal)
    assert r.points is r.points
    assert not r.points.flags.writeable
    assert repr(r).startswith(f"SearchResult(status=SUCCESS, points=<{len(r.points)} x 3>")
