"""Rank 2: contact directions within the tolerance of a plane, and the largest
empty gap between them in it (3d-c, 3d-d, 3d-e); the gap about an antipodal axis
(3d-g, 3d-h) uses the same helpers."""

from __future__ import annotations

import math

import numpy as np

from .vectors import PLAIN_LIMIT, canonical_sign_plain, cross3, dot3, plane_basis_plain

__all__ = ["largest_gap", "dir_in_plane", "classify_planar", "planar_from_members", "cross3_np"]


#: Degrees in a radian, as math.degrees and np.degrees multiply by it.
_DEG = 180.0 / math.pi


def cross3_np(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(cross3(a.tolist(), b.tolist()))


def largest_gap(d, e1, e2):
    """Largest circular gap between the directions' angles in the plane (e1, e2).

    ``d`` is an (n, 3) array, or up to :data:`PLAIN_LIMIT` rows as sequences;
    ``e1`` and ``e2`` arrays or tuples.

    Returns
    -------
    gap_deg : float
    start_deg : float
        Angle at which the empty gap begins (counter-clockwise from e1). The
        admissible directions lie opposite the gap: those within 90 degrees of
        every direction form the sector from ``start - 90`` to
        ``start + gap + 90``, of width ``gap - 180``, centred on
        ``start + gap / 2 + 180``.
    """
    if len(d) <= PLAIN_LIMIT:  # numpy's per-call cost is more than the arithmetic
        (a, b, c), (p, q, r) = _plain(e1), _plain(e2)
        rows = d.tolist() if isinstance(d, np.ndarray) else d
        atan2, deg = math.atan2, _DEG
        ang = sorted([atan2(p * x + q * y + r * z, a * x + b * y + c * z) * deg for x, y, z in rows])
        ang.append(ang[0] + 360.0)
        gaps = [b - a for a, b in zip(ang, ang[1:])]
        k = gaps.index(max(gaps))
        return gaps[k], ang[k]
    ang = np.sort(np.degrees(np.arctan2(d @ np.asarray(e2), d @ np.asarray(e1))))
    gaps = np.diff(np.append(ang, ang[0] + 360.0))
    k = int(np.argmax(gaps))
    return float(gaps[k]), float(ang[k])


def dir_in_plane(deg: float, e1, e2) -> tuple:
    """The unit direction at ``deg`` degrees from ``e1`` towards ``e2`` (tuples)."""
    r = math.radians(deg)
    c, s = math.cos(r), math.sin(r)
    v = (c * e1[0] + s * e2[0], c * e1[1] + s * e2[1], c * e1[2] + s * e2[2])
    k = 1.0 / math.sqrt(dot3(v, v))
    return (v[0] * k, v[1] * k, v[2] * k)


def classify_planar(d, n, tol: float):
    """Rank 2: all directions ``d`` (an array, or few rows as sequences) within
    the tolerance of the plane normal to unit ``n``. Single directions come
    as tuples (the classifier makes them arrays once verified)."""
    n = _plain(n)
    e1, e2 = plane_basis_plain(n)
    gap, start = largest_gap(d, e1, e2)
    axis = canonical_sign_plain(n)
    if gap > 180.0 + tol:
        centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        return "3d-c", {"centre": centre, "edge_axis": axis}, (gap - 180.0) / 2.0
    if gap < 180.0 - tol:
        return "3d-e", {"axis": axis}, None
    centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
    plane_normal = canonical_sign_plain(cross3(centre, axis))
    return "3d-d", {"centre": centre, "plane_normal": plane_normal,
                    "ends": np.array([axis, (-axis[0], -axis[1], -axis[2])])}, None


def _plain(v) -> tuple:
    return tuple(v.tolist()) if isinstance(v, np.ndarray) else tuple(v)


def planar_from_members(name: str, directions: dict, margin, unit: np.ndarray, tol: float):
    """The planar decision and centre again, on the normals themselves in their
    own plane, not on their groups' means: a group at an arc's end lies inward
    of its outermost member, so the groups' gap is wider than the normals' (a
    noisy half circle would read as an arc under 180 degrees), and which way an
    arc is split into groups depends on ties (the centre of a symmetric arc
    would tilt by a fraction of a degree, differently after a rotation). A
    lune keeps the groups' margin."""
    axis = {"3d-c": "edge_axis", "3d-d": "ends", "3d-e": "axis"}[name]
    axis = np.atleast_2d(directions[axis])[0]
    fit = np.linalg.eigh(unit.T @ unit)[1][:, 0]  # the normals' own plane (the groups' is within the noise)
    again = classify_planar(unit, fit if float(fit @ axis) >= 0 else -fit, tol)
    return (again[0], again[1], margin) if again[0] == "3d-c" else again
