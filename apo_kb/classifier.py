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

import functools
import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .relations import RELATIONS

__all__ = [
    "DEFAULT_TOLERANCE_DEG",
    "DirectionalGroup",
    "Classification",
    "classify",
    "check_normals",
    "group_directions",
]

log = logging.getLogger("apo_kb.classifier")

#: The default angular tolerance, in degrees. Under the 0.5 degree observation
#: noise the classifier is specified to absorb, every decisive angle (two copies
#: of one normal, a 180 degree gap bounded by two normals, an antipodal pair)
#: moves by at most 1 degree; 1.5 leaves half a degree to spare, and still
#: resolves faces 4 degrees apart (measured: tests/normal_sets.py generators at
#: 4 degree features, worst-case noise, no error; at 2.0 degrees, 0.6% wrong).
DEFAULT_TOLERANCE_DEG = 1.5

#: Largest tolerance accepted: beyond it, distinct faces of ordinary parts merge.
MAX_TOLERANCE_DEG = 15.0


@dataclass(frozen=True)
class DirectionalGroup:
    """Contact normals merged into one direction.

    Attributes
    ----------
    direction : (3,) float
        Unit direction (normalised mean of the members).
    count : int
        How many input normals were merged.
    members : tuple of int
        Their indices in the input.
    """

    direction: np.ndarray
    count: int
    members: tuple[int, ...]

    def to_dict(self) -> dict:
        return {"direction": _rounded(self.direction), "count": self.count,
                "members": list(self.members)}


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
        The contact directional groups.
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
    groups: tuple[DirectionalGroup, ...] = ()
    margin_deg: float | None = None
    tolerance_deg: float = DEFAULT_TOLERANCE_DEG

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
            "directions": {k: _rounded(v) for k, v in self.directions.items()},
            "groups": [g.to_dict() for g in self.groups],
            "margin_deg": None if self.margin_deg is None else round(self.margin_deg, 6),
            "tolerance_deg": self.tolerance_deg,
        }


def _rounded(a, digits: int = 9):
    return np.round(np.asarray(a, dtype=float), digits).tolist()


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
    except (TypeError, ValueError) as exc:
        raise InputError(f"contact normals must be numbers; found {normals!r:.80}") from exc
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
    if lo <= 1e-12 * hi or hi == 0.0:
        i = int(np.argmin(lengths))
        raise InputError(f"contact normal {i} has zero length: {a[i].tolist()}")
    return a / lengths[:, None]


def _check_tolerance(tolerance_deg) -> float:
    try:
        t = float(tolerance_deg)
    except (TypeError, ValueError):
        raise InputError(f"tolerance_deg must be a number; found {tolerance_deg!r}") from None
    if not (0.0 < t <= MAX_TOLERANCE_DEG):
        raise InputError(
            f"tolerance_deg must be in (0, {MAX_TOLERANCE_DEG}] degrees; found {tolerance_deg!r}")
    return t


# ----------------------------------------------------------------------------------
# grouping


