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
from .axes import FEW, antipodal_axes, classify_about_axis, classify_two_axes, confirm_empty
from .cones import min_norm_point, pairs, surrounds_origin
from .corners import polygon_corners
from .few_normals import classify_few
from .grouping import DirectionalGroup, Grouping, grouping_of
from .planar import classify_planar, cross3_np, planar_from_members
from .relations import RELATIONS
from .ungrouped import proved_without_groups
from .vectors import (PLAIN_LIMIT, canonical_sign, cross_rows, json_rounded, plane_basis_from_normal, row_norms,
                      snapped)

__all__ = ["Classification", "classify", "check_normals", "unit_rows_plain"]

log = logging.getLogger("apo_kb.classifier")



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
    sq = np.einsum("ij,ij->i", a, a)
    lo, hi = float(sq.min()), float(sq.max())  # a NaN carries through both: the range test fails
    if not _TINY_SQ < lo <= hi < _HUGE_SQ:
        return _unit_carefully(a)  # a length outside the safe range of squares, a NaN or an infinity
    if lo <= ZERO_LENGTH * ZERO_LENGTH * hi:
        i = int(np.argmin(sq))
        raise InputError(f"contact normal {i} has zero length: {a[i].tolist()}")
    return a / np.sqrt(sq)[:, None]


def unit_rows_plain(normals) -> list | None:
    """:func:`check_normals` in plain floats for 1 to :data:`PLAIN_LIMIT`
    normals: unit rows as lists of three floats; ``None`` for any other count
    and for anything check_normals must scale or refuse (a non-finite value,
    a length whose square over- or underflows, a zero normal), which it then
    does. Up to that many, numpy's cost per call is more than the arithmetic."""
    try:
        a = np.asarray(normals, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return None
    if a.shape[-1:] != (3,) or a.ndim > 2 or not 0 < a.size <= 3 * PLAIN_LIMIT:
        return None
    raw = a.tolist() if a.ndim == 2 else [a.tolist()]
    sq = [x * x + y * y + z * z for x, y, z in raw]
    lo, hi = min(sq), max(sq)
    if not (_TINY_SQ < lo <= hi < _HUGE_SQ and math.isfinite(sum(sq))) or lo <= ZERO_LENGTH * ZERO_LENGTH * hi:
        return None
    return [[x / r, y / r, z / r] for (x, y, z), r in zip(raw, map(math.sqrt, sq))]


#: Squared lengths between these are computed without overflow or lost digits.
_TINY_SQ, _HUGE_SQ = 1e-290, 1e290


def _unit_carefully(a: np.ndarray) -> np.ndarray:
    """Unit rows of ``a`` scaled first by their largest component (no square
    overflows or underflows), or the error for a non-finite or zero row."""
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"contact normal {i} is not finite: {a[i].tolist()}")
    big = np.abs(a).max(axis=1)
    if big.min() == 0.0:
        i = int(np.argmin(big))
        raise InputError(f"contact normal {i} has zero length: {a[i].tolist()}")
    scaled = a / big[:, None]
    lengths = np.sqrt(np.einsum("ij,ij->i", scaled, scaled)) * big
    if float(lengths.min()) <= ZERO_LENGTH * float(lengths.max()):
        i = int(np.argmin(lengths))
        raise InputError(f"contact normal {i} has zero length: {a[i].tolist()}")
    return scaled / np.sqrt(np.einsum("ij,ij->i", scaled, scaled))[:, None]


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
    rows = unit_rows_plain(normals)
    few = None if rows is None else classify_few(rows, tol)
    if few is None:
        unit = check_normals(normals)
        n = len(unit)
    else:
        n = len(rows)
    grouping, name, directions, margin, dirs = few or _classify_general(unit, tol)
    if dirs is not None:
        _verify(name, directions, dirs, tol)
    info = RELATIONS[name]
    # Every field set directly: a frozen dataclass's __init__ sets each through
    # object.__setattr__, a twentieth of a small set's call.
    result = object.__new__(Classification)
    result.__dict__.update(name=name, dim=info.dim, lin=info.lin, region=info.region,
                           directions={k: snapped(v) for k, v in directions.items()},
                           grouping=grouping, margin_deg=margin, tolerance_deg=tol)
    log.debug("classified %d normals in %s groups as %s", n, "unneeded" if dirs is None else len(dirs), name)
    return result


