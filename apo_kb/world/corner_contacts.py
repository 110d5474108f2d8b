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


def edges_across_edges(mine, theirs, dt: float, angle_deg: float) -> list[tuple]:
    """Where a crease of one polyhedron crosses a crease of the other (edge to
    edge contacts, a bar laid across a ridge at an angle): ``(my face, their
    face, normal)`` for each crossing, the normal ``their edge x my edge``
    turned out of the other object's faces.

    Parameters
    ----------
    mine, theirs : list of (GlobalSurface, (k, 3, 3) float)
        The two objects' flat surfaces with their world triangles, those in no
        other contact.

    A crease is an edge two faces share at an angle (more than the tolerance).
    Two touch where the segments pass within ``dt`` of each other at points
    inside both (ends are corners: :func:`corners_on_faces`), not parallel
    within the tolerance, and the normal leaves both objects' faces at the
    crease (one points out of one object and into the other).
    """
    a_edges, b_edges = _creases(mine, angle_deg), _creases(theirs, angle_deg)
    if not a_edges or not b_edges:
        return []
    out = []
    sin_tol = math.sin(math.radians(angle_deg))
    for p0, p1, a_faces, a_out in a_edges:
        for q0, q1, b_faces, b_out in b_edges:
            u, v = p1 - p0, q1 - q0
            n = np.cross(v, u)
            length = float(np.linalg.norm(n))
            if length <= sin_tol * float(np.linalg.norm(u) * np.linalg.norm(v)):
                continue  # parallel creases touch along a line or not at all: faces decide
            n /= length
            s, t = _closest(p0, u, q0, v)
            ends_a, ends_b = dt / float(np.linalg.norm(u)), dt / float(np.linalg.norm(v))
            if not (ends_a < s < 1.0 - ends_a and ends_b < t < 1.0 - ends_b):
                continue
            gap = (p0 + s * u) - (q0 + t * v)
            if float(np.linalg.norm(gap)) > dt:
                continue
            if float(n @ b_out) < 0:
                n = -n
            if float(n @ a_out) >= 0:  # my faces at the crease must face theirs
                continue
            out.append((a_faces[0], b_faces[0], n))
    return out


def _creases(surfaces, angle_deg: float) -> list[tuple]:
    """The edges two flat faces share at more than the angle: ``(start, end,
    the two faces, the sum of their outward normals)``."""
    cos_tol = math.cos(math.radians(angle_deg))
    by_key: dict[tuple, list] = {}
    for s, tri in surfaces:
        t = np.asarray(tri, float)
        ends = np.stack([t, np.roll(t, -1, axis=1)], axis=2).reshape(-1, 2, 3)
        keys = [tuple(sorted((tuple(np.round(a, 6)), tuple(np.round(b, 6))))) for a, b in ends]
        seen: dict[tuple, int] = {}
        for k in keys:
            seen[k] = seen.get(k, 0) + 1
        for k, (a, b) in zip(keys, ends):
            if seen[k] == 1:  # on the face's outline, not a diagonal of its triangles
                by_key.setdefault(k, []).append((s, a, b))
    out = []
    for entries in by_key.values():
        if len(entries) != 2:
            continue
        (s1, a, b), (s2, _, _) = entries
        n1, n2 = np.asarray(s1.params["normal"], float), np.asarray(s2.params["normal"], float)
        if float(n1 @ n2) < cos_tol:
            out.append((a, b, (s1, s2), n1 + n2))
    return out


def _closest(p0, u, q0, v) -> tuple[float, float]:
    """Parameters ``(s, t)`` of the closest points of the lines ``p0 + s u`` and
    ``q0 + t v`` (not parallel)."""
    w = p0 - q0
    a, b, c = float(u @ u), float(u @ v), float(v @ v)
    d, e = float(u @ w), float(v @ w)
    den = a * c - b * b
    return (b * e - c * d) / den, (a * e - b * d) / den
