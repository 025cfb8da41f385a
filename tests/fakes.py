"""Stand-ins for `ap.Robot` and `ap.plan` results, for the user-side tests.

`FakeRobot` reads the shipped URDF and capsule file and does forward kinematics in numpy (a
URDF chain of revolute z-axis joints), so pictures, trajectory files and timing can be tested
on real geometry before (and independently of) the Rust kinematics. `witness_result` builds a
`PlanResult` from a Table VI witness joint path.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import armplan
from armplan.paper import arm_cases
from armplan.planning.result import PlanResult, PlanStats, PlanStatus
from armplan.model.transforms import pose_from_xyz_rpy


def _floats(text: str | None) -> list[float]:
    return [float(v) for v in (text or "0 0 0").split()]


class FakeRobot:
    """A 6R chain from the shipped URDF + capsule JSON (same attribute names as `ap.Robot`)."""

    def __init__(self, name: str = "aubo_i10") -> None:
        data = Path(armplan.__file__).parent / "robots" / "data"
        caps = json.loads((data / f"{name}_capsules.json").read_text())
        root = ET.fromstring((data / caps["urdf"]).read_text())
        joints = {j.get("name"): j for j in root.findall("joint")}
        by_child = {j.find("child").get("link"): j for j in joints.values()}
        chain = []
        link = caps["flange_link"]
        while link in by_child:
            chain.append(by_child[link])
            link = by_child[link].find("parent").get("link")
        chain.reverse()
        self.name = name
        self.base_link = chain[0].find("parent").get("link")
        self._origins = []
        self._axes = []
        self._children = [j.find("child").get("link") for j in chain]
        self.joint_names = []
        self.link_names = [self.base_link]
        lim = []
        for j in chain:
            o = j.find("origin")
            self._origins.append(pose_from_xyz_rpy(_floats(o.get("xyz")), _floats(o.get("rpy"))))
            if j.get("type") == "fixed":
                self._axes.append(None)
                continue
            self._axes.append(np.asarray(_floats(j.find("axis").get("xyz"))))
            self.joint_names.append(j.get("name"))
            self.link_names.append(j.find("child").get("link"))
            lim.append([float(j.find("limit").get("lower")), float(j.find("limit").get("upper"))])
        self.joint_limits = np.asarray(lim)
        self.velocity_limits = np.asarray(caps["joint_velocity_limits_rad_s"], float)
        self.acceleration_limits = np.asarray(caps["joint_acceleration_limits_rad_s2"], float)
        self._caps = [(c["link"], np.asarray(c["p0"]), np.asarray(c["p1"])) for c in caps["capsules"]]
        self.capsule_radii = np.asarray([c["radius"] for c in caps["capsules"]])
        self.capsule_links = [c[0] for c in self._caps]

    def link_frames(self, q) -> dict[str, np.ndarray]:
        q = np.asarray(q, float)
        t = np.eye(4)
        frames = {self.base_link: t.copy()}
        i = 0
        for origin, axis, child in zip(self._origins, self._axes, self._child_links()):
            t = t @ origin
            if axis is not None:
                c, s = np.cos(q[i]), np.sin(q[i])
                rz = np.eye(4)
                rz[:2, :2] = [[c, -s], [s, c]]
                t = t @ rz
                i += 1
            frames[child] = t.copy()
        return frames

    def _child_links(self):
        # Children of the chain's joints, in order (fixed joints included).
        return self._children

    def fk(self, q) -> np.ndarray:
        return self.link_frames(q)[self.link_names[-1]]

    def link_capsules(self, q) -> np.ndarray:
        frames = self.link_frames(q)
        out = []
        for link, p0, p1 in self._caps:
            t = frames[link]
            out.append([t[:3, :3] @ p0 + t[:3, 3], t[:3, :3] @ p1 + t[:3, 3]])
        return np.asarray(out)


def default_robot():
    """The real AUBO-i10 model when the kinematics are built in, else the numpy stand-in."""
    factory = getattr(getattr(armplan, "robots", None), "aubo_i10", None)
    return factory() if callable(factory) else FakeRobot("aubo_i10")


def densify(q_path: np.ndarray, step_rad: float = 0.01) -> np.ndarray:
    out = [q_path[0]]
    for a, b in zip(q_path[:-1], q_path[1:]):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step_rad)))
        for k in range(1, n + 1):
            out.append(a + (b - a) * k / n)
    return np.asarray(out)


def witness_result(case: str = "case1", robot: FakeRobot | None = None) -> PlanResult:
    """A successful-looking PlanResult from the Table VI witness path of `case`."""
    c = arm_cases()[case]
    robot = robot or default_robot()
    scene = c.scene()
    q_path = np.asarray(c.witness_q_path, float)
    waypoints = np.asarray([robot.fk(q) for q in q_path])
    traj = densify(q_path)
    seg = np.linalg.norm(np.diff(traj, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    s /= s[-1]
    tool_traj = np.asarray([robot.fk(q)[:3, 3] for q in traj])
    caps = np.asarray([robot.link_capsules(q) for q in traj])
    d = scene.distance_to_segments(caps[:, :, 0].reshape(-1, 3), caps[:, :, 1].reshape(-1, 3)).reshape(len(traj), -1)
    clearance = float(np.min(d - robot.capsule_radii[None, :]))
    stats = PlanStats(
        nodes_expanded=42,
        nodes_generated=99,
        tool_path_length_m=float(np.sum(np.linalg.norm(np.diff(tool_traj, axis=0), axis=1))),
        joint_path_length_rad=float(np.sum(seg)),
        min_clearance_m=clearance,
        time_per_stage_secs={"search": 0.001, "ik": 0.002, "posture": 0.0, "fallback": 0.0, "smoothing": 0.001, "validation": 0.003},
        total_time_secs=0.007,
    )
    return PlanResult(
        status=PlanStatus.SUCCESS,
        message="witness path (test fake)",
        robot=robot,
        scene=scene,
        q_path=q_path,
        tool_points=waypoints[:, :3, 3].copy(),
        waypoints=waypoints,
        trajectory=traj,
        trajectory_s=s,
        tool_trajectory=tool_traj,
        stats=stats,
    )
