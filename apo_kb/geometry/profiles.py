"""A tessellated surface of revolution cut into its faces along its profile.

A turned part's smooth region (a shaft that blends through a fillet into a
shoulder) is one surface of revolution: every vertex of its tessellation lies
on one profile curve in the (radius, height) half-plane about the axis. The
curve is walked from one end to the other, cut into straight pieces (a
cylinder, a cone, a plane across the axis) and circular arcs (a torus, a
sphere), and the axis is moved until those pieces fit the vertices best.
Only the vertices are used: a CAD tessellation puts them on the surface, but
its triangles between rings of unequal counts tilt their normals by degrees.

Arrays: ``vertices : (n, 3) float``, ``faces : (m, 3) int`` of the region.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from .bodies import GlobalSurface
from .surface_fits import circle_2d
from .vectors import moved_axis, plane_basis_from_normal

__all__ = ["ProfilePiece", "cut_profile"]

#: Most stations (distinct profile points) a region is cut along.
MAX_STATIONS = 4000
#: The profile's vertices lie within this fraction of the part's size of its
#: pieces while the axis is found (0.035 mm on a 35 mm peg) ...
PROFILE_RTOL = 1e-3
#: ... and within this once it is (a CAD tessellation's vertices lie on the
#: surface; the axis is then known to about 1e-4 rad): a line must not bend
#: into the fillet it runs into.
PROFILE_RTOL_REFINED = 2e-4
#: A slice across the axis is a whole turn when no gap between its
#: vertices' angles around the axis is wider than this (degrees).
RING_GAP_DEG = 60.0
#: A ring is flat when its vertices' least spread across is below this
#: share of their largest (one circle, not a band of two).
RING_FLATNESS = 0.02
#: Triangles whose corners all lie on one ring and whose normals are within
#: this of the axis are a plane across it (degrees).
RING_PLANE_DEG = 5.0
#: Largest share of an arc's length between two of its stations.
ARC_GAP = 0.6
#: An arc bends at least this many times the bound from its chord; flatter,
#: it is a line.
ARC_SAGITTA = 2.0


class ProfilePiece(NamedTuple):
    """One face of a surface of revolution: its triangles (indices into the
    region's faces) and its surface (without a curvature class)."""

    faces: np.ndarray
    surface: GlobalSurface


def profile_of(vertices, axis, point):
    """(rho, z) of each vertex about the axis through ``point``: (n, 2)."""
    d = np.asarray(vertices, float) - point
    z = d @ axis
    rho = np.linalg.norm(d - np.outer(z, axis), axis=1)
    return np.stack([rho, z], axis=1)


def cut_profile(vertices, faces, normals, axis, point, tol, refine: bool = True) -> list[ProfilePiece]:
    """The faces of a surface of revolution about an axis near (``axis``, ``point``).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        The region's triangles, indices into ``vertices``.
    normals : (m, 3) float
        Their outward unit normals (for which side the solid is on).
    axis, point : (3,) float
        The axis as first estimated (from the normals).
    tol : FitTolerance
    refine : bool
        Move the axis so the pieces fit best, then cut again.

    Returns
    -------
    list of ProfilePiece
        Triangles that no piece holds whole are left out.
    """
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    loose = max(tol.atol, PROFILE_RTOL * size)
    strict = max(tol.atol, PROFILE_RTOL_REFINED * size)
    used = np.unique(faces)
    for _ in range(2):
        axis, point = _axis_from_rings(vertices[used], axis, point, 0.01 * size)
    bound = loose if refine else strict
    stations, member = _stations(vertices, faces, axis, point, bound / 4)
    if stations is None:
        return []
    pieces = _segments(stations, bound)
    if refine and len(pieces) > 1:
        axis, point = _refined_axis(vertices, member, pieces, axis, point)
        stations, member = _stations(vertices, faces, axis, point, strict / 4)
        if stations is None:
            return []
        pieces = _segments(stations, strict)
    return _surfaces(vertices, faces, normals, axis, point, stations, member, pieces,
                     strict if refine else bound)


def _axis_from_rings(verts, axis, point, merge):
    """The axis through the tessellation's rings. The vertices fall into
    slices across the axis (runs along it with no gap wider than ``merge``),
    and a slice into rings (runs out from the axis likewise); a ring of five
    vertices or more around a whole turn lies on one circle: its plane's
    normal is the axis' direction and its centre a point of it, whatever
    the spacing of its vertices. Weighted by vertices and radius; the
    estimate unchanged when there is no such ring."""
    d = verts - point
    z = d @ axis
    rho = np.linalg.norm(d - np.outer(z, axis), axis=1)
    e1, e2 = plane_basis_from_normal(axis)
    order = np.argsort(z, kind="stable")
    normals, centres, weights = [], [], []
    for idx in np.split(order, np.flatnonzero(np.diff(z[order]) > merge) + 1):
        by_rho = idx[np.argsort(rho[idx], kind="stable")]
        for sub in np.split(by_rho, np.flatnonzero(np.diff(rho[by_rho]) > merge) + 1):
            if len(sub) < 5:
                continue
            ring = verts[sub]
            around = np.sort(np.arctan2(d[sub] @ e2, d[sub] @ e1))
            gaps = np.diff(np.concatenate([around, [around[0] + 2 * math.pi]]))
            if gaps.max() > math.radians(RING_GAP_DEG):  # not a whole turn
                continue
            c = ring.mean(axis=0)
            _, sv, vt = np.linalg.svd(ring - c, full_matrices=False)
            if sv[2] > RING_FLATNESS * sv[0] or sv[1] <= RING_FLATNESS * sv[0]:  # no one circle
                continue
            nrm = vt[2] if float(vt[2] @ axis) >= 0 else -vt[2]
            f1, f2 = vt[0], vt[1]
            fit = circle_2d(np.stack([(ring - c) @ f1, (ring - c) @ f2], axis=1))
            if fit is None:
                continue
            normals.append(nrm)
            centres.append(c + fit[0][0] * f1 + fit[0][1] * f2)
            weights.append(len(sub) * fit[1])
    if not normals:
        return axis, point
    w = np.asarray(weights)
    a = (np.asarray(normals) * w[:, None]).sum(axis=0)
    a /= np.linalg.norm(a)
    mean = (np.asarray(centres) * w[:, None]).sum(axis=0) / w.sum()
    return a, mean


def _stations(vertices, faces, axis, point, merge):
    """The region's vertices ordered along the profile and merged into
    stations (profile points closer than ``merge``): (stations (k, 2) in
    order, station of each vertex (n,)), or (None, None)."""
    used = np.unique(faces)
    prof = profile_of(vertices[used], axis, point)
    local = -np.ones(len(vertices), dtype=np.int64)
    local[used] = np.arange(len(used))
    e = local[faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)]
    w = np.linalg.norm(prof[e[:, 0]] - prof[e[:, 1]], axis=1) + 1e-12
    n = len(used)
    graph = coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    graph = graph.maximum(graph.T)
    far = int(np.argmax(dijkstra(graph, indices=0)))
    s = dijkstra(graph, indices=far)
    if not np.isfinite(s).all():
        return None, None
    order = np.argsort(s, kind="stable")
    # A new station where the walk moves on by more than ``merge`` (a ring's
    # vertices share one profile point, in whatever order they come).
    step = np.linalg.norm(np.diff(prof[order], axis=0), axis=1) > merge
    label = np.concatenate([[0], np.cumsum(step)])
    station = np.empty(n, dtype=np.int64)
    station[order] = label
    count = int(label[-1]) + 1
    pts = count
    if pts > MAX_STATIONS or pts < 2:
        return None, None
    sums = np.zeros((count, 2))
    np.add.at(sums, station, prof)
    stations = sums / np.bincount(station, minlength=count)[:, None]
    member = -np.ones(len(vertices), dtype=np.int64)
    member[used] = station
    return stations, member


