"""A catalogue of bad inputs (issue 7). Each entry asserts the exact exception type or planning
status, and that the message names the culprit: the argument (or file path inside a scene file)
and the offending value. Entries are data; one parametrised test runs them all.

Existing per-module tests (test_scene.py, test_scene_file.py, test_search.py, test_robot.py)
check that errors are raised; this file pins the full message contract across every public
entry point in one place, and adds the cases those files do not reach.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import armplan as ap
from armplan import errors
from armplan.planning.result import PlanStatus
from armplan.io.scene_file import load_scene_file
from armplan.search import SearchStatus

UR5 = ap.robots.ur5()
BOX = ap.Box(center=[0.5, 0.0, 0.3], size=[0.2, 0.2, 0.2])
TETRA = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
SCENE = ap.Scene([BOX])
EMPTY = ap.Scene([])
Q_OK = np.array([0.3, -1.2, 1.3, -1.6, -1.57, 0.0])
GOAL_OK = UR5.fk(Q_OK)
REFLECTION = np.diag([1.0, 1.0, -1.0, 1.0])
SHEAR = np.eye(4)
SHEAR[0, 1] = 0.3
FAST = ap.PlannerSettings(time_limit_secs=5.0)


def in_a_box_at(q: np.ndarray) -> ap.Scene:
    """A scene whose single box swallows the flange of the arm at `q`."""
    return ap.Scene([ap.Box(center=UR5.fk(q)[:3, 3], size=[0.3, 0.3, 0.3])])


def sealed(center: Any, half: float = 2.0, wall: float = 0.5) -> ap.Scene:
    c = np.asarray(center, dtype=float)
    boxes = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            cc = c.copy()
            cc[axis] += sign * (half + wall / 2)
            size = np.full(3, 2 * (half + wall))
            size[axis] = wall
            boxes.append(ap.Box(center=cc, size=size))
    return ap.Scene(boxes, inflation=0.1)


def settings_with(**kw: Any) -> ap.PlannerSettings:
    return ap.PlannerSettings(**kw)


@dataclass(frozen=True)
class Bad:
    """One bad input: `call` must raise exactly `raises` (or return a result whose status is
    `status`), and the message must contain every string in `names`."""

    id: str
    call: Callable[[Path], Any]
    raises: type[BaseException] | None = None
    status: PlanStatus | SearchStatus | None = None
    names: tuple[str, ...] = ()


def scene_file(tmp: Path, data: Any, name: str = "scene.json") -> Path:
    p = tmp / name
    p.write_text(data if isinstance(data, str) else json.dumps(data))
    return p


II = errors.InvalidInputError
GE = errors.GeometryError
SE = errors.SceneError
RE = errors.RobotModelError

CATALOGUE: list[Bad] = [
    # --- NaN / inf in points -----------------------------------------------------------------
    Bad("box-center-nan", lambda _: ap.Box(center=[np.nan, 0, 0], size=[1, 1, 1]), II, names=("Box.center", "nan")),
    Bad("box-size-inf", lambda _: ap.Box(center=[0, 0, 0], size=[1, np.inf, 1]), II, names=("Box.size", "inf")),
    Bad("hull-vertex-nan", lambda _: ap.ConvexPolyhedron(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]),
        II, names=("ConvexPolyhedron.vertices", "nan")),
    Bad("query-points-inf", lambda _: SCENE.contains_points([[0, 0, 0], [np.inf, 1, 2]]), II, names=("points", "inf")),
    Bad("search-start-nan", lambda _: ap.search.improved_astar(SCENE, [np.nan, 0, 0], [1, 1, 1]), II, names=("start", "nan")),
    Bad("search-goal-inf", lambda _: ap.search.grid_astar(SCENE, [0, 0, 0], [1, -np.inf, 1]), II, names=("goal", "-inf")),
    Bad("core-half-spaces-nan", lambda _: ap._core.Scene([np.full((6, 4), np.nan)], 0.0), II,
        names=("obstacles[0].half_spaces[0]", "NaN")),
    # --- NaN / inf in poses and q ------------------------------------------------------------
    Bad("fk-q-nan", lambda _: UR5.fk([0, 0, np.nan, 0, 0, 0]), II, names=("q", "entry 2", "NaN")),
    Bad("fk-q-inf-batch", lambda _: UR5.fk(np.vstack([np.zeros(6), np.full(6, np.inf)])), II, names=("q[1]", "inf")),
    Bad("ik-pose-nan", lambda _: UR5.ik(np.full((4, 4), np.nan)), II, names=("world_from_flange", "NaN")),
    Bad("plan-start-q-nan", lambda _: ap.plan(UR5, SCENE, start=[0, 0, np.nan, 0, 0, 0], goal=GOAL_OK), II,
        names=("start", "nan")),
    Bad("plan-goal-pose-inf", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=np.where(np.eye(4) > 0, np.inf, 0.0)),
        II, names=("goal", "inf")),
    # --- wrong shapes and dtypes -------------------------------------------------------------
    Bad("box-center-2d", lambda _: ap.Box(center=[[0, 0, 0]], size=[1, 1, 1]), II, names=("Box.center", "(3,)", "(1, 3)")),
    Bad("box-center-text", lambda _: ap.Box(center="abc", size=[1, 1, 1]), II, names=("Box.center", "'abc'")),
    Bad("box-center-complex", lambda _: ap.Box(center=np.array([1j, 0, 0]), size=[1, 1, 1]), II,
        names=("Box.center", "complex", "1.j")),
    Bad("box-center-ragged", lambda _: ap.Box(center=[[0, 0], [0]], size=[1, 1, 1]), II, names=("Box.center", "[[0, 0], [0]]")),
    Bad("plan-goal-ragged", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=[[1, 0], [0]]), II, names=("goal", "[[1, 0], [0]]")),
    Bad("plan-start-complex", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6) * 1j, goal=GOAL_OK), II, names=("start", "complex")),
    Bad("fk-q-complex", lambda _: UR5.fk(np.zeros(6) + 1j), II, names=("q", "complex")),
    Bad("fk-q-seven", lambda _: UR5.fk(np.zeros(7)), II, names=("q", "(6,)", "7")),
    Bad("query-points-2-columns", lambda _: SCENE.distance_to_points(np.zeros((4, 2))), II, names=("points", "(N, 3)", "(4, 2)")),
    Bad("core-half-spaces-3-columns", lambda _: ap._core.Scene([np.zeros((4, 3))], 0.0), II,
        names=("obstacles[0].half_spaces", "(F, 4)", "[4, 3]")),
    Bad("segments-row-mismatch", lambda _: SCENE.segments_collide(np.zeros((3, 3)), np.zeros((2, 3))), II, names=("p1", "2", "3")),
    Bad("plan-start-5-joints", lambda _: ap.plan(UR5, SCENE, start=np.zeros(5), goal=GOAL_OK), II, names=("start", "(5,)")),
    Bad("search-scene-not-a-scene", lambda _: ap.search.grid_astar("scene", [0, 0, 0], [1, 1, 1]), II, names=("scene", "str")),
    Bad("plan-settings-dict", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=GOAL_OK, settings={"step_m": 1}), II,
        names=("settings", "dict")),
    # --- non-rotation 4x4 poses --------------------------------------------------------------
    Bad("ik-reflection", lambda _: UR5.ik(REFLECTION), II, names=("world_from_flange", "rotation", "-1.0")),
    Bad("ik-shear", lambda _: UR5.ik(SHEAR), II, names=("world_from_flange", "rotation", "0.3")),
    Bad("ik-scaled", lambda _: UR5.ik(np.diag([2.0, 2.0, 2.0, 1.0])), II, names=("world_from_flange", "2.0")),
    Bad("ik-last-row", lambda _: UR5.ik(np.vstack([np.eye(4)[:3], [0, 0, 1, 1]])), II, names=("world_from_flange", "last row")),
    Bad("plan-goal-reflection", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=REFLECTION), II,
        names=("goal[:3, :3]", "rotation", "-1.")),
    # --- zero / negative sizes, degenerate hulls ---------------------------------------------
    Bad("box-size-zero", lambda _: ap.Box(center=[0, 0, 0], size=[0, 1, 1]), GE, names=("Box.size", "0.0")),
    Bad("box-size-negative", lambda _: ap.Box(center=[0, 0, 0], size=[1, -2, 1]), GE, names=("Box.size", "-2.0")),
    Bad("sphere-radius-nan", lambda _: ap.Sphere(center=[0, 0, 0], radius=math.nan), II, names=("Sphere.radius", "nan")),
    Bad("cylinder-height-zero", lambda _: ap.Cylinder(center=[0, 0, 0], radius=1, height=0), II, names=("Cylinder.height", "0")),
    Bad("hull-three-points", lambda _: ap.ConvexPolyhedron(vertices=np.eye(3)), GE, names=("ConvexPolyhedron.vertices", "3")),
    Bad("hull-coplanar", lambda _: ap.ConvexPolyhedron(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 3, 0]]), GE,
        names=("ConvexPolyhedron.vertices", "span no volume", "[2. 3. 0.]")),
    Bad("hull-duplicates", lambda _: ap.ConvexPolyhedron(vertices=[[1, 2, 3]] * 6), GE,
        names=("ConvexPolyhedron.vertices", "span no volume", "[1. 2. 3.]")),
    Bad("hull-collinear", lambda _: ap.ConvexPolyhedron(vertices=[[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]]), GE,
        names=("ConvexPolyhedron.vertices", "[3. 3. 3.]")),
    Bad("core-half-spaces-unbounded",
        lambda _: ap._core.Scene([np.array([[1, 0, 0, 1.0], [-1, 0, 0, 1], [0, 1, 0, 1], [0, -1, 0, 1.0]])], 0.0), GE,
        names=("obstacles[0]", "do not bound a solid")),
    Bad("core-half-spaces-empty",
        lambda _: ap._core.Scene([np.array([[1, 0, 0, -1.0], [-1, 0, 0, -1], [0, 1, 0, 1], [0, -1, 0, 1], [0, 0, 1, 1], [0, 0, -1, 1]])],
                                 0.0), GE, names=("obstacles[0]", "do not bound a solid")),
    Bad("inflation-negative", lambda _: ap.Scene([BOX], inflation=-0.1), II, names=("inflation", "-0.1")),
    # --- huge coordinates --------------------------------------------------------------------
    # The core builds the box when it is made, so the error names the box rather than its index.
    Bad("tiny-box-at-1e12", lambda _: ap.Scene([ap.Box(center=[1e12, 0, 0], size=[1, 1, 1])]), GE,
        names=("Box(center=[1000000000000.0", "1e12", "precision")),
    Bad("cone-radius-zero", lambda _: ap.Cone(center=[0, 0, 0], radius=0, height=1), II, names=("Cone.radius", "0")),
    Bad("cone-facets-two", lambda _: ap.Cone(center=[0, 0, 0], radius=1, height=1, facets=2), II, names=("Cone.facets", "2")),
    Bad("half-space-normal-zero", lambda _: ap.HalfSpace(normal=[0, 0, 0], offset=1), GE, names=("HalfSpace.normal", "0.0")),
    Bad("half-space-normal-nan", lambda _: ap.HalfSpace(normal=[0, np.nan, 1], offset=1), II, names=("HalfSpace.normal", "nan")),
    Bad("half-space-outside-clip", lambda _: ap.HalfSpace(normal=[0, 0, 1], offset=-60), GE,
        names=("HalfSpace", "outside the clipping cube")),
    Bad("decomposition-index-negative", lambda _: ap.model.scene.convex_decomposition(TETRA, [[0, 1, -2]]), II,
        names=("triangles[0]", "-2")),
    Bad("decomposition-triangles-float", lambda _: ap.model.scene.convex_decomposition(TETRA, [[0.0, 1.0, 2.0]]), II,
        names=("triangles", "integer")),
    Bad("search-at-1e12", lambda _: ap.search.improved_astar(
        ap.Scene([ap.Box(center=[1e12, 0, 0], size=[1e9, 1e9, 1e9])]), [1e12 - 1e9, 0, 0], [1e12 + 1e9, 0, 0], step=1e8, goal_tolerance=1e8),
        status=SearchStatus.SUCCESS),
    Bad("grid-search-to-1e12-in-empty-scene",
        lambda _: ap.search.grid_astar(EMPTY, [0, 0, 0], [1e12, 0, 0], max_nodes=1_000), status=SearchStatus.NODE_LIMIT),
    # --- search settings ---------------------------------------------------------------------
    Bad("step-zero", lambda _: ap.search.grid_astar(SCENE, [0, 0, 0], [1, 1, 1], step=0), II, names=("step", "0")),
    Bad("step-negative", lambda _: ap.search.improved_astar(SCENE, [0, 0, 0], [1, 1, 1], step=-1.5), II, names=("step", "-1.5")),
    Bad("tolerance-zero", lambda _: ap.search.improved_astar(SCENE, [0, 0, 0], [1, 1, 1], goal_tolerance=0.0), II,
        names=("goal_tolerance", "0.0")),
    Bad("tolerance-negative", lambda _: ap.search.grid_astar(SCENE, [0, 0, 0], [1, 1, 1], goal_tolerance=-0.5), II,
        names=("goal_tolerance", "-0.5")),
    Bad("max-nodes-zero", lambda _: ap.search.grid_astar(SCENE, [0, 0, 0], [1, 1, 1], max_nodes=0), II, names=("max_nodes", "0")),
    Bad("max-nodes-float", lambda _: ap.search.grid_astar(SCENE, [0, 0, 0], [1, 1, 1], max_nodes=2.5), II, names=("max_nodes", "2.5")),
    Bad("time-limit-zero", lambda _: ap.search.improved_astar(SCENE, [0, 0, 0], [1, 1, 1], time_limit_secs=0), II,
        names=("time_limit_secs", "0")),
    Bad("core-time-limit-nan", lambda _: ap._core.grid_astar(SCENE._core, np.zeros(3), np.ones(3), 1.0, 1.0, 10, math.nan, False), II,
        names=("time_limit_secs", "NaN")),
    Bad("core-max-nodes-zero", lambda _: ap._core.improved_astar(SCENE._core, np.zeros(3), np.ones(3), 1.0, 1.0, 0, 1.0), II,
        names=("max_nodes", "0")),
    Bad("plan-step-zero", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=GOAL_OK, settings=settings_with(step_m=0.0)), II,
        names=("step_m", "0.0")),
    Bad("plan-tolerance-negative",
        lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=GOAL_OK, settings=settings_with(goal_tolerance_m=-0.01)), II,
        names=("goal_tolerance_m", "-0.01")),
    Bad("plan-max-nodes-zero", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=GOAL_OK, settings=settings_with(max_nodes=0)),
        II, names=("max_nodes", "0")),
    Bad("plan-time-limit-zero",
        lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=GOAL_OK, settings=settings_with(time_limit_secs=0.0)), II,
        names=("time_limit_secs", "0.0")),
    Bad("plan-trajectory-step-zero",
        lambda _: ap.plan(UR5, EMPTY, start=np.zeros(6), goal=np.full(6, 0.3), settings=settings_with(trajectory_step_rad=0.0)), II,
        names=("smoothing.sample_step_rad", "0.0")),
    Bad("plan-ik-step-tiny", lambda _: ap.plan(UR5, EMPTY, start=np.zeros(6), goal=UR5.fk(np.full(6, 0.3)),
                                               settings=settings_with(ik_step_m=1e-12)),
        status=PlanStatus.NODE_LIMIT, names=("ik_step_m", "1e-12", "max_nodes")),
    Bad("jia-time-limit-zero", lambda _: ap.baselines.jia_astar(UR5, EMPTY, np.zeros(6), np.full(6, 0.3),
                                                                settings=settings_with(time_limit_secs=0.0)), II,
        names=("time_limit_secs", "0.0")),
    Bad("jia-max-nodes-zero", lambda _: ap.baselines.jia_astar(UR5, EMPTY, np.zeros(6), np.full(6, 0.3),
                                                               settings=settings_with(max_nodes=0)), II, names=("max_nodes", "0")),
    Bad("jia-validation-step-zero", lambda _: ap.baselines.jia_astar(UR5, EMPTY, np.zeros(6), np.full(6, 0.3),
                                                                     settings=settings_with(validation_joint_step_rad=0.0)), II,
        names=("joint_step_rad", "0.0")),
    Bad("jia-step-nan", lambda _: ap.baselines.jia_astar(UR5, EMPTY, np.zeros(6), np.full(6, 0.3), step_rad=math.nan), II,
        names=("jia.step_rad", "NaN")),
    # --- planning outcomes are statuses ------------------------------------------------------
    Bad("search-start-inside", lambda _: ap.search.grid_astar(SCENE, [0.5, 0, 0.3], [2, 2, 2]), status=SearchStatus.START_IN_COLLISION),
    Bad("search-goal-inside", lambda _: ap.search.improved_astar(SCENE, [2, 2, 2], [0.5, 0, 0.3]), status=SearchStatus.GOAL_IN_COLLISION),
    Bad("search-goal-enclosed", lambda _: ap.search.improved_astar(sealed([10, 10, 10]), [0, 0, 0], [10, 10, 10]),
        status=SearchStatus.NO_PATH),
    Bad("grid-goal-enclosed", lambda _: ap.search.grid_astar(sealed([10, 10, 10]), [0, 0, 0], [10, 10, 10], step=0.5),
        status=SearchStatus.NO_PATH),
    Bad("plan-start-inside", lambda _: ap.plan(UR5, in_a_box_at(Q_OK), start=Q_OK, goal=np.zeros(6), settings=FAST),
        status=PlanStatus.START_IN_COLLISION, names=("start", "0.3, -1.2", "in contact with obstacle 0", "signed distance")),
    Bad("plan-goal-inside", lambda _: ap.plan(UR5, in_a_box_at(Q_OK), start=np.zeros(6), goal=UR5.fk(Q_OK), settings=FAST),
        status=PlanStatus.GOAL_IN_COLLISION, names=("IK solutions of the goal pose", "in contact with obstacle 0")),
    Bad("plan-goal-out-of-reach",
        lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=ap.pose_from_xyz_rpy([5.0, 0, 0.3], [np.pi, 0, 0]), settings=FAST),
        status=PlanStatus.GOAL_UNREACHABLE, names=("goal pose", "5.0000", "reach")),
    Bad("plan-start-q-outside-limits", lambda _: ap.plan(UR5, SCENE, start=[10, 0, 0, 0, 0, 0], goal=GOAL_OK, settings=FAST),
        status=PlanStatus.START_OUT_OF_LIMITS, names=("start", "10.0", "shoulder_pan_joint")),
    Bad("plan-goal-q-outside-limits", lambda _: ap.plan(UR5, SCENE, start=np.zeros(6), goal=[0, 0, 0, 0, 0, 20], settings=FAST),
        status=PlanStatus.GOAL_OUT_OF_LIMITS, names=("goal", "20.0", "wrist_3_joint")),
    Bad("plan-ik-no-solution",
        lambda _: ap.plan(UR5, EMPTY, start=np.zeros(6), goal=ap.pose_from_xyz_rpy([0, 0, 0.6], [np.pi, 0, 0]), settings=FAST),
        status=PlanStatus.IK_NO_SOLUTION, names=("goal pose", "0.6000", "no IK solution")),
    Bad("plan-start-pose-no-ik",
        lambda _: ap.plan(UR5, EMPTY, start=ap.pose_from_xyz_rpy([5, 0, 0], [0, 0, 0]), goal=np.zeros(6), settings=FAST),
        status=PlanStatus.IK_NO_SOLUTION, names=("start pose", "5.0000")),
    # --- URDFs -------------------------------------------------------------------------------
    Bad("urdf-malformed-xml", lambda _: ap.Robot.from_urdf("<robot><link name='a'>", base_link="a", flange_link="b"), RE,
        names=("malformed URDF",)),
    Bad("urdf-missing-link", lambda _: ap.Robot.from_urdf(ap.robots.data_text("ur5.urdf"), base_link="base_link", flange_link="hand"),
        RE, names=("flange_link", "'hand'")),
    Bad("urdf-three-joint-chain",
        lambda _: ap.Robot.from_urdf(ap.robots.data_text("ur5.urdf"), base_link="base_link", flange_link="forearm_link"), RE,
        names=("'forearm_link'", "3 revolute joints", "expected 6")),
    Bad("urdf-prismatic-joint", lambda _: ap.Robot.from_urdf(
        ap.robots.data_text("ur5.urdf").replace('name="elbow_joint" type="revolute"', 'name="elbow_joint" type="prismatic"'),
        base_link="base_link", flange_link="wrist_3_link"), RE, names=("elbow_joint",)),
    Bad("urdf-missing-file", lambda tmp: ap.Robot.from_urdf(tmp / "nope.urdf", base_link="a", flange_link="b"), II,
        names=("urdf", "nope.urdf")),
    # --- scene files -------------------------------------------------------------------------
    Bad("file-wrong-type", lambda tmp: load_scene_file(scene_file(tmp, {"obstacles": [{"type": "box", "center": "here", "size": [1, 1, 1]}]})),
        SE, names=("scene.json", "obstacles[0].center", "'here'")),
    Bad("file-unknown-kind", lambda tmp: load_scene_file(scene_file(tmp, {"obstacles": [{"type": "torus", "center": [0, 0, 0]}]})),
        SE, names=("scene.json", "obstacles[0]", "'torus'")),
    Bad("file-units-feet", lambda tmp: load_scene_file(scene_file(tmp, {"units": "ft", "obstacles": []})), SE,
        names=("scene.json", "units", "'ft'")),
    Bad("file-units-cm", lambda tmp: load_scene_file(scene_file(tmp, {"units": "cm", "obstacles": []})), SE,
        names=("units", "'cm'")),
    Bad("file-inflation-text", lambda tmp: load_scene_file(scene_file(tmp, {"inflation": "big", "obstacles": []})), SE,
        names=("inflation", "'big'")),
    Bad("file-obstacles-not-a-list", lambda tmp: load_scene_file(scene_file(tmp, {"obstacles": {"type": "box"}})), SE,
        names=("obstacles", "{'type': 'box'}")),
    Bad("file-yaml-nan", lambda tmp: load_scene_file(
        scene_file(tmp, "obstacles:\n  - {type: box, center: [.nan, 0, 0], size: [1, 1, 1]}\n", "nan.yaml")), SE,
        names=("nan.yaml", "obstacles[0]", "Box.center", "nan")),
    Bad("file-moveit-primitives-not-a-list", lambda tmp: load_scene_file(scene_file(
        tmp, {"world": {"collision_objects": [{"id": "a", "primitives": True}]}})), SE,
        names=("scene.json", "collision_objects[0].primitives", "True")),
    Bad("file-moveit-position-overflow", lambda tmp: load_scene_file(scene_file(
        tmp, "world:\n  collision_objects:\n    - id: a\n      primitives: [{type: box, dimensions: [1, 1, 1]}]\n"
             "      primitive_poses: [{position: {x: 1" + "0" * 400 + ", y: 0, z: 0}}]\n", "big.yaml")), SE,
        names=("big.yaml", "primitive_poses[0]")),
    Bad("file-zero-size", lambda tmp: load_scene_file(
        scene_file(tmp, {"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 0, 1]}]})), SE,
        names=("obstacles[0].size[1]", "0")),
]


def test_catalogue_is_large_and_unique():
    ids = [b.id for b in CATALOGUE]
    assert len(ids) == len(set(ids))
    assert len(CATALOGUE) >= 30


@pytest.mark.parametrize("bad", CATALOGUE, ids=[b.id for b in CATALOGUE])
def test_bad_input(bad: Bad, tmp_path: Path) -> None:
    if bad.raises is not None:
        with pytest.raises(Exception) as info:
            bad.call(tmp_path)
        assert type(info.value) is bad.raises, f"{type(info.value).__name__}: {info.value}"
        assert isinstance(info.value, errors.ArmplanError)
        assert isinstance(info.value, ValueError)  # every armplan input error is also a ValueError
        message = str(info.value)
    else:
        result = bad.call(tmp_path)
        assert result.status is bad.status, (result.status, getattr(result, "message", ""))
        pts = result.points if hasattr(result, "points") else result.q_path
        if bad.status in (SearchStatus.SUCCESS, PlanStatus.SUCCESS):
            assert result and len(pts) >= 2
        else:
            assert not result, "a failed outcome must be falsy"
            assert len(pts) == 0, "no path is ever returned with a failure"
        message = getattr(result, "message", "")
    for name in bad.names:
        assert name in message, f"{name!r} not in message {message!r}"


def test_nearly_orthonormal_pose_accepted_by_the_check_is_solved():
    """Regression: a pose whose rotation block is orthonormal to 3e-7 (inside the documented
    1e-6) passed the matrix check and was then rejected by the IK ('rotation quaternion must
    have unit norm')."""
    t = UR5.fk(Q_OK).copy()
    t[:3, :3] *= 1 + 3e-7
    sols = UR5.ik(t, q_near=Q_OK)
    assert len(sols) and np.abs(sols[0] - Q_OK).max() < 1e-5
    assert ap.plan(UR5, EMPTY, start=np.zeros(6), goal=t, settings=FAST)


def test_valid_joint_query_never_raises_from_inside_the_planner():
    """Regression (found by tests/test_invariant.py): the planner's running orientation offset
    drifted off unit norm and its own IK call raised InvalidInputError('world_from_flange ...
    unit norm') for a perfectly valid joint-space query. Valid input gives a status, never an
    exception."""
    boxes = [
        ap.Box(center=(-0.2275407797921866, -0.5403838952262621, 0.08513612006894188),
               size=(0.18942664763852674, 0.20128906640029964, 0.10927292058737673), rpy=(0.0, 0.0, 0.8547719235676849)),
        ap.Box(center=(0.2600461941996225, -0.17835861554844798, 0.46236669028470134),
               size=(0.10068370541260181, 0.1196429803810776, 0.17190991276217288), rpy=(0.0, 0.0, 0.5648448151885268)),
        ap.Box(center=(0.09952467770860862, 0.3557256404952571, 0.0640234206215033),
               size=(0.24394493482815327, 0.09047239163472275, 0.1007096285338188), rpy=(0.0, 0.0, -1.883067203990232)),
        ap.Box(center=(0.17006210208299027, -0.7265365189192332, 0.4842338195910536),
               size=(0.24812683048873296, 0.24001357115240524, 0.05846996581137931), rpy=(0.0, 0.0, 0.13310342998891578)),
    ]
    start = [-0.5346455009533315, 1.7550529711641216, -2.0377479199581137, 0.8773049074528378, 1.3750089993654404,
             0.10266737428264294]
    goal = [0.6593329335465845, -2.6775575924916017, -0.018655915600615636, -2.8307512886219546, 0.30720890545414736,
            -1.9763477322520706]
    settings = ap.PlannerSettings(clearance_m=0.015, time_limit_secs=1.0, max_nodes=20_000)
    r = ap.plan(UR5, ap.Scene(boxes), start=start, goal=goal, settings=settings)
    assert isinstance(r.status, PlanStatus)


def test_huge_finite_segment_gives_a_distance_not_a_panic():
    """Regression (cargo fuzz, segment_kernels): parry's GJK asserted `denom != 0.0` on a
    segment reaching 1e294, a PanicException from Python. Such coordinates are now refused at
    the core's door (±1e15) with a typed error naming the argument; the Rust kernel's own guard
    is covered by the Rust regression test."""
    scene = ap.Scene([ap.Box(center=[1.0, 1.0, -0.1], size=[12.8, 4.75, 12.8], rpy=[-0.025, -2.275, 2.525])])
    p0 = np.array([-9.165493702050547e151, -1.2375769169357085e294, 1.0655661574639008e-255])
    with pytest.raises(ap.InvalidInputError, match=r"p0\[0\].*within ±1e15.*-9\.16"):
        scene.distance_to_segments(p0[None], np.zeros((1, 3)))
    assert scene.distance_to_segment([1e12, 0, 0], [1e12, 1, 0]) > 0.5e12
