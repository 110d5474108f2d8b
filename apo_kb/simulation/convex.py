"""Convex pieces of a closed mesh, for a rigid-body simulator.

A solid is cut along the planes of its own faces until every piece is convex
(a binary space partition, exact for the polyhedra that scene shapes are).
A tessellated part with a bore (a nut, a gear, a bearing ring: thousands of
facet planes, most of which cut nothing useful) is first cut into sectors about
the bore's axis, at the bore's own edges: each sector's hull then leaves the
bore as it is, and only what lies away from it (the gaps between a gear's
teeth) is bridged. Each piece is then pulled in by the cell's clearance
(:func:`shrunk_hull`).

Imports inside functions: scipy and manifold3d are heavy, and a knowledge query
must not pay for them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import plane_basis_from_normal

__all__ = ["convex_pieces", "feature_planes", "Sectors", "bore_sectors", "shrunk_hull", "surface_planes"]

log = logging.getLogger("apo_kb.simulation")

#: A torus's sector counts as a convex piece when its hull adds no more than this
#: on average over its surface, mm (64 sectors of the shipped ring: 62 pieces, their
#: hulls 0.03% more than the ring, in seconds; cut until exactly convex it was
#: 512 pieces, the cap, after four minutes).
TORUS_HULL_GAP_MM = 0.01
#: A piece counts as convex when its hull is at most this much larger in volume.
_CONVEX_SLACK = 1e-6
#: A face plane cuts a piece when vertices lie this far (times the mesh's size) on both sides.
_CUT_TOLERANCE = 1e-5
#: Pieces smaller than this share of the solid's volume are numerical slivers of a cut.
_SLIVER = 1e-9


def _solid(vertices, triangles):
    import manifold3d as mf
    return mf.Manifold(mf.Mesh64(np.ascontiguousarray(vertices, dtype=np.float64),
                                 np.ascontiguousarray(triangles, dtype=np.uint64)))


def _cutting_planes(v, t, eps) -> np.ndarray:
    """The distinct planes (m, 4) of the solid's faces that cut the solid (vertices
    farther than ``eps`` on both sides): the planes of its reflex edges, the only
    ones a convex decomposition needs. Taken from the original mesh once, so that
    the pieces' own cut faces and their rounding never propose a plane."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    area = np.linalg.norm(n, axis=1)
    keep = area > 1e-12 * max(float(area.max()), 1e-300)
    n = n[keep] / area[keep, None]
    d = np.einsum("ij,ij->i", n, a[keep])
    planes, weights = [], []
    for k in np.argsort(-area[keep]):
        q = np.append(n[k], d[k])
        if any(abs(float(np.dot(q[:3], o[:3]))) > 1 - 1e-9 and abs(q[3] * np.dot(q[:3], o[:3]) - o[3]) < eps
               for o in planes):
            continue
        s = v @ q[:3] - q[3]
        if s.max() > eps and s.min() < -eps:
            planes.append(q)
            weights.append(area[keep][k])
    return np.array(planes).reshape(-1, 4)


def _best_cut(piece, planes, eps, walls=None):
    """The plane that cuts ``piece`` through the fewest of its triangles (so a
    hole's wall is cut off without slicing the rest), or None; with ``walls``
    (the solid's reflex planes, (m, 4)) only a plane that cuts no triangle lying
    in one of them: one that sets features apart without touching any."""
    mesh = piece.to_mesh()
    v = np.asarray(mesh.vert_properties)[:, :3]
    tri = np.asarray(mesh.tri_verts)
    best, fewest = None, None
    for plane in planes:
        s = v @ plane[:3] - plane[3]
        if s.max() <= eps or s.min() >= -eps:
            continue
        st = s[tri]
        cut = (st.max(axis=1) > eps) & (st.min(axis=1) < -eps)
        crossing = int(cut.sum())
        if walls is not None and crossing and _cuts_a_wall(v, tri[cut], walls, eps):
            continue
        if fewest is None or crossing < fewest:
            best, fewest = plane, crossing
    return best


