"""Contact tests of one pair of global surfaces, on their two levels.

Each test takes the manipulated and the environment surface (world frame), the
triangles of each (their approximate level) and the tolerances, and returns
``(kind, normals, area)`` or None:

* plane against plane: the same plane within the distance tolerance, opposite
  normals within the angle tolerance, and a real overlap of the two faces'
  polygons (manifold3d's 2-D booleans, so a large face covering a small one
  counts);
* plane against a convex cylinder or sphere: a line or point contact;
* cylinder against cylinder, sphere against sphere, sphere in a cylinder: found
  on the approximate facets and confirmed on the global surfaces (axes parallel
  and coincident, radii equal within the tolerance).

For curved pairs the normals are the environment's analytic normals, so a
half-round cradle contributes the exact horizontal normals at its rim, not the
tilted normals of its last facets. A full circle of contact is sampled once per
degree, each direction once.
"""

from __future__ import annotations

import math

import manifold3d as mf
import numpy as np
from scipy.spatial import cKDTree

from ..knowledge.model import Fit
from ..tolerances import INTERVAL_EPS_DEG, RADIUS_RTOL, mm_per_unit
from ..geometry.vectors import plane_basis_from_normal
from .facets import in_triangles, on_facets
from .torus_contacts import bar_in_groove, torus_on_round

__all__ = ["surface_contact", "cone_slant", "cone_radius", "FLAT_KINDS"]

#: The kinds of flat surfaces.
FLAT_KINDS = ("plane", "facet")


def surface_contact(ms, es, mtri, etri, tol, fit=None):
    """The contact between manipulated surface ``ms`` and environment surface
    ``es`` with triangles ``mtri``, ``etri`` (k, 3, 3), or None. ``fit`` (a
    :class:`~apo_kb.knowledge.model.Fit`, from the mating table) says when two
    radii are one; by default within 2 percent.

    Returns
    -------
    kind : str
        ``face``, ``curved``, ``line`` or ``point``.
    normals : (k, 3) float
        Environment to manipulated object.
    area : float
    """
    dt, at = tol.distance, tol.angle_deg
    same = _same_radius(fit or DEFAULT_FIT, mm_per_unit(tol.unit))
    if ms.kind in FLAT_KINDS and es.kind in FLAT_KINDS:
        return _plane_plane(ms, es, mtri, etri, dt, at)
    if es.kind in FLAT_KINDS and ms.kind in ("cylinder", "sphere") and ms.convex:
        return _plane_round(es, ms, etri, mtri, dt, at, flip=False)
    if ms.kind in FLAT_KINDS and es.kind in ("cylinder", "sphere") and es.convex:
        return _plane_round(ms, es, mtri, etri, dt, at, flip=True)
    if es.kind in FLAT_KINDS and ms.kind in ("cone", "torus") and ms.curvature_class in ("PC", "PE"):
        return _plane_convex(es, ms, etri, mtri, dt, at, flip=False)
    if ms.kind in FLAT_KINDS and es.kind in ("cone", "torus") and es.curvature_class in ("PC", "PE"):
        return _plane_convex(ms, es, mtri, etri, dt, at, flip=True)
    if ms.kind == "cylinder" and ms.convex and es.kind == "torus" and es.curvature_class == "HY":
        return bar_in_groove(ms, es, etri, dt, at, flip=False) or torus_on_round(es, ms, etri, mtri, dt, at, flip=False)
    if es.kind == "cylinder" and es.convex and ms.kind == "torus" and ms.curvature_class == "HY":
        return bar_in_groove(es, ms, mtri, dt, at, flip=True) or torus_on_round(ms, es, mtri, etri, dt, at, flip=True)
    if es.kind == "torus" and ms.kind in _ROUND:
        return torus_on_round(es, ms, etri, mtri, dt, at, flip=False)
    if ms.kind == "torus" and es.kind in _ROUND:
        return torus_on_round(ms, es, mtri, etri, dt, at, flip=True)
    found = None
    if ms.kind == "cylinder" and es.kind == "cylinder":
        found = _cyl_cyl(ms, es, mtri, etri, dt, at, same)
    elif ms.kind == "cone" and es.kind == "cone":
        found = _cone_cone(ms, es, mtri, etri, dt, at, same)
    elif ms.kind == "sphere" and es.kind == "sphere":
        found = _sph_sph(ms, es, mtri, etri, dt, same)
    elif ms.kind == "sphere" and es.kind == "cylinder" and ms.convex and not es.convex:
        found = _ball_in_pipe(ms, es, etri, dt, same)
    if found is None and ms.kind in _ROUND and es.kind in _ROUND and (ms.convex or es.convex):
        found = _touching_rounds(ms, es, mtri, etri, dt, at)
    return found


