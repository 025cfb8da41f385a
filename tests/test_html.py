"""The HTML viewer: self-contained (no network), animated, and it renders in headless Chromium
without a single console error (a control page with a deliberate error proves the check works)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fakes import witness_result
from matplotlib.image import imread

from armplan.viz.html import figure_html

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")

# Recorded before any other script runs: console.error calls, uncaught errors, failed resources.
CAPTURE = """<script>
window.__errors = [];
(function () {
  var orig = console.error;
  console.error = function () { window.__errors.push("console.error: " + Array.prototype.join.call(arguments, " ")); orig.apply(console, arguments); };
  window.addEventListener("error", function (e) { window.__errors.push("error: " + (e.message || (e.target && (e.target.src || e.target.href)) || e)); }, true);
  window.addEventListener("unhandledrejection", function (e) { window.__errors.push("unhandledrejection: " + e.reason); });
  window.addEventListener("load", function () { setTimeout(function () {
    var gd = document.querySelector(".plotly-graph-div");
    var pre = document.createElement("pre"); pre.id = "armplan-report";
    pre.textContent = JSON.stringify({errors: window.__errors, plotted: !!(gd && gd._fullLayout), frames: gd && gd._transitionData ? gd._transitionData._frames.length : -1,
                                      webgl: document.querySelectorAll("canvas").length});
    document.body.appendChild(pre); }, 1500); });
})();
</script>"""


def need_chromium():
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (.ci/system-deps installs it)")
        pytest.skip("chromium is not installed")  # pragma: no cover
    return CHROMIUM


def chromium(args: list[str], url: str) -> subprocess.CompletedProcess:
    base = [need_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader", "--window-size=1200,800", "--virtual-time-budget=8000",
            "--hide-scrollbars", "--enable-logging=stderr", "--v=0", "--no-first-run", "--disable-extensions"]
    return subprocess.run(base + args + [url], capture_output=True, text=True, timeout=120)


def report(html: Path, tmp: Path) -> dict:
    import json

    text = html.read_text(encoding="utf-8")
    probe = tmp / f"probe-{html.name}"
    probe.write_text(text.replace("<head>", "<head>" + CAPTURE, 1), encoding="utf-8")
    proc = chromium(["--dump-dom"], probe.as_uri())
    m = re.search(r'<pre id="armplan-report">(.*?)</pre>', proc.stdout, re.S)
    assert m is not None, f"no report from the page; chromium said: {proc.stderr[-2000:]}"
    out = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"))
    # Uncaught exceptions also show up on chromium's log.
    out["log_errors"] = [ln for ln in proc.stderr.splitlines() if "CONSOLE" in ln and "Uncaught" in ln]
    return out


@pytest.fixture(scope="module")
def viewer(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("html")
    result = witness_result("case1")
    return result, result.to_html(tmp / "case1.html"), tmp


def test_file_is_self_contained_and_animated(viewer):
    result, path, _ = viewer
    text = path.read_text(encoding="utf-8")
    assert len(text) > 1_000_000                                   # plotly.js is inlined
    assert not re.search(r"<script[^>]+src=", text)                # nothing fetched from anywhere
    fig = figure_html(result, n_frames=25)
    assert len(fig.frames) == 25 and fig.layout.sliders[0].steps[-1].label == "1.00"
    assert {t.type for t in fig.data} >= {"mesh3d", "scatter3d"}
    # Last frame puts the tool at the goal.
    last = fig.frames[-1].data[1]
    np.testing.assert_allclose([last.x[0], last.y[0], last.z[0]], result.tool_trajectory[-1], atol=1e-9)


def test_renders_in_headless_chromium_without_console_errors(viewer):
    _, path, tmp = viewer
    rep = report(path, tmp)
    assert rep["errors"] == [] and rep["log_errors"] == [], rep
    assert rep["plotted"] and rep["frames"] == 60 and rep["webgl"] >= 1


def test_error_detection_works_on_a_broken_page(tmp_path):
    bad = tmp_path / "bad.html"
    bad.write_text("<html><head></head><body><p>x</p><script>console.error('boom'); undefinedFunction();</script></body></html>")
    rep = report(bad, tmp_path)
    assert any("boom" in e for e in rep["errors"]) and any("undefinedFunction" in e for e in rep["errors"])


def test_screenshot_is_not_blank(viewer):
    _, path, tmp = viewer
    shot = tmp / "shot.png"
    proc = chromium([f"--screenshot={shot}"], path.as_uri())
    assert shot.is_file(), proc.stderr[-2000:]
    img = imread(shot)[:, :, :3]
    assert img.shape[:2] == (800, 1200)
    assert img.std() > 0.05
    # Obstacles (red) were drawn by WebGL, not just the page chrome.
    red = np.mean((img[:, :, 0] > 0.6) & (img[:, :, 1] < 0.55) & (img[:, :, 2] < 0.55))
    assert red > 0.002, red
    shutil.copy(shot, tmp / "keep.png")


@pytest.fixture(scope="module")
def mesh_viewer(tmp_path_factory):
    import armplan as ap

    tmp = tmp_path_factory.mktemp("html_mesh")
    robot = ap.robots.ur5_robotiq()
    scene = ap.Scene([ap.Box(center=[0.6, 0.0, 1.2], size=[0.1, 0.6, 0.3])])
    result = ap.plan(robot, scene, start=np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0]),
                     goal=np.array([1.2, -1.0, 0.8, -1.2, -1.57, 0.3]))
    assert result, result.message
    return result, result.to_html(tmp / "ur5.html"), tmp


def test_a_mesh_robot_is_drawn_as_its_collision_hulls(mesh_viewer):
    from armplan.viz.html import _VERTEX_BUDGET

    result, path, tmp = mesh_viewer
    fig = figure_html(result)
    arm = next(t for t in fig.data if t.name == "arm")
    n_vertices = sum(len(v) for _, v, _ in result.robot.collision_meshes)
    assert arm.type == "mesh3d" and len(arm.x) == n_vertices
    # The frames move every vertex and keep within the file's vertex budget.
    assert 2 <= len(fig.frames) <= _VERTEX_BUDGET // n_vertices
    assert all(len(f.data[0].x) == n_vertices for f in fig.frames)
    rep = report(path, tmp)
    assert rep["errors"] == [] and rep["log_errors"] == [], rep
    assert rep["plotted"] and rep["frames"] == len(fig.frames) and rep["webgl"] >= 1
    assert path.stat().st_size < 15_000_000
