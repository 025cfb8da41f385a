"""Scene files: every shipped example loads; broken files name the file, the path and the value."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import armplan as ap
from armplan.io.scene_file import load_scene_file, parse_scene

EXAMPLES = Path(str(resources.files("armplan.data").joinpath("examples")))


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.name)
def test_every_example_loads(path):
    loaded = load_scene_file(path)
    assert len(loaded.scene) >= 2


def test_mm_units_are_converted_once():
    loaded = load_scene_file(EXAMPLES / "paper_case1.yaml")
    case = ap.paper.arm_cases()["case1"]
    np.testing.assert_allclose(loaded.start, case.start_pose, atol=1e-12)
    np.testing.assert_allclose(loaded.goal, case.goal_pose, atol=1e-12)
    assert loaded.robot == "aubo_i10"
    # The wall of case 1 is 0.5 x 0.1 x 0.45 m around (-0.72, 0.12, 0.225).
    assert loaded.scene.contains_point([-0.72, 0.12, 0.225])
    assert not loaded.scene.contains_point([-0.72, 0.18, 0.225])


def test_moveit_scene_composes_primitive_poses():
    loaded = load_scene_file(EXAMPLES / "moveit_table.yaml")
    scene = loaded.scene
    assert scene.contains_point([0.6, 0.0, -0.05])
    assert scene.contains_point([0.5, 0.2, 0.19])
    assert not scene.contains_point([0.5, 0.2, 0.21])


def test_json_and_yaml_agree(tmp_path):
    data = {"units": "mm", "obstacles": [{"type": "box", "center": [0, 0, 0], "size": [100, 100, 100]}]}
    (tmp_path / "s.json").write_text(json.dumps(data))
    scene = ap.Scene.from_file(tmp_path / "s.json")
    assert scene.contains_point([0.049, 0, 0]) and not scene.contains_point([0.051, 0, 0])


BROKEN = [
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 1, "x"]}]}, r"obstacles\[0\]\.size\[2\]"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, -1, 1]}]}, r"obstacles\[0\]\.size\[1\].*greater than 0.*got -1"),
    ({"obstacles": [{"type": "mesh", "file": "a.stl"}]}, r"obstacles\[0\].*mesh"),
    ({"units": "inch", "obstacles": []}, r"units.*got 'inch'"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0], "radius": 1}]}, r"obstacles\[0\]\.center"),
    ({"obstacles": [{"type": "polyhedron", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}]}, r"obstacles\[0\]\.vertices"),
    ({"obstacles": [{"type": "polyhedron", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}]}, r"obstacles\[0\].*span no volume"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 1, 1], "colour": "red"}]}, r"obstacles\[0\]\.colour"),
    ({"start": {"q": [0, 0, 0]}}, r"start\.q"),
    ({"goal": {"q": [0] * 6, "xyz": [0, 0, 0]}}, r"goal.*exactly one"),
    ({"inflation": -1}, r"inflation"),
    ([1, 2, 3], r"mapping"),
    ({"world": {"collision_objects": [{"id": "m", "meshes": [{}], "mesh_poses": [{}]}]}}, r"meshes.*not supported"),
    ({"world": {"collision_objects": [{"id": "c", "primitives": [{"type": "cone", "dimensions": [1, 1]}],
                                        "primitive_poses": [{"position": {"x": 0, "y": 0, "z": 0}}]}]}}, r"unsupported primitive"),
    ({"world": {"collision_objects": [{"id": "b", "primitives": [{"type": "box", "dimensions": [1, 1, 1]}],
                                        "primitive_poses": [{"position": {"x": 0, "y": 0}}]}]}}, r"primitive_poses\[0\]"),
]


@pytest.mark.parametrize("data, match", BROKEN)
def test_broken_files_name_the_culprit(tmp_path, data, match):
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ap.SceneError, match=match) as info:
        load_scene_file(path)
    assert "broken.json" in str(info.value)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ap.SceneError, match="cannot read"):
        load_scene_file(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [unclosed")
    with pytest.raises(ap.SceneError, match="not valid YAML"):
        load_scene_file(bad)


def test_parse_scene_takes_plain_data():
    loaded = parse_scene({"obstacles": [{"type": "cylinder", "center": [0, 0, 0], "radius": 1, "height": 2, "facets": 8}]})
    assert loaded.scene.contains_point([0.99, 0, 0.99])


def _examples_with_joint_start():
    out = []
    for path in sorted(EXAMPLES.glob("*.yaml")):
        loaded = load_scene_file(path)
        if loaded.robot is not None and loaded.start is not None and loaded.start.shape == (6,):
            out.append(path)
    return out


JOINT_START_EXAMPLES = _examples_with_joint_start()


def test_some_examples_carry_a_joint_start():
    assert len(JOINT_START_EXAMPLES) >= 1


@pytest.mark.parametrize("path", JOINT_START_EXAMPLES, ids=lambda p: p.name)
def test_examples_with_a_joint_start_start_collision_free(path):
    """An example that carries a robot and a joint start must plan from a valid start."""
    loaded = load_scene_file(path)
    robot = {"aubo_i10": ap.robots.aubo_i10, "ur5": ap.robots.ur5}[loaded.robot]()
    result = ap.plan(robot, loaded.scene, start=loaded.start, goal=loaded.goal)
    assert result.status is not ap.PlanStatus.START_IN_COLLISION, result.message
