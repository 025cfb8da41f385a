"""The independent trajectory check behind `armplan validate`."""

from __future__ import annotations

import dataclasses

import numpy as np
from fakes import witness_result

from armplan.planning.check import check_trajectory


def test_witness_path_passes_and_reports_its_clearance():
    r = witness_result("case1")
    rep = check_trajectory(r.robot, r.scene, r.trajectory, clearance_m=0.0)
    assert rep.ok, rep.problems
    assert abs(rep.min_clearance_m - r.stats.min_clearance_m) < 5e-3   # the fake's samples vs the denser check
    assert not check_trajectory(r.robot, r.scene, r.trajectory, clearance_m=rep.min_clearance_m + 1e-3).ok


def test_collision_between_two_free_samples_is_found():
    r = witness_result("case1")
    q0, q1 = r.trajectory[0], r.trajectory[-1]
    for q in (q0, q1):  # both ends are free ...
        assert check_trajectory(r.robot, r.scene, q[None], clearance_m=0.0).ok
    rep = check_trajectory(r.robot, r.scene, np.stack([q0, q1]), clearance_m=0.0, max_step_rad=None)
    assert not rep.ok and rep.min_clearance_m < 0              # ... the straight joint line is not
    assert rep.samples_checked > 100 and "link capsule" in rep.problems[0]
    jumpy = check_trajectory(r.robot, r.scene, np.stack([q0, q1]), max_step_rad=0.1)
    assert any("jump" in p for p in jumpy.problems)


def test_limits_and_timing_are_checked():
    r = witness_result("case1")
    q = r.trajectory.copy()
    q[10, 2] = r.robot.joint_limits[2, 1] + 0.01
    rep = check_trajectory(r.robot, None, q, max_step_rad=None)
    assert any("foreArm_joint" in p and "outside" in p for p in rep.problems)
    t = r.timed(0.01)
    assert check_trajectory(r.robot, r.scene, r.trajectory, timed=t).ok
    fast = dataclasses.replace(t, qd=t.qd * 1.5)
    rep = check_trajectory(r.robot, r.scene, r.trajectory, timed=fast)
    assert any("velocity" in p and "exceeds" in p for p in rep.problems)
    rep = check_trajectory(r.robot, r.scene, np.zeros((0, 6)))
    assert not rep.ok and "shape" in rep.problems[0]