def _segments(stations, bound):
    """Stations cut into (start, end, kind) pieces, ``kind`` ``line`` or
    ``arc``, the longer of the two that fits within ``bound`` from each
    piece's first station; neighbours share their end station."""
    out, i, k = [], 0, len(stations)
    while i < k - 1:
        j_line = i + 1
        while j_line + 1 < k and _line_fits(stations[i:j_line + 2], bound):
            j_line += 1
        j_arc, j = None, i + 2
        while j < k and _arc_fits(stations[i:j + 1], bound):
            j_arc, j = j, j + 1
        if j_arc is not None and j_arc > j_line and _bends(stations[i:j_arc + 1], bound):
            out.append((i, j_arc, "arc"))
            i = j_arc
        else:
            out.append((i, j_line, "line"))
            i = j_line
    return _settle_junctions(stations, out, bound)


def _settle_junctions(stations, pieces, bound):
    """Where a line meets an arc tangentially the first piece grown took the
    stations near the junction that both fit: they go to the arc, as far as
    it still fits (a shaft's line must not run into its fillet)."""
    pieces = list(pieces)
    for n in range(len(pieces) - 1):
        (a0, b0, k0), (_, b1, k1) = pieces[n], pieces[n + 1]
        if (k0, k1) == ("line", "arc"):
            while b0 - a0 > 1 and _arc_fits(stations[b0 - 1:b1 + 1], bound):
                b0 -= 1
            pieces[n], pieces[n + 1] = (a0, b0, k0), (b0, b1, k1)
    return pieces