def group_directions(unit: np.ndarray, tolerance_deg: float = DEFAULT_TOLERANCE_DEG
                     ) -> list[DirectionalGroup]:
    """Merge unit directions closer than the tolerance into directional groups.

    Directions that lie within ``tolerance_deg`` of a common direction are one
    direction: directions are linked when within twice the tolerance of each
    other, each connected set becomes a group, and a set wider than that (a
    finely tessellated curved face chains its facets) is split around mutually
    farthest directions, so that no member lies farther than the tolerance from
    its group's direction. The result depends only on the geometry, not on the
    input order.

    Parameters
    ----------
    unit : (n, 3) float
        Unit directions.
    tolerance_deg : float
        Merge angle in degrees.

    Returns
    -------
    groups : list of DirectionalGroup
        Sorted by decreasing count, then by first member.
    """
    n = len(unit)
    if n == 0:
        return []
    cos_tol = math.cos(math.radians(tolerance_deg))
    if n == 1:
        return [DirectionalGroup(unit[0].copy(), 1, (0,))]
    near = unit @ unit.T >= math.cos(math.radians(2.0 * tolerance_deg))
    # Each index takes the first index it is near; when every set of near
    # directions is a clique that is already the component label. Otherwise
    # propagate the smallest label until nothing changes.
    labels = near.argmax(axis=1)
    if not (near[labels] == near).all():
        while True:
            new = np.where(near, labels[None, :], n).min(axis=1)
            new = new[new]
            if np.array_equal(new, labels):
                break
            labels = new
    members: dict[int, list[int]] = {}
    for i, lab in enumerate(labels.tolist()):
        members.setdefault(lab, []).append(i)
    parts = list(members.values())
    inverse = np.empty(n, dtype=np.intp)
    for k, idx in enumerate(parts):
        inverse[idx] = k
    onehot = np.zeros((len(parts), n))
    onehot[inverse, np.arange(n)] = 1.0
    sums = onehot @ unit
    means = sums / np.sqrt(np.einsum("ij,ij->i", sums, sums))[:, None]
    member_cos = np.einsum("ij,ij->i", unit, means[inverse])
    groups = []
    if (member_cos >= cos_tol).all():
        for k, idx in enumerate(parts):
            groups.append(DirectionalGroup(means[k], len(idx), tuple(idx)))
    else:
        wide = (member_cos < cos_tol).tolist()
        for k, idx in enumerate(parts):
            if any(wide[i] for i in idx):
                groups.extend(_split_wide(unit, np.array(idx), cos_tol))
            else:
                groups.append(DirectionalGroup(means[k], len(idx), tuple(idx)))
    groups.sort(key=lambda g: (-g.count, g.members[0]))
    return groups


def _split_wide(unit: np.ndarray, idx: np.ndarray, cos_tol: float) -> list[DirectionalGroup]:
    mean = unit[idx].sum(axis=0)
    norm = _norm(mean)
    if norm > 0:
        mean = mean / norm
        if (unit[idx] @ mean).min() >= cos_tol:
            return [DirectionalGroup(mean, len(idx), tuple(int(i) for i in idx))]
    # Farthest-point seeding: start from the member farthest from the mean, add the
    # member farthest from all seeds until every member is within the tolerance.
    pts = unit[idx]
    seeds = [int(np.argmin(pts @ mean)) if norm > 0 else 0]
    best = pts @ pts[seeds[0]]
    while best.min() < cos_tol:
        s = int(np.argmin(best))
        seeds.append(s)
        best = np.maximum(best, pts @ pts[s])
    assign = np.argmax(pts @ pts[seeds].T, axis=1)
    out = []
    for k in range(len(seeds)):
        members = idx[assign == k]
        d = unit[members].sum(axis=0)
        out.append(DirectionalGroup(d / _norm(d), len(members),
                                    tuple(int(i) for i in members)))
    return out


# ----------------------------------------------------------------------------------
# the classifier


