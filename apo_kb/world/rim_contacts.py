"""Creases touching round surfaces: where the edge at which two surfaces of one
object meet (a hole's rim, a groove's edges, a box's edges) rests on a sphere,
cylinder or cone of the other: on a convex one (a ball on a hole's rim, a bar
thicker than a pulley's groove on the groove's rims, a box's edge along a bar)
or inside a concave one (a square key's edges in a round bore, a cube's corner
in a spherical cup, a plug of a steeper slant on its rim in a countersink).

Each crease is the mesh's polyline; its distance from the round surface is
measured analytically (from the sphere's centre, the cylinder's or the cone's
axis), so a crease touches where its closest approach lies within the distance
tolerance of the surface: inside a segment over a convex surface, at an end
inside a concave one (a segment's distance from a centre or an axis is largest
at an end). Touching segments that share a vertex form one run, and a run is
one contact: at its closest point (a point contact, the crease tangent to the
surface there), or, where the whole run lies on the surface, along it: a
circle round the surface's axis (a ball seated on a round rim: any axis
through the ball's centre) or a straight crease along a cylinder. The normal
is the round surface's, from the environment into the manipulated object; a
circle gives one normal per degree of its arc.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from ..geometry.vectors import fan_coordinates, norm_vector, row_norms
from .contact_pairs import cone_radius, cone_slant
from .facets import near_facets, on_facets

__all__ = ["creases_on_rounds", "measured_round", "ROUND_KINDS"]

#: The round surfaces a crease is measured against: convex spheres and
#: cylinders; concave spheres, cylinders and cones (on a convex cone the
#: nearest point of a segment has no closed form, and nothing shipped needs it).
ROUND_KINDS = ("sphere", "cylinder", "cone")


def measured_round(s) -> bool:
    """Whether creases are measured against surface ``s`` (a GlobalSurface)."""
    return s.kind in ROUND_KINDS and (not s.convex or s.kind != "cone")


def creases_on_rounds(crease_obj, round_obj, rounds: list, busy: set, dt: float, angle_deg: float,
                      round_is_manipulated: bool) -> list[tuple]:
    """The contacts of ``crease_obj``'s convex creases with the round
    surfaces ``rounds`` of ``round_obj``: ``(round surface, (crease surface,
    its other surface), kind, normals)``, the crease surface the one turned
    most toward the round one, the normals from the environment into the
    manipulated object.

    Parameters
    ----------
    crease_obj, round_obj : SceneObject
    rounds : list of GlobalSurface
        ``round_obj``'s world surfaces to look at (:func:`measured_round`).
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
        idx, q, gap, at_end, touch = _touching(ends, np.flatnonzero(free), v, r, round_obj, dt)
        if not len(idx):
            continue
        for run in _runs(touch, int(touch.max()) + 1):
            k = idx[run]
            best = _deepest_on_facets(r, round_obj, q[run], gap[run], dt)
            if best is None:  # the round surface is cut away there
                continue
            side = normals[k[best]] @ rot.T  # the crease's two faces' normals there, world frame
            kind, into, here = _run_contact(r, v, ends[k], q[run], best, dt, angle_deg)
            end = int(at_end[run][best])
            if end >= 0:  # at a corner: every edge there must turn away from the round surface
                near = _corner_is_nearest(crease_obj.body.triangles, v, int(ends[k[best], end]), -here, angle_deg)
            else:
                near = _faces_the_round(side, v[ends[k[best], 1]] - v[ends[k[best], 0]], -here, angle_deg)
            if not near:
                continue
            m = int(np.argmax(side @ -into.mean(axis=0)))  # the face turned most toward the round surface
            pair = (surfaces[faces[k[best], m]], surfaces[faces[k[best], 1 - m]])
            out.append((r, pair, kind, -into if round_is_manipulated else into))
    return out


