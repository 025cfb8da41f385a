#!/usr/bin/env python
"""armplan, OMPL and VAMP on MotionBenchMaker-kind problems, every success re-checked independently (issue 11 item 9).

    python benches/realistic.py                      # 100 problems per family, written to --out
    python benches/realistic.py --quick              # 5 per family (smoke run)
    python benches/realistic.py --n 20 --families cage,box --out /tmp/rp

Problems: benches/realistic_scenes.py (seeded; MoveIt PlanningScene YAML + start/goal JSON per
problem in --out, so anyone can rerun them). Planners, one problem at a time, interleaved:

- armplan ``ap.plan`` with the robot of :func:`armplan_robot` (``--robot mesh``, default:
  ``ap.robots.ur5_robotiq()``, the URDF + meshes + SRDF the checker judges; ``--robot capsules``:
  built-in UR5 capsules + 3 gripper capsules) on the scene file read by ``ap.io.read_planning_scene``,
  default settings but ``clearance_m`` from --clearances (default: armplan's default, and 0);
- OMPL RRTConnect + ``simplifySolution`` with armplan's core validator as its state and motion
  checker (benches/peers.py's OmplJoint/CoreChecker) at the same clearances;
- VAMP ``rrtc`` + ``simplify`` (its own sphere model of this robot) when ``import vamp`` works;
  wall time from Python and its own ``nanoseconds``. VAMP has no allowed-collision matrix, so it gets
  the scene without the objects the file's matrix lets a robot link touch (the pedestal under the
  base); armplan and OMPL (armplan's checker) get the whole scene with the matrix, as the oracle.

Every success is judged by tests/oracle (coal on the meshes, own FK, SRDF self-collision pairs)
at --resolution (0.001 rad): "violations" counts successes it finds in collision, and armplan
successes on which a robot body comes nearer an obstacle than the clearance the result states
(``stats.clearance_m``: the requested one unless an end state is nearer, then half that end's
distance; "lowered" counts those, and in brackets how many do come below the requested clearance
somewhere). Every armplan success is also timed at --timed-dt (``result.timed``, 1 ms) and what the
robot executes, ``timed.q`` with the straight motions between samples densified to --resolution, is
re-checked the same way: "timed checked / violations / min clearance" (the smallest robot-obstacle
distance over those motions, mm; exact up to the stated clearance + 5 mm and below the oracle's
10 mm, else a lower bound, marked ">=").
"""

from __future__ import annotations

import argparse
import concurrent.futures
import functools
import json
import multiprocessing
import os
import platform
import re
import statistics
import sys
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

import armplan as ap  # noqa: E402
import realistic_scenes as rs  # noqa: E402
from oracle import default_checker  # noqa: E402
from oracle.checker import densify  # noqa: E402

#: FT-300 + open 2F-85 in the flange frame (p0, p1, radius), m, for ``--robot capsules`` only: one capsule
#: for sensor + palm, one per finger; each the principal axis of its meshes' vertices with the radius that
#: encloses every vertex, + 1 mm (computed once from the STLs; fingertips reach z = 0.194 m)
GRIPPER_CAPSULES = [
    ((-0.0024, 0.0151, -0.0022), (0.0008, -0.0040, 0.1299), 0.0531),
    ((0.0511, -0.0006, 0.1938), (0.0509, -0.0005, 0.0899), 0.0494),
    ((-0.0509, -0.0006, 0.1942), (-0.0510, -0.0006, 0.0898), 0.0494),
]
ROBOTS = ("mesh", "vhacd", "capsules")
#: Joint acceleration limits (rad/s²) the successes are timed with when the robot states none (the
#: UR5 + Robotiq URDF gives velocities only): an assumption of this bench; what is checked is the
#: geometry of the executed motion, not its speed.
TIMED_ACCELERATION_LIMITS_RAD_S2 = np.full(6, np.pi)


