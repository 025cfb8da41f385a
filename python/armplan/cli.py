"""The ``armplan`` command line.

Errors are one line on stderr, no traceback: exit code 2 for bad input, 1 for a planning failure.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from . import __version__
from .errors import ArmplanError


def _cmd_scene_check(args: argparse.Namespace) -> int:
    from .scene_file import load_scene_file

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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="armplan", description="Collision-free motion planning for 6-DOF arms.")
    parser.add_argument("--version", action="version", version=f"armplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    scene = sub.add_parser("scene", help="inspect scene files")
    scene_sub = scene.add_subparsers(dest="scene_command", metavar="SUBCOMMAND")
    check = scene_sub.add_parser("check", help="load and validate a scene file, print a summary")
    check.add_argument("scene", help="scene file (.yaml, .yml, .json; armplan or MoveIt format)")
    check.set_defaults(func=_cmd_scene_check)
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
    except ArmplanError as exc:
        print(f"armplan: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
