"""Seeded MotionBenchMaker-kind problems around the UR5 + Robotiq 2F-85 (issue 11 item 9).

Seven families — bookshelf_small, bookshelf_tall, bookshelf_thin, cage, box, table_pick,
table_under_pick — of shelves, cage bars, box walls and tables at randomised poses and sizes (sizes
of MotionBenchMaker's scenes: shelves 0.6-0.9 m wide, 0.2-0.4 m deep, 0.26-0.36 m cubbies; tables
0.75-1.05 m high). Start and goal come from IK of grasp-like TCP poses (the gripper into a cubby,
into the cage or the box, onto or under a table) and are kept only when the robot's meshes are free
at zero clearance under the independent checker (tests/oracle) and no shoulder-lift value between
them is blocked for every shoulder pan (:func:`blocking_lift`: such a problem has no solution). Problems are plain data: a MoveIt
PlanningScene mapping (YAML lists form) plus start/goal joint vectors, written by :func:`write_problem`.

The robot stands on a 0.9144 m pedestal (the URDF's offset joint): world = the URDF root
``offset_link``; ``base_link`` at z = 0.9144, yaw 1.57 rad. The scene's pedestal column reaches
the base (PEDESTAL_GAP_M = 0: base_link's mesh dips into it) and the scene's allowed-collision
matrix allows base_link and shoulder_link against it, as MotionBenchMaker's scenes do; armplan and
the checker both apply that matrix (planners without one get the scene less the pedestal, see
benches/realistic.py).
"""

from __future__ import annotations

import copy
import functools
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from oracle import default_checker  # noqa: E402  (the independent checker: tests/oracle)

