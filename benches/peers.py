#!/usr/bin/env python
"""armplan against the planners its users would pick instead, on identical problems (issue 8).

    python benches/peers.py            # full run: >= 20 interleaved repetitions per row
    python benches/peers.py --quick    # smoke run, < 60 s on 2 cores (3 repetitions, short budgets)

Peers: OMPL's Python bindings (``pip install ompl``, the ``bench`` extra) and VAMP
(``vamp-planner``), each only if importable; a missing peer is a printed skip line, never an
error. Every peer sees armplan's own scene: the end-effector problems use armplan's exact
segment test against the inflated obstacles as OMPL's motion validator; the whole-arm problems
use armplan's collision checker for a joint configuration (and a joint segment, when the core
exposes one) as OMPL's validity callbacks. Every whole-arm path (armplan's and the peers') is
re-checked afterwards by tests/oracle/capsules.py, which shares no code with armplan (own URDF
FK, exact distances, self-collision) every 0.001 rad ("invalid" = a capsule touches a raw
obstacle or another checked capsule, "graze" = closer than the required clearance); end-effector
paths by armplan's exact segment test ("graze" = the path enters the inflation margin by more
than 1e-9 of the scene's scale).

Timing: wall clock around the call from Python (solve + simplify for OMPL), warm: methods are
interleaved within each repetition so load noise hits all of them alike, and each timed call is
preceded by an untimed call of the same method (the first call after another method's run pays
for cold caches and fresh pages: up to 10x for a 0.02 ms search right after a 0.5 s RRT* run);
the fixed-budget rows skip that warm call, their time being their budget. Medians over all repetitions (a failed run counts its full time). No absolute
time is asserted: the tables print ratios armplan / peer (< 1 = armplan faster or shorter).
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

import armplan as ap

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from oracle.capsules import CapsuleChecker, load_capsule_model, self_checked_pairs  # noqa: E402

#: Joint spacing of the independent whole-arm re-check (rad); armplan validates at 0.005.
RECHECK_STEP_RAD = 0.001

# --------------------------------------------------------------------------------------- peers

VAMP_BUILD_NOTE = (
    "vamp-planner 0.6.4 is an sdist only; its CMake configure step downloads CPM.cmake, nanobind, "
    "nigh, pdqsort and SIMDxorshift from GitHub, and this machine reaches package registries only"
)


def load_ompl() -> tuple[Any, str]:
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except Exception as exc:  # ImportError, or a broken wheel: either way a skip, not an error
        return None, f"not importable ({type(exc).__name__}: {exc}); `pip install 'armplan[bench]'`"
    ou.setLogLevel(ou.LOG_NONE)
    return (ob, og, ou), ""


def load_vamp() -> tuple[Any, str]:
    # A VAMP built for another CPU (its wheel is compiled with -march=native) dies of SIGILL on import,
    # which no except clause catches: try it in a child process first.
    probe = subprocess.run([sys.executable, "-c", "import vamp"], capture_output=True, check=False)
    if probe.returncode != 0:
        why = f"signal {-probe.returncode}" if probe.returncode < 0 else probe.stderr.decode(errors="replace").strip()[-200:]
        return None, f"not importable here ({why}); {VAMP_BUILD_NOTE}"
    try:
        import vamp  # type: ignore[import-not-found]
    except Exception as exc:
        return None, f"not importable ({type(exc).__name__}: {exc}); {VAMP_BUILD_NOTE}"
    return vamp, ""


# ------------------------------------------------------------------------------------- results


@dataclass
class Run:
    ok: bool
    time_s: float
    points: np.ndarray  # (N, 3) tool path (empty unless ok)
    q_path: np.ndarray | None = None  # (N, 6) joint path for arm problems
    checks: int = 0  # validity callbacks into armplan (peers) or core collision queries (armplan)
    callback_s: float = 0.0  # peers: wall time spent inside the Python validity callbacks
    stages: dict[str, float] = field(default_factory=dict)  # armplan plan: seconds per stage


@dataclass
class Row:
    problem: str
    method: str
    runs: list[Run] = field(default_factory=list)
    invalid: int = 0
    graze: int = 0
    clearances: list[float] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    note: str = ""

    @property
    def n_ok(self) -> int:
        return sum(r.ok for r in self.runs)

    def median_time(self) -> float:
        return statistics.median(r.time_s for r in self.runs) if self.runs else float("nan")

    def median_length(self) -> float:
        lengths = [polyline_length(r.points) for r in self.runs if r.ok]
        return statistics.median(lengths) if lengths else float("nan")

    def median_joint_length(self) -> float:
        lengths = [polyline_length(r.q_path) for r in self.runs if r.ok and r.q_path is not None]
        return statistics.median(lengths) if lengths else float("nan")

    def min_clearance(self) -> float:
        return min(self.clearances) if self.clearances else float("nan")

    def median_checks(self) -> float:
        return statistics.median(r.checks for r in self.runs) if self.runs else float("nan")

    #: seconds per validity callback, from the untimed instrumented calibration runs (peers only)
    per_check_s: float = float("nan")

    def median_callback(self) -> float:
        """Estimated time inside the Python validity callbacks of a median run: median checks
        times the per-callback cost of the calibration runs (NaN for armplan rows)."""
        return self.median_checks() * self.per_check_s


def polyline_length(points: np.ndarray | None) -> float:
    if points is None or len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def recheck_points(scene: ap.Scene, row: Row, run: Run) -> None:
    """Exact re-check of a tool path: segments through the inflated obstacles, and clearance."""
    pts = run.points
    if len(pts) < 2:
        return
    if bool(np.any(scene.segments_collide(pts[:-1], pts[1:]))):
        row.invalid += 1
    clearance = float(np.min(scene.distance_to_segments(pts[:-1], pts[1:])))
    row.clearances.append(clearance)
    if clearance < scene.inflation - 1e-9 * max(1.0, scene.inflation):
        row.graze += 1


# ------------------------------------------------------------------------- end-effector points


class OmplPoint:
    """One end-effector problem in OMPL: R^3, armplan's scene as state and motion validity."""

    def __init__(self, ompl: Any, problem: ap.paper.PointProblem, bounds_margin: float) -> None:
        ob, og, _ = ompl
        self.ob, self.og = ob, og
        core = problem.scene._core
        bounds = problem.scene.bounds()
        assert bounds is not None, "point problems have obstacles"
        lo, hi = bounds
        lo = np.minimum(lo, np.minimum(problem.start, problem.goal)) - bounds_margin
        hi = np.maximum(hi, np.maximum(problem.start, problem.goal)) + bounds_margin
        self.lo, self.hi = lo, hi
        space = ob.RealVectorStateSpace(3)
        b = ob.RealVectorBounds(3)
        for i in range(3):
            b.setLow(i, float(lo[i]))
            b.setHigh(i, float(hi[i]))
        space.setBounds(b)
        self.space = space
        self.si = ob.SpaceInformation(space)
        self.checks = 0
        self.callback_s = 0.0
        outer = self
        clock = time.perf_counter

        # Timed runs only count the callbacks; with `instrument` on (calibration runs, untimed)
        # they also clock themselves, which would otherwise add ~0.1 µs per call to OMPL's time.
        self.instrument = False

        def is_valid(s: Any) -> bool:
            if outer.instrument:
                t0 = clock()
                free = not core.contains_points(np.array([[s[0], s[1], s[2]]]))[0]
                outer.callback_s += clock() - t0
            else:
                free = not core.contains_points(np.array([[s[0], s[1], s[2]]]))[0]
            outer.checks += 1
            return free

        class ExactSegment(ob.MotionValidator):  # type: ignore[misc, name-defined]
            def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:  # noqa: N802 (OMPL's name)
                if outer.instrument:
                    t0 = clock()
                    free = not core.segment_collides(np.array([s1[0], s1[1], s1[2]]), np.array([s2[0], s2[1], s2[2]]))
                    outer.callback_s += clock() - t0
                else:
                    free = not core.segment_collides(np.array([s1[0], s1[1], s1[2]]), np.array([s2[0], s2[1], s2[2]]))
                outer.checks += 1
                return free

        self._is_valid = is_valid  # OMPL keeps a C++ reference: keep the Python objects alive too
        self._mv = ExactSegment(self.si)
        self.si.setStateValidityChecker(is_valid)
        self.si.setMotionValidator(self._mv)
        self.si.setup()
        self.start = self._state(problem.start)
        self.goal = self._state(problem.goal)
        self.tol = float(problem.goal_tolerance)

    def _state(self, x: np.ndarray) -> Any:
        s = self.space.allocState()
        for i in range(3):
            s[i] = float(x[i])
        return s

    def run(self, planner: str, mode: str, budget_s: float, first_timeout_s: float) -> Run:
        ob, og = self.ob, self.og
        ss = og.SimpleSetup(self.si)
        ss.setStartAndGoalStates(self.start, self.goal, self.tol)
        p = {"RRTConnect": og.RRTConnect, "RRT*": og.RRTstar, "BIT*": og.BITstar}[planner](self.si)
        ss.setPlanner(p)
        if planner != "RRTConnect":
            objective = ob.PathLengthOptimizationObjective(self.si)
            if mode == "first":
                # "first solution": any exact path satisfies the objective, so the optimising
                # planners return as soon as they have one (the exact-solution termination
                # condition alone does not stop RRT*, which posts its path only on return).
                objective.setCostThreshold(ob.Cost(float("inf")))
            ss.setOptimizationObjective(objective)
        ss.setup()
        if mode == "first":
            ptc = ob.plannerOrTerminationCondition(
                ob.timedPlannerTerminationCondition(first_timeout_s),
                ob.exactSolnPlannerTerminationCondition(ss.getProblemDefinition()),
            )
        else:
            ptc = ob.timedPlannerTerminationCondition(budget_s)
        self.checks = 0
        self.callback_s = 0.0
        t0 = time.perf_counter()
        ss.solve(ptc)
        ok = bool(ss.haveExactSolutionPath())
        if ok:
            ss.simplifySolution()
        dt = time.perf_counter() - t0
        if not ok:
            return Run(False, dt, np.zeros((0, 3)), checks=self.checks, callback_s=self.callback_s)
        path = ss.getSolutionPath()
        pts = np.array([[s[0], s[1], s[2]] for s in path.getStates()], dtype=float)
        return Run(True, dt, pts, checks=self.checks, callback_s=self.callback_s)


