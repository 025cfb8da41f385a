"""Robots: FK against an independent numpy chain product of the URDF, IK round trips,
Jacobians against finite differences, and bad input."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armplan as ap
from armplan.robots import data_text

AUBO_URDF = data_text("aubo_i10.urdf")
UR5_URDF = data_text("ur5.urdf")


# --- an independent chain product --------------------------------------------------------


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _hom(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    return m


class NumpyChain:
    """world_from_link by multiplying URDF joint origins and axis rotations (xml.etree)."""

    def __init__(self, xml: str, base: str, flange: str) -> None:
        root = ET.fromstring(xml)
        by_child = {j.find("child").get("link"): j for j in root.findall("joint")}  # type: ignore[union-attr]
        path = []
        link = flange
        while link != base:
            j = by_child[link]
            path.append(j)
            link = j.find("parent").get("link")  # type: ignore[union-attr]
        self.path = path[::-1]

    def frames(self, q: np.ndarray) -> dict[str, np.ndarray]:
        t = np.eye(4)
        out: dict[str, np.ndarray] = {}
        i = 0
        for j in self.path:
            o = j.find("origin")
            xyz = np.array([float(v) for v in o.get("xyz", "0 0 0").split()]) if o is not None else np.zeros(3)
            rpy = [float(v) for v in o.get("rpy", "0 0 0").split()] if o is not None else [0.0] * 3
            t = t @ _hom(_rpy(*rpy), xyz)
            if j.get("type") in ("revolute", "continuous"):
                ax = j.find("axis")
                axis = np.array([float(v) for v in ax.get("xyz").split()]) if ax is not None else np.array([1.0, 0, 0])
                t = t @ _hom(_axis_angle(axis, q[i]), np.zeros(3))
                i += 1
            out[j.find("child").get("link")] = t.copy()  # type: ignore[union-attr]
        return out


@pytest.fixture(scope="module", params=["aubo_i10", "ur5", "ur5_joint_limited"])
def robot_and_chain(request: pytest.FixtureRequest) -> tuple[ap.Robot, NumpyChain]:
    if request.param == "aubo_i10":
        return ap.robots.aubo_i10(), NumpyChain(AUBO_URDF, "base_link", "wrist3_Link")
    if request.param == "ur5":
        return ap.robots.ur5(), NumpyChain(UR5_URDF, "base_link", "tool0")
    return ap.robots.ur5(joint_limited=True), NumpyChain(data_text("ur5_joint_limited.urdf"), "base_link", "tool0")


def _random_q(robot: ap.Robot, n: int, seed: int) -> np.ndarray:
    lim = robot.joint_limits
    return np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1], size=(n, 6))


def _pose_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max())


# --- FK ------------------------------------------------------------------------------------


def test_fk_matches_numpy_chain_product(robot_and_chain: tuple[ap.Robot, NumpyChain]) -> None:
    robot, chain = robot_and_chain
    qs = np.random.default_rng(0).uniform(-2 * np.pi, 2 * np.pi, size=(200, 6))
    batch = robot.fk(qs)
    assert batch.shape == (200, 4, 4) and batch.dtype == np.float64 and batch.flags.c_contiguous
    for q, tb in zip(qs, batch):
        frames = chain.frames(q)
        t = robot.fk(q)
        assert t.shape == (4, 4)
        want = frames[robot.link_names[-1]]
        assert _pose_err(t, want) < 1e-12
        assert _pose_err(tb, t) == 0.0
        lf = robot.link_frames(q)
        assert lf.shape == (len(robot.link_names), 4, 4)
        assert _pose_err(lf[0], np.eye(4)) == 0.0
        for name, f in zip(robot.link_names[1:], lf[1:]):
            assert _pose_err(f, frames[name]) < 1e-12, name


def test_fk_matches_readme_dh_table_aubo() -> None:
    robot = ap.robots.aubo_i10()
    d = [0.1632, 0, 0, 0.2013, 0.1025, 0.094]
    a = [0, -0.647, -0.6005, 0, 0, 0]
    alpha = [np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0]
    for q in _random_q(robot, 50, 1):
        th = [q[0], q[1] - np.pi / 2, -q[2], q[3] - np.pi / 2, q[4], q[5] + np.pi]
        t = np.eye(4)
        for i in range(6):
            ct, st, ca, sa = np.cos(th[i]), np.sin(th[i]), np.cos(alpha[i]), np.sin(alpha[i])
            t = t @ np.array(
                [[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st], [0, sa, ca, d[i]], [0, 0, 0, 1]]
            )
        assert _pose_err(robot.fk(q), t) < 1e-12
    assert np.allclose(robot.dh_parameters, [0.1632, -0.647, -0.6005, 0.2013, 0.1025, 0.094], atol=1e-12)


def test_link_capsules_follow_link_frames() -> None:
    robot = ap.robots.aubo_i10(tool_capsules=[((0, 0, 0.0), (0, 0, 0.15), 0.04)])
    assert len(robot.capsules) == 8 and robot.capsules[-1].link == "wrist3_Link"
    q = np.array([0.3, -0.2, 1.1, 0.4, -0.5, 0.9])
    caps = robot.link_capsules(q)
    assert caps.shape == (8, 2, 3)
    frames = robot.link_frames(q)
    for k, c in enumerate(robot.capsules):
        f = frames[robot.capsule_links[k]]
        assert np.allclose(caps[k, 0], f[:3, :3] @ c.p0 + f[:3, 3], atol=1e-14)
        assert np.allclose(caps[k, 1], f[:3, :3] @ c.p1 + f[:3, 3], atol=1e-14)
    assert robot.capsule_radii.shape == (8,) and robot.capsule_radii[-1] == 0.04
    batch = robot.link_capsules(np.stack([q, q]))
    assert batch.shape == (2, 8, 2, 3) and np.array_equal(batch[1], caps)
    # The tool sits on the flange: never checked against wrist3 or wrist2.
    assert (6, 7) in robot.self_collision_ignore and (5, 7) in robot.self_collision_ignore


def test_properties() -> None:
    r = ap.robots.aubo_i10()
    assert r.dof == 6 and r.name == "aubo_i10"
    assert r.joint_names[0] == "shoulder_joint" and len(r.joint_names) == 6
    assert r.joint_limits.shape == (6, 2)
    assert np.allclose(r.joint_limits, np.deg2rad([[-175, 175]] * 6), atol=1e-12)
    assert r.velocity_limits.shape == (6,) and r.acceleration_limits is not None
    assert r.ik_solver == "analytic"
    u = ap.robots.ur5()
    assert u.acceleration_limits is None and u.link_names[-1] == "tool0"
    assert np.isclose(u.joint_limits[2, 1], np.pi) and np.isclose(u.joint_limits[0, 1], 2 * np.pi)


def test_world_from_base() -> None:
    base = ap.pose_from_xyz_rpy([0.5, -0.2, 0.3], [0.1, 0.2, 1.0])
    r = ap.robots.ur5(world_from_base=base)
    r0 = ap.robots.ur5()
    q = np.array([0.3, -1.2, 1.1, 0.4, 0.5, -0.9])
    assert _pose_err(r.fk(q), base @ r0.fk(q)) < 1e-14
    assert _pose_err(r.world_from_base, base) < 1e-15
    sols = r.ik(r.fk(q), q_near=q)
    assert np.abs(sols[0] - q).max() < 1e-9


# --- IK ------------------------------------------------------------------------------------


@pytest.mark.parametrize("make", [ap.robots.aubo_i10, ap.robots.ur5])
def test_ik_round_trip(make) -> None:  # type: ignore[no-untyped-def]
    robot = make()
    for q in _random_q(robot, 300, 2):
        t = robot.fk(q)
        sols = robot.ik(t)
        assert sols.ndim == 2 and sols.shape[1] == 6
        assert np.abs(sols - q).max(axis=1).min() < 1e-7
        assert np.all(sols >= robot.joint_limits[:, 0]) and np.all(sols <= robot.joint_limits[:, 1])
        assert _pose_err(robot.fk(sols), np.broadcast_to(t, (len(sols), 4, 4))) < 1e-9
        near = robot.ik(t, q_near=q)
        assert np.abs(near[0] - q).max() < 1e-7
        d = np.linalg.norm(near - q, axis=1)
        assert np.all(np.diff(d) >= 0)
        br = robot.ik_branches(t, q_near=q)
        assert 1 <= len(br) <= 8 and np.abs(br[0] - q).max() < 1e-7


def test_ik_unreachable_and_singular() -> None:
    robot = ap.robots.aubo_i10()
    out = robot.ik(ap.pose_from_xyz_rpy([3.0, 0, 0], [0, 0, 0]))
    assert out.shape == (0, 6) and out.dtype == np.float64
    for q in ([0.3, 0.4, 1.0, 0.2, 0.0, 0.1], [0.3, 0.4, 0.0, 0.2, 0.8, 0.1], [0.0] * 6):
        t = robot.fk(q)
        sols = robot.ik(t, q_near=q)
        assert len(sols) and np.all(np.isfinite(sols))
        assert _pose_err(robot.fk(sols), np.broadcast_to(t, (len(sols), 4, 4))) < 1e-6
        assert np.abs(sols[0] - q).max() < 1e-4
    assert robot.min_singular_value([0.3, 0.4, 1.0, 0.2, 0.0, 0.1]) < 1e-12
    assert robot.manipulability([0.3, 0.4, 1.0, 0.2, 0.8, 0.1]) > 1e-3


def test_numeric_fallback_for_a_user_urdf(tmp_path) -> None:  # type: ignore[no-untyped-def]
    xml = AUBO_URDF.replace('<origin xyz="0 0.1025 0"', '<origin xyz="0.03 0.1025 0"')
    path = tmp_path / "bent.urdf"
    path.write_text(xml)
    robot = ap.Robot.from_urdf(path, base_link="base_link", flange_link="wrist3_Link", collision="capsules")
    assert robot.ik_solver == "numeric" and robot.dh_parameters is None
    assert robot.capsule_radii.shape == (0,) and robot.link_capsules(np.zeros(6)).shape == (0, 2, 3)
    for q in _random_q(robot, 3, 3):
        t = robot.fk(q)
        sols = robot.ik(t, q_near=q)
        assert np.abs(sols[0] - q).max() < 1e-6
        assert _pose_err(robot.fk(sols), np.broadcast_to(t, (len(sols), 4, 4))) < 1e-9


# --- Jacobians -----------------------------------------------------------------------------


def _rotvec(r: np.ndarray) -> np.ndarray:
    angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return w * angle / (2 * np.sin(angle))


@pytest.mark.parametrize("make", [ap.robots.aubo_i10, ap.robots.ur5])
def test_jacobian_finite_differences(make) -> None:  # type: ignore[no-untyped-def]
    robot = make()
    h = 1e-6
    for q in _random_q(robot, 20, 4):
        j = robot.jacobian(q)
        assert j.shape == (6, 6)
        fd = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            tp, tm = robot.fk(q + dq), robot.fk(q - dq)
            fd[:3, i] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            fd[3:, i] = _rotvec(tp[:3, :3] @ tm[:3, :3].T) / (2 * h)
        assert np.abs(j - fd).max() < 1e-7
        # A point on the forearm (link 3): later joints do not move it.
        local = np.array([0.1, 0.02, -0.05])
        f = robot.link_frames(q)[3]
        p = f[:3, :3] @ local + f[:3, 3]
        jp = robot.jacobian(q, link=3, point=p)
        assert jp.shape == (3, 6) and np.all(jp[:, 3:] == 0)
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            fp, fm = robot.link_frames(q + dq)[3], robot.link_frames(q - dq)[3]
            v = ((fp[:3, :3] @ local + fp[:3, 3]) - (fm[:3, :3] @ local + fm[:3, 3])) / (2 * h)
            assert np.abs(jp[:, i] - v).max() < 1e-7
        # Link name and default point (the link origin); the flange point equals J's top rows.
        assert np.allclose(robot.jacobian(q, link=robot.link_names[3]), robot.jacobian(q, link=3, point=f[:3, 3]))
        assert np.allclose(robot.jacobian(q, point=robot.fk(q)[:3, 3]), j[:3], atol=1e-14)


# --- bad input -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def aubo() -> ap.Robot:
    return ap.robots.aubo_i10()


@pytest.mark.parametrize(
    "call, arg",
    [
        (lambda r: r.fk([0.0] * 5), "q"),
        (lambda r: r.fk([0.0, 0, 0, np.nan, 0, 0]), "q"),
        (lambda r: r.fk(np.zeros((3, 5))), "q"),
        (lambda r: r.fk(np.full((2, 6), np.inf)), "q"),
        (lambda r: r.fk("abc"), "q"),
        (lambda r: r.link_frames(np.zeros((2, 6))), "q"),
        (lambda r: r.link_capsules([1, 2]), "q"),
        (lambda r: r.jacobian([0.0] * 7), "q"),
        (lambda r: r.jacobian(np.zeros(6), link="nope"), "link"),
        (lambda r: r.jacobian(np.zeros(6), link=42), "link"),
        (lambda r: r.jacobian(np.zeros(6), link=2, point=[0, 0]), "point"),
        (lambda r: r.jacobian(np.zeros(6), link=2, point=[0, np.nan, 0]), "point"),
        (lambda r: r.ik(np.eye(3)), "world_from_flange"),
        (lambda r: r.ik(np.diag([1.0, 2.0, 1.0, 1.0])), "world_from_flange"),
        (lambda r: r.ik(np.full((4, 4), np.nan)), "world_from_flange"),
        (lambda r: r.ik(np.eye(4), q_near=[0.0] * 3), "q_near"),
        (lambda r: r.ik(np.eye(4), q_near=[np.nan] * 6), "q_near"),
        (lambda r: r.manipulability([np.nan] * 6), "q"),
    ],
)
def test_bad_arguments_name_the_argument(aubo: ap.Robot, call, arg: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ap.InvalidInputError) as info:
        call(aubo)
    assert str(info.value).startswith(arg) or f" {arg}" in str(info.value), str(info.value)


def test_core_rejects_bad_arrays_directly(aubo: ap.Robot) -> None:
    core = aubo._core
    with pytest.raises(ap.InvalidInputError, match="q"):
        core.fk(np.zeros(5))
    with pytest.raises(ap.InvalidInputError, match=r"q\[1\]"):
        core.fk_batch(np.array([[0.0] * 6, [np.nan] * 6]))
    with pytest.raises(ap.InvalidInputError, match="world_from_flange"):
        core.ik(np.eye(4) * 2)
    with pytest.raises(ap.InvalidInputError, match="link"):
        core.point_jacobian(np.zeros(6), 99, np.zeros(3))


SEVENTH = """<link name="extra_Link"/>
  <joint name="extra_joint" type="revolute">
    <origin xyz="0 0 0.05" rpy="0 0 0" />
    <parent link="wrist3_Link" />
    <child link="extra_Link" />
    <axis xyz="0 0 1" />
    <limit lower="-3" upper="3" effort="1" velocity="1" />
  </joint>