FAMILIES = ("bookshelf_small", "bookshelf_tall", "bookshelf_thin", "cage", "box", "table_pick", "table_under_pick")
PEDESTAL_HEIGHT_M = 0.9144
#: flange (tool0) to the 2F-85's grasp point between the finger pads, along tool0's z
TCP_OFFSET_M = 0.165


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def quat_xyzw(rot: np.ndarray) -> list[float]:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    m = rot
    t = np.trace(m)
    if t > 0:
        s = 2 * np.sqrt(1 + t)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * np.sqrt(1 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    return [float(v) for v in q]


@dataclass
class Solid:
    """A primitive of a collision object, in the object's frame: box sides, or cylinder (height, radius)."""

    kind: str
    dims: list[float]
    xyz: list[float]
    yaw: float = 0.0


@dataclass
class SceneObject:
    id: str
    xyz: np.ndarray  # object frame in world
    yaw: float
    solids: list[Solid]

    def world_from_object(self) -> np.ndarray:
        t = np.eye(4)
        t[:3, :3] = rot_z(self.yaw)
        t[:3, 3] = self.xyz
        return t


def box(dims: Any, xyz: Any) -> Solid:
    return Solid("box", [float(v) for v in dims], [float(v) for v in xyz])


#: the pedestal column stops this far below the base: 0, it reaches the base, which rests on it; the
#: contact is allowed by the scene's allowed-collision matrix (:func:`moveit_scene`)
PEDESTAL_GAP_M = 0.0


def pedestal() -> SceneObject:
    h = PEDESTAL_HEIGHT_M - PEDESTAL_GAP_M
    return SceneObject("pedestal", np.zeros(3), 0.0, [box([0.4, 0.4, h], [0, 0, h / 2])])


def moveit_scene(name: str, objects: list[SceneObject], start_q: np.ndarray) -> dict[str, Any]:
    """A moveit_msgs/PlanningScene mapping in the YAML lists form (as shelf_example.scene.yaml)."""
    collision_objects = []
    for ob in objects:
        collision_objects.append({
            "id": ob.id,
            "header": {"frame_id": "world"},
            "pose": {"position": [float(v) for v in ob.xyz], "orientation": quat_xyzw(rot_z(ob.yaw))},
            "primitives": [{"type": s.kind, "dimensions": s.dims} for s in ob.solids],
            "primitive_poses": [{"position": s.xyz, "orientation": quat_xyzw(rot_z(s.yaw))} for s in ob.solids],
        })
    names = ["base_link", "shoulder_link", "pedestal"]
    return {
        "name": name,
        "robot_model_name": "ur5_robotiq85",
        "robot_state": {"joint_state": {"name": list(default_checker().model.joint_names),
                                        "position": [float(v) for v in start_q]}},
        # the base rests on the pedestal (contact, by design): MoveIt's way to say so
        "allowed_collision_matrix": {"entry_names": names,
                                     "entry_values": [[False, False, True], [False, False, True], [True, True, False]]},
        "fixed_frame_transforms": [{"child_frame_id": "world",
                                    "transform": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}],
        "world": {"collision_objects": collision_objects},
    }


@dataclass
class Problem:
    name: str
    family: str
    seed: int
    objects: list[SceneObject]
    start_q: np.ndarray
    goal_q: np.ndarray
    world_from_tcp_start: np.ndarray
    world_from_tcp_goal: np.ndarray

    def scene_spec(self) -> dict[str, Any]:
        return moveit_scene(self.name, self.objects, self.start_q)


def tcp_pose(position: Any, approach: Any, yaw_about_approach: float = 0.0) -> np.ndarray:
    """``world_from_tcp`` whose z (the gripper's approach axis) is ``approach``; fingers open across x."""
    z = np.asarray(approach, float)
    z = z / np.linalg.norm(z)
    helper = np.array([0, 0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    r = np.column_stack([x, y, z]) @ rot_z(yaw_about_approach)
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = position
    return t


# ------------------------------------------------------------------------------- families
# Each returns (objects without the pedestal, start TCP candidates, goal TCP candidates).


def _facing(rng: np.random.Generator, dist_lo: float, dist_hi: float) -> tuple[float, np.ndarray, float]:
    """An azimuth around the robot, the point at distance d there (z = 0), and the yaw of a frame whose
    -y axis points back at the robot (objects' fronts face the robot)."""
    az = float(rng.uniform(-np.pi, np.pi))
    d = float(rng.uniform(dist_lo, dist_hi))
    return az, np.array([d * np.cos(az), d * np.sin(az), 0.0]), az - np.pi / 2


def _to_world(ob: SceneObject, local: Any) -> np.ndarray:
    return (ob.world_from_object() @ np.append(np.asarray(local, float), 1.0))[:3]


def bookshelf(rng: np.random.Generator, kind: str) -> tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]:
    width = rng.uniform(*{"small": (0.7, 0.9), "tall": (0.6, 0.8), "thin": (0.6, 0.8)}[kind])
    depth = rng.uniform(*{"small": (0.3, 0.4), "tall": (0.3, 0.4), "thin": (0.2, 0.26)}[kind])
    board = {"small": 0.02, "tall": 0.02, "thin": 0.01}[kind]
    spacing = rng.uniform(*{"small": (0.3, 0.36), "tall": (0.28, 0.34), "thin": (0.26, 0.3)}[kind])
    bottom = rng.uniform(*{"small": (0.55, 0.75), "tall": (0.15, 0.3), "thin": (0.5, 0.7)}[kind])
    n_cubbies = {"small": 3, "tall": 6, "thin": 4}[kind]
    az, front, yaw = _facing(rng, 0.55 + depth / 2, 0.8 + depth / 2)
    top = bottom + n_cubbies * spacing
    solids = [box([width, depth, board], [0, 0, bottom + k * spacing]) for k in range(n_cubbies + 1)]
    solids += [box([board, depth, top], [sx * (width - board) / 2, 0, top / 2]) for sx in (-1, 1)]
    solids.append(box([width, board, top], [0, depth / 2 - board / 2, top / 2]))  # back
    shelf = SceneObject("bookshelf", front, yaw, solids)
    inward = _to_world(shelf, [0, 1, 0]) - _to_world(shelf, [0, 0, 0])
    cubbies = [bottom + (k + 0.5) * spacing for k in range(n_cubbies)]
    reach = [c for c in cubbies if 0.55 < c < 1.55]

    def grasp() -> np.ndarray:
        z = float(rng.choice(reach)) + rng.uniform(-0.03, 0.03)
        x = rng.uniform(-(width / 2 - 0.12), width / 2 - 0.12)
        p = _to_world(shelf, [x, rng.uniform(-0.05, 0.05) * depth, z])
        return tcp_pose(p, inward, rng.choice([0.0, np.pi / 2]))

    return [shelf], [grasp() for _ in range(8)], [grasp() for _ in range(8)]


def cage(rng: np.random.Generator) -> tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]:
    table_h = rng.uniform(0.75, 0.9)
    w, d, h = rng.uniform(0.5, 0.62), rng.uniform(0.5, 0.62), rng.uniform(0.45, 0.55)
    bar = 0.03
    az, front, yaw = _facing(rng, 0.6 + d / 2, 0.75 + d / 2)
    solids = [box([w + 0.3, d + 0.3, 0.04], [0, 0, table_h - 0.02])]  # table top
    z0 = table_h
    for sx in (-1, 1):
        for sy in (-1, 1):
            solids.append(box([bar, bar, h], [sx * w / 2, sy * d / 2, z0 + h / 2]))  # posts
    mid = z0 + rng.uniform(0.18, 0.24)
    for z in (mid, z0 + h):
        for sy in (-1, 1):
            solids.append(box([w, bar, bar], [0, sy * d / 2, z]))  # front/back rails
        for sx in (-1, 1):
            solids.append(box([bar, d, bar], [sx * w / 2, 0, z]))  # side rails
    solids.append(box([bar, d, bar], [0, 0, z0 + h]))  # a roof bar
    ob = SceneObject("cage", front, yaw, solids)
    inward = _to_world(ob, [0, 1, 0]) - _to_world(ob, [0, 0, 0])
    upper = (mid + z0 + h) / 2

    def inside() -> np.ndarray:
        p = _to_world(ob, [rng.uniform(-0.08, 0.08), rng.uniform(-0.1, 0.05), upper + rng.uniform(-0.03, 0.03)])
        return tcp_pose(p, inward, 0.0)

    def outside() -> np.ndarray:  # pre-grasp in front of the cage, or above it
        if rng.random() < 0.5:
            p = _to_world(ob, [rng.uniform(-0.15, 0.15), -d / 2 - rng.uniform(0.2, 0.3), upper])
            return tcp_pose(p, inward, 0.0)
        p = _to_world(ob, [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), z0 + h + rng.uniform(0.25, 0.35)])
        return tcp_pose(p, [0, 0, -1], rng.uniform(-np.pi, np.pi))

    return [ob], [outside() for _ in range(8)], [inside() for _ in range(8)]


