"""The independent checker (tests/oracle) against cases whose answer is known without it."""

from __future__ import annotations

import numpy as np
import pytest

from oracle import default_checker
from oracle.urdf import axis_rotations

HOME = np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0])


def scene(*objects: dict) -> dict:
    return {"world": {"collision_objects": list(objects)}}


def box_object(oid: str, center, size, quat=(0, 0, 0, 1)) -> dict:
    return {"id": oid, "header": {"frame_id": "world"},
            "primitives": [{"type": "box", "dimensions": list(size)}],
            "primitive_poses": [{"position": list(center), "orientation": list(quat)}]}


def sphere_object(oid: str, center, radius: float) -> dict:
    return {"id": oid, "primitives": [{"type": "sphere", "dimensions": [radius]}],
            "primitive_poses": [{"position": list(center), "orientation": [0, 0, 0, 1]}]}


def link_pose(link: str, q=HOME) -> np.ndarray:
    return default_checker().model.link_poses(np.asarray(q, float)[None])[link][0]


def test_fk_matches_an_independent_chain_product():
    """tool0 by hand: the UR5's published joint origins multiplied out for one q."""
    q = np.array([0.3, -1.1, 0.9, -0.7, 1.2, 0.4])
    t = link_pose("tool0", q)
    # the same chain from the URDF numbers, composed here step by step
    def tr(x, y, z):
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return m

    def ry(a):
        return axis_rotations(np.array([0, 1.0, 0]), np.array([a]))[0]

    def rz(a):
        return axis_rotations(np.array([0, 0, 1.0]), np.array([a]))[0]

    def rx(a):
        return axis_rotations(np.array([1.0, 0, 0]), np.array([a]))[0]

    chain = (tr(0, 0, 0.9144) @ rz(1.57) @ tr(0, 0, 0.089159) @ rz(q[0]) @ tr(0, 0.13585, 0) @ ry(1.570796325)
             @ ry(q[1]) @ tr(0, -0.1197, 0.425) @ ry(q[2]) @ tr(0, 0, 0.39225) @ ry(1.570796325) @ ry(q[3])
             @ tr(0, 0.093, 0) @ rz(q[4]) @ tr(0, 0, 0.09465) @ ry(q[5]) @ tr(0, 0.0823, 0) @ rx(-1.570796325))
    np.testing.assert_allclose(t, chain, atol=1e-12)


def test_free_state_passes_and_reports_a_positive_distance():
    rep = default_checker().check_state(HOME, scene(box_object("far", [2.0, 2.0, 0.5], [0.2, 0.2, 0.2])))
    assert rep.ok and rep.first_collision is None and rep.min_distance_m > 0


def test_arm_through_a_box_is_flagged_with_the_pair():
    elbow = link_pose("forearm_link")[:3, 3]
    rep = default_checker().check_state(HOME, scene(box_object("wall", elbow, [0.05, 0.05, 0.05])))
    assert not rep.ok and rep.first_collision is not None
    assert rep.first_collision.pair[1] == "wall" and rep.min_distance_m <= 0


def test_gripper_through_a_shelf_board_is_flagged():
    tip = link_pose("robotiq_85_left_finger_tip_link")[:3, 3]
    board = box_object("shelf", tip, [0.6, 0.6, 0.01], quat=(0.0, 0.0, 0.3826834, 0.9238795))
    rep = default_checker().check_state(HOME, scene(board))
    assert not rep.ok
    assert rep.first_collision is not None and rep.first_collision.pair[0].startswith("robotiq_85")


def test_allowed_collision_matrix_is_honoured():
    elbow = link_pose("forearm_link")[:3, 3]
    spec = scene(box_object("wall", elbow, [0.05, 0.05, 0.05]))
    links = sorted({b.name for b in default_checker().bodies})
    spec["allowed_collision_matrix"] = {"entry_names": links + ["wall"],
                                        "entry_values": [[n == "wall" or m == "wall" for m in links + ["wall"]]
                                                         for n in links + ["wall"]]}
    assert default_checker().check_state(HOME, spec).ok


