"""An independent clearance check for the shipped capsule robots (ur5, aubo_i10) among boxes.

Shares no code with armplan: forward kinematics from the URDF text (xml + numpy, the helpers of
oracle/urdf.py), capsules read from the shipped ``*_capsules.json`` (data), and exact distances
in closed form, so the only error is float64 rounding (~1e-12 m):

- segment-box: the signed point-box distance along a segment is convex in the segment
  parameter t; it is a piecewise quadratic (outside) / max of linear functions (inside) whose
  pieces change only where a box-frame coordinate crosses a face plane. Its minimum over [0, 1]
  is therefore at t = 0, 1, a crossing, a piece's quadratic stationary point, or where two
  face-plane distances are equal; all candidates are evaluated exactly.
- segment-segment: the closed-form closest points (Ericson, Real-Time Collision Detection 5.1.9).

Motions are checked at joint samples ``max_step_rad`` apart (linear in joint space, as the
planner interpolates); nothing here certifies what happens between samples.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .urdf import axis_rotations, pose_from_origin, rotation_from_rpy

ROBOT_DATA = Path(__file__).resolve().parents[2] / "python" / "armplan" / "robots" / "data"


@dataclass(frozen=True)
class CapsuleModel:
    """Kinematic chain from the URDF and capsules ``(p0, p1, radius)`` in their links' frames."""

    joint_origins: list[tuple[str, str, np.ndarray, np.ndarray | None]]  # (parent, child, parent_from_joint, axis or None)
    root: str
    cap_links: list[str]
    cap_p0: np.ndarray  # (K, 3)
    cap_p1: np.ndarray  # (K, 3)
    cap_radius: np.ndarray  # (K,)
    joint_lower: np.ndarray  # (6,)
    joint_upper: np.ndarray  # (6,)
    disabled_pairs: frozenset[frozenset[str]]  # the capsule file's disabled_self_collision_pairs

    def link_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """``world_from_link`` (M, 4, 4) for every link (the URDF root is the world)."""
        q = np.atleast_2d(np.asarray(q, float))
        poses = {self.root: np.broadcast_to(np.eye(4), (len(q), 4, 4))}
        k = 0
        for parent, child, origin, axis in self.joint_origins:
            t = poses[parent] @ origin
            if axis is not None:
                t = t @ axis_rotations(axis, q[:, k])
                k += 1
            poses[child] = t
        return poses

    def world_segments(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Capsule axis end points in the world, each (M, K, 3)."""
        poses = self.link_poses(q)
        f = np.stack([poses[link] for link in self.cap_links], axis=1)  # (M, K, 4, 4)
        a = np.einsum("mkij,kj->mki", f[..., :3, :3], self.cap_p0) + f[..., :3, 3]
        b = np.einsum("mkij,kj->mki", f[..., :3, :3], self.cap_p1) + f[..., :3, 3]
        return a, b


def load_capsule_model(capsules_json: str | Path) -> CapsuleModel:
    """Reads ``<robot>_capsules.json`` and the URDF it names (joints in file order = q order)."""
    path = Path(capsules_json)
    if not path.is_absolute():
        path = ROBOT_DATA / path
    spec = json.loads(path.read_text())
    root_el = ET.parse(path.parent / spec["urdf"]).getroot()
    joints = {}
    lower, upper = [], []
    for el in root_el.findall("joint"):
        parent, child = el.find("parent"), el.find("child")
        assert parent is not None and child is not None
        actuated = el.get("type") in ("revolute", "continuous")
        axis = None
        if actuated:
            axis_el = el.find("axis")
            axis = np.array((axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split(), float)
            lim = el.find("limit")
            lo = float(lim.get("lower", "-inf")) if lim is not None and el.get("type") == "revolute" else -np.inf
            hi = float(lim.get("upper", "inf")) if lim is not None and el.get("type") == "revolute" else np.inf
            lower.append(lo)
            upper.append(hi)
        joints[child.get("link", "")] = (el.get("name", ""), parent.get("link", ""), pose_from_origin(el.find("origin")), axis)
    links = [link.get("name", "") for link in root_el.findall("link")]
    roots = [n for n in links if n not in joints]
    assert len(roots) == 1, roots
    ordered = []
    frontier = [roots[0]]
    while frontier:
        p = frontier.pop(0)
        for child, (_, parent, origin, axis) in joints.items():
            if parent == p:
                ordered.append((parent, child, origin, axis))
                frontier.append(child)
    # q order is the URDF's actuated-joint order; the chain is serial so BFS order agrees.
    caps = spec["capsules"]
    return CapsuleModel(ordered, roots[0], [c["link"] for c in caps],
                        np.array([c["p0"] for c in caps], float), np.array([c["p1"] for c in caps], float),
                        np.array([c["radius"] for c in caps], float), np.array(lower), np.array(upper),
                        frozenset(frozenset(p) for p in spec.get("disabled_self_collision_pairs", [])))


def joints_above(model: CapsuleModel, link: str) -> int:
    """How many actuated joints lie between the URDF root and ``link``."""
    parent_of = {c: (p, ax) for p, c, _, ax in model.joint_origins}
    n = 0
    while link in parent_of:
        link, axis = parent_of[link]
        n += axis is not None
    return n


def self_checked_pairs(model: CapsuleModel, min_joints_between: int = 3) -> list[tuple[str, str]]:
    """The self-collision convention of the planner's capsule validator, spelled out: two links
    are checked when at least ``min_joints_between`` actuated joints separate them (closer links
    overlap by construction, e.g. UR5 base/upper arm in every state) and the capsule file does
    not disable the pair."""
    links = list(dict.fromkeys(model.cap_links))
    out = []
    for i, a in enumerate(links):
        for b in links[i + 1:]:
            if abs(joints_above(model, a) - joints_above(model, b)) >= min_joints_between \
                    and frozenset((a, b)) not in model.disabled_pairs:
                out.append((a, b))
    return out


@dataclass(frozen=True)
class OrientedBox:
    center: np.ndarray  # (3,)
    rotation: np.ndarray  # (3, 3) world_from_box
    half: np.ndarray  # (3,)

    @staticmethod
    def from_box(box: object) -> "OrientedBox":
        """From anything with ``center``, ``size`` (full sides) and URDF ``rpy``."""
        return OrientedBox(np.asarray(box.center, float), rotation_from_rpy(np.asarray(box.rpy, float)),  # type: ignore[attr-defined]
                           np.asarray(box.size, float) / 2)  # type: ignore[attr-defined]


def point_box_signed(local: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact signed distance of box-frame points (..., 3) to a centred box of half sides ``half``."""
    d = np.abs(local) - half
    return np.linalg.norm(np.maximum(d, 0.0), axis=-1) + np.minimum(d.max(axis=-1), 0.0)


def segment_box_signed(a: np.ndarray, b: np.ndarray, box: OrientedBox) -> np.ndarray:
    """Exact signed distance from segments ``a``-``b`` (N, 3) to one oriented box (N,)."""
    la = (a - box.center) @ box.rotation  # R^T (p - c)
    d = (b - a) @ box.rotation
    h = box.half
    with np.errstate(divide="ignore", invalid="ignore"):
        # face-plane crossings l_i(t) = +-h_i
        cross = np.concatenate([(h - la) / d, (-h - la) / d], axis=1)  # (N, 6)
        # equal face-plane distances (inside part): l_i - h_i = +-(l_j) - h_j for all sign choices
        s = np.concatenate([d, -d], axis=1)  # slopes of the six functions +-l_i - h_i
        c0 = np.concatenate([la - h, -la - h], axis=1)
        i, j = np.triu_indices(6, 1)
        equal = (c0[:, j] - c0[:, i]) / (s[:, i] - s[:, j])  # (N, 15)
    cross = np.where(np.isfinite(cross), np.clip(cross, 0.0, 1.0), 0.0)
    equal = np.where(np.isfinite(equal), np.clip(equal, 0.0, 1.0), 0.0)
    # stationary points of each piece's quadratic: pieces between sorted crossings
    knots = np.sort(np.concatenate([np.zeros((len(a), 1)), cross, np.ones((len(a), 1))], axis=1), axis=1)  # (N, 8)
    lo, hi = knots[:, :-1], knots[:, 1:]
    mid = 0.5 * (lo + hi)
    lm = la[:, None, :] + mid[..., None] * d[:, None, :]  # (N, 7, 3)
    above, below = lm > h, lm < -h  # active outside coordinates of the piece
    # g(t) = sum_active (l_i(t) - target_i)^2, target = +h (above) / -h (below)
    target = np.where(above, h, np.where(below, -h, 0.0))
    active = above | below
    dd = np.where(active, d[:, None, :], 0.0)
    num = -np.sum(dd * (la[:, None, :] - target), axis=2)
    den = np.sum(dd * dd, axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        stat = np.where(den > 0, num / den, lo)
    stat = np.clip(stat, lo, hi)
    t = np.concatenate([cross, equal, knots, stat], axis=1)  # every candidate minimiser
    pts = la[:, None, :] + t[..., None] * d[:, None, :]
    return point_box_signed(pts, h).min(axis=1)


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact distance from one point (3,) to segments a-b (N, 3 each)."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(dd > 0, np.clip(np.einsum("ij,ij->i", p - a, d) / dd, 0.0, 1.0), 0.0)
    return np.linalg.norm(a + t[:, None] * d - p, axis=1)


def segment_segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Exact distance between segments p1-q1 and p2-q2 (N, 3 each), degenerate ones included."""
    eps = 1e-18
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > eps * np.maximum(a * e, eps), np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = np.where(e > eps, (b * s + f) / e, 0.0)
        # t outside [0, 1]: clamp and recompute s
        s = np.where(t < 0.0, np.where(a > eps, np.clip(-c / a, 0.0, 1.0), 0.0), s)
        s = np.where(t > 1.0, np.where(a > eps, np.clip((b - c) / a, 0.0, 1.0), 0.0), s)
        # second segment a point: closest point of the first to it
        s = np.where(e <= eps, np.where(a > eps, np.clip(-c / a, 0.0, 1.0), 0.0), s)
    t = np.clip(t, 0.0, 1.0)
    c1 = p1 + s[:, None] * d1
    c2 = p2 + t[:, None] * d2
    return np.linalg.norm(c1 - c2, axis=1)


def densify(q_path: np.ndarray, max_step_rad: float) -> np.ndarray:
    """Linear joint interpolation so no joint moves more than ``max_step_rad`` between rows."""
    q_path = np.asarray(q_path, float)
    rows = [q_path[:1]]
    for a, b in zip(q_path[:-1], q_path[1:]):
        n = max(1, int(np.ceil(np.abs(b - a).max() / max_step_rad)))
        rows.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * (b - a))
    return np.concatenate(rows)


@dataclass
class Clearances:
    """Per sample: smallest capsule-box distance and smallest checked capsule-capsule distance (m)."""

    q: np.ndarray  # (M, 6) the samples checked
    obstacle_m: np.ndarray  # (M,) +inf without boxes
    self_m: np.ndarray  # (M,) +inf without checked pairs

    def violations(self, clearance_m: float, self_clearance_m: float = 0.0) -> list[str]:
        out = []
        if len(self.q) and self.obstacle_m.min() < clearance_m:
            k = int(self.obstacle_m.argmin())
            out.append(f"obstacle clearance {self.obstacle_m[k]:.6f} m < {clearance_m} at q = {self.q[k].tolist()}")
        if len(self.q) and self.self_m.min() < self_clearance_m:
            k = int(self.self_m.argmin())
            out.append(f"self clearance {self.self_m[k]:.6f} m < {self_clearance_m} at q = {self.q[k].tolist()}")
        return out


class CapsuleChecker:
    """Clearances of a capsule robot among boxes; self clearance over every capsule pair between
    two links named together in ``self_pairs`` (see ``self_checked_pairs``).

    Capsule-box distances are exact up to ``exact_within_m``; beyond it the value reported is a
    lower bound (distance to the box's circumsphere) that is itself at least ``exact_within_m``,
    so any clearance up to ``exact_within_m`` is judged exactly."""

    def __init__(self, model: CapsuleModel, boxes: tuple[object, ...], self_pairs: list[tuple[str, str]],
                 exact_within_m: float = 0.1) -> None:
        self.model = model
        self.exact_within_m = exact_within_m
        self.boxes = [OrientedBox.from_box(b) for b in boxes]
        wanted = {frozenset(p) for p in self_pairs}
        links = model.cap_links
        self.pairs = np.array([(i, j) for i in range(len(links)) for j in range(i + 1, len(links))
                               if frozenset((links[i], links[j])) in wanted], dtype=np.int64).reshape(-1, 2)

    def clearances(self, q: np.ndarray, chunk: int = 4096) -> Clearances:
        q = np.atleast_2d(np.asarray(q, float))
        obs = np.full(len(q), np.inf)
        slf = np.full(len(q), np.inf)
        r = self.model.cap_radius
        for lo in range(0, len(q), chunk):
            a, b = self.model.world_segments(q[lo:lo + chunk])  # (m, K, 3)
            m, k = a.shape[:2]
            fa, fb = a.reshape(-1, 3), b.reshape(-1, 3)
            rr = np.broadcast_to(r, (m, k)).reshape(-1)
            for box in self.boxes:
                # cheap lower bound (segment to the box's circumsphere); exact where it is small
                d = point_segment_distance(box.center, fa, fb) - float(np.linalg.norm(box.half)) - rr
                near = d < self.exact_within_m
                d[near] = segment_box_signed(fa[near], fb[near], box) - rr[near]
                obs[lo:lo + m] = np.minimum(obs[lo:lo + m], d.reshape(m, k).min(axis=1))
            if len(self.pairs):
                i, j = self.pairs[:, 0], self.pairs[:, 1]
                d = segment_segment_distance(a[:, i].reshape(-1, 3), b[:, i].reshape(-1, 3),
                                             a[:, j].reshape(-1, 3), b[:, j].reshape(-1, 3)).reshape(m, -1) - r[i] - r[j]
                slf[lo:lo + m] = d.min(axis=1)
        return Clearances(q, obs, slf)

    def check_path(self, q_path: np.ndarray, max_step_rad: float) -> Clearances:
        return self.clearances(densify(q_path, max_step_rad))
