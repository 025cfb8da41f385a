"""Baselines with the same inputs and result type as :func:`armplan.plan` — they are planners
of the same core call (``plan(..., planner="jia_astar" | "rrt_connect")``).

``jia_astar``: Jia's joint-space A* (the paper's §4.2 comparison): A* over the six joint angles
on a lattice of step ``step_rad`` (every subset of joints moved by ±step: 728 neighbours),
``G = Σ‖Δq‖∞``, ``H = max_m |q[m] − q_goal[m]|``, with the planner's state and motion checks.
"""

from __future__ import annotations

from typing import Any

from .planner import PlannerSettings, plan
from .result import PlanResult

__all__ = ["jia_astar"]


def jia_astar(robot: Any, scene: Any, start: Any, goal: Any, *, step_rad: float = 0.1,
              settings: PlannerSettings | None = None) -> PlanResult:
    """Jia's joint-space A* from `start` to `goal` (joint vectors or flange poses).

    Parameters
    ----------
    robot, scene : armplan.Robot, armplan.Scene
    start, goal : (6,) joints (rad) or (4, 4) ``world_from_flange``
        Poses go through IK (goal: nearest the start configuration).
    step_rad : float
        Lattice step of every joint (rad).
    settings : PlannerSettings, optional
        Clearance, validation resolution, node and time limits are taken from it.

    Returns
    -------
    PlanResult
        The trajectory is the piecewise-linear path sampled finely (no spline), validated.
    """
    s = (settings if settings is not None else PlannerSettings())
    s = s.replace(jia_step_rad=step_rad, smoothing=False) if isinstance(s, PlannerSettings) else s
    return plan(robot, scene, start=start, goal=goal, settings=s, planner="jia_astar")
