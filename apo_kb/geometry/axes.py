"""Rank 3 with antipodal pairs: two contact directions within the tolerance of
opposite confine the admissible cone to the plane normal to their axis (3d-g,
3d-h, 3d-i), two independent axes to a line (3d-h, 3d-i); and the check that
3d-i leaves no direction at all."""

from __future__ import annotations

import math

import numpy as np

from .cones import antipodal_pairs, deepest_facet_direction, min_norm_simplex, pairs, tetrahedron_depth
from .planar import dir_in_plane, largest_gap
from .vectors import PLAIN_LIMIT, cross3, dot3, plane_basis_plain, row_norms

__all__ = ["antipodal_axes", "antipodal_axes_plain", "classify_about_axis", "classify_two_axes", "confirm_empty", "FEW"]

#: Up to this many directional groups the all-pairs methods decide (quick for
#: few); above it the KD-tree and convex-hull ones (O(g log g)).
FEW = 64


def confirm_empty(d, sin_tol: float, simplex: tuple | None = None):
    """3d-i only when no direction clears every normal within the tolerance:
    the best direction is the inner normal of the normals' hull's facet nearest
    the origin (the gap about one antipodal axis, itself off by up to the
    tolerance, and the plane of close axes can miss the one direction of a 3d-h).

    For few directions (an array or rows as tuples) a tetrahedron of them
    around the origin deeper than the tolerance proves 3d-i first (the hull is
    at least as deep): Wolfe's last simplex (``simplex``, found when not given)."""
    if len(d) <= PLAIN_LIMIT:
        rows = d.tolist() if isinstance(d, np.ndarray) else d
        point, active = simplex or min_norm_simplex(rows)
        if len(active) == 4 and not any(point) and tetrahedron_depth([rows[i] for i in active]) > sin_tol:
            return "3d-i", {}, None
    best, value = deepest_facet_direction(np.asarray(d))
    if best is not None and value >= -sin_tol:
        return "3d-h", {"direction": best}, None
    return "3d-i", {}, None


def antipodal_axes(d: np.ndarray, tol: float) -> list[np.ndarray]:
    """Distinct axes of direction pairs within ``tol`` of opposite (of many
    pairs, every pair's axis, or one when all are parallel)."""
    cos_tol = math.cos(math.radians(tol))
    if len(d) <= _PAIRS_PLAIN:
        return [np.array(u) for u in antipodal_axes_plain(d.tolist(), cos_tol)]
    i, j = _candidate_pairs(d, tol)
    if not len(i):
        return []
    hits = np.flatnonzero(np.einsum("ij,ij->i", d[i], d[j]) <= -cos_tol)
    if len(hits) > FEW:
        u = d[i[hits]] - d[j[hits]]
        u = u / row_norms(u)[:, None]
        if (np.abs(u @ u[0]) >= cos_tol).all():
            return [u[0]]
        return list(u)  # many axes: their plane is fitted to all of them
    axes: list[np.ndarray] = []
    for h in hits.tolist():
        u = d[i[h]] - d[j[h]]
        u = u / math.sqrt(float(u @ u))
        if all(abs(float(u @ w)) < cos_tol for w in axes):
            axes.append(u)
    return axes


