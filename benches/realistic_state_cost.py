"""Cost of one state check and of short motion checks of armplan's validator on problems written
by benches/realistic.py (the UR5 + Robotiq with its meshes in their MoveIt scenes).

    python benches/realistic_state_cost.py /tmp/rq [--states 2000] [--families bookshelf_thin,table_pick,cage]

Per family (its first problem): the median over `--states` random states near the start (σ = 0.3 rad
per joint) of one `validate_q_path` call on a one-state path, and of a 0.05 rad motion from each.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import armplan as ap  # noqa: E402
import realistic  # noqa: E402


def timed_calls(robot: ap.Robot, scene: ap.Scene, paths: list[np.ndarray]) -> tuple[float, float]:
    """Median µs per call and mean states checked per call."""
    times, states = [], []
    for q in paths:
        t0 = time.perf_counter()
        r = ap._core.validate_q_path(robot._core, scene._core, q, 0.015, 0.005, 0.002)
        times.append(time.perf_counter() - t0)
        states.append(r[3])
    return statistics.median(times) * 1e6, float(np.mean(states))


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("folder", type=Path)
    ap_.add_argument("--states", type=int, default=2000)
    ap_.add_argument("--families", default="bookshelf_thin,table_pick,cage")
    args = ap_.parse_args(argv)
    robot = realistic.armplan_robot()
    rng = np.random.default_rng(0)
    print("family            state us  motion us  states/motion")
    for family in args.families.split(","):
        js = sorted((args.folder / family).glob("*.json"))[0]
        problem = json.loads(js.read_text())
        scene = realistic.armplan_scene(js.with_name(problem["scene"]), robot)
        qs = np.array(problem["start_q"]) + rng.normal(0.0, 0.3, (args.states, 6))
        step = rng.normal(0.0, 1.0, (args.states, 6))
        step *= 0.05 / np.abs(step).max(axis=1, keepdims=True)
        state_us, _ = timed_calls(robot, scene, [q[None] for q in qs])
        motion_us, per_motion = timed_calls(robot, scene, [np.stack([q, q + d]) for q, d in zip(qs, step)])
        print(f"{family:16s} {state_us:9.1f} {motion_us:10.1f} {per_motion:14.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