def open_box(rng: np.random.Generator) -> tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]:
    table_h = rng.uniform(0.7, 0.85)
    w, d, h, wall = rng.uniform(0.35, 0.5), rng.uniform(0.35, 0.5), rng.uniform(0.2, 0.3), 0.02
    az, front, yaw = _facing(rng, 0.45 + d / 2, 0.6 + d / 2)
    solids = [box([w + 0.4, d + 0.4, 0.04], [0, 0, table_h - 0.02]), box([w, d, wall], [0, 0, table_h + wall / 2])]
    for sx in (-1, 1):
        solids.append(box([wall, d, h], [sx * (w - wall) / 2, 0, table_h + h / 2]))
    for sy in (-1, 1):
        solids.append(box([w, wall, h], [0, sy * (d - wall) / 2, table_h + h / 2]))
    ob = SceneObject("box", front, yaw, solids)

    def inside() -> np.ndarray:
        p = _to_world(ob, [rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), table_h + wall + rng.uniform(0.04, 0.08)])
        return tcp_pose(p, [0, 0, -1], rng.uniform(-np.pi, np.pi))

    def beside() -> np.ndarray:
        side = rng.choice([-1, 1])
        p = _to_world(ob, [side * (w / 2 + 0.15), rng.uniform(-0.1, 0.1), table_h + rng.uniform(0.06, 0.12)])
        return tcp_pose(p, [0, 0, -1], rng.uniform(-np.pi, np.pi))

    return [ob], [beside() for _ in range(8)], [inside() for _ in range(8)]