def armplan_point(fn: Callable[..., Any], problem: ap.paper.PointProblem) -> Run:
    t0 = time.perf_counter()
    r = fn(problem.scene, problem.start, problem.goal, step=problem.step, goal_tolerance=problem.goal_tolerance)
    dt = time.perf_counter() - t0
    pts = np.asarray(r.points, dtype=float).reshape(-1, 3) if bool(r) else np.zeros((0, 3))
    return Run(bool(r), dt, pts, checks=int(getattr(r, "collision_checks", 0)))


def point_bench(args: argparse.Namespace, ompl: Any) -> list[Row]:
    problems = ap.paper.point_problems()
    names = list(problems) if not args.quick else ["env1", "env4", "case1", "case4"]
    search = getattr(ap, "search", None)
    methods: list[tuple[str, Callable[[ap.paper.PointProblem], Run]]] = []
    ours = []
    if search is not None and hasattr(search, "improved_astar"):
        methods.append(("armplan improved A*", lambda p: armplan_point(search.improved_astar, p)))
        ours.append("armplan improved A*")
    else:
        print("# armplan improved A*: skipped — armplan.search is not built into this checkout (issue 3)")
    if search is not None and hasattr(search, "grid_astar"):
        methods.append(("armplan grid A*", lambda p: armplan_point(search.grid_astar, p)))
        ours.append("armplan grid A*")
    peer_methods: list[tuple[str, str, str]] = []
    if ompl is not None:
        peer_methods = [
            ("OMPL RRTConnect", "RRTConnect", "first"),
            ("OMPL RRT* first", "RRT*", "first"),
            ("OMPL RRT* budget", "RRT*", "budget"),
            ("OMPL BIT* first", "BIT*", "first"),
            ("OMPL BIT* budget", "BIT*", "budget"),
        ]
    rows: dict[tuple[str, str], Row] = {}
    for name in names:
        prob = problems[name]
        omp = OmplPoint(ompl, prob, args.bounds_margin) if ompl is not None else None
        todo: list[tuple[str, Callable[[], Run]]] = [(m, functools.partial(f, prob)) for m, f in methods]
        if omp is not None:
            for label, planner, mode in peer_methods:
                todo.append((label, functools.partial(omp.run, planner, mode, args.budget, args.first_timeout)))
        for label, fn in todo:  # warm-up, untimed
            fn()
            rows[(name, label)] = Row(name, label)
        for _ in range(args.reps):
            for label, fn in todo:
                if "budget" not in label:
                    fn()  # warm: the first call after another method's run is slower (caches, fresh pages)
                run = fn()
                row = rows[(name, label)]
                row.runs.append(run)
                if run.ok:
                    recheck_points(prob.scene, row, run)
        if omp is not None:  # untimed calibration of the callback cost, per peer row
            omp.instrument = True
            for label, planner, mode in peer_methods:
                costs = []
                for _ in range(max(3, args.reps // 4)):
                    r = omp.run(planner, mode, args.budget, args.first_timeout)
                    if r.checks:
                        costs.append(r.callback_s / r.checks)
                rows[(name, label)].per_check_s = statistics.median(costs) if costs else float("nan")
            omp.instrument = False
        print(f"#   {name}: done ({len(todo)} methods x {args.reps} reps)", file=sys.stderr, flush=True)
    out = list(rows.values())
    print_point_tables(out, names, ours, [m[0] for m in peer_methods], args)
    return out


def fmt(x: float, spec: str = ".3g") -> str:
    return "—" if x is None or (isinstance(x, float) and np.isnan(x)) else format(x, spec)


def print_point_tables(rows: list[Row], names: list[str], ours: list[str], peers: list[str], args: argparse.Namespace) -> None:
    by = {(r.problem, r.method): r for r in rows}
    print()
    print("### End-effector point problems (Tables I and III scenes, inflation 0.5, grid units)")
    print()
    print(f"reps={args.reps} timed, each after an untimed warm call (budget rows: none), OMPL budget={args.budget:g} s, first-solution timeout={args.first_timeout:g} s, "
          f"bounds = scene bounds ∪ start/goal ± {args.bounds_margin:g}, goal threshold = goal_tolerance = 1")
    print()
    print("(in callbacks = median checks × per-callback cost measured in separate untimed runs: the part of the")
    print("peer's time spent in the Python validity callbacks that call armplan's exact checks)")
    print()
    print("| problem | method | success | median time ms | in callbacks ms | median length | min clearance | invalid | graze | median checks |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in names:
        for m in ours + peers:
            r = by.get((n, m))
            if r is None:
                continue
            cb = fmt(1e3 * r.median_callback()) if m in peers else "—"
            print(f"| {n} | {m} | {r.n_ok}/{len(r.runs)} | {fmt(1e3 * r.median_time())} | {cb} | {fmt(r.median_length(), '.2f')} "
                  f"| {fmt(r.min_clearance(), '.3f')} | {r.invalid} | {r.graze} | {fmt(r.median_checks(), '.0f')} |")
    for ref in ours:
        if peers:
            print_ratios(by, names, ref, peers)


def print_ratios(by: dict[tuple[str, str], Row], names: list[str], ref: str, peers: list[str]) -> None:
    print()
    print(f"Ratios {ref} / peer: t = median time, t* = against the peer's time minus its time inside the")
    print("Python validity callbacks (what a native checker would at best save it), L = median length;")
    print("< 1 means armplan is faster / shorter; '!' marks a row where armplan succeeded less often.")
    print()
    print("| problem | " + " | ".join(peers) + " |")
    print("|---|" + "---|" * len(peers))
    worst_t, worst_ts, worst_l = 0.0, 0.0, 0.0
    for n in names:
        a = by[(n, ref)]
        cells = []
        for m in peers:
            p = by[(n, m)]
            rt = a.median_time() / p.median_time()
            own = p.median_time() - p.median_callback()
            rts = a.median_time() / own if own > 0 else float("nan")
            rl = a.median_length() / p.median_length() if p.n_ok else float("nan")
            worst_t = max(worst_t, rt)
            worst_ts = max(worst_ts, rts) if not np.isnan(rts) else worst_ts
            if not np.isnan(rl):
                worst_l = max(worst_l, rl)
            flag = " !" if a.n_ok < p.n_ok else ""
            cells.append(f"t {fmt(rt, '.3f')} (t* {fmt(rts, '.2f')}) · L {fmt(rl, '.3f')}{flag}")
        print(f"| {n} | " + " | ".join(cells) + " |")
    print()
    print(f"worst: t {worst_t:.3f}, t* {worst_ts:.3f}, L {worst_l:.3f}")


# -------------------------------------------------------------------------------------- machine


def machine() -> str:
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             cwd=os.path.dirname(os.path.abspath(__file__)), check=False).stdout.strip()
    except OSError:
        rev = "?"
    return (f"machine: nproc={os.cpu_count()}, CPU: {cpu}, Python {platform.python_version()}, "
            f"numpy {np.__version__}, armplan {ap.__version__} ({rev}), load(1 min) at start {load:.2f}")


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap_.add_argument("--quick", action="store_true", help="smoke run: 3 reps, short budgets, a subset of rows (< 60 s)")
    ap_.add_argument("--reps", type=int, default=None, help="timed repetitions per row (default 20; quick 3)")
    ap_.add_argument("--budget", type=float, default=None, help="OMPL fixed budget for RRT*/BIT*, s (default 0.5; quick 0.05)")
    ap_.add_argument("--first-timeout", type=float, default=None, help="OMPL first-solution timeout, s (default 5; quick 1)")
    ap_.add_argument("--bounds-margin", type=float, default=5.0, help="OMPL bounds margin beyond the scene, scene units")
    ap_.add_argument("--arm-reps", type=int, default=None, help="timed repetitions per whole-arm row (default 20; quick 2)")
    ap_.add_argument("--arm-timeout", type=float, default=None, help="OMPL joint-space timeout, s (default 10; quick 2)")
    ap_.add_argument("--arm-resolution", type=float, default=0.01,
                     help="OMPL joint-space motion-check spacing, rad (when the core has no segment check)")
    ap_.add_argument("--only", choices=["points", "arm"], default=None)
    args = ap_.parse_args(argv)
    if args.reps is None:
        args.reps = 3 if args.quick else 20
    if args.budget is None:
        args.budget = 0.05 if args.quick else 0.5
    if args.arm_reps is None:
        args.arm_reps = 2 if args.quick else 20
    if args.arm_timeout is None:
        args.arm_timeout = 2.0 if args.quick else 10.0
    if args.first_timeout is None:
        args.first_timeout = 1.0 if args.quick else 5.0

    t_start = time.perf_counter()
    print(f"# armplan peers benchmark (issue 8): `{' '.join(['python', 'benches/peers.py', *sys.argv[1:]])}`")
    print(f"# {machine()}")
    ompl, why = load_ompl()
    if ompl is None:
        print(f"# OMPL: skipped — {why}")
    else:
        import importlib.metadata as md

        print(f"# OMPL: ompl {md.version('ompl')} (Python bindings)")
    vamp, why = load_vamp()
    if vamp is None:
        print(f"# VAMP: skipped — {why}")
    if args.only in (None, "points"):
        point_bench(args, ompl)
    if args.only in (None, "arm"):
        arm_bench(args, ompl, vamp)
    print()
    print(f"# total wall time {time.perf_counter() - t_start:.1f} s")
    sys.stdout.flush()
    sys.stderr.flush()
    # OMPL's nanobind module reports "leaked" types at interpreter exit (a refcount issue in its
    # bindings, harmless here); leave without running finalizers so the tables end the output.
    os._exit(0)


@dataclass
class ArmProblem:
    name: str
    robot_name: str
    scene: ap.Scene
    start_q: np.ndarray
    goal_pose: np.ndarray
    goal_q: np.ndarray  # the joint-space peers' goal (armplan itself gets `goal_pose`)
    clearance_m: float


class ComposedChecker:
    """armplan's capsule model and exact distances, composed in Python: a state is free when every
    link capsule (FK in the core) keeps `clearance_m` from every raw obstacle (distances in the
    core). No self-collision test. Used only while the core exposes no configuration checker."""

    name = "armplan capsules + Scene.distance_to_segments (composed in Python, no self-collision)"

    def __init__(self, robot: Any, scene: ap.Scene, clearance_m: float) -> None:
        self.robot, self.scene, self.clearance_m = robot, scene, clearance_m
        self.radii = np.asarray(robot.capsule_radii, float)
        self._dist = scene._core.distance_to_segments
        self._caps = robot.link_capsules

    def clearance(self, q: np.ndarray) -> float:
        c = np.ascontiguousarray(self._caps(q))
        return float(np.min(np.asarray(self._dist(c[:, 0], c[:, 1])) - self.radii))

    def state_valid(self, q: np.ndarray) -> bool:
        return self.clearance(q) >= self.clearance_m

    def validate_path(self, q_path: np.ndarray, step_rad: float = 0.005) -> tuple[bool, float]:
        dense = densify(np.asarray(q_path, float), step_rad)
        c = np.ascontiguousarray(self._caps(dense))  # (M, K, 2, 3)
        m, k = c.shape[:2]
        d = np.asarray(self._dist(c[:, :, 0].reshape(-1, 3), c[:, :, 1].reshape(-1, 3))).reshape(m, k) - self.radii
        clearance = float(d.min())
        return clearance >= self.clearance_m, clearance


class CoreChecker:
    """armplan's own validator in the core (`_core.validate_q_path`: capsule–obstacle clearance,
    self-collision, limits; motions by certified bisection at the planner's validation
    resolution). A state is a one-row path, a motion a two-row path."""

    name = "armplan core validator (validate_q_path): states as 1-row paths, motions as 2-row paths"

    def __init__(self, robot: Any, scene: ap.Scene, clearance_m: float,
                 joint_step_rad: float = 0.005, tool_step_m: float = 0.002) -> None:
        self._fn = ap._core.validate_q_path  # type: ignore[attr-defined]
        self._r, self._s = robot._core, scene._core
        self.args = (clearance_m, joint_step_rad, tool_step_m)
        self.clearance_m = clearance_m

    def state_valid(self, q: np.ndarray) -> bool:
        return bool(self._fn(self._r, self._s, q.reshape(1, 6), *self.args)[0])

    def motion_valid(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        return bool(self._fn(self._r, self._s, np.vstack([qa, qb]), *self.args)[0])

    def validate_path(self, q_path: np.ndarray) -> tuple[bool, float]:
        q = np.ascontiguousarray(q_path, dtype=float)
        # validity at the required clearance, and the true clearance (re-run at 0: the first run
        # may stop at its first fault)
        valid = bool(self._fn(self._r, self._s, q, *self.args)[0])
        clearance = float(self._fn(self._r, self._s, q, 0.0, *self.args[1:])[2])
        return valid, clearance


class ArmApi:
    """What the whole-arm rows need from armplan, found by name so the bench runs (and says what
    is missing) on any checkout: robot models, `plan`, and the collision checker for a joint
    configuration / joint segment that the peers use as their validity callbacks."""

    def __init__(self) -> None:
        self.missing: list[str] = []
        robots = getattr(ap, "robots", None)
        self.robot_factory: dict[str, Any] = {n: getattr(robots, n, None) for n in ("ur5", "aubo_i10")} if robots else {}
        if not robots or not all(self.robot_factory.values()):
            self.missing.append("armplan.robots.ur5/aubo_i10 (issue 4)")
        self.plan: Any = getattr(ap, "plan", None)
        self.settings_cls = getattr(ap, "PlannerSettings", None)
        self.checker_cls: Any = CoreChecker if hasattr(ap._core, "validate_q_path") else None

    def checker(self, robot: Any, scene: ap.Scene, clearance_m: float) -> Any:
        if self.checker_cls is None:
            return ComposedChecker(robot, scene, clearance_m)
        return self.checker_cls(robot, scene, clearance_m)


def _maybe_method(obj: Any, *names: str) -> Callable[..., Any] | None:
    for n in names:
        if hasattr(obj, n):
            return getattr(obj, n)  # type: ignore[no-any-return]
    return None


def _method(obj: Any, *names: str) -> Callable[..., Any]:
    found = _maybe_method(obj, *names)
    if found is None:
        raise AttributeError(f"{type(obj).__name__} has none of {names}")
    return found


def required_clearance(api: ArmApi) -> float:
    """armplan's default link–obstacle clearance (m): the peers' validity callbacks require it too."""
    if api.settings_cls is not None:
        try:
            return float(api.settings_cls().clearance_m)
        except Exception:  # a settings class of another shape: fall back to the documented default
            pass
    return 0.015


def arm_problems(api: ArmApi, quick: bool) -> list[ArmProblem]:
    from importlib import resources

    from armplan.io.scene_file import load_scene_file

    clearance = required_clearance(api)
    out: list[ArmProblem] = []
    for name, case in ap.paper.arm_cases().items():
        out.append(ArmProblem(f"aubo {name}", "aubo_i10", case.scene(inflation=case.tool_margin), case.start_q,
                              case.goal_pose, case.goal_q, clearance))
    ur5 = api.robot_factory["ur5"]()
    for name in ("ur5_table_wall", "ur5_shelf_cubby", "ur5_posts"):
        loaded = load_scene_file(str(resources.files("armplan.data") / "examples" / f"{name}.yaml"))
        goal_pose = np.asarray(loaded.goal, float)
        # the joint-space peers' goal: armplan's IK branch nearest the file's goal_q (exact to the pose)
        branches = np.asarray(ur5.ik_branches(goal_pose), float).reshape(-1, 6)
        hint = np.asarray(loaded.meta["goal_q"], float)
        goal_q = branches[np.argmin(np.linalg.norm(branches - hint, axis=1))]
        out.append(ArmProblem(name.replace("_", " ", 1), "ur5", loaded.scene, np.asarray(loaded.start, float),
                              goal_pose, goal_q, clearance))
    return out[:3] if quick else out


class VampUr5:
    """VAMP's `ur5.rrtc` + `simplify` with the scene's boxes as VAMP cuboids (UR5 rows only).

    Written against vamp-planner 0.6.4's Python API but not run here (VAMP did not build on the
    machine this bench was written on). VAMP collision-checks its own sphere model of the UR5, not
    armplan's capsules: the armplan re-check of its paths (graze / invalid) shows what that costs.
    """

    def __init__(self, vamp: Any, prob: ArmProblem) -> None:
        (self.mod, self.plan_fn, self.plan_settings,
         self.simp_settings) = vamp.configure_robot_and_planner_with_kwargs("ur5", "rrtc")
        env = vamp.Environment()
        for ob in prob.scene.obstacles:
            if not isinstance(ob, ap.Box):
                raise TypeError(f"VAMP rows take boxes only, got {type(ob).__name__}")
            env.add_cuboid(vamp.Cuboid([float(x) for x in ob.center], [float(x) for x in ob.rpy],
                                       [float(x) / 2 for x in ob.size]))
        self.env = env
        self.start = [float(x) for x in prob.start_q]
        self.goal = [float(x) for x in prob.goal_q]

    def run(self) -> Run:
        sampler = self.mod.halton()
        t0 = time.perf_counter()
        result = self.plan_fn(self.start, self.goal, self.env, self.plan_settings, sampler)
        ok = bool(result.solved)
        q = np.zeros((0, 6))
        if ok:
            simple = self.mod.simplify(result.path, self.env, self.simp_settings, sampler)
            q = np.asarray(simple.path.numpy(), dtype=float).reshape(-1, 6)
        return Run(ok, time.perf_counter() - t0, np.zeros((0, 3)), q)


class OmplJoint:
    """RRTConnect in joint space (OMPL's default range), armplan's checker as the callbacks."""

    def __init__(self, ompl: Any, robot: Any, checker: Any, prob: ArmProblem, limits: np.ndarray,
                 resolution_rad: float) -> None:
        ob, og, _ = ompl
        self.ob, self.og = ob, og
        space = ob.RealVectorStateSpace(6)
        b = ob.RealVectorBounds(6)
        for i in range(6):
            b.setLow(i, float(limits[i, 0]))
            b.setHigh(i, float(limits[i, 1]))
        space.setBounds(b)
        self.space = space
        self.si = ob.SpaceInformation(space)
        state_valid = _method(checker, "state_valid", "is_valid", "config_valid")
        motion_valid = _maybe_method(checker, "motion_valid", "segment_valid")
        self.checks = 0
        outer = self

        def to_q(s: Any) -> np.ndarray:
            return np.array([s[0], s[1], s[2], s[3], s[4], s[5]])

        def is_valid(s: Any) -> bool:
            outer.checks += 1
            return bool(state_valid(to_q(s)))

        self._is_valid = is_valid
        self.si.setStateValidityChecker(is_valid)
        if motion_valid is not None:
            segment_free: Callable[..., Any] = motion_valid

            class JointSegment(ob.MotionValidator):  # type: ignore[misc, name-defined]
                def checkMotion(self, s1: Any, s2: Any, *rest: Any) -> bool:  # noqa: N802
                    outer.checks += 1
                    return bool(segment_free(to_q(s1), to_q(s2)))

            self._mv = JointSegment(self.si)
            self.si.setMotionValidator(self._mv)
            self.motion = "armplan joint-segment check"
        else:
            # OMPL's resolution is a fraction of the space's extent: pick it so a check lands every
            # `resolution_rad` of joint-space distance along a motion
            self.si.setStateValidityCheckingResolution(resolution_rad / space.getMaximumExtent())
            self.motion = f"OMPL discrete motion check every {resolution_rad:g} rad"
        self.si.setup()
        self.start = self._state(prob.start_q)
        self.goal = self._state(prob.goal_q)

    def _state(self, q: np.ndarray) -> Any:
        s = self.space.allocState()
        for i in range(6):
            s[i] = float(q[i])
        return s

    def run(self, timeout_s: float) -> Run:
        ss = self.og.SimpleSetup(self.si)
        ss.setStartAndGoalStates(self.start, self.goal)
        ss.setPlanner(self.og.RRTConnect(self.si))
        ss.setup()
        self.checks = 0
        t0 = time.perf_counter()
        ss.solve(timeout_s)
        ok = bool(ss.haveExactSolutionPath())
        if ok:
            ss.simplifySolution()
        dt = time.perf_counter() - t0
        if not ok:
            return Run(False, dt, np.zeros((0, 3)), np.zeros((0, 6)), checks=self.checks)
        q = np.array([[s[i] for i in range(6)] for s in ss.getSolutionPath().getStates()], dtype=float)
        return Run(True, dt, np.zeros((0, 3)), q, checks=self.checks)


def densify(q_path: np.ndarray, step_rad: float = 0.01) -> np.ndarray:
    """The joint polyline resampled so no joint moves more than `step_rad` between samples."""
    out = [q_path[:1]]
    for a, b in zip(q_path[:-1], q_path[1:]):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step_rad)))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.vstack(out)


