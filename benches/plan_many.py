"""Throughput of ap.plan_many: 1000 Table VII queries with 1 and 2 workers (threads backend).

    python benches/plan_many.py [--n 1000] [--workers 1 2] [--planner arm|search|grid] [--processes] [--ray]
                                [--rounds K]

`--planner arm` (default) plans whole-arm motions with ap.plan on Table VII's seeded random
start/goal poses (Case 1 and Case 2, radius 0.05 m, n/2 pairs each). `--planner search` / `grid` run the
end-effector search alone (ap.search.improved_astar / grid_astar on Table I/III points jittered
by a seeded ±1 unit) — the same batch machinery on a kernel that exists without the arm planner. The results
of every worker count must be identical (checked). Prints one table row per worker count; with
`--rounds K` the threads runs are repeated K times, alternating, and the median of each round's
speed-up over its own one-worker run is printed (a shared host's CPU speed drifts between runs).
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import time

import numpy as np

import armplan as ap


def arm_batches(n: int):
    robot = ap.robots.aubo_i10()
    out = []
    for case in ("case1", "case2"):
        starts, goals = ap.paper.table7_queries(case, 0.05, n // 2)
        out.append((robot, ap.paper.arm_cases()[case].scene(), list(zip(starts, goals)), None))
    return out


def search_planner(robot, scene, *, start, goal, step, goal_tolerance, algorithm="improved_astar"):
    return getattr(ap.search, algorithm)(scene, start, goal, step=step, goal_tolerance=goal_tolerance)


def search_batches(n: int, algorithm: str):
    probs = ap.paper.point_problems()
    rng = np.random.default_rng(6)
    names = ["env1", "env2", "env3", "env4", "case1", "case2", "case3", "case4"]
    out = []
    for name in names:
        p = probs[name]
        qs = []
        while len(qs) < n // len(names):
            s, g = p.start + rng.uniform(-1, 1, 3), p.goal + rng.uniform(-1, 1, 3)
            if not p.scene.contains_point(s) and not p.scene.contains_point(g):
                qs.append((s, g))

        out.append((None, p.scene, qs, functools.partial(search_planner, step=p.step, goal_tolerance=p.goal_tolerance, algorithm=algorithm)))
    return out


def key(r):
    if hasattr(r, "trajectory"):
        return (r.status, r.trajectory.tobytes())
    return (getattr(r, "status", None), np.asarray(getattr(r, "points", [])).tobytes())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--planner", choices=["arm", "search", "grid"], default="arm")
    parser.add_argument("--ray", action="store_true", help="also run backend='ray' with the largest worker count")
    parser.add_argument("--processes", action="store_true", help="also run backend='processes' with each worker count > 1")
    parser.add_argument("--rounds", type=int, default=1, help="repeat the threads runs, alternating; print median speed-ups")
    args = parser.parse_args()
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
    print(f"machine: {platform.machine()} {cpu}, nproc={os.cpu_count()}, python {platform.python_version()}, armplan {ap.__version__}")
    if args.planner == "arm":
        batches = arm_batches(args.n)
    else:
        batches = search_batches(args.n, "improved_astar" if args.planner == "search" else "grid_astar")
    total = sum(len(b[2]) for b in batches)
    print(f"{total} queries, planner={args.planner}, load average before: {os.getloadavg()[0]:.2f}")
    print(f"{'backend':9} {'workers':>7} {'seconds':>8} {'plans/s':>8} {'speed-up':>8} {'success':>8}")
    base = None
    reference = None
    runs = [("threads", w) for _ in range(args.rounds) for w in args.workers]
    runs += [("processes", w) for w in args.workers if w > 1 and args.processes]
    runs += [("ray", max(args.workers))] if args.ray else []
    seconds: dict[int, list[float]] = {}
    for backend, w in runs:
        if backend == "ray":
            import ray

            ray.init(num_cpus=w, include_dashboard=False, log_to_driver=False, configure_logging=False)
        t0 = time.perf_counter()
        results = []
        for robot, scene, qs, planner in batches:
            results += ap.plan_many(robot, scene, qs, workers=w, backend=backend, planner=planner, progress=False)
        dt = time.perf_counter() - t0
        if backend == "ray":
            ray.shutdown()
        keys = [key(r) for r in results]
        if reference is None:
            reference = keys
        assert keys == reference, f"results differ with {backend} x{w}"
        if backend == "threads":
            seconds.setdefault(w, []).append(dt)
            if w == args.workers[0]:
                base = dt  # each round against its own first worker count
        base = base or dt
        ok = sum(bool(r) for r in results)
        print(f"{backend:9} {w:7d} {dt:8.2f} {total / dt:8.1f} {base / dt:7.2f}x {ok:4d}/{total}")
    if args.rounds > 1:
        first = seconds[args.workers[0]]
        for w in args.workers[1:]:
            ratios = sorted(a / b for a, b in zip(first, seconds[w]))
            print(f"threads x{w} over x{args.workers[0]}, {len(ratios)} alternating rounds: median speed-up "
                  f"{statistics.median(ratios):.2f}x (min {ratios[0]:.2f}, max {ratios[-1]:.2f})")
    print(f"results identical across worker counts: yes; load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
