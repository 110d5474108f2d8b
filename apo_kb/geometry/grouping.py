"""Directional groups: contact normals closer than the tolerance merged into one direction."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..tolerances import DEFAULT_ANGLE_DEG
from .direction_links import linked_components
from .vectors import PLAIN_LIMIT, json_rounded, unit_rows

__all__ = ["DirectionalGroup", "Grouping", "group_directions", "grouping_of", "plain_groups"]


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
        return {"direction": json_rounded(self.direction), "count": self.count,
                "members": list(self.members)}

    def __repr__(self) -> str:
        d = ", ".join(f"{x:.3g}" for x in self.direction)
        return f"DirectionalGroup(direction=({d}), count={self.count})"


class Grouping:
    """Directional groups as arrays: what the classifier needs, without one
    object a group (a finely tessellated ball in a socket makes thousands).
    Immutable; the few-normals path builds it from lists, made arrays when
    first read (most callers read only the relation), and a classification
    that needs no groups (:meth:`deferred`) builds it only when read.

    Attributes
    ----------
    labels : (n,) int
        The group of each input direction.
    directions : (g, 3) float
        Unit direction of each group (normalised mean of its members).
    counts : (g,) int
        Members of each group; groups are ordered by decreasing count, then by
        their first member.
    """

    def __init__(self, labels, directions, counts):
        object.__setattr__(self, "_raw", [labels, directions, counts])
        object.__setattr__(self, "_make", None)

    @classmethod
    def deferred(cls, make) -> "Grouping":
        """The grouping that ``make()`` (a function returning a :class:`Grouping`)
        returns, made when first read."""
        self = cls(None, None, None)
        object.__setattr__(self, "_make", make)
        return self

    def __setattr__(self, name, value):
        raise AttributeError(f"Grouping is immutable: cannot set {name!r}")

    def _array(self, k: int, dtype, shape) -> np.ndarray:
        if self._make is not None:
            made = self._make()
            self._raw[:] = [made.labels, made.directions, made.counts]
            object.__setattr__(self, "_make", None)
        a = self._raw[k]
        if not isinstance(a, np.ndarray):
            a = self._raw[k] = np.array(a, dtype=dtype).reshape(shape)
        return a

    @property
    def labels(self) -> np.ndarray:
        return self._array(0, np.intp, (-1,))

    @property
    def directions(self) -> np.ndarray:
        return self._array(1, float, (-1, 3))

    @property
    def counts(self) -> np.ndarray:
        return self._array(2, np.intp, (-1,))

    def __repr__(self) -> str:
        return f"Grouping({len(self.counts)} groups of {len(self.labels)} directions)"

    @cached_property
    def groups(self) -> tuple[DirectionalGroup, ...]:
        """The groups as :class:`DirectionalGroup` objects, in order."""
        if not len(self.counts):
            return ()
        order = np.argsort(self.labels, kind="stable")
        cuts = np.cumsum(self.counts)[:-1]
        return tuple(DirectionalGroup(self.directions[k], int(self.counts[k]), tuple(m.tolist()))
                     for k, m in enumerate(np.split(order, cuts)))


def group_directions(unit: np.ndarray, tolerance_deg: float = DEFAULT_ANGLE_DEG
                     ) -> list[DirectionalGroup]:
    """Merge unit directions closer than the tolerance into directional groups.

    Directions that lie within ``tolerance_deg`` of a common direction are one
    direction: directions are linked when within twice the tolerance of each
    other, each connected set becomes a group, and a set wider than that (a
    finely tessellated curved face chains its facets) is split, so that no
    member lies farther than the tolerance from its group's direction: around
    mutually farthest directions, or, above ``_GRID_LIMIT`` members, by the
    cells of a grid on the sphere. The result depends only on the geometry, not
    on the input order.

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
    return list(grouping_of(unit, tolerance_deg).groups)


