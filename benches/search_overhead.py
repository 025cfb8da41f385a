"""Median wall time per improved A* call from Python vs the core's own time (result.time_secs), same calls,
and the grid A*'s core time on the same scenes.

Run: python benches/search_overhead.py [--cpu]  (Table I and III scenes; the overhead column is the per-call
argument extraction, GIL release and result building, issue 12's <= 2 us target). To compare two builds
side by side, run it once per build in the same session (e.g. with PYTHONPATH pointing at the other
build's python/ directory); the "build" line says which package was imported.
"first us" = median wall time of the first query on a new scene with the same obstacles (the scene's
search cache and site graph, rust/search/scene_cache.rs and site_graph.rs, are built during that
query; the other columns are later queries on a warm scene).
"""
import statistics
import sys
import time

import armplan as ap
from armplan.paper import point_problems

P = point_problems()
print(f"build: {ap.__file__}")

if "--cpu" in sys.argv:
    # CPU time per warm call (time.thread_time, which a preempted thread does not accrue): the
    # steadier comparison on a loaded machine; min over 7 batches.
    batch = {"env1": 400, "env2": 100, "env3": 15, "env4": 10, "case1": 300, "case2": 8, "case3": 8, "case4": 6}
    for name in sorted(P):
        p = P[name]
        ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
        best = float("inf")
        for _ in range(7):
            t0 = time.thread_time()
            for _ in range(batch[name]):
                ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
            best = min(best, (time.thread_time() - t0) / batch[name])
        print(f"{name:6} cpu per call {best * 1e6:9.1f} us")
    sys.exit(0)
print(
    f"{'scene':6} {'nodes':>5} {'checks':>7} {'length':>8} {'py med us':>10} {'core med us':>11} "
    f"{'overhead us':>11} {'first us':>9} {'grid nodes':>10} {'grid core med us':>16}"
)
for name in sorted(P):
    p = P[name]
    wall, core = [], []
    n = 15 if name.startswith("case") else 41
    for _ in range(n):
        t0 = time.perf_counter()
        r = ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
        wall.append(time.perf_counter() - t0)
        core.append(r.time_secs)
    assert r and not p.scene.path_collides(r.points)
    first = []
    for _ in range(5 if name.startswith("case") else 11):
        fresh = ap.Scene(p.scene.obstacles, inflation=p.scene.inflation)
        t0 = time.perf_counter()
        ap.search.improved_astar(fresh, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
        first.append(time.perf_counter() - t0)
    grid = [ap.search.grid_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance) for _ in range(5)]
    assert grid[0], grid[0].status
    mw, mc = statistics.median(wall) * 1e6, statistics.median(core) * 1e6
    over = statistics.median([(w - c) * 1e6 for w, c in zip(wall, core)])
    mg = statistics.median(g.time_secs for g in grid) * 1e6
    print(
        f"{name:6} {r.nodes_expanded:5d} {r.collision_checks:7d} {r.length:8.3f} {mw:10.1f} {mc:11.1f} "
        f"{over:11.1f} {statistics.median(first) * 1e6:9.1f} {grid[0].nodes_expanded:10d} {mg:16.1f}"
    )
