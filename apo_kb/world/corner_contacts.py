"""Edges and corners of polyhedra touching faces (edge-face and vertex-face
contacts): where one object's flat faces meet a flat face of the other with an
edge or a corner, not a face."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import cross_rows, plane_basis_from_normal
from .facets import in_triangles

__all__ = ["corners_on_faces", "corner_on_face", "touch_kind", "edges_across_edges", "creases", "Creases"]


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
                h = corner_on_face(t, face, ftri, dt, facing)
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


def corner_on_face(tri, face, ftri, dt, sine=0.0):
    """Where a polyhedron's flat faces touch a plane face with an edge or a
    corner: the corners and the points of the edges within ``dt`` of it (in
    front or behind: observation noise) that lie inside the face and from which
    the polyhedron's face turns away from it, while no corner over the face
    lies farther behind it.

    Parameters
    ----------
    tri : (k, 3, 3) float
        The other object's flat-face triangles, world frame.
    face : GlobalSurface
        A plane surface (world frame).
    ftri : (f, 3, 3) float
        Its triangles.
    sine : float
        How far the polyhedron's face may turn toward the plane from a touching
        point, the sine of the angle tolerance.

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
    flat = np.flatnonzero((np.abs(eh) <= dt).all(axis=1))
    corners = np.flatnonzero(np.abs(h) <= dt)
    samples, source = [points[corners]], [np.full(len(corners), -1)]
    for j in flat.tolist():
        a, b = ends[j]
        k = int(min(np.ceil(np.linalg.norm(b - a) / dt), _EDGE_SAMPLES)) + 1
        samples.append(a + np.linspace(0.0, 1.0, k)[:, None] * (b - a))
        source.append(np.full(k, j))
    cand, source = np.vstack(samples), np.concatenate(source)
    vertex = np.concatenate([corners, np.zeros(len(source) - len(corners), dtype=int)])
    inside = in_triangles(ftri @ to2d, cand @ to2d)
    cand, source, vertex = cand[inside], source[inside], vertex[inside]
    touching = cand[_turns_away(tri, cand, source, vertex, n, sine)]
    if len(touching) == 0:
        return None
    return touch_kind(touching, dt), touching, (touching - p0) @ n


