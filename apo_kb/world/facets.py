"""Points on a surface's facets: whether a point found on a global surface's
equation lies on the part of it that the object has (a cradle's half, a
groove's arc), in 3-D within the distance tolerance or in a face's plane."""

from __future__ import annotations

import numpy as np

from ..geometry.vectors import cross_rows
from ..tolerances import BARYCENTRIC_EPS

__all__ = ["on_facets", "near_facets", "in_triangles"]


def on_facets(tri: np.ndarray, x: np.ndarray, dt: float) -> bool:
    """Whether point ``x`` (3,) lies within ``dt`` of some triangle of ``tri``
    (k, 3, 3): off its plane by at most ``dt`` and, in the plane, outside it by
    at most ``dt`` (measured across the nearest edge's side)."""
    reach = np.linalg.norm(tri - tri.mean(axis=1, keepdims=True), axis=2).max(axis=1) + dt
    near = tri[np.linalg.norm(tri.mean(axis=1) - x, axis=1) <= reach]
    if not len(near):
        return False
    a, b, c = near[:, 0], near[:, 1], near[:, 2]
    n = cross_rows(b - a, c - a)
    area2 = np.sqrt(np.einsum("ij,ij->i", n, n))                   # twice the area
    ok = area2 > BARYCENTRIC_EPS
    n = n[ok] / area2[ok, None]
    a, b, c, area2 = a[ok], b[ok], c[ok], area2[ok]
    off = np.abs(np.einsum("ij,ij->i", x - a, n))
    # barycentric coordinates of x's projection: signed areas over the whole
    bary = np.stack([np.einsum("ij,ij->i", cross_rows(q - x, r - x), n) for q, r in ((b, c), (c, a), (a, b))],
                    axis=1) / area2[:, None]
    edge = np.stack([np.linalg.norm(c - b, axis=1), np.linalg.norm(a - c, axis=1), np.linalg.norm(b - a, axis=1)],
                    axis=1)
    outside = np.max(-bary * area2[:, None] / edge, axis=1)        # distance beyond the farthest-out edge
    return bool(((off <= dt) & (outside <= dt)).any())


def in_triangles(tri2d: np.ndarray, q: np.ndarray, slack: float = 0.0) -> np.ndarray:
    """Which points q (p, 2) lie in some 2-D triangle of tri2d (k, 3, 2), or
    within ``slack`` of one (measured to its nearest side)."""
    a, b, c = tri2d[:, 0], tri2d[:, 1], tri2d[:, 2]
    v0, v1 = b - a, c - a
    den = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]                # (k,)
    ok = np.abs(den) > BARYCENTRIC_EPS ** 2
    d = q[:, None, :] - a[None, :, :]                               # (p, k, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (d[..., 0] * v1[:, 1] - d[..., 1] * v1[:, 0]) / den
        v = (v0[:, 0] * d[..., 1] - v0[:, 1] * d[..., 0]) / den
    eps = BARYCENTRIC_EPS
    inside = (ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)).any(axis=1)
    if slack > 0.0 and not inside.all() and ok.any():
        tri2d = tri2d[ok]
        out = np.flatnonzero(~inside)
        lo, hi = tri2d.min(axis=(0, 1)) - slack, tri2d.max(axis=(0, 1)) + slack
        out = out[((q[out] >= lo) & (q[out] <= hi)).all(axis=1)]
        step = max(1, _PAIRS // len(tri2d))  # points a chunk: memory bounded by the pairs
        for i in range(0, len(out), step):
            part = out[i:i + step]
            inside[part] = _side_distance(tri2d, q[part]).min(axis=1) <= slack
    return inside


#: Point-triangle pairs measured at once.
_PAIRS = 1 << 16


def _side_distance(tri2d: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance (p, k) from each point q (p, 2) to the nearest side of each 2-D
    triangle of tri2d (k, 3, 2)."""
    a, b = tri2d, np.roll(tri2d, -1, axis=1)                        # (k, 3, 2) the sides
    ab = b - a
    w = q[:, None, None, :] - a[None]                               # (p, k, 3, 2)
    t = np.clip(np.einsum("pksj,ksj->pks", w, ab) / np.maximum(np.einsum("ksj,ksj->ks", ab, ab), 1e-300),
                0.0, 1.0)
    off = w - t[..., None] * ab[None]
    return np.sqrt(np.einsum("pksj,pksj->pks", off, off)).min(axis=2)


def near_facets(tri: np.ndarray, pts: np.ndarray, dt: float) -> np.ndarray:
    """Which points (p, 3) lie within ``dt`` of the sphere round some triangle
    of ``tri`` (k, 3, 3) (its centroid's reach to its farthest vertex): what
    :func:`on_facets` needs, for many points at once, so that it runs only
    where it can pass."""
    from scipy.spatial import cKDTree  # heavy: only crease contacts on round surfaces need it

    if not len(tri) or not len(pts):
        return np.zeros(len(pts), dtype=bool)
    centre = tri.mean(axis=1)
    reach = np.linalg.norm(tri - centre[:, None, :], axis=2).max(axis=1) + dt
    k = min(8, len(tri))
    d, i = cKDTree(centre).query(pts, k=k, distance_upper_bound=float(reach.max()))
    d, i = d.reshape(len(pts), k), i.reshape(len(pts), k)
    found = i < len(tri)
    # the nearest few centroids, each against its own triangle's reach; a
    # point that only a far centroid's large triangle reaches is kept too
    close = found & (d <= reach[np.minimum(i, len(tri) - 1)])
    return close.any(axis=1) | found.all(axis=1)
