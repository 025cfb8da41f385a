"""Figures of plans in the paper's style (matplotlib, Agg; no pyplot state, thread-safe).

* :func:`plot_result` — one PNG: front and side views of the obstacles, the raw tool nodes and
  the smoothed tool path, the arm drawn as its collision geometry (what validation judges: a
  mesh robot's hulls, a capsule robot's capsules) at several poses (the paper's Figs. 21-22); below them the joint angles, tool position and tool orientation over time
  (Figs. 26-28).
* :func:`plot_search` — a point search of Tables I/III: obstacles, start, goal and one or more
  paths (Figs. 9-20).

Every function also has a ``figure_*`` twin that returns the :class:`matplotlib.figure.Figure`
instead of writing a file.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..errors import InvalidInputError

__all__ = ["plot_result", "figure_result", "plot_search", "figure_search", "VIEWS"]

#: (horizontal axis, vertical axis) of the named orthographic views of :func:`plot_result`.
_PLANES: dict[str, tuple[int, int]] = {"front": (0, 2), "side": (1, 2), "top": (0, 1)}
VIEWS = tuple(_PLANES)
#: (elevation, azimuth) in degrees of the 3D views of :func:`plot_search`.
_CAMERAS: dict[str, tuple[float, float]] = {"iso": (25.0, -60.0), "front": (0.0, -90.0), "side": (0.0, 0.0), "top": (90.0, -90.0)}

_OBSTACLE_FACE = (0.85, 0.33, 0.31, 0.30)
_OBSTACLE_EDGE = (0.55, 0.15, 0.12, 0.9)
_PATH = "#1f5fa8"
_NODES = "#d9822b"


def _save(fig: Figure, path: str | PathLike[str], dpi: int) -> Path:
    out = Path(path)
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InvalidInputError(f"path must end in .png, .svg or .pdf, got {str(path)!r}")
    FigureCanvasAgg(fig)
    fig.savefig(out, dpi=dpi)
    return out


def _draw_obstacles(ax: Any, scene: Any) -> None:
    for i in range(len(scene)):
        verts, faces = scene.obstacle_mesh(i)
        polys = [verts[f] for f in faces]
        ax.add_collection3d(Poly3DCollection(polys, facecolors=_OBSTACLE_FACE, edgecolors=_OBSTACLE_EDGE, linewidths=0.6))


def _draw_obstacles_2d(ax: Any, scene: Any, h: int, v: int) -> None:
    from scipy.spatial import ConvexHull, QhullError

    for i in range(len(scene)):
        verts = scene.obstacle_mesh(i)[0][:, [h, v]]
        try:
            loop = verts[ConvexHull(verts).vertices]
        except QhullError:  # a face seen edge-on: draw its outline only
            loop = verts
        ax.fill(loop[:, 0], loop[:, 1], facecolor=_OBSTACLE_FACE, edgecolor=_OBSTACLE_EDGE, linewidth=0.9, zorder=3,
                label="obstacles" if i == 0 else None)


def _scene_points(scene: Any) -> list[np.ndarray]:
    return [scene.obstacle_mesh(i)[0] for i in range(len(scene))] if scene is not None else []


def _equal_axes(ax: Any, pts: np.ndarray, pad: float = 0.05) -> None:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = float(np.max(hi - lo)) or 1.0
    centre = (lo + hi) / 2
    half = span * (0.5 + pad)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _pose_indices(m: int, n_poses: int) -> np.ndarray:
    return np.unique(np.linspace(0, m - 1, max(2, n_poses)).round().astype(int)) if m else np.zeros(0, int)


def _draw_arm(ax: Any, capsules: np.ndarray, radii: np.ndarray, colour: Any, alpha: float, scale: float) -> None:
    for (p0, p1), r in zip(capsules, radii):
        ax.plot(*np.stack([p0, p1]).T, color=colour, alpha=alpha, linewidth=max(1.5, r * scale), solid_capstyle="round")
    joints = capsules.reshape(-1, 3)
    ax.plot(*joints.T, color="k", alpha=0.35 * alpha, linewidth=0.8)


def _bodies_at(robot: Any, q: np.ndarray) -> Optional[list[np.ndarray]]:
    """World vertices of each collision body at q, or None for a robot without them."""
    meshes = getattr(robot, "collision_meshes", None)
    if meshes is None:
        return None
    poses = robot.collision_poses(q)
    return [v @ t[:3, :3].T + t[:3, 3] for (_, v, _), t in zip(meshes, poses)]


def _draw_bodies_2d(ax: Any, bodies: list[np.ndarray], h: int, v: int, colour: Any, alpha: float) -> None:
    """Each body's outline in the view plane (the 2D hull of its projected vertices)."""
    from scipy.spatial import ConvexHull, QhullError

    for verts in bodies:
        pts = verts[:, [h, v]]
        if len(pts) < 3:
            continue
        try:
            loop = pts[ConvexHull(pts).vertices]
        except QhullError:  # a body seen edge-on
            continue
        ax.fill(loop[:, 0], loop[:, 1], facecolor=colour, edgecolor="k", linewidth=0.4, alpha=alpha, zorder=2)


