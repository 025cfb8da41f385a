"""Soak: many plans through ap.plan_many with resident memory flat and results identical to a
sequential run (issue 13 item 6). A benchmark script, not a CI test.

    python benches/soak.py [--n 10000] [--rounds 10] [--workers 2] [--backends threads processes]

The queries are Table VII's seeded start/goal poses (Case 1 and Case 2, r = 0.05 m), repeated
until there are `n`; they are planned `rounds` times in chunks of n/rounds per backend. After
each chunk it records the resident set size (VmRSS, kB) of this process and of its child
processes alive at that moment (the process backend spawns its workers per call and they have
exited by then, so for it the parent's memory is what could accumulate). The first chunk is the warm-up; growth is measured
from the end of the first chunk to the end of the last, and must stay below 5%.

Every result of every backend is compared with the sequential reference (one `ap.plan` call per
query, in order): the same status and the same trajectory, bit for bit.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import armplan as ap


def rss_kb(pid: int) -> int:
    """VmRSS of `pid` in kB (0 when the process is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def children(pid: int) -> list[int]:
    """Direct child processes of `pid`, from /proc."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        # pid (comm) state ppid ...: comm may contain spaces, so split after the last ')'.
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[1]) == pid:
            out.append(int(entry.name))
    return out


def total_rss_kb() -> tuple[int, int]:
    """(this process, its children) resident memory in kB."""
    me = os.getpid()
    return rss_kb(me), sum(rss_kb(c) for c in children(me))


def queries(n: int):
    robot = ap.robots.aubo_i10()
    batches = []
    for case in ("case1", "case2"):
        starts, goals = ap.paper.table7_queries(case, 0.05)
        pairs = list(zip(starts, goals))
        reps = -(-n // (2 * len(pairs)))
        batches.append((ap.paper.arm_cases()[case].scene(), (pairs * reps)[: n // 2]))
    return robot, batches


def fingerprint(r) -> tuple:
    return (getattr(r, "status", None), np.asarray(getattr(r, "trajectory", [])).tobytes())


def main() -> int:
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("--n", type=int, default=10_000)
    ap_.add_argument("--rounds", type=int, default=10)
    ap_.add_argument("--workers", type=int, default=2)
    ap_.add_argument("--backends", nargs="+", default=["threads", "processes"])
    args = ap_.parse_args()
    robot, batches = queries(args.n)
    print(f"# soak: {args.n} plans per backend, {args.rounds} chunks, {args.workers} workers; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cpus, python {sys.version.split()[0]}, "
          f"armplan {ap.__version__}")

    t0 = time.perf_counter()
    reference = {i: [fingerprint(ap.plan(robot, scene, start=s, goal=g)) for s, g in pairs]
                 for i, (scene, pairs) in enumerate(batches)}
    n_ok = sum(1 for ref in reference.values() for status, _ in ref if status is ap.PlanStatus.SUCCESS)
    print(f"sequential reference: {args.n} plans in {time.perf_counter() - t0:.1f} s, {n_ok} successes")

    failed = False
    for backend in args.backends:
        rows = []
        mismatches = 0
        t0 = time.perf_counter()
        for round_ in range(args.rounds):
            for i, (scene, pairs) in enumerate(batches):
                size = len(pairs) // args.rounds
                lo = round_ * size
                chunk = pairs[lo : lo + size]
                got = ap.plan_many(robot, scene, chunk, backend=backend, workers=args.workers, progress=False)
                mismatches += sum(fingerprint(r) != reference[i][lo + k] for k, r in enumerate(got))
            rows.append(total_rss_kb())
        elapsed = time.perf_counter() - t0
        warm = rows[0][0] + rows[0][1]
        last = rows[-1][0] + rows[-1][1]
        growth = (last - warm) / warm
        print(f"\n{backend}: {args.n} plans in {elapsed:.1f} s ({args.n / elapsed:.0f} plans/s), "
              f"{mismatches} results differ from the sequential run")
        print("chunk  rss_self_MB  rss_children_MB")
        for k, (me, kids) in enumerate(rows):
            print(f"{k:5d}  {me / 1024:11.1f}  {kids / 1024:15.1f}")
        print(f"growth after warm-up: {100 * growth:+.2f}% (limit +5%)")
        failed |= mismatches > 0 or growth >= 0.05
    print("\nRESULT:", "FAIL" if failed else "PASS")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