def _line_fits(p, bound) -> bool:
    c = p.mean(axis=0)
    _, s, vt = np.linalg.svd(p - c)
    return bool(np.abs((p - c) @ vt[1]).max() <= bound)


def _arc_fits(p, bound) -> bool:
    fit = circle_2d(p)
    if fit is None:
        return False
    c, r = fit
    # Two stations far apart lie on any circle through them: the arc must be
    # walked in steps, none more than ARC_GAP of it (a cylinder's two rings
    # and a fillet beyond them are no arc).
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if steps.max() > ARC_GAP * steps.sum():
        return False
    return bool(np.abs(np.linalg.norm(p - c, axis=1) - r).max() <= bound)


def _bends(p, bound) -> bool:
    """Whether an arc through stations ``p`` bends from its chord by more
    than ARC_SAGITTA times the bound: flatter, it is a line."""
    fit = circle_2d(p)
    if fit is None:
        return False
    r = fit[1]
    half = float(np.linalg.norm(p[-1] - p[0])) / 2.0
    return r - math.sqrt(max(r * r - half * half, 0.0)) >= ARC_SAGITTA * bound


def _refined_axis(vertices, member, pieces, axis, point):
    """The axis (direction, point) that makes the pieces' vertices fit their
    lines and circles best (least squares over its tilt and offset; each
    piece's line or circle refitted at every step)."""
    from scipy.optimize import least_squares  # heavy to import (0.2 s); only turned regions need it

    groups = [(vertices[(member >= a) & (member <= b)], kind) for a, b, kind in pieces]
    groups = [(v, kind) for v, kind in groups if len(v) >= 3]
    if not groups:
        return axis, point

    def residuals(x):
        a, p = moved_axis(axis, point, x)
        out = []
        for v, kind in groups:
            prof = profile_of(v, a, p)
            if kind == "line":
                c = prof.mean(axis=0)
                vt = np.linalg.svd(prof - c)[2]
                out.append((prof - c) @ vt[1])
            else:
                fit = circle_2d(prof)
                out.append(np.zeros(len(prof)) if fit is None else np.linalg.norm(prof - fit[0], axis=1) - fit[1])
        return np.concatenate(out)

    sol = least_squares(residuals, np.zeros(4), method="lm", max_nfev=200)
    return moved_axis(axis, point, sol.x)


