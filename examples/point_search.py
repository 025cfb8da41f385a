"""The end-effector search alone (the paper's Table I, environment 1): improved vs grid A*, one figure.

Run: python examples/point_search.py   (writes env1.png here)
requires: search
"""

import armplan as ap
from armplan.viz.plot import plot_search

p = ap.paper.point_problems()["env1"]
improved = ap.search.improved_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
grid = ap.search.grid_astar(p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
for name, r in (("improved A*", improved), ("traditional A*", grid)):
    print(f"{name:15} nodes {r.nodes_expanded:6d}  length {r.length:7.3f}")
plot_search(p.scene, {"traditional A*": grid, "improved A*": improved}, "env1.png",
            start=p.start, goal=p.goal, title="Table I, environment 1")
