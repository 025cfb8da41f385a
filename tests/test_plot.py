"""PNG figures: written, the right size, not blank, and showing what they claim (obstacle colour,
path colour present); point-search figures for the Table I/III scenes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fakes import witness_result
from matplotlib.image import imread

import armplan as ap
from armplan.viz.plot import figure_result, plot_search


def colour_fraction(img: np.ndarray, rgb: tuple[float, float, float], tol: float = 0.08) -> float:
    return float(np.mean(np.all(np.abs(img[:, :, :3] - np.asarray(rgb)) < tol, axis=2)))


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_result_png_is_a_real_picture(tmp_path, case):
    result = witness_result(case)
    path = result.plot(tmp_path / f"{case}.png")
    img = imread(path)
    assert img.shape[0] > 600 and img.shape[1] > 1000
    assert img[:, :, :3].std() > 0.05                         # not blank
    assert colour_fraction(img, (0x1F / 255, 0x5F / 255, 0xA8 / 255)) > 1e-4   # the smoothed tool path's blue


def test_figure_has_views_and_motion_panels():
    result = witness_result("case1")
    fig = figure_result(result)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("front" in t for t in titles) and any("side" in t for t in titles)
    ylabels = {ax.get_ylabel() for ax in fig.axes}
    assert {"joint angles [rad]", "tool position [m]", "tool orientation (rpy) [rad]"} <= ylabels
    # The motion panels run over time (the plan was timed) and end at the goal.
    joints_ax = next(ax for ax in fig.axes if ax.get_ylabel() == "joint angles [rad]")
    assert joints_ax.get_xlabel() == "time [s]"
    last = np.asarray([line.get_ydata()[-1] for line in joints_ax.get_lines()])
    np.testing.assert_allclose(last, result.trajectory[-1], atol=1e-9)
    only_views = figure_result(result, motion=False, views=("front", "side", "top"))
    assert len(only_views.axes) == 3


def test_failed_result_still_plots_the_scene(tmp_path):
    r = witness_result("case1")
    failed = dataclasses.replace(r, status=ap.planning.result.PlanStatus.NO_PATH, trajectory=np.zeros((0, 6)),
                                 trajectory_s=np.zeros(0), tool_trajectory=np.zeros((0, 3)))
    img = imread(failed.plot(tmp_path / "f.png"))
    assert img[:, :, :3].std() > 0.03


def test_bad_arguments_are_typed_errors(tmp_path):
    r = witness_result("case1")
    with pytest.raises(ap.InvalidInputError, match="views"):
        figure_result(r, views=("back",))
    with pytest.raises(ap.InvalidInputError, match=".png"):
        r.plot(tmp_path / "x.bmp")


def test_point_search_figure_for_table_scenes(tmp_path):
    probs = ap.paper.point_problems()
    for name in ("env1", "case3"):
        p = probs[name]
        straight = np.linspace(p.start, p.goal, 20)
        bent = np.vstack([p.start, (p.start + p.goal) / 2 + [0, 0, 10], p.goal])
        out = plot_search(p.scene, {"traditional A*": straight, "improved A*": bent}, tmp_path / f"{name}.png",
                          start=p.start, goal=p.goal, title=name)
        img = imread(out)
        assert img[:, :, :3].std() > 0.05
    with pytest.raises(ap.InvalidInputError, match="N, 3"):
        plot_search(probs["env1"].scene, np.zeros((3, 2)), tmp_path / "bad.png")


def test_the_arm_is_drawn_as_its_collision_bodies():
    """Each drawn pose outlines every collision body (the mesh robot's 18 hulls), not capsules."""
    from matplotlib.patches import Polygon

    robot = ap.robots.ur5_robotiq()
    scene = ap.Scene([ap.Box(center=[0.6, 0.0, 1.2], size=[0.1, 0.6, 0.3])])
    result = ap.plan(robot, scene, start=np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0]),
                     goal=np.array([1.2, -1.0, 0.8, -1.2, -1.57, 0.3]))
    assert result, result.message
    fig = figure_result(result, n_poses=3, motion=False)
    n_bodies = len(robot.collision_meshes)
    for ax in fig.axes:
        outlines = [p for p in ax.patches if isinstance(p, Polygon) and p.get_zorder() == 2]
        assert len(outlines) == 3 * n_bodies