def classify(normals, tolerance_deg: float = DEFAULT_TOLERANCE_DEG) -> Classification:
    """Classify contact normals into one of the ten assembly relations.

    Parameters
    ----------
    normals : (n, 3) array_like
        Contact normals pointing from the environment into the manipulated
        object. Any count from 0 up, any length (they are normalised), any order,
        duplicates allowed.
    tolerance_deg : float, optional
        Angular tolerance in degrees (default :data:`DEFAULT_TOLERANCE_DEG`).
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
    groups = tuple(group_directions(unit, tol))
    dirs = np.array([g.direction for g in groups]).reshape(-1, 3)
    name, directions, margin = _classify_directions(dirs, tol)
    info = RELATIONS[name]
    result = Classification(name=name, dim=info.dim, lin=info.lin, region=info.region,
                            directions=directions, groups=groups, margin_deg=margin,
                            tolerance_deg=tol)
    _verify(result, dirs)
    log.debug("classified %d normals in %d groups as %s", len(unit), len(groups), name)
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
        return "3d-b", {"pole": _canonical_sign(axis)}, None
    # Rank 2 or 3. Try the plane through d[0] and the direction least parallel
    # to it. If every direction lies within eps = sin(tol) of some plane, any
    # three have |det| <= 3 eps (1 + eps); a larger one proves rank 3. Only the
    # band between needs the minimax plane search.
    k = int(np.argmin(first))
    normal = _cross3(d[0], d[k])
    length = _norm(normal)
    dev = np.abs(d @ normal)
    worst = float(dev.max()) / length
    if worst <= sin_tol:
        return _classify_planar(d, normal / length, tol)
    if worst * length > 3.0 * sin_tol * (1.0 + sin_tol):
        return _classify_spatial(d, tol, sin_tol)
    # The least-squares plane's root-mean-square sine is a lower bound for the
    # minimax plane's largest, so a large smallest eigenvalue also proves rank 3.
    evals, evecs = np.linalg.eigh(d.T @ d)
    plane_n = None
    if evals[0] <= g * sin_tol * sin_tol:
        plane_n = _plane_fit(d, evecs[:, 0], sin_tol)
    if plane_n is not None:
        return _classify_planar(d, plane_n, tol)
    return _classify_spatial(d, tol, sin_tol)


def _line_fit(d: np.ndarray, principal: np.ndarray, cos_tol: float) -> np.ndarray | None:
    """An axis within the tolerance of every direction (up to sign), or None.

    Candidates: the principal axis of the second moments, and the directions.
    """
    cands = np.vstack([principal, d])
    worst = np.abs(cands @ d.T).min(axis=1)
    k = int(np.argmax(worst))
    if worst[k] >= cos_tol:
        return cands[k] / _norm(cands[k])
    return None


def _plane_fit(d: np.ndarray, lsq_normal: np.ndarray, sin_tol: float) -> np.ndarray | None:
    """A unit plane normal with every direction within the tolerance of the plane.

    Tries the least-squares plane, then the planes through pairs of
    well-separated directions: the minimax plane passes within the tolerance of
    any two of its directions, so the best pair plane is within the noise of it.
    """
    if np.abs(d @ lsq_normal).max() <= sin_tol:
        return lsq_normal
    i, j = _pairs(len(d))
    c = _cross(d[i], d[j])
    lens = _rownorm(c)
    ok = lens > 2 * sin_tol
    if ok.any():
        c = c[ok] / lens[ok, None]
        worst = np.abs(c @ d.T).max(axis=1)
        k = int(np.argmin(worst))
        if worst[k] <= sin_tol:
            return c[k]
    return None


def _plane_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane normal to unit ``n``."""
    x, y, z = n.tolist()
    a = (1.0, 0.0, 0.0) if abs(x) < 0.9 else (0.0, 1.0, 0.0)
    e1 = _crs((x, y, z), a)
    k = 1.0 / math.sqrt(_dot(e1, e1))
    e1 = (e1[0] * k, e1[1] * k, e1[2] * k)
    e2 = _crs((x, y, z), e1)
    return np.array(e1), np.array(e2)


def _largest_gap(d: np.ndarray, e1: np.ndarray, e2: np.ndarray):
    """Largest circular gap between the directions' angles in the plane (e1, e2).

    Returns
    -------
    gap_deg : float
    start_deg : float
        Angle at which the empty gap begins (counter-clockwise from e1). The
        admissible directions lie opposite the gap: those within 90 degrees of
        every direction form the sector from ``start - 90`` to
        ``start + gap + 90``, of width ``gap - 180``, centred on
        ``start + gap / 2 + 180``.
    """
    ang = sorted(np.degrees(np.arctan2(d @ e2, d @ e1)).tolist())
    ang.append(ang[0] + 360.0)
    gap, k = max((ang[i + 1] - ang[i], i) for i in range(len(ang) - 1))
    return gap, ang[k]


