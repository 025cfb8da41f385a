"""A scene's allowed-collision matrix (issue 11 item 5): the contacts it allows are measured by no
stage of a plan, and nothing else is: a base resting on its pedestal plans, the forearm through
that same pedestal still fails, and a MoveIt scene file with the matrix plans as the independent
checker (tests/oracle, MoveIt's semantics read from the file itself) judges it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

import armplan as ap
from armplan import batch
from oracle import default_checker
from oracle.capsules import CapsuleChecker, load_capsule_model

QS = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])
QG = np.array([1.5, -1.0, 0.8, -1.2, -1.57, 0.0])
#: under the built-in UR5's base sphere (bottom at z = -0.089 m), 4 cm into it; 2 cm below the shoulder
PEDESTAL = ap.Box(center=(0.0, 0.0, -0.35), size=(0.3, 0.3, 0.6), name="pedestal")
BASE_ON_PEDESTAL = ap.AllowedCollisionMatrix(("base_link", "pedestal"), ((False, True), (True, False)))


def forearm_box() -> ap.Box:
    """A 6 cm cube of the pedestal object where the straight QS -> QG motion takes the forearm."""
    frames = dict(zip(ap.robots.ur5().link_names, ap.robots.ur5().link_frames((QS + QG) / 2)))
    mid = (frames["forearm_link"][:3, 3] + frames["wrist_1_link"][:3, 3]) / 2
    return ap.Box(center=mid, size=(0.06, 0.06, 0.06), name="pedestal")


def core_check(robot: ap.Robot, scene: ap.Scene, q_path) -> tuple:
    return ap._core.validate_q_path(robot._core, scene._core, np.atleast_2d(q_path), 0.0, 0.005, 0.002)


def test_a_base_on_an_allowed_pedestal_plans_and_without_the_entry_is_start_in_collision():
    robot = ap.robots.ur5()
    allowed = ap.Scene([PEDESTAL], allowed_collision_matrix=BASE_ON_PEDESTAL)
    res = ap.plan(robot, allowed, start=QS, goal=QG)
    assert res, res.message
    assert res.stats.allowed_contacts == (("base_link", "pedestal"),)
    assert allowed.allowed_contacts(robot) == [("base_link", "pedestal")]
    assert res.stats.clearance_m == res.stats.requested_clearance_m, "the allowed contact lowers no clearance"
    bare = ap.Scene([PEDESTAL])
    res = ap.plan(robot, bare, start=QS, goal=QG)
    assert res.status is ap.PlanStatus.START_IN_COLLISION
    assert "'base_link'" in res.message and "'pedestal'" in res.message and "contact" in res.message
    assert res.stats.allowed_contacts == ()


def test_an_allowed_pair_masks_no_other_link_touching_the_same_object():
    robot = ap.robots.ur5()
    box = forearm_box()
    scene = ap.Scene([PEDESTAL, box], allowed_collision_matrix=BASE_ON_PEDESTAL)
    ok, bad, _, _, fault = core_check(robot, scene, [QS, QG])
    assert not ok and bad == 0
    assert fault.obstacle == 1 and robot.link_names[fault.links[0]] in ("forearm_link", "wrist_1_link")
    res = ap.plan(robot, scene, start=QS, goal=QG)
    assert res, res.message
    # Independently (tests/oracle/capsules.py): every capsule clears the forearm's cube, and every
    # capsule but the base's clears the pedestal, along the whole trajectory.
    model = load_capsule_model("ur5_capsules.json")
    keep = np.array([link != "base_link" for link in model.cap_links])
    no_base = dataclasses.replace(model, cap_links=[n for n, k in zip(model.cap_links, keep) if k],
                                  cap_p0=model.cap_p0[keep], cap_p1=model.cap_p1[keep],
                                  cap_radius=model.cap_radius[keep])
    clearance = res.stats.clearance_m
    for m, boxes in ((model, (box,)), (no_base, (PEDESTAL, box))):
        c = CapsuleChecker(m, boxes, []).check_path(res.trajectory, 0.001)
        assert not c.violations(clearance - 1e-9), c.violations(clearance - 1e-9)


def test_a_name_the_robot_and_the_scene_do_not_know_is_an_error_naming_it():
    typo = ap.AllowedCollisionMatrix(("base_lnik", "pedestal"), ((False, True), (True, False)))
    scene = ap.Scene([PEDESTAL], allowed_collision_matrix=typo)
    with pytest.raises(ap.InvalidInputError, match="base_lnik"):
        ap.plan(ap.robots.ur5(), scene, start=QS, goal=QG)
    with pytest.raises(ap.InvalidInputError, match="allowed_collision_matrix"):
        scene.allowed_contacts(ap.robots.ur5())
    # A name in the matrix that allows nothing changes nothing.
    harmless = ap.AllowedCollisionMatrix(("base_lnik", "pedestal"), ((False, False), (False, False)))
    res = ap.plan(ap.robots.ur5(), ap.Scene([PEDESTAL], allowed_collision_matrix=harmless), start=QS, goal=QG)
    assert res.status is ap.PlanStatus.START_IN_COLLISION


def test_a_matrix_that_is_not_square_is_refused_naming_the_row():
    with pytest.raises(ap.InvalidInputError, match=r"entry_values\[1\]"):
        ap.AllowedCollisionMatrix(("a", "b"), ((False, True), (True,)))
    with pytest.raises(ap.InvalidInputError, match="allowed_collision_matrix must be"):
        ap.Scene([PEDESTAL], allowed_collision_matrix={"entry_names": []})  # type: ignore[arg-type]


def test_default_entries_decide_as_moveit_does():
    robot = ap.robots.ur5()
    everything = ap.AllowedCollisionMatrix(default_entry_names=("pedestal",), default_entry_values=(True,))
    pairs = ap.Scene([PEDESTAL], allowed_collision_matrix=everything).allowed_contacts(robot)
    assert pairs == [(link, "pedestal") for link in dict.fromkeys(c.link for c in robot.capsules)]
    # An explicit false entry wins over a default; two defaults must both allow.
    acm = ap.AllowedCollisionMatrix(("base_link", "pedestal"), ((False, False), (False, False)),
                                    ("pedestal", "base_link"), (True, False))
    assert not acm.is_allowed("base_link", "pedestal") and acm.is_allowed("pedestal", "forearm_link")
    assert not acm.is_allowed("base_link", "forearm_link")
    res = ap.plan(robot, ap.Scene([PEDESTAL], allowed_collision_matrix=acm), start=QS, goal=QG)
    assert res.status is ap.PlanStatus.START_IN_COLLISION and "'base_link'" in res.message


def test_link_link_entries_merge_with_the_robots_matrix():
    robot = ap.robots.ur5_robotiq()
    folded = np.array([0.0, -1.57, 3.1, 0.0, 0.0, 0.0])
    ok, _, _, _, fault = core_check(robot, ap.Scene(), folded)
    assert not ok and fault.kind.name == "SELF_COLLISION"
    names = robot.collision_link_names
    ok2, _, _, _, _ = core_check(robot, ap.Scene(), np.zeros(6))
    assert ok2
    # Allow every link pair the folded state brings into contact: it becomes valid.
    pairs = set()
    for _ in range(len(robot.collision_pairs)):
        acm = ap.AllowedCollisionMatrix(tuple(names), tuple(tuple(frozenset((a, b)) in pairs for b in names)
                                                              for a in names))
        scene = ap.Scene(allowed_collision_matrix=acm)
        ok, _, _, _, fault = core_check(robot, scene, folded)
        if ok:
            break
        assert fault.kind.name == "SELF_COLLISION", fault
        a, b = (names[i] for i in _collision_links(robot, folded, scene))
        pairs.add(frozenset((a, b)))
    assert ok and pairs
    assert {frozenset(p) for p in scene.allowed_contacts(robot)} == pairs


def _collision_links(robot: ap.Robot, q, scene: ap.Scene) -> tuple[int, int]:
    """The collision links of a self-collision fault (the core's message names them)."""
    res = ap.plan(robot, scene, start=q, goal=q)
    names = robot.collision_link_names
    found = [i for i, n in enumerate(names) if f"'{n}'" in res.message]
    assert len(found) == 2, res.message
    return found[0], found[1]


QS_MESH = [-1.0, -1.4, 1.3, -1.5, -1.57, 0.0]


def moveit_scene_doc(acm: bool) -> dict:
    """The UR5 + Robotiq on its full-height pedestal (touching the base, as in MotionBenchMaker's
    scenes) beside a table, in the YAML lists form."""
    names = ["base_link", "shoulder_link", "pedestal"]
    doc = {
        "name": "pedestal_table",
        "robot_model_name": "ur5_robotiq85",
        "robot_state": {"joint_state": {"name": list(default_checker().model.joint_names), "position": QS_MESH}},
        "world": {"collision_objects": [
            {"id": "pedestal", "header": {"frame_id": "world"},
             "primitives": [{"type": "box", "dimensions": [0.4, 0.4, 0.9144]}],
             "primitive_poses": [{"position": [0, 0, 0.4572], "orientation": [0, 0, 0, 1]}]},
            {"id": "table", "header": {"frame_id": "world"},
             "primitives": [{"type": "box", "dimensions": [0.6, 0.8, 0.04]}],
             "primitive_poses": [{"position": [0.75, 0.0, 0.78], "orientation": [0, 0, 0, 1]}]},
        ]},
    }
    if acm:
        doc["allowed_collision_matrix"] = {
            "entry_names": names,
            "entry_values": [[False, False, True], [False, False, True], [True, True, False]],
        }
    return doc


def test_a_moveit_file_with_the_matrix_loads_plans_and_the_oracle_agrees(tmp_path):
    robot = ap.robots.ur5_robotiq()
    qg = np.array([1.2, -1.2, 1.1, -1.4, -1.57, 0.3])
    path = tmp_path / "pedestal_table.scene.yaml"
    doc = moveit_scene_doc(acm=True)
    path.write_text(yaml.safe_dump(doc, default_flow_style=None, sort_keys=False), encoding="utf-8")
    loaded = ap.io.read_planning_scene(path, robot=robot)
    qs = loaded.start_q
    assert loaded.acm.is_allowed("base_link", "pedestal") and not loaded.acm.is_allowed("forearm_link", "pedestal")
    assert ap.Scene.from_file(path).allowed_collision_matrix == loaded.acm
    assert default_checker().check_state(qs, doc).ok and default_checker().check_state(qg, doc).ok
    res = ap.plan(robot, loaded.scene, start=qs, goal=qg)
    assert res, res.message
    assert set(res.stats.allowed_contacts) == {("base_link", "pedestal"), ("shoulder_link", "pedestal")}
    rep = default_checker().check_path(res.trajectory, doc, resolution_rad=0.002)
    assert rep.ok, rep
    # Without the matrix both the planner and the oracle find the base in the pedestal.
    bare = moveit_scene_doc(acm=False)
    path.write_text(yaml.safe_dump(bare, default_flow_style=None, sort_keys=False), encoding="utf-8")
    res = ap.plan(robot, ap.Scene.from_file(path), start=qs, goal=qg)
    assert res.status is ap.PlanStatus.START_IN_COLLISION and "'pedestal'" in res.message
    rep = default_checker().check_state(qs, bare)
    assert not rep.ok and "pedestal" in rep.first_collision.pair


def test_the_matrix_travels_with_the_scene():
    scene = ap.Scene([PEDESTAL], allowed_collision_matrix=BASE_ON_PEDESTAL)
    assert scene.with_inflation(0.01).allowed_collision_matrix == BASE_ON_PEDESTAL
    rebuilt = batch._rebuild_scene(batch._scene_spec(scene))
    assert rebuilt.allowed_collision_matrix == BASE_ON_PEDESTAL
    assert scene.digest() != ap.Scene([PEDESTAL]).digest()
    results = ap.plan_many(ap.robots.ur5(), scene, [(QS, QG)], workers=1, progress=False)
    assert results[0] and results[0].stats.allowed_contacts == (("base_link", "pedestal"),)