def test_acm_entries_allow_only_their_pair_and_defaults_apply_as_moveit_does():
    elbow = link_pose("forearm_link")[:3, 3]
    spec = scene(box_object("wall", elbow, [0.05, 0.05, 0.05]))
    rep = default_checker().check_state(HOME, spec)
    touching = rep.first_collision.pair[0]
    # an entry for another link does not help; one for the link (or a default for the wall) does
    spec["allowed_collision_matrix"] = {"entry_names": ["base_link", "wall"], "entry_values": [[False, True], [True, False]]}
    assert not default_checker().check_state(HOME, spec).ok
    spec["allowed_collision_matrix"] = {"entry_names": [], "entry_values": [],
                                        "default_entry_names": ["wall"], "default_entry_values": [True]}
    assert default_checker().check_state(HOME, spec).ok
    # an explicit False entry wins over the default
    spec["allowed_collision_matrix"] = {"entry_names": [touching, "wall"], "entry_values": [[False, False], [False, False]],
                                        "default_entry_names": ["wall"], "default_entry_values": [True]}
    assert not default_checker().check_state(HOME, spec).ok


def test_acm_link_link_entries_add_to_the_srdf():
    q = np.array([0.0, -1.57, 3.1, 0.0, 0.0, 0.0])  # folded: links collide
    rep = default_checker().check_state(q, scene())
    a, b = rep.first_collision.pair
    spec = scene()
    spec["allowed_collision_matrix"] = {"entry_names": [a, b], "entry_values": [[False, True], [True, False]]}
    again = default_checker().check_state(q, spec)
    assert again.first_collision is None or set(again.first_collision.pair) != {a, b}


def test_self_collision_between_two_links_is_flagged():
    # elbow folded back onto the upper arm: the forearm runs into the upper arm / shoulder
    q = np.array([0.0, -1.57, 3.1, 0.0, 0.0, 0.0])
    rep = default_checker().check_state(q, scene())
    assert not rep.ok
    assert rep.first_collision is not None and "obstacle" not in rep.first_collision.pair
    names = {b.name for b in default_checker().bodies}
    assert set(rep.first_collision.pair) <= names


def test_srdf_pairs_are_not_checked_but_other_pairs_are():
    pairs = set(default_checker().self_pair_names)
    assert ("base_link", "shoulder_link") not in pairs and ("forearm_link", "upper_arm_link") not in pairs
    assert ("forearm_link", "wrist_2_link") in pairs  # not in the SRDF: checked, unlike "3 frames apart"


ONE_LINK_URDF = """<robot name="stick">
  <link name="root"/>
  <joint name="hinge" type="revolute">
    <parent link="root"/><child link="stick"/><axis xyz="0 1 0"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
  <link name="stick">
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.1 0.1 0.5"/></geometry></collision>
  </link>
</robot>"""


@pytest.mark.parametrize(("q", "expected_m"), [
    (0.0, 0.2), (np.pi / 2, 0.15), (-np.pi / 4, None),
    # +45 deg: the sphere centre is 0.3 cos45 - 0.25 sin45 from the box's axis, inside its 5 cm half-width
    (np.pi / 4, -(0.05 - (0.3 - 0.25) * np.sqrt(0.5)) - 0.05),
])
def test_distance_agrees_with_analytic_sphere_to_a_simple_link(tmp_path, q, expected_m):
    """A 0.1 x 0.1 x 0.5 m box link on a hinge about y, a 5 cm sphere at (0.3, 0, 0.25): upright the
    gap is 0.3 - 0.05 - 0.05; turned +90 deg the box lies along +x and the gap is 0.25 - 0.05 - 0.05;
    at -45 deg, the distance from the sphere centre to the rotated box minus the radius; at +45 deg
    the sphere's centre is inside the box: a penetration."""
    from oracle import MeshChecker

    urdf = tmp_path / "stick.urdf"
    urdf.write_text(ONE_LINK_URDF)
    checker = MeshChecker(urdf, exact_below_m=1.0)  # exact at any distance (default: below 1 cm)
    center = np.array([0.3, 0.0, 0.25])
    if expected_m is None:  # the sphere centre in the box frame, then point-to-box distance
        c, s = np.cos(q), np.sin(q)
        local = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]]) @ center - np.array([0, 0, 0.25])
        outside = np.maximum(np.abs(local) - np.array([0.05, 0.05, 0.25]), 0)
        expected_m = float(np.linalg.norm(outside)) - 0.05
    rep = checker.check_state([q], scene(sphere_object("ball", center, 0.05)))
    assert rep.ok == (expected_m > 0) and rep.min_distance_exact
    assert rep.min_distance_m == pytest.approx(expected_m, abs=1e-6)
    assert rep.closest_pair == ("stick", "ball")


