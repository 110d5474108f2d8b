"""Creases touching round surfaces: where the edge at which two surfaces of one
object meet (a hole's rim, a groove's edges, a box's edges) rests on a convex
sphere or cylinder of the other (a ball on a hole's rim, a bar thicker than a
pulley's groove on the groove's rims, a bar across a box's edge).

Each crease is the mesh's polyline; its distance from the round surface is
measured analytically (from the sphere's centre or the cylinder's axis), so a
crease touches where its closest approach lies within the distance tolerance
of the surface. Touching segments that share a vertex form one run, and a run
is one contact: at its closest point (a point contact, the crease tangent to
the surface there), or, where the whole run lies on the surface, along it: a
circle of a sphere (a ball seated on a round rim: the crease is a circle round
an axis through the ball's centre) or a straight crease along a cylinder. The
normal is the round surface's, from the environment into the manipulated
object; a circle gives one normal per degree of its arc.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from ..geometry.vectors import norm_vector, row_norms, unit_rows
from .contact_pairs import on_facets

__all__ = ["creases_on_rounds", "ROUND_KINDS"]

#: The round surfaces a crease is measured against (convex ones).
ROUND_KINDS = ("sphere", "cylinder")


def creases_on_rounds(crease_obj, round_obj, rounds: list, busy: set, dt: float, angle_deg: float,
                      round_is_manipulated: bool) -> list[tuple]:
    """The contacts of ``crease_obj``'s convex creases with the convex round
    surfaces ``rounds`` of ``round_obj``: ``(round surface, crease surface,
    kind, normals)``, the normals from the environment into the manipulated
    object.

    Parameters
    ----------
    crease_obj, round_obj : SceneObject
    rounds : list of GlobalSurface
        ``round_obj``'s world surfaces to look at (convex spheres and cylinders).
    busy : set of (int, int)
        ``(id(round surface), id(crease surface))`` pairs already in contact:
        a crease of a surface that touches the round one is not looked at.
    dt, angle_deg : float
        The distance and angle tolerances.
    round_is_manipulated : bool
        Whether ``round_obj`` is the manipulated object (then the normals point
        into its round surfaces, else out of them).
    """
    if not rounds:
        return []
    ends, faces, normals = crease_obj.body.convex_creases(angle_deg)
    if not len(ends):
        return []
    v = crease_obj.world_vertices
    rot = crease_obj.object2world[:3, :3]
    surfaces = crease_obj.world_surfaces
    out = []
    for r in rounds:
        free = np.array([(id(r), id(surfaces[f])) not in busy and (id(r), id(surfaces[g])) not in busy
                         for f, g in faces.tolist()], dtype=bool)
        if not free.any():
            continue
        idx = np.flatnonzero(free)
        p0, p1 = v[ends[idx, 0]], v[ends[idx, 1]]
        q, foot, at_end = _closest_approach(p0, p1, r)
        gap = row_norms(q - foot) - r.params["radius"]
        touching = np.abs(gap) <= dt
        # A crease touching only with its end, where no other touching crease
        # meets it, ends at a contact another surface makes (a cradle's rim):
        # a corner touches only where creases meet.
        corner = np.where(at_end == 1, ends[idx, 1], ends[idx, 0])
        shared = np.bincount(ends[idx[touching]].reshape(-1), minlength=len(v))
        touching &= (at_end < 0) | (shared[corner] > 1)
        if not touching.any():
            continue
        idx, q, foot, gap = idx[touching], q[touching], foot[touching], gap[touching]
        for run in _runs(ends[idx], len(v)):
            k = idx[run]
            best = int(np.argmin(np.abs(gap[run])))
            side = normals[k[best]] @ rot.T  # the crease's two faces' normals there, world frame
            hit = _run_contact(r, v, ends[k], q[run], foot[run], best, round_obj, dt, angle_deg)
            if hit is None or not _faces_the_round(side, v[ends[k[best], 1]] - v[ends[k[best], 0]],
                                                   -hit[1].mean(axis=0), angle_deg):
                continue
            kind, outward = hit
            m = int(np.argmax(side @ -outward.mean(axis=0)))  # the face turned most toward the round surface
            out.append((r, surfaces[faces[k[best], m]], kind, -outward if round_is_manipulated else outward))
    return out


def _closest_approach(p0, p1, r):
    """For segments ``p0 -> p1`` (e, 3): each segment's point nearest the
    round surface's centre (a sphere) or axis (a cylinder), the point of the
    centre or axis nearest it, (e, 3) each, and which end the nearest point
    is (e,): 0 or 1, or -1 inside the segment."""
    u = p1 - p0
    if r.kind == "sphere":
        c = r.params["centre"]
        t = np.einsum("ij,ij->i", c - p0, u) / np.maximum(np.einsum("ij,ij->i", u, u), 1e-300)
    else:
        a, c = r.params["axis"], r.params["point"]
        w0 = (p0 - c) - np.outer((p0 - c) @ a, a)  # the parts across the axis
        wu = u - np.outer(u @ a, a)
        den = np.einsum("ij,ij->i", wu, wu)
        t = np.where(den > 1e-300, -np.einsum("ij,ij->i", w0, wu) / np.maximum(den, 1e-300), 0.5)
    at_end = np.where(t <= 0.0, 0, np.where(t >= 1.0, 1, -1))
    q = p0 + np.clip(t, 0.0, 1.0)[:, None] * u
    if r.kind == "sphere":
        return q, np.broadcast_to(c, q.shape), at_end
    return q, c + np.outer((q - c) @ a, a), at_end


def _gap(points: np.ndarray, r) -> np.ndarray:
    """Distances (k,) of points (k, 3) from a round surface, positive outside."""
    if r.kind == "sphere":
        return row_norms(points - r.params["centre"]) - r.params["radius"]
    a, c = r.params["axis"], r.params["point"]
    w = points - c
    return row_norms(w - np.outer(w @ a, a)) - r.params["radius"]


def _runs(ends: np.ndarray, n: int) -> list[np.ndarray]:
    """Groups (indices into ``ends``) of segments joined through shared vertices."""
    graph = csr_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    comp = label[ends[:, 0]]
    return [np.flatnonzero(comp == c) for c in np.unique(comp)]


def _faces_the_round(side: np.ndarray, edge: np.ndarray, toward: np.ndarray, angle_deg: float) -> bool:
    """Whether the direction ``toward`` the round surface, across the crease
    (``edge`` its direction), lies between the outward normals ``side`` (2, 3)
    of the crease's two faces, within the angle: only then is the crease the
    part of its object nearest the round surface (at a box's edge beside a
    groove's rim the face between comes nearer)."""
    e = norm_vector(edge)
    w = toward - (toward @ e) * e
    n1, n2 = side
    c = float(n1 @ n2)
    a = (float(w @ n1) - c * float(w @ n2)) / (1.0 - c * c)
    b = (float(w @ n2) - c * float(w @ n1)) / (1.0 - c * c)
    slack = -math.sin(math.radians(angle_deg)) * math.sqrt(float(w @ w))
    return a >= slack and b >= slack


def _run_contact(r, v, ends, q, foot, best, round_obj, dt, angle_deg):
    """``(kind, outward normals (k, 3))`` of one run of touching segments
    (``best`` the one nearest the surface), or None where the round surface
    is cut away there. The run's shape is that of its segments lying on the
    surface end to end and of every segment's nearest point (a box's edges
    meeting the one along a bar touch it only at their corners)."""
    p0, p1 = v[ends[:, 0]], v[ends[:, 1]]
    lying = (np.abs(_gap(p0, r)) <= dt) & (np.abs(_gap(p1, r)) <= dt)
    pts = np.unique(np.vstack([p0[lying], p1[lying], q]), axis=0)
    x = foot[best] + r.params["radius"] * norm_vector(q[best] - foot[best])
    if not on_facets(round_obj.surface_triangles(r.index), x, dt):
        return None
    if r.kind == "sphere":
        ring = _ring_on_sphere(pts, r.params["centre"], r.params["radius"], dt)
        if ring is not None:
            return "line", ring
    elif _along_axis(pts, r.params["axis"], dt, angle_deg):
        return "line", norm_vector(q[best] - foot[best])[None, :]
    return "point", norm_vector(q[best] - foot[best])[None, :]


def _ring_on_sphere(pts: np.ndarray, c: np.ndarray, radius: float, dt: float) -> np.ndarray | None:
    """The sphere's outward normals (one a degree) along a run that is an arc
    of a circle round an axis through the sphere's centre ``c``, every point of
    it within ``dt`` of the sphere (a ball seated on a round rim); else None."""
    if len(pts) < 3:
        return None
    d = pts - c
    if np.abs(row_norms(d) - radius).max() > dt:
        return None
    centroid = pts.mean(axis=0)
    axis = np.linalg.svd(pts - centroid)[2][2]  # the circle's plane's normal
    if np.abs((pts - centroid) @ axis).max() > dt:
        return None
    off = (c - centroid) - ((c - centroid) @ axis) * axis  # the ball's centre off the circle's axis
    if math.sqrt(float(off @ off)) > dt:
        return None
    e1 = norm_vector(pts[0] - centroid - ((pts[0] - centroid) @ axis) * axis)
    e2 = np.cross(axis, e1)
    ang = np.degrees(np.arctan2((pts - centroid) @ e2, (pts - centroid) @ e1))
    lo, hi = _covered(ang)
    theta = np.radians(np.linspace(lo, hi, max(2, int(math.ceil(hi - lo)) + 1)))
    rho = float(np.mean(row_norms((pts - centroid) - np.outer((pts - centroid) @ axis, axis))))
    ring = centroid + rho * (np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2)
    return unit_rows(ring - c)


def _covered(ang: np.ndarray) -> tuple[float, float]:
    """The arc (lo, hi) in degrees, ``hi - lo <= 360``, that angles cover: the
    complement of their largest gap."""
    a = np.sort(ang)
    gaps = np.diff(np.append(a, a[0] + 360.0))
    k = int(np.argmax(gaps))
    if gaps[k] <= 2.0 * 360.0 / max(len(a), 1) + 1e-9:  # no gap larger than the spacing: the whole circle
        return 0.0, 359.0
    return float(a[(k + 1) % len(a)]), float(a[(k + 1) % len(a)] + 360.0 - gaps[k])


def _along_axis(pts: np.ndarray, axis: np.ndarray, dt: float, angle_deg: float) -> bool:
    """Whether a run's points lie on one straight line (a box's edge: a
    rim's arc is not, however short) parallel to the axis within the angle,
    longer than ``dt``."""
    centroid = pts.mean(axis=0)
    spread = pts - centroid
    direction = np.linalg.svd(spread)[2][0]
    along = spread @ direction
    length = float(np.ptp(along))
    if length <= dt or abs(float(direction @ axis)) < math.cos(math.radians(angle_deg)):
        return False
    return float(row_norms(spread - np.outer(along, direction)).max()) <= _STRAIGHT * length


#: Points off their line by at most this fraction of its length lie on it
#: (a box's edge exactly; an arc of 0.1 degree would not).
_STRAIGHT = 1e-4