_ROUND = ("cylinder", "sphere")


def _centre_line(s):
    """(point, axis or None) of a cylinder's axis or a sphere's centre."""
    if s.kind == "cylinder":
        return s.params["point"], s.params["axis"]
    return s.params["centre"], None


def _closest(pm, am, pe, ae, cos_parallel=1.0 - 1e-12):
    """The closest points of two axes (lines) or centres (points); axes within
    the angle of ``cos_parallel`` count as parallel (across from ``pm``)."""
    if am is None and ae is None:
        return pm, pe
    if am is None:
        return pm, pe + ((pm - pe) @ ae) * ae
    if ae is None:
        return pm + ((pe - pm) @ am) * am, pe
    w = pm - pe
    b = float(am @ ae)
    den = 1.0 - b * b
    if abs(b) >= cos_parallel:  # parallel: the points across from the manipulated centre
        return pm, pe + (w @ ae) * ae
    d, e = float(am @ w), float(ae @ w)
    s = (b * e - d) / den
    u = (e - b * d) / den
    return pm + s * am, pe + u * ae


def _touching_rounds(ms, es, mtri, etri, dt, at):
    """Curved surfaces of unequal curvature touching along a line (parallel
    cylinders) or at a point (crossed cylinders, spheres, a sphere on or in a
    cylinder): their centre lines at the distance the radii make, and the
    touching point on both surfaces' facets. The normal is along the line
    between the centres: away from the environment's for two convex surfaces,
    toward it when one surface wraps the other."""
    pm, am = _centre_line(ms)
    pe, ae = _centre_line(es)
    cm, ce = _closest(pm, am, pe, ae, math.cos(math.radians(at)))
    gap = ce - cm
    dist = float(np.linalg.norm(gap))
    rm, re = ms.params["radius"], es.params["radius"]
    both = ms.convex and es.convex
    expected = rm + re if both else abs(re - rm) if (es.convex != ms.convex) else None
    # A clearance below the tolerance still has a nearest point; coinciding centres (to 1e-9) have none.
    if expected is None or dist <= 1e-9 * max(rm, re) or abs(dist - expected) > dt:
        return None
    u = (cm - ce) / dist                       # from the environment's centre line to the manipulated's
    if both:
        x, normal = ce + re * u, u
    elif ms.convex:                            # inside a wider concave surface
        x, normal = ce + re * u, -u
    else:                                      # wrapped around a thinner convex surface
        x, normal = ce - re * u, -u
    if not (on_facets(mtri, x, dt) and on_facets(etri, x, dt)):  # a surface cut away there
        return None
    line = am is not None and ae is not None and abs(float(am @ ae)) >= math.cos(math.radians(at))
    return ("line" if line else "point"), normal[None, :].copy(), 0.0


def _polygon(tri2d):
    """The union of 2-D triangles (k, 3, 2) as a manifold3d CrossSection."""
    polys = []
    for t in tri2d:
        area = (t[1, 0] - t[0, 0]) * (t[2, 1] - t[0, 1]) - (t[2, 0] - t[0, 0]) * (t[1, 1] - t[0, 1])
        polys.append(t.tolist() if area > 0 else t[::-1].tolist())
    if hasattr(mf.CrossSection, "non_zero"):  # manifold3d 4: the fill rule is a constructor
        return mf.CrossSection.non_zero(polys)
    return mf.CrossSection(polys, mf.FillRule.NonZero)


def _plane_plane(ms, es, mtri, etri, dt, at):
    nm, ne = ms.params["normal"], es.params["normal"]
    if float(nm @ ne) > -math.cos(math.radians(at)):
        return None
    # Both faces' vertices must lie within the tolerance of the environment plane.
    if np.abs((mtri.reshape(-1, 3) - es.params["point"]) @ ne).max() > dt:
        return None
    if np.abs((etri.reshape(-1, 3) - es.params["point"]) @ ne).max() > dt:
        return None
    e1, e2 = plane_basis_from_normal(ne)
    to2d = np.stack([e1, e2], axis=1)
    a = _polygon(mtri @ to2d)
    b = _polygon(etri @ to2d)
    area = float((a ^ b).area())
    if area <= dt * dt:
        return None
    return "face", ne[None, :].copy(), area