def test_obstacle_clearance_is_judged_on_obstacle_pairs_only(tmp_path):
    """The one-link stick upright is 0.2 m from the ball (analytic, as above): a clearance below that
    passes, one above it fails with the obstacle pair named; and at HOME on the UR5 + Robotiq, whose
    neighbouring links sit millimetres apart, a clearance larger than any self distance but smaller
    than the obstacle distance still passes: self pairs are judged on contact only."""
    from oracle import MeshChecker

    urdf = tmp_path / "stick.urdf"
    urdf.write_text(ONE_LINK_URDF)
    checker = MeshChecker(urdf)
    spec = scene(sphere_object("ball", [0.3, 0.0, 0.25], 0.05))
    near = checker.check_state([0.0], spec, obstacle_clearance_m=0.19)
    assert near.ok and near.obstacle_min_distance_m >= 0.19  # a lower bound that far above the clearance
    far = checker.check_state([0.0], spec, obstacle_clearance_m=0.21)
    assert not far.ok and far.first_collision is None and far.obstacle_closest_pair == ("stick", "ball")
    assert far.obstacle_min_exact and far.obstacle_min_distance_m == pytest.approx(0.2, abs=1e-6)
    with pytest.raises(ValueError, match="obstacle_clearance_m"):
        checker.check_state([0.0], spec, obstacle_clearance_m=-0.01)

    ur5 = default_checker()
    away = scene(box_object("far", [2.0, 2.0, 0.5], [0.2, 0.2, 0.2]))
    rep = ur5.check_state(HOME, away)
    assert rep.min_distance_m < 0.05 < rep.obstacle_min_distance_m  # the overall minimum is a self pair
    assert ur5.check_state(HOME, away, obstacle_clearance_m=0.05).ok


def test_path_check_densifies_and_catches_a_collision_between_waypoints():
    """Both waypoints free, the straight joint motion between them sweeps the arm through a post."""
    q0 = HOME.copy()
    q1 = HOME.copy()
    q0[0], q1[0] = -1.0, 1.0
    mid = link_pose("forearm_link") @ np.array([0, 0, 0.2, 1.0])  # mid-forearm at pan 0
    post = box_object("post", mid[:3], [0.03, 0.03, 0.03])
    spec = scene(post)
    checker = default_checker()
    assert checker.check_state(q0, spec).ok and checker.check_state(q1, spec).ok
    rep = checker.check_path(np.vstack([q0, q1]), spec, resolution_rad=0.001)
    assert not rep.ok and rep.n_states >= 1200
    assert rep.first_collision is not None and 0 < rep.first_collision.state_index < rep.n_states - 1


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="q_path"):
        default_checker().check_path(np.zeros((3, 5)), scene())
    with pytest.raises(ValueError, match="resolution_rad"):
        default_checker().check_path(np.zeros((2, 6)), scene(), resolution_rad=0.0)
    with pytest.raises(ValueError, match="planes"):
        default_checker().check_path(np.zeros((2, 6)), scene({"id": "floor", "planes": [{"coef": [0, 0, 1, 0]}]}))
