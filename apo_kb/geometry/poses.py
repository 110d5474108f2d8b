"""Poses: position plus rotation, checked and converted to 4x4 matrices.

A pose in a scene file is a mapping with ``position`` (3 numbers, scene units)
and at most one rotation: ``rpy`` (roll, pitch, yaw in degrees, applied about
the fixed x, then y, then z axes: ``R = Rz(yaw) Ry(pitch) Rx(roll)``),
``quaternion`` (w, x, y, z; normalised if its length is within 1e-3 of one), or
``matrix`` (3x3 rotation or full 4x4 transform). Frames appear in names:
``object2world`` maps body coordinates to world coordinates.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..tolerances import MAX_COORDINATE, ORTHONORMAL_TOL

__all__ = ["matrix_from_rpy_deg", "rpy_deg_from_matrix", "matrix_from_quaternion", "quaternion_from_matrix",
           "matrix_from_rotvec", "rotvec_from_matrix", "matrix_about_axis", "check_rotation_matrix",
           "transform_from_pose", "rotation_angle_deg", "RPY_CONVENTION"]

# scipy's Rotation is imported inside the conversions that use it: it is heavy,
# and reading a pose must not pay for it.

#: The roll-pitch-yaw convention of every rpy in apo_kb, in scene files and programs.
RPY_CONVENTION = "extrinsic x-y-z in degrees: R = Rz(yaw) Ry(pitch) Rx(roll)"

#: Below this, ``|sin(pitch)|`` is one: roll and yaw turn about the same axis
#: (gimbal lock) and the roll is reported as 0.
GIMBAL_EPS = 1e-9
#: A quaternion whose length is within this of one is normalised; farther off it is refused.
QUATERNION_LENGTH_TOL = 1e-3
#: Largest deviation of a 4x4 transform's last row from 0 0 0 1.
LAST_ROW_TOL = 1e-9


def matrix_from_rpy_deg(rpy) -> np.ndarray:
    """Rotation (3, 3) from roll, pitch, yaw in degrees (fixed axes x, y, z)."""
    r, p, y = (math.radians(float(a)) for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rpy_deg_from_matrix(r) -> np.ndarray:
    """Roll, pitch, yaw (3,) in degrees of a rotation (3, 3): the inverse of
    :func:`matrix_from_rpy_deg`, with pitch in [-90, 90] and, at pitch +-90
    degrees where only roll - yaw (or roll + yaw) is defined, roll 0."""
    r = np.asarray(r, dtype=float)
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, -r[2, 0]))))
    if abs(r[2, 0]) < 1 - GIMBAL_EPS:
        roll = math.degrees(math.atan2(r[2, 1], r[2, 2]))
        yaw = math.degrees(math.atan2(r[1, 0], r[0, 0]))
    else:
        roll, yaw = 0.0, math.degrees(math.atan2(-r[0, 1], r[1, 1]))
    return np.array([roll, pitch, yaw])


def matrix_from_quaternion(q) -> np.ndarray:
    """Rotation (3, 3) from a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not math.isfinite(n) or abs(n - 1.0) > QUATERNION_LENGTH_TOL:
        raise InputError(f"expected a unit quaternion (w, x, y, z); found length {n:.6g}")
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_from_matrix(r) -> np.ndarray:
    """The unit quaternion (4,) (w, x, y, z), w >= 0, of a rotation (3, 3): the
    inverse of :func:`matrix_from_quaternion`.

    Shepperd's method: the square root is taken of the largest of the four
    diagonal combinations, so that no division is by a small number. In plain
    floats, as a program's JSON writes thousands of poses (scipy's Rotation
    took 0.27 ms a pose, a quarter of a screwing step's output)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = (tuple(float(v) for v in row) for row in r)
    trace = m00 + m11 + m22
    if trace >= max(m00, m11, m22):
        s = 2.0 * math.sqrt(max(1.0 + trace, 0.0))
        q = (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    elif m00 >= m11 and m00 >= m22:
        s = 2.0 * math.sqrt(max(1.0 + m00 - m11 - m22, 0.0))
        q = ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    elif m11 >= m22:
        s = 2.0 * math.sqrt(max(1.0 + m11 - m00 - m22, 0.0))
        q = ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 + m22 - m00 - m11, 0.0))
        q = ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
    q = np.array(q) / math.sqrt(sum(v * v for v in q))
    return -q if q[0] < 0 else q


def matrix_from_rotvec(v) -> np.ndarray:
    """Rotation (3, 3) from a rotation vector (3,): axis times angle in radians.

    Rodrigues' formula in plain floats: inverse kinematics turns thousands of
    these a step, and scipy's Rotation costs 0.1 ms each."""
    x, y, z = (float(a) for a in np.asarray(v, dtype=float).reshape(3))
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return np.array([[1.0, -z, y], [z, 1.0, -x], [-y, x, 1.0]])
    x, y, z = x / angle, y / angle, z / angle
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    return np.array([[c + x * x * t, x * y * t - z * s, x * z * t + y * s],
                     [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
                     [z * x * t - y * s, z * y * t + x * s, c + z * z * t]])


def rotvec_from_matrix(r) -> np.ndarray:
    """The rotation vector (3,) (axis times angle in radians, angle <= pi) of a
    rotation (3, 3): the inverse of :func:`matrix_from_rotvec`, through the
    quaternion (:func:`quaternion_from_matrix`)."""
    w, x, y, z = quaternion_from_matrix(r)
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return np.array([x, y, z]) * 2.0
    return np.array([x, y, z]) * (2.0 * math.atan2(s, w) / s)


def matrix_about_axis(axis, angle_deg: float) -> np.ndarray:
    """Rotation (3, 3) by ``angle_deg`` about unit ``axis`` (right-hand rule)."""
    a = np.asarray(axis, dtype=float)
    return matrix_from_rotvec(a / np.linalg.norm(a) * math.radians(angle_deg))


def check_rotation_matrix(m) -> np.ndarray:
    """Validate a rotation matrix: finite, orthonormal within 1e-6, determinant +1."""
    a = np.asarray(m, dtype=float)
    if a.shape != (3, 3):
        raise InputError(f"expected a 3x3 rotation matrix; found shape {a.shape}")
    if not np.isfinite(a).all():
        raise InputError("expected a finite rotation matrix; found NaN or infinity")
    err = float(np.abs(a @ a.T - np.eye(3)).max())
    if err > ORTHONORMAL_TOL:
        raise InputError(f"expected an orthonormal rotation matrix; found R R^T off the "
                         f"identity by {err:.3g}")
    if np.linalg.det(a) < 0:
        raise InputError("expected a rotation (determinant +1); found a reflection")
    return a


def _vector(value, what, n=3):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"expected {what} as {n} numbers; found {value!r}") from None
    if a.shape != (n,):
        raise InputError(f"expected {what} as {n} numbers; found {np.size(a)}")
    if not np.isfinite(a).all():
        raise InputError(f"expected finite numbers for {what}; found {a.tolist()}")
    if np.abs(a).max(initial=0.0) > MAX_COORDINATE:
        raise InputError(f"expected numbers of magnitude at most {MAX_COORDINATE:g} for {what}; "
                         f"found {a.tolist()}")
    return a