def feature_planes(surfaces, rim: float = 0.0, body=None) -> np.ndarray:
    """Planes (m, 4) that bound each hole (a concave cylinder or cone) without
    cutting it: the four faces of its square prism, ``rim`` beyond its radius.
    Cutting along them first sets a body's holes apart, so that each hole's own
    faces then cut only its slab (000's head, a cradle and two holes: 317 pieces
    instead of 1,168); with a rim, the pieces along the hole's wall are at least
    that thick (touching the hole's square, they were slivers a few hundredths
    of a millimetre thick, too thin to shrink by the clearance).

    Parameters
    ----------
    surfaces : list of GlobalSurface
        A body's global surfaces, in its frame.
    rim : float
        How far beyond the radius the planes lie, body units.
    body : Body, optional
        With it, also the planes through each hole's axis and the edges between
        its wall's facets: cut along them, the ring around a hole falls into
        pieces each with one facet of the wall and the rim's thickness behind it
        (cut along the facets' own planes, it fell into slivers: a facet's plane
        passes within a hundredth of a millimetre of the circle near its
        neighbours).
    """
    out = []
    for srf in surfaces:
        if srf.kind == "torus" and body is not None:
            out.extend(_meridian_planes(srf, body))
            continue
        if srf.kind not in ("cylinder", "cone") or srf.convex:
            continue
        prm = srf.params
        axis = np.asarray(prm["axis"], float)
        r = float(prm.get("radius", max(prm.get("radius_bottom", 0.0), prm.get("radius_top", 0.0))))
        point = np.asarray(prm["point"], float)
        for u in plane_basis_from_normal(axis):
            for sign in (1.0, -1.0):
                n = sign * np.asarray(u, float)
                out.append(np.append(n, float(n @ point) + r + rim))
        if body is not None and srf.kind == "cylinder":
            e1, e2 = plane_basis_from_normal(axis)
            w = body.vertices[body.surface_triangles(srf.index)].reshape(-1, 3) - point
            for a in np.unique(np.round(np.arctan2(w @ e2, w @ e1), 9)):
                n = -math.sin(a) * e1 + math.cos(a) * e2      # the plane holds the axis and the edge at angle a
                out.append(np.append(n, float(n @ point)))
    return np.array(out).reshape(-1, 4)


def _meridian_planes(srf, body) -> list[np.ndarray]:
    """The planes through a torus's axis and the edges between its facets
    (k, 4 each): cut along them the ring falls into sectors, each nearly convex."""
    axis = np.asarray(srf.params["axis"], float)
    centre = np.asarray(srf.params["centre"], float)
    e1, e2 = plane_basis_from_normal(axis)
    w = body.vertices[body.surface_triangles(srf.index)].reshape(-1, 3) - centre
    angles = np.unique(np.round(np.mod(np.arctan2(w @ e2, w @ e1), math.pi), 9))  # a plane holds a and a + pi
    return [np.append(n, float(n @ centre)) for n in (-np.sin(a) * e1 + np.cos(a) * e2 for a in angles)]


def _cuts_a_wall(v, tri, walls, eps) -> bool:
    """Whether any triangle (k, 3) of ``v`` lies in one of the planes ``walls``."""
    if not len(walls):
        return False
    d = np.einsum("kij,mj->kim", v[tri], walls[:, :3]) - walls[:, 3]      # (k, 3, m)
    return bool((np.abs(d).max(axis=1) <= eps).any())