def armplan_robot(kind: str = "mesh") -> Any:
    """The robot armplan plans with. ``"mesh"``: ``ap.robots.ur5_robotiq()``, the same URDF/SRDF the
    checker judges (world = ``offset_link``, base on the pedestal, flange ``tool0``; the TCP offset of
    the grasp poses is applied by the generator, so no ``tcp=``). ``"capsules"``: the built-in UR5
    capsules on the same base plus GRIPPER_CAPSULES (this morning's model, for comparison).
    ``"vhacd"``: the mesh robot with each mesh as VHACD's convex parts (tighter than one hull where a
    mesh is concave, but the parts approximate the mesh: the independent check on the meshes judges)."""
    if kind == "mesh":
        return ap.robots.ur5_robotiq()
    if kind == "vhacd":  # the same meshes as convex parts (VHACD) instead of one hull per mesh
        from armplan.robots import data_path
        return ap.Robot.from_urdf(data_path("ur5_robotiq/ur5_robotiq.urdf"), decomposition="vhacd",
                                  name="ur5_robotiq_vhacd")
    base = default_checker().model.link_poses(np.zeros((1, 6)))["base_link"][0]
    return ap.robots.ur5(joint_limited=True, world_from_base=base, tool_capsules=GRIPPER_CAPSULES)


def planner_solids(problem: rs.Problem, without: frozenset[str] = frozenset()) -> list[tuple[str, np.ndarray, list[float]]]:
    """(kind, world_from_solid, dims) of every primitive of the scene (the same the oracle judges), less
    the objects whose ids are in `without`."""
    out = []
    for ob in problem.objects:
        if ob.id in without:
            continue
        w_o = ob.world_from_object()
        for s in ob.solids:
            t = np.eye(4)
            t[:3, :3] = rs.rot_z(s.yaw)
            t[:3, 3] = s.xyz
            out.append((s.kind, w_o @ t, list(s.dims)))
    return out


def armplan_scene(scene_path: Path, robot: Any) -> ap.Scene:
    """The problem's MoveIt scene file as armplan reads it, with its allowed-collision matrix
    (base_link/shoulder_link may touch the pedestal they rest on), which ``ap.plan`` and OMPL's
    checker (armplan's core validator) apply as the oracle does."""
    return ap.io.read_planning_scene(scene_path, robot=robot).scene


def objects_allowed_against_robot(problem: rs.Problem) -> frozenset[str]:
    """Ids of the scene's objects its allowed-collision matrix lets some robot link touch (the
    pedestal): dropped from the scene of a planner that has no such matrix (VAMP)."""
    spec = problem.scene_spec()["allowed_collision_matrix"]
    acm = ap.AllowedCollisionMatrix(tuple(spec["entry_names"]), tuple(tuple(r) for r in spec["entry_values"]),
                                    tuple(spec.get("default_entry_names", ())), tuple(spec.get("default_entry_values", ())))
    links = [b.name for b in default_checker().bodies]
    return frozenset(ob.id for ob in problem.objects if any(acm.is_allowed(link, ob.id) for link in links))


#: The smoothing's velocity corners (straight spans meeting at an angle where no blend validated).
VELOCITY_CORNERS = re.compile(r"smoothing left (\d+) velocity corners")


@dataclass
class Outcome:
    ok: bool
    time_s: float
    q_path: np.ndarray
    own_time_s: float = float("nan")  # VAMP's own timer
    velocity_corners: int = 0  # armplan: velocity corners its smoothing left (from the message)
    status: str = ""
    timed_q: np.ndarray | None = None  # armplan: result.timed(dt).q (what the robot executes)
    timing_error: str = ""  # armplan: why result.timed(dt) refused
    clearance_m: float = 0.0  # armplan: the clearance its result states (stats.clearance_m); others: contact only
    requested_clearance_m: float = 0.0