def table_pick(rng: np.random.Generator) -> tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]:
    table_h = rng.uniform(0.75, 0.9)
    w, d, top = rng.uniform(0.9, 1.2), rng.uniform(0.6, 0.8), 0.04
    az, front, yaw = _facing(rng, 0.45 + d / 2, 0.55 + d / 2)
    solids = [box([w, d, top], [0, 0, table_h - top / 2])]
    for sx in (-1, 1):
        for sy in (-1, 1):
            solids.append(box([0.05, 0.05, table_h - top], [sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), (table_h - top) / 2]))
    cans = []
    for _ in range(int(rng.integers(3, 6))):
        hgt, r = rng.uniform(0.1, 0.2), rng.uniform(0.025, 0.04)
        cans.append((rng.uniform(-w / 2 + 0.1, w / 2 - 0.1), rng.uniform(-d / 2 + 0.1, d / 2 - 0.1), hgt, r))
        solids.append(Solid("cylinder", [hgt, r], [cans[-1][0], cans[-1][1], table_h + hgt / 2]))
    ob = SceneObject("table", front, yaw, solids)
    inward = _to_world(ob, [0, 1, 0]) - _to_world(ob, [0, 0, 0])

    def grasp() -> np.ndarray:  # pre-grasp of a can from the robot's side, fingertips 4 cm short of it
        x, y, hgt, r = cans[int(rng.integers(len(cans)))]
        p = _to_world(ob, [x, y, table_h + hgt / 2])
        # the last approach (fingers around the can) is a straight move, not a planning problem
        standoff = r + (0.194 - TCP_OFFSET_M) + 0.04
        return tcp_pose(p - inward / np.linalg.norm(inward) * standoff, inward, 0.0)

    def above() -> np.ndarray:
        p = _to_world(ob, [rng.uniform(-w / 3, w / 3), rng.uniform(-d / 3, d / 3), table_h + rng.uniform(0.3, 0.4)])
        return tcp_pose(p, [0, 0, -1], rng.uniform(-np.pi, np.pi))

    return [ob], [above() for _ in range(8)], [grasp() for _ in range(8)]


def table_under_pick(rng: np.random.Generator) -> tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]:
    table_h = rng.uniform(0.95, 1.05)
    w, d, top = rng.uniform(0.9, 1.2), rng.uniform(0.6, 0.8), 0.04
    az, front, yaw = _facing(rng, 0.45 + d / 2, 0.55 + d / 2)
    shelf_h = rng.uniform(0.35, 0.45)  # a low board under the table top holding the objects
    solids = [box([w, d, top], [0, 0, table_h - top / 2]), box([w - 0.1, d - 0.1, 0.02], [0, 0, shelf_h - 0.01])]
    for sx in (-1, 1):
        for sy in (-1, 1):
            solids.append(box([0.05, 0.05, table_h - top], [sx * (w / 2 - 0.05), sy * (d / 2 - 0.05), (table_h - top) / 2]))
    ob = SceneObject("table", front, yaw, solids)
    inward = _to_world(ob, [0, 1, 0]) - _to_world(ob, [0, 0, 0])

    def under() -> np.ndarray:
        p = _to_world(ob, [rng.uniform(-w / 4, w / 4), rng.uniform(-d / 2 + 0.1, -0.05), rng.uniform(shelf_h + 0.15, table_h - 0.2)])
        return tcp_pose(p, inward, rng.choice([0.0, np.pi / 2]))

    def above() -> np.ndarray:
        p = _to_world(ob, [rng.uniform(-w / 3, w / 3), rng.uniform(-d / 3, d / 3), table_h + rng.uniform(0.15, 0.3)])
        return tcp_pose(p, [0, 0, -1], rng.uniform(-np.pi, np.pi))

    return [ob], [above() for _ in range(8)], [under() for _ in range(8)]


GENERATORS: dict[str, Callable[[np.random.Generator], tuple[list[SceneObject], list[np.ndarray], list[np.ndarray]]]] = {
    "bookshelf_small": lambda r: bookshelf(r, "small"),
    "bookshelf_tall": lambda r: bookshelf(r, "tall"),
    "bookshelf_thin": lambda r: bookshelf(r, "thin"),
    "cage": cage,
    "box": open_box,
    "table_pick": table_pick,
    "table_under_pick": table_under_pick,
}


# ------------------------------------------------------------------------------- IK + validity


def _ik_robot() -> Any:
    """armplan's closed-form UR5 IK (tool0) placed on the pedestal: used only to *propose* joint vectors;
    whether they are free is decided by the independent checker alone."""
    import armplan as ap

    links = default_checker().model.link_poses(np.zeros((1, 6)))
    return ap.robots.ur5(joint_limited=True, world_from_base=links["base_link"][0])


def free_ik(robot: Any, world_from_tcp: np.ndarray, scene: dict[str, Any], q_near: np.ndarray | None) -> np.ndarray | None:
    """The IK branch nearest ``q_near`` whose state is free for the meshes at zero clearance (or None)."""
    flange_from_tcp = np.eye(4)
    flange_from_tcp[2, 3] = TCP_OFFSET_M
    world_from_flange = world_from_tcp @ np.linalg.inv(flange_from_tcp)
    branches = np.asarray(robot.ik_branches(world_from_flange, q_near), float).reshape(-1, 6)
    checker = default_checker()
    for q in branches:
        if np.all(np.abs(q) <= np.pi) and checker.check_state(q, scene).ok:
            return q
    return None