def _touching(ends: np.ndarray, idx: np.ndarray, v: np.ndarray, r, round_obj, dt: float):
    """The touches of segments ``ends[idx]`` on round surface ``r``: for each,
    the segment, its point nearest the surface, that point's gap, which end
    it is (-1: none, the segment touches along it), and the vertices it joins
    a run by (both for a touch along the segment, else the end twice). A
    segment inside a concave surface whose two ends touch apart (a chord: a
    cube's lower edge in a cup) touches at each. A segment touching only at an
    end, where no other touching segment meets it, ends at a contact another
    surface makes (a cradle's rim): a corner touches only where creases meet.
    Touches off the facets of ``round_obj`` (which owns ``r``) do not count."""
    p0, p1 = v[ends[idx, 0]], v[ends[idx, 1]]
    tri = round_obj.surface_triangles(r.index)
    if r.convex:
        span = None
        if r.kind == "cylinder":
            along = (tri.reshape(-1, 3) - r.params["point"]) @ r.params["axis"]
            span = (float(along.min()), float(along.max()))
        lying = _lying(r, p0, p1, dt)
        q, gap, at_end = _closest_approach(p0, p1, r, lying, span)
    else:  # farthest from the centre or axis at an end: each end near the wall touches
        g0, g1 = _outward(r, p0)[1], _outward(r, p1)[1]
        lying = _lying(r, p0, p1, dt)
        deeper = g0 >= g1
        e0, e1 = ~lying & (np.abs(g0) <= dt), ~lying & (np.abs(g1) <= dt)
        idx = np.concatenate([idx[lying], idx[e0], idx[e1]])
        q = np.concatenate([np.where(deeper[:, None], p0, p1)[lying], p0[e0], p1[e1]])
        gap = np.concatenate([np.where(deeper, g0, g1)[lying], g0[e0], g1[e1]])
        at_end = np.repeat([-1, 0, 1], [int(lying.sum()), int(e0.sum()), int(e1.sum())])
        lying = at_end < 0
    touching = np.abs(gap) <= dt
    # Only where the object has the surface: a touch off its facets (a small
    # cube's top edges beside a cup's sphere, above the cup) would join runs.
    near = near_facets(tri, _outward(r, q)[2], dt)
    along = np.flatnonzero(touching & ~near & (at_end < 0))
    if len(along):  # a segment along the surface that reaches its facets anywhere
        a, b = v[ends[idx[along], 0]], v[ends[idx[along], 1]]
        for part in (a, b, (a + b) / 2.0):
            near[along] |= near_facets(tri, _outward(r, part)[2], dt)
    touching &= near
    at = np.where(at_end == 1, ends[idx, 1], ends[idx, 0])  # the touching end (the first along a segment)
    # Runs join at the vertices a touch holds: both of a lying segment, the
    # touching end; a touch inside a segment (a ball on a square hole's edge)
    # holds neither and is a run alone, numbered after the vertices.
    alone = len(v) + np.arange(len(idx))
    touch = np.where(lying[:, None], ends[idx], np.where(at_end < 0, alone, at)[:, None])
    t = touch[touching]
    shared = np.bincount(np.concatenate([t[:, 0], t[t[:, 1] != t[:, 0], 1]]), minlength=len(v) + len(idx))
    touching &= (at_end < 0) | (shared[at] > 1)
    return idx[touching], q[touching], gap[touching], at_end[touching], touch[touching]


def _corner_is_nearest(tri: np.ndarray, v: np.ndarray, corner: int, toward: np.ndarray, angle_deg: float) -> bool:
    """Whether a mesh corner (vertex index) is its object's nearest point in
    the direction ``toward`` (unit): every edge from it (triangles ``tri``
    (t, 3), vertices ``v`` (n, 3)) turns away from that direction, within the
    angle (a key's corner in a bore; not a corner whose edge runs on, along
    the direction, past the round surface's edge)."""
    around = np.unique(tri[(tri == corner).any(axis=1)])
    d = v[around[around != corner]] - v[corner]
    return bool((d @ toward <= math.sin(math.radians(angle_deg)) * row_norms(d)).all())


def _closest_approach(p0, p1, r, lying: np.ndarray, span=None):
    """For segments ``p0 -> p1`` (e, 3) over a convex round surface: each
    segment's point nearest the surface (e, 3), within the cylinder's axial
    ``span`` (lo, hi) if given (a bar's length: a groove's rim running past
    the bar's end is nearest it there, where the bar is not), its signed
    distance from it (e,), positive outside (infinite where the segment
    misses the span), and which end that point is (e,): 0 or 1, or -1 inside
    the segment or with the segment lying on the surface (``lying`` (e,), from
    :func:`_lying`)."""
    q, t, missed = _nearest_to_centre(p0, p1, r, with_t=True, span=span)
    at_end = np.where(lying | ((t > 0.0) & (t < 1.0)), -1, np.where(t <= 0.0, 0, 1))
    return q, np.where(missed, np.inf, _outward(r, q)[1]), at_end


