"""The paper's problems, as reconstructed in ``armplan/data/`` (see ``data/SCENES.md``).

The paper (Tang, Zhou and Xu, Robotica 2023) gives start and goal points and obstacle sizes;
obstacle positions, the arm cases' obstacles and the tool orientations are reconstructions.
Never quote these scenes as the paper's data.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from ..model.scene import Box, Scene
from ..model.transforms import pose_from_xyz_rpy

__all__ = ["PointProblem", "ArmCase", "point_problems", "arm_cases", "table7_queries"]


@dataclass(frozen=True)
class PointProblem:
    """An end-effector (point) search problem of Tables I/III (grid units, step 1)."""

    name: str
    scene: Scene
    start: np.ndarray
    goal: np.ndarray
    step: float
    goal_tolerance: float
    #: The paper's numbers: {"traditional_astar": [nodes, length, time_s], "improved_astar": [...]}
    paper: dict[str, list[float]] = field(default_factory=dict)


@dataclass(frozen=True)
class ArmCase:
    """An AUBO-i10 case of Table VI (metres, radians; tool frame = flange ``wrist3_Link``)."""

    name: str
    obstacles: tuple[Box, ...]
    start_pose: np.ndarray
    goal_pose: np.ndarray
    start_q: np.ndarray
    goal_q: np.ndarray
    #: One collision-free joint path (N, 6): proof the case is solvable, not a path to copy.
    witness_q_path: np.ndarray
    tool_margin: float
    meta: dict[str, Any] = field(default_factory=dict)

    def scene(self, inflation: float = 0.0) -> Scene:
        return Scene(self.obstacles, inflation=inflation)


def _load(name: str) -> dict[str, Any]:
    return json.loads(resources.files("armplan.data").joinpath(name).read_text(encoding="utf-8"))


@lru_cache(maxsize=1)
def point_problems() -> dict[str, PointProblem]:
    """Table I environments ``env1``..``env4`` and Table III cases ``case1``..``case4``."""
    out: dict[str, PointProblem] = {}
    t1 = _load("paper_table1.json")
    for name, env in t1["envs"].items():
        scene = Scene([Box(center=b["center"], size=b["size"]) for b in env["boxes"]], inflation=t1["collision_margin"])
        out[name] = PointProblem(name, scene, np.asarray(env["start"], float), np.asarray(env["goal"], float),
                                 t1["search_step"], t1["goal_tolerance"], t1["paper_table2_reference"][name])
    t3 = _load("paper_table3.json")
    for env in t3["envs"].values():
        scene = Scene([Box(center=b["center"], size=b["size"]) for b in env["boxes"]], inflation=t3["collision_margin"])
        for name, case in env["cases"].items():
            out[name] = PointProblem(name, scene, np.asarray(case["start"], float), np.asarray(case["goal"], float),
                                     t3["search_step"], t3["goal_tolerance"], t3["paper_table5_reference"][name])
    return out


@lru_cache(maxsize=1)
def arm_cases() -> dict[str, ArmCase]:
    """Table VI cases ``case1`` and ``case2`` for the AUBO-i10."""
    t6 = _load("paper_table6.json")
    out = {}
    for name, c in t6["cases"].items():
        witness_file = resources.files("armplan.data").joinpath(c["witness_q_path"])
        with witness_file.open("rb") as fh:
            witness = np.load(fh)
        out[name] = ArmCase(
            name=name,
            obstacles=tuple(Box(center=o["center"], size=o["size"], rpy=o["rpy"], name=o["name"]) for o in c["obstacles"]),
            start_pose=pose_from_xyz_rpy(c["start_pose"]["xyz"], c["start_pose"]["rpy"]),
            goal_pose=pose_from_xyz_rpy(c["goal_pose"]["xyz"], c["goal_pose"]["rpy"]),
            start_q=np.asarray(c["start_q"], float),
            goal_q=np.asarray(c["goal_q"], float),
            witness_q_path=np.asarray(witness, float),
            tool_margin=float(t6["tool_margin"]),
            meta={k: v for k, v in c.items() if k.endswith("_m")},
        )
    return out


def table7_queries(case: str, radius_m: float, n_pairs: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Table VII's seeded random start and goal poses, (n, 4, 4) each, per the file's rule:
    uniform in balls of `radius_m` (0.005 or 0.05) around the case's points, case orientation."""
    t6 = _load("paper_table6.json")
    proto = t6["table7"]
    key = {0.005: "0.005", 0.05: "0.05"}.get(float(radius_m))
    if case not in proto["seeds"] or key is None:
        raise KeyError(f"no Table VII protocol for case={case!r}, radius_m={radius_m!r}")
    rng = np.random.default_rng(proto["seeds"][case][key])
    c = t6["cases"][case]
    n = proto["n_pairs"] if n_pairs is None else int(n_pairs)

    def draw(center: list[float]) -> np.ndarray:
        v = rng.standard_normal(3)
        u = v / np.linalg.norm(v)
        return np.asarray(center) + float(radius_m) * np.cbrt(rng.random()) * u

    starts, goals = [], []
    for _ in range(n):
        s = draw(c["start_pose"]["xyz"])
        g = draw(c["goal_pose"]["xyz"])
        starts.append(pose_from_xyz_rpy(s, c["start_pose"]["rpy"]))
        goals.append(pose_from_xyz_rpy(g, c["goal_pose"]["rpy"]))
    return np.asarray(starts), np.asarray(goals)