@dataclass
class Cell:
    runs: list[Outcome] = field(default_factory=list)
    violations: int = 0
    violation_notes: list[str] = field(default_factory=list)
    joint_lengths: list[float] = field(default_factory=list)
    tool_lengths: list[float] = field(default_factory=list)
    statuses: Counter = field(default_factory=Counter)
    timed_checked: int = 0
    timed_violations: int = 0
    timed_min_m: float = float("inf")
    timed_min_exact: bool = True
    lowered: int = 0  # armplan successes whose stated clearance is below the requested one (an end nearer)
    below_requested: int = 0  # ... and that come nearer an obstacle than the requested clearance somewhere

    def absorb(self, other: Cell) -> None:
        """Adds another process's runs of the same family and planner."""
        self.runs += other.runs
        self.violations += other.violations
        self.violation_notes += other.violation_notes
        self.joint_lengths += other.joint_lengths
        self.tool_lengths += other.tool_lengths
        self.statuses.update(other.statuses)
        self.timed_checked += other.timed_checked
        self.timed_violations += other.timed_violations
        if other.timed_min_m < self.timed_min_m:
            self.timed_min_m, self.timed_min_exact = other.timed_min_m, other.timed_min_exact
        self.lowered += other.lowered
        self.below_requested += other.below_requested


def run_armplan(robot: Any, scene: ap.Scene, problem: rs.Problem, settings: Any = None,
                timed_dt_s: float = 0.001, planner: str = "apf") -> Outcome:
    t0 = time.perf_counter()
    res = ap.plan(robot, scene, start=problem.start_q, goal=problem.goal_q, settings=settings, planner=planner)
    dt = time.perf_counter() - t0
    ok = bool(res)
    q = np.zeros((0, 6))
    timed_q, timing_error = None, ""
    if ok:
        traj = np.asarray(res.trajectory, float).reshape(-1, 6)
        q = traj if len(traj) else np.asarray(res.q_path, float).reshape(-1, 6)
    if ok and timed_dt_s > 0:
        try:  # not in the plan time: what a controller would be handed (result.timed, with limits)
            acc = robot.acceleration_limits
            timed = ap.planning.timing.time_parameterize(
                res, timed_dt_s, acceleration_limits=TIMED_ACCELERATION_LIMITS_RAD_S2 if acc is None else acc)
            timed_q = np.asarray(timed.q, float)
        except ap.ArmplanError as exc:
            timing_error = f"{type(exc).__name__}: {exc}"
    m = VELOCITY_CORNERS.search(str(res.message))
    return Outcome(ok, dt, q, velocity_corners=int(m.group(1)) if m else 0, status=res.status.name,
                   timed_q=timed_q, timing_error=timing_error,
                   clearance_m=float(res.stats.clearance_m) if ok else 0.0,
                   requested_clearance_m=float(res.stats.requested_clearance_m) if ok else 0.0)


class VampRunner:
    def __init__(self, vamp: Any, problem: rs.Problem) -> None:
        self.mod, self.plan_fn, self.plan_settings, self.simp_settings = vamp.configure_robot_and_planner_with_kwargs("ur5", "rrtc")
        env = vamp.Environment()
        # VAMP has no allowed-collision matrix: it gets the scene without the objects the matrix lets
        # a robot link touch (the pedestal under the base), which its own model never reaches otherwise
        for kind, pose, dims in planner_solids(problem, without=objects_allowed_against_robot(problem)):
            yaw = float(np.arctan2(pose[1, 0], pose[0, 0]))  # every solid here turns about z only
            center = [float(v) for v in pose[:3, 3]]
            if kind == "box":
                env.add_cuboid(vamp.Cuboid(center, [0.0, 0.0, yaw], [d / 2 for d in dims]))
            else:
                # VAMP has capsules, not cylinders: the capsule around the cylinder (conservative)
                env.add_capsule(vamp.Cylinder(center, [0.0, 0.0, yaw], dims[1], dims[0]))
        self.env = env
        self.start = [float(v) for v in problem.start_q]
        self.goal = [float(v) for v in problem.goal_q]

    def run(self) -> Outcome:
        sampler = self.mod.halton()
        t0 = time.perf_counter()
        result = self.plan_fn(self.start, self.goal, self.env, self.plan_settings, sampler)
        ok = bool(result.solved)
        own = float(result.nanoseconds) * 1e-9
        q = np.zeros((0, 6))
        if ok:
            simple = self.mod.simplify(result.path, self.env, self.simp_settings, sampler)
            own += float(simple.nanoseconds) * 1e-9
            q = np.asarray(simple.path.numpy(), dtype=float).reshape(-1, 6)
        return Outcome(ok, time.perf_counter() - t0, q, own_time_s=own, status="SOLVED" if ok else "FAILED")


