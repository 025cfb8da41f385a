"""Every script in examples/ runs to completion (in a temporary folder) and writes what it says."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import armplan as ap

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))
WRITES = {"quickstart.py": ["case1.png", "case1.html", "case1.json", "case1.csv"], "point_search.py": ["env1.png"]}


def requirements(script: Path) -> list[str]:
    m = re.search(r"^requires:\s*(.+)$", script.read_text(), re.M)
    return [r.strip() for r in m.group(1).split(",")] if m else []


def test_there_are_examples():
    assert {p.name for p in EXAMPLES} >= {"quickstart.py", "batch_table7.py", "point_search.py", "own_urdf.py"}


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    missing = [r for r in requirements(script) if not hasattr(ap, r)]
    assert not missing, f"{script.name} needs armplan.{', armplan.'.join(missing)}, which does not exist"
    args = [sys.executable, "-W", "error", str(script)] + (["6"] if script.name == "batch_table7.py" else [])
    proc = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip()
    for name in WRITES.get(script.name, []):
        assert (tmp_path / name).stat().st_size > 1000, name
