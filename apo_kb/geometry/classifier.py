"""The classifier: the assembly relation of a set of contact normals.

A contact between the manipulated object and its environment, with the unit normal
``N`` pointing from the environment into the manipulated object, allows only the
translations ``dT`` with ``N . dT >= 0``. All contacts together allow the polyhedral
cone ``C = {x : N_i . x >= 0}``; its trace on the Gaussian sphere is the *admissible
region*. Its shape falls into exactly ten classes, fixed by two integers:

* ``lin(C) = 3 - rank(N)``, the dimension of the largest subspace inside ``C``;
* ``dim(C) = 3 - lin(P)``, where ``P`` is the positive hull of the normals (``C``'s
  dual cone) and ``lin(P)`` the dimension of the largest subspace inside ``P``.

The classifier decides both combinatorially: grouping of equal directions, a
minimax line or plane fit for the rank, the largest angular gap in a plane, the
minimum-norm point of the normals' convex hull (Wolfe's algorithm) for the largest
margin, and antipodal pairs for lineality. No direction is sampled.

Every decision compares an angle with one tolerance ``tolerance_deg``: directions
within it of a common direction are one, a normal within it of a plane lies in the plane,
two normals within it of opposite are antipodal, and a region thinner than it is
lower-dimensional. See ``docs/relations.md``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ApoInternalError, InputError
from ..tolerances import DEFAULT_ANGLE_DEG, MAX_ANGLE_DEG, ZERO_LENGTH
from .cones import (antipodal_pairs, deepest_facet_direction, min_norm_point, pairs, polygon_corners,
                    polygon_corners_hull)
from .grouping import DirectionalGroup, Grouping, grouping_of
from .planar import classify_planar, cross3_np, dir_in_plane, largest_gap, planar_from_members
from .relations import RELATIONS
from .vectors import canonical_sign, cross_rows, json_rounded, plane_basis_from_normal, row_norms

__all__ = ["Classification", "classify", "check_normals"]

log = logging.getLogger("apo_kb.classifier")

#: Up to this many directional groups the all-pairs methods decide (quick for
#: few); above it the KD-tree and convex-hull ones (O(g log g)).
_FEW = 64


def _length(v: np.ndarray) -> float:
    return math.sqrt(float(v @ v))


@dataclass(frozen=True)
class Classification:
    """The assembly relation of a set of contact normals, with its region.

    Attributes
    ----------
    name : str
        One of :data:`RELATION_NAMES`.
    dim, lin : int
        Dimension and lineality of the admissible cone.
    region : str
        The region's shape on the Gaussian sphere.
    directions : dict
        Representative directions, by name (see :data:`RELATIONS`): unit (3,)
        arrays, or (k, 3) arrays for ``corners`` and ``ends``.
    groups : tuple of DirectionalGroup
        The contact directional groups (built when first asked for).
    grouping : Grouping
        The same groups as arrays.
    margin_deg : float or None
        For full-dimensional regions, the angle by which the centre direction
        clears every contact plane (the largest possible).
    tolerance_deg : float
        The tolerance the classification used.
    """

    name: str
    dim: int
    lin: int
    region: str
    directions: dict = field(default_factory=dict)
    grouping: Grouping = field(default_factory=lambda: grouping_of(np.zeros((0, 3))), repr=False)
    margin_deg: float | None = None
    tolerance_deg: float = DEFAULT_ANGLE_DEG

    def __repr__(self) -> str:
        c = self.centre
        centre = "" if c is None else ", centre (" + ", ".join(f"{round(float(x), 6) + 0.0:g}" for x in c) + ")"
        return f"Classification({self.name}: {self.region}, {len(self.grouping.counts)} directional groups{centre})"

    @property
    def groups(self) -> tuple[DirectionalGroup, ...]:
        """The contact directional groups, largest first (built once, by the grouping)."""
        return self.grouping.groups

    @property
    def centre(self) -> np.ndarray | None:
        """A direction inside the region, as central as the region allows.

        The normal for 3d-a, the centre for 3d-c, 3d-d, 3d-f and 3d-g, the point
        for 3d-h, one of the two axis directions for 3d-e; ``None`` for 3d-s,
        3d-b (every direction of a whole circle is as central) and 3d-i.
        """
        for key in ("centre", "normal", "direction", "axis"):
            if key in self.directions:
                return self.directions[key]
        return None

    def to_dict(self) -> dict:
        """A JSON-ready dictionary (``relation``, ``dim``, ``lin``, ...)."""
        return {
            "relation": self.name,
            "dim": self.dim,
            "lin": self.lin,
            "region": self.region,
            "directions": {k: json_rounded(v) for k, v in self.directions.items()},
            "groups": [g.to_dict() for g in self.groups],
            "margin_deg": json_rounded(self.margin_deg),
            "tolerance_deg": self.tolerance_deg,
        }


# ----------------------------------------------------------------------------------
# input checks


def check_normals(normals) -> np.ndarray:
    """Validate contact normals and return them as unit vectors.

    Parameters
    ----------
    normals : (n, 3) array_like
        Contact normals, environment to manipulated object; any length, any count
        from 0 up. A single (3,) vector is taken as one normal.

    Returns
    -------
    unit : (n, 3) float
        The normals scaled to unit length.

    Raises
    ------
    InputError
        For a wrong shape, a non-finite value or a zero-length normal.
    """
    try:
        a = np.asarray(normals, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"contact normals must be numbers of shape (n, 3); found {str(normals)[:80]!r}") from None
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"contact normals must have shape (n, 3); found shape {a.shape}")
    lengths = np.sqrt(np.einsum("ij,ij->i", a, a))
    lo, hi = float(lengths.min()), float(lengths.max())
    if not math.isfinite(hi) or hi != hi or lo != lo:  # NaN fails every comparison
        bad = ~np.isfinite(a).all(axis=1)
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"contact normal {i} is not finite: {a[i].tolist()}")
    if lo <= ZERO_LENGTH * hi or hi == 0.0:
        i = int(np.argmin(lengths))
        raise InputError(f"contact normal {i} has zero length: {a[i].tolist()}")
    return a / lengths[:, None]


def _check_tolerance(tolerance_deg) -> float:
    try:
        t = float(tolerance_deg)
    except (TypeError, ValueError):
        raise InputError(f"tolerance_deg must be a number; found {tolerance_deg!r}") from None
    if not (0.0 < t <= MAX_ANGLE_DEG):
        raise InputError(
            f"tolerance_deg must be in (0, {MAX_ANGLE_DEG}] degrees; found {tolerance_deg!r}")
    return t


# ----------------------------------------------------------------------------------
# the classifier


def classify(normals, tolerance_deg: float = DEFAULT_ANGLE_DEG) -> Classification:
    """Classify contact normals into one of the ten assembly relations.

    Parameters
    ----------
    normals : (n, 3) array_like
        Contact normals pointing from the environment into the manipulated
        object. Any count from 0 up, any length (they are normalised), any order,
        duplicates allowed.
    tolerance_deg : float, optional
        Angular tolerance in degrees (default :data:`DEFAULT_ANGLE_DEG`).
        Normals within it of a common direction merge, a normal within it of a plane lies in the
        plane, two normals within it of opposite are antipodal, and an admissible
        region narrower than it counts as lower-dimensional.

    Returns
    -------
    Classification
        ``.name`` is one of ``3d-s 3d-a 3d-b 3d-c 3d-d 3d-e 3d-f 3d-g 3d-h 3d-i``;
        ``.directions`` holds the region's representative directions, each
        verified to lie in the region (within the tolerance).

    Raises
    ------
    InputError
        For a wrong shape, a NaN or infinite value, a zero normal, or a tolerance
        out of range.

    Examples
    --------
    >>> classify([[0, 0, 1]]).name
    '3d-a'
    >>> classify([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]).name
    '3d-e'
    """
    tol = _check_tolerance(tolerance_deg)
    unit = check_normals(normals)
    grouping = grouping_of(unit, tol)
    dirs = grouping.directions
    name, directions, margin = _classify_directions(dirs, tol)
    # Groups of repeats are their normals; groups of different normals are not.
    merged = len(unit) > len(dirs) and \
        float(np.einsum("ij,ij->i", unit, dirs[grouping.labels]).min()) < 1.0 - ZERO_LENGTH
    if name in ("3d-c", "3d-d", "3d-e") and merged:
        name, directions, margin = planar_from_members(name, directions, margin, unit, tol)
    elif name == "3d-f" and merged:  # the normals' own largest margin (ties split the groups)
        p = min_norm_point(unit)
        if _length(p) > ZERO_LENGTH:
            directions = dict(directions, centre=p / _length(p))
    info = RELATIONS[name]
    result = Classification(name=name, dim=info.dim, lin=info.lin, region=info.region,
                            directions=directions, grouping=grouping, margin_deg=margin,
                            tolerance_deg=tol)
    _verify(result, dirs)
    log.debug("classified %d normals in %d groups as %s", len(unit), len(dirs), name)
    return result


def _classify_directions(d: np.ndarray, tol: float):
    """Return (name, directions, margin_deg) for unit group directions ``d``."""
    g = len(d)
    if g == 0:
        return "3d-s", {}, 90.0
    sin_tol = math.sin(math.radians(tol))
    cos_tol = math.cos(math.radians(tol))
    # Rank 1: one axis within the tolerance of every direction. The first
    # direction is within 2 tol of that axis' other members, so it decides fast.
    first = np.abs(d @ d[0])
    lo = float(first.min())
    if lo >= cos_tol:
        axis = d[0]
    elif lo >= math.cos(math.radians(2.0 * tol)):
        evals, evecs = np.linalg.eigh(d.T @ d)
        axis = _line_fit(d, evecs[:, 2], cos_tol)
    else:
        axis = None
    if axis is not None:
        signs = d @ axis
        if (signs > 0).all() or (signs < 0).all():
            normal = axis if signs[0] > 0 else -axis
            return "3d-a", {"normal": normal}, 90.0
        return "3d-b", {"pole": canonical_sign(axis)}, None
    # Rank 2 or 3. Try the plane through d[0] and the direction least parallel
    # to it. If every direction lies within eps = sin(tol) of some plane, any
    # three have |det| <= 3 eps (1 + eps); a larger one proves rank 3. Only the
    # band between needs the minimax plane search.
    k = int(np.argmin(first))
    normal = cross3_np(d[0], d[k])
    length = _length(normal)
    dev = np.abs(d @ normal)
    worst = float(dev.max()) / length
    if worst <= sin_tol:
        return classify_planar(d, normal / length, tol)
    if worst * length > 3.0 * sin_tol * (1.0 + sin_tol):
        return _classify_spatial(d, tol, sin_tol)
    # The least-squares plane's root-mean-square sine is a lower bound for the
    # minimax plane's largest, so a large smallest eigenvalue also proves rank 3.
    evals, evecs = np.linalg.eigh(d.T @ d)
    plane_n = None
    if evals[0] <= g * sin_tol * sin_tol:
        plane_n = _plane_fit(d, evecs[:, 0], sin_tol)
    if plane_n is not None:
        return classify_planar(d, plane_n, tol)
    return _classify_spatial(d, tol, sin_tol)


def _line_fit(d: np.ndarray, principal: np.ndarray, cos_tol: float) -> np.ndarray | None:
    """An axis within the tolerance of every direction (up to sign), or None.

    Candidates: the principal axis of the second moments, and the directions.
    """
    cands = np.vstack([principal, d])
    worst = np.abs(cands @ d.T).min(axis=1)
    k = int(np.argmax(worst))
    if worst[k] >= cos_tol:
        return cands[k] / _length(cands[k])
    return None


def _plane_fit(d: np.ndarray, lsq_normal: np.ndarray, sin_tol: float) -> np.ndarray | None:
    """A unit plane normal with every direction within the tolerance of the plane.

    Tries the least-squares plane, then the planes through pairs of
    well-separated directions: the minimax plane passes within the tolerance of
    any two of its directions, so the best pair plane is within the noise of it.
    """
    if np.abs(d @ lsq_normal).max() <= sin_tol:
        return lsq_normal
    i, j = pairs(len(d))
    c = cross_rows(d[i], d[j])
    lens = row_norms(c)
    ok = lens > 2 * sin_tol
    if ok.any():
        c = c[ok] / lens[ok, None]
        worst = np.abs(c @ d.T).max(axis=1)
        k = int(np.argmin(worst))
        if worst[k] <= sin_tol:
            return c[k]
    return None


def _confirm_empty(d: np.ndarray, sin_tol: float):
    """3d-i only when no direction clears every normal within the tolerance:
    the best direction is the inner normal of the normals' hull's facet nearest
    the origin (the gap about one antipodal axis, itself off by up to the
    tolerance, and the plane of close axes can miss the one direction of a 3d-h)."""
    best, value = deepest_facet_direction(d)
    if best is not None and value >= -sin_tol:
        return "3d-h", {"direction": best}, None
    return "3d-i", {}, None


def _classify_spatial(d: np.ndarray, tol: float, sin_tol: float):
    """Rank 3: the directions span space; lin(C) = 0."""
    # Two directions within tol of opposite leave no direction a margin above
    # sin(tol / 2), so an antipodal pair rules out 3d-f without the margin.
    axes = _antipodal_axes(d, tol)
    if not axes:
        p = min_norm_point(d)
        margin = float(_length(p))
        if margin > sin_tol:
            centre = p / margin
            corners = polygon_corners(d, tol) if len(d) <= _FEW else polygon_corners_hull(d, centre, tol)
            return "3d-f", {"centre": centre, "corners": corners}, math.degrees(math.asin(min(margin, 1.0)))
        return _classify_no_axis(d, tol, sin_tol, p)
    if len(axes) == 1:
        return _classify_about_axis(d, axes[0], tol)
    return _classify_two_axes(d, axes, sin_tol)


def _antipodal_axes(d: np.ndarray, tol: float) -> list[np.ndarray]:
    """Distinct axes of direction pairs within ``tol`` of opposite (of many
    pairs, every pair's axis, or one when all are parallel)."""
    cos_tol = math.cos(math.radians(tol))
    if len(d) <= _FEW:
        i, j = pairs(len(d))
    else:
        i, j = antipodal_pairs(d, tol)
    if not len(i):
        return []
    hits = np.flatnonzero(np.einsum("ij,ij->i", d[i], d[j]) <= -cos_tol)
    if len(hits) > _FEW:
        u = d[i[hits]] - d[j[hits]]
        u = u / row_norms(u)[:, None]
        if (np.abs(u @ u[0]) >= cos_tol).all():
            return [u[0]]
        return list(u)  # many axes: their plane is fitted to all of them
    axes: list[np.ndarray] = []
    for h in hits.tolist():
        u = d[i[h]] - d[j[h]]
        u = u / _length(u)
        if all(abs(float(u @ w)) < cos_tol for w in axes):
            axes.append(u)
    return axes


def _classify_about_axis(d: np.ndarray, u: np.ndarray, tol: float):
    """One antipodal axis ``u``: C lies in the plane normal to ``u``.

    For directions ``y`` normal to ``u``, ``s . y`` equals the projection of ``s``
    on that plane dotted with ``y``, so the problem is the 2-D gap problem of the
    other directions' projections.
    """
    cos_tol = math.cos(math.radians(tol))
    off_axis = d[np.abs(d @ u) < cos_tol]
    e1, e2 = plane_basis_from_normal(u)
    proj = off_axis - np.outer(off_axis @ u, u)
    gap, start = largest_gap(proj, e1, e2)
    if gap > 180.0 + tol:
        centre = dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        ends = np.vstack([dir_in_plane(start - 90.0, e1, e2),
                          dir_in_plane(start + gap + 90.0, e1, e2)])
        return "3d-g", {"centre": centre, "ends": ends}, None
    if gap >= 180.0 - tol:
        return "3d-h", {"direction": dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)}, None
    return _confirm_empty(d, math.sin(math.radians(tol)))