def _lying(r, p0, p1, dt: float) -> np.ndarray:
    """Which segments (e,) lie on the round surface, within ``dt`` of it: both
    ends and, inside a concave surface, the point nearest its centre or axis
    (the midpoint on a cone). Over a convex surface the ends decide: between
    them a segment comes no farther from it."""
    on = (np.abs(_outward(r, p0)[1]) <= dt) & (np.abs(_outward(r, p1)[1]) <= dt)
    if not r.convex:
        inner = (p0 + p1) / 2.0 if r.kind == "cone" else _nearest_to_centre(p0, p1, r)
        on &= np.abs(_outward(r, inner)[1]) <= dt
    return on


def _nearest_to_centre(p0, p1, r, with_t: bool = False, span=None):
    """Each segment's point (e, 3) nearest a sphere's centre or a cylinder's
    axis (within the axial ``span`` (lo, hi) if given), and (``with_t``) its
    parameter along the segment and whether the segment misses the span."""
    u = p1 - p0
    lo_t, hi_t = np.zeros(len(u)), np.ones(len(u))
    if r.kind == "sphere":
        c = r.params["centre"]
        t = np.einsum("ij,ij->i", c - p0, u) / np.maximum(np.einsum("ij,ij->i", u, u), 1e-300)
    else:
        a, c = r.params["axis"], r.params["point"]
        w0 = (p0 - c) - np.outer((p0 - c) @ a, a)  # the parts across the axis
        wu = u - np.outer(u @ a, a)
        den = np.einsum("ij,ij->i", wu, wu)
        if span is not None:  # the part of each segment along the span
            s0, su = (p0 - c) @ a, u @ a
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                ta, tb = (span[0] - s0) / su, (span[1] - s0) / su
            across = np.abs(su) <= 1e-12 * row_norms(u)
            inside = (s0 >= span[0]) & (s0 <= span[1])
            lo_t = np.where(across, np.where(inside, 0.0, 1.0), np.maximum(0.0, np.minimum(ta, tb)))
            hi_t = np.where(across, np.where(inside, 1.0, 0.0), np.minimum(1.0, np.maximum(ta, tb)))
        # parallel to the axis (to rounding): every point as near, the middle taken
        along = den > 1e-20 * np.einsum("ij,ij->i", u, u)
        t = np.where(along, -np.einsum("ij,ij->i", w0, wu) / np.where(along, den, 1.0), (lo_t + hi_t) / 2.0)
    missed = lo_t > hi_t
    t = np.where(missed, t, np.clip(t, lo_t, hi_t))
    q = p0 + np.clip(t, 0.0, 1.0)[:, None] * u
    return (q, t, missed) if with_t else q


def _outward(r, points: np.ndarray):
    """The round surface's outward unit normals (k, 3) at the surface points
    nearest ``points`` (k, 3), the points' signed distances (k,) from the
    surface along them, and those surface points (k, 3). Outward is away from
    the centre or the axis (into a hole's material for a concave surface)."""
    if r.kind == "sphere":
        w = points - r.params["centre"]
        d = row_norms(w)
        u = w / np.maximum(d, 1e-300)[:, None]
        gap = d - r.params["radius"]
    else:
        a, c = r.params["axis"], r.params["point"]
        t = (points - c) @ a
        w = (points - c) - np.outer(t, a)
        d = row_norms(w)
        across = w / np.maximum(d, 1e-300)[:, None]
        if r.kind == "cylinder":
            u, gap = across, d - r.params["radius"]
        else:  # a cone: the radius changes along the axis, the normal leans toward the narrow end
            slant, radius = cone_slant(r), cone_radius(r, t, a)
            u = math.cos(slant) * across + math.sin(slant) * a
            gap = (d - radius) * math.cos(slant)
    return u, gap, points - gap[:, None] * u


def _runs(ends: np.ndarray, n: int) -> list[np.ndarray]:
    """Groups (indices into ``ends``) of touches joined through the nodes
    they hold (``ends`` (k, 2), node numbers below ``n``)."""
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
    a, b = fan_coordinates(w, *side)
    slack = -math.sin(math.radians(angle_deg)) * math.sqrt(float(w @ w))
    return a >= slack and b >= slack


def _deepest_on_facets(r, round_obj, q: np.ndarray, gap: np.ndarray, dt: float) -> int | None:
    """The index of the deepest of a run's touching points ``q`` (k, 3)
    (nearest the surface from the crease's side, by ``gap``) whose point on
    the surface lies on its facets, or None: the analytic surface reaches
    where the object has none of it (a small cube's top corners beside a
    cup's sphere, above the cup)."""
    tri = round_obj.surface_triangles(r.index)
    x = _outward(r, q)[2]
    for b in np.argsort(gap if r.convex else -gap, kind="stable").tolist():
        if on_facets(tri, x[b], dt):
            return b
    return None