def tool_points(robot: Any, q_path: np.ndarray) -> np.ndarray:
    fk = _method(robot, "fk", "forward_kinematics", "tool_pose")
    return np.array([np.asarray(fk(q))[:3, 3] for q in q_path])


def independent_checker(robot_name: str, scene: ap.Scene) -> CapsuleChecker:
    """The oracle for a whole-arm problem: raw boxes (the planner keeps raw shapes for distances)."""
    boxes = tuple(scene.obstacles)
    if not all(isinstance(b, ap.Box) for b in boxes):
        raise TypeError(f"the independent re-check handles boxes only, scene has {sorted({type(b).__name__ for b in boxes})}")
    model = load_capsule_model(f"{robot_name}_capsules.json")
    return CapsuleChecker(model, boxes, self_checked_pairs(model))


def recheck_arm(oracle: CapsuleChecker, robot: Any, row: Row, run: Run, clearance_m: float) -> None:
    """Re-check a joint path every RECHECK_STEP_RAD with the independent oracle: "graze" = closer
    than the required clearance to a raw obstacle, "invalid" = a capsule touches a raw obstacle
    or another checked capsule, or the path leaves the URDF's joint limits."""
    q = run.q_path
    if q is None or len(q) == 0:
        return
    run.points = tool_points(robot, densify(q))
    clr = oracle.check_path(q, RECHECK_STEP_RAD)
    clearance = float(clr.obstacle_m.min())
    row.clearances.append(clearance)
    model = oracle.model
    limits_ok = bool(np.all(q >= model.joint_lower) and np.all(q <= model.joint_upper))
    if clearance < clearance_m:
        row.graze += 1
    touching = clr.violations(0.0, 0.0)
    if touching or not limits_ok:
        row.invalid += 1
        row.violations += touching + ([] if limits_ok else ["leaves the URDF joint limits"])


