"""Edges and corners of polyhedra touching faces (edge-face and vertex-face
contacts): where one object's flat faces meet a flat face of the other with an
edge or a corner, not a face."""

from __future__ import annotations

import math

import numpy as np

from ..geometry.vectors import plane_basis_from_normal
from .contact_pairs import in_triangles

__all__ = ["corners_on_faces", "corner_on_face", "touch_kind"]


def corners_on_faces(faces, edges, dt: float, angle_deg: float) -> list[tuple]:
    """Where the flat faces ``edges`` of one object touch the flat faces
    ``faces`` of the other with an edge or a corner: ``(face, its toucher,
    kind)`` for each face touched, ``kind`` ``line`` or ``point``.

    Parameters
    ----------
    faces, edges : list of (GlobalSurface, (k, 3, 3) float)
        Flat surfaces with their world triangles.

    Only a face turned toward a face touches it with its edges (a face turned
    the same way lies behind it: a plug flush in its plate); only pairs with a
    corner near the face's plane and boxes that meet are looked at; and a point
    behind a face touches it only if no other face has it less far behind (a
    corner sunk a little into a box's top, near its side).
    """
    if not faces or not edges:
        return []
    facing = math.sin(math.radians(angle_deg))
    points = np.vstack([t.reshape(-1, 3) for _, t in edges])
    owner = np.repeat(np.arange(len(edges)), [t.shape[0] * 3 for _, t in edges])
    boxes = np.array([[t.reshape(-1, 3).min(axis=0), t.reshape(-1, 3).max(axis=0)] for _, t in edges])
    hits = []  # (face, toucher, touching points, their heights)
    for face, ftri in faces:
        lo, hi = ftri.reshape(-1, 3).min(axis=0) - dt, ftri.reshape(-1, 3).max(axis=0) + dt
        near = np.zeros(len(edges), dtype=bool)
        near[owner[np.abs((points - face.params["point"]) @ face.params["normal"]) <= dt]] = True
        near &= ((boxes[:, 0] <= hi) & (boxes[:, 1] >= lo)).all(axis=1)
        for k in np.flatnonzero(near).tolist():
            s, t = edges[k]
            if float(s.params["normal"] @ face.params["normal"]) < -facing:
                h = corner_on_face(t, face, ftri, dt)
                if h is not None:
                    hits.append((face, s, h[1], np.minimum(h[2], 0.0)))
    best: dict[bytes, float] = {}  # each point's least depth behind a face it touches
    for _, _, pts, depth in hits:
        for key, v in zip(map(bytes, np.round(pts, 6)), depth.tolist()):
            best[key] = max(best.get(key, -np.inf), v)
    per_face: dict[int, tuple] = {}
    for face, s, pts, depth in hits:
        keep = np.array([v >= best[k] for k, v in zip(map(bytes, np.round(pts, 6)), depth.tolist())])
        if keep.any() and (id(face) not in per_face or keep.sum() > len(per_face[id(face)][2])):
            per_face[id(face)] = (face, s, pts[keep])
    return [(face, s, touch_kind(pts, dt)) for face, s, pts in per_face.values()]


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
