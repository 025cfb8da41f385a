"""Thread safety (issue 7): one Scene and one Robot used from 8 Python threads at once give
the same results as sequential calls (the core releases the GIL, so the calls really overlap)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import armplan as ap
from reliability_support import plan_fingerprint, random_queries

THREADS = 8


def run_both_ways(jobs):
    sequential = [job() for job in jobs]
    with ThreadPoolExecutor(max_workers=THREADS) as pool:
        # Submit every job several times so many overlap on the same objects.
        futures = [pool.submit(job) for job in jobs * 3]
        concurrent = [f.result() for f in futures]
    return sequential, concurrent


def test_shared_scene_searches_and_queries():
    rng = np.random.default_rng(9)
    scene = ap.Scene([ap.Box(center=rng.uniform(0, 15, 3), size=rng.uniform(1, 4, 3)) for _ in range(30)], inflation=0.5)
    pts = rng.uniform(0, 15, (2000, 3))

    def search(i):
        s, g = pts[2 * i], pts[2 * i + 1]
        fn = ap.search.improved_astar if i % 2 else ap.search.grid_astar
        r = fn(scene, s, g, step=0.5, goal_tolerance=0.5, max_nodes=20_000)
        return r.status, r.points.tobytes(), r.nodes_expanded

    def queries(i):
        sl = slice(100 * i, 100 * i + 100)
        return (scene.contains_points(pts[sl]).tobytes(), scene.distance_to_points(pts[sl]).tobytes(),
                scene.distance_to_segments(pts[sl], pts[::-1][sl]).tobytes())

    jobs = [lambda i=i: search(i) for i in range(16)] + [lambda i=i: queries(i) for i in range(16)]
    sequential, concurrent = run_both_ways(jobs)
    assert concurrent == sequential * 3


def test_shared_robot_kinematics_and_plans():
    robot = ap.robots.aubo_i10()
    rng = np.random.default_rng(4)
    qs = rng.uniform(-2, 2, (64, 6))
    poses = robot.fk(qs)
    queries = random_queries(robot, 6, seed=21)
    # No wall-clock outcome under load: the one infeasible query must end at its node limit, well
    # inside the time limit even three times slower (the fallback's limit counts tree nodes; 10 000
    # of them take ~1 s here, the default 50 000 several).
    settings = ap.PlannerSettings(time_limit_secs=30.0, max_nodes=10_000)

    def kin(i):
        sl = slice(8 * i, 8 * i + 8)
        return (robot.fk(qs[sl]).tobytes(), robot.link_capsules(qs[sl]).tobytes(),
                b"".join(robot.ik(t, q_near=q).tobytes() for t, q in zip(poses[sl], qs[sl])),
                b"".join(robot.jacobian(q).tobytes() for q in qs[sl]))

    def plan(i):
        q = queries[i]
        return plan_fingerprint(ap.plan(robot, q.scene, start=q.start, goal=q.goal, settings=settings))

    jobs = [lambda i=i: kin(i) for i in range(8)] + [lambda i=i: plan(i) for i in range(len(queries))]
    sequential, concurrent = run_both_ways(jobs)
    assert concurrent == sequential * 3