def grouping_of(unit: np.ndarray, tolerance_deg: float = DEFAULT_ANGLE_DEG) -> Grouping:
    """The groups of :func:`group_directions` (same parameters) as arrays, in
    O(n log n) time and O(n) memory."""
    n = len(unit)
    if n == 0:
        return Grouping(np.zeros(0, dtype=np.intp), np.zeros((0, 3)), np.zeros(0, dtype=np.intp))
    cos_tol = math.cos(math.radians(tolerance_deg))
    if n <= PLAIN_LIMIT:
        plain = plain_groups(unit.tolist(), cos_tol, math.cos(math.radians(2.0 * tolerance_deg)), unit)
        if plain is not None:
            return Grouping(*plain[:3])
    mean = unit.sum(axis=0)
    norm = math.sqrt(float(mean @ mean))
    if norm > 0 and float((unit @ mean).min()) >= cos_tol * norm:  # one group: repeats of one normal
        return Grouping(np.zeros(n, dtype=np.intp), (mean / norm)[None, :], np.array([n]))
    if n <= _DENSE_LIMIT:
        labels = _dense_components(unit, tolerance_deg)  # each component's first member
        first = np.flatnonzero(labels == np.arange(n))
        counts = np.bincount(labels, minlength=n)[first]
        order = np.argsort(-counts, kind="stable")  # ties: by first member
        rank = np.empty(n, dtype=np.intp)
        rank[first[order]] = np.arange(len(first))
        labels = rank[labels]
        means = unit_rows((labels[None, :] == np.arange(len(first))[:, None]) @ unit)
        if (np.einsum("ij,ij->i", unit, means[labels]) >= cos_tol).all():  # no wide group: the common case
            return Grouping(labels, means, counts[order])
    else:
        labels = linked_components(unit, tolerance_deg)
    used = np.zeros(n, dtype=np.intp)  # labels (smallest members) numbered in order, without a sort
    used[labels] = 1
    number = np.cumsum(used) - 1
    labels, count = number[labels], int(number[-1]) + 1
    means = unit_rows(_sums(labels, unit, count))
    wide = np.zeros(count, dtype=bool)
    wide[labels[np.einsum("ij,ij->i", unit, means[labels]) < cos_tol]] = True
    if wide.any():
        labels = labels.copy()
        in_wide = wide[labels]
        if int(in_wide.sum()) > _GRID_LIMIT:  # all wide sets at once, on one grid
            idx = np.flatnonzero(in_wide)
            local = _split_grid(unit[idx], tolerance_deg, labels[idx])
            labels[idx] = count + local
            count += int(local.max()) + 1
        else:
            order = np.argsort(labels, kind="stable")  # members by component, in input order
            bounds = np.searchsorted(labels[order], np.arange(count + 1))
            for k in np.flatnonzero(wide).tolist():
                idx = order[bounds[k]:bounds[k + 1]]
                local = _split_farthest(unit[idx], cos_tol)
                labels[idx] = np.where(local == 0, k, count + local - 1)
                count += int(local.max())
    return _ordered(unit, labels, count)


#: Added to a coordinate of at most 1 in size, rounds it to a multiple of 2^-23.
_GRID = 2.0 ** 29


def plain_groups(rows: list, cos_tol: float, cos_link: float, unit: np.ndarray | None = None
                 ) -> tuple[list, list, list, bool] | None:
    """The groups of few unit directions (``rows``: lists of three floats;
    ``unit``, the same as an array, where the caller has it) in plain floats:
    labels, directions (tuples) and counts, as :class:`Grouping` holds them,
    and whether any group holds directions that are not repeats of one (equal
    to about 1e-7); ``None`` when a component is wider than the
    tolerance (the general path splits it). ``cos_link`` is the cosine of
    twice the tolerance."""
    # Repeats (the points of one face, the same normal scaled) are linked once:
    # rows whose coordinates round to one multiple of 2^-23 (about 1e-7) are
    # one slot. Adding 2^29 rounds so, in one addition a coordinate; rows that
    # straddle a rounding boundary are linked below instead.
    slot: dict[tuple, int] = {}
    of = [slot.setdefault((x + _GRID, y + _GRID, z + _GRID), len(slot)) for x, y, z in rows]
    k = len(slot)
    if k == len(rows):
        links = _linked_pairs(rows, cos_link, unit)
        if not links:  # every group a single direction
            return list(range(k)), [tuple(r) for r in rows], [1] * k, False
        sums, counts = rows, [1] * k
    else:
        distinct, sums, counts = [None] * k, [None] * k, [0] * k
        for c, row in zip(of, rows):
            t = sums[c]
            if t is None:
                distinct[c], sums[c] = row, list(row)
            else:
                t[0] += row[0]
                t[1] += row[1]
                t[2] += row[2]
            counts[c] += 1
        links = _linked_pairs(distinct, cos_link)
        if not links:  # every group a direction and its repeats: no group is wider than 1e-7
            return (*_ordered_plain(of, sums, counts), False)
    root = list(range(k))  # each distinct direction's smallest linked one
    for a, b in links:
        u, v = _root(root, a), _root(root, b)
        root[max(u, v)] = min(u, v)
    comp: dict[int, int] = {}
    merged = [comp.setdefault(_root(root, c), len(comp)) for c in range(k)]  # in first-member order
    total = [[0.0, 0.0, 0.0] for _ in comp]
    size = [0] * len(comp)
    for c, (x, y, z), m in zip(merged, sums, counts):
        t = total[c]
        t[0] += x
        t[1] += y
        t[2] += z
        size[c] += m
    labels, means, size = _ordered_plain([merged[c] for c in of], total, size)
    for g, (x, y, z) in zip(labels, rows):
        m = means[g]
        if x * m[0] + y * m[1] + z * m[2] < cos_tol:
            return None
    return labels, means, size, True