@dataclass
class Shard:
    """What one process measured: its cells, one line per problem and planner, and its times."""

    cells: dict[tuple[str, str], Cell] = field(default_factory=lambda: defaultdict(Cell))
    lines: list[dict[str, Any]] = field(default_factory=list)
    t_gen: float = 0.0
    t_check: float = 0.0

    @staticmethod
    def merged(parts: list[Shard], order: list[tuple[str, int]]) -> Shard:
        """The shards as one, cells in the order of the single-process run (family, then planner)."""
        out = Shard()
        rank = {(family, i): k for k, (family, i) in enumerate(order)}
        for part in parts:
            out.t_gen += part.t_gen
            out.t_check += part.t_check
            out.lines += part.lines
        out.lines.sort(key=lambda line: (rank[(line["family"], line["index"])], line["planner"]))
        labels = list(dict.fromkeys(key[1] for part in parts for key in part.cells))
        for family in dict.fromkeys(f for f, _ in order):
            for label in labels:
                for part in parts:
                    if (family, label) in part.cells:
                        out.cells[(family, label)].absorb(part.cells[(family, label)])
        return out


def problem_planners(args: argparse.Namespace, robot: Any, peers: Any, ompl: Any, vamp: Any,
                     problem: rs.Problem, scene: ap.Scene) -> list[tuple[str, Any]]:
    """The runs of one problem: armplan (and OMPL) at each clearance, then VAMP."""
    ompl_timeout = min(args.ompl_timeout, 2.0) if args.quick else args.ompl_timeout
    todo: list[tuple[str, Any]] = []
    for clearance in [float(c) for c in args.clearances.split(",")]:
        tag = f" c={clearance * 1e3:g}mm"
        settings = ap.PlannerSettings(clearance_m=clearance)
        for planner in args.planners.split(","):
            label = "armplan" if planner == "apf" else f"armplan {planner}"
            todo.append((label + tag, functools.partial(run_armplan, robot, scene, problem, settings, args.timed_dt,
                                                        planner)))
        if ompl is None:
            continue
        checker = peers.CoreChecker(robot, scene, clearance)
        prob = peers.ArmProblem(problem.name, "ur5", scene, problem.start_q, np.eye(4), problem.goal_q, clearance)
        oj = peers.OmplJoint(ompl, robot, checker, prob, np.asarray(robot.joint_limits, float), 0.005)

        def ompl_run(oj: Any = oj, checker: Any = checker) -> Outcome:
            # OMPL would spend its whole timeout on an invalid end: say so instead
            for end, q in (("START", problem.start_q), ("GOAL", problem.goal_q)):
                if not checker.state_valid(q):
                    return Outcome(False, 0.0, np.zeros((0, 6)), status=f"{end}_INVALID")
            r = oj.run(ompl_timeout)
            return Outcome(r.ok, r.time_s, r.q_path if r.q_path is not None else np.zeros((0, 6)),
                           status="SOLVED" if r.ok else "FAILED")

        todo.append(("OMPL RRTConnect" + tag, ompl_run))
    if vamp is not None:
        todo.append(("VAMP rrtc", VampRunner(vamp, problem).run))
    return todo


