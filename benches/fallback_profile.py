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

    python benches/fallback_profile.py --n 5 --against /tmp/pkg_before --rounds 2

``--against DIR`` compares another armplan build (DIR holds its ``armplan`` package) with this one
in one run: each family is profiled by both in turn (``--rounds`` times, alternating, so both see
the same machine load), and a per-family table of before/after medians is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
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


def per_problem(rows: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for x in rows:
        out[x["name"]].append(x)
    return out


def compare(args: argparse.Namespace, argv: list[str]) -> int:
    """Profiles every family with the build in ``args.against`` and with this one, alternating."""
    passed = [a for i, a in enumerate(argv) if a != "--against" and (i == 0 or argv[i - 1] != "--against")]
    print(f"# machine: {realistic.machine()}")
    print(f"# command: python benches/fallback_profile.py {' '.join(argv)}")
    rows: dict[str, dict[str, list[dict[str, Any]]]] = {"before": defaultdict(list), "after": defaultdict(list)}
    with tempfile.TemporaryDirectory() as tmp:
        for family in [f for f in args.families.split(",") if f]:
            for r in range(args.rounds):
                for kind in ("before", "after"):
                    env = dict(os.environ)
                    if kind == "before":
                        env["PYTHONPATH"] = os.pathsep.join([str(args.against), env.get("PYTHONPATH", "")])
                    out = Path(tmp) / f"{kind}_{family}_{r}.json"
                    cmd = [sys.executable, __file__, *passed, "--families", family, "--json", str(out),
                           "--out", str(args.out / kind)]
                    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
                    for v in json.loads(out.read_text(encoding="utf-8")).values():
                        rows[kind][family].extend(v)
            print(f"#   {family} done", file=sys.stderr, flush=True)
    print()
    print("Per problem the median over rounds, then per family the median over problems (fallback columns: "
          "problems whose before-plan used the fallback).")
    print()
    print("| family | plans | used fallback | fallback ms before | after | fallback states before | after "
          "| plan ms before | after | all solved before / after |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    every: dict[str, list[float]] = defaultdict(list)
    for family in rows["before"]:
        b, a = per_problem(rows["before"][family]), per_problem(rows["after"][family])
        names = sorted(set(b) & set(a))
        fb = [n for n in names if any(x["stretches"] or x["samples"] for x in b[n])]
        m = {(kind, key, field): [med([x[field] for x in d[n]]) for n in key_names]
             for kind, d in (("b", b), ("a", a))
             for key, key_names in (("fb", fb), ("all", names))
             for field in ("fallback_ms", "fallback_states", "ms")}
        for k in ("b", "a"):
            every[f"{k}_plan"] += m[(k, "all", "ms")]
            every[f"{k}_fb"] += m[(k, "fb", "fallback_ms")]
        solved = [all(x["ok"] for n in names for x in d[n]) for d in (b, a)]
        print(f"| {family} | {len(names)} | {len(fb)} | {med(m[('b', 'fb', 'fallback_ms')]):.1f} | "
              f"{med(m[('a', 'fb', 'fallback_ms')]):.1f} | {med(m[('b', 'fb', 'fallback_states')]):.0f} | "
              f"{med(m[('a', 'fb', 'fallback_states')]):.0f} | {med(m[('b', 'all', 'ms')]):.1f} | "
              f"{med(m[('a', 'all', 'ms')]):.1f} | {solved[0]} / {solved[1]} |")
    print()
    print(f"all: {len(every['b_plan'])} plans, median {med(every['b_plan']):.1f} -> {med(every['a_plan']):.1f} ms; "
          f"{len(every['b_fb'])} fallbacks, median {med(every['b_fb']):.1f} -> {med(every['a_fb']):.1f} ms")
    return 0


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
    p.add_argument("--against", type=Path, help="folder holding another build's armplan package: compare with it")
    p.add_argument("--rounds", type=int, default=2, help="with --against: alternating rounds per family")
    args = p.parse_args(argv)
    if args.against:
        return compare(args, list(argv if argv is not None else sys.argv[1:]))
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