def convex_pieces(vertices, triangles, max_pieces: int = 512, extra_planes=(), gap: float = 0.0,
                  sectors=None) -> list[np.ndarray]:
    """Convex pieces of a closed mesh, as vertex arrays.

    Parameters
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
    max_pieces : int
        Beyond this many pieces the remaining ones are replaced by their hulls
        (a mesh file's free-form solid), with a warning.
    extra_planes : (k, 4) float
        Planes (unit normal, offset) to try before the face planes, such as
        :func:`feature_planes`.
    gap : float
        A piece whose hull adds no more than this on average over the hull's
        surface (its excess volume over its area) counts as convex: a sector of
        a torus, whose saddle side its hull bridges by hundredths of a
        millimetre. 0 (the default) takes only pieces convex to rounding.
    sectors : Sectors, optional
        From :func:`bore_sectors`: the solid is first cut into those sectors
        about its bore, then each sector as above, along planes of faces other
        than the bore's.

    Returns
    -------
    list of (k, 3) float
        The vertices of each piece (its hull is the piece); together they fill
        the solid, and pieces thinner than the cut tolerance are left out.
    """
    v0 = np.asarray(vertices, float)
    t0 = np.asarray(triangles)
    eps = _CUT_TOLERANCE * float(np.linalg.norm(v0.max(axis=0) - v0.min(axis=0)))
    solid = _solid(v0, t0)
    total = solid.volume()
    if sectors is None:
        planes = _cutting_planes(v0, t0, eps)
    else:
        planes = _planes_off_the_bore(v0, t0, eps, sectors)
    extra = np.asarray(extra_planes, float).reshape(-1, 4)
    if len(extra):
        s = v0 @ extra[:, :3].T - extra[:, 3]
        extra = extra[(s.max(axis=0) > eps) & (s.min(axis=0) < -eps)]     # only those that cut the solid
    todo, done, capped = ([solid] if sectors is None else _sectors_of(solid, sectors)), [], False
    while todo:
        piece = todo.pop()
        if piece.is_empty() or piece.volume() <= _SLIVER * total:
            continue
        hull = piece.hull()
        excess = hull.volume() - piece.volume()
        convex = excess <= _CONVEX_SLACK * hull.volume() or excess <= gap * hull.surface_area()
        plane = None
        if not convex and len(done) + len(todo) + 1 < max_pieces:
            # a plane that sets features apart without cutting any first, then the faces'
            plane = _best_cut(piece, extra, eps, walls=planes) if len(extra) else None
            if plane is None:
                plane = _best_cut(piece, planes, eps)
        if plane is None:
            capped = capped or not convex
            done.append(np.asarray(piece.to_mesh().vert_properties)[:, :3].copy())
        else:
            todo.extend(piece.split_by_plane(tuple(plane[:3]), float(plane[3])))
    if capped:
        log.warning("convex decomposition stopped at %d pieces; the rest are replaced by their hulls", max_pieces)
    return done


@dataclass(frozen=True)
class Sectors:
    """Sectors about a bore's axis (:func:`bore_sectors`).

    Attributes
    ----------
    point, axis : (3,) float
        A point on the axis and the unit axis.
    angles : (k,) float
        The sectors' edges, sorted, radians about the axis from the first
        vector of ``plane_basis_from_normal(axis)``.
    radius : float
        The bore's largest radius: the triangles within it are the bore's.
    """

    point: np.ndarray
    axis: np.ndarray
    angles: np.ndarray
    radius: float


def bore_sectors(surfaces, vertices, least: int = 64, most: int = 256):
    """The sectors about a part's bore that :func:`convex_pieces` cuts first,
    or None when the part has no bore or bores on more than one axis.

    A bore is a concave cylinder or cone (a nut's thread is one); every bore
    of the part must share one axis. The sectors' edges are the angles about
    it of the vertices on the bore's cylinder, so each sector
    holds whole facets of the bore and its hull bridges none of them; more
    than ``most`` are thinned evenly, and a gap wider than a turn over
    ``least`` is split evenly (a sector within one facet still has its bore
    face in the facet's plane).

    Parameters
    ----------
    surfaces : list of GlobalSurface
        The part's global surfaces, in its frame.
    vertices : (n, 3) float
        The mesh's vertices, in the same frame.
    least, most : int
        About the fewest and the most sectors.

    Returns
    -------
    Sectors or None
    """
    bores = [s for s in surfaces if s.kind in ("cylinder", "cone") and not s.convex]
    if not bores:
        return None
    v = np.asarray(vertices, float)
    size = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    axis = np.asarray(bores[0].params["axis"], float)
    axis = axis / np.linalg.norm(axis)
    point = np.asarray(bores[0].params["point"], float)
    radius = 0.0
    for srf in bores:
        a, q = np.asarray(srf.params["axis"], float), np.asarray(srf.params["point"], float) - point
        if np.linalg.norm(np.cross(a / np.linalg.norm(a), axis)) > 1e-3 or np.linalg.norm(q - (q @ axis) * axis) > 1e-3 * size:
            return None
        prm = srf.params
        radius = max(radius, float(prm.get("radius", max(prm.get("radius_bottom", 0.0), prm.get("radius_top", 0.0)))))
    e1, e2 = plane_basis_from_normal(axis)
    w = v - point
    r = np.linalg.norm(w - np.outer(w @ axis, axis), axis=1)
    # the edges are the vertices of the bore's cylinder with the most (those of two
    # cylinders a fraction of a degree apart made sectors too thin to shrink); a
    # bore of cones alone (a countersink) takes every vertex within its radius
    near = np.zeros(len(v), dtype=bool)
    for srf in bores:
        if srf.kind == "cylinder":
            on = np.abs(r - float(srf.params["radius"])) <= 5e-4 * float(srf.params["radius"]) + 1e-6 * size
            near = on if np.count_nonzero(on) > np.count_nonzero(near) else near
    if np.count_nonzero(near) < 3:
        near = (r <= radius * (1 + 1e-6) + 1e-6 * size) & (r > 1e-6 * size)
    angles = _edge_angles(w[near], axis, e1, e2, most) if np.count_nonzero(near) >= 3 else ()
    if len(angles) < 3:
        return None
    if len(angles) > most:
        angles = angles[np.linspace(0, len(angles), most, endpoint=False).astype(int)]
    # split evenly where the bore has few facets: a sector within one facet still
    # has its bore face in the facet's plane, and narrower sectors bridge less
    gaps = np.diff(np.append(angles, angles[0] + 2 * math.pi))
    parts = np.maximum(np.ceil(gaps / (2 * math.pi / least)), 1).astype(int)
    angles = np.concatenate([a + g * np.arange(k) / k for a, g, k in zip(angles, gaps, parts)])
    return Sectors(point, axis, np.sort(np.mod(angles, 2 * math.pi)), radius * (1 + 1e-6) + 1e-6 * size)