def _classify_two_axes(d: np.ndarray, axes: list[np.ndarray], sin_tol: float):
    """Two or more antipodal axes: C lies on the line normal to their plane.

    The plane is fitted to every axis (least squares: each pair's axis is off
    by up to the tolerance, so the plane of any two can be tilted by as much);
    an axis farther than the tolerance from it pins the last direction."""
    a = np.array(axes)
    w = np.linalg.eigh(a.T @ a)[1][:, 0]
    if np.abs(a @ w).max() > sin_tol:
        return "3d-i", {}, None  # three independent axes pin every direction
    s = d @ w
    if s.min() >= -sin_tol:
        return "3d-h", {"direction": w}, None
    if s.max() <= sin_tol:
        return "3d-h", {"direction": -w}, None
    return _confirm_empty(d, sin_tol)  # axes close to each other fix their plane poorly


def _classify_no_axis(d: np.ndarray, tol: float, sin_tol: float, p: np.ndarray):
    """No antipodal pair and no margin above the tolerance: one point or empty.

    Without an antipodal pair the positive hull cannot contain just a line, so
    a region without margin is a single point (the normal of a plane the
    directions positively span; with noise, a sliver thinner than the
    tolerance) or empty. The best direction ``w`` maximises ``min_i d_i . w``:
    the normalised minimum-norm point when the margin is positive, else the
    inner normal of the convex hull's facet nearest the origin, whose distance
    is the worst violation. Within the tolerance it is the 3d-h point.
    """
    norm_p = _length(p)
    if norm_p > ZERO_LENGTH:
        return "3d-h", {"direction": p / norm_p}, None
    return _confirm_empty(d, sin_tol)


# Directions a classification reports that lie in the admissible region; the
# others (``pole``, ``plane_normal``, ``edge_axis`` of a lune is inside) describe it.
_IN_REGION = {"normal", "centre", "corners", "ends", "direction", "axis", "edge_axis"}


def _verify(result: Classification, d: np.ndarray) -> None:
    """Check that every in-region representative direction satisfies every contact."""
    if len(d) == 0:
        return
    parts = []
    for key, v in result.directions.items():
        if key not in _IN_REGION:
            continue
        vs = np.atleast_2d(v)
        parts.append(vs)
        if key in ("axis", "edge_axis"):  # both senses are in the region
            parts.append(-vs)
    if not parts:
        return
    worst = (np.vstack(parts) @ d.T).min()
    slack = math.sin(math.radians(2.0 * result.tolerance_deg))
    if worst < -slack:
        raise ApoInternalError(
            f"a {result.name} representative direction violates a contact "
            f"by {math.degrees(math.asin(min(1.0, -float(worst)))):.3f} degrees")
