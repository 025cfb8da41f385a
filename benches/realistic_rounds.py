"""Rounds of armplan plans over the problems benches/realistic.py wrote, in one process with one
robot: wall and CPU seconds per round, and a hash of every q_path (the same paths, or not,
across builds).

    python benches/realistic.py --n 5 --out /tmp/rq              # writes the problems
    python benches/realistic_rounds.py /tmp/rq [--rounds 4] [--planner rrt_connect] [--robot mesh]

The first round also pays for what the robot makes on first use (its sphere cover, the self
pairs' distance cells it measures); the later rounds show the steady cost. Compare two builds
by running this with each on `PYTHONPATH`, alternating; under callgrind
(`--toggle-collect='armplan::plan::planners::plan*'`) the instruction counts do not depend on
the host's load.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--planner", default="rrt_connect")
    parser.add_argument("--robot", choices=realistic.ROBOTS, default="mesh")
    args = parser.parse_args(argv)
    robot = realistic.armplan_robot(args.robot)
    problems = []
    for js in sorted(args.folder.glob("*/*.json")):
        p = json.loads(js.read_text())
        scene = realistic.armplan_scene(js.with_name(p["scene"]), robot)
        problems.append((p["name"], scene, np.array(p["start_q"]), np.array(p["goal_q"])))
    if not problems:
        print(f"no problems under {args.folder}")
        return 1
    digest, solved, walls, cpus = hashlib.sha256(), 0, [], []
    for r in range(args.rounds):
        w0, c0 = time.perf_counter(), time.process_time()
        for name, scene, start, goal in problems:
            res = ap.plan(robot, scene, start=start, goal=goal, planner=args.planner)
            if r == 0:
                solved += bool(res)
                digest.update(name.encode())
                digest.update(res.status.name.encode())
                if res:
                    digest.update(np.ascontiguousarray(res.q_path).tobytes())
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    print(f"armplan {Path(ap.__file__).parent}; {args.planner}, {len(problems)} problems, solved {solved}")
    print("wall s per round: " + " ".join(f"{w:.3f}" for w in walls))
    print("cpu s per round:  " + " ".join(f"{c:.3f}" for c in cpus))
    print(f"q_path hash: {digest.hexdigest()[:16]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
