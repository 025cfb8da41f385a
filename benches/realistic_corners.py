"""The smoothing's corner blends on problems written by benches/realistic.py: each problem planned with
``corner_blend_tries=0`` (the spline repair's straight spans kept, corners and all) and with the default,
interleaved on one build, and per family the successes with a velocity corner, the smoothing stage's
median time (median of ``--reps`` runs per problem) and the trajectory's joint and tool length.

    python benches/realistic_corners.py /tmp/rq4 [--reps 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("folder", type=Path)
    ap_.add_argument("--reps", type=int, default=3)
    args = ap_.parse_args(argv)
    robot = realistic.armplan_robot("mesh")
    base = ap.PlannerSettings()
    arms = {"corners": base.replace(smoothing=base.smoothing.replace(corner_blend_tries=0)), "blends": base}
    rows: dict[str, dict[str, dict[str, list[float]]]] = {}
    for js in sorted(args.folder.glob("*/*.json")):
        problem = json.loads(js.read_text())
        scene = realistic.armplan_scene(js.with_name(problem["scene"]), robot)
        times: dict[str, list[float]] = {k: [] for k in arms}
        last = {}
        for _ in range(args.reps):
            for k, s in arms.items():
                res = ap.plan(robot, scene, start=np.array(problem["start_q"]), goal=np.array(problem["goal_q"]), settings=s)
                times[k].append(res.stats.time_per_stage_secs["smoothing"] * 1e3)
                last[k] = res
        if not all(last.values()):
            continue
        fam = rows.setdefault(js.parent.name, {k: {"corner": [], "ms": [], "joint": [], "tool": []} for k in arms})
        for k, res in last.items():
            q = np.asarray(res.trajectory, float)
            fam[k]["corner"].append(res.stats.smoothing_velocity_corners)
            fam[k]["ms"].append(statistics.median(times[k]))
            fam[k]["joint"].append(float(np.sum(np.linalg.norm(np.diff(q, axis=0), axis=1))))
            fam[k]["tool"].append(realistic.tool_path_length(q))
    print("| family | successes | with a velocity corner: kept / blended | smoothing ms median | joint len rad median"
          " | tool len m median |")
    print("|---|---|---|---|---|---|")
    med = statistics.median
    for family, fam in rows.items():
        c, b = fam["corners"], fam["blends"]
        print(f"| {family} | {len(b['ms'])} | {sum(x > 0 for x in c['corner'])} / {sum(x > 0 for x in b['corner'])} | "
              f"{med(c['ms']):.1f} / {med(b['ms']):.1f} | {med(c['joint']):.3f} / {med(b['joint']):.3f} | "
              f"{med(c['tool']):.3f} / {med(b['tool']):.3f} |")
    for k in arms:
        every = [x for fam in rows.values() for x in fam[k]["ms"]]
        corners = sum(x > 0 for fam in rows.values() for x in fam[k]["corner"])
        print(f"{k}: {len(every)} successes, {corners} with a velocity corner, smoothing ms median {med(every):.1f}"
              f" (sum {sum(every):.0f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
