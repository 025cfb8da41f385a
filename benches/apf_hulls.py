"""The posture field on the robot's hulls vs on its bounding capsules (issue 11 item 4), side by side
in one run on problems written by benches/realistic.py (the mesh robot, ``ap.robots.ur5_robotiq()``):

    python benches/apf_hulls.py /work/prompts/rq4 [--repeats 3] [--families cage,box]

Per problem both variants are planned ``--repeats`` times, interleaved (the order alternates, so
load drifts hit both alike): ``PostureStage(on_hulls=False)`` (each link's bounding capsule, the
field before the hulls) and the default (each link's nearest pair on its convex hulls). Printed:
success, plans that needed the joint-space fallback, the posture stage's time (median over the
repeats, then median and sum over the problems), plan wall time (same), and the paths that differ.
Every success is re-checked by tests/oracle (coal on the meshes) at 0.001 rad against the
clearance the result states: "violations".
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402
from oracle import default_checker  # noqa: E402

VARIANTS = {"capsules": False, "hulls": True}


@dataclass
class Tally:
    solved: int = 0
    fallback_plans: int = 0
    violations: int = 0
    posture_ms: list[float] = field(default_factory=list)
    wall_ms: list[float] = field(default_factory=list)
    adjustments: int = 0


def settings(on_hulls: bool) -> ap.PlannerSettings:
    base = ap.PlannerSettings()
    return base.replace(posture=base.posture.replace(on_hulls=on_hulls))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folder", type=Path)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--families", default="", help="comma-separated subset (default: all found)")
    args = p.parse_args(argv)
    robot = realistic.armplan_robot("mesh")
    wanted = set(filter(None, args.families.split(",")))
    tallies = {name: Tally() for name in VARIANTS}
    differ = 0
    print(f"{'problem':24s} " + "  ".join(f"{n:>8s}: status   posture ms  wall ms fb" for n in VARIANTS))
    for k, js in enumerate(sorted(args.folder.glob("*/*.json"))):
        if wanted and js.parent.name not in wanted:
            continue
        problem = json.loads(js.read_text())
        scene_path = js.with_name(problem["scene"])
        scene = realistic.armplan_scene(scene_path, robot)
        start, goal = np.array(problem["start_q"]), np.array(problem["goal_q"])
        runs: dict[str, list[tuple[ap.PlanResult, float]]] = {n: [] for n in VARIANTS}
        order = list(VARIANTS) if k % 2 == 0 else list(reversed(VARIANTS))
        for _ in range(args.repeats):
            for name in order:
                t0 = time.perf_counter()
                res = ap.plan(robot, scene, start=start, goal=goal, settings=settings(VARIANTS[name]))
                runs[name].append((res, (time.perf_counter() - t0) * 1e3))
        cells = []
        for name, rs in runs.items():
            res = rs[0][0]
            t = tallies[name]
            posture = statistics.median(r.stats.time_per_stage_secs["posture"] * 1e3 for r, _ in rs)
            wall = statistics.median(w for _, w in rs)
            used_fallback = res.stats.time_per_stage_secs["fallback"] > 0
            cells.append(f"{name:>8s}: {res.status.name[:8]:8s} {posture:9.1f} {wall:8.1f} {'F' if used_fallback else '-'}")
            if not res:
                continue
            t.solved += 1
            t.fallback_plans += used_fallback
            t.posture_ms.append(posture)
            t.wall_ms.append(wall)
            t.adjustments += res.stats.posture_adjustments
            rep = default_checker().check_path(np.asarray(res.trajectory), scene_path, resolution_rad=0.001,
                                               obstacle_clearance_m=res.stats.clearance_m)
            t.violations += not rep.ok
        a, b = (np.asarray(runs[n][0][0].q_path) for n in VARIANTS)
        differ += a.shape != b.shape or not np.array_equal(a, b)
        print(f"{problem['name']:24s} " + "  ".join(cells))
    n = sum(1 for js in args.folder.glob("*/*.json") if not wanted or js.parent.name in wanted)
    print(f"\n{n} problems, {args.repeats} repeats each; joint paths that differ between the variants: {differ}")
    print("variant   solved  fallback plans  violations  APF steps  posture median/sum ms  plan median/sum ms")
    for name, t in tallies.items():
        med = (lambda xs: statistics.median(xs) if xs else float("nan"))
        print(f"{name:9s} {t.solved:3d}/{n:<3d} {t.fallback_plans:10d} {t.violations:11d} {t.adjustments:10d}"
              f" {med(t.posture_ms):10.2f} / {sum(t.posture_ms):7.1f} {med(t.wall_ms):10.1f} / {sum(t.wall_ms):7.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