def _plane_round(plane, rnd, ptri, rtri, dt, at, flip):
    """A plane face against a convex cylinder (line) or sphere (point)."""
    n = plane.params["normal"]
    p0 = plane.params["point"]
    r = rnd.params["radius"]
    if rnd.kind == "cylinder":
        axis = rnd.params["axis"]
        if abs(float(axis @ n)) > math.sin(math.radians(at)):
            return None
        if abs(float((rnd.params["point"] - p0) @ n) - r) > dt:
            return None
        # The contact line: the cylinder's line nearest the plane, along its
        # vertices near the plane, inside the face (not where the cylinder only
        # comes near the face beyond an edge: a bar resting on a cradle's rims).
        pts = rtri.reshape(-1, 3)
        pts = pts[np.abs((pts - p0) @ n) <= dt]
        c = rnd.params["point"]
        across = n - float(n @ axis) * axis
        pts = c + np.outer((pts - c) @ axis, axis) - r * across / math.sqrt(float(across @ across))
    else:
        if abs(float((rnd.params["centre"] - p0) @ n) - r) > dt:
            return None
        pts = (rnd.params["centre"] - r * n)[None, :]
    touching = pts[np.abs((pts - p0) @ n) <= dt]
    if len(touching) == 0:
        return None
    e1, e2 = plane_basis_from_normal(n)
    to2d = np.stack([e1, e2], axis=1)
    if not in_triangles(ptri @ to2d, touching @ to2d).any():
        return None
    normal = -n if flip else n  # from the environment into the manipulated object
    return ("line" if rnd.kind == "cylinder" else "point"), normal[None, :].copy(), 0.0


def _plane_convex(plane, surf, ptri, stri, dt, at, flip):
    """A plane face against a convex cone's side or a torus's outer side: the
    surface lies on one side of the plane and touches it (its facets' vertices
    within the distance tolerance) inside the face; a line contact when the
    touching points spread along a line or a circle, else a point."""
    n = plane.params["normal"]
    p0 = plane.params["point"]
    pts = stri.reshape(-1, 3)
    h = (pts - p0) @ n
    if h.min() < -dt:  # the surface crosses the plane: no touching
        return None
    touching = pts[h <= dt]
    if len(touching) == 0:
        return None
    e1, e2 = plane_basis_from_normal(n)
    to2d = np.stack([e1, e2], axis=1)
    # within dt of the face, not only of its plane: a cone's tip in a corner
    inside = touching[in_triangles(ptri @ to2d, touching @ to2d, dt)]
    if len(inside) == 0:
        return None
    spread = float(np.linalg.norm(inside.max(axis=0) - inside.min(axis=0)))
    if surf.kind == "cone" and not _cone_generator_on_plane(surf, n, at):
        # Only the rim or the apex can touch: a point, not a line (a cone
        # standing on its base touches with its cap, not its side), unless
        # the points run along the axis: a short cone tilted off its side by
        # more than the angle, less than the distance, still lies along it.
        along = np.ptp(_axial(inside, surf.params["point"], surf.params["axis"]))
        if spread > dt and along <= dt:
            return None
        spread = spread if along > dt else 0.0
    normal = -n if flip else n  # from the environment into the manipulated object
    return ("line" if spread > dt else "point"), normal[None, :].copy(), 0.0


def _cone_generator_on_plane(cone, n, at) -> bool:
    """Whether a cone's side can lie along a plane of outward normal ``n``:
    the side's outward normals make the slant angle with the axis's normal
    plane, so the plane's must too, within the angle tolerance ``at`` (deg)."""
    tilt = math.asin(float(np.clip(-n @ cone.params["axis"], -1.0, 1.0)))
    return abs(tilt - cone_slant(cone)) <= math.radians(at)


def _axial(points, p0, axis):
    return (points - p0) @ axis


def _coaxial(ms, es, dt, at) -> bool:
    """Axes parallel (either way) within ``at`` degrees and coincident: each
    axis' point lies on the other axis within ``dt``."""
    am, ae = ms.params["axis"], es.params["axis"]
    if abs(float(am @ ae)) < math.cos(math.radians(at)):
        return False
    d = es.params["point"] - ms.params["point"]
    return float(np.linalg.norm(d - (d @ am) * am)) <= dt


def _cyl_cyl(ms, es, mtri, etri, dt, at, same):
    if not _coaxial(ms, es, dt, at) or ms.convex == es.convex or not same(ms, es):
        return None
    return _coaxial_overlap(ms, es, mtri, etri, dt)


