"""The user-side commands: plan, demo, validate, bench; one-line errors, exit codes 0/1/2.

Until the whole-arm planner and the robot models are importable, `ap.plan` and `ap.robots.*`
are replaced by the witness-path fakes; the checks are on the command line's behaviour.
"""

from __future__ import annotations

import dataclasses
import json
from importlib import resources

import numpy as np
import pytest
from fakes import FakeRobot, witness_result

import armplan
from armplan.cli import main, parse_target
from armplan.planning.result import PlanStatus

EXAMPLE = str(resources.files("armplan.data").joinpath("examples", "paper_case1.yaml"))


@pytest.fixture
def fake_planner(monkeypatch):
    import armplan.robots as robots

    calls = []
    if not callable(getattr(robots, "aubo_i10", None)):
        monkeypatch.setattr(robots, "aubo_i10", lambda: FakeRobot("aubo_i10"), raising=False)
    if not hasattr(armplan, "plan"):
        def plan(robot, scene, *, start, goal, settings=None):
            calls.append((start, goal))
            r = witness_result("case1", robot=robot)
            if np.asarray(goal).shape == (4, 4) and np.asarray(goal)[2, 3] > 5:
                return dataclasses.replace(r, status=PlanStatus.GOAL_UNREACHABLE, message="goal out of reach",
                                           trajectory=np.zeros((0, 6)), trajectory_s=np.zeros(0), tool_trajectory=np.zeros((0, 3)))
            return dataclasses.replace(r, scene=scene)
        monkeypatch.setattr(armplan, "plan", plan, raising=False)
    return calls


def test_parse_target_forms():
    np.testing.assert_array_equal(parse_target("0,0.5,1,0,0,0", "start"), [0, 0.5, 1, 0, 0, 0])
    np.testing.assert_array_equal(parse_target("q: 0 0.5 1 0 0 0", "start"), [0, 0.5, 1, 0, 0, 0])
    pose = parse_target("xyz:-0.9,0.45,0.55 rpy:3.14159,0,0", "goal")
    assert pose.shape == (4, 4) and np.allclose(pose[:3, 3], [-0.9, 0.45, 0.55])
    assert np.allclose(parse_target("xyz:1,2,3", "goal")[:3, :3], np.eye(3))
    for bad in ("1,2,3", "xyz:1,2", "q:a,b,c,d,e,f", "xyz:1,2,3 rpy:0,0"):
        with pytest.raises(armplan.InvalidInputError):
            parse_target(bad, "goal")


def test_plan_writes_what_was_asked(tmp_path, capsys, fake_planner):
    rc = main(["plan", EXAMPLE, "--out", str(tmp_path), "--png", "--json", "--csv"])
    out = capsys.readouterr().out
    assert rc == 0 and "status: SUCCESS" in out and "min clearance" in out and "ms per stage" in out
    assert {p.name for p in tmp_path.iterdir()} == {"paper_case1.png", "paper_case1.json", "paper_case1.csv"}
    doc = json.loads((tmp_path / "paper_case1.json").read_text())
    assert doc["timed"] is not None and doc["scene"]["digest"] == armplan.Scene.from_file(EXAMPLE).digest()


def test_plan_failure_exits_1_and_writes_no_trajectory(tmp_path, capsys, fake_planner):
    rc = main(["plan", EXAMPLE, "--goal", "xyz:0,0,9", "--out", str(tmp_path), "--json", "--png"])
    out = capsys.readouterr().out
    unreachable = {"GOAL_UNREACHABLE", "IK_NO_SOLUTION"}
    assert rc == 1 and any(s in out for s in unreachable)
    assert (tmp_path / "paper_case1.png").is_file()
    doc = json.loads((tmp_path / "paper_case1.json").read_text())  # the outcome, without a trajectory
    assert doc["status"] in unreachable and doc["trajectory"]["q"] == [] and doc["timed"] is None


def test_bad_input_is_one_line_exit_2(tmp_path, capsys, fake_planner):
    assert main(["plan", EXAMPLE, "--robot", "kuka_kr6"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--robot must be one of" in err
    assert main(["plan", EXAMPLE, "--goal", "xyz:1,2"]) == 2
    assert "--goal" in capsys.readouterr().err
    assert main(["plan", str(tmp_path / "missing.yaml")]) == 2
    assert main(["validate", EXAMPLE, str(tmp_path / "missing.json")]) == 2
    assert "no such trajectory file" in capsys.readouterr().err


def test_demo_writes_figures_and_html(tmp_path, capsys, fake_planner):
    out = tmp_path / "armplan-demo"
    assert main(["demo", "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"paper_case1.png", "paper_case1.html", "paper_case1.json", "paper_case1.csv"} <= names
    assert "wrote" in capsys.readouterr().out


def test_validate_accepts_a_good_file_and_rejects_a_bad_one(tmp_path, capsys, fake_planner):
    r = witness_result("case1", robot=armplan.robots.aubo_i10())
    good = armplan.trajectory_io.to_json(r, tmp_path / "good.json", timed=0.01)
    assert main(["validate", EXAMPLE, str(good)]) == 0
    out = capsys.readouterr().out
    assert out.strip().endswith("valid") and "min clearance" in out
    # Push the path through the wall: replace the middle with the straight line start -> goal in joints.
    doc = json.loads(good.read_text())
    q = np.asarray(doc["trajectory"]["q"])
    doc["trajectory"]["q"] = np.linspace(q[0], q[-1], len(q)).tolist()
    doc["timed"] = None
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    assert main(["validate", EXAMPLE, str(tmp_path / "bad.json"), "--clearance", "0.2"]) == 1
    out = capsys.readouterr().out
    assert "INVALID" in out and "link capsule" in out
    # A different scene is reported.
    other = tmp_path / "other.yaml"
    other.write_text("units: m\nobstacles: [{type: box, center: [3, 3, 3], size: [0.1, 0.1, 0.1]}]\n")
    assert main(["validate", str(other), str(good)]) == 0
    out = capsys.readouterr().out
    assert "scene digest differs" in out and out.strip().endswith("valid")


def test_bench_paper_runs_the_scripts_it_finds(tmp_path, monkeypatch, capsys):
    benches = tmp_path / "benches"
    benches.mkdir()
    (benches / "paper_tables.py").write_text("import sys\ndef main():\n    print('TABLE II', sys.argv[1:])\n")
    monkeypatch.chdir(tmp_path)
    assert main(["bench", "paper", "--quick"]) == 0
    out = capsys.readouterr().out
    assert "TABLE II" in out and "paper_table7.py not present" in out
    (benches / "paper_tables.py").unlink()
    monkeypatch.setattr("armplan.cli._find_benches", lambda: None)
    assert main(["bench", "paper"]) == 2


def test_output_flags_take_optional_paths(tmp_path, capsys, fake_planner):
    rc = main(["plan", EXAMPLE, "--out", str(tmp_path), "--png", "fig/out.png", "--html"])
    assert rc == 0
    assert (tmp_path / "fig" / "out.png").stat().st_size > 10_000
    assert (tmp_path / "paper_case1.html").is_file()
    assert not (tmp_path / "paper_case1.json").exists()