def _edge_angles(w, axis, e1, e2, most) -> np.ndarray:
    """The sorted angles (k,) about ``axis`` of the bore's edges through the
    points ``w`` (n, 3), relative to a point on the axis."""
    # an edge's vertices, top and bottom, differ by rounding and a fitted axis's tilt
    raw = np.mod(np.arctan2(w @ e2, w @ e1), 2 * math.pi)
    order = np.argsort(raw)
    raw, height = raw[order], (w @ axis)[order]
    group = np.concatenate([[0], np.cumsum(np.diff(raw) > 1e-4)])
    starts = np.flatnonzero(np.r_[True, np.diff(group) > 0])
    angles = np.bincount(group, weights=raw) / np.bincount(group)
    extent = np.maximum.reduceat(height, starts) - np.minimum.reduceat(height, starts)
    # two edges within a quarter of the narrowest spacing make a sector too thin to
    # shrink: the longer stays (a bore's edge runs its length, vertices a boolean
    # left between two tessellations of one circle lie at its ends)
    kept: list[float] = []
    for k in np.argsort(-extent, kind="stable"):
        d = np.abs(np.asarray(kept) - angles[k])
        if not len(kept) or np.minimum(d, 2 * math.pi - d).min() >= math.pi / (2 * most):
            kept.append(float(angles[k]))
    angles = np.sort(np.asarray(kept))
    return angles


def _planes_off_the_bore(v, t, eps, sectors) -> np.ndarray:
    """The cutting planes (m, 4) of faces other than the bore's, less those
    within 60 degrees of the axis's direction that pass through the bore:
    along it they cut slivers off the sectors (a gear's flank planes, a
    tenth of a millimetre thick), too thin to shrink by the clearance."""
    w = v - sectors.point
    along = w @ sectors.axis
    off_axis = np.linalg.norm(w - np.outer(along, sectors.axis), axis=1)
    planes = _cutting_planes(v, t[(off_axis[t] > sectors.radius).any(axis=1)], eps)
    if not len(planes):
        return planes
    n_axis = planes[:, :3] @ sectors.axis
    n_across = np.sqrt(np.maximum(1.0 - n_axis ** 2, 0.0))
    base = planes[:, :3] @ sectors.point - planes[:, 3]
    ends = base[:, None] + np.outer(n_axis, [along.min(), along.max()])      # the plane's value on the axis
    reach = sectors.radius * n_across
    through = (ends.min(axis=1) - reach[:] <= 0) & (ends.max(axis=1) + reach >= 0)
    return planes[~(through & (np.abs(n_axis) < 0.5))]


