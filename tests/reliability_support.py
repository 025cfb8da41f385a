"""Shared by the reliability tests: seeded random arm queries and an independent validator.

The validator is written here, in numpy, on purpose: it shares no collision code with the
core. It composes each capsule's link-frame end points with ``Robot.link_frames`` (the chain
product itself is checked against a numpy product of the URDF in test_robot.py), samples the
capsule axis densely, and takes exact point-to-oriented-box distances. Sampling can only
over-estimate a segment's distance, so every violation it reports is real.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import armplan as ap


@dataclass(frozen=True)
class Query:
    scene: ap.Scene
    boxes: tuple[ap.Box, ...]
    start: np.ndarray
    goal: np.ndarray


def random_boxes(rng: np.random.Generator, n: int) -> tuple[ap.Box, ...]:
    """`n` boxes in the arm's workspace ring (0.3-0.75 m from the base axis, 0-0.8 m high)."""
    out = []
    for _ in range(n):
        r, phi = rng.uniform(0.3, 0.75), rng.uniform(-np.pi, np.pi)
        center = [r * np.cos(phi), r * np.sin(phi), rng.uniform(0.0, 0.8)]
        out.append(ap.Box(center=center, size=rng.uniform(0.05, 0.25, 3), rpy=[0.0, 0.0, rng.uniform(-np.pi, np.pi)]))
    return tuple(out)


def state_free(robot: ap.Robot, scene: ap.Scene, q: np.ndarray, clearance_m: float) -> bool:
    ok, _, _ = ap.planning.planner.validate_q_path(robot, scene, q[None, :], clearance_m=clearance_m)
    return ok


def random_queries(robot: ap.Robot, n: int, seed: int, *, clearance_m: float = 0.015) -> list[Query]:
    """`n` queries: a random scene of 1-4 boxes, start and goal configurations free in it."""
    rng = np.random.default_rng(seed)
    lim = np.clip(robot.joint_limits, -np.pi, np.pi)
    out: list[Query] = []
    while len(out) < n:
        boxes = random_boxes(rng, int(rng.integers(1, 5)))
        scene = ap.Scene(boxes)
        qs = [rng.uniform(lim[:, 0], lim[:, 1]) for _ in range(6)]
        free = [q for q in qs if state_free(robot, scene, q, clearance_m)]
        if len(free) >= 2:
            out.append(Query(scene, boxes, free[0], free[1]))
    return out


def random_scene_queries(robot: ap.Robot, n_scenes: int, per_scene: int, seed: int, *,
                         clearance_m: float = 0.015) -> list[tuple[tuple[ap.Box, ...], ap.Scene, list[tuple[np.ndarray, np.ndarray]]]]:
    """`n_scenes` random scenes of 1-4 boxes, each with `per_scene` free (start, goal) pairs."""
    rng = np.random.default_rng(seed)
    lim = np.clip(robot.joint_limits, -np.pi, np.pi)
    out = []
    while len(out) < n_scenes:
        boxes = random_boxes(rng, int(rng.integers(1, 5)))
        scene = ap.Scene(boxes)
        free: list[np.ndarray] = []
        for _ in range(20 * per_scene):
            q = rng.uniform(lim[:, 0], lim[:, 1])
            if state_free(robot, scene, q, clearance_m):
                free.append(q)
            if len(free) == 2 * per_scene:
                break
        if len(free) == 2 * per_scene:
            out.append((boxes, scene, [(free[2 * i], free[2 * i + 1]) for i in range(per_scene)]))
    return out


def _box_frames(boxes: tuple[ap.Box, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    centers = np.array([b.center for b in boxes], dtype=float).reshape(-1, 3)
    halves = np.array([b.size for b in boxes], dtype=float).reshape(-1, 3) / 2
    rots = np.array([ap.rotation_from_rpy(b.rpy) for b in boxes], dtype=float).reshape(-1, 3, 3)
    return centers, halves, rots


def point_box_distance(points: np.ndarray, boxes: tuple[ap.Box, ...]) -> np.ndarray:
    """Exact signed distance `(P, B)` from points `(P, 3)` to oriented boxes."""
    c, h, r = _box_frames(boxes)
    local = np.einsum("bji,pbj->pbi", r, points[:, None, :] - c[None])  # R^T (p - c)
    q = np.abs(local) - h[None]
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=2)
    inside = np.minimum(q.max(axis=2), 0.0)
    return outside + inside


def capsule_clearance(robot: ap.Robot, boxes: tuple[ap.Box, ...], q_samples: np.ndarray,
                      axis_step_m: float = 0.006) -> np.ndarray:
    """Smallest (sampled) capsule-surface-to-box distance at each configuration `(M,)`."""
    out = np.full(len(q_samples), np.inf)
    caps = robot.capsules
    if not boxes or not caps or len(q_samples) == 0:
        return out
    links = robot.link_names
    frames = np.array([robot.link_frames(q) for q in q_samples])  # (M, L, 4, 4)
    for cap in caps:
        f = frames[:, links.index(cap.link)]  # (M, 4, 4)
        a = f[:, :3, :3] @ np.asarray(cap.p0) + f[:, :3, 3]
        b = f[:, :3, :3] @ np.asarray(cap.p1) + f[:, :3, 3]
        length = float(np.linalg.norm(np.asarray(cap.p1) - np.asarray(cap.p0)))  # rigid: same for every q
        n = max(2, int(np.ceil(length / axis_step_m)) + 1)
        t = np.linspace(0.0, 1.0, n)
        pts = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]  # (M, n, 3)
        d = point_box_distance(pts.reshape(-1, 3), boxes).reshape(len(q_samples), -1)
        out = np.minimum(out, d.min(axis=1) - cap.radius)
    return out


def densify(traj: np.ndarray, max_step_rad: float) -> np.ndarray:
    """Linear interpolation of a joint trajectory so no joint moves more than `max_step_rad`."""
    rows = [traj[:1]]
    for a, b in zip(traj[:-1], traj[1:]):
        n = max(1, int(np.ceil(np.abs(b - a).max() / max_step_rad)))
        rows.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    return np.concatenate(rows)


def plan_fingerprint(result: ap.PlanResult) -> bytes:
    """Everything that must be bit-identical between equal plans."""
    return b"|".join([
        result.status.name.encode(),
        np.ascontiguousarray(result.q_path).tobytes(),
        np.ascontiguousarray(result.trajectory).tobytes(),
        str(result.stats.nodes_expanded).encode(),
    ])
