"""A hypothesis campaign on the scene-file loader (issue 7): documents built from the loader's
own vocabulary (keys, obstacle kinds, MoveIt shapes) with hostile values in every slot. The
loader must return a scene or raise SceneError naming the source; nothing else may escape."""

from __future__ import annotations

import json

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import armplan as ap
from armplan.io.scene_file import load_scene_file, parse_scene

KEYS = ["units", "inflation", "obstacles", "start", "goal", "type", "center", "size", "rpy", "vertices", "radius",
        "height", "facets", "name", "q", "xyz", "pose", "world", "collision_objects", "id", "primitives",
        "primitive_poses", "dimensions", "position", "orientation", "x", "y", "z", "w", "meshes", "header"]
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
