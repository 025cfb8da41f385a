"""Where armplan's time goes on problems written by benches/realistic.py: plans each problem of a
``--out`` folder once with the bench's robot and prints the per-stage times of ``result.stats``.

    python benches/realistic.py --n 5 --out /tmp/rq     # writes the problems (and runs the bench)
    python benches/realistic_stages.py /tmp/rq [--robot mesh|vhacd|capsules] [--families cage,box]
        [--planner apf|rrt_connect]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("folder", type=Path)
    ap_.add_argument("--robot", choices=realistic.ROBOTS, default="mesh")
    ap_.add_argument("--families", default="", help="comma-separated subset (default: all found)")
    ap_.add_argument("--planner", default="apf", help="armplan planner (default apf, the paper's pipeline)")
    args = ap_.parse_args(argv)
    robot = realistic.armplan_robot(args.robot)
    wanted = set(filter(None, args.families.split(",")))
    stage_ms: dict[str, list[float]] = {}
    totals, failures = [], []
    for js in sorted(args.folder.glob("*/*.json")):
        if wanted and js.parent.name not in wanted:
            continue
        problem = json.loads(js.read_text())
        scene = realistic.armplan_scene(js.with_name(problem["scene"]), robot)
        t0 = time.perf_counter()
        res = ap.plan(robot, scene, start=np.array(problem["start_q"]), goal=np.array(problem["goal_q"]),
                      planner=args.planner)
        wall_ms = (time.perf_counter() - t0) * 1e3
        stages = {k: v * 1e3 for k, v in res.stats.time_per_stage_secs.items() if v > 0}
        shown = " ".join(f"{k} {v:.1f}" for k, v in stages.items() if v >= 0.1)
        print(f"{problem['name']:24s} {res.status.name:18s} {wall_ms:8.1f} ms  {shown}")
        if not res:
            failures.append(f"{problem['name']}: {res.status.name}")
            continue
        totals.append(wall_ms)
        for k, v in stages.items():
            stage_ms.setdefault(k, []).append(v)
    if not totals:
        print("no successes")
        return 1
    print(f"\n{len(totals)} successes, {len(failures)} failures; median plan {statistics.median(totals):.1f} ms")
    print("stage        plans  median ms  sum ms")
    for k, v in stage_ms.items():
        print(f"{k:12s} {len(v):5d} {statistics.median(v):10.1f} {sum(v):7.0f}")
    for f in failures:
        print(f"  failed: {f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
