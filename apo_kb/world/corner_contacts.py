"""Edges and corners of polyhedra touching faces (edge-face and vertex-face
contacts): where one object's flat faces meet a flat face of the other with an
edge or a corner, not a face."""

from __future__ import annotations

import numpy as np

from ..geometry.vectors import plane_basis_from_normal
from .contact_pairs import in_triangles

__all__ = ["corner_on_face", "touch_kind"]


def corner_on_face(tri, face, ftri, dt):
    """Where a polyhedron's flat faces touch a plane face with an edge or a
    corner: the corners and the points of the edges within ``dt`` of it (in
    front or behind: observation noise) that lie inside the face, while no
    corner over the face lies farther behind it.

    Parameters
    ----------
    tri : (k, 3, 3) float
        The other object's flat-face triangles, world frame.
    face : GlobalSurface
        A plane surface (world frame).
    ftri : (f, 3, 3) float
        Its triangles.

    Returns
    -------
    (kind, touching, height) or None
        ``line`` when the touching points spread along an edge (more than
        ``dt``), else ``point``; touching : (t, 3) float; height : (t,) float,
        their distance in front of the face.
    """
    n, p0 = face.params["normal"], face.params["point"]
    points = tri.reshape(-1, 3)
    h = (points - p0) @ n
    if not (np.abs(h) <= dt).any():
        return None
    e1, e2 = plane_basis_from_normal(n)
    to2d = np.stack([e1, e2], axis=1)
    over = in_triangles(ftri @ to2d, points @ to2d)
    if (over & (h < -dt)).any():  # the polyhedron reaches behind the face: no touching
        return None
    # Edges lying along the face may cross it between corners that do not (a
    # ridge under a plate): their points, a tolerance apart.
    ends = np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).reshape(-1, 2, 3)
    eh = (ends - p0) @ n
    flat = (np.abs(eh) <= dt).all(axis=1)
    samples = [points[np.abs(h) <= dt]]
    for a, b in ends[flat]:
        k = int(min(np.ceil(np.linalg.norm(b - a) / dt), _EDGE_SAMPLES)) + 1
        samples.append(a + np.linspace(0.0, 1.0, k)[:, None] * (b - a))
    cand = np.vstack(samples)
    touching = cand[in_triangles(ftri @ to2d, cand @ to2d)]
    if len(touching) == 0:
        return None
    return touch_kind(touching, dt), touching, (touching - p0) @ n


def touch_kind(touching, dt) -> str:
    """``line`` for points (t, 3) spread more than ``dt``, else ``point``."""
    spread = touching - touching.mean(axis=0)
    extent = 2.0 * float(np.sqrt(np.einsum("ij,ij->i", spread, spread).max()))
    return "line" if extent > dt else "point"


#: The most points looked at along one edge.
_EDGE_SAMPLES = 512
