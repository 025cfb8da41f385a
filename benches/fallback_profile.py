#!/usr/bin/env python
"""Where planning time goes on the realistic benchmark, per problem (issue 11 item 6).

    python benches/fallback_profile.py --n 10 --clearance 0
    python benches/fallback_profile.py --n 10 --families cage --planners apf,rrt_connect -v

For every problem of benches/realistic_scenes.py whose start and goal armplan accepts (each checked
alone first; refused ends are counted, not planned), it runs the core planner(s) and prints per
family: solved, median / p95 plan time, how many plans used the joint-space fallback, the fallback's
median time and samples (RRT-Connect iterations), states the validator checked (whole plan and
fallback), and the failures with their messages. ``-v`` prints one line per problem. Wall times on a
shared machine: compare planners within one run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402  (armplan_robot, armplan_scene: the benchmark's own robot and scene)
import realistic_scenes as rs  # noqa: E402
from armplan import _core  # noqa: E402


def med(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def p95(xs: list[float]) -> float:
    return float(np.percentile(xs, 95)) if xs else float("nan")


def end_refused(robot: Any, scene: Any, q: np.ndarray, settings: Any) -> str | None:
    """The status of planning from ``q`` to itself when it is not a success (the end is refused)."""
    q2 = np.asarray(q, float).reshape(1, 6)
    r = _core.plan(robot._core, scene._core, q2, q2, settings, "apf")
    return None if r.status.name == "SUCCESS" else f"{r.status.name}: {r.message}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=10, help="problems per family")
    p.add_argument("--families", default=",".join(rs.FAMILIES))
    p.add_argument("--seed", type=int, default=0, help="benchmark seed (problems)")
    p.add_argument("--clearance", type=float, default=0.0, help="clearance_m (default 0)")
    p.add_argument("--planners", default="apf", help="comma-separated core planners (apf, rrt_connect)")
    p.add_argument("--repeat", type=int, default=1, help="runs per problem (the median is kept)")
    p.add_argument("--out", type=Path, default=Path("/tmp/fb_profile"), help="where problem files go")
    p.add_argument("--only", default="", help="comma-separated problem names (e.g. cage_003): only these")
    p.add_argument("--json", type=Path, help="also write every row here")
    p.add_argument("-v", "--verbose", action="store_true")
    args = p.parse_args(argv)
    robot = realistic.armplan_robot("mesh")
    settings = ap.PlannerSettings(clearance_m=args.clearance)
    planners = [x for x in args.planners.split(",") if x]
    print(f"# machine: {realistic.machine()}")
    print(f"# command: python benches/fallback_profile.py {' '.join(argv if argv is not None else sys.argv[1:])}")
    rows: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    refused: Counter = Counter()
    for family in [f for f in args.families.split(",") if f]:
        for i in range(args.n):
            if args.only and f"{family}_{i:03d}" not in args.only.split(","):
                continue
            problem = rs.generate(family, i, args.seed)
            scene_path, _ = rs.write_problem(problem, args.out / family)
            scene = realistic.armplan_scene(scene_path, robot)
            why = end_refused(robot, scene, problem.start_q, settings) or end_refused(
                robot, scene, problem.goal_q, settings)
            if why:
                refused[family] += 1
                if args.verbose:
                    print(f"  {problem.name}: end refused ({why[:100]})")
                continue
            for planner in planners:
                runs = []
                for _ in range(args.repeat):
                    t0, c0 = time.perf_counter(), time.process_time()
                    r = _core.plan(robot._core, scene._core, problem.start_q.reshape(1, 6), problem.goal_q.reshape(1, 6),
                                   settings, planner)
                    runs.append((time.perf_counter() - t0, time.process_time() - c0, r))
                runs.sort(key=lambda x: x[0])
                dt, cpu, r = runs[len(runs) // 2]
                t = dict(r.time_per_stage_secs)
                row = {"name": problem.name, "ok": r.status.name == "SUCCESS", "status": r.status.name,
                       "message": r.message, "ms": dt * 1e3, "cpu_ms": cpu * 1e3, "fallback_ms": t["fallback"] * 1e3,
                       "search_ms": t["search"] * 1e3, "posture_ms": t["posture"] * 1e3,
                       "smoothing_ms": t["smoothing"] * 1e3, "validation_ms": t["validation"] * 1e3,
                       "stretches": len(r.fallback_stretches), "samples": r.fallback_samples,
                       "states": r.states_checked, "fallback_states": r.fallback_states_checked,
                       "waypoints": len(r.q_path), "flange_path": len(r.searched_tool_path) > 0}
                rows[(family, planner)].append(row)
                if args.verbose:
                    print(f"  {problem.name} {planner}: {row['status']} {row['ms']:.1f} ms (cpu {row['cpu_ms']:.1f}; search {row['search_ms']:.1f}, "
                          f"posture {row['posture_ms']:.1f}, fallback {row['fallback_ms']:.1f} ms / "
                          f"{row['stretches']} stretches / {row['samples']} samples / {row['fallback_states']} states, "
                          f"smoothing {row['smoothing_ms']:.1f}) states {row['states']}, {row['waypoints']} waypoints"
                          + ("" if row["ok"] else f" -- {row['message'][:160]}"), flush=True)
        print(f"#   {family} done", file=sys.stderr, flush=True)
    print()
    print(f"clearance_m = {args.clearance:g}; problems whose ends armplan accepts (refused ends not planned).")
    print()
    print("| family | planner | ends refused | solved | median ms | median cpu ms | p95 ms | used fallback | fallback median ms "
          "| fallback p95 ms | samples median | states median | fallback states median | failures |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (family, planner), rs_ in rows.items():
        ok = [x for x in rs_ if x["ok"]]
        fb = [x for x in rs_ if x["stretches"] or x["samples"]]
        fails = Counter(x["status"] for x in rs_ if not x["ok"])
        print(f"| {family} | {planner} | {refused[family]} | {len(ok)}/{len(rs_)} | {med([x['ms'] for x in ok]):.1f} | {med([x['cpu_ms'] for x in ok]):.1f} | "
              f"{p95([x['ms'] for x in ok]):.1f} | {len(fb)} | {med([x['fallback_ms'] for x in fb]):.2f} | "
              f"{p95([x['fallback_ms'] for x in fb]):.2f} | {med([x['samples'] for x in fb]):.0f} | "
              f"{med([x['states'] for x in rs_]):.0f} | {med([x['fallback_states'] for x in fb]):.0f} | "
              f"{', '.join(f'{k} {v}' for k, v in fails.items()) or '-'} |")
    if args.json:
        args.json.write_text(json.dumps({f"{f}/{pl}": v for (f, pl), v in rows.items()}, indent=1), encoding="utf-8")
    failures = [(k, x) for k, v in rows.items() for x in v if not x["ok"]]
    if failures:
        print()
        for (_family, planner), x in failures:
            print(f"# {x['name']} {planner}: {x['status']} after {x['ms']:.0f} ms: {x['message'][:200]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