def _fk_along(robot: Any, q: np.ndarray) -> np.ndarray:
    return np.asarray([robot.fk(qi) for qi in q])


def _timeline(result: Any, timed: Any, max_samples: int) -> tuple[np.ndarray, np.ndarray, str]:
    """(x, q) along the trajectory: times if timed, else the path parameter."""
    if timed is not None:
        x, q, label = np.asarray(timed.times), np.asarray(timed.q), "time [s]"
    else:
        q = np.asarray(result.trajectory)
        s = np.asarray(result.trajectory_s)
        x = s if len(s) == len(q) else np.linspace(0, 1, len(q))
        label = "path parameter s"
    if len(q) > max_samples:
        idx = np.unique(np.linspace(0, len(q) - 1, max_samples).round().astype(int))
        x, q = x[idx], q[idx]
    return x, q, label


def figure_result(
    result: Any,
    *,
    views: Sequence[str] = ("front", "side"),
    n_poses: int = 5,
    motion: bool = True,
    timed: Any = "auto",
    title: Optional[str] = None,
) -> Figure:
    """The figure of :func:`plot_result`, not saved.

    Parameters
    ----------
    result
        A :class:`~armplan.PlanResult` (its robot needs ``fk`` and ``link_capsules``; with
        ``collision_meshes`` and ``collision_poses`` the arm is drawn as those bodies).
    views
        Names from :data:`VIEWS` ("front": x-z, "side": y-z, "top": x-y), one orthographic panel each.
    n_poses
        Arm poses drawn along the trajectory (start and goal included).
    motion
        Add the row of joint angles, tool position and orientation over time.
    timed
        A :class:`~armplan.planning.timing.TimedTrajectory`; ``"auto"`` times the plan under the robot's
        limits (falls back to the path parameter if that is impossible); None: path parameter.
    """
    for v in views:
        if v not in _PLANES:
            raise InvalidInputError(f"views must be names from {sorted(VIEWS)}, got {v!r}")
    robot, scene = result.robot, result.scene
    traj = np.asarray(result.trajectory)
    q_nodes = np.asarray(result.q_path)
    q_draw = traj if len(traj) else q_nodes
    status = getattr(getattr(result, "status", None), "name", "")

    if timed == "auto":
        timed = None
        if len(traj) > 1:
            from ..errors import ArmplanError
            from ..planning.timing import time_parameterize

            try:
                timed = time_parameterize(result)
            except (ArmplanError, ImportError):
                timed = None

    rows = 2 if motion and len(traj) > 1 else 1
    fig = Figure(figsize=(13.0, 6.2 + 3.4 * (rows - 1)))
    gs = fig.add_gridspec(rows, 6, height_ratios=[6.2, 3.4][:rows], hspace=0.3, wspace=1.1,
                          left=0.06, right=0.985, top=0.93, bottom=0.06)
    fig.suptitle(title or f"armplan: {getattr(robot, 'name', 'robot')} — {status}  "
                 f"({len(q_nodes)} nodes, tool path {result.stats.tool_path_length_m:.3f} m, "
                 f"min clearance {result.stats.min_clearance_m * 1e3:.1f} mm)", fontsize=11)

    all_pts = _scene_points(scene)
    caps_at = []
    bodies_at = []
    for i in _pose_indices(len(q_draw), n_poses):
        caps_at.append(np.asarray(robot.link_capsules(q_draw[i])))
        bodies_at.append(_bodies_at(robot, q_draw[i]))
    all_pts += [c.reshape(-1, 3) for c in caps_at]
    all_pts += [v for b in bodies_at if b is not None for v in b]
    tool_traj = np.asarray(result.tool_trajectory)
    tool_nodes = np.asarray(result.tool_points)
    all_pts += [p for p in (tool_traj, tool_nodes) if len(p)]
    pts = np.concatenate(all_pts) if all_pts else np.zeros((1, 3))
    radii = np.asarray(getattr(robot, "capsule_radii", np.full(len(caps_at[0]) if caps_at else 0, 0.05)))
    width = 6 // len(views)
    for k, v in enumerate(views):
        ax = fig.add_subplot(gs[0, k * width:(k + 1) * width])
        h, w_ = _PLANES[v]
        lo, hi = pts.min(0), pts.max(0)
        half = 0.5 * float(np.max((hi - lo)[[h, w_]])) * 1.08 or 1.0
        mid = (lo + hi) / 2
        ax.set_xlim(mid[h] - half, mid[h] + half)
        ax.set_ylim(mid[w_] - half, mid[w_] + half)
        ax.set_aspect("equal")
        bbox = ax.get_position()
        # Square data box (aspect "equal"): the smaller side of the axes sets the scale.
        pts_per_m = min(bbox.width * fig.get_figwidth(), bbox.height * fig.get_figheight()) * 72.0 / (2 * half)
        if scene is not None:
            _draw_obstacles_2d(ax, scene, h, w_)
        n = len(caps_at)
        for j, (caps, bodies) in enumerate(zip(caps_at, bodies_at)):
            colour = "#2b7bba" if j == 0 else ("#2e9e44" if j == n - 1 else "0.5")
            alpha = 0.8 if j in (0, n - 1) else 0.3
            if bodies is not None:
                _draw_bodies_2d(ax, bodies, h, w_, colour, 0.75 * alpha)
            else:
                for (p0, p1), r in zip(caps, radii):
                    ax.plot([p0[h], p1[h]], [p0[w_], p1[w_]], color=colour, alpha=alpha,
                            linewidth=max(1.0, 2 * r * pts_per_m), solid_capstyle="round", zorder=2)
            ax.plot(caps[:, :, h].ravel(), caps[:, :, w_].ravel(), color="k", alpha=0.3, linewidth=0.7, zorder=2)
        if len(tool_traj):
            ax.plot(tool_traj[:, h], tool_traj[:, w_], color=_PATH, linewidth=2.0, label="smoothed tool path", zorder=4)
        if len(tool_nodes):
            ax.plot(tool_nodes[:, h], tool_nodes[:, w_], color=_NODES, linestyle="--", linewidth=1.0, marker="o", markersize=4,
                    label="raw tool nodes", zorder=5)
            ax.scatter([tool_nodes[0, h]], [tool_nodes[0, w_]], color="#2b7bba", s=60, zorder=6, edgecolors="k", label="start")
            ax.scatter([tool_nodes[-1, h]], [tool_nodes[-1, w_]], color="#2e9e44", s=110, marker="*", zorder=6, edgecolors="k", label="goal")
        ax.set_xlabel(f"{'xyz'[h]} [m]")
        ax.set_ylabel(f"{'xyz'[w_]} [m]")
        ax.set_title(f"{v} view ({'xyz'[h]}-{'xyz'[w_]} plane)", fontsize=10)
        ax.grid(alpha=0.25)
        if k == 0:
            ax.legend(loc="upper left", fontsize=8, framealpha=0.85)

    if rows == 2:
        x, q, xlabel = _timeline(result, timed, 400)
        frames = _fk_along(robot, q)
        from scipy.spatial.transform import Rotation

        rpy = np.unwrap(Rotation.from_matrix(frames[:, :3, :3]).as_euler("xyz"), axis=0)
        names = list(getattr(robot, "joint_names", [f"q{i + 1}" for i in range(6)]))
        panels = [
            ("joint angles [rad]", q, names),
            ("tool position [m]", frames[:, :3, 3], ["x", "y", "z"]),
            ("tool orientation (rpy) [rad]", rpy, ["roll", "pitch", "yaw"]),
        ]
        for k, (ylabel, y, labels) in enumerate(panels):
            ax = fig.add_subplot(gs[1, 2 * k:2 * k + 2])
            for col, lab in zip(y.T, labels):
                ax.plot(x, col, linewidth=1.4, label=lab)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=2 if len(labels) > 3 else 1, loc="best")
    return fig