def _ordered_plain(of: list, sums: list, counts: list) -> tuple[list, list, list]:
    """Labels, unit mean directions and counts of components (``of``: each
    row's, numbered in first-member order; ``sums`` and ``counts`` by
    component), largest first, ties by first member."""
    means = []
    for x, y, z in sums:
        s = 1.0 / math.sqrt(x * x + y * y + z * z)
        means.append((x * s, y * s, z * s))
    if counts == sorted(counts, reverse=True):  # already in order (ties by first member)
        return of, means, counts
    order = sorted(range(len(counts)), key=counts.__getitem__, reverse=True)  # stable: ties by first member
    rank = [0] * len(order)
    for g, c in enumerate(order):
        rank[c] = g
    return [rank[c] for c in of], [means[c] for c in order], [counts[c] for c in order]


def _linked_pairs(rows: list, cos_link: float, d: np.ndarray | None = None) -> list[tuple[int, int]]:
    """Pairs ``a < b`` of rows with ``rows[a] . rows[b] >= cos_link``: in plain
    floats for up to eight rows (28 pairs), else from one product matrix (of
    ``d``, the rows as an array, where the caller has it)."""
    if len(rows) > 8:
        d = np.array(rows) if d is None else d
        close = d @ d.T >= cos_link
        if np.count_nonzero(close) == len(d):  # the diagonal alone: the common case
            return []
        a, b = np.nonzero(close)
        return [(i, j) for i, j in zip(a.tolist(), b.tolist()) if i < j]
    out = []
    for a, (x, y, z) in enumerate(rows):
        for b, (p, q, r) in enumerate(rows[a + 1:], a + 1):
            if x * p + y * q + z * r >= cos_link:
                out.append((a, b))
    return out


def _root(root: list, k: int) -> int:
    while root[k] != k:
        k = root[k]
    return k


def _ordered(unit: np.ndarray, labels: np.ndarray, count: int) -> Grouping:
    """Groups renumbered by decreasing count, then first member (labels
    without members dropped)."""
    n = len(labels)
    counts = np.bincount(labels, minlength=count)
    first = np.full(count, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n))
    used = np.flatnonzero(counts)
    order = used[np.argsort(first[used] - counts[used].astype(np.int64) * (n + 1))]  # first is below n + 1
    rank = np.empty(count, dtype=np.intp)
    rank[order] = np.arange(len(order))
    return Grouping(rank[labels], unit_rows(_sums(labels, unit, count)[order]), counts[order])


def _sums(inverse: np.ndarray, unit: np.ndarray, count: int) -> np.ndarray:
    """Row sums (count, 3) of ``unit`` by label (np.add.at is ten times slower)."""
    return np.stack([np.bincount(inverse, weights=unit[:, c], minlength=count) for c in range(3)], axis=1)


#: Above this many directions the links come from a KD-tree (O(n log n) time,
#: O(n) memory) instead of the all-pairs matrix (quicker for few).
_DENSE_LIMIT = 96