def _sectors_of(solid, sectors) -> list:
    """The solid cut into its sectors."""
    point, axis, angles = sectors.point, sectors.axis, sectors.angles
    e1, e2 = plane_basis_from_normal(axis)
    out = []
    for a0, a1 in zip(angles, np.roll(angles, -1)):
        after = -math.sin(a0) * e1 + math.cos(a0) * e2        # the side of angles a0 to a0 + pi
        before = math.sin(a1) * e1 - math.cos(a1) * e2        # the side of angles a1 - pi to a1
        out.append(solid.trim_by_plane(tuple(after), float(after @ point))
                   .trim_by_plane(tuple(before), float(before @ point)))
    return out


def _largest_shifts(eq, move, clearance, least: float = 0.0):
    """The largest shifts (each from ``least`` to ``clearance``) of the faces
    that the columns of ``move`` (faces, shifts) move, keeping an interior point
    a hundredth of the clearance deep: (point, shifts), or None."""
    from scipy.optimize import linprog
    k = move.shape[1]
    norms = np.linalg.norm(eq[:, :3], axis=1)
    res = linprog(np.r_[0, 0, 0, -np.ones(k), 0.0], A_ub=np.hstack([eq[:, :3], move, norms[:, None]]),
                  b_ub=-eq[:, 3], bounds=[(None, None)] * 3 + [(least, clearance)] * k + [(0.01 * clearance, None)],
                  method="highs")
    return None if res.status != 0 else (res.x[:3], res.x[3:3 + k])


def surface_planes(vertices, triangles) -> np.ndarray:
    """The planes (unit outward normal, offset) of a mesh's triangles, one each
    (k, 4): where a piece's faces lie on the solid's surface."""
    v = np.asarray(vertices, float)[np.asarray(triangles)]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    lens = np.linalg.norm(n, axis=1)
    ok = lens > 0
    n = n[ok] / lens[ok, None]
    planes = np.hstack([n, np.einsum("ij,ij->i", n, v[ok, 0])[:, None]])
    return np.unique(np.round(planes, 9), axis=0)


def shrunk_hull(points, clearance: float, surface=None) -> np.ndarray:
    """Vertices of the convex hull of ``points`` (k, 3) with its faces on the
    solid's surface (``surface``: planes (k, 4) of :func:`surface_planes`; every
    face when None) moved inward by ``clearance``, or by as much as the piece
    allows. The faces where pieces meet stay: moving them too left most pieces
    of a part with holes (slivers between the holes' facet planes) too thin to
    shrink, and their padding closed the holes by half a millimetre."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection
    hull = ConvexHull(points)
    if clearance <= 0:
        return points[hull.vertices]
    eq = hull.equations.copy()                      # n . x + d <= 0 inside
    on = np.ones(len(eq), dtype=bool)
    if surface is not None and len(surface):
        # a face lies on the surface when its outward plane is one of the surface's
        scale = float(np.abs(points).max()) + 1.0
        diff = np.abs(eq[:, None, :3] - surface[None, :, :3]).max(axis=2)
        off = np.abs(-eq[:, None, 3] - surface[None, :, 3])
        on = ((diff <= 1e-4) & (off <= 1e-4 * scale)).any(axis=1)  # pieces come in float32
    if not on.any():
        return points[hull.vertices]
    # first as far as every surface face can go together, then each as far as it can
    together = _largest_shifts(eq, on[:, None].astype(float), clearance)
    least = float(together[1][0]) * (1 - 1e-9) if together is not None else 0.0
    each = np.zeros((len(eq), int(on.sum())))
    each[np.flatnonzero(on), np.arange(each.shape[1])] = 1.0
    found = _largest_shifts(eq, each, clearance, least)
    if found is None:
        log.debug("piece kept unshrunk: no interior point")
        return points[hull.vertices]
    inside, shift = found
    if shift.min() < clearance * (1 - 1e-6):
        log.debug("a piece's surface moved in by %.3g to %.3g of %.3g (too thin)", shift.min(), shift.max(), clearance)
    eq[on, 3] += shift
    try:
        return HalfspaceIntersection(eq, inside).intersections
    except Exception as exc:  # qhull refuses degenerate pieces; the hull is the honest fallback
        log.debug("piece kept unshrunk: %s", exc)
        return points[hull.vertices]
