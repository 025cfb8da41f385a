"""Table VII row (4), the full plan, in a plain loop of ``ap.plan``: mean and median wall ms and mean
process CPU ms per plan, per case and radius, nothing else between the plans (paper_table7.py
interleaves its oracle re-checks and the grid A*, which cost today's plans ~30% in cache misses).

    python benches/table7_loop.py [N] [REPS]        # N queries per case and radius (40), each REPS times (2)

To compare two builds side by side, run it once per build, alternating (e.g. with PYTHONPATH pointing at
the other build's unpacked wheel); the first field says which package was imported.
"""
import sys
import time

import numpy as np

import armplan as ap

n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
reps = int(sys.argv[2]) if len(sys.argv) > 2 else 2
robot = ap.robots.aubo_i10()
settings = ap.PlannerSettings()
out = [ap.__file__]
for case, c in ap.paper.arm_cases().items():
    scene = c.scene()
    for r in (0.005, 0.05):
        starts, goals = ap.paper.table7_queries(case, r, n)
        q0s = [robot.ik(s, q_near=c.start_q)[0] for s in starts]  # as paper_table7.py starts them
        walls, cpus, ok = [], [], 0
        for _ in range(reps):
            for q0, g in zip(q0s, goals):
                t, tc = time.perf_counter(), time.process_time()
                res = ap.plan(robot, scene, start=q0, goal=g, settings=settings)
                walls.append(time.perf_counter() - t)
                cpus.append(time.process_time() - tc)
                ok += bool(res)
        out.append(f"{case} {r}: mean {np.mean(walls) * 1e3:.3f} med {np.median(walls) * 1e3:.3f} "
                   f"cpu {np.mean(cpus) * 1e3:.3f} ok {ok}/{len(walls)}")
print(" | ".join(out))