def _dir_in_plane(deg: float, e1, e2) -> np.ndarray:
    r = math.radians(deg)
    v = math.cos(r) * e1 + math.sin(r) * e2
    return v / math.sqrt(float(v @ v))


def _classify_planar(d: np.ndarray, n: np.ndarray, tol: float):
    """Rank 2: all directions within the tolerance of the plane normal to ``n``."""
    e1, e2 = _plane_basis(n)
    gap, start = _largest_gap(d, e1, e2)
    axis = _canonical_sign(n)
    if gap > 180.0 + tol:
        centre = _dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        return "3d-c", {"centre": centre, "edge_axis": axis}, (gap - 180.0) / 2.0
    if gap < 180.0 - tol:
        return "3d-e", {"axis": axis}, None
    centre = _dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
    plane_normal = _canonical_sign(_cross3(centre, axis))
    return "3d-d", {"centre": centre, "plane_normal": plane_normal,
                    "ends": np.vstack([axis, -axis])}, None


def _classify_spatial(d: np.ndarray, tol: float, sin_tol: float):
    """Rank 3: the directions span space; lin(C) = 0."""
    # Two directions within tol of opposite leave no direction a margin above
    # sin(tol / 2), so an antipodal pair rules out 3d-f without the margin.
    axes = _antipodal_axes(d, tol)
    if not axes:
        p = _min_norm_point(d)
        margin = float(_norm(p))
        if margin > sin_tol:
            centre = p / margin
            corners = _polygon_corners(d, tol)
            return "3d-f", {"centre": centre, "corners": corners}, math.degrees(math.asin(min(margin, 1.0)))
        return _classify_no_axis(d, tol, sin_tol, p)
    if len(axes) == 1:
        return _classify_about_axis(d, axes[0], tol)
    return _classify_two_axes(d, axes, sin_tol)


def _antipodal_axes(d: np.ndarray, tol: float) -> list[np.ndarray]:
    """Distinct axes of direction pairs within ``tol`` of opposite."""
    cos_tol = math.cos(math.radians(tol))
    i, j = _pairs(len(d))
    hits = np.flatnonzero(np.einsum("ij,ij->i", d[i], d[j]) <= -cos_tol)
    axes: list[np.ndarray] = []
    for h in hits.tolist():
        u = d[i[h]] - d[j[h]]
        u = u / _norm(u)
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
    e1, e2 = _plane_basis(u)
    proj = off_axis - np.outer(off_axis @ u, u)
    gap, start = _largest_gap(proj, e1, e2)
    if gap > 180.0 + tol:
        centre = _dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)
        ends = np.vstack([_dir_in_plane(start - 90.0, e1, e2),
                          _dir_in_plane(start + gap + 90.0, e1, e2)])
        return "3d-g", {"centre": centre, "ends": ends}, None
    if gap >= 180.0 - tol:
        return "3d-h", {"direction": _dir_in_plane(start + gap / 2.0 + 180.0, e1, e2)}, None
    return "3d-i", {}, None


def _classify_two_axes(d: np.ndarray, axes: list[np.ndarray], sin_tol: float):
    """Two or more antipodal axes: C lies on the line normal to two of them."""
    a = np.array(axes)
    i, j = _pairs(len(a))
    c = _cross(a[i], a[j])
    k = int(np.argmax(_rownorm(c)))
    w = c[k] / _norm(c[k])
    if np.abs(a @ w).max() > sin_tol:
        return "3d-i", {}, None  # three independent axes pin every direction
    s = d @ w
    if s.min() >= -sin_tol:
        return "3d-h", {"direction": w}, None
    if s.max() <= sin_tol:
        return "3d-h", {"direction": -w}, None
    return "3d-i", {}, None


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
    norm_p = _norm(p)
    if norm_p > 1e-12:
        return "3d-h", {"direction": p / norm_p}, None
    w, value = _deepest_facet_direction(d)
    if w is not None and value >= -sin_tol:
        return "3d-h", {"direction": w}, None
    return "3d-i", {}, None