def _classify_general(unit: np.ndarray, tol: float):
    """``(grouping, name, directions, margin_deg, group directions)`` of unit
    normals, any count (no group directions when the groups were not needed)."""
    if len(unit) > FEW:  # a ball or a pointed cone of normals: their groups are not needed
        proved = proved_without_groups(unit, tol)
        if proved is not None:
            return (Grouping.deferred(lambda: grouping_of(unit, tol)),) + proved + (None,)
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
    return grouping, name, directions, margin, dirs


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
    k = int(np.argmin(first))
    lo = float(first[k])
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
            return "3d-a", {"normal": axis if signs[0] > 0 else -axis}, 90.0
        return "3d-b", {"pole": canonical_sign(axis)}, None
    # Rank 2 or 3. Try the plane through d[0] and the direction least parallel
    # to it. If every direction lies within eps = sin(tol) of some plane, any
    # three have |det| <= 3 eps (1 + eps); a larger one proves rank 3. Only the
    # band between needs the minimax plane search.
    normal = cross3_np(d[0], d[k])
    length = _length(normal)
    worst = float(np.abs(d @ normal).max()) / length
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
    Of many directions (every pair would be O(g^3) time and memory) the
    minimax plane itself, near the least-squares one, from a linear programme.
    """
    if np.abs(d @ lsq_normal).max() <= sin_tol:
        return lsq_normal
    if len(d) > FEW:
        w = _minimax_plane(d, lsq_normal)
        return w if np.abs(d @ w).max() <= sin_tol else None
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


def _minimax_plane(d: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The unit normal ``w = near + p e1 + q e2`` (normalised) that minimises
    ``max |d_i . w|``: an LP in (p, q, t) with two constraints a direction
    (``|d_i . w| <= t``; the length of ``w`` only makes the sines smaller)."""
    from scipy.optimize import linprog  # heavy: only a band case of many directions needs it

    e1, e2 = plane_basis_from_normal(near)
    a0, a1, a2 = d @ near, d @ e1, d @ e2
    ones = np.ones(len(d))
    lhs = np.vstack([np.stack([a1, a2, -ones], axis=1), np.stack([-a1, -a2, -ones], axis=1)])
    res = linprog([0.0, 0.0, 1.0], A_ub=lhs, b_ub=np.concatenate([-a0, a0]),
                  bounds=[(None, None), (None, None), (0.0, None)], method="highs")
    if res.status != 0:
        return near
    w = near + res.x[0] * e1 + res.x[1] * e2
    return w / _length(w)


def _classify_spatial(d: np.ndarray, tol: float, sin_tol: float):
    """Rank 3: the directions span space; lin(C) = 0."""
    # Directions all round (a ball's facets) are 3d-i at any tolerance below
    # the depth of the origin in their hull: four of them prove it.
    if len(d) > FEW and surrounds_origin(d, sin_tol):
        return "3d-i", {}, None
    # Two directions within tol of opposite leave no direction a margin above
    # sin(tol / 2), so an antipodal pair rules out 3d-f without the margin.
    axes = antipodal_axes(d, tol)
    if not axes:
        p = min_norm_point(d)
        margin = float(_length(p))
        if margin > sin_tol:
            centre = p / margin
            corners = polygon_corners(d, centre, tol)
            return "3d-f", {"centre": centre, "corners": corners}, math.degrees(math.asin(min(margin, 1.0)))
        return _classify_no_axis(d, tol, sin_tol, p)
    if len(axes) == 1:
        return classify_about_axis(d, axes[0], tol)
    return classify_two_axes(d, axes, sin_tol)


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
    return confirm_empty(d, sin_tol)


# Directions a classification reports that lie in the admissible region; the
# others (``pole``, ``plane_normal``, ``edge_axis`` of a lune is inside) describe it.
_IN_REGION = {"normal", "centre", "corners", "ends", "direction", "axis", "edge_axis"}
# Of an axis both senses are in the region.
_BOTH_SENSES = {"axis", "edge_axis"}


def _verify(name: str, directions: dict, d, tol: float) -> None:
    """Check that every in-region representative direction (arrays, or single
    directions as tuples) satisfies every contact (group directions ``d``: an
    array, or few rows as tuples)."""
    if len(d) == 0:
        return
    vecs: list = []
    for key, v in directions.items():
        if key not in _IN_REGION:
            continue
        if isinstance(v, tuple):
            vecs.append(v)
            if key in _BOTH_SENSES:
                vecs.append((-v[0], -v[1], -v[2]))
            continue
        rows = v.tolist()
        rows = rows if not rows or isinstance(rows[0], list) else [rows]
        vecs.extend(rows)
        if key in _BOTH_SENSES:
            vecs.extend([-x for x in r] for r in rows)
    if not vecs:
        return
    if len(d) * len(vecs) <= PLAIN_LIMIT * 8:
        rows = d if isinstance(d, list) else d.tolist()
        worst = min([a * x + b * y + c * z for x, y, z in rows for a, b, c in vecs])
    else:
        worst = float((np.array(vecs) @ np.asarray(d).T).min())
    slack = math.sin(math.radians(2.0 * tol))
    if worst < -slack:
        raise ApoInternalError(
            f"a {name} representative direction violates a contact "
            f"by {math.degrees(math.asin(min(1.0, -float(worst)))):.3f} degrees")