def _run_contact(r, v, ends, q, best, dt, angle_deg):
    """``(kind, normals (k, 3), normal (3,))`` of one run of touching segments
    (``best`` the one nearest the surface): the normals from the round surface
    into the crease's object, and the one at the nearest point. The run's
    shape is that of its segments lying on the surface end to end and of every
    segment's nearest point (a box's edges meeting the one along a bar touch
    it only at their corners)."""
    p0, p1 = v[ends[:, 0]], v[ends[:, 1]]
    lying = _lying(r, p0, p1, dt)
    pts = np.unique(np.vstack([p0[lying], p1[lying], q]), axis=0)
    u = _outward(r, q[best:best + 1])[0]
    into = 1.0 if r.convex else -1.0  # a concave surface pushes toward its axis or centre
    here = into * u[0]
    ring = _ring(pts, r, dt, angle_deg)
    if ring is not None:
        return "line", into * _outward(r, ring)[0], here
    if r.kind == "cylinder" and _along_axis(p0[lying], p1[lying], r.params["axis"], dt, angle_deg):
        return "line", here[None, :], here
    return "point", here[None, :], here


def _ring(pts: np.ndarray, r, dt: float, angle_deg: float) -> np.ndarray | None:
    """Points (one a degree) along a run that is an arc of a circle round the
    round surface's axis (a sphere's: any line through its centre), every
    point of it within ``dt`` of the surface (a ball seated on a round rim, a
    plug's rim in a countersink); else None."""
    if len(pts) < 3 or np.abs(_outward(r, pts)[1]).max() > dt:
        return None
    centroid = pts.mean(axis=0)
    axis = np.linalg.svd(pts - centroid)[2][2]  # the circle's plane's normal
    if np.abs((pts - centroid) @ axis).max() > dt:
        return None
    if r.kind == "sphere":
        c = r.params["centre"]
    else:
        if abs(float(axis @ r.params["axis"])) < math.cos(math.radians(angle_deg)):
            return None
        c = r.params["point"]
    off = (c - centroid) - ((c - centroid) @ axis) * axis  # the circle's centre off the axis
    if math.sqrt(float(off @ off)) > dt:
        return None
    e1 = norm_vector(pts[0] - centroid - ((pts[0] - centroid) @ axis) * axis)
    e2 = np.cross(axis, e1)
    ang = np.degrees(np.arctan2((pts - centroid) @ e2, (pts - centroid) @ e1))
    lo, hi = _covered(ang)
    theta = np.radians(np.linspace(lo, hi, max(2, int(math.ceil(hi - lo)) + 1)))
    rho = float(np.mean(row_norms((pts - centroid) - np.outer((pts - centroid) @ axis, axis))))
    return centroid + rho * (np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2)


def _covered(ang: np.ndarray) -> tuple[float, float]:
    """The arc (lo, hi) in degrees, ``hi - lo <= 360``, that angles cover: the
    complement of their largest gap."""
    a = np.sort(ang)
    gaps = np.diff(np.append(a, a[0] + 360.0))
    k = int(np.argmax(gaps))
    if gaps[k] <= 2.0 * 360.0 / max(len(a), 1) + 1e-9:  # no gap larger than the spacing: the whole circle
        return 0.0, 359.0
    return float(a[(k + 1) % len(a)]), float(a[(k + 1) % len(a)] + 360.0 - gaps[k])


def _along_axis(p0: np.ndarray, p1: np.ndarray, axis: np.ndarray, dt: float, angle_deg: float) -> bool:
    """Whether a run's segments lying on the surface (``p0 -> p1``, (k, 3))
    hold a straight crease along the axis (a box's edge: a rim's arc is not,
    however short) longer than ``dt``: its segments parallel to the axis
    within the angle, on one line. A rim's arc that meets the crease and lies
    within the tolerance of the surface for a stretch does not count against
    it."""
    u = p1 - p0
    length = row_norms(u)
    parallel = np.abs(u @ axis) >= math.cos(math.radians(angle_deg)) * np.maximum(length, 1e-300)
    if not parallel.any():
        return False
    pts = np.vstack([p0[parallel], p1[parallel]])
    centroid = pts.mean(axis=0)
    spread = pts - centroid
    direction = np.linalg.svd(spread)[2][0]
    along = spread @ direction
    extent = float(np.ptp(along))
    if extent <= dt:
        return False
    return float(row_norms(spread - np.outer(along, direction)).max()) <= _STRAIGHT * extent


#: Points off their line by at most this fraction of its length lie on it
#: (a box's edge exactly; an arc of 0.1 degree would not).
_STRAIGHT = 1e-4

