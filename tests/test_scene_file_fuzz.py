"""A hypothesis campaign on the scene-file loader (issue 7): documents built from the loader's
own vocabulary (keys, obstacle kinds, MoveIt shapes) with hostile values in every slot. The
loader must return a scene or raise SceneError naming the source; nothing else may escape."""

from __future__ import annotations

import json

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import armplan as ap
from armplan.io.planning_scene import parse_planning_scene
from armplan.io.scene_file import load_scene_file, parse_scene

KEYS = ["units", "inflation", "obstacles", "start", "goal", "type", "center", "size", "rpy", "vertices", "radius",
        "height", "facets", "name", "q", "xyz", "pose", "world", "collision_objects", "id", "primitives",
        "primitive_poses", "dimensions", "position", "orientation", "x", "y", "z", "w", "meshes", "header",
        # the rest of moveit_msgs/PlanningScene
        "operation", "planes", "plane_poses", "coef", "mesh_poses", "triangles", "vertex_indices", "frame_id",
        "subframe_names", "subframe_poses", "robot_state", "joint_state", "position", "attached_collision_objects",
        "link_name", "object", "touch_links", "fixed_frame_transforms", "child_frame_id", "transform", "translation",
        "rotation", "allowed_collision_matrix", "entry_names", "entry_values", "enabled", "link_padding", "is_diff"]
KINDS = ["box", "polyhedron", "cylinder", "sphere", "mesh", "BOX", "cone", ""]
scalars = (st.none() | st.booleans() | st.integers(-10**20, 10**20) | st.floats(allow_nan=True, allow_infinity=True)
           | st.sampled_from(KINDS + ["m", "mm", "inch", "1e400", "nan", "-0"]) | st.text(max_size=5))
docs = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=4), inner, max_size=6),
    max_leaves=40,
)
vec3 = st.lists(st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 5) | st.text(max_size=2), min_size=0, max_size=4)
obstacle = st.fixed_dictionaries(
    {"type": st.sampled_from(KINDS)},
    optional={"center": vec3, "size": vec3, "rpy": vec3, "radius": scalars, "height": scalars, "facets": scalars,
              "vertices": st.lists(vec3, max_size=6), "name": scalars},
)
structured = st.fixed_dictionaries(
    {"obstacles": st.lists(obstacle, max_size=4)},
    optional={"units": st.sampled_from(["m", "mm", "cm", "", "M"]), "inflation": scalars,
              "start": st.dictionaries(st.sampled_from(["q", "xyz", "rpy", "pose"]), vec3, max_size=2),
              "goal": st.dictionaries(st.sampled_from(["q", "xyz", "rpy", "pose"]), vec3, max_size=2)},
)


def check(data) -> None:
    try:
        loaded = parse_scene(data, source="fuzz.yaml")
    except ap.SceneError as exc:
        assert "fuzz.yaml" in str(exc)
        return
    assert isinstance(loaded.scene, ap.Scene)


def check_moveit(data, mesh="hull") -> None:
    try:
        loaded = parse_planning_scene(data, source="fuzz.yaml", mesh=mesh)
    except ap.SceneError as exc:
        assert "fuzz.yaml" in str(exc)
        return
    assert isinstance(loaded.scene, ap.Scene)


pose = st.fixed_dictionaries({}, optional={"position": vec3 | st.dictionaries(st.sampled_from("xyzw"), scalars, max_size=4),
                                           "orientation": vec3 | st.lists(scalars, min_size=4, max_size=4)})
shape_lists = {
    "primitives": st.lists(st.fixed_dictionaries({"type": st.sampled_from([1, 2, 3, 4, 5, "box", "cone", 0])},
                                                 optional={"dimensions": vec3}), max_size=2),
    "primitive_poses": st.lists(pose, max_size=2),
    "planes": st.lists(st.fixed_dictionaries({"coef": st.lists(scalars | st.integers(-2, 2), max_size=5)}), max_size=2),
    "plane_poses": st.lists(pose, max_size=2),
    "meshes": st.lists(st.fixed_dictionaries({"vertices": st.lists(vec3, max_size=6),
                                              "triangles": st.lists(st.lists(st.integers(-1, 6), max_size=4), max_size=4)}),
                       max_size=1),
    "mesh_poses": st.lists(pose, max_size=1),
    "operation": st.sampled_from([0, 1, 2, 3, 4, "ADD", "MOVE", "remove", None]),
    "header": st.fixed_dictionaries({"frame_id": st.sampled_from(["", "world", "table", "a", "a/lid", "base_link", "?"])}),
    "subframe_names": st.lists(st.sampled_from(["lid", ""]), max_size=1),
    "subframe_poses": st.lists(pose, max_size=1),
    "pose": pose,
}
collision_object = st.fixed_dictionaries({"id": st.sampled_from(["a", "b", ""])}, optional=shape_lists)
planning_scene = st.fixed_dictionaries(
    {"world": st.fixed_dictionaries({"collision_objects": st.lists(collision_object, max_size=4)})},
    optional={
        "robot_state": st.fixed_dictionaries({}, optional={
            "joint_state": st.fixed_dictionaries({"name": st.lists(st.sampled_from(["j1", "j2"]), max_size=2),
                                                  "position": st.lists(scalars, max_size=2)}),
            "attached_collision_objects": st.lists(st.fixed_dictionaries(
                {"link_name": st.sampled_from(["tool0", ""]), "object": collision_object}), max_size=1)}),
        "fixed_frame_transforms": st.lists(st.fixed_dictionaries(
            {"child_frame_id": st.sampled_from(["table", "world", ""])},
            optional={"header": st.fixed_dictionaries({"frame_id": st.sampled_from(["", "world", "nowhere"])}),
                      "transform": st.fixed_dictionaries({}, optional={"translation": vec3, "rotation": vec3})}),
            max_size=2),
        "allowed_collision_matrix": st.fixed_dictionaries({}, optional={
            "entry_names": st.lists(st.sampled_from(["a", "b"]), max_size=2),
            "entry_values": st.lists(st.lists(st.booleans() | scalars, max_size=2), max_size=2)}),
        "link_padding": st.lists(st.fixed_dictionaries({"link_name": st.just("x"), "padding": scalars}), max_size=1),
    },
)


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(docs)
def test_any_document_loads_or_raises_scene_error(data):
    check(data)
    check({"obstacles": data})
    check({"world": {"collision_objects": data}})


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(structured)
def test_near_valid_documents_load_or_raise_scene_error(data):
    check(data)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(structured, st.sampled_from(["json", "yaml", "garbage"]))
def test_files_on_disk(tmp_path, data, fmt):
    path = tmp_path / f"s.{fmt}"
    if fmt == "json":
        text = json.dumps(data)
    elif fmt == "yaml":
        text = yaml.safe_dump(data)
    else:
        text = json.dumps(data)[::-1]
    path.write_text(text)
    try:
        load_scene_file(path)
    except ap.SceneError as exc:
        assert str(path) in str(exc)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(planning_scene, st.sampled_from(["hull", "decompose"]))
def test_near_valid_planning_scenes_load_or_raise_scene_error(data, mesh):
    check_moveit(data, mesh)
    check(data)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(docs)
def test_any_planning_scene_document_loads_or_raises_scene_error(data):
    check_moveit(data)
    check_moveit({"world": data, "robot_state": data})
