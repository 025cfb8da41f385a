"""An interactive, self-contained HTML view of a plan (plotly; works offline).

One file with plotly.js inlined (``include_plotlyjs=True``, about 4.5 MB): the obstacles as
meshes, the raw tool nodes and the smoothed tool path, and the arm as its collision geometry (what
validation judges: a mesh robot's hulls, a capsule robot's capsules; a robot without them as the
polyline of its capsule axes) animated along the trajectory with a slider and a play button.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..errors import InvalidInputError

__all__ = ["figure_html", "write_html"]


def _mesh_traces(scene: Any) -> list[Any]:
    import plotly.graph_objects as go

    traces = []
    for idx in range(len(scene)):
        verts, faces = scene.obstacle_mesh(idx)
        tri = np.asarray([(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)], dtype=int)
        name = getattr(scene.obstacles[idx], "name", "") or f"obstacle {idx}"
        legend = "obstacles"
        traces.append(go.Mesh3d(x=verts[:, 0], y=verts[:, 1], z=verts[:, 2], i=tri[:, 0], j=tri[:, 1], k=tri[:, 2],
                                color="#d9544f", opacity=0.45, flatshading=True, name=legend, showlegend=idx == 0,
                                hovertext=name,
                                legendgroup="obstacles", hoverinfo="text"))
        edges = [(f[k], f[(k + 1) % len(f)]) for f in faces for k in range(len(f))]
        ex: list[Any] = []
        ey: list[Any] = []
        ez: list[Any] = []
        for a, b in edges:
            for arr, axis in ((ex, 0), (ey, 1), (ez, 2)):
                arr += [verts[a, axis], verts[b, axis], None]
        traces.append(go.Scatter3d(x=ex, y=ey, z=ez, mode="lines", line=dict(color="#8a2420", width=2),
                                   showlegend=False, hoverinfo="skip", legendgroup="obstacles"))
    return traces


def _arm_xyz(capsules: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """One polyline through the capsule axes, base to flange (the link offsets join them)."""
    chain = np.asarray(capsules, dtype=np.float64).reshape(-1, 3)
    return chain[:, 0].tolist(), chain[:, 1].tolist(), chain[:, 2].tolist()


#: Arm vertices over all frames: a robot of many (the UR5 + Robotiq's hulls: 7 160) gets fewer
#: frames (34), so the file stays under ~10 MB.
_VERTEX_BUDGET = 250_000


class _ArmMesh:
    """A robot's collision bodies as one triangle mesh, placed at a configuration."""

    def __init__(self, robot: Any) -> None:
        self.robot = robot
        meshes = robot.collision_meshes
        self.local = [v for _, v, _ in meshes]
        offsets = np.cumsum([0] + [len(v) for v in self.local])
        self.triangles = np.concatenate([t + o for (_, _, t), o in zip(meshes, offsets)]) if meshes else np.zeros((0, 3), int)
        self.n_vertices = int(offsets[-1])

    def at(self, q: np.ndarray) -> np.ndarray:
        poses = self.robot.collision_poses(q)
        # float32 (well below 0.1 mm here) halves what the frames write.
        return np.concatenate([v @ t[:3, :3].T + t[:3, 3] for v, t in zip(self.local, poses)]).astype(np.float32)


