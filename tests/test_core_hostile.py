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


# --- the searches, the robot, the planner and the validator (issue 7) ----------------------

# Hostile but bounded: huge values must not turn into endless loops or giant allocations, so
# the limits below keep every call short; the point is that no input panics.
settings_floats = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.sampled_from([0.0, -1.0, 1e-300, 1e300])
SCENE = _core.Scene([ap.Box(center=[0, 0, 0], size=[1, 2, 3]).half_spaces()], 0.1)


@settings(max_examples=200, deadline=None)
@given(
    s=arrays(np.float64, st.sampled_from([(3,), (2,), (4,), (0,)]), elements=floats),
    g=arrays(np.float64, st.sampled_from([(3,), (1,)]), elements=floats),
    step=settings_floats,
    tol=settings_floats,
    max_nodes=st.integers(0, 300),
    limit=settings_floats,
    shortcut=st.booleans(),
)
def test_core_searches_never_panic(s, g, step, tol, max_nodes, limit, shortcut):
    limit = min(limit, 0.2) if limit == limit else limit  # keep a finite run short
    call(_core.improved_astar, SCENE, s, g, step, tol, max_nodes, limit)
    call(_core.grid_astar, SCENE, s, g, step, tol, max_nodes, limit, shortcut)


ROBOT = ap.robots.ur5()._core
q_arrays = arrays(np.float64, st.sampled_from([(6,), (5,), (7,), (0,)]), elements=floats)
pose_arrays = arrays(np.float64, st.sampled_from([(4, 4), (3, 4), (4, 3), (0, 0)]), elements=floats)


@settings(max_examples=300, deadline=None)
@given(q=q_arrays, qs=arrays(np.float64, st.sampled_from([(3, 6), (2, 5), (0, 6)]), elements=floats),
       pose=pose_arrays, link=st.integers(-3, 12), point=arrays(np.float64, st.sampled_from([(3,), (2,)]), elements=floats))
def test_core_robot_never_panics(q, qs, pose, link, point):
    for fn in (ROBOT.fk, ROBOT.link_frames, ROBOT.link_capsules, ROBOT.jacobian, ROBOT.manipulability, ROBOT.min_singular_value):
        call(fn, q)
    call(ROBOT.fk_batch, qs)
    call(ROBOT.link_capsules_batch, qs)
    if link >= 0:
        call(ROBOT.point_jacobian, q, link, point)
    call(ROBOT.ik, pose, None)
    call(ROBOT.ik, pose, q)
    call(ROBOT.ik_branches, pose, q)


@settings(max_examples=150, deadline=None)
@given(
    a=st.sampled_from(["q", "pose", "bad"]), b=st.sampled_from(["q", "pose", "bad"]),
    qa=arrays(np.float64, (1, 6), elements=st.floats(-7, 7)), qb=arrays(np.float64, (1, 6), elements=floats),
    key=st.sampled_from(["step_m", "goal_tolerance_m", "clearance_m", "k_r", "d0_m", "validation_joint_step_rad",
                         "validation_tool_step_m", "ik_step_m", "time_limit_secs"]),
    value=settings_floats,
    path=arrays(np.float64, st.sampled_from([(0, 6), (1, 6), (3, 6), (2, 5)]), elements=floats),
    steps=st.tuples(settings_floats, settings_floats, settings_floats),
)
def test_core_planner_and_validator_never_panic(a, b, qa, qb, key, value, path, steps):
    pose = np.asarray(ROBOT.fk(np.zeros(6)))

    def endpoint(kind, q):
        return q if kind == "q" else pose if kind == "pose" else np.zeros((2, 3))

    base = ap.PlannerSettings(time_limit_secs=0.3, max_nodes=2000)
    # Values the planner must either reject or honour; tiny steps are bounded by max_nodes.
    v = min(value, 0.3) if key == "time_limit_secs" and value == value else value

    def plan_with(planner):
        _core.plan(ROBOT, SCENE, endpoint(a, qa), endpoint(b, qb), base.replace(**{key: v}), planner)

    call(plan_with, "apf")
    call(_core.validate_q_path, ROBOT, SCENE, path, *steps)
    jia = ap.PlannerSettings(time_limit_secs=0.2, max_nodes=200, jia_step_rad=0.3)

    def jia_with(clearance, joint_step, tool_step):
        s = jia.replace(clearance_m=clearance, validation_joint_step_rad=joint_step, validation_tool_step_m=tool_step)
        _core.plan(ROBOT, SCENE, qa, qb, s, "jia_astar")

    call(jia_with, *steps)
