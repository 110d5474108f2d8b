"""Rank 2: contact directions within the tolerance of a plane, and the largest
empty gap between them in it (3d-c, 3d-d, 3d-e); the gap about an antipodal axis
(3d-g, 3d-h) uses the same helpers."""

from __future__ import annotations

import math

import numpy as np

from .vectors import canonical_sign, cross3, plane_basis_from_normal

__all__ = ["largest_gap", "dir_in_plane", "classify_planar", "planar_from_members", "cross3_np"]


def cross3_np(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(cross3(a.tolist(), b.tolist()))


def largest_gap(d: np.ndarray, e1: np.ndarray, e2: np.ndarray):
    """Largest circular gap between the directions' angles in the plane (e1, e2).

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
    ang = np.sort(np.degrees(np.arctan2(d @ e2, d @ e1)))
    gaps = np.diff(np.append(ang, ang[0] + 360.0))
    k = int(np.argmax(gaps))
    return float(gaps[k]), float(ang[k])


def dir_in_plane(deg: float, e1, e2) -> np.ndarray:
    r = math.radians(deg)
    v = math.cos(r) * e1 + math.sin(r) * e2
    return v / math.sqrt(float(v @ v))


def classify_planar(d: np.ndarray, n: np.ndarray, tol: float):
    """Rank 2: all directions within the tolerance of the plane normal to ``n``."""
    e1, e2 = plane_basis_from_normal(n)
    gap, start = largest_gap(d, e1, e2)
    axis = canonical_sign(n)
    if gap > 180.0 + tol:
        centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        return "3d-c", {"centre": centre, "edge_axis": axis}, (gap - 180.0) / 2.0
    if gap < 180.0 - tol:
        return "3d-e", {"axis": axis}, None
    centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
    plane_normal = canonical_sign(cross3_np(centre, axis))
    return "3d-d", {"centre": centre, "plane_normal": plane_normal,
                    "ends": np.vstack([axis, -axis])}, None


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