def _deepest_facet_direction(d: np.ndarray):
    """For directions whose hull contains the origin: the direction ``w`` that
    maximises ``min_i d_i . w`` and that value (<= 0).

    Every facet of the hull is a triangle of directions with all others on
    one side; for the facet nearest the origin (distance ``delta``), its inner
    normal gives ``min_i d_i . w = -delta``, the best possible.
    """
    n = len(d)
    if n < 3:
        return None, -1.0
    i, j, k = _triples(n)
    a, b, c = d[i], d[j], d[k]
    nrm = _cross(b - a, c - a)
    lens = _rownorm(nrm)
    ok = lens > 1e-12
    if not ok.any():
        return None, -1.0
    nrm = nrm[ok] / lens[ok, None]
    a = a[ok]
    side = d @ nrm.T - np.einsum("ij,ij->i", a, nrm)[None, :]  # (n, facets)
    eps = 1e-9
    outward = (side <= eps).all(axis=0)
    inward = (side >= -eps).all(axis=0)
    nrm = np.where(inward[:, None], -nrm, nrm)  # make every facet normal point out
    facet = outward | inward
    if not facet.any():
        return None, -1.0
    delta = np.einsum("ij,ij->i", a, nrm)[facet]  # distance of the plane from the origin
    best = int(np.argmin(delta))
    return -nrm[facet][best], -float(delta[best])


def _feasible_rays(d: np.ndarray, slack: float) -> np.ndarray:
    """Candidate edge rays ``+-(d_i x d_j)`` that satisfy every constraint within ``slack``."""
    i, j = _pairs(len(d))
    c = _cross(d[i], d[j])
    lens = _rownorm(c)
    ok = lens > 1e-9
    c = c[ok] / lens[ok, None]
    c = np.vstack([c, -c])
    feas = (c @ d.T).min(axis=1) >= -slack
    return c[feas]


def _polygon_corners(d: np.ndarray, tol: float) -> np.ndarray:
    """Corner directions of a full-dimensional region (its cone's extreme rays),
    rays closer than the tolerance merged."""
    rays = _feasible_rays(d, 1e-9)
    if len(rays) == 0:
        return np.zeros((0, 3))
    near = rays @ rays.T >= math.cos(math.radians(tol))
    keep: list[int] = []
    for k in range(len(rays)):
        if not any(near[k, m] for m in keep):
            keep.append(k)
    return rays[keep]


def _min_norm_point(p: np.ndarray, max_iter: int = 100) -> np.ndarray:
    """The point of the convex hull of the rows of ``p`` closest to the origin.

    Wolfe's (1976) algorithm: an active simplex grows by the most violating point
    and shrinks along the segment to its affine minimum-norm point; finite and
    exact up to floating point. In 3-D the simplex has at most four points, so
    the affine projections are closed forms, computed in plain floats (numpy's
    per-call overhead dominates at this size).

    Parameters
    ----------
    p : (n, 3) float

    Returns
    -------
    x : (3,) float
        Zero when the origin is in the hull.
    """
    pts = [tuple(r) for r in p.tolist()]
    eps = 1e-12
    sq = [a * a + b * b + c * c for a, b, c in pts]
    active = [min(range(len(pts)), key=sq.__getitem__)]
    w = [1.0]
    for _ in range(max_iter):
        x = _combine(pts, active, w)
        xx = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
        if xx <= eps:
            return np.zeros(3)
        dots = [a * x[0] + b * x[1] + c * x[2] for a, b, c in pts]
        j = min(range(len(pts)), key=dots.__getitem__)
        if xx - dots[j] <= 1e-12 * max(1.0, xx) or j in active:
            return np.array(x)
        active.append(j)
        w.append(0.0)
        while True:
            v = _affine_min_norm_weights([pts[a] for a in active])
            if v is not None and min(v) > eps:
                w = v
                if len(active) == 4:
                    return np.zeros(3)
                break
            if v is None:  # degenerate simplex: drop the newest point's partner
                v = [0.0] * (len(active) - 1) + [1.0]
            theta = min(wi / (wi - vi) for wi, vi in zip(w, v) if vi <= eps)
            w = [(1 - theta) * wi + theta * vi for wi, vi in zip(w, v)]
            keep = [i for i, wi in enumerate(w) if wi > eps]
            active = [active[i] for i in keep]
            total = sum(w[i] for i in keep)
            w = [w[i] / total for i in keep]
    return np.array(_combine(pts, active, w))


