"""Relations that a large set of normals proves without its directional
groups: a ball of normals (3d-i) and a pointed cone of them (3d-f). The
groups are what the classifier reasons on; building them is most of the cost
of thousands of normals, and these proofs show the groups' own path would end
at the same relation."""

from __future__ import annotations

import math

import numpy as np

from .cones import min_norm_point, surrounds_origin
from .corners import polygon_corners
from .planar import cross3_np

__all__ = ["proved_without_groups"]


def proved_without_groups(unit: np.ndarray, tol: float):
    """``(name, directions, margin_deg)`` where unit normals (n, 3) prove
    their relation without their groups at tolerance ``tol`` (degrees), or
    None.

    A ball of normals (a ball held all round) is 3d-i: every normal lies
    within tol of its group's direction, so a tetrahedron of normals around
    the origin deeper than sin(tol) + 2 sin(tol / 2) makes the groups' hull
    hold a ball deeper than sin(tol), which no line or plane within tol of
    every group allows: the groups' path ends at 3d-i too.
    """
    rad = math.radians(tol)
    if surrounds_origin(unit, math.sin(rad) + 2.0 * math.sin(rad / 2.0)):
        return "3d-i", {}, None
    cone = _pointed_cone(unit, tol)
    return None if cone is None else ("3d-f",) + cone


def _pointed_cone(unit: np.ndarray, tol: float):
    """``(directions, margin_deg)`` of a 3d-f cone of normals proved without
    their groups (a ball in a conical seat, a dense cap), or None.

    If three normals span a volume (|det|) above 3 s (1 + s), s = sin(tol) +
    2 sin(tol / 2), no plane lies within s of every normal, so none within
    sin(tol) of every group: the groups span space; so too if the normals'
    least-squares plane has a root-mean-square sine above s (no plane's
    largest is less). A group's direction is the mean of members within tol
    of it: if every normal clears a plane through the origin by more than
    sin(tol) (the normals' minimum-norm point is longer), so does every mean,
    so the groups have that margin, no two of them are within tol of
    opposite, and none surround the origin. Their own path then ends at 3d-f
    too; the centre and the margin are the normals' own (as where groups merge
    normals), the corners the extreme rays of the normals' region.
    """
    sin_tol = math.sin(math.radians(tol))
    s = sin_tol + 2.0 * math.sin(math.radians(tol) / 2.0)
    a = unit[0]
    b = unit[int(np.argmin(np.abs(unit @ a)))]
    if float(np.abs(unit @ cross3_np(a, b)).max()) <= 3.0 * s * (1.0 + s) * (1.0 + 1e-9) and \
            float(np.linalg.eigvalsh(unit.T @ unit)[0]) <= len(unit) * s * s * (1.0 + 1e-9):
        return None  # the cheap proofs first: most sets that fail them are a line or a plane
    p = min_norm_point(unit)
    margin = float(np.linalg.norm(p))
    if margin <= sin_tol * (1.0 + 1e-9):
        return None
    centre = p / margin
    return ({"centre": centre, "corners": polygon_corners(unit, centre, tol)},
            math.degrees(math.asin(min(margin, 1.0))))
