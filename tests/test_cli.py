"""The command line: version, scene check, one-line errors with the documented exit codes."""

from __future__ import annotations

import subprocess
import sys
from importlib import resources

import armplan as ap
from armplan.cli import main

EXAMPLE = str(resources.files("armplan.data").joinpath("examples", "paper_case1.yaml"))


def test_version(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert ap.__version__ in capsys.readouterr().out


def test_scene_check_prints_a_summary(capsys):
    assert main(["scene", "check", EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert "2 obstacles" in out and "aubo_i10" in out


def test_bad_scene_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [{type: box, center: [0, 0, 0], size: [1, 0, 1]}]\n")
    proc = subprocess.run([sys.executable, "-m", "armplan.cli", "scene", "check", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "obstacles[0].size[1]" in proc.stderr
    assert "Traceback" not in proc.stderr
