"""The corners of a full-dimensional admissible region (3d-f): the extreme rays
of the cone ``C = {x : d_i . x >= 0}``, in order around it.

The cone is cut with a plane ``w . x = 1`` whose normal ``w``, the directions'
mean, lies inside their positive hull: every ray of ``C`` meets that plane, so
the cut is a bounded polygon whatever part of the sphere the region covers. (A
region's corner can lie 90 degrees from its centre: when the centre is a
combination of two directions, the ray along their cross product can be
admissible, and the plane normal to the centre meets it at infinity.) About the
point ``x0`` on the centre's ray each constraint is a half-plane
``c_i + a_i u + b_i v >= 0`` with ``c_i > 0``, the polygon's edges are the
vertices of the convex hull of the dual points ``-(a_i, b_i) / c_i``, and the
corner between the edges of two consecutive hull vertices ``i, j`` is the ray
``+-(d_i x d_j)`` on the side of ``w``. O(g log g) for g directions.
"""

from __future__ import annotations

import math

import numpy as np

from .vectors import cross_rows, dot3, plane_basis_from_normal, plane_basis_plain, row_norms

__all__ = ["polygon_corners"]

#: Up to this many directions the hull is a monotone chain in plain floats
#: (numpy's and qhull's cost per call is more than the arithmetic).
_PLAIN_HULL = 64


def polygon_corners(d, centre, tol: float) -> np.ndarray:
    """Corner directions of a full-dimensional region, in order around it.

    Parameters
    ----------
    d : (g, 3) float, or g rows as sequences
        Unit directions that span space, with a common margin: some direction
        (``centre``) makes a positive angle with each.
    centre : (3,) float or sequence
        A unit direction strictly inside the region.
    tol : float
        Corners closer than this many degrees are merged.

    Returns
    -------
    corners : (k, 3) float
        Unit extreme rays of the cone, consecutive ones adjacent on the
        region's boundary.
    """
    if len(d) > _PLAIN_HULL:
        rays = _corners_qhull(np.asarray(d, dtype=float), np.asarray(centre, dtype=float))
        if rays is not None:
            return np.array(_merged(rays.tolist(), tol)).reshape(-1, 3)
    rows = d.tolist() if isinstance(d, np.ndarray) else d
    centre = centre.tolist() if isinstance(centre, np.ndarray) else centre
    return np.array(_merged(_corners_plain(rows, centre), tol)).reshape(-1, 3)


def _corners_plain(rows: list, centre) -> list[tuple]:
    """The extreme rays of :func:`polygon_corners` in plain floats, unmerged."""
    sx, sy, sz = map(sum, zip(*rows))
    k = 1.0 / math.sqrt(sx * sx + sy * sy + sz * sz)
    w = (sx * k, sy * k, sz * k)
    s = 1.0 / dot3(w, centre)
    p, q, r = centre[0] * s, centre[1] * s, centre[2] * s
    (a1, b1, c1), (a2, b2, c2) = plane_basis_plain(w)
    dual = []
    for i, (x, y, z) in enumerate(rows):
        c = p * x + q * y + r * z
        dual.append((-(a1 * x + b1 * y + c1 * z) / c, -(a2 * x + b2 * y + c2 * z) / c, i))
    hull = _hull_ccw(dual)
    rays = []
    wx, wy, wz = w
    for i, j in zip(hull, hull[1:] + hull[:1]):
        (a, b, c), (x, y, z) = rows[i], rows[j]
        x, y, z = b * z - c * y, c * x - a * z, a * y - b * x
        k = math.sqrt(x * x + y * y + z * z)
        if k > 0.0:
            k = (1.0 if x * wx + y * wy + z * wz > 0.0 else -1.0) / k
            rays.append((x * k, y * k, z * k))
    return rays


def _hull_ccw(points: list) -> list[int]:
    """Indices (the points' third entries) of the convex hull's vertices of 2-D
    points ``(u, v, index)``, counter-clockwise, collinear ones left out
    (Andrew's monotone chain)."""
    pts = sorted(points)
    if len(pts) < 3:
        return [p[2] for p in pts]
    out: list = []
    for seq in (pts, pts[::-1]):
        start = len(out)
        for p in seq:
            u, v, _ = p
            while len(out) - start >= 2:
                (au, av, _), (bu, bv, _) = out[-2], out[-1]
                if (bu - au) * (v - av) - (bv - av) * (u - au) > 0.0:
                    break
                out.pop()
            out.append(p)
        out.pop()  # each chain's last point starts the other
    return [p[2] for p in out]


def _corners_qhull(d: np.ndarray, centre: np.ndarray) -> np.ndarray | None:
    """The unmerged rays of :func:`polygon_corners` from qhull; ``None`` where
    qhull refuses the dual points (nearly collinear)."""
    from scipy.spatial import ConvexHull  # heavy: only many directions need it

    w = d.sum(axis=0)
    w /= math.sqrt(float(w @ w))
    x0 = centre / float(w @ centre)
    e1, e2 = plane_basis_from_normal(w)
    c = d @ x0
    try:
        hull = ConvexHull(np.stack([-(d @ e1) / c, -(d @ e2) / c], axis=1))
    except Exception:  # qhull's errors for flat input: the monotone chain decides
        return None
    i = hull.vertices  # counter-clockwise
    rays = cross_rows(d[i], d[np.roll(i, -1)])
    lens = row_norms(rays)
    ok = lens > 0.0
    rays = rays[ok] / lens[ok, None]
    return rays * np.where(rays @ w > 0.0, 1.0, -1.0)[:, None]


def _merged(rays: list, tol: float) -> list:
    """Consecutive rays (in order around the region) closer than ``tol``
    degrees merged into the first; the last into the first, too."""
    cos_tol = math.cos(math.radians(tol))
    keep: list = []
    for r in rays:
        if not keep or dot3(r, keep[-1]) < cos_tol:
            keep.append(r)
    if len(keep) > 1 and dot3(keep[-1], keep[0]) >= cos_tol:
        keep.pop()
    return keep
