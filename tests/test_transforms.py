"""Poses from roll-pitch-yaw and quaternions: the core's conversions (one definition with the URDF
reader) against scipy's, which tests may import and armplan no longer does."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import armplan as ap
from armplan import _core
from armplan.errors import InvalidInputError

angles = st.floats(-3.2, 3.2, allow_nan=False)
rpys = st.tuples(angles, angles, angles)


@settings(max_examples=300, deadline=None)
@given(rpys)
def test_rotation_from_rpy_is_scipys_extrinsic_xyz(rpy):
    expected = Rotation.from_euler("xyz", rpy).as_matrix()
    np.testing.assert_allclose(ap.rotation_from_rpy(rpy), expected, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(rpys)
def test_rpy_round_trips_through_the_pose(rpy):
    pose = ap.pose_from_xyz_rpy([0.1, -0.2, 0.3], rpy)
    xyz, back = ap.xyz_rpy_from_pose(pose)
    np.testing.assert_array_equal(xyz, [0.1, -0.2, 0.3])
    assert -np.pi / 2 - 1e-12 <= back[1] <= np.pi / 2 + 1e-12
    # The angles may differ (wrapping, gimbal lock); the rotation may not.
    np.testing.assert_allclose(ap.rotation_from_rpy(back), pose[:3, :3], atol=1e-9)


def test_rpy_of_a_regular_rotation_is_scipys():
    r = Rotation.from_euler("xyz", [0.3, -0.7, 2.1]).as_matrix()
    np.testing.assert_allclose(_core.rpy_from_rotation(r), [0.3, -0.7, 2.1], atol=1e-12)


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_gimbal_lock_gives_an_equivalent_angle_set(pitch):
    r = ap.rotation_from_rpy([0.4, pitch, -0.9])
    back = _core.rpy_from_rotation(r)
    np.testing.assert_allclose(ap.rotation_from_rpy(back), r, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(lambda q: np.linalg.norm(q) > 1e-3))
def test_quaternions_are_normalised_and_match_scipy(q):
    q = np.array(q)
    np.testing.assert_allclose(_core.rotation_from_quat_xyzw(q), Rotation.from_quat(q / np.linalg.norm(q)).as_matrix(),
                               atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(rpys)
def test_quaternion_of_rpy_is_scipys_up_to_sign_with_w_non_negative(rpy):
    q = _core.quat_xyzw_from_rpy(np.array(rpy))
    assert q[3] >= 0.0
    expected = Rotation.from_euler("xyz", rpy).as_quat()
    sign = 1.0 if np.dot(q, expected) >= 0 else -1.0
    np.testing.assert_allclose(q, sign * expected, atol=1e-12)


@pytest.mark.parametrize(("call", "arg", "field"), [
    (_core.rotation_from_rpy, np.array([0.0, np.nan, 0.0]), "rpy"),
    (_core.rotation_from_rpy, np.zeros(4), "rpy"),
    (_core.rpy_from_rotation, np.eye(4), "rotation"),
    (_core.rpy_from_rotation, np.full((3, 3), np.inf), "rotation"),
    (_core.rotation_from_quat_xyzw, np.zeros(4), "quat_xyzw"),
    (_core.quat_xyzw_from_rpy, np.array([np.inf, 0.0, 0.0]), "rpy"),
])
def test_bad_input_names_the_argument(call, arg, field):
    with pytest.raises(InvalidInputError, match=field):
        call(arg)


def test_import_armplan_does_not_import_scipy():
    code = "import sys, armplan; sys.exit('scipy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