</robot>"""


@pytest.mark.parametrize(
    "xml, base, flange, culprit",
    [
        (AUBO_URDF.replace("</robot>", SEVENTH), "base_link", "extra_Link", "7 revolute joints"),
        (
            AUBO_URDF.replace('name="foreArm_joint" type="revolute"', 'name="foreArm_joint" type="prismatic"'),
            "base_link",
            "wrist3_Link",
            "foreArm_joint",
        ),
        (AUBO_URDF, "base_link", "tool0", "tool0"),
        (AUBO_URDF, "nowhere_Link", "wrist3_Link", "nowhere_Link"),
        (AUBO_URDF, "base_link", "wrist2_Link", "5 revolute joints"),
        ("<robot name='x'><link name='a'>", "a", "a", "malformed"),
        ("not xml at all <", "a", "b", "malformed"),
    ],
)
def test_bad_urdfs_raise_robot_model_error(xml: str, base: str, flange: str, culprit: str) -> None:
    with pytest.raises(ap.RobotModelError) as info:
        ap.Robot.from_urdf(xml, base_link=base, flange_link=flange)
    assert culprit in str(info.value)


def test_bad_capsules_and_paths(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ap.InvalidInputError, match="urdf"):
        ap.Robot.from_urdf(tmp_path / "missing.urdf", base_link="base_link", flange_link="wrist3_Link")
    with pytest.raises(ap.InvalidInputError, match=r"capsules\[0\]\.link"):
        ap.Robot.from_urdf(
            AUBO_URDF,
            base_link="base_link",
            flange_link="wrist3_Link",
            capsules=[{"link": "nope", "p0": [0, 0, 0], "p1": [0, 0, 1], "radius": 0.1}],
        )
    with pytest.raises(ap.InvalidInputError, match="Capsule.radius"):
        ap.Capsule("base_link", (0, 0, 0), (0, 0, 1), -1.0)
    with pytest.raises(ap.InvalidInputError, match="radius"):
        ap.Robot.from_urdf(
            AUBO_URDF, base_link="base_link", flange_link="wrist3_Link", capsules=[{"link": "base_link", "p0": [0] * 3, "p1": [0] * 3}]
        )
    with pytest.raises(ap.InvalidInputError, match="velocity_limits"):
        ap.Robot.from_urdf(AUBO_URDF, base_link="base_link", flange_link="wrist3_Link", velocity_limits=[1.0] * 5)
    with pytest.raises(ap.InvalidInputError, match="velocity_limits"):
        ap.Robot.from_urdf(AUBO_URDF, base_link="base_link", flange_link="wrist3_Link", velocity_limits=[0.0] * 6)
    with pytest.raises(ap.InvalidInputError, match="world_from_base"):
        ap.Robot.from_urdf(AUBO_URDF, base_link="base_link", flange_link="wrist3_Link", world_from_base=np.ones((4, 4)))
    with pytest.raises(ap.InvalidInputError, match=r"disabled_pairs\[0\]"):
        ap.Robot.from_urdf(
            AUBO_URDF, base_link="base_link", flange_link="wrist3_Link", disabled_collision_pairs=[("base_link", "x")]
        )


def test_capsule_file_path_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "caps.json").write_text(data_text("aubo_i10_capsules.json"))
    (tmp_path / "a.urdf").write_text(AUBO_URDF)
    r = ap.Robot.from_urdf(
        str(tmp_path / "a.urdf"), base_link="base_link", flange_link="wrist3_Link", capsules=tmp_path / "caps.json"
    )
    b = ap.robots.aubo_i10()
    assert np.array_equal(r.capsule_radii, b.capsule_radii)
    assert r.self_collision_ignore == b.self_collision_ignore
    assert np.array_equal(r.velocity_limits, b.velocity_limits)


# --- properties ------------------------------------------------------------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_ROBOTS = {"aubo_i10": ap.robots.aubo_i10(), "ur5": ap.robots.ur5()}
_coord = st.floats(-1.6, 1.6, allow_nan=False)
_angle = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(sorted(_ROBOTS)), _coord, _coord, _coord, _angle, _angle, _angle)
def test_ik_of_any_pose_is_finite_and_exact(name: str, x: float, y: float, z: float, r: float, p: float, w: float) -> None:
    robot = _ROBOTS[name]
    t = ap.pose_from_xyz_rpy([x, y, z], [r, p, w])
    sols = robot.ik(t)
    assert sols.ndim == 2 and sols.shape[1] == 6 and np.all(np.isfinite(sols))
    if len(sols):
        assert _pose_err(robot.fk(sols), np.broadcast_to(t, (len(sols), 4, 4))) < 1e-8


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(sorted(_ROBOTS)),
    st.lists(st.floats(-7, 7, allow_nan=False), min_size=6, max_size=6),
    st.booleans(),
)
def test_ik_branches_track_q_near(name: str, q: list[float], use_near: bool) -> None:
    robot = _ROBOTS[name]
    qa = np.clip(np.array(q), robot.joint_limits[:, 0], robot.joint_limits[:, 1])
    t = robot.fk(qa)
    br = robot.ik_branches(t, q_near=qa if use_near else None)
    # Every answer is exact, singular or not.
    for b in br:
        assert _pose_err(robot.fk(b), t) < 1e-7
    # Away from singularities the original is found, first when it is q_near. (Within ~1e-8
    # of a wrist singularity with the elbow stretched, joints are only known to ~1e-5 and a
    # q on a joint limit can land just outside it; documented in ik_analytic.rs.)
    if robot.min_singular_value(qa) > 1e-3:
        assert len(br) >= 1
        if use_near:
            assert np.abs(br[0] - qa).max() < 1e-6, (qa, br[0])


# --- pickling --------------------------------------------------------------------------------

import pickle  # noqa: E402

from armplan.planning.result import PlanResult  # noqa: E402


def _urdf_robot(tmp_path, xml: str, flange: str, capsules: str, name: str) -> ap.Robot:  # type: ignore[no-untyped-def]
    """A robot read from files that are gone afterwards: a pickle must carry the whole model."""
    urdf, caps = tmp_path / f"{name}.urdf", tmp_path / f"{name}_capsules.json"
    urdf.write_text(xml)
    caps.write_text(data_text(capsules))
    robot = ap.Robot.from_urdf(urdf, base_link="base_link", flange_link=flange, capsules=caps, name=name,
                               tool_capsules=[((0, 0, 0), (0, 0, 0.1), 0.04)])
    urdf.unlink()
    caps.unlink()
    return robot


def _same_plan(a: PlanResult, b: PlanResult) -> bool:
    return (a.status is b.status and a.message == b.message
            and all(np.array_equal(getattr(a, f), getattr(b, f))
                    for f in ("q_path", "tool_points", "trajectory", "trajectory_s", "tool_trajectory")))


def _assert_same_model(a: ap.Robot, b: ap.Robot) -> None:
    assert (a.name, a.joint_names, a.link_names, a.ik_solver, a.dh_parameters) == (
        b.name, b.joint_names, b.link_names, b.ik_solver, b.dh_parameters)
    assert a.capsules == b.capsules and a.capsule_links == b.capsule_links
    assert a.self_collision_ignore == b.self_collision_ignore
    for attr in ("joint_limits", "velocity_limits", "capsule_radii", "world_from_base"):
        assert np.array_equal(getattr(a, attr), getattr(b, attr)), attr
    assert (a.acceleration_limits is None) == (b.acceleration_limits is None)
    if a.acceleration_limits is not None:
        assert np.array_equal(a.acceleration_limits, b.acceleration_limits)
    qs = _random_q(a, 5, 7)
    assert np.array_equal(a.fk(qs), b.fk(qs)) and np.array_equal(a.link_capsules(qs), b.link_capsules(qs))
    t = a.fk(qs[0])
    assert np.array_equal(a.ik(t, q_near=qs[1]), b.ik(t, q_near=qs[1]))


@pytest.mark.parametrize("which", ["aubo_i10", "ur5_joint_limited_moved", "aubo_urdf_file", "ur5_urdf_file", "bent_numeric_ik"])
def test_pickle_round_trip_plans_bit_identically(which: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    case = ap.paper.arm_cases()["case1"]
    scene = case.scene()
    start, goal = case.start_q, ap.pose_from_xyz_rpy([-0.90, 0.45, 0.55], [-np.pi / 2, 0.0, np.pi / 2])
    if which == "aubo_i10":
        robot = ap.robots.aubo_i10()
    elif which == "ur5_joint_limited_moved":
        robot = ap.robots.ur5(joint_limited=True, world_from_base=ap.pose_from_xyz_rpy([0.1, -0.2, 0.05], [0, 0, 0.3]))
        start, goal = np.array([0.0, -1.2, 1.4, 0.0, 1.57, 0.0]), np.array([1.0, -1.0, 1.0, 0.5, 1.0, 0.0])
    elif which == "aubo_urdf_file":
        robot = _urdf_robot(tmp_path, AUBO_URDF, "wrist3_Link", "aubo_i10_capsules.json", "my_aubo")
    elif which == "ur5_urdf_file":
        robot = _urdf_robot(tmp_path, data_text("ur5.urdf"), "tool0", "ur5_capsules.json", "my_ur5")
        start, goal = np.array([0.0, -1.2, 1.4, 0.0, 1.57, 0.0]), np.array([1.0, -1.0, 1.0, 0.5, 1.0, 0.0])
    else:
        xml = AUBO_URDF.replace('<origin xyz="0 0.1025 0"', '<origin xyz="0.03 0.1025 0"')
        robot = _urdf_robot(tmp_path, xml, "wrist3_Link", "aubo_i10_capsules.json", "bent")
        assert robot.ik_solver == "numeric"
    copy = pickle.loads(pickle.dumps(robot))
    assert type(copy) is ap.Robot and copy is not robot
    _assert_same_model(robot, copy)
    before = ap.plan(robot, scene, start=start, goal=goal)
    after = ap.plan(copy, scene, start=start, goal=goal)
    assert _same_plan(before, after), (before.status, after.status)
    if which in ("aubo_i10", "aubo_urdf_file"):
        assert before  # the paper case plans: the comparison covers a whole validated trajectory


def test_pickle_state_is_checked() -> None:
    from armplan import _core

    rebuild, (state,) = ap.robots.ur5()._core.__reduce__()
    assert rebuild is _core._robot_from_state and isinstance(state, bytes)
    assert _core._robot_from_state(state).joint_names == ap.robots.ur5().joint_names
    for bad, why in ((b"", "is not an armplan Robot pickle state"), (state + b"\0", "1 trailing bytes"),
                     (state[:-3], "does not hold a robot model"),
                     (state.replace(b"armplan.Robot ", b"armplan.Robot 9"), "written by another armplan")):
        with pytest.raises(ap.InvalidInputError, match="state") as info:
            _core._robot_from_state(bad)
        assert why in str(info.value)