def run_shard(args: argparse.Namespace, work: list[tuple[str, int]], announce: bool = False) -> Shard:
    """Generates, writes, plans and checks the problems `work` (family, index) in this process."""
    sys.path.insert(0, str(HERE))
    import peers  # benches/peers.py: OMPL wiring and armplan's core checker as OMPL's callbacks

    ompl = None if args.no_ompl else peers.load_ompl()[0]
    vamp = None if args.no_vamp else peers.load_vamp()[0]
    robot = armplan_robot(args.robot)
    if announce:
        print(f"# OMPL: {'RRTConnect + simplifySolution, armplan core validator callbacks' if ompl else 'not run'}")
        print(f"# VAMP: {'ur5 rrtc + simplify' if vamp else 'not run (not importable or --no-vamp)'}")
        print(f"# armplan robot: {args.robot} ({robot.name}, {len(robot.collision_pairs)} self-collision pairs)")
    shard = Shard()
    t_start = time.perf_counter()
    for k, (family, i) in enumerate(work):
        tg = time.perf_counter()
        problem = rs.generate(family, i, args.seed)
        scene_path, _ = rs.write_problem(problem, args.out / family)
        shard.t_gen += time.perf_counter() - tg
        scene = armplan_scene(scene_path, robot)
        for label, fn in problem_planners(args, robot, peers, ompl, vamp, problem, scene):
            out = fn()
            tc = time.perf_counter()
            cell = shard.cells[(family, label)]
            violations = cell.violations
            record(cell, out, problem, args.resolution, label)
            shard.t_check += time.perf_counter() - tc
            shard.lines.append({"family": family, "index": i, "problem": problem.name, "planner": label,
                                "status": out.status, "ok": out.ok, "time_ms": round(out.time_s * 1e3, 3),
                                "violation": cell.violations > violations})
        if k + 1 == len(work) or work[k + 1][0] != family:
            print(f"#   {family}: done ({time.perf_counter() - t_start:.0f} s)", file=sys.stderr, flush=True)
    return shard


def tool_path_length(q_path: np.ndarray) -> float:
    """TCP path length (m) along the joint polyline, FK by the oracle's own kinematics."""
    dense = densify(q_path, 0.01)
    t = default_checker().model.link_poses(dense)["tool0"]
    tcp = t[:, :3, 3] + t[:, :3, 2] * rs.TCP_OFFSET_M
    return float(np.sum(np.linalg.norm(np.diff(tcp, axis=0), axis=1)))


def record(cell: Cell, out: Outcome, problem: rs.Problem, resolution_rad: float, label: str) -> None:
    cell.runs.append(out)
    cell.statuses[out.status] += 1
    if not out.ok:
        return
    q = out.q_path
    if not (np.allclose(q[0], problem.start_q, atol=1e-6) and np.allclose(q[-1], problem.goal_q, atol=1e-3)):
        cell.violations += 1
        cell.violation_notes.append(f"{label} {problem.name}: path does not join start and goal")
        return
    rep = default_checker().check_path(q, problem.scene_spec(), resolution_rad, out.clearance_m)
    if not rep.ok:
        cell.violations += 1
        cell.violation_notes.append(f"{label} {problem.name}: {why_not_ok(rep)}")
    if out.clearance_m < out.requested_clearance_m:
        cell.lowered += 1
        cell.below_requested += rep.obstacle_min_distance_m < out.requested_clearance_m
    cell.joint_lengths.append(float(np.sum(np.linalg.norm(np.diff(q, axis=0), axis=1))))
    cell.tool_lengths.append(tool_path_length(q))
    if out.timing_error:
        cell.timed_violations += 1
        cell.violation_notes.append(f"{label} {problem.name}: timing refused ({out.timing_error})")
    if out.timed_q is None:
        return
    # The executed motion: the 1 ms samples, straight joint motions between them densified by the oracle.
    timed = default_checker().check_path(out.timed_q, problem.scene_spec(), resolution_rad, out.clearance_m)
    cell.timed_checked += 1
    if not timed.ok:
        cell.timed_violations += 1
        cell.violation_notes.append(f"{label} {problem.name}: timed motion {why_not_ok(timed)}")
    if timed.obstacle_min_distance_m < cell.timed_min_m:
        cell.timed_min_m, cell.timed_min_exact = timed.obstacle_min_distance_m, timed.obstacle_min_exact


