"""Objects attached to the robot (MoveIt's robot_state.attached_collision_objects): a part held in
the gripper is part of the robot for planning, for validation and for the independent oracle."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import armplan as ap
from armplan.robots import data_path

URDF = data_path("ur5_robotiq/ur5_robotiq.urdf")
Q = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])
#: A 30 cm rod held between the fingers along tool0's z (fingertips at z = 0.19 m): 0.20 .. 0.50 m.
ROD_CENTER_Z_M, ROD_SIZE_M = 0.35, (0.03, 0.03, 0.30)
TOUCH = ["robotiq_85_left_finger_tip_link", "robotiq_85_right_finger_tip_link"]


@pytest.fixture(scope="module")
def robot() -> ap.Robot:
    return ap.Robot.from_urdf(URDF)


def _quat_xyzw(rot: np.ndarray) -> list[float]:
    from scipy.spatial.transform import Rotation

    return [float(v) for v in Rotation.from_matrix(rot).as_quat()]


def _scene_doc(robot: ap.Robot, q: np.ndarray, *, attached: bool) -> dict:
    """A shelf board across the rod's far end at `q` (clear of the bare robot), in MoveIt's YAML form."""
    world_from_tool = robot.fk(q)
    board_center = world_from_tool[:3, :3] @ [0.0, 0.0, 0.46] + world_from_tool[:3, 3]
    doc: dict = {
        "name": "held_rod",
        "robot_state": {"joint_state": {"name": robot.joint_names, "position": [float(v) for v in q]},
                        "attached_collision_objects": []},
        "world": {"collision_objects": [{
            "id": "board", "header": {"frame_id": "world"}, "operation": 0,
            "pose": {"position": [float(v) for v in board_center], "orientation": _quat_xyzw(world_from_tool[:3, :3])},
            "primitives": [{"type": 1, "dimensions": [0.5, 0.5, 0.02]}],
            "primitive_poses": [{"position": [0.0, 0.0, 0.0], "orientation": [0.0, 0.0, 0.0, 1.0]}],
        }]},
    }
    if attached:
        doc["robot_state"]["attached_collision_objects"].append({
            "link_name": "tool0", "touch_links": TOUCH, "weight": 0.2,
            "object": {"id": "rod", "header": {"frame_id": "tool0"}, "operation": 0,
                       "primitives": [{"type": 1, "dimensions": list(ROD_SIZE_M)}],
                       "primitive_poses": [{"position": [0.0, 0.0, ROD_CENTER_Z_M], "orientation": [0, 0, 0, 1]}]},
        })
    return doc


def _write(tmp_path: Path, doc: dict) -> Path:
    path = tmp_path / f"{doc['name']}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def _free(robot: ap.Robot, scene: ap.Scene, q: np.ndarray) -> bool:
    ok, *_ = ap.planning.planner.validate_q_path(robot, scene, np.asarray(q, float)[None], clearance_m=0.0)
    return bool(ok)


def test_a_held_rod_that_would_hit_the_shelf_board_refuses_the_state(robot: ap.Robot, tmp_path: Path) -> None:
    from oracle import default_checker

    doc = _scene_doc(robot, Q, attached=True)
    loaded = ap.io.read_planning_scene(_write(tmp_path, doc), robot=robot)
    (rod,) = loaded.attached
    assert rod.link_name == "tool0" and rod.touch_links == tuple(TOUCH)
    held = loaded.robot_with_attached(robot)
    assert "rod" in held.collision_link_names and "rod" not in robot.collision_link_names
    pairs = {frozenset(p) for p in held.collision_pairs}
    assert frozenset(("rod", "upper_arm_link")) in pairs
    assert not any(frozenset(("rod", t)) in pairs for t in TOUCH)
    # The bare robot clears the board; holding the rod it does not, for armplan and for the oracle.
    assert _free(robot, loaded.scene, Q)
    assert not _free(held, loaded.scene, Q)
    res = ap.plan(held, loaded.scene, start=Q, goal=Q + np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.0]))
    assert res.status is ap.PlanStatus.START_IN_COLLISION, res.message
    nearest = held.clearance(Q, loaded.scene)[0]  # the exact shapes name the culprit
    assert nearest["link"] == "rod" and nearest["other_kind"] == "obstacle" and nearest["distance_m"] < 0
    assert all(r["distance_m"] > 0 for r in robot.clearance(Q, loaded.scene))
    checker = default_checker()
    assert checker.check_state(Q, _scene_doc(robot, Q, attached=False)).ok
    verdict = checker.check_state(Q, doc)
    assert not verdict.ok and verdict.first_collision is not None and "rod" in verdict.first_collision.pair
    # Turned away from the board the held rod is free again.
    away = Q + np.array([0.8, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert _free(held, loaded.scene, away) and checker.check_state(away, doc).ok


def test_a_plan_holding_the_rod_keeps_it_clear_of_the_board(robot: ap.Robot, tmp_path: Path) -> None:
    """Around the board, from one side to the other: what armplan returns holding the rod, the
    oracle (told of the rod by the same scene file) finds free at 0.001 rad."""
    from oracle import default_checker

    start = Q + np.array([0.8, 0.0, 0.0, 0.0, 0.0, 0.0])
    goal = Q + np.array([-0.8, 0.0, 0.0, 0.0, 0.0, 0.0])
    doc = _scene_doc(robot, Q, attached=True)
    loaded = ap.io.read_planning_scene(_write(tmp_path, doc), robot=robot)
    held = loaded.robot_with_attached(robot)
    res = ap.plan(held, loaded.scene, start=start, goal=goal)
    assert res, (res.status, res.message)
    verdict = default_checker().check_path(res.trajectory, doc, resolution_rad=0.001)
    assert verdict.ok, verdict.first_collision


def test_bad_attachments_are_typed_errors_naming_the_field(robot: ap.Robot) -> None:
    rod = ap.Box(center=(0.0, 0.0, ROD_CENTER_Z_M), size=ROD_SIZE_M)
    with pytest.raises(ap.InvalidInputError, match='invalid link: .*"no_such_link"'):
        robot.with_attached("no_such_link", [rod])
    with pytest.raises(ap.InvalidInputError, match=r'touch_links\[0\].*"nope"'):
        robot.with_attached("tool0", [rod], touch_links=["nope"])
    with pytest.raises(ap.InvalidInputError, match='invalid name: .*"ee_link"'):
        robot.with_attached("tool0", [rod], name="ee_link")
    with pytest.raises(ap.InvalidInputError, match="shapes"):
        robot.with_attached("tool0", [])
    with pytest.raises(ap.InvalidInputError, match="HalfSpace"):
        robot.with_attached("tool0", [ap.HalfSpace(normal=(0, 0, 1), offset=0.0)])
    with pytest.raises(ap.InvalidInputError, match="mesh collision model"):
        ap.robots.ur5().with_attached("tool0", [rod])
    # The original is unchanged (a new Robot is returned).
    held = robot.with_attached("tool0", rod, name="rod")
    assert "rod" in held.collision_link_names and "rod" not in robot.collision_link_names
