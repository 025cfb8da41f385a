"""Python-side timings of the end-effector searches (pytest-benchmark; not part of ``pytest tests``).

Run: pytest benches/test_search_bench.py --benchmark-columns=min,median,mean,max
Target (issue 12): improved A* from Python <= 20 us median per query on every Table I/III scene,
and <= 2 us above the core's own time (criterion, `cargo bench --bench search -- "table"`, same scenes).
"""

from __future__ import annotations

import pytest

import armplan as ap

PROBLEMS = ap.paper.point_problems()


@pytest.mark.parametrize("name", sorted(PROBLEMS))
@pytest.mark.parametrize("algorithm", ["improved_astar", "grid_astar"])
def test_search(benchmark, name: str, algorithm: str) -> None:  # type: ignore[no-untyped-def]
    p = PROBLEMS[name]
    search = getattr(ap.search, algorithm)
    res = benchmark(search, p.scene, p.start, p.goal, step=p.step, goal_tolerance=p.goal_tolerance)
    assert res, res.status
    assert not p.scene.path_collides(res.points)
