"""Plan many queries at once: Table VII's random starts/goals around Case 1, on all cores.

Run: python examples/batch_table7.py [N]      (N query pairs, default 40)
requires: plan, Robot
"""

import sys
import time

import armplan as ap

n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
robot = ap.robots.aubo_i10()
case = ap.paper.arm_cases()["case1"]
scene = case.scene()
starts, goals = ap.paper.table7_queries("case1", 0.05, n)

t0 = time.perf_counter()
results = ap.plan_many(robot, scene, (starts, goals), workers=2)   # results in input order
elapsed = time.perf_counter() - t0
ok = sum(bool(r) for r in results)
print(f"{ok}/{n} planned in {elapsed:.2f} s ({n / elapsed:.1f} plans/s on 2 threads)")
for status in sorted({r.status.name for r in results if r.status is not None}):
    print(f"  {status}: {sum(1 for r in results if r.status is not None and r.status.name == status)}")
