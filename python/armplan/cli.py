"""The ``armplan`` command line.

Commands: ``plan``, ``demo``, ``validate``, ``bench paper``, ``scene check``. Errors are one
line on stderr, no traceback: exit code 2 for bad input, 1 for a planning (or validation)
failure, 0 otherwise.

Starts and goals on the command line: six numbers ``q1,...,q6`` (joints, rad), ``q:...`` (the
same), or a tool pose ``xyz:X,Y,Z`` with optional ``rpy:R,P,Y`` (metres, radians), e.g.
``--goal "xyz:-0.9,0.45,0.55 rpy:-1.5708,0,1.5708"``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import sys
from pathlib import Path
from typing import Any, Sequence, Union

import numpy as np

from . import __version__
from .errors import ArmplanError, InvalidInputError

#: Exit codes.
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def _cmd_scene_check(args: argparse.Namespace) -> int:
    from .io.scene_file import load_scene_file

    loaded = load_scene_file(args.scene)
    scene = loaded.scene
    bounds = scene.bounds()
    print(f"{args.scene}: ok, {len(scene)} obstacles, inflation {scene.inflation:g} m")
    if bounds is not None:
        print(f"  bounds (inflated): min {bounds[0].round(4).tolist()} max {bounds[1].round(4).tolist()}")
    if loaded.robot:
        print(f"  robot: {loaded.robot}")
    for label, target in (("start", loaded.start), ("goal", loaded.goal)):
        if target is not None:
            kind = "joints" if target.shape == (6,) else "pose"
            print(f"  {label}: {kind} {target.round(4).tolist() if kind == 'joints' else target[:3, 3].round(4).tolist()}")
    print(f"  digest: {scene.digest()[:16]}")
    return 0


def parse_target(text: str, what: str) -> np.ndarray:
    """A start/goal from the command line: (6,) joints or a (4, 4) pose (see the module doc)."""
    from .model.transforms import pose_from_xyz_rpy

    def nums(chunk: str, n: int, label: str) -> list[float]:
        try:
            vals = [float(v) for v in re.split(r"[,\s]+", chunk.strip()) if v]
        except ValueError:
            raise InvalidInputError(f"--{what}: {label} must be numbers, got {chunk!r}") from None
        if len(vals) != n or not np.all(np.isfinite(vals)):
            raise InvalidInputError(f"--{what}: {label} needs {n} finite numbers, got {chunk!r}")
        return vals

    t = text.strip()
    if "xyz:" in t:
        m = re.fullmatch(r"\s*xyz:(?P<xyz>[^r]*?)\s*(rpy:(?P<rpy>.*))?", t)
        if m is None:
            raise InvalidInputError(f"--{what}: expected 'xyz:X,Y,Z [rpy:R,P,Y]', got {text!r}")
        rpy = nums(m.group("rpy"), 3, "rpy") if m.group("rpy") else [0.0, 0.0, 0.0]
        return pose_from_xyz_rpy(nums(m.group("xyz"), 3, "xyz"), rpy)
    if t.startswith("q:"):
        t = t[2:]
    return np.asarray(nums(t, 6, "joints"), dtype=np.float64)


def load_robot(spec: str, *, capsules: str | None = None, base_link: str | None = None, flange_link: str | None = None) -> Any:
    """A built-in robot by name (``aubo_i10``, ``ur5``) or a URDF file (+ a capsule JSON file)."""
    from . import robots

    factory = getattr(robots, spec, None)
    if callable(factory) and spec in getattr(robots, "__all__", ()) and spec != "data_text":
        return factory()
    if spec.lower().endswith(".urdf"):
        if not Path(spec).is_file():
            raise InvalidInputError(f"--robot: no such URDF file {spec!r}")
        import json as _json

        from .model.robot import Robot

        flange = flange_link
        if capsules is not None:
            try:
                flange = flange or _json.loads(Path(capsules).read_text(encoding="utf-8")).get("flange_link")
            except (OSError, ValueError) as exc:
                raise InvalidInputError(f"--capsules: cannot read {capsules!r}: {exc}") from None
        return Robot.from_urdf(spec, base_link=base_link or "base_link", flange_link=flange or "tool0",
                               capsules=capsules, name=Path(spec).stem)
    names = [n for n in getattr(robots, "__all__", ("aubo_i10", "ur5")) if n not in ("data_text", "data_path")]
    raise InvalidInputError(f"--robot must be one of {names} or a .urdf path, got {spec!r}")


def _robot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--capsules", help="with a URDF: capsule JSON file (format of robots/data/*_capsules.json)")
    p.add_argument("--base-link", help="with a URDF: first link of the chain (default base_link)")
    p.add_argument("--flange-link", help="with a URDF: last link (default: the capsule file's flange_link, else tool0)")


def _summary(result: Any) -> str:
    st = result.stats
    stages = ", ".join(f"{k} {v * 1e3:.1f}" for k, v in st.time_per_stage_secs.items())
    clear = st.min_clearance_m
    lines = [
        f"status: {result.status.name}" + (f" ({result.message})" if result.message else ""),
        f"  waypoints {len(result.q_path)}, trajectory samples {len(result.trajectory)}, "
        f"nodes expanded {st.nodes_expanded}",
        f"  tool path {st.tool_path_length_m:.4f} m, joint path {st.joint_path_length_rad:.4f} rad, "
        f"min clearance {clear * 1e3:.1f} mm" if np.isfinite(clear) else
        f"  tool path {st.tool_path_length_m:.4f} m, joint path {st.joint_path_length_rad:.4f} rad, min clearance {clear}",
        f"  time {st.total_time_secs * 1e3:.1f} ms (ms per stage: {stages})",
    ]
    return "\n".join(lines)


Want = Union[bool, str, None]


def _target_path(want: Want, out_dir: Path, stem: str, ext: str) -> Path | None:
    """None: not wanted; True or "": OUT/STEM.ext; a path: that path (relative to OUT)."""
    if want is None or want is False:
        return None
    if want is True or want == "":
        return out_dir / f"{stem}{ext}"
    return out_dir / want


def _write_outputs(result: Any, out_dir: Path, stem: str, *, png: Want, html: Want, json: Want, csv: Want, dt: float) -> list[Path]:
    paths = {ext: _target_path(w, out_dir, stem, ext) for ext, w in ((".png", png), (".html", html), (".json", json), (".csv", csv))}
    written: list[Path] = []
    timed = None
    if result and (paths[".json"] or paths[".csv"]):
        from .planning.timing import time_parameterize

        try:
            timed = time_parameterize(result, dt)
        except ArmplanError as exc:  # e.g. a URDF without acceleration limits
            print(f"  (not timed: {exc})")
    for p in paths.values():
        if p is not None:
            p.parent.mkdir(parents=True, exist_ok=True)
    if paths[".png"]:
        from .viz.plot import plot_result

        written.append(plot_result(result, paths[".png"], timed=timed if timed is not None else "auto"))
    if paths[".html"]:
        from .viz.html import write_html

        written.append(write_html(result, paths[".html"]))
    if paths[".json"]:
        from .io.trajectory_io import to_json

        written.append(to_json(result, paths[".json"], timed=timed))
    if paths[".csv"] and timed is not None:
        from .io.trajectory_io import to_csv

        written.append(to_csv(result, paths[".csv"], timed=timed))
    return written


def _plan_from(scene_path: str, robot_spec: str | None, start: str | None, goal: str | None, **robot_kw: Any) -> Any:
    from . import plan  # type: ignore[attr-defined]
    from .io.scene_file import load_scene_file

    loaded = load_scene_file(scene_path)
    spec = robot_spec or loaded.robot
    if spec is None:
        raise InvalidInputError(f"{scene_path}: no robot: give --robot or put 'robot:' in the scene file")
    robot = load_robot(spec, **robot_kw)
    q0 = parse_target(start, "start") if start else loaded.start
    q1 = parse_target(goal, "goal") if goal else loaded.goal
    if q0 is None or q1 is None:
        missing = "start" if q0 is None else "goal"
        raise InvalidInputError(f"{scene_path}: no {missing}: give --{missing} or put '{missing}:' in the scene file")
    return plan(robot, loaded.scene, start=q0, goal=q1)


def _cmd_plan(args: argparse.Namespace) -> int:
    result = _plan_from(args.scene, args.robot, args.start, args.goal,
                        capsules=args.capsules, base_link=args.base_link, flange_link=args.flange_link)
    print(_summary(result))
    wants: dict[str, Want] = dict(png=args.png, html=args.html, json=args.json, csv=args.csv)
    if all(v is None for v in wants.values()) and args.out is not None:
        wants = dict(png=True, html=True, json=True, csv=True)
    if any(v is not None for v in wants.values()):
        if not result and args.csv is not None:
            print("  (no trajectory: CSV not written)")
        for p in _write_outputs(result, Path(args.out or "."), Path(args.scene).stem, dt=args.dt, **wants):
            print(f"  wrote {p}")
    return EXIT_OK if result else EXIT_FAILED


def _cmd_demo(args: argparse.Namespace) -> int:
    from importlib import resources

    scene = str(resources.files("armplan.data") / "examples" / "paper_case1.yaml")
    print("armplan demo: the paper's AUBO-i10 Case 1 (Tang, Zhou, Xu 2023, Table VI; obstacles reconstructed)")
    result = _plan_from(scene, None, None, None)
    print(_summary(result))
    for p in _write_outputs(result, Path(args.out), "paper_case1", png=True, html=True, json=bool(result), csv=bool(result), dt=0.01):
        print(f"  wrote {p}")
    return EXIT_OK if result else EXIT_FAILED


def _cmd_validate(args: argparse.Namespace) -> int:
    from .planning.check import check_trajectory
    from .io.scene_file import load_scene_file
    from .io.trajectory_io import _load, from_dict, read_timed

    loaded = load_scene_file(args.scene)
    doc = _load(args.trajectory)
    robot = load_robot(args.robot or (doc.get("robot") or {}).get("name") or loaded.robot or "",
                       capsules=args.capsules, base_link=args.base_link, flange_link=args.flange_link)
    problems: list[str] = []
    digest = (doc.get("scene") or {}).get("digest")
    if digest is not None and digest != loaded.scene.digest():
        # Not a failure by itself (a mm -> m conversion changes the last bit); the check below is
        # against the given scene.
        print(f"note: scene digest differs: the trajectory was planned in scene {digest[:16]}…, "
              f"{args.scene} is {loaded.scene.digest()[:16]}…; checking against {args.scene}")
    result = from_dict(doc, robot=robot, scene=None, source=args.trajectory)
    timed = read_timed(args.trajectory)
    if timed is not None and not np.all(np.isfinite(timed.velocity_limits)):
        timed = None
    rep = check_trajectory(robot, loaded.scene, result.trajectory, clearance_m=args.clearance,
                           joint_step_rad=args.step, timed=timed)
    problems += rep.problems
    print(f"{args.trajectory}: {rep.samples_checked} configurations checked at {args.step} rad, "
          f"min clearance {rep.min_clearance_m * 1e3:.2f} mm, largest joint step {rep.max_joint_step_rad:.4f} rad"
          + (f", timed {timed.duration:.3f} s" if timed is not None else ""))
    for p in problems:
        print(f"  problem: {p}")
    print("valid" if not problems else f"INVALID ({len(problems)} problem{'s' if len(problems) > 1 else ''})")
    return EXIT_OK if not problems else EXIT_FAILED


def _find_benches() -> Path | None:
    for base in (Path.cwd(), Path(__file__).resolve().parents[2]):
        if (base / "benches").is_dir():
            return base / "benches"
    return None


def _cmd_bench_paper(args: argparse.Namespace) -> int:
    benches = _find_benches()
    if benches is None:
        raise InvalidInputError("benches/ not found: run 'armplan bench paper' from a source checkout of armplan")
    ran = 0
    for script in ("paper_tables.py", "paper_table7.py"):
        path = benches / script
        if not path.is_file():
            print(f"({path} not present: skipped)")
            continue
        spec = importlib.util.spec_from_file_location(f"armplan_bench_{path.stem}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        print(f"=== {script}", flush=True)
        if args.quick and callable(getattr(module, "paper_table", None)):
            # issue 3's table function: Tables II and V with few repeats
            module.paper_table(["env1", "env2", "env3", "env4"], "Table II (Table I environments)", 3)
            module.paper_table(["case1", "case2", "case3", "case4"], "Table V (Table III cases)", 3)
            ran += 1
            continue
        entry = getattr(module, "main", None)
        if not callable(entry):
            raise InvalidInputError(f"{path} has no main() to run")
        quick_args = ["--n", "100"] if args.quick and '"--n"' in path.read_text(encoding="utf-8") else []
        saved, sys.argv = sys.argv, [str(path), *quick_args]
        try:
            rc = entry()
        except SystemExit as exc:
            rc = exc.code
        finally:
            sys.argv = saved
        ran += 1
        if rc not in (None, 0):
            return EXIT_FAILED
    if not ran:
        raise InvalidInputError(f"no benchmark scripts in {benches}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="armplan", description="Collision-free motion planning for 6-DOF arms.")
    parser.add_argument("--version", action="version", version=f"armplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    scene = sub.add_parser("scene", help="inspect scene files")
    scene_sub = scene.add_subparsers(dest="scene_command", metavar="SUBCOMMAND")
    check = scene_sub.add_parser("check", help="load and validate a scene file, print a summary")
    check.add_argument("scene", help="scene file (.yaml, .yml, .json; armplan or MoveIt format)")
    check.set_defaults(func=_cmd_scene_check)

    p = sub.add_parser("plan", help="plan a motion in a scene file; print a summary, write pictures/trajectories",
                       description="Plan a collision-free motion. Starts/goals: 6 joints (rad) 'q1,..,q6' or a pose "
                                   "'xyz:X,Y,Z rpy:R,P,Y' (m, rad); default: the scene file's.")
    p.add_argument("scene", help="scene file (.yaml/.yml/.json, armplan or MoveIt format)")
    p.add_argument("--robot", help="aubo_i10, ur5 or a URDF path (default: the scene file's robot)")
    p.add_argument("--start", help="start joints or pose (default: the scene file's)")
    p.add_argument("--goal", help="goal pose or joints (default: the scene file's)")
    p.add_argument("--out", help="output folder (default: current folder; alone, it writes everything)")
    p.add_argument("--png", nargs="?", const=True, default=None, metavar="PATH",
                   help="write SCENE.png (front/side views, joints over time); or to PATH (relative to --out)")
    p.add_argument("--html", nargs="?", const=True, default=None, metavar="PATH",
                   help="write SCENE.html (interactive 3D, works offline); or to PATH (relative to --out)")
    p.add_argument("--json", nargs="?", const=True, default=None, metavar="PATH",
                   help="write SCENE.json (waypoints, timed trajectory, stats); or to PATH (relative to --out)")
    p.add_argument("--csv", nargs="?", const=True, default=None, metavar="PATH",
                   help="write SCENE.csv (time_s + joints, every --dt); or to PATH (relative to --out)")
    p.add_argument("--dt", type=float, default=0.01, help="time step of the timed trajectory, s (default 0.01)")
    _robot_args(p)
    p.set_defaults(func=_cmd_plan)

    d = sub.add_parser("demo", help="plan the paper's AUBO-i10 Case 1 and write figures + HTML to ./armplan-demo/")
    d.add_argument("--out", default="armplan-demo", help="output folder (default ./armplan-demo)")
    d.set_defaults(func=_cmd_demo)

    v = sub.add_parser("validate", help="independently check a trajectory file against a scene")
    v.add_argument("scene", help="scene file")
    v.add_argument("trajectory", help="trajectory JSON written by 'armplan plan --json' or result.to_json()")
    v.add_argument("--robot", help="aubo_i10, ur5 or a URDF path (default: the file's robot)")
    v.add_argument("--clearance", type=float, default=0.0, help="required clearance, m (default 0)")
    v.add_argument("--step", type=float, default=0.005, help="checking resolution, rad (default 0.005)")
    _robot_args(v)
    v.set_defaults(func=_cmd_validate)

    b = sub.add_parser("bench", help="benchmarks")
    b_sub = b.add_subparsers(dest="bench_command", metavar="SUBCOMMAND")
    bp = b_sub.add_parser("paper", help="the paper's Tables II, V, VII and the Jia comparison, beside the paper's numbers")
    bp.add_argument("--quick", action="store_true", help="fewer repetitions / queries")
    bp.set_defaults(func=_cmd_bench_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    try:
        return int(func(args))
    except (ArmplanError, OSError) as exc:
        print(f"armplan: error: {exc}".replace("\n", " "), file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