#: shoulder-lift slices tested between start and goal, this far apart (rad), and shoulder-pan samples per slice
LIFT_SLICE_STEP_RAD = 0.1
PAN_SAMPLES = 360


@functools.lru_cache(maxsize=1)
def _lift_pan_checker() -> Any:
    """The independent checker reduced to the bodies that only shoulder pan and lift move."""
    checker = copy.copy(default_checker())
    checker.bodies = [b for b in checker.bodies if b.on_link in ("shoulder_link", "upper_arm_link")]
    checker.self_pairs = []  # shoulder and upper arm are adjacent: the SRDF disables their pair
    return checker


def blocking_lift(start_q: np.ndarray, goal_q: np.ndarray, scene: dict[str, Any]) -> float | None:
    """A shoulder-lift value strictly between start's and goal's at which the shoulder and the upper arm
    touch the scene for every sampled shoulder pan in its limits, or None.

    Those two bodies move with pan and lift alone, and the lift joint cannot wrap (limits ±π), so every
    joint path from start to goal crosses that value in contact: the problem has no solution. (The
    pedestal column does this: with the upper arm pointing down, every pan puts it into the column,
    so a start with the arm folded back over the pedestal, lift ≈ 2.9 rad, is cut off from a goal in
    front.) Pan is sampled at 1°, so a free pan window narrower than that would be missed.
    """
    checker = _lift_pan_checker()
    pan_lo, pan_hi = checker.joint_limits[0]
    pans = np.concatenate([[start_q[0], goal_q[0]], np.linspace(pan_lo, pan_hi, PAN_SAMPLES)])
    lo, hi = sorted((float(start_q[1]), float(goal_q[1])))
    for lift in np.arange(lo + LIFT_SLICE_STEP_RAD, hi, LIFT_SLICE_STEP_RAD):
        if not any(checker.check_state([pan, lift, 0.0, 0.0, 0.0, 0.0], scene).ok for pan in pans):
            return float(lift)
    return None


def generate(family: str, index: int, seed: int, max_tries: int = 200) -> Problem:
    """Problem ``index`` of ``family``: deterministic in (family, index, seed)."""
    robot = _ik_robot()
    family_id = FAMILIES.index(family)
    for attempt in range(max_tries):
        rng = np.random.default_rng([seed, family_id, index, attempt])
        objects, starts, goals = GENERATORS[family](rng)
        objects = [pedestal()] + objects
        name = f"{family}_{index:03d}"
        scene = moveit_scene(name, objects, np.zeros(6))
        start_q = None
        for pose_s in starts:
            start_q = free_ik(robot, pose_s, scene, None)
            if start_q is not None:
                break
        if start_q is None:
            continue
        for pose_g in goals:
            goal_q = free_ik(robot, pose_g, scene, start_q)
            if (goal_q is not None and np.max(np.abs(goal_q - start_q)) > 0.2
                    and blocking_lift(start_q, goal_q, scene) is None):
                return Problem(name, family, seed, objects, start_q, goal_q, pose_s, pose_g)
    raise RuntimeError(f"{family} #{index}: no free start/goal after {max_tries} scenes")


def write_problem(problem: Problem, directory: Path) -> tuple[Path, Path]:
    """``<name>.scene.yaml`` (MoveIt PlanningScene) and ``<name>.json`` (start/goal) in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    scene_path = directory / f"{problem.name}.scene.yaml"
    scene_path.write_text(yaml.safe_dump(problem.scene_spec(), sort_keys=False, default_flow_style=None), encoding="utf-8")
    meta = {
        "name": problem.name,
        "family": problem.family,
        "seed": problem.seed,
        "robot": "shared/robots/ur5_robotiq/ur5_robotiq.urdf (root offset_link = world)",
        "scene": scene_path.name,
        "joint_names": list(default_checker().model.joint_names),
        "start_q": [float(v) for v in problem.start_q],
        "goal_q": [float(v) for v in problem.goal_q],
        "tcp_offset_m": TCP_OFFSET_M,
        "world_from_tcp_start": problem.world_from_tcp_start.tolist(),
        "world_from_tcp_goal": problem.world_from_tcp_goal.tolist(),
    }
    json_path = directory / f"{problem.name}.json"
    json_path.write_text(json.dumps(meta, indent=1), encoding="utf-8")
    return scene_path, json_path