def why_not_ok(rep: Any) -> str:
    """What the oracle refused: contact, a joint limit, or an obstacle nearer than the stated clearance."""
    if rep.first_collision is not None:
        return f"contact {rep.first_collision.pair} ({rep.first_collision.distance_m * 1e3:.1f} mm)"
    if rep.limit_violation:
        return rep.limit_violation
    return (f"{rep.obstacle_closest_pair} {rep.obstacle_min_distance_m * 1e3:.2f} mm from an obstacle, below the"
            f" stated clearance {rep.obstacle_clearance_m * 1e3:.2f} mm")


def pct(xs: list[float], p: float) -> float:
    return float(np.percentile(xs, p)) if xs else float("nan")


def fmt(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}"


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("--n", type=int, default=100, help="problems per family (default 100)")
    ap_.add_argument("--quick", action="store_true", help="5 problems per family, OMPL timeout 2 s")
    ap_.add_argument("--families", default=",".join(rs.FAMILIES), help="comma-separated subset")
    ap_.add_argument("--seed", type=int, default=0)
    ap_.add_argument("--out", type=Path, default=Path("/tmp/armplan_realistic"), help="where problems are written")
    ap_.add_argument("--resolution", type=float, default=0.001, help="independent check resolution (rad)")
    ap_.add_argument("--timed-dt", type=float, default=0.001,
                     help="controller period (s) at which armplan's successes are timed and re-checked"
                     " (0: not timed; the timing and its re-check cost more than the plan and its check)")
    ap_.add_argument("--ompl-timeout", type=float, default=10.0, help="seconds per OMPL solve")
    ap_.add_argument("--clearances", default=f"{ap.PlannerSettings().clearance_m:g},0",
                     help="clearance_m values for armplan and OMPL's checker (default: armplan's default, and 0)")
    ap_.add_argument("--planners", default="apf",
                     help="comma-separated armplan planners (apf: the paper's pipeline, the default; rrt_connect)")
    ap_.add_argument("--robot", choices=ROBOTS, default="mesh", help="armplan's robot model (default mesh)")
    ap_.add_argument("--no-ompl", action="store_true")
    ap_.add_argument("--no-vamp", action="store_true")
    ap_.add_argument("--jobs", type=int, default=1,
                     help="processes to plan in (default 1: every planner's times side by side on one core; with"
                          " more, success and checks are the same and times are per process, under contention)")
    args = ap_.parse_args(argv)
    n = 5 if args.quick else args.n
    families = [f for f in args.families.split(",") if f]
    unknown = [f for f in families if f not in rs.FAMILIES]
    if unknown:
        ap_.error(f"unknown families {unknown}; known: {', '.join(rs.FAMILIES)}")

    print(f"# machine: {machine()}")
    print(f"# command: python benches/realistic.py {' '.join(argv if argv is not None else sys.argv[1:])}")
    print(f"# {n} problems per family, seed {args.seed}, problems in {args.out}; independent check at {args.resolution:g} rad")
    t_all = time.perf_counter()
    args.n = n
    work = [(family, i) for family in families for i in range(n)]
    jobs = max(1, min(args.jobs, len(work)))
    if jobs == 1:
        shard = run_shard(args, work, True)
    else:
        # Interleaved shards (problem k to process k mod jobs) balance the families' costs. Each process
        # builds its own robot and peers; "spawn", since the core's thread pool does not survive a fork.
        shards = [work[k::jobs] for k in range(jobs)]
        with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            parts = list(pool.map(run_shard, [args] * jobs, shards, [k == 0 for k in range(jobs)]))
        shard = Shard.merged(parts, order=work)
    cells, t_gen, t_check = shard.cells, shard.t_gen, shard.t_check
    (args.out / "results.jsonl").write_text("".join(json.dumps(line) + "\n" for line in shard.lines), encoding="utf-8")
    print()
    print("Times are medians / p95 over the solved problems (ms, wall from Python); VAMP's own timer beside it.")
    print()
    if args.timed_dt > 0:
        print(f"timed: armplan's successes timed at {args.timed_dt * 1e3:g} ms and the executed motion re-checked at"
              f" {args.resolution:g} rad (checked / violations incl. timing refusals / smallest obstacle distance mm).")
    else:
        print("timed: not run (--timed-dt 0)")
    print("violations: contact (every planner), and for armplan also any robot body nearer an obstacle than the"
          " clearance its result states; 'lowered': armplan successes whose stated clearance is below the requested"
          " one because an end state is nearer (of them, how many come below the requested clearance anywhere).")
    print()
    print("| family | planner | solved | median ms | p95 ms | VAMP own median ms | velocity corners | joint len rad | tool len m |"
          " violations | failures | timed checked | timed violations | timed min clearance mm | lowered (below requested) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (family, label), c in cells.items():
        solved = [r for r in c.runs if r.ok]
        times = [r.time_s * 1e3 for r in solved]
        own = [r.own_time_s * 1e3 for r in solved if np.isfinite(r.own_time_s)]
        with_corners = [r.velocity_corners for r in solved if r.velocity_corners]
        fb = f"{len(with_corners)} ({sum(with_corners)} corners)"
        fails = ", ".join(f"{k} {v}" for k, v in c.statuses.most_common() if k not in ("SUCCESS", "SOLVED"))
        print(f"| {family} | {label} | {len(solved)}/{len(c.runs)} | {fmt(statistics.median(times) if times else None, '.1f')} | "
              f"{fmt(pct(times, 95) if times else None, '.1f')} | {fmt(statistics.median(own) if own else None, '.2f')} | "
              f"{fb if label.startswith('armplan') else '-'} | {fmt(statistics.median(c.joint_lengths) if c.joint_lengths else None, '.2f')} | "
              f"{fmt(statistics.median(c.tool_lengths) if c.tool_lengths else None, '.2f')} | {c.violations} | {fails or '-'} | "
              + (f"{c.timed_checked} | {c.timed_violations} | "
                 f"{'-' if not np.isfinite(c.timed_min_m) else ('' if c.timed_min_exact else '>=') + format(c.timed_min_m * 1e3, '.1f')} |"
                 f" {c.lowered} ({c.below_requested}) |"
                 if label.startswith("armplan") else "- | - | - | - |"))
    notes = [note for c in cells.values() for note in c.violation_notes]
    if notes:
        print()
        print("# independent-check violations (first 30):")
        for note in notes[:30]:
            print(f"#   {note}")
    print()
    print(f"# total {time.perf_counter() - t_all:.0f} s (generation {t_gen:.0f} s, independent checks {t_check:.0f} s)")
    summary = {f"{f}/{m}": {"success": sum(r.ok for r in c.runs), "n": len(c.runs), "violations": c.violations,
                            "timed_checked": c.timed_checked, "timed_violations": c.timed_violations,
                            "timed_min_clearance_m": c.timed_min_m if np.isfinite(c.timed_min_m) else None,
                            "lowered": c.lowered, "below_requested": c.below_requested}
               for (f, m), c in cells.items()}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    sys.stdout.flush()
    os._exit(0)  # OMPL's nanobind module reports leaked types at exit (see peers.py)


if __name__ == "__main__":
    raise SystemExit(main())
