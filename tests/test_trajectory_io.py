"""Trajectory files: the JSON round trip is exact, the schema is as documented, CSV is time + joints."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest
from fakes import witness_result

import armplan as ap
from armplan import trajectory_io as tio
from armplan.planning.result import PlanResult, PlanStats, PlanStatus


def strict_load(path):
    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(path.read_text(), parse_constant=no_constants)


def test_json_round_trip_is_exact(tmp_path):
    result = witness_result("case1")
    path = result.to_json(tmp_path / "plan.json")
    back = PlanResult.from_json(path)
    assert back.status is PlanStatus.SUCCESS and back.message == result.message
    for name in ("q_path", "tool_points", "waypoints", "trajectory", "trajectory_s", "tool_trajectory"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name), err_msg=name)
    assert back.stats == result.stats
    assert list(back.robot.joint_names) == result.robot.joint_names
    assert back.scene is None
    with_scene = tio.from_json(path, scene=result.scene, robot=result.robot)
    assert with_scene.scene is result.scene and bool(with_scene)


def test_schema_fields(tmp_path):
    result = witness_result("case2")
    doc = strict_load(tio.to_json(result, tmp_path / "p.json", timed=0.01))
    assert doc["format"] == "armplan-trajectory" and doc["schema_version"] == 1
    assert doc["armplan_version"] == ap.__version__
    assert doc["robot"]["name"] == "aubo_i10" and len(doc["robot"]["joint_names"]) == 6
    assert doc["scene"]["digest"] == result.scene.digest() and doc["scene"]["n_obstacles"] == len(result.scene)
    assert np.asarray(doc["waypoints"]["world_from_flange"]).shape == (len(result.q_path), 4, 4)
    assert np.asarray(doc["trajectory"]["q"]).shape == result.trajectory.shape
    timed = doc["timed"]
    assert timed["dt_s"] == pytest.approx(0.01) and len(timed["t"]) == len(timed["q"]) == len(timed["qdd"])
    assert set(doc["stats"]["time_per_stage_secs"]) >= {"search", "validation"}
    back = tio.read_timed(tmp_path / "p.json")
    assert back is not None and back.within_limits()
    np.testing.assert_array_equal(back.q, np.asarray(timed["q"]))


def test_non_finite_stats_stay_strict_json(tmp_path):
    result = dataclasses.replace(witness_result("case1"), stats=PlanStats(min_clearance_m=float("inf"), total_time_secs=float("nan")))
    path = result.to_json(tmp_path / "p.json")
    doc = strict_load(path)
    assert doc["stats"]["min_clearance_m"] == "inf"
    back = tio.from_json(path)
    assert back.stats.min_clearance_m == float("inf") and np.isnan(back.stats.total_time_secs)
    assert tio.read_timed(path) is None


def test_a_failed_result_round_trips(tmp_path):
    r = witness_result("case1")
    failed = PlanResult(status=PlanStatus.GOAL_IN_COLLISION, message="goal: link wrist1 inside 'wall'", robot=r.robot, scene=r.scene)
    back = tio.from_json(failed.to_json(tmp_path / "f.json"))
    assert back.status is PlanStatus.GOAL_IN_COLLISION and not back
    assert back.trajectory.shape == (0, 6) and back.waypoints.shape == (0, 4, 4)


def test_wrong_scene_or_file_is_a_typed_error(tmp_path):
    result = witness_result("case1")
    path = result.to_json(tmp_path / "p.json")
    other = ap.Scene([ap.Box(center=[0, 0, 3], size=[1, 1, 1])])
    with pytest.raises(ap.InvalidInputError, match="another scene"):
        tio.from_json(path, scene=other)
    (tmp_path / "x.json").write_text('{"format": "something else"}')
    with pytest.raises(ap.InvalidInputError, match="not an armplan trajectory"):
        tio.from_json(tmp_path / "x.json")
    (tmp_path / "y.json").write_text("{not json")
    with pytest.raises(ap.InvalidInputError, match="not a JSON"):
        tio.from_json(tmp_path / "y.json")
    with pytest.raises(ap.InvalidInputError, match="no such"):
        tio.from_json(tmp_path / "missing.json")


def test_csv_is_time_plus_joints(tmp_path):
    result = witness_result("case1")
    path = result.to_csv(tmp_path / "t.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time_s", *result.robot.joint_names]
    data = np.asarray(rows[1:], dtype=float)
    timed = result.timed(0.01)
    assert data.shape == (len(timed.times), 7)
    np.testing.assert_array_equal(data[:, 0], timed.times)
    np.testing.assert_array_equal(data[:, 1:], timed.q)
