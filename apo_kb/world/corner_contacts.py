"""Edges and corners of polyhedra touching faces (edge-face and vertex-face
contacts): where one object's flat faces meet a flat face of the other with an
edge or a corner, not a face."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import cross_rows, fan_coordinates, plane_basis_from_normal, unit_rows
from .contact_pairs import FLAT_KINDS
from .facets import in_triangles

__all__ = ["corners_on_faces", "corner_on_face", "touch_kind", "edges_across_edges", "creases", "Creases"]


def corners_on_faces(faces, toucher, surfaces, dt: float, angle_deg: float) -> list[tuple]:
    """Where the flat faces ``surfaces`` of the object ``toucher`` touch the
    flat faces ``faces`` of the other with an edge or a corner: ``(face, its
    toucher's surface, kind)`` for each face touched, ``kind`` ``line`` or
    ``point``.

    Parameters
    ----------
    faces : list of (GlobalSurface, (k, 3, 3) float)
        Flat surfaces with their world triangles.
    toucher : SceneObject
        The other object: its world mesh is each point's neighbourhood.
    surfaces : list of GlobalSurface
        Its flat surfaces to look at.

    Only pairs with a corner near the face's plane and boxes that meet are
    looked at; a point touches only where the solid near it lies in front of
    the face's plane (:func:`corner_on_face`), so a face turned the same way as
    the face does not touch it (a plug flush in its plate), but its rim may (a
    cone tilted on its base's rim, the base turned up); and a point behind a
    face touches it only if no other face has it less far behind (a corner
    sunk a little into a box's top, near its side).
    """
    if not faces or not surfaces:
        return []
    sine = math.sin(math.radians(angle_deg))
    mesh = _Mesh.of(toucher)
    rim = toucher.body.bordering(FLAT_KINDS)
    edges = [(s, np.flatnonzero(toucher.body.tri_surface == s.index)) for s in surfaces]
    points = np.vstack([mesh.vertices[mesh.triangles[rows]].reshape(-1, 3) for _, rows in edges])
    owner = np.repeat(np.arange(len(edges)), [len(rows) * 3 for _, rows in edges])
    split = np.cumsum([len(rows) * 3 for _, rows in edges])[:-1]
    boxes = np.array([[x.min(axis=0), x.max(axis=0)] for x in np.split(points, split)])
    hits = []  # (face, toucher, touching points, their heights)
    for face, ftri in faces:
        lo, hi = ftri.reshape(-1, 3).min(axis=0) - dt, ftri.reshape(-1, 3).max(axis=0) + dt
        near = np.zeros(len(edges), dtype=bool)
        near[owner[np.abs((points - face.params["point"]) @ face.params["normal"]) <= dt]] = True
        near &= ((boxes[:, 0] <= hi) & (boxes[:, 1] >= lo)).all(axis=1)
        for k in np.flatnonzero(near).tolist():
            s, rows = edges[k]
            # A face turned away touches only at a corner whose other faces
            # turn toward: a flat one of those is looked at itself, a round one
            # (a cone's side at its base's rim) only through this face.
            if float(s.params["normal"] @ face.params["normal"]) >= -sine and not rim[s.index]:
                continue
            h = corner_on_face(mesh, rows, face, ftri, dt, sine)
            if h is not None:
                hits.append((face, s, h[1], np.minimum(h[2], 0.0)))
    return [(face, s, touch_kind(pts, dt)) for face, s, pts in _nearest_faces(hits, dict(
        (id(f), t) for f, t in faces), dt)]


def _nearest_faces(hits, triangles: dict, dt: float) -> list[tuple]:
    """Each face's touching points that touch no other face less deeply, and
    for each face its toucher with the most: ``(face, toucher, points)``.

    A point on the edge between two faces that meet convexly (each behind the
    other's plane: a ridge's crest) touches the edge, not both faces: it is
    kept for the first only, so that a corner resting on a ridge's crest is
    one touch, not two of the slopes' normals (at a V-groove's bottom, where
    the faces meet concavely, it touches both).
    """
    best: dict[bytes, float] = {}  # each point's least depth behind a face it touches
    for _, _, pts, depth in hits:
        for key, v in zip(map(bytes, np.round(pts, 6)), depth.tolist()):
            best[key] = max(best.get(key, -np.inf), v)
    claimed: dict[bytes, object] = {}
    convex: dict[tuple, bool] = {}  # face pairs, looked at once
    per_face: dict[int, tuple] = {}
    for face, s, pts, depth in hits:
        keys = list(map(bytes, np.round(pts, 6)))
        for f in {id(claimed[k]): claimed[k] for k in keys if k in claimed and claimed[k] is not face}.values():
            convex.setdefault((id(f), id(face)), _convex_pair(f, face, triangles, dt))
        keep = np.array([v >= best[k] and (k not in claimed or claimed[k] is face
                                           or not convex[id(claimed[k]), id(face)])
                         for k, v in zip(keys, depth.tolist())])
        for k in np.array(keys, dtype=object)[keep].tolist():
            claimed.setdefault(k, face)
        if keep.any() and (id(face) not in per_face or keep.sum() > len(per_face[id(face)][2])):
            per_face[id(face)] = (face, s, pts[keep])
    return list(per_face.values())


def _convex_pair(f, g, triangles: dict, dt: float) -> bool:
    """Whether plane faces ``f`` and ``g`` of one object each lie behind the
    other's plane (within ``dt``): they meet convexly, as a ridge's slopes."""
    def behind(a, b):
        pts = triangles[id(b)].reshape(-1, 3)
        return float(((pts - a.params["point"]) @ a.params["normal"]).max()) <= dt

    return behind(f, g) and behind(g, f)


def corner_on_face(mesh, rows, face, ftri, dt, sine=0.0):
    """Where a flat face of a solid touches a plane face with an edge or a
    corner: its corners and the points of its edges within ``dt`` of the plane
    (in front or behind: observation noise) that lie inside the face and where
    the solid lies in front of the plane, while no corner of it over the face
    lies farther behind.

    Parameters
    ----------
    mesh : _Mesh
        The solid's world mesh.
    rows : (k,) int
        The triangles of its flat face.
    face : GlobalSurface
        A plane surface (world frame).
    ftri : (f, 3, 3) float
        Its triangles.
    sine : float
        How far the solid may turn toward the plane from a touching point, the
        sine of the angle tolerance.

    Returns
    -------
    (kind, touching, height) or None
        ``line`` when the touching points spread along an edge (more than
        ``dt``), else ``point``; touching : (t, 3) float; height : (t,) float,
        their distance in front of the face.
    """
    n, p0 = face.params["normal"], face.params["point"]
    ids = mesh.triangles[rows].reshape(-1)
    points = mesh.vertices[ids]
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
    sides = (3 * rows[:, None] + np.arange(3)).reshape(-1)
    a, b = points, mesh.vertices[mesh.triangles[rows][:, [1, 2, 0]].reshape(-1)]
    flat = np.flatnonzero((np.abs((a - p0) @ n) <= dt) & (np.abs((b - p0) @ n) <= dt))
    corners = np.unique(ids[np.abs(h) <= dt])
    samples, vertex, side = [mesh.vertices[corners]], [corners], [np.full(len(corners), -1)]
    for j in flat.tolist():
        k = int(min(np.ceil(np.linalg.norm(b[j] - a[j]) / dt), _EDGE_SAMPLES)) + 1
        samples.append(a[j] + np.linspace(0.0, 1.0, k)[1:-1, None] * (b[j] - a[j]))  # its ends are corners
        vertex.append(np.full(k - 2, -1))
        side.append(np.full(k - 2, sides[j]))
    cand, vertex, side = np.vstack(samples), np.concatenate(vertex), np.concatenate(side)
    inside = in_triangles(ftri @ to2d, cand @ to2d, _EDGE_SLACK * dt)
    cand, vertex, side = cand[inside], vertex[inside], side[inside]
    touching = cand[mesh.in_front(cand, vertex, side, n, sine)]
    if len(touching) == 0:
        return None
    return touch_kind(touching, dt), touching, (touching - p0) @ n


@dataclass(frozen=True)
class _Mesh:
    """A solid's world mesh and which triangles meet at each vertex and edge.

    Attributes
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
    start, around : (n + 1,) int, (3 m,) int
        The triangles at vertex ``v`` are ``around[start[v]:start[v + 1]]``.
    across : (3 m,) int
        The triangle across each side ``3 t + k`` (from corner ``k`` to
        ``k + 1``) of triangle ``t``; itself where the mesh is open.
    normals : (m, 3) float
        The triangles' outward unit normals.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    start: np.ndarray
    around: np.ndarray
    across: np.ndarray
    normals: np.ndarray

    @classmethod
    def of(cls, obj) -> "_Mesh":
        body = obj.body
        start, around = body.vertex_triangles
        return cls(obj.world_vertices, body.triangles, start, around, body.side_across,
                   body.triangle_normals() @ obj.object2world[:3, :3].T)

    def in_front(self, points, vertex, side, n, sine) -> np.ndarray:
        """Which points (p, 3) the solid meets the plane of normal ``n``
        through them from in front only: every corner of every triangle
        through the point lies in front of that plane, or behind by at most
        ``sine`` times its distance, and one of those triangles faces the
        plane (its outward normal against ``n`` by more than ``sine``: a face
        turned the same way as the plane has the solid behind it, a plug's top
        flush with its plate). ``vertex`` (p,) int is the mesh vertex at each
        point, or -1 for a point inside the edge ``side`` (p,) int.

        Near the point the solid is the triangles through it, so this is the
        plane supporting it there. A plate across a ridge at an angle has its
        bottom corner on the ridge's top edge, within the distance tolerance of
        the ridge's sloping faces; it runs on behind them, so it touches the
        crest, not the slopes. A cone tilted on its base's rim touches the
        table there though its base turns up: its side rises from the rim.
        """
        corner = vertex >= 0
        count = np.where(corner, self.start[vertex + 1] - self.start[np.maximum(vertex, 0)], 2)
        point = np.repeat(np.arange(len(points)), count)
        offset = np.arange(len(point)) - np.repeat(np.cumsum(count) - count, count)
        at_corner = self.around[np.repeat(self.start[np.maximum(vertex, 0)], count) + offset]
        s = np.repeat(side, count)
        at_edge = np.where(offset == 0, s // 3, self.across[np.maximum(s, 0)])
        tris = np.where(np.repeat(corner, count), at_corner, at_edge)
        rel = self.vertices[self.triangles[tris]] - points[point][:, None, :]   # (pairs, 3, 3)
        # from inside an edge a triangle leaves across the edge: its slope is
        # that of its corners' offsets across the edge (a long thin facet of
        # a bore beside a face's edge turns steeply behind the plane)
        first, second = (self.triangles[:, k].reshape(-1)[np.maximum(s, 0)] for k in ([0, 1, 2], [1, 2, 0]))
        u = unit_rows(self.vertices[second] - self.vertices[first])
        rel = np.where((s >= 0)[:, None, None], rel - np.einsum("pcj,pj->pc", rel, u)[..., None] * u[:, None, :], rel)
        fine = (rel @ n >= -sine * np.linalg.norm(rel, axis=2)).all(axis=1)
        ok = np.ones(len(points), dtype=bool)
        np.logical_and.at(ok, point, fine)
        facing = np.zeros(len(points), dtype=bool)
        np.logical_or.at(facing, point, self.normals[tris] @ n < -sine)
        return ok & facing


def touch_kind(touching, dt) -> str:
    """``line`` for points (t, 3) spread more than ``dt``, else ``point``."""
    spread = touching - touching.mean(axis=0)
    extent = 2.0 * float(np.sqrt(np.einsum("ij,ij->i", spread, spread).max()))
    return "line" if extent > dt else "point"


#: The most points looked at along one edge.
_EDGE_SAMPLES = 512

#: How far outside a face, in the distance tolerance, a point still lies on
#: it: rounding only (a part's corner modelled exactly where a wall meets the
#: table lies a millionth outside the wall's face). Wider, points beyond a
#: ridge's crest would lie on the far slope's plane's extension.
_EDGE_SLACK = 1e-3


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
    if max(float(n @ f1), float(n @ f2)) >= cos:
        return True
    a, b = fan_coordinates(n, f1, f2)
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
