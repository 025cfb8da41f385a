"""Reproduce the paper's Table II (Table I scenes) and Table V (Table III cases) for the two
end-effector searches, beside the paper's numbers; the Rust-vs-pure-Python speed-up of the grid
A*; and a 10/100/1000-box scaling table.

    python benches/paper_tables.py [--repeats 21]

Times are medians of wall time around the Python call (so they include argument conversion).
"exact" says whether every returned segment passed `scene.segment_collides` (and no node is
inside an inflated obstacle).
"""

from __future__ import annotations

import argparse
import heapq
import math
import platform
import statistics
import time

import numpy as np

import armplan as ap


def exact_ok(scene: ap.Scene, pts: np.ndarray) -> bool:
    if len(pts) == 0 or scene.contains_points(pts).any():
        return False
    return not any(scene.segment_collides(a, b) for a, b in zip(pts[:-1], pts[1:]))


def timed(fn, repeats: int):
    times, res = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = fn()
        times.append(time.perf_counter() - t0)
    return res, statistics.median(times)


# --------------------------------------------------------------------------- pure-Python grid A*
def python_grid_astar(boxes, start, goal, step=1.0, tol=1.0, pad=3):
    """The same search as the core's grid A* (lattice, bounds, tie-breaking, strict tests), for
    axis-aligned inflated boxes given as (lo, hi) tuples, in plain Python + heapq."""
    sx, sy, sz = start
    gx, gy, gz = goal

    def inside(p):
        for lo, hi in boxes:
            if lo[0] < p[0] < hi[0] and lo[1] < p[1] < hi[1] and lo[2] < p[2] < hi[2]:
                return True
        return False

    def seg_hits(p, q):
        for lo, hi in boxes:
            t0, t1 = 0.0, 1.0
            ok = True
            for k in range(3):
                d = q[k] - p[k]
                if abs(d) < 1e-300:
                    if not (lo[k] < p[k] < hi[k]):
                        ok = False
                        break
                    continue
                a, b = (lo[k] - p[k]) / d, (hi[k] - p[k]) / d
                if a > b:
                    a, b = b, a
                t0, t1 = max(t0, a), min(t1, b)
                if t0 >= t1 - 1e-12:
                    ok = False
                    break
            if ok:
                return True
        return False

    lo = [min(start[k], goal[k], *(b[0][k] for b in boxes)) for k in range(3)]
    hi = [max(start[k], goal[k], *(b[1][k] for b in boxes)) for k in range(3)]
    imin = [math.floor((lo[k] - start[k]) / step) - pad for k in range(3)]
    imax = [math.ceil((hi[k] - start[k]) / step) + pad for k in range(3)]
    offsets = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1) if (a, b, c) != (0, 0, 0)]
    costs = [math.sqrt(a * a + b * b + c * c) * step for a, b, c in offsets]

    def pos(c):
        return (sx + c[0] * step, sy + c[1] * step, sz + c[2] * step)

    def h(p):
        return math.sqrt((gx - p[0]) ** 2 + (gy - p[1]) ** 2 + (gz - p[2]) ** 2)

    g = {(0, 0, 0): 0.0}
    parent = {(0, 0, 0): None}
    free = {(0, 0, 0): True}
    closed = set()
    seq = 0
    h0 = h(start)
    heap = [(h0, h0, seq, (0, 0, 0))]
    expanded = 0
    while heap:
        _, _, _, c = heapq.heappop(heap)
        if c in closed:
            continue
        closed.add(c)
        expanded += 1
        here = pos(c)
        if h(here) <= tol and (here == tuple(goal) or not seg_hits(here, goal)):
            path = [tuple(goal)] if here == tuple(goal) else [tuple(goal), here]
            k = parent[c]
            while k is not None:
                path.append(pos(k))
                k = parent[k]
            return path[::-1], expanded
        gc = g[c]
        for (a, b, d), cost in zip(offsets, costs):
            n = (c[0] + a, c[1] + b, c[2] + d)
            if not (imin[0] <= n[0] <= imax[0] and imin[1] <= n[1] <= imax[1] and imin[2] <= n[2] <= imax[2]):
                continue
            gn = gc + cost
            if n in free:
                if not free[n] or n in closed or gn >= g[n]:
                    continue
            else:
                free[n] = not inside(pos(n))
                g[n] = math.inf
                if not free[n]:
                    continue
            there = pos(n)
            if seg_hits(here, there):
                continue
            g[n] = gn
            parent[n] = c
            hn = h(there)
            seq += 1
            heapq.heappush(heap, (gn + hn, hn, seq, n))
    return None, expanded


def inflated_boxes(scene: ap.Scene):
    out = []
    for i in range(len(scene)):
        v, _ = scene.obstacle_mesh(i, inflated=True)
        out.append((tuple(v.min(axis=0)), tuple(v.max(axis=0))))
    return out