def _combine(pts, active, w):
    x0 = x1 = x2 = 0.0
    for a, wi in zip(active, w):
        q = pts[a]
        x0 += wi * q[0]
        x1 += wi * q[1]
        x2 += wi * q[2]
    return (x0, x1, x2)


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _crs(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _affine_min_norm_weights(q):
    """Barycentric weights of the minimum-norm point of the affine hull of ``q``.

    ``q`` has 1 to 4 points; returns None when they are affinely dependent.
    """
    k = len(q)
    if k == 1:
        return [1.0]
    if k == 2:
        d = _sub(q[1], q[0])
        dd = _dot(d, d)
        if dd <= 1e-24:
            return None
        t = -_dot(q[0], d) / dd
        return [1.0 - t, t]
    if k == 3:
        e1, e2 = _sub(q[1], q[0]), _sub(q[2], q[0])
        n = _crs(e1, e2)
        nn = _dot(n, n)
        if nn <= 1e-24:
            return None
        # Projection of the origin on the plane, then barycentric coordinates.
        s = _dot(n, q[0]) / nn
        x = (n[0] * s, n[1] * s, n[2] * s)
        w1 = _dot(_crs(_sub(q[2], x), _sub(q[0], x)), n) / nn
        w2 = _dot(_crs(_sub(q[0], x), _sub(q[1], x)), n) / nn
        return [1.0 - w1 - w2, w1, w2]
    a, b, c, d = q
    vol = _dot(_sub(b, a), _crs(_sub(c, a), _sub(d, a)))
    if abs(vol) <= 1e-18:
        return None
    # Barycentric coordinates of the origin in the tetrahedron.
    wb = _dot(_sub((0.0, 0.0, 0.0), a), _crs(_sub(c, a), _sub(d, a))) / vol
    wc = _dot(_sub(b, a), _crs(_sub((0.0, 0.0, 0.0), a), _sub(d, a))) / vol
    wd = _dot(_sub(b, a), _crs(_sub(c, a), _sub((0.0, 0.0, 0.0), a))) / vol
    return [1.0 - wb - wc - wd, wb, wc, wd]


@functools.lru_cache(maxsize=64)
def _triples(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index arrays of the triples i < j < k of n items (cached)."""
    idx = np.array([(a, b, c) for a in range(n) for b in range(a + 1, n) for c in range(b + 1, n)],
                   dtype=np.intp).reshape(-1, 3)
    out = tuple(idx[:, m].copy() for m in range(3))
    for o in out:
        o.setflags(write=False)
    return out


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays of the pairs i < j of n items (cached: np.triu_indices is slow)."""
    i, j = np.triu_indices(n, 1)
    i.setflags(write=False)
    j.setflags(write=False)
    return i, j


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross costs ~40 us a call)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(_crs(a.tolist(), b.tolist()))


def _norm(v: np.ndarray) -> float:
    return math.sqrt(float(v @ v))


def _rownorm(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def _canonical_sign(v: np.ndarray) -> np.ndarray:
    """``v`` or ``-v``, unit, whichever has its largest-magnitude component positive."""
    c = np.asarray(v, dtype=float).tolist()
    k = 1.0 / math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
    big = max(c, key=abs)
    if big < 0:
        k = -k
    return np.array([c[0] * k, c[1] * k, c[2] * k])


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
        raise AssertionError(
            f"internal error: a {result.name} representative direction violates a contact "
            f"by {math.degrees(math.asin(min(1.0, -float(worst)))):.3f} degrees")