def arm_bench(args: argparse.Namespace, ompl: Any, vamp: Any) -> list[Row]:
    print()
    print("### Whole-arm problems (AUBO-i10 paper cases 1-2, UR5 scenes in armplan/data/examples)")
    print()
    api = ArmApi()
    if api.missing:
        print(f"# whole-arm rows: skipped — this checkout lacks {', '.join(api.missing)}")
        return []
    if api.plan is None:
        print("# armplan plan rows: skipped — armplan.plan is not in this checkout (issue 5); peers only")
    if api.checker_cls is None:
        print(f"# peers' validity callbacks: {ComposedChecker.name}; motions checked by OMPL at its resolution")
    else:
        print(f"# peers' validity callbacks: {CoreChecker.name}")
    if vamp is not None:
        print("# VAMP: ur5.rrtc + simplify on the UR5 rows (its own sphere model of the UR5; AUBO rows: none)")
    problems = arm_problems(api, args.quick)
    rows: dict[tuple[str, str], Row] = {}
    for prob in problems:
        robot = api.robot_factory[prob.robot_name]()
        checker = api.checker(robot, prob.scene, prob.clearance_m)
        oracle = independent_checker(prob.robot_name, prob.scene)
        limits = np.asarray(robot.joint_limits, dtype=float)
        todo: list[tuple[str, Callable[[], Run]]] = []

        def ours(p: ArmProblem = prob, r: Any = robot, settings: Any = None) -> Run:
            t0 = time.perf_counter()
            res = api.plan(r, p.scene, start=p.start_q, goal=p.goal_pose, settings=settings)
            dt = time.perf_counter() - t0
            ok = bool(res)
            q = np.asarray(getattr(res, "trajectory", None) if getattr(res, "trajectory", None) is not None
                           else res.q_path, float).reshape(-1, 6) if ok else np.zeros((0, 6))
            stages = dict(getattr(getattr(res, "stats", None), "time_per_stage_secs", None) or {})
            return Run(ok, dt, np.zeros((0, 3)), q, stages=stages)

        if api.plan is not None:
            todo.append(("armplan plan", ours))
            if api.settings_cls is not None and "smoothing" in getattr(api.settings_cls, "__dataclass_fields__", {}):
                # the same pipeline without the B-spline stage: OMPL's path is not smoothed either
                todo.append(("armplan plan, no smoothing", functools.partial(ours, settings=api.settings_cls(smoothing=False))))
        if ompl is not None:
            oj = OmplJoint(ompl, robot, checker, prob, limits, args.arm_resolution)
            todo.append(("OMPL RRTConnect (joint)", functools.partial(oj.run, args.arm_timeout)))
        if vamp is not None and prob.robot_name == "ur5":
            try:
                vr = VampUr5(vamp, prob)
                vr.run()  # a VAMP API this bench does not know fails here, once, as a skip line
                todo.append(("VAMP rrtc (joint)", vr.run))
            except Exception as exc:  # never an error: a peer that cannot run is a skip line
                print(f"# VAMP on {prob.name}: skipped — {type(exc).__name__}: {exc}")
        for label, fn in todo:
            fn()
            rows[(prob.name, label)] = Row(prob.name, label, note=f"{prob.clearance_m:g} m")
        for _ in range(args.arm_reps):
            for label, fn in todo:
                fn()  # warm, as for the point rows
                run = fn()
                row = rows[(prob.name, label)]
                row.runs.append(run)
                if run.ok:
                    recheck_arm(oracle, robot, row, run, prob.clearance_m)
        print(f"#   {prob.name}: done ({len(todo)} methods x {args.arm_reps} reps)", file=sys.stderr, flush=True)
    out = list(rows.values())
    print_arm_tables(out, [p.name for p in problems], args)
    return out


