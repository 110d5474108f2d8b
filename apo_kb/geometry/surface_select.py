"""Surfaces of a body chosen by their geometry, not their name.

A feature in a scene names the surface its properties go on; where the
surface has no useful name (a mesh's bore, a STEP face the file leaves
unnamed), ``select: {kind: cylinder, radius: [5.9, 6.1], axis: [0, 0, 1],
along: [0, 20]}`` chooses it: :func:`surfaces_matching` returns every surface
that meets each given criterion.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["surfaces_matching", "radii_of", "extent_along"]


def radii_of(srf) -> tuple[float, ...]:
    """The radii of a curved surface (a cone's two ends, a torus's tube and
    ring), or () for a plane or facet."""
    p = srf.params
    if srf.kind in ("cylinder", "sphere"):
        return (float(p["radius"]),)
    if srf.kind == "cone":
        return (float(p["radius_bottom"]), float(p["radius_top"]))
    if srf.kind == "torus":
        return (float(p["minor"]), float(p["major"]))
    return ()


def extent_along(srf, body, axis) -> tuple[float, float]:
    """Where the surface's triangles lie along the unit ``axis`` (3,) from the
    body's origin: (least, most)."""
    t = body.vertices[body.surface_triangles(srf.index)].reshape(-1, 3) @ axis
    return float(t.min()), float(t.max())


def surfaces_matching(body, kind=None, radius=None, axis=None, along=None, tolerance: float = 1e-6,
                      angle_deg: float = 1.0) -> list:
    """The surfaces of ``body`` that meet every criterion given.

    Parameters
    ----------
    body : Body
    kind : str, optional
        plane, cylinder, cone, sphere, torus.
    radius : (2,) float, optional
        Every radius of the surface (:func:`radii_of`) within [least, most].
    axis : (3,) float, optional
        A cylinder's, cone's or torus's axis (either way), or a plane's normal,
        within ``angle_deg`` of it.
    along : (2,) float, optional
        The surface lies within [least, most] along ``axis`` (or, without it,
        its own axis) from the body's origin.
    tolerance : float
        Slack on the radius and extent bounds, body units.

    Returns
    -------
    list of GlobalSurface
    """
    out = []
    unit = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
    cos = math.cos(math.radians(angle_deg))
    for srf in body.surfaces:
        if kind is not None and srf.kind != kind:
            continue
        if radius is not None:
            r = radii_of(srf)
            if not r or min(r) < radius[0] - tolerance or max(r) > radius[1] + tolerance:
                continue
        own = srf.params.get("axis", srf.params.get("normal"))
        if unit is not None and (own is None or abs(float(np.dot(own, unit))) < cos):
            continue
        if along is not None:
            direction = unit if unit is not None else (None if own is None else np.asarray(own, float))
            if direction is None:
                continue
            lo, hi = extent_along(srf, body, direction)
            if lo < along[0] - tolerance or hi > along[1] + tolerance:
                continue
        out.append(srf)
    return out
