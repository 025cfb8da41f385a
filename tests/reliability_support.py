"""Shared by the reliability tests: seeded random arm queries and an independent clearance.

The clearance comes from oracle/capsules.py, which shares no code with armplan: its own FK from
the URDF text, the shipped capsule JSON as data, exact closed-form capsule-box distances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import armplan as ap
from oracle.capsules import CapsuleChecker, densify, load_capsule_model  # noqa: F401  (densify: re-exported)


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


def capsule_clearance(robot: ap.Robot, boxes: tuple[ap.Box, ...], q_samples: np.ndarray) -> np.ndarray:
    """Smallest capsule-surface-to-box distance at each configuration `(M,)`, exact (the oracle's)."""
    model = load_capsule_model(f"{robot.name}_capsules.json")
    if len(robot.capsules) != len(model.cap_links):
        raise ValueError(f"{robot.name}: {len(robot.capsules)} capsules, the oracle models the shipped {len(model.cap_links)}")
    return CapsuleChecker(model, tuple(boxes), []).clearances(np.asarray(q_samples, float).reshape(-1, 6)).obstacle_m


def plan_fingerprint(result: ap.PlanResult) -> bytes:
    """Everything that must be bit-identical between equal plans."""
    return b"|".join([
        result.status.name.encode(),
        np.ascontiguousarray(result.q_path).tobytes(),
        np.ascontiguousarray(result.trajectory).tobytes(),
        str(result.stats.nodes_expanded).encode(),
    ])