def figure_html(result: Any, *, n_frames: int = 60, title: Optional[str] = None) -> Any:
    """The :class:`plotly.graph_objects.Figure` of :func:`write_html`."""
    import plotly.graph_objects as go

    if not (isinstance(n_frames, int) and n_frames >= 2):
        raise InvalidInputError(f"n_frames must be an integer >= 2, got {n_frames!r}")
    robot, scene = result.robot, result.scene
    traj = np.asarray(result.trajectory)
    q = traj if len(traj) else np.asarray(result.q_path)
    status = getattr(getattr(result, "status", None), "name", "")
    traces = _mesh_traces(scene) if scene is not None else []
    tool_traj = np.asarray(result.tool_trajectory)
    nodes = np.asarray(result.tool_points)
    if len(tool_traj):
        traces.append(go.Scatter3d(x=tool_traj[:, 0], y=tool_traj[:, 1], z=tool_traj[:, 2], mode="lines",
                                   line=dict(color="#1f5fa8", width=5), name="smoothed tool path"))
    if len(nodes):
        traces.append(go.Scatter3d(x=nodes[:, 0], y=nodes[:, 1], z=nodes[:, 2], mode="lines+markers",
                                   line=dict(color="#d9822b", width=2, dash="dash"), marker=dict(size=3),
                                   name="raw tool nodes"))
    arm = _ArmMesh(robot) if getattr(robot, "collision_meshes", None) is not None else None
    if arm is not None and arm.n_vertices:
        n_frames = min(n_frames, max(2, _VERTEX_BUDGET // arm.n_vertices))
    idx = np.unique(np.linspace(0, len(q) - 1, min(n_frames, len(q))).round().astype(int)) if len(q) else np.zeros(0, int)
    caps = [np.asarray(robot.link_capsules(q[i])) for i in idx]
    tools = [np.asarray(robot.fk(q[i]))[:3, 3] for i in idx]
    bodies = [arm.at(q[i]) for i in idx] if arm is not None else []
    tri = arm.triangles if arm is not None else None

    def arm_trace(n: int, **style: Any) -> Any:
        if tri is not None:
            v = bodies[n]
            return go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=tri[:, 0], j=tri[:, 1], k=tri[:, 2], flatshading=True,
                             hoverinfo="skip", **style)
        x, y, z = _arm_xyz(caps[n])
        return go.Scatter3d(x=x, y=y, z=z, **style)

    for label, n, colour in (("start pose", 0, "#2b7bba"), ("goal pose", len(caps) - 1, "#2e9e44")):
        if caps:
            style = (dict(color=colour, opacity=0.25) if tri is not None
                     else dict(mode="lines", line=dict(color=colour, width=4), opacity=0.35, hoverinfo="skip"))
            traces.append(arm_trace(n, name=label, showlegend=True, **style))
    arm_index = len(traces)
    if caps:
        style = (dict(color="#7a8794", opacity=1.0) if tri is not None
                 else dict(mode="lines+markers", line=dict(color="#444444", width=12), marker=dict(size=4, color="#222222")))
        traces.append(arm_trace(0, name="arm", showlegend=True, **style))
        traces.append(go.Scatter3d(x=[tools[0][0]], y=[tools[0][1]], z=[tools[0][2]], mode="markers",
                                   marker=dict(size=6, color="#f0b400", symbol="diamond"), name="tool"))
    s = np.asarray(result.trajectory_s)
    frames = []
    steps = []
    for n, (i, t) in enumerate(zip(idx, tools)):
        name = f"{n}"
        if tri is not None:  # only the vertices move; the triangles stay the first trace's
            v = bodies[n]
            moved = go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2])
        else:
            x, y, z = _arm_xyz(caps[n])
            moved = go.Scatter3d(x=x, y=y, z=z)
        frames.append(go.Frame(name=name, traces=[arm_index, arm_index + 1], data=[
            moved, go.Scatter3d(x=[t[0]], y=[t[1]], z=[t[2]])]))
        label = f"{s[i]:.2f}" if len(s) == len(q) else str(int(i))
        steps.append(dict(method="animate", label=label,
                          args=[[name], dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))]))

    pts = [np.asarray(scene.obstacle_mesh(i)[0]) for i in range(len(scene))] if scene is not None else []
    pts += [c.reshape(-1, 3) for c in caps] + bodies + [p for p in (tool_traj, nodes) if len(p)]
    allp = np.concatenate(pts) if pts else np.zeros((1, 3))
    lo, hi = allp.min(0), allp.max(0)
    half = float(np.max(hi - lo)) * 0.55 or 1.0
    mid = (lo + hi) / 2
    axes = {f"{a}axis": dict(range=[mid[k] - half, mid[k] + half], title=f"{a} [m]") for k, a in enumerate("xyz")}
    fig = go.Figure(data=traces, frames=frames)
    fig.update_layout(
        title=title or f"armplan — {getattr(robot, 'name', 'robot')}: {status} ({len(np.asarray(result.q_path))} nodes, "
                       f"tool path {result.stats.tool_path_length_m:.3f} m)",
        scene=dict(aspectmode="cube", camera=dict(eye=dict(x=1.5, y=-1.6, z=0.9)), **axes),
        margin=dict(l=0, r=0, t=50, b=0),
        legend=dict(x=0.01, y=0.98),
        updatemenus=[dict(type="buttons", showactive=False, x=0.05, y=0.08, xanchor="left", buttons=[
            dict(label="▶ play", method="animate",
                 args=[None, dict(frame=dict(duration=60, redraw=True), fromcurrent=True, transition=dict(duration=0))]),
            dict(label="❚❚ pause", method="animate",
                 args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False), transition=dict(duration=0))]),
        ])],
        sliders=[dict(active=0, x=0.2, len=0.78, y=0.08, currentvalue=dict(prefix="s = "), steps=steps)] if steps else [],
    )
    return fig


def write_html(result: Any, path: str | PathLike[str], *, n_frames: int = 60, title: Optional[str] = None) -> Path:
    """Write a self-contained HTML file (plotly.js inlined, no network needed) of the plan:
    obstacles, tool path and the arm animated along the trajectory; returns the path."""
    out = Path(path)
    if out.suffix.lower() not in (".html", ".htm"):
        raise InvalidInputError(f"path must end in .html, got {str(path)!r}")
    fig = figure_html(result, n_frames=n_frames, title=title)
    fig.write_html(str(out), include_plotlyjs=True, full_html=True, auto_play=False,
                   config={"displaylogo": False, "responsive": True})
    return out
