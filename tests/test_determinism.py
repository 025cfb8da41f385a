"""Determinism (issue 7): the same inputs give bit-identical results across 10 runs, across
processes (with different hash seeds) and, for plan_many, across thread counts."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap

import numpy as np

import armplan as ap

# One script computes every fingerprint, so this process and the subprocesses run the same code.
FINGERPRINTS = textwrap.dedent(
    """
    import hashlib
    import numpy as np
    import armplan as ap
    from reliability_support import plan_fingerprint, random_queries

    def fingerprints():
        out = {}
        rng = np.random.default_rng(3)
        boxes = [ap.Box(center=rng.uniform(0, 15, 3), size=rng.uniform(1, 4, 3), rpy=rng.uniform(-1, 1, 3))
                 for _ in range(25)]
        scene = ap.Scene(boxes, inflation=0.5)
        for i in range(6):
            s, g = rng.uniform(0, 15, 3), rng.uniform(0, 15, 3)
            for name, fn in (("improved", ap.search.improved_astar), ("grid", ap.search.grid_astar)):
                r = fn(scene, s, g, step=0.5, goal_tolerance=0.5, max_nodes=20_000)
                h = hashlib.sha256(r.status.name.encode() + r.points.tobytes() + str(r.nodes_expanded).encode())
                out[f"{name}{i}"] = h.hexdigest()
        robot = ap.robots.ur5()
        for i, q in enumerate(random_queries(robot, 4, seed=5)):
            r = ap.plan(robot, q.scene, start=q.start, goal=q.goal, settings=ap.PlannerSettings(time_limit_secs=30.0))
            out[f"plan{i}"] = hashlib.sha256(plan_fingerprint(r)).hexdigest()
        return out
    """
)


def local_fingerprints() -> dict[str, str]:
    ns: dict = {}
    exec(FINGERPRINTS, ns)
    return ns["fingerprints"]()


def test_ten_runs_are_bit_identical():
    first = local_fingerprints()
    for _ in range(9):
        assert local_fingerprints() == first


def test_other_processes_agree_whatever_their_hash_seed():
    here = local_fingerprints()
    code = FINGERPRINTS + "\nimport json\nprint(json.dumps(fingerprints()))\n"
    tests_dir = os.path.dirname(__file__)
    for seed in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=tests_dir + os.pathsep + os.environ.get("PYTHONPATH", ""))
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
        assert out.returncode == 0, out.stderr
        import json

        assert json.loads(out.stdout.strip().splitlines()[-1]) == here, f"PYTHONHASHSEED={seed}"


def test_search_result_arrays_are_identical_not_just_close():
    p = ap.paper.point_problems()["env4"]
    runs = [ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step) for _ in range(10)]
    digests = {hashlib.sha256(r.points.tobytes()).hexdigest() for r in runs}
    assert len(digests) == 1
    assert len({r.nodes_expanded for r in runs}) == 1 and len({r.length for r in runs}) == 1
    assert np.array_equal(runs[0].points, runs[-1].points)


def test_plan_many_is_bit_identical_for_every_thread_count():
    """Extends test_batch.py (workers 1/2, processes, Ray on paper case 1) to 1, 3 and 8
    threads with chunks of 1, on random UR5 scenes, comparing every array bit for bit."""
    from reliability_support import plan_fingerprint, random_scene_queries

    robot = ap.robots.ur5()
    settings = ap.PlannerSettings(time_limit_secs=30.0)  # no wall-clock outcome under load
    for _boxes, scene, queries in random_scene_queries(robot, 2, 6, seed=33):
        runs = [
            [plan_fingerprint(r) for r in ap.plan_many(robot, scene, queries, workers=w, settings=settings,
                                                        progress=False, chunk_size=c)]
            for w, c in ((1, None), (3, 1), (8, 1), (8, None))
        ]
        assert all(run == runs[0] for run in runs[1:])
        assert any(b"SUCCESS" in f for f in runs[0])
