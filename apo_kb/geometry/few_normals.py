"""The classifier's decisions on few normals, in plain floats.

A recognised step hands :func:`~apo_kb.geometry.classifier.classify` a handful of
normals. Up to :data:`~apo_kb.geometry.vectors.PLAIN_LIMIT` of them, numpy's cost
per call (a microsecond or two) is more than the arithmetic, and the general path
makes some fifty calls; this module makes the same decisions on tuples of floats
and calls numpy only where a search over many candidates runs (the region's
corners, the deepest hull facet, the fit of several antipodal axes). Where the
general path searches a band of uncertain cases (a line or a plane fit, a group
wider than the tolerance), :func:`classify_few` returns ``None`` and the general
path decides. ``tests/geometry/test_few_normals.py`` holds the two paths equal.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..tolerances import BARYCENTRIC_EPS, ZERO_LENGTH
from .axes import antipodal_axes_plain, classify_about_axis, classify_two_axes, confirm_empty
from .cones import min_norm_point, min_norm_simplex
from .corners import polygon_corners
from .grouping import Grouping, plain_groups
from .planar import classify_planar, planar_from_members
from .vectors import canonical_sign, cross3, dot3, sub3

__all__ = ["classify_few"]


def classify_few(rows: list, tol: float):
    """``(grouping, name, directions, margin_deg, group directions)`` of unit
    normals (``rows``: lists of three floats), as the general classifier finds
    them (the group directions as tuples), or ``None`` where it must decide."""
    cos_tol, sin_tol, cos_link = _trig(tol)
    groups = plain_groups(rows, cos_tol, cos_link)
    if groups is None:
        return None
    labels, d, counts, linked = groups
    decided = _decide(d, tol, cos_tol, sin_tol, cos_link)
    if decided is None:
        return None
    name, directions, margin = decided
    # Groups of repeats are their normals; groups of different normals are not.
    if linked and _least_dot(rows, d, labels) < 1.0 - ZERO_LENGTH:
        if name in ("3d-c", "3d-d", "3d-e"):
            name, directions, margin = planar_from_members(name, directions, margin, np.array(rows), tol)
        elif name == "3d-f":  # the normals' own largest margin (ties split the groups)
            p = min_norm_point(rows)
            length = math.sqrt(float(p @ p))
            if length > ZERO_LENGTH:
                directions = dict(directions, centre=p / length)
    grouping = Grouping(labels, d, counts)
    return grouping, name, directions, margin, d


@functools.lru_cache(maxsize=16)
def _trig(tol: float) -> tuple[float, float, float]:
    """cos and sin of the tolerance, cos of twice it (the link angle)."""
    r = math.radians(tol)
    return math.cos(r), math.sin(r), math.cos(2.0 * r)


def _least_dot(rows: list, d: list, labels: list) -> float:
    """The least dot product of a row with its group's direction."""
    least = 1.0
    for (x, y, z), g in zip(rows, labels):
        a, b, c = d[g]
        least = min(least, a * x + b * y + c * z)
    return least


def _decide(d: list, tol: float, cos_tol: float, sin_tol: float, cos_link: float):
    """``_classify_directions`` of the general path on group directions as tuples."""
    x0 = d[0]
    a, b, c = x0
    signs = [a * x + b * y + c * z for x, y, z in d]
    first = list(map(abs, signs))
    lo = min(first)
    if lo < cos_tol:
        if lo >= cos_link:
            return None  # a line fit decides
    else:
        if min(signs) > 0:
            return "3d-a", {"normal": x0}, 90.0
        if max(signs) < 0:
            return "3d-a", {"normal": _scaled(x0, -1.0)}, 90.0
        return "3d-b", {"pole": canonical_sign(x0)}, None
    n = cross3(x0, d[first.index(lo)])
    length = math.sqrt(dot3(n, n))
    a, b, c = n
    worst = max([abs(a * x + b * y + c * z) for x, y, z in d]) / length  # a list: quicker than a generator
    if worst <= sin_tol:
        return classify_planar(d, _scaled(n, 1.0 / length), tol)
    if worst * length > 3.0 * sin_tol * (1.0 + sin_tol):
        return _spatial(d, tol, cos_tol, sin_tol)
    return None  # a plane fit decides


def _spatial(d: list, tol: float, cos_tol: float, sin_tol: float):
    """``_classify_spatial`` on tuples: rank 3."""
    axes = antipodal_axes_plain(d, cos_tol)
    if not axes:
        p, active = simplex = min_norm_simplex(d)
        margin = math.sqrt(dot3(p, p))
        if margin > sin_tol:
            centre = _scaled(p, 1.0 / margin)
            return "3d-f", {"centre": centre, "corners": polygon_corners(d, centre, tol)}, \
                math.degrees(math.asin(min(margin, 1.0)))
        if margin > ZERO_LENGTH:
            return "3d-h", {"direction": _scaled(p, 1.0 / margin)}, None
        return _confirm_empty_around(d, simplex, sin_tol)
    if len(axes) > 1:
        return classify_two_axes(d, axes, sin_tol)
    return classify_about_axis(d, axes[0], tol)


def _confirm_empty_around(d: list, simplex: tuple, sin_tol: float):
    """``confirm_empty`` for directions whose hull holds the origin, without the
    facet search where Wolfe's last simplex (``(point, active)``) is a triangle
    through the origin with every direction on one side: that is the hull's
    facet nearest the origin (with no antipodal pair no hull edge passes near
    it), and its inner normal the 3d-h direction."""
    if len(simplex[1]) == 3:
        a, b, c = (d[i] for i in simplex[1])
        n = cross3(sub3(b, a), sub3(c, a))
        length = math.sqrt(dot3(n, n))
        if length > ZERO_LENGTH:
            n = _scaled(n, 1.0 / length)
            off = dot3(a, n)
            side = [r[0] * n[0] + r[1] * n[1] + r[2] * n[2] - off for r in d]
            if min(side) >= -BARYCENTRIC_EPS or max(side) <= BARYCENTRIC_EPS:
                if min(side) < -BARYCENTRIC_EPS:
                    n, off = _scaled(n, -1.0), -off
                return ("3d-h", {"direction": n}, None) if off >= -sin_tol else ("3d-i", {}, None)
    return confirm_empty(d, sin_tol, simplex)


def _scaled(v: tuple, k: float) -> tuple:
    return (v[0] * k, v[1] * k, v[2] * k)
