"""Hostile input straight into the compiled core: every call either works or raises an
ordinary exception, never a ``pyo3_runtime.PanicException`` (a Rust panic)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import armplan as ap
from armplan import _core

floats = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324])
shapes = st.sampled_from([(0, 3), (1, 4), (4, 4), (8, 4), (6, 4), (3, 2), (5, 3), (0, 0)])


def is_panic(exc: BaseException) -> bool:
    return type(exc).__name__ == "PanicException"


def call(fn, *args):
    try:
        fn(*args)
    except BaseException as exc:  # noqa: BLE001 - we classify below
        assert not is_panic(exc), f"Rust panic crossed into Python: {exc!r}"
        assert isinstance(exc, Exception), f"non-Exception escaped: {exc!r}"


@settings(max_examples=300, deadline=None)
@given(
    sets=st.lists(st.builds(lambda s, f: np.full(s, f) if f is not None else None, shapes, floats | st.none()), max_size=3),
    random_sets=st.lists(arrays(np.float64, st.sampled_from([(4, 4), (6, 4), (12, 4)]), elements=floats), max_size=3),
    inflation=floats,
)
def test_scene_constructor_never_panics(sets, random_sets, inflation):
    half_spaces = [s for s in sets if s is not None] + random_sets
    call(_core.Scene, half_spaces, inflation)


@settings(max_examples=300, deadline=None)
@given(
    pts=arrays(np.float64, shapes, elements=floats),
    p0=arrays(np.float64, st.sampled_from([(3,), (2,), (4,)]), elements=floats),
    p1=arrays(np.float64, st.sampled_from([(3,), (2,)]), elements=floats),
    index=st.integers(-5, 10),
)
def test_scene_queries_never_panic(pts, p0, p1, index):
    rng = np.random.default_rng(0)
    scene = _core.Scene([ap.Box(center=[0, 0, 0], size=[1, 2, 3]).half_spaces(), ap.Sphere(center=[5, 5, 5], radius=1).half_spaces()], 0.1)
    call(scene.contains_points, pts)
    call(scene.distance_to_points, pts)
    call(scene.segment_collides, p0, p1)
    call(scene.nearest_to_segment, p0, p1)
    call(scene.segments_collide, pts, pts)
    call(scene.distance_to_segments, pts, pts[:1])
    if index >= 0:
        call(scene.obstacle_vertices, index, True)
        call(scene.obstacle_faces, index, False)
