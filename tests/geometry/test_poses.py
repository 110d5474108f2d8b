"""Poses: conversions and their inverses, checked inputs."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from apo_kb import InputError, matrix_from_rpy_deg, rpy_deg_from_matrix
from apo_kb.geometry.poses import check_rotation_matrix, matrix_from_quaternion, rotation_angle_deg, transform_from_pose

angles = st.floats(-179.9, 179.9)


@given(roll=angles, pitch=st.floats(-89.9, 89.9), yaw=angles)
def test_rpy_round_trip(roll, pitch, yaw):
    r = matrix_from_rpy_deg([roll, pitch, yaw])
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    back = rpy_deg_from_matrix(r)
    np.testing.assert_allclose(matrix_from_rpy_deg(back), r, atol=1e-9)
    np.testing.assert_allclose(back, [roll, pitch, yaw], atol=1e-6)


@given(roll=angles, yaw=angles, sign=st.sampled_from([-90.0, 90.0]))
def test_rpy_at_gimbal_lock_gives_the_same_rotation(roll, yaw, sign):
    r = matrix_from_rpy_deg([roll, sign, yaw])
    back = rpy_deg_from_matrix(r)
    assert back[0] == 0.0 and back[1] == pytest.approx(sign)
    np.testing.assert_allclose(matrix_from_rpy_deg(back), r, atol=1e-9)


def test_quaternion_and_angle():
    h = math.sqrt(0.5)
    r = matrix_from_quaternion([h, 0, 0, h])  # 90 degrees about z
    np.testing.assert_allclose(r, matrix_from_rpy_deg([0, 0, 90]), atol=1e-12)
    assert rotation_angle_deg(r) == pytest.approx(90)


@pytest.mark.parametrize("pose, match", [
    ({"quaternion": [1, 1, 0, 0]}, "expected a unit quaternion"),
    ({"matrix": [[1, 0, 0], [0, 1], [0, 0, 1]]}, "rows of equal length"),
    ({"matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "found a reflection"),
    ({"rpy": [0, 0, 0], "quaternion": [1, 0, 0, 0]}, "at most one rotation"),
    ({"position": [1, 2]}, "a position as 3 numbers"),
])
def test_bad_poses_are_named(pose, match):
    with pytest.raises(InputError, match=match):
        transform_from_pose(pose)


def test_check_rotation_matrix_shape():
    with pytest.raises(InputError, match=r"expected a 3x3 rotation matrix; found shape \(2, 2\)"):
        check_rotation_matrix(np.eye(2))


def test_poses_round_trip():
    rng = np.random.default_rng(3)
    from apo_kb.geometry.poses import matrix_from_quaternion, transform_from_pose

    for _ in range(50):
        rpy = rng.uniform(-180, 180, size=3) * [1, 0.49, 1]
        r = matrix_from_rpy_deg(rpy)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        w = math.sqrt(max(0.0, 1 + np.trace(r))) / 2
        q = [w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)]
        if w > 0.1:
            np.testing.assert_allclose(matrix_from_quaternion(q), r, atol=1e-9)
        t = transform_from_pose({"position": [1, 2, 3], "matrix": r.tolist()})
        np.testing.assert_allclose(t[:3, :3], r)


@given(roll=angles, pitch=st.floats(-89.9, 89.9), yaw=angles)
def test_quaternion_and_rotation_vector_round_trips(roll, pitch, yaw):
    from apo_kb.geometry.poses import matrix_from_rotvec, quaternion_from_matrix, rotvec_from_matrix

    r = matrix_from_rpy_deg([roll, pitch, yaw])
    q = quaternion_from_matrix(r)
    assert q[0] >= 0 and abs(np.linalg.norm(q) - 1) < 1e-12
    np.testing.assert_allclose(matrix_from_quaternion(q), r, atol=1e-9)
    np.testing.assert_allclose(matrix_from_rotvec(rotvec_from_matrix(r)), r, atol=1e-9)


@given(q=st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 0.1),
       noise=st.floats(0, 1e-9))
def test_the_quaternion_of_a_matrix_is_scipys(q, noise):
    """Shepperd's method against scipy's Rotation, the reference, on every
    rotation (half turns and w near 0 too) and on matrices a float's noise off."""
    from scipy.spatial.transform import Rotation

    from apo_kb.geometry.poses import quaternion_from_matrix

    r = matrix_from_quaternion(np.asarray(q) / np.linalg.norm(q)) + noise
    x, y, z, w = Rotation.from_matrix(r).as_quat()
    ref = np.array([w, x, y, z]) * (1 if w >= 0 else -1)
    got = quaternion_from_matrix(r)
    assert min(np.abs(got - ref).max(), np.abs(got + ref).max()) < 1e-8   # a half turn's sign is either
    assert got[0] >= 0 and abs(np.linalg.norm(got) - 1) < 1e-12


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 1, 1]])
def test_a_half_turn_has_w_zero_and_its_axis(axis):
    from apo_kb.geometry.poses import matrix_about_axis, quaternion_from_matrix

    q = quaternion_from_matrix(matrix_about_axis(axis, 180))
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    assert abs(q[0]) < 1e-12 and min(np.abs(q[1:] - a).max(), np.abs(q[1:] + a).max()) < 1e-12


def test_rotation_about_an_axis_is_right_handed():
    from apo_kb.geometry.poses import matrix_about_axis

    np.testing.assert_allclose(matrix_about_axis([0, 0, 1], 90) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