def _turns_away(tri, points, edge, vertex, n, sine):
    """Which touching points of a face meet the plane of normal ``n`` from in
    front only: every corner of every triangle through the point lies in front
    of the plane through it, or behind by at most ``sine`` times its distance.

    Parameters
    ----------
    tri : (k, 3, 3) float
        The face's coplanar triangles.
    points : (p, 3) float
        Points on their edges.
    edge : (p,) int
        The edge (``3 triangle + side``) each point lies along, or -1 for a
        corner, ``vertex`` (p,) int the corner's index in ``tri``'s corners.

    Near the point the face is the triangles through it, so this is the face
    lying in front of the plane there, the plane a supporting one. A plate
    across a ridge at an angle has its bottom corner or edge on the ridge's top
    edge, within the distance tolerance of the ridge's sloping faces; the plate
    runs on behind them, so it touches the crest, not the slopes.
    """
    m = cross_rows(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    m = m[np.argmax(np.einsum("ij,ij->i", m, m))]
    g = n - (n @ m) / (m @ m) * m       # the plane's slope along the face
    if not len(points) or float(np.linalg.norm(g)) <= sine:  # parallel: every point is as near
        return np.ones(len(points), dtype=bool)
    ids = _corner_ids(tri)                                       # (k, 3)
    side = np.sort(np.stack([ids, np.roll(ids, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    # the triangles through each point: those with its corner, or its edge
    point, through = [], []
    corner = np.where(edge < 0, ids.ravel()[vertex], -1)
    for i in np.unique(np.where(edge < 0, -1 - corner, edge)).tolist():
        if i < 0:
            mine, tris = np.flatnonzero(corner == -1 - i), np.flatnonzero((ids == -1 - i).any(axis=1))
        else:
            mine, tris = np.flatnonzero(edge == i), np.flatnonzero((side == side[i]).all(axis=1)) // 3
        point.append(np.repeat(mine, len(tris)))
        through.append(np.tile(tris, len(mine)))
    point, through = np.concatenate(point), np.concatenate(through)
    rel = tri[through] - points[point][:, None, :]                  # (pairs, 3, 3)
    fine = (rel @ g >= -sine * np.linalg.norm(rel, axis=2)).all(axis=1)
    ok = np.ones(len(points), dtype=bool)
    np.logical_and.at(ok, point, fine)
    return ok


def _corner_ids(tri):
    """One id for each distinct corner position of ``tri`` (k, 3, 3): (k, 3) int."""
    size = float(np.ptp(tri.reshape(-1, 3), axis=0).max()) or 1.0
    key = np.round(tri.reshape(-1, 3) / (1e-9 * size)).astype(np.int64)
    return np.unique(key, axis=0, return_inverse=True)[1].reshape(-1, 3)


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
    mine, theirs : Creases
        The two objects' creases (:func:`creases`), those in no other contact.

    Two creases touch where the segments pass within ``dt`` of each other at
    points inside both (ends are corners: :func:`corners_on_faces`), not
    parallel within the tolerance, and the normal leaves both objects' faces
    at the crease (one points out of one object and into the other). All
    pairs at once.
    """
    if not len(mine.start) or not len(theirs.start):
        return []
    p0, u, q0, v = mine.start[:, None], mine.vector[:, None], theirs.start[None], theirs.vector[None]
    ub, vb = np.broadcast_arrays(u, v)  # (mine, theirs, 3)
    n = cross_rows(vb.reshape(-1, 3), ub.reshape(-1, 3)).reshape(ub.shape)
    length = np.sqrt(np.einsum("ijk,ijk->ij", n, n))
    lu, lv = np.sqrt(np.einsum("ijk,ijk->ij", u, u)), np.sqrt(np.einsum("ijk,ijk->ij", v, v))
    crossing = length > math.sin(math.radians(angle_deg)) * lu * lv  # parallel ones: faces decide
    w = p0 - q0
    a, b, c = lu * lu, np.einsum("ijk,ijk->ij", u, v), lv * lv
    d, e = np.einsum("ijk,ijk->ij", u, w), np.einsum("ijk,ijk->ij", v, w)
    den = np.where(crossing, a * c - b * b, 1.0)
    s, t = (b * e - c * d) / den, (a * e - b * d) / den
    inside = (s > 0.0) & (s < 1.0) & (t > 0.0) & (t < 1.0)
    gap = (p0 + s[..., None] * u) - (q0 + t[..., None] * v)
    near = np.einsum("ijk,ijk->ij", gap, gap) <= dt * dt
    out = []
    cos = math.cos(math.radians(angle_deg))
    for i, j in zip(*np.nonzero(crossing & inside & near)):
        normal = n[i, j] / length[i, j]
        if float(normal @ theirs.out[j]) < 0:
            normal = -normal
        if float(normal @ mine.out[i]) >= 0:  # my faces at the crease turn away from theirs
            continue
        if (theirs.convex[j] and not _in_fan(normal, theirs.faces[j], cos)
                or mine.convex[i] and not _in_fan(-normal, mine.faces[i], cos)):
            continue
        out.append((mine.faces[i][0], theirs.faces[j][0], normal))
    return out


def _in_fan(n, faces, cos: float) -> bool:
    """Whether the unit vector ``n``, across a convex crease, lies between the
    outward normals of its two faces, or within the angle (``cos`` its cosine)
    of one: the directions in which the crease can touch another body. A box's
    edge passing within the tolerance of a ridge's crest, at a slant the
    ridge's faces do not span, passes the crest by; it touches elsewhere."""
    f1, f2 = (np.asarray(f.params["normal"], float) for f in faces)
    p1, p2, c = float(n @ f1), float(n @ f2), float(f1 @ f2)
    if max(p1, p2) >= cos:
        return True
    a, b = p1 - c * p2, p2 - c * p1  # n's coordinates along f1 and f2, times 1 - c^2 > 0
    return a >= 0.0 and b >= 0.0


@dataclass(frozen=True)
class Creases:
    """Edges two flat faces of an object share at an angle, world frame.

    Attributes
    ----------
    start, vector : (e, 3) float
        Each crease as ``start + s vector``, ``0 <= s <= 1``.
    faces : tuple of (GlobalSurface, GlobalSurface)
        The two faces at each.
    out : (e, 3) float
        The sum of their outward normals.
    convex : (e,) bool
        Where the faces meet as a box's edge does (not a V-groove's bottom).
    """

    start: np.ndarray
    vector: np.ndarray
    faces: tuple
    out: np.ndarray
    convex: np.ndarray

    def without(self, busy: set) -> "Creases":
        """The creases neither of whose faces' ids is in ``busy``."""
        keep = [k for k, (f, g) in enumerate(self.faces) if id(f) not in busy and id(g) not in busy]
        return Creases(self.start[keep], self.vector[keep], tuple(self.faces[k] for k in keep), self.out[keep],
                       self.convex[keep])


def creases(obj, kinds: tuple, angle_deg: float) -> Creases:
    """An object's creases in the world: its body's (found once a body,
    ``Body.creases``) moved by its pose."""
    start, vector, faces, out, convex = obj.body.creases(kinds, angle_deg)
    t = obj.object2world
    r = t[:3, :3]
    surfaces = obj.world_surfaces
    return Creases(start @ r.T + t[:3, 3], vector @ r.T,
                   tuple((surfaces[i], surfaces[j]) for i, j in faces.tolist()), out @ r.T, convex)
