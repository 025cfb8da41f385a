"""Robots read with their own collision geometry: the UR5 + Robotiq loads from its URDF alone,
the SRDF decides which pairs are checked, the gripper's contact with a box is found on the
meshes, the tool centre point moves FK/IK, and bad robot files give typed errors."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import armplan as ap
from armplan.robots import data_path

URDF = data_path("ur5_robotiq/ur5_robotiq.urdf")
Q = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])
GRIPPER = [
    "fts_robotside",
    "robotiq_85_base_link",
    "robotiq_85_left_knuckle_link",
    "robotiq_85_right_finger_tip_link",
]


@pytest.fixture(scope="module")
def robot() -> ap.Robot:
    return ap.Robot.from_urdf(URDF)


def test_loads_from_the_urdf_alone_with_its_gripper(robot: ap.Robot) -> None:
    assert robot.collision_model == "mesh"
    assert robot.link_names[0] == "base_link" and robot.link_names[-1] == "tool0"
    for g in GRIPPER:
        assert g in robot.collision_link_names
    # The pedestal offset_link (0.9144 m) is folded into the base pose.
    assert robot.world_from_base[2, 3] == pytest.approx(0.9144)
    assert robot.acm_source is not None and robot.acm_source.startswith("srdf:")
    # One conservative capsule per collision link, for capsule-based checks.
    assert len(robot.capsules) == len(robot.collision_link_names)
    assert ap.robots.ur5_robotiq().collision_link_names == robot.collision_link_names


def test_srdf_disabled_pairs_are_not_checked(robot: ap.Robot) -> None:
    srdf = ET.parse(URDF.with_suffix(".srdf")).getroot()
    disabled = {frozenset((e.get("link1"), e.get("link2"))) for e in srdf.iter("disable_collisions")}
    checked = {frozenset(p) for p in robot.collision_pairs}
    assert disabled and not (disabled & checked)
    # Everything else between moving bodies is checked: the gripper against the upper arm.
    assert frozenset(("robotiq_85_left_finger_tip_link", "upper_arm_link")) in checked
    reasons = {frozenset(p[:2]): p[2] for p in robot.allowed_collision_pairs}
    assert reasons[frozenset(("base_link", "shoulder_link"))].startswith("SRDF")


def test_gripper_inside_a_box_is_a_contact_and_a_far_box_is_not(robot: ap.Robot) -> None:
    world_from_tool0 = robot.fk(Q)
    # 10 cm out of the flange along its z: inside the gripper body.
    inside = world_from_tool0 @ np.array([0.0, 0.0, 0.10, 1.0])
    scene = ap.Scene([ap.Box(center=inside[:3], size=(0.03, 0.03, 0.03))])
    rows = robot.clearance(Q, scene, max_distance_m=0.0)
    assert rows and rows[0]["distance_m"] < 0.0
    assert rows[0]["other_kind"] == "obstacle" and rows[0]["link"].startswith(("robotiq", "fts"))
    far = ap.Scene([ap.Box(center=inside[:3] + np.array([0.0, 0.0, 0.6]), size=(0.03, 0.03, 0.03))])
    rows = robot.clearance(Q, far, max_distance_m=1.0)
    obstacle_rows = [r for r in rows if r["other_kind"] == "obstacle"]
    assert obstacle_rows and all(r["distance_m"] > 0.0 for r in obstacle_rows)
    nearest = obstacle_rows[0]
    gap = np.linalg.norm(nearest["point_on_link"] - nearest["point_on_other"])
    assert gap == pytest.approx(nearest["distance_m"], abs=1e-9)


def test_clearance_witnesses_lie_on_the_hulls_at_coals_distance(robot: ap.Robot) -> None:
    """The nearest pair per link that ``Robot.clearance`` returns is the one the posture field
    pushes on (issue 11 item 4): its link witness lies on the surface of one of the link's convex
    hulls (the hull of the oracle's own mesh vertices, by scipy), the other on the box, and the
    distance is coal's between those hulls and the box (tests/oracle's parsing and FK)."""
    import coal
    from oracle import default_checker
    from scipy.spatial import ConvexHull

    checker = default_checker()
    geometries = checker.model.geometries
    hulls = {i: ConvexHull(g.vertices) for i, g in enumerate(geometries) if g.kind == "mesh"}
    lo, hi = checker.joint_limits[:, 0].clip(-3.0), checker.joint_limits[:, 1].clip(None, 3.0)
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(40):
        q = rng.uniform(lo, hi)
        poses = checker.body_poses(q[None])[:, 0]  # (B, 4, 4) world_from_geometry
        near = poses[rng.choice(sorted(hulls)), :3, 3]
        half = rng.uniform(0.03, 0.1, 3)
        center = near + rng.normal(size=3) / np.sqrt(3) * rng.uniform(0.08, 0.25)
        scene = ap.Scene([ap.Box(center=center, size=2 * half)])
        box, box_pose = coal.Box(*(2 * half)), coal.Transform3s(np.eye(3), center)
        for row in robot.clearance(q, scene, max_distance_m=0.1):
            if row["other_kind"] != "obstacle" or row["distance_m"] <= 1e-4:
                continue
            mine = [i for i, g in enumerate(geometries) if g.link == row["link"]]
            if not mine or any(i not in hulls for i in mine):
                continue  # primitives: no mesh hull to judge the witness by
            dist = {i: coal.distance(checker.bodies[i].hull, coal.Transform3s(poses[i, :3, :3], poses[i, :3, 3]),
                                     box, box_pose, coal.DistanceRequest(), coal.DistanceResult()) for i in mine}
            assert row["distance_m"] == pytest.approx(min(dist.values()), abs=1e-5), row
            pa, pb = np.asarray(row["point_on_link"]), np.asarray(row["point_on_other"])
            assert np.linalg.norm(pa - pb) == pytest.approx(row["distance_m"], abs=1e-9)
            # On a hull's surface: the largest facet-plane residual of the point is zero (< 0 inside).
            residual = []
            for i in mine:
                local = np.linalg.inv(poses[i]) @ np.append(pa, 1.0)
                eq = hulls[i].equations
                residual.append(float(np.max(eq[:, :3] @ local[:3] + eq[:, 3])))
            assert min(abs(r) for r in residual) < 1e-6 and max(residual) < 1e-6, (row["link"], residual)
            assert np.max(np.abs(pb - center) - half) == pytest.approx(0.0, abs=1e-6)
            checked += 1
    assert checked >= 20, checked


def test_tcp_moves_fk_and_ik_to_the_tool_point() -> None:
    flange_from_tcp = np.eye(4)
    flange_from_tcp[2, 3] = 0.15
    with_tcp = ap.Robot.from_urdf(URDF, tcp=flange_from_tcp)
    plain = ap.Robot.from_urdf(URDF)
    np.testing.assert_allclose(with_tcp.fk(Q), plain.fk(Q) @ flange_from_tcp, atol=1e-12)
    sols = with_tcp.ik(with_tcp.fk(Q), q_near=Q)
    np.testing.assert_allclose(with_tcp.fk(sols[0]), with_tcp.fk(Q), atol=1e-9)


def test_capsule_builtins_keep_working_and_list_their_pairs() -> None:
    ur5 = ap.robots.ur5()
    assert ur5.collision_model == "capsules"
    assert ur5.collision_pairs and ur5.acm_source is None


def test_computed_matrix_when_there_is_no_srdf() -> None:
    r = ap.Robot.from_urdf(URDF, srdf=False, acm_samples=200)
    assert r.acm_source is not None and r.acm_source.startswith("sampled:200:")
    reasons = {frozenset(p[:2]): p[2] for p in r.allowed_collision_pairs}
    assert reasons[frozenset(("base_link", "shoulder_link"))] == "Adjacent"
    assert frozenset(("forearm_link", "robotiq_85_base_link")) not in reasons


# --- bad robot files ---------------------------------------------------------------------


@pytest.fixture()
def robot_dir(tmp_path: Path) -> Path:
    """A writable copy of the shipped description."""
    dst = tmp_path / "ur5_robotiq"
    shutil.copytree(URDF.parent, dst)
    for p in dst.rglob("*"):
        p.chmod(0o644 if p.is_file() else 0o755)
    return dst


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_missing_mesh_names_the_file_and_link(robot_dir: Path) -> None:
    (robot_dir / "meshes/ur5/collision/forearm.stl").unlink()
    with pytest.raises(ap.RobotModelError, match=r"forearm_link.*forearm\.stl"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_truncated_stl_is_a_typed_error(robot_dir: Path) -> None:
    mesh = robot_dir / "meshes/ur5/collision/wrist1.stl"
    data = mesh.read_bytes()
    mesh.write_bytes(data[: len(data) // 3])
    with pytest.raises(ap.RobotModelError, match=r"wrist1\.stl.*wrist_1_link.*truncated"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_flat_mesh_is_a_typed_error(robot_dir: Path) -> None:
    flat = "solid f\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid f\n"
    (robot_dir / "meshes/ur5/collision/wrist2.stl").write_text(flat, encoding="ascii")
    with pytest.raises(ap.RobotModelError, match=r"wrist2\.stl.*wrist_2_link.*degenerate"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_malformed_ascii_stl_is_a_typed_error(robot_dir: Path) -> None:
    (robot_dir / "meshes/ur5/collision/wrist2.stl").write_text("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
                                                                 encoding="ascii")
    with pytest.raises(ap.RobotModelError, match=r"wrist2\.stl.*wrist_2_link.*malformed STL"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_non_finite_vertex_is_a_typed_error(robot_dir: Path) -> None:
    tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
    (robot_dir / "meshes/ur5/collision/wrist2.obj").write_text(tet, encoding="ascii")
    _edit(robot_dir / "ur5_robotiq.urdf", "collision/wrist2.stl", "collision/wrist2.obj")
    with pytest.raises(ap.RobotModelError, match=r"wrist2\.obj.*wrist_2_link.*not finite"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_obj_face_naming_a_missing_vertex_is_a_typed_error(robot_dir: Path) -> None:
    (robot_dir / "meshes/ur5/collision/wrist2.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", encoding="ascii")
    _edit(robot_dir / "ur5_robotiq.urdf", "collision/wrist2.stl", "collision/wrist2.obj")
    with pytest.raises(ap.RobotModelError, match=r"wrist2\.obj.*wrist_2_link"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_unsupported_mesh_format_is_a_typed_error(robot_dir: Path) -> None:
    shutil.copy(robot_dir / "meshes/ur5/collision/wrist2.stl", robot_dir / "meshes/ur5/collision/wrist2.dae")
    _edit(robot_dir / "ur5_robotiq.urdf", "collision/wrist2.stl", "collision/wrist2.dae")
    with pytest.raises(ap.RobotModelError, match=r"wrist2\.dae.*wrist_2_link.*unsupported mesh format"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_non_manifold_mesh_loads_to_a_hull_of_all_its_vertices(robot_dir: Path) -> None:
    """Two tetrahedra sharing one vertex (a non-manifold "bow tie"): a convex hull needs only the
    vertices, so it loads (as MoveIt does), and the link is the hull of both."""
    bow = ("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nv -0.05 0 0\nv 0 -0.05 0\nv 0 0 -0.05\n"
           "f 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\nf 1 5 6\nf 1 5 7\nf 1 6 7\nf 5 6 7\n")
    (robot_dir / "meshes/ur5/collision/wrist2.obj").write_text(bow, encoding="ascii")
    _edit(robot_dir / "ur5_robotiq.urdf", "collision/wrist2.stl", "collision/wrist2.obj")
    r = ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")
    (cap,) = [c for c in r.capsules if c.link == "wrist_2_link"]
    # The bounding capsule (fitted to the hull; mesh frame = link frame here) holds every vertex of both.
    a, b = np.array(cap.p0), np.array(cap.p1)
    for v in 0.05 * np.vstack([np.eye(3), -np.eye(3)]):
        t = np.clip(np.dot(v - a, b - a) / max(np.dot(b - a, b - a), 1e-300), 0.0, 1.0)
        assert np.linalg.norm(v - (a + t * (b - a))) <= cap.radius + 1e-9, v


def test_srdf_naming_an_unknown_link_is_a_typed_error(robot_dir: Path) -> None:
    _edit(robot_dir / "ur5_robotiq.srdf", 'link1="base_link"', 'link1="no_such_link"')
    with pytest.raises(ap.RobotModelError, match=r"ur5_robotiq\.srdf.*disable_collisions.*no_such_link"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_not_6r_is_a_typed_error_naming_the_joints(robot_dir: Path) -> None:
    _edit(robot_dir / "ur5_robotiq.urdf", 'name="wrist_3_joint" type="revolute"', 'name="wrist_3_joint" type="fixed"')
    with pytest.raises(ap.RobotModelError, match=r"no chain of 6 moving joints.*wrist_2_joint"):
        ap.Robot.from_urdf(robot_dir / "ur5_robotiq.urdf")


def test_mesh_model_needs_the_path_not_the_text() -> None:
    with pytest.raises(ap.InvalidInputError, match="file path"):
        ap.Robot.from_urdf(URDF.read_text(encoding="utf-8"), collision="mesh")
    with pytest.raises(ap.InvalidInputError, match="collision"):
        ap.Robot.from_urdf(URDF, collision="voxels")


def test_package_dirs_resolve_package_urls(robot_dir: Path, tmp_path: Path) -> None:
    urdf = robot_dir / "ur5_robotiq.urdf"
    urdf.write_text(urdf.read_text(encoding="utf-8").replace('"meshes/', '"package://meshes/'), encoding="utf-8")
    moved = tmp_path / "elsewhere"
    shutil.move(str(robot_dir / "meshes"), str(moved))
    with pytest.raises(ap.RobotModelError, match="'meshes' is not in package_dirs"):
        ap.Robot.from_urdf(urdf)
    r = ap.Robot.from_urdf(urdf, package_dirs={"meshes": moved})
    assert "robotiq_85_base_link" in r.collision_link_names


def test_self_collision_of_a_mesh_robot_agrees_with_an_independent_mesh_checker(robot: ap.Robot) -> None:
    """Every non-allowed pair is checked (the forearm against wrist 2 too, which the old
    "3 frames apart" rule never checked), exactly on the hulls where the bounding capsules
    overlap: never free where the meshes touch. Hulls are conservative for concave links:
    of uniformly random states the meshes clear by > 1 cm, 122 of 173 (70%) are free for the
    hulls (the rest: upper arm vs base, wrist 1 vs forearm hulls overlapping by 2-9 mm);
    every one of 42 grasp-like start/goal states of the realistic benchmark is."""
    from oracle import default_checker

    checker = default_checker()
    rng = np.random.default_rng(11)
    lim = robot.joint_limits
    qs = rng.uniform(np.maximum(lim[:, 0], -np.pi), np.minimum(lim[:, 1], np.pi), (300, 6))
    qs = np.vstack([qs, [[0.0, -1.57, 3.1, 0.0, 0.0, 0.0]]])  # elbow folded onto the upper arm
    empty = ap.Scene([])
    agree_free = free = 0
    for q in qs:
        ours, _, _ = ap.planning.planner.validate_q_path(robot, empty, q[None], clearance_m=0.0)
        theirs = checker.check_state(q, {"world": {"collision_objects": []}})
        if not theirs.ok:
            assert not ours, f"armplan calls a self-colliding state free: {q.tolist()} {theirs.first_collision}"
        elif theirs.min_distance_m > 0.01:
            free += 1
            agree_free += bool(ours)
    assert not ap.planning.planner.validate_q_path(robot, empty, qs[-1][None], clearance_m=0.0)[0]
    assert free > 50 and agree_free >= 0.6 * free, (agree_free, free)


def test_collision_meshes_are_what_the_independent_checker_places_and_contain_its_meshes(robot: ap.Robot) -> None:
    """What the PNG and HTML views draw (``collision_meshes`` at ``collision_poses``) sits where the
    oracle (its own URDF FK and STL reader, no armplan code) puts each link, and each drawn hull
    contains the link's collision meshes as the oracle reads them."""
    from scipy.spatial import ConvexHull

    from oracle.checker import MeshChecker, robot_dir

    oracle = MeshChecker(robot_dir() / "ur5_robotiq.urdf", robot_dir() / "ur5_robotiq.srdf")
    meshes = robot.collision_meshes
    assert [n for n, _, _ in meshes] == robot.collision_link_names
    rng = np.random.default_rng(5)
    for q in [Q, *rng.uniform(-3.0, 3.0, (2, 6))]:
        poses = robot.collision_poses(q)
        links = oracle.model.link_poses(q[None, :])
        for (name, verts, tris), pose in zip(meshes, poses):
            np.testing.assert_allclose(pose, links[name][0], atol=1e-9, err_msg=name)
            assert tris.min() >= 0 and tris.max() < len(verts)
        world = {n: v @ t[:3, :3].T + t[:3, 3] for (n, v, _), t in zip(meshes, poses)}
        for g in oracle.model.geometries:
            if g.kind != "mesh":
                continue
            place = links[g.link][0] @ g.link_from_geometry
            pts = g.vertices @ place[:3, :3].T + place[:3, 3]
            pts = pts[ConvexHull(pts).vertices]  # the mesh is inside our hull iff its hull's vertices are
            hull = ConvexHull(world[g.link])
            outside = (pts @ hull.equations[:, :3].T + hull.equations[:, 3]).max()
            assert outside < 1e-6, (g.link, outside)


def test_capsule_robots_draw_their_capsules() -> None:
    robot = ap.robots.aubo_i10()
    meshes = robot.collision_meshes
    assert len(meshes) == len(robot.link_capsules(np.zeros(6)))
    q = np.array([0.3, -0.5, 1.0, 0.2, -0.7, 0.4])
    caps = robot.link_capsules(q)
    radii = np.asarray(robot.capsule_radii)
    for (_, verts, _), pose, (p0, p1), r in zip(meshes, robot.collision_poses(q), caps, radii):
        world = verts @ pose[:3, :3].T + pose[:3, 3]
        # Every drawn vertex is on the capsule's surface: its distance to the axis is the radius.
        d = p1 - p0
        s = np.clip(((world - p0) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
        dist = np.linalg.norm(world - (p0 + s[:, None] * d), axis=1)
        np.testing.assert_allclose(dist, r, atol=1e-9)