def cone_slant(c) -> float:
    """A cone's slant angle (rad), positive where it narrows along its axis."""
    p = c.params
    return math.atan2(p["radius_bottom"] - p["radius_top"], p["height"])


def cone_radius(c, t: float, axis) -> float:
    """A cone's radius at axial coordinate ``t`` (a float or an array) along ``axis`` from its centre."""
    p = c.params
    rb, rt = (p["radius_bottom"], p["radius_top"]) if float(axis @ p["axis"]) > 0 else (p["radius_top"], p["radius_bottom"])
    return (rb + rt) / 2.0 + (rt - rb) / p["height"] * t


def _cone_cone(ms, es, mtri, etri, dt, at, same):
    """A cone in a conical seat: coaxial, one convex and one concave, the same
    slant and the same radius where their axial ranges overlap (the same apex)."""
    if not _coaxial(ms, es, dt, at) or ms.convex == es.convex:
        return None
    am, ae = ms.params["axis"], es.params["axis"]
    d = ms.params["point"] - es.params["point"]
    sign = 1.0 if float(am @ ae) > 0 else -1.0
    slant = cone_slant(es)
    if abs(sign * cone_slant(ms) - slant) > math.radians(at):
        return None
    p = es.params["point"]
    tm, te = _axial(mtri.reshape(-1, 3), p, ae), _axial(etri.reshape(-1, 3), p, ae)
    mid = (max(tm.min(), te.min()) + min(tm.max(), te.max())) / 2.0
    rm, re = cone_radius(ms, mid - float(d @ ae), ae), cone_radius(es, mid, ae)
    # Radii of one fit, or within the tolerance across the slant (a radial gap g is g cos(slant)).
    if not same.radii(rm, re, ms.convex) and abs(rm - re) > dt / math.cos(slant):
        return None
    return _coaxial_overlap(ms, es, mtri, etri, dt, slant=slant, radius=re)


def _coaxial_overlap(ms, es, mtri, etri, dt, slant=0.0, radius=None):
    """Two coaxial cylinders of one radius, or cones of one slant and apex: the
    common patch is the product of their common angular coverage around the
    axis and their common axial range. Normals: the environment's analytic
    normals across the common coverage, evenly spaced from its exact ends at
    most a degree apart (a cone's tilted by its ``slant`` towards the axis)."""
    axis, p = es.params["axis"], es.params["point"]
    e1, e2 = plane_basis_from_normal(axis)
    tm, te = _axial(mtri.reshape(-1, 3), p, axis), _axial(etri.reshape(-1, 3), p, axis)
    lo, hi = max(tm.min(), te.min()), min(tm.max(), te.max())
    if hi - lo <= dt:
        return None
    common = _intersect(_coverage(mtri, p, e1, e2), _coverage(etri, p, e1, e2))
    common = _join_seam([(a, b) for a, b in common if b - a > INTERVAL_EPS_DEG])
    if not common:
        return None
    angles = []
    for a, b in common:
        # Evenly spaced from the arc's own ends, at most a degree apart, so that
        # the sampled directions do not depend on the basis (e1, e2).
        if b - a >= 360.0 - INTERVAL_EPS_DEG:  # a closed circle: no ends, each direction once
            angles.extend(a + np.arange(360) * 1.0)
            continue
        n = max(1, math.ceil(b - a - INTERVAL_EPS_DEG))
        angles.extend(np.linspace(a, b, n + 1))
    theta = np.radians(np.array(angles))
    radial = np.outer(np.cos(theta), e1) + np.outer(np.sin(theta), e2)
    outward = math.cos(slant) * radial + math.sin(slant) * axis
    normals = outward if es.convex else -outward
    span = sum(b - a for a, b in common)
    r = es.params["radius"] if radius is None else radius
    area = r * math.radians(span) * (hi - lo) / math.cos(slant)
    return "curved", normals, float(area)


def _coverage(tri, p, e1, e2) -> list[tuple[float, float]]:
    """The angles around the axis (degrees, in [-180, 180]) that the triangles
    (k, 3, 3) cover, as sorted disjoint intervals."""
    d = tri - p
    ang = np.degrees(np.arctan2(d @ e2, d @ e1))                       # (k, 3)
    ang = ang[:, :1] + (ang - ang[:, :1] + 180.0) % 360.0 - 180.0       # unwrap per triangle
    spans = []
    for a, b in zip(ang.min(axis=1).tolist(), ang.max(axis=1).tolist()):
        # Shift into [-180, 180) and split an interval that crosses the seam.
        shift = math.floor((a + 180.0) / 360.0) * 360.0
        a, b = a - shift, b - shift
        if b > 180.0:
            spans += [(a, 180.0), (-180.0, b - 360.0)]
        else:
            spans.append((a, b))
    spans.sort()
    merged: list[list[float]] = []
    for a, b in spans:
        if merged and a <= merged[-1][1] + INTERVAL_EPS_DEG:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged]


