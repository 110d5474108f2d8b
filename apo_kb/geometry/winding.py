"""The generalized winding number of a triangle soup: inside or outside, for
meshes that are not closed yet."""

from __future__ import annotations

import numpy as np

__all__ = ["winding_numbers"]


def winding_numbers(triangles, points, chunk: int = 2_000_000) -> np.ndarray:
    """The generalized winding number (Jacobson et al. 2013) of triangles
    (n, 3, 3) at points (k, 3): about 1 inside a closed outward mesh, 0
    outside, and well defined for open and non-manifold meshes; the sum of
    the triangles' solid angles (Van Oosterom and Strackee) over 4 pi."""
    out = np.zeros(len(points))
    step = max(1, chunk // max(len(triangles), 1))
    for s in range(0, len(points), step):
        p = points[s:s + step]
        a = triangles[None, :, 0] - p[:, None]
        b = triangles[None, :, 1] - p[:, None]
        c = triangles[None, :, 2] - p[:, None]
        la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
        det = np.einsum("kij,kij->ki", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("kij,kij->ki", a, b) * lc + np.einsum("kij,kij->ki", b, c) * la
               + np.einsum("kij,kij->ki", c, a) * lb)
        out[s:s + step] = 2.0 * np.arctan2(det, den).sum(axis=1) / (4.0 * np.pi)
    return out
