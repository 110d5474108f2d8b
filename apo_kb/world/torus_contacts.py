"""Tori against round surfaces: a bar in a pulley's groove (the torus's inner
side across a cylinder), and a torus round a coaxial cylinder or sphere (a
ring on a post, a ring in a bore, a ball resting in a ring).

Each test takes the torus, the other surface (world frame), the triangles of
each, the tolerances and whether the torus (or the pulley) is the manipulated
object, and returns ``(kind, normals, area)`` or None, like the tests of
:mod:`apo_kb.world.contact_pairs`; the normals are analytic, one a degree
along a circle."""

from __future__ import annotations

import math

import numpy as np

from ..geometry.vectors import plane_basis_from_normal
from ..tolerances import INTERVAL_EPS_DEG, RADIUS_RTOL
from .facets import on_facets

__all__ = ["bar_in_groove", "torus_on_round"]


def bar_in_groove(bar, groove, gtri, dt, at, flip):
    """A convex cylinder in a torus's inner side (a bar in a pulley's groove),
    the bar's axis tangent to a circle about the pulley's axis in the tube's
    mid-plane. Of the tube's radius: the straight bar meets the curving groove
    in one cross-section, along the arc of it that the groove's facets cover
    (a half circle in a full groove); the normals are the groove's analytic
    ones there, at most a degree apart, from the groove into the bar (reversed
    when the pulley is the manipulated object). Thinner, resting at the
    groove's bottom: a point contact there (the groove is wider across and
    falls away along the bar). A thicker bar rests on the groove's rims, which
    are not looked for here."""
    c, a = groove.params["centre"], groove.params["axis"]
    big, small = groove.params["major"], groove.params["minor"]
    p, t, radius = bar.params["point"], bar.params["axis"], bar.params["radius"]
    if radius > small * (1.0 + RADIUS_RTOL):
        return None
    thinner = radius < small * (1.0 - RADIUS_RTOL)
    if abs(float(t @ a)) > math.sin(math.radians(at)) or abs(float((p - c) @ a)) > dt:
        return None
    along = float((c - p) @ t)
    q = p + along * t                            # the bar's axis point nearest the pulley's axis
    d = float(np.linalg.norm(q - c))
    seat = big - small + radius if thinner else big  # the bar's axis from the pulley's, seated
    if abs(d - seat) > dt or abs(along) > bar.params.get("height", np.inf) / 2 + dt:
        return None
    u = (q - c) / d
    q0 = c + big * u                              # the tube's centre in that cross-section
    pts = gtri.reshape(-1, 3)
    slab = float(np.linalg.norm(gtri[:, 1] - gtri[:, 0], axis=1).max())
    r = pts - q0
    near = (np.abs(r @ t) <= slab) & (np.abs(np.linalg.norm(r - np.outer(r @ t, t), axis=1) - small) <= dt)
    if not near.any():
        return None
    phi = np.degrees(np.arctan2(r[near] @ a, -(r[near] @ u)))  # 0 at the groove's bottom
    lo, hi = max(float(phi.min()), -90.0), min(float(phi.max()), 90.0)
    if thinner:
        return ("point", (-u if flip else u)[None, :], 0.0) if lo <= 0.0 <= hi else None
    if hi - lo < INTERVAL_EPS_DEG:
        return None
    ang = np.radians(np.linspace(lo, hi, int(np.ceil(hi - lo)) + 1))
    normals = np.cos(ang)[:, None] * u - np.sin(ang)[:, None] * a
    return "curved", (-normals if flip else normals), 0.0


def torus_on_round(torus, other, ttri, otri, dt, at, flip):
    """A torus (a ring's solid) round a coaxial convex cylinder or sphere, or
    inside a coaxial concave cylinder: a circle of contact. A post through
    the ring touches its inner equator when the post's radius is the ring's
    hole (major - minor), a bore its outer equator (major + minor); a ball
    with its centre on the ring's axis rests on the tube where the line from
    the ball's centre to the tube's centre circle meets it, at the distance
    minor + the ball's radius (on the inner, hyperbolic side). Within the
    distance tolerance; the circle's points must lie on both surfaces' facets
    (a cut ring touches along the arc it has). Normals: the other surface's,
    from the torus into the other object, reversed when the torus is the
    manipulated object (``flip``)."""
    if not torus.convex or other.kind not in ("cylinder", "sphere"):
        return None
    c, a = torus.params["centre"], torus.params["axis"]
    big, small = torus.params["major"], torus.params["minor"]
    centre = other.params["point"] if other.kind == "cylinder" else other.params["centre"]
    off = (centre - c) - float((centre - c) @ a) * a
    if math.sqrt(float(off @ off)) > dt:  # not on the ring's axis
        return None
    e1, e2 = plane_basis_from_normal(a)
    phi = np.radians(np.arange(360.0))
    around = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2  # (360, 3) out from the ring's axis
    radius = other.params["radius"]
    if other.kind == "cylinder":
        if abs(float(other.params["axis"] @ a)) < math.cos(math.radians(at)):
            return None
        equator, side, out = (big - small, "inner", -around) if other.convex else (big + small, "outer", around)
        if abs(radius - equator) > dt or torus.params["side"] != side:
            return None
        x = c + equator * around
    else:
        if not other.convex:
            return None
        h = float((centre - c) @ a)
        reach = math.hypot(big, h)  # from the ball's centre to the tube's centre circle
        if abs(reach - (radius + small)) > dt or torus.params["side"] != "inner":
            return None
        tube = c + big * around
        out = (centre - tube) / reach
        x = tube + small * out
    step = 5  # the facets looked at every 5 degrees; each degree takes the nearest look's answer
    seen = np.array([on_facets(ttri, x[k], dt) and on_facets(otri, x[k], dt) for k in range(0, 360, step)])
    keep = np.repeat(seen, step)[(np.arange(360) + step // 2) % 360]
    if not keep.any():
        return None
    normals = out[keep]
    return "line", (-normals if flip else normals), 0.0