def transform_from_pose(pose) -> np.ndarray:
    """A 4x4 transform from a pose mapping (see the module docstring); None is identity.

    Raises
    ------
    InputError
        For NaN or infinite values, a non-unit quaternion, a non-orthonormal
        matrix, or more than one rotation.
    """
    t = np.eye(4)
    if pose is None:
        return t
    rotations = [k for k in ("rpy", "quaternion", "matrix") if k in pose]
    if len(rotations) > 1:
        raise InputError(f"expected at most one rotation in a pose; found {', '.join(rotations)}")
    if "matrix" in pose:
        try:
            m = np.asarray(pose["matrix"], dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise InputError("expected a 3x3 rotation or 4x4 transform matrix of numbers, "
                             "rows of equal length; found something else") from None
        if m.shape == (4, 4):
            if not np.isfinite(m).all() or np.abs(m).max() > MAX_COORDINATE:
                raise InputError(f"expected a finite 4x4 transform, entries of magnitude at most "
                                 f"{MAX_COORDINATE:g}; found NaN, infinity or larger")
            if np.abs(m[3] - [0, 0, 0, 1]).max() > LAST_ROW_TOL:
                raise InputError(f"expected a 4x4 transform's last row to be 0 0 0 1; found {m[3].tolist()}")
            t[:3, :3] = check_rotation_matrix(m[:3, :3])
            t[:3, 3] = m[:3, 3]
            if "position" in pose:
                raise InputError("expected either a 4x4 matrix or a position; found both")
            return t
        t[:3, :3] = check_rotation_matrix(m)
    elif "rpy" in pose:
        t[:3, :3] = matrix_from_rpy_deg(_vector(pose["rpy"], "rpy (degrees)"))
    elif "quaternion" in pose:
        t[:3, :3] = matrix_from_quaternion(_vector(pose["quaternion"], "a quaternion (w, x, y, z)", 4))
    if "position" in pose:
        t[:3, 3] = _vector(pose["position"], "a position")
    return t


def rotation_angle_deg(r: np.ndarray) -> float:
    """The angle of a rotation matrix, in degrees."""
    c = (float(np.trace(r)) - 1.0) / 2.0
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def rotation_onto(src, dst, weights=None) -> np.ndarray:
    """The rotation (3, 3) that best turns each unit direction of ``src`` onto
    the one of ``dst`` beside it, and turns no more than they ask.

    Parameters
    ----------
    src, dst : (n, 3) float
        Unit directions, paired by row.
    weights : (n,) float, optional

    Notes
    -----
    Directions that all lie on one line (within a degree; a face down and a
    shaft up name one line) fix only two of the three angles: the least turn
    that makes their weighted mean parallel is returned, not Kabsch's
    arbitrary choice about the line. Otherwise Kabsch's solution.
    """
    a, b = np.asarray(src, float).reshape(-1, 3), np.asarray(dst, float).reshape(-1, 3)
    w = np.ones(len(a)) if weights is None else np.asarray(weights, float)
    spread = max(math.degrees(math.acos(min(1.0, abs(float(x @ b[0]))))) for x in b)
    if spread < 1.0:
        sign = np.where(b @ b[0] < 0, -1.0, 1.0)
        mean = (w[:, None] * sign[:, None] * a).sum(axis=0)
        mean = mean / np.linalg.norm(mean)
        axis = np.cross(mean, b[0])
        s = float(np.linalg.norm(axis))
        return np.eye(3) if s < 1e-12 else matrix_about_axis(axis / s, math.degrees(math.atan2(s, float(mean @ b[0]))))
    h = (w[:, None, None] * a[:, :, None] * b[:, None, :]).sum(axis=0)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    return vt.T @ np.diag([1.0, 1.0, d]) @ u.T