def print_arm_tables(rows: list[Row], names: list[str], args: argparse.Namespace) -> None:
    by = {(r.problem, r.method): r for r in rows}
    methods = list(dict.fromkeys(r.method for r in rows))
    print(f"reps={args.arm_reps} timed, each after an untimed warm call, OMPL timeout {args.arm_timeout:g} s, "
          f"joint bounds = the robot's limits, peer motions checked every {args.arm_resolution:g} rad unless the core "
          f"checks segments; every path re-checked every {RECHECK_STEP_RAD:g} rad by tests/oracle/capsules.py (no armplan code): "
          f"graze = closer than the required clearance ({rows[0].note if rows else ''}), invalid = a capsule touches a raw "
          "obstacle or a checked capsule, or leaves the joint limits")
    print()
    print("| problem | method | success | median time ms | joint length rad | tool length m | min clearance m | invalid | graze | callbacks |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in names:
        for m in methods:
            r = by.get((n, m))
            if r is None:
                continue
            tool = [polyline_length(x.points) for x in r.runs if x.ok]
            print(f"| {n} | {m} | {r.n_ok}/{len(r.runs)} | {fmt(1e3 * r.median_time())} | {fmt(r.median_joint_length(), '.3f')} "
                  f"| {fmt(statistics.median(tool) if tool else float('nan'), '.3f')} | {fmt(r.min_clearance(), '.4f')} "
                  f"| {r.invalid} | {r.graze} | {fmt(r.median_checks(), '.0f') if not m.startswith('armplan') else '—'} |")
    found = [(r.problem, r.method, v) for r in rows for v in r.violations]
    print()
    print(f"independent re-check: {len(found)} violations among {sum(r.n_ok for r in rows)} successful paths")
    for problem, method, v in found[:20]:
        print(f"    violation: {problem} / {method}: {v}")
    ours = [m for m in methods if m.startswith("armplan")]
    peers = [m for m in methods if not m.startswith("armplan")]
    stage_names = list(dict.fromkeys(k for r in rows for x in r.runs for k in x.stages))
    if stage_names:
        print()
        print("armplan plan, median time per stage (ms, from PlanResult.stats):")
        print()
        print("| problem | method | " + " | ".join(stage_names) + " |")
        print("|---|---|" + "---|" * len(stage_names))
        for n in names:
            for m in ours:
                r = by.get((n, m))
                if r is None:
                    continue
                cells = [fmt(1e3 * statistics.median(x.stages.get(k, 0.0) for x in r.runs)) for k in stage_names]
                print(f"| {n} | {m} | " + " | ".join(cells) + " |")
    for ref in ours:
        if not peers:
            break
        print()
        print(f"Ratios {ref} / peer (t = median time, Lq = joint length, Lx = tool length; '!' = armplan succeeded less often):")
        print()
        print("| problem | " + " | ".join(peers) + " |")
        print("|---|" + "---|" * len(peers))
        for n in names:
            a = by[(n, ref)]
            cells = []
            for m in peers:
                if (n, m) not in by:
                    cells.append("—")
                    continue
                p = by[(n, m)]
                ta = [polyline_length(x.points) for x in a.runs if x.ok]
                tp = [polyline_length(x.points) for x in p.runs if x.ok]
                lx = statistics.median(ta) / statistics.median(tp) if ta and tp else float("nan")
                flag = " !" if a.n_ok < p.n_ok else ""
                cells.append(f"t {fmt(a.median_time() / p.median_time(), '.3f')} · Lq "
                             f"{fmt(a.median_joint_length() / p.median_joint_length(), '.3f')} · Lx {fmt(lx, '.3f')}{flag}")
            print(f"| {n} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(main())