# --------------------------------------------------------------------------- tables
def paper_table(names, title, repeats):
    problems = ap.paper.point_problems()
    print(f"\n{title}")
    hdr = f"{'scene':6} {'algorithm':12} {'nodes':>7} {'paper':>6} {'length':>8} {'paper':>6} {'time':>11} {'paper s':>8} {'exact':>5}"
    print(hdr)
    print("-" * len(hdr))
    rows = {}
    for name in names:
        p = problems[name]
        kw = dict(step=p.step, goal_tolerance=p.goal_tolerance)
        out = {}
        for algo, fn, key in (
            ("traditional", ap.search.grid_astar, "traditional_astar"),
            ("improved", ap.search.improved_astar, "improved_astar"),
        ):
            res, t = timed(lambda fn=fn: fn(p.scene, p.start, p.goal, **kw), repeats)
            ok = bool(res) and exact_ok(p.scene, res.points)
            pn, pl, pt = p.paper[key]
            print(
                f"{name:6} {algo:12} {res.nodes_expanded:7d} {pn:6.0f} {res.length:8.3f} {pl:6.0f} "
                f"{t * 1e6:9.1f}us {pt:8.3f} {'yes' if ok else 'NO':>5}"
            )
            out[algo] = (res, t)
        (ri, ti), (rg, tg) = out["improved"], out["traditional"]
        print(
            f"{'':6} {'ratio i/t':12} {ri.nodes_expanded / rg.nodes_expanded:7.3f} "
            f"{p.paper['improved_astar'][0] / p.paper['traditional_astar'][0]:6.3f} "
            f"{ri.length / rg.length:8.3f} {'':6} {ti / tg:11.4f} "
            f"{p.paper['improved_astar'][2] / p.paper['traditional_astar'][2]:8.3f}"
        )
        rows[name] = out
    return rows


def python_speedup(repeats_py: int):
    problems = ap.paper.point_problems()
    print("\nGrid A*: Rust core vs pure-Python heapq (same search; nodes must match)")
    print(f"{'scene':6} {'nodes rust':>10} {'nodes py':>9} {'rust ms':>9} {'python ms':>10} {'speed-up':>9}")
    for name in ("env1", "env2", "env3", "env4"):
        p = problems[name]
        boxes = inflated_boxes(p.scene)
        res, tr = timed(lambda: ap.search.grid_astar(p.scene, p.start, p.goal), 11)
        (path, n_py), tp = timed(lambda: python_grid_astar(boxes, tuple(p.start), tuple(p.goal)), repeats_py)
        print(f"{name:6} {res.nodes_expanded:10d} {n_py:9d} {tr * 1e3:9.3f} {tp * 1e3:10.1f} {tp / tr:8.0f}x")


def random_world(n: int, seed: int):
    rng = np.random.default_rng(seed)
    side = 20.0 * (n / 10.0) ** (1 / 3)
    boxes = [ap.Box(center=rng.uniform(0, side, 3), size=rng.uniform(1, 4, 3)) for _ in range(n)]
    scene = ap.Scene(boxes, inflation=0.5)
    queries = []
    while len(queries) < 10:
        c = rng.uniform(0.3 * side, 0.7 * side, 3)
        d = rng.normal(size=3)
        d *= 10.0 / np.linalg.norm(d)
        s, g = c - d, c + d
        if not scene.contains_point(s) and not scene.contains_point(g) and scene.segment_collides(s, g):
            queries.append((s, g))
    return scene, queries


def scaling(repeats: int):
    print("\nScaling: constant density (~10 boxes per 20^3), 10 blocked queries of length 20 per world")
    print(f"{'boxes':>6} {'algorithm':10} {'median us':>10} {'nodes (med)':>11} {'length (med)':>12} {'success':>8}")
    base = {}
    for n in (10, 100, 1000):
        scene, queries = random_world(n, 3)
        for algo, fn in (("improved", ap.search.improved_astar), ("grid", ap.search.grid_astar)):
            times, nodes, lengths, ok = [], [], [], 0
            for s, g in queries:
                res, t = timed(lambda: fn(scene, s, g), repeats)
                times.append(t)
                nodes.append(res.nodes_expanded)
                if res:
                    ok += 1
                    lengths.append(res.length)
            med = statistics.median(times)
            base.setdefault(algo, med)
            print(
                f"{n:6d} {algo:10} {med * 1e6:10.1f} {statistics.median(nodes):11.0f} "
                f"{statistics.median(lengths) if lengths else float('nan'):12.3f} {ok:5d}/10"
                f"   ({med / base[algo]:.2f}x the 10-box world)"
            )


def main() -> None:
    ap_ = argparse.ArgumentParser()
    ap_.add_argument("--repeats", type=int, default=21)
    ap_.add_argument("--python-repeats", type=int, default=3)
    args = ap_.parse_args()
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
    import os

    print(f"machine: {platform.machine()} {cpu}, nproc={os.cpu_count()}, python {platform.python_version()}")
    print(f"medians over {args.repeats} repeats; times are wall time around the Python call")
    paper_table(["env1", "env2", "env3", "env4"], "Table II (Table I environments)", args.repeats)
    paper_table(["case1", "case2", "case3", "case4"], "Table V (Table III cases)", args.repeats)
    python_speedup(args.python_repeats)
    scaling(max(3, args.repeats // 4))


if __name__ == "__main__":
    main()
