"""Limits of a long search (issue 7): the time limit is honoured within 10 %, max_nodes caps
work and memory, and Ctrl-C during a long call raises KeyboardInterrupt within a second."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import armplan as ap
from armplan.search import SearchStatus

# A wide wall between start and goal with a fine lattice: the grid A* needs millions of
# expansions, so it runs until a limit stops it.
SLOW = textwrap.dedent(
    """
    import armplan as ap
    scene = ap.Scene([ap.Box(center=[0, 0, 0], size=[200, 1, 200])], inflation=0.5)
    start, goal = [0.0, -5.0, 0.0], [0.0, 5.0, 0.0]
    """
)


def slow_problem():
    ns: dict = {}
    exec(SLOW, ns)
    return ns["scene"], ns["start"], ns["goal"]


@pytest.mark.parametrize("limit", [0.2, 0.5, 1.0])
def test_grid_search_stops_soon_after_its_time_limit(limit):
    # Within 10% or 50 ms, whichever is more: a loaded 2-core machine preempts the search for
    # tens of ms (0.223 s was seen for a 0.2 s limit); the search itself checks every few nodes.
    scene, start, goal = slow_problem()
    t0 = time.perf_counter()
    r = ap.search.grid_astar(scene, start, goal, step=0.05, max_nodes=10**12, time_limit_secs=limit)
    wall = time.perf_counter() - t0
    assert r.status is SearchStatus.TIME_LIMIT
    slack = max(0.1 * limit, 0.05)
    # time_secs counts from the search's start, a few µs after the deadline was set from the
    # limit (0.199999268 s was seen for 0.2 s): at most a millisecond early.
    assert limit - 1e-3 <= r.time_secs < limit + slack, r.time_secs
    assert wall < limit + slack + 0.05, wall  # the binding adds at most a poll interval's worth


def test_node_limit_caps_expansions_and_memory():
    """A huge node budget on an unbounded search grows memory; max_nodes bounds it."""
    scene, start, goal = slow_problem()
    code = SLOW + textwrap.dedent(
        """
        import resource, sys
        n = int(sys.argv[1])
        r = ap.search.grid_astar(scene, start, goal, step=0.05, max_nodes=n, time_limit_secs=60)
        assert r.status.name == "NODE_LIMIT" and r.nodes_expanded == n, (r.status, r.nodes_expanded)
        print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
        """
    )
    rss = {}
    for n in (1_000, 200_000):
        out = subprocess.run([sys.executable, "-c", code, str(n)], capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        rss[n] = int(out.stdout.split()[-1])  # KiB on Linux
    # 200k expansions of a 26-connected lattice generate ~5M nodes at most; a node is < 64 B of
    # node table + hash entry + heap entry, so the growth stays well under 1 GiB.
    grown_mib = (rss[200_000] - rss[1_000]) / 1024
    assert grown_mib < 1024, grown_mib


def test_time_limit_zero_and_nan_are_rejected():
    scene, start, goal = slow_problem()
    for bad in (0, -1.0, math.nan):
        with pytest.raises(ap.errors.InvalidInputError, match="time_limit_secs"):
            ap.search.grid_astar(scene, start, goal, time_limit_secs=bad)


def run_and_interrupt(code: str) -> tuple[float, float, str, str]:
    """Runs `code` (which prints "ready" just before its long call and "interrupted <secs>" on
    KeyboardInterrupt) in a subprocess, sends SIGINT 1 s after "ready"; returns the latency
    from signal to process exit, how long the call ran, and the output."""
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(1.0)  # well inside the long call
        assert proc.poll() is None, "the call ended before the signal: the problem is not slow enough"
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
        latency = time.perf_counter() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert out.startswith("interrupted"), (out, err)
    return latency, float(out.split()[1]), out, err


def test_ctrl_c_interrupts_a_long_search_within_a_second():
    # The improved A* exhausts even sealed goals in well under a second, so the grid A* (same
    # binding path, run_interruptible in rust/py/interrupt.rs) is the long call here.
    code = SLOW + textwrap.dedent(
        """
        import sys, time
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            r = ap.search.grid_astar(scene, start, goal, step=0.05, max_nodes=10**12, time_limit_secs=60)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - t0, flush=True)
            sys.exit(0)
        print("finished", r.status.name, time.perf_counter() - t0, flush=True)
        """
    )
    latency, ran, _, _ = run_and_interrupt(code)
    assert ran > 0.9, ran  # it was interrupted, not finished early
    assert latency < 1.0, latency
    print(f"grid_astar: Ctrl-C honoured after {latency * 1e3:.0f} ms (process exit included)")


def test_ctrl_c_interrupts_a_long_plan_within_a_second():
    # A fine IK spacing makes the flange path ~1e6 IK + potential-field nodes: a plan of
    # several seconds with a 60 s limit. The start is regular: from q = 0 (wrist-singular) the
    # walk is stuck at once and the fallback's straight joint motion ends the plan in ms. _core.plan runs under run_interruptible with the cancel
    # flag polled wherever the planner checks its deadline.
    code = textwrap.dedent(
        """
        import sys, time
        import numpy as np
        import armplan as ap
        robot = ap.robots.ur5()
        goal = robot.fk(np.array([0.3, -1.2, 1.3, -1.6, -1.57, 0.0]))
        start = np.array([-0.5, -1.0, 1.0, -1.5, -1.5, 0.0])  # regular (see above)
        settings = ap.PlannerSettings(ik_step_m=5e-7, max_nodes=10**9, time_limit_secs=60)
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            r = ap.plan(robot, ap.Scene([]), start=start, goal=goal, settings=settings)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - t0, flush=True)
            sys.exit(0)
        print("finished", r.status.name, time.perf_counter() - t0, flush=True)
        """
    )
    latency, ran, _, _ = run_and_interrupt(code)
    assert ran > 0.9, ran
    assert latency < 1.0, latency
    print(f"plan: Ctrl-C honoured after {latency * 1e3:.0f} ms (process exit included)")


def test_ctrl_c_interrupts_plan_many_on_worker_threads_within_a_second():
    # Signals reach only the main thread; plan_many sets the core's process-wide cancel so the
    # workers' plans stop too (before: 25 s, the plans ran to completion). Start: as above.
    code = textwrap.dedent(
        """
        import sys, time
        import numpy as np
        import armplan as ap
        from armplan import _core
        robot = ap.robots.ur5()
        goal = robot.fk(np.array([0.3, -1.2, 1.3, -1.6, -1.57, 0.0]))
        start = np.array([-0.5, -1.0, 1.0, -1.5, -1.5, 0.0])  # regular (see above)
        settings = ap.PlannerSettings(ik_step_m=5e-7, max_nodes=10**9, time_limit_secs=60)
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            ap.plan_many(robot, ap.Scene([]), [(start, goal)] * 4, workers=2, settings=settings, progress=False)
        except KeyboardInterrupt:
            # The process-wide cancel is lifted again: a new plan works.
            r = ap.plan(robot, ap.Scene([]), start=np.zeros(6), goal=goal)
            assert r, r.status
            print("interrupted", time.perf_counter() - t0, flush=True)
            sys.exit(0)
        print("finished", time.perf_counter() - t0, flush=True)
        """
    )
    latency, ran, _, _ = run_and_interrupt(code)
    assert ran > 0.9, ran
    assert latency < 1.0, latency
    print(f"plan_many: Ctrl-C honoured after {latency * 1e3:.0f} ms (process exit included)")