def _join_seam(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Sorted disjoint intervals in [-180, 180] with the two that meet at the
    +-180 degree seam joined into one (its end then lies above 180)."""
    if len(spans) > 1 and spans[0][0] <= -180.0 + INTERVAL_EPS_DEG and spans[-1][1] >= 180.0 - INTERVAL_EPS_DEG:
        return [(spans[-1][0], spans[0][1] + 360.0)] + spans[1:-1]
    return spans


def _intersect(xs, ys) -> list[tuple[float, float]]:
    """Intersection of two sorted lists of disjoint intervals."""
    out, i, j = [], 0, 0
    while i < len(xs) and j < len(ys):
        a, b = max(xs[i][0], ys[j][0]), min(xs[i][1], ys[j][1])
        if a <= b:
            out.append((a, b))
        if xs[i][1] < ys[j][1]:
            i += 1
        else:
            j += 1
    return out


#: The fit without a mating table: radii within 2 percent.
DEFAULT_FIT = Fit(0.0, RADIUS_RTOL)


class _same_radius:
    """``same(a, b)``: whether surfaces ``a`` and ``b`` (one convex, one
    concave) are of one radius by the fit; ``same.radii(ra, rb, a_convex)``
    for radii measured elsewhere."""

    def __init__(self, fit, mm: float):
        self.fit, self.mm = fit, mm

    def radii(self, ra: float, rb: float, a_convex: bool) -> bool:
        convex, concave = (ra, rb) if a_convex else (rb, ra)
        return self.fit.mates(convex, concave, self.mm)

    def __call__(self, a, b) -> bool:
        return self.radii(a.params["radius"], b.params["radius"], a.convex)


def _cyl_normal(es, v):
    axis, p = es.params["axis"], es.params["point"]
    d = v - p
    radial = d - np.outer(d @ axis, axis)
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    return radial if es.convex else -radial  # outward of the environment's solid


def _sph_sph(ms, es, mtri, etri, dt, same):
    if np.linalg.norm(ms.params["centre"] - es.params["centre"]) > dt:
        return None
    if ms.convex == es.convex or not same(ms, es):
        return None

    def normal(v):
        d = v - es.params["centre"]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return d if es.convex else -d

    return _curved_overlap(es, etri, mtri, dt, normal)


def _ball_in_pipe(ms, es, etri, dt, same):
    axis, p = es.params["axis"], es.params["point"]
    c = ms.params["centre"]
    d = c - p
    if np.linalg.norm(d - (d @ axis) * axis) > dt or not same(ms, es):
        return None
    t = float(d @ axis)
    # Environment facets spanning the ball's cross-section touch it along a circle.
    ax = _axial(etri, p, axis)  # (k, 3)
    hit = (ax.min(axis=1) <= t + dt) & (ax.max(axis=1) >= t - dt)
    if not hit.any():
        return None
    verts = etri[hit].reshape(-1, 3)
    verts = verts - np.outer(_axial(verts, p, axis) - t, axis)  # onto the contact circle
    return "curved", _cyl_normal(es, verts), 0.0


def _curved_overlap(es, etri, mtri, dt, normal_at):
    """Environment facets lying on the manipulated surface's extent, and the
    analytic environment normals at their vertices."""
    # Keep environment triangles whose centre lies within the manipulated
    # surface's extent: near one of its triangles (within its size).
    centres = etri.mean(axis=1)
    mc = mtri.mean(axis=1)
    msize = np.linalg.norm(mtri[:, 1] - mtri[:, 0], axis=1).max()
    esize = np.linalg.norm(etri[:, 1] - etri[:, 0], axis=1).max()
    reach = max(msize, esize) + dt
    # The nearest manipulated centre of each environment centre, from a KD-tree:
    # O((n + m) log m), where all pairs took n * m (10 GB at 25k faces).
    dist, _ = cKDTree(mc).query(centres, k=1, distance_upper_bound=reach * (1 + 1e-12))
    hit = dist <= reach
    if not hit.any():
        return None
    tri = etri[hit]
    area = float(0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum())
    if area <= dt * dt:
        return None
    return "curved", normal_at(tri.reshape(-1, 3)), area