def _candidate_pairs(d: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``i < j`` (sorted) that hold every pair of directions within
    ``tol`` of opposite. Such a pair has ``|d_i + d_j| <= r = 2 sin(tol / 2)``,
    so along any unit ``m`` both lie where ``d . m <= r - min(d . m)``: along
    the directions' mean, nowhere for a cap, a band along a hemisphere's rim;
    only that band is searched."""
    mean = d.sum(axis=0)
    norm = math.sqrt(float(mean @ mean))
    band = np.arange(len(d))
    if norm > 0.0:
        s = d @ (mean / norm)
        band = np.flatnonzero(s <= 2.0 * math.sin(math.radians(tol / 2.0)) - float(s.min()))
    if len(band) < 2:
        return band[:0], band[:0]
    if len(band) <= FEW:
        i, j = pairs(len(band))
    else:
        i, j = antipodal_pairs(d[band] if len(band) < len(d) else d, tol)
    return band[i], band[j]


#: Up to this many directions the pairs are looped over in plain floats (120
#: pairs; numpy's dozen calls cost as much).
_PAIRS_PLAIN = 16


def antipodal_axes_plain(rows: list, cos_tol: float) -> list[tuple]:
    """:func:`antipodal_axes` of few directions (rows as sequences), pair by
    pair in the same order; the axes as tuples."""
    axes: list[tuple] = []
    for i, (a, b, c) in enumerate(rows):
        for x, y, z in rows[i + 1:]:
            if a * x + b * y + c * z <= -cos_tol:
                u = (a - x, b - y, c - z)
                k = 1.0 / math.sqrt(dot3(u, u))
                u = (u[0] * k, u[1] * k, u[2] * k)
                if all(abs(dot3(u, w)) < cos_tol for w in axes):
                    axes.append(u)
    return axes


def classify_about_axis(d, u, tol: float):
    """One antipodal axis ``u``: C lies in the plane normal to ``u``.

    For directions ``y`` normal to ``u``, ``s . y`` equals the projection of ``s``
    on that plane dotted with ``y``, so the problem is the 2-D gap problem of the
    other directions' projections. ``d`` is an (n, 3) array or few rows as
    tuples, ``u`` an array or a tuple.
    """
    cos_tol = math.cos(math.radians(tol))
    a, b, c = u = tuple(u.tolist()) if isinstance(u, np.ndarray) else tuple(u)
    e1, e2 = plane_basis_plain(u)
    if len(d) <= PLAIN_LIMIT:
        proj = []
        for x, y, z in d.tolist() if isinstance(d, np.ndarray) else d:
            s = a * x + b * y + c * z
            if abs(s) < cos_tol:
                proj.append((x - s * a, y - s * b, z - s * c))
    else:
        w = np.array(u)
        off_axis = d[np.abs(d @ w) < cos_tol]
        proj = off_axis - np.outer(off_axis @ w, w)
    gap, start = largest_gap(proj, e1, e2)
    if gap > 180.0 + tol:
        centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        ends = [dir_in_plane(start - 90.0, e1, e2), dir_in_plane(start + gap + 90.0, e1, e2)]
        return "3d-g", {"centre": centre, "ends": np.array(ends)}, None
    if gap >= 180.0 - tol:
        return "3d-h", {"direction": dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)}, None
    return confirm_empty(d, math.sin(math.radians(tol)))


def classify_two_axes(d, axes: list, sin_tol: float):
    """Two or more antipodal axes: C lies on the line normal to their plane.

    The plane is fitted to every axis (least squares: each pair's axis is off
    by up to the tolerance, so the plane of any two can be tilted by as much);
    an axis farther than the tolerance from it pins the last direction. ``d``
    is an (n, 3) array or few rows as tuples, ``axes`` arrays or tuples."""
    if len(axes) == 2 and len(d) <= PLAIN_LIMIT:  # the plane of two holds both: no fit
        w = cross3(tuple(axes[0]), tuple(axes[1]))
        k = 1.0 / math.sqrt(dot3(w, w))
        a, b, c = w = (w[0] * k, w[1] * k, w[2] * k)
        s = [a * x + b * y + c * z for x, y, z in (d.tolist() if isinstance(d, np.ndarray) else d)]
        w = np.array(w)
    else:
        if _pinned_by_three(axes, sin_tol):
            return "3d-i", {}, None
        a = np.array(axes)
        w = np.linalg.eigh(a.T @ a)[1][:, 0]
        if np.abs(a @ w).max() > sin_tol:
            return "3d-i", {}, None  # three independent axes pin every direction
        s = np.asarray(d) @ w
    lo, hi = (float(s.min()), float(s.max())) if isinstance(s, np.ndarray) else (min(s), max(s))
    if lo >= -sin_tol:
        return "3d-h", {"direction": w}, None
    if hi <= sin_tol:
        return "3d-h", {"direction": -w}, None
    return confirm_empty(d, sin_tol)  # axes close to each other fix their plane poorly


def _pinned_by_three(axes: list, sin_tol: float) -> bool:
    """Whether the first two axes and another are too far from coplanar for
    any plane to pass within the tolerance of all three: axes all within
    ``sin_tol`` of a plane have triple products of at most
    ``3 sin_tol (1 + sin_tol)``, so a larger one proves that the fitted plane
    misses one (3d-i) without the fit. ``axes``: (3,) arrays or tuples."""
    n = cross3(tuple(axes[0]), tuple(axes[1]))
    bound = 3.0 * sin_tol * (1.0 + sin_tol)
    if len(axes) > _PAIRS_PLAIN:
        return float(np.abs(np.array(axes[2:]) @ np.array(n)).max()) > bound
    return any(abs(dot3(n, tuple(u))) > bound for u in axes[2:])