def _dense_components(unit: np.ndarray, tolerance_deg: float) -> np.ndarray:
    """Component labels of the directions within twice the tolerance of each
    other, from the all-pairs matrix."""
    n = len(unit)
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
    return labels


def _split_farthest(pts: np.ndarray, cos_tol: float) -> np.ndarray:
    """Local labels (0 first) of a wide set split around farthest seeds: start
    from the member farthest from the mean, add the member farthest from all
    seeds until every member is within the tolerance of one; each member joins
    its nearest seed. A group whose mean (its direction) is then farther than
    the tolerance from a member is split again, in two at least."""
    labels = _nearest_seed(pts, cos_tol, 1)
    while True:
        count = int(labels.max()) + 1
        means = unit_rows(_sums(labels, pts, count))
        bad = np.unique(labels[np.einsum("ij,ij->i", pts, means[labels]) < cos_tol])
        if not len(bad):
            return labels
        for k in bad.tolist():
            idx = np.flatnonzero(labels == k)
            local = _nearest_seed(pts[idx], cos_tol, 2)
            labels[idx] = np.where(local == 0, k, count + local - 1)
            count += int(local.max())


def _nearest_seed(pts: np.ndarray, cos_tol: float, at_least: int) -> np.ndarray:
    """The nearest of farthest seeds for each member (at least ``at_least``
    seeds when there are as many members)."""
    mean = pts.sum(axis=0)
    norm = math.sqrt(float(mean @ mean))
    seeds = [int(np.argmin(pts @ mean)) if norm > 0 else 0]
    best = pts @ pts[seeds[0]]
    while best.min() < cos_tol or len(seeds) < min(at_least, len(pts)):
        s = int(np.argmin(best))
        seeds.append(s)
        best = np.maximum(best, pts @ pts[s])
    if len(seeds) <= _DENSE_LIMIT:
        return np.argmax(pts @ pts[seeds].T, axis=1)
    from scipy.spatial import cKDTree  # heavy: only many directions need it: no (members x seeds) matrix

    return cKDTree(pts[seeds]).query(pts, k=1)[1]


#: When wide components have more members than this together, they are split
#: on a grid (linear) rather than around farthest seeds (a pass over the
#: members for each seed).
_GRID_LIMIT = 128
#: Grid step over the tolerance: a cell's corners lie within 0.85 of the
#: tolerance of its centre, so its members' mean is within the tolerance of
#: nearly all of them; the few cells where it is not are split around seeds.
_GRID_STEP = 1.2


def _split_grid(pts: np.ndarray, tolerance_deg: float, part: np.ndarray) -> np.ndarray:
    """Local labels (from 0) of wide sets split by the cells of an equal-angle
    grid on the faces of a cube (the step is the angle along each face axis),
    no cell across two sets (``part``, the set of each row); a cell with a
    member farther than the tolerance from the cell's mean is split around
    farthest seeds."""
    cos_tol = math.cos(math.radians(tolerance_deg))
    axis = np.argmax(np.abs(pts), axis=1)
    rows = np.arange(len(pts))
    major = pts[rows, axis]
    u = np.arctan2(pts[rows, (axis + 1) % 3], np.abs(major))
    v = np.arctan2(pts[rows, (axis + 2) % 3], np.abs(major))
    step = _GRID_STEP * math.radians(tolerance_deg)
    span = int(math.ceil(math.pi / 4 / step)) + 1
    cu = np.floor(u / step).astype(np.int64) + span
    cv = np.floor(v / step).astype(np.int64) + span
    face = axis * 2 + (major > 0)
    key = ((part.astype(np.int64) * 6 + face) * (2 * span + 1) + cu) * (2 * span + 1) + cv
    _, cell = np.unique(key, return_inverse=True)
    cell = cell.reshape(-1)
    count = int(cell.max()) + 1
    means = unit_rows(_sums(cell, pts, count))
    bad = np.unique(cell[np.einsum("ij,ij->i", pts, means[cell]) < cos_tol])
    for k in bad.tolist():
        idx = np.flatnonzero(cell == k)
        local = _split_farthest(pts[idx], cos_tol)
        cell[idx] = np.where(local == 0, k, count + local - 1)
        count += int(local.max())
    return cell
