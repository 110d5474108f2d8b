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


def in_triangles(tri2d: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Which points q (p, 2) lie in some 2-D triangle of tri2d (k, 3, 2)."""
    a, b, c = tri2d[:, 0], tri2d[:, 1], tri2d[:, 2]
    v0, v1 = b - a, c - a
    den = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]                # (k,)
    ok = np.abs(den) > BARYCENTRIC_EPS ** 2
    d = q[:, None, :] - a[None, :, :]                               # (p, k, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (d[..., 0] * v1[:, 1] - d[..., 1] * v1[:, 0]) / den
        v = (v0[:, 0] * d[..., 1] - v0[:, 1] * d[..., 0]) / den
    eps = BARYCENTRIC_EPS
    inside = ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)
    return inside.any(axis=1)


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