def _surfaces(vertices, faces, normals, axis, point, stations, member, pieces, bound):
    """Each piece as a GlobalSurface and the region's triangles that it holds
    whole (all three vertices at its stations); a triangle two pieces hold
    (its corners all on their common ring) goes to the one whose surface
    normal its own normal is nearer."""
    built = []
    for a, b, kind in pieces:
        prof = stations[a:b + 1]
        surface = _line_surface(prof, axis, point, bound) if kind == "line" else _arc_surface(prof, axis, point)
        if surface is not None:
            built.append((a, b, surface, None))
    st = member[faces]                                   # (m, 3) stations of each corner
    lo, hi = st.min(axis=1), st.max(axis=1)
    # Triangles across one ring (a disc fanned from its rim) lie in a plane
    # across the axis at that station; each such ring is a piece of its own.
    flat = (lo == hi) & (np.abs(normals @ axis) > math.cos(math.radians(RING_PLANE_DEG)))
    for ring in np.unique(lo[flat]):
        z = float(stations[ring, 1])
        built.append((-1, -1, GlobalSurface(0, "plane", {"normal": axis.copy(), "point": point + z * axis}),
                      np.flatnonzero(flat & (lo == ring))))
    lo[flat], hi[flat] = -2, -2                         # held by no other piece
    centres = vertices[faces].mean(axis=1)
    if not built:
        return []
    best = -np.ones(len(faces), dtype=np.int64)
    best_dot = np.full(len(faces), -np.inf)
    for k, (a, b, surface, given) in enumerate(built):
        if given is not None:
            best[given] = k
            continue
        holds = (lo >= a) & (hi <= b)
        if not holds.any():
            continue
        dot = (_surface_normals(surface, centres) * normals).sum(axis=1)
        take = holds & (np.abs(dot) > best_dot)
        best[take], best_dot[take] = k, np.abs(dot[take])
    out = []
    for k, (a, b, surface, _) in enumerate(built):
        mine = np.flatnonzero(best == k)
        if not len(mine):
            continue
        dot = (_surface_normals(surface, centres[mine]) * normals[mine]).sum(axis=1)
        out.append(ProfilePiece(mine, _with_side(surface, float(dot.sum()) > 0)))
    return out


def _line_surface(prof, axis, point, bound):
    """A plane across the axis, a cylinder or a cone through a straight piece
    of the profile (stations (k, 2)), its normal outward from the axis (or up
    it); the side is set after."""
    (r0, z0), (r1, z1) = prof[0], prof[-1]
    if z1 < z0:
        (r0, z0), (r1, z1) = (r1, z1), (r0, z0)
    dz, dr = z1 - z0, r1 - r0
    length = math.hypot(dz, dr)
    if length == 0:
        return None
    if abs(dz) <= bound:                              # across the axis
        return GlobalSurface(0, "plane", {"normal": axis.copy(), "point": point + z0 * axis})
    centre = point + (z0 + z1) / 2.0 * axis
    if abs(dr) <= bound:
        r = float(prof[:, 0].mean())
        return GlobalSurface(0, "cylinder", {"point": centre, "axis": axis.copy(), "radius": r, "height": float(dz)})
    return GlobalSurface(0, "cone", {"point": centre, "axis": axis.copy(), "radius_bottom": float(r0),
                                     "radius_top": float(r1), "height": float(dz)})


def _arc_surface(prof, axis, point):
    fit = circle_2d(prof)
    if fit is None:
        return None
    (big, z0), r = fit
    centre = point + z0 * axis
    if abs(big) <= 1e-3 * r:
        return GlobalSurface(0, "sphere", {"centre": centre, "radius": r})
    if big <= r:
        return None
    side = "outer" if float(prof[:, 0].mean()) > big else "inner"
    return GlobalSurface(0, "torus", {"centre": centre, "axis": axis.copy(), "major": float(big),
                                      "minor": float(r), "side": side})


def _surface_normals(surface, x):
    """Unit normals (k, 3) at points ``x`` (k, 3) of the surface as built
    (away from the axis, or up it for a plane; away from a sphere's or a
    tube's centre): the side is not yet known."""
    p = surface.params
    if surface.kind == "plane":
        return np.repeat(p["normal"][None, :], len(x), axis=0)
    if surface.kind == "sphere":
        d = x - p["centre"]
        return d / np.linalg.norm(d, axis=1, keepdims=True)
    axis = p["axis"]
    base = p.get("point", p.get("centre"))
    d = x - base
    radial = d - np.outer(d @ axis, axis)
    u = radial / np.maximum(np.linalg.norm(radial, axis=1, keepdims=True), 1e-300)
    if surface.kind == "cylinder":
        return u
    if surface.kind == "cone":
        slope = (p["radius_top"] - p["radius_bottom"]) / p["height"]
        n = u - slope * axis[None, :]
        return n / np.linalg.norm(n, axis=1, keepdims=True)
    tube = p["centre"] + p["major"] * u
    d = x - tube
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _with_side(surface, along: bool) -> GlobalSurface:
    """The surface facing the way its triangles do: a plane's normal flipped,
    a curved surface's convexity set, when they face against the built normal."""
    if surface.kind == "plane":
        return surface if along else surface.flipped()
    return replace(surface, convex=along)