def plot_result(result: Any, path: str | PathLike[str], *, dpi: int = 110, **kw: Any) -> Path:
    """Write the plan's figure (see :func:`figure_result` for the options) to `path`
    (.png, .svg or .pdf); returns the path."""
    return _save(figure_result(result, **kw), path, dpi)


def _points_of(p: Any) -> np.ndarray:
    pts = np.asarray(getattr(p, "points", p), dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InvalidInputError(f"a path must be (N, 3) points or have .points, got shape {pts.shape}")
    return pts


def figure_search(
    scene: Any,
    paths: Any,
    *,
    start: Any = None,
    goal: Any = None,
    title: Optional[str] = None,
    view: str = "iso",
) -> Figure:
    """The figure of :func:`plot_search`, not saved."""
    if view not in _CAMERAS:
        raise InvalidInputError(f"view must be one of {sorted(_CAMERAS)}, got {view!r}")
    named: Mapping[str, Any] = paths if isinstance(paths, Mapping) else {"path": paths}
    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    fig.subplots_adjust(left=0.02, right=0.98, top=0.92, bottom=0.03)
    if scene is not None:
        _draw_obstacles(ax, scene)
    all_pts = _scene_points(scene)
    colours = [_PATH, _NODES, "#6a3d9a", "#33a02c"]
    for k, (label, p) in enumerate(named.items()):
        pts = _points_of(p)
        if len(pts):
            ax.plot(*pts.T, color=colours[k % len(colours)], linewidth=2.0, marker="o", markersize=3, label=f"{label} ({len(pts)} path points" + (f", {p.nodes_expanded} nodes expanded)" if hasattr(p, "nodes_expanded") else ")"))
            all_pts.append(pts)
    for label, pt, marker, colour in (("start", start, "o", "#2b7bba"), ("goal", goal, "*", "#2e9e44")):
        if pt is not None:
            p = np.asarray(pt, dtype=np.float64).reshape(1, 3)
            ax.scatter(*p.T, color=colour, s=70, marker=marker, depthshade=False, label=label)
            all_pts.append(p)
    if all_pts:
        _equal_axes(ax, np.concatenate(all_pts))
    ax.view_init(*_CAMERAS[view])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def plot_search(scene: Any, paths: Any, path: str | PathLike[str], *, dpi: int = 110, **kw: Any) -> Path:
    """Write a point-search figure: obstacles of `scene` and `paths` — (N, 3) points, a search
    result with ``.points``, or a mapping label → either (several paths, e.g. traditional vs
    improved A*). Options: ``start``, ``goal`` (3,), ``title``, ``view``."""
    return _save(figure_search(scene, paths, **kw), path, dpi)
