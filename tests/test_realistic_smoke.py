"""The realistic benchmark's problems (benches/realistic_scenes.py), one per family, end to end:
free starts and goals, MoveIt scene files that parse, armplan's successes independently valid."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

BENCHES = Path(__file__).resolve().parents[1] / "benches"
sys.path.insert(0, str(BENCHES))

import realistic  # noqa: E402  (benches/realistic.py: the planners' robot and scene)
import realistic_scenes as rs  # noqa: E402
from oracle import default_checker  # noqa: E402

import armplan as ap  # noqa: E402

SEED = 7


@pytest.fixture(scope="module")
def problems(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[rs.Problem, Path, Path]]:
    out = tmp_path_factory.mktemp("realistic")
    made = []
    for family in rs.FAMILIES:
        p = rs.generate(family, 0, SEED)
        made.append((p, *rs.write_problem(p, out)))
    return made


def test_generation_is_deterministic_in_the_seed(problems):
    p0 = problems[0][0]
    again = rs.generate(p0.family, 0, SEED)
    assert np.array_equal(again.start_q, p0.start_q) and np.array_equal(again.goal_q, p0.goal_q)
    assert again.scene_spec() == p0.scene_spec()


def test_every_start_and_goal_is_free_for_the_meshes(problems):
    checker = default_checker()
    for p, scene_path, _ in problems:
        for q in (p.start_q, p.goal_q):
            rep = checker.check_state(q, scene_path)
            assert rep.ok, f"{p.name}: {rep.first_collision}"


#: bookshelf_tall #45 of seed 0 before the generator tested for a blocked lift slice: the arm folded back
#: over the pedestal at the start, reaching into a shelf in front at the goal
FOLDED_BACK_Q = np.array([0.469, 2.91, -0.911, 1.143, 1.24, -1.571])
IN_FRONT_Q = np.array([0.534, -2.678, -1.402, 0.938, 1.175, -1.571])


def test_a_start_cut_off_by_the_pedestal_is_found_and_every_pan_there_touches():
    scene = rs.moveit_scene("pedestal_only", [rs.pedestal()], np.zeros(6))
    lift = rs.blocking_lift(FOLDED_BACK_Q, IN_FRONT_Q, scene)
    assert lift is not None and IN_FRONT_Q[1] < lift < FOLDED_BACK_Q[1]
    # the whole robot (not only the two bodies the test looks at) touches there, whatever the other joints
    rng = np.random.default_rng(3)
    checker = default_checker()
    for pan in np.linspace(-np.pi, np.pi, 24):
        q = np.concatenate([[pan, lift], rng.uniform(-np.pi, np.pi, 4)])
        assert not checker.check_state(q, scene).ok, q
    # the way down the front is open, and so is a problem that stays in front
    assert rs.blocking_lift(IN_FRONT_Q, np.array([0.0, -0.5, 1.0, -1.5, -1.5, 0.0]), scene) is None


def test_files_are_moveit_planning_scenes_with_start_and_goal(problems):
    for p, scene_path, json_path in problems:
        doc = yaml.safe_load(scene_path.read_text())
        assert doc["name"] == p.name and doc["robot_model_name"] == "ur5_robotiq85"
        assert doc["robot_state"]["joint_state"]["name"][0] == "shoulder_pan_joint"
        objects = doc["world"]["collision_objects"]
        assert {o["id"] for o in objects} >= {"pedestal"} and len(objects) >= 2
        for o in objects:
            assert o["header"]["frame_id"] == "world"
            assert len(o["pose"]["position"]) == 3 and len(o["pose"]["orientation"]) == 4
            assert len(o["primitives"]) == len(o["primitive_poses"]) >= 1
            for prim, pose in zip(o["primitives"], o["primitive_poses"]):
                assert prim["type"] in ("box", "cylinder") and all(d > 0 for d in prim["dimensions"])
                assert np.linalg.norm(pose["orientation"]) == pytest.approx(1.0)
        acm = doc["allowed_collision_matrix"]
        assert len(acm["entry_values"]) == len(acm["entry_names"])
        meta = json.loads(json_path.read_text())
        assert meta["scene"] == scene_path.name
        np.testing.assert_array_equal(meta["start_q"], p.start_q)
        np.testing.assert_array_equal(meta["goal_q"], p.goal_q)
        # the start is in the scene file too, as MoveIt's robot_state
        np.testing.assert_array_equal(doc["robot_state"]["joint_state"]["position"], p.start_q)


def test_grasp_poses_are_reached_by_the_goal_state(problems):
    """The goal joint vector puts the TCP where the family's grasp pose says (FK by the oracle)."""
    for p, _, _ in problems:
        tool0 = default_checker().model.link_poses(p.goal_q[None])["tool0"][0]
        tcp = tool0[:3, 3] + tool0[:3, 2] * rs.TCP_OFFSET_M
        np.testing.assert_allclose(tcp, p.world_from_tcp_goal[:3, 3], atol=1e-6)


def test_the_bench_robot_is_the_robot_the_checker_judges():
    """Same joints, base on the pedestal and flange as the oracle's own URDF reading (FK at a few states)."""
    robot = realistic.armplan_robot()
    model = default_checker().model
    assert list(robot.joint_names) == list(model.joint_names)
    qs = np.random.default_rng(SEED).uniform(-np.pi, np.pi, (5, 6))
    tool0 = model.link_poses(qs)["tool0"]
    for q, t in zip(qs, tool0):
        np.testing.assert_allclose(robot.fk(q), t, atol=1e-9)


def test_armplan_successes_pass_the_independent_check(problems):
    robot = realistic.armplan_robot()
    solved = 0
    for p, scene_path, _ in problems:
        res = ap.plan(robot, realistic.armplan_scene(scene_path, robot), start=p.start_q, goal=p.goal_q)
        if not res:
            continue
        solved += 1
        q = np.asarray(res.trajectory if len(res.trajectory) else res.q_path, float)
        rep = default_checker().check_path(q, scene_path, resolution_rad=0.001)
        assert rep.ok, f"{p.name}: {rep.first_collision or rep.limit_violation}"
    assert solved >= 1  # else this test checks nothing: the benchmark's figures say how many


def test_the_pedestal_reaches_the_base_and_only_the_matrix_allows_it(problems):
    """The pedestal column touches base_link (gap 0): without the file's allowed-collision matrix the
    oracle and armplan both find the start in contact; VAMP, which has no matrix, gets the scene less
    the pedestal and nothing else."""
    p, scene_path, _ = problems[0]
    top = max(s.xyz[2] + s.dims[2] / 2 for s in p.objects[0].solids)
    assert p.objects[0].id == "pedestal" and top == pytest.approx(rs.PEDESTAL_HEIGHT_M)
    bare = p.scene_spec()
    del bare["allowed_collision_matrix"]
    rep = default_checker().check_state(p.start_q, bare)
    assert not rep.ok and set(rep.first_collision.pair) & {"base_link", "shoulder_link"}
    robot = realistic.armplan_robot()
    scene = realistic.armplan_scene(scene_path, robot)
    assert set(scene.allowed_contacts(robot)) == {("base_link", "pedestal"), ("shoulder_link", "pedestal")}
    res = ap.plan(robot, ap.Scene(scene.obstacles), start=p.start_q, goal=p.goal_q)
    assert res.status is ap.PlanStatus.START_IN_COLLISION and "'pedestal'" in res.message
    assert realistic.objects_allowed_against_robot(p) == frozenset({"pedestal"})
