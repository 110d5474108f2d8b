"""Directional groups: contact normals closer than the tolerance merged into one direction."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..tolerances import DEFAULT_ANGLE_DEG
from .vectors import json_rounded

__all__ = ["DirectionalGroup", "group_directions"]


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


def group_directions(unit: np.ndarray, tolerance_deg: float = DEFAULT_ANGLE_DEG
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
    labels = _components(unit, tolerance_deg) if n > _DENSE_LIMIT else _dense_components(unit, tolerance_deg)
    members: dict[int, list[int]] = {}
    for i, lab in enumerate(labels.tolist()):
        members.setdefault(lab, []).append(i)
    parts = list(members.values())
    inverse = np.empty(n, dtype=np.intp)
    for k, idx in enumerate(parts):
        inverse[idx] = k
    sums = np.zeros((len(parts), 3))
    np.add.at(sums, inverse, unit)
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


def _components(unit: np.ndarray, tolerance_deg: float) -> np.ndarray:
    """The same labels (each component's smallest index) in O(n log n): unit
    vectors within an angle a of each other are within the chord 2 sin(a / 2).
    Directions are binned in cells of a side so small that a cell's members
    are all linked (a cluster of repeats costs nothing), and cells up to two
    apart are linked when a KD-tree finds two members within the chord."""
    from scipy.spatial import cKDTree  # heavy: only sets of many directions need it

    n = len(unit)
    chord = 2.0 * math.sin(math.radians(tolerance_deg)) * (1 + 1e-12)  # the chord of twice the tolerance
    keys = np.floor(unit / (chord / math.sqrt(3.0))).astype(np.int64)
    cells: dict[tuple, list[int]] = {}
    for i, k in enumerate(map(tuple, keys.tolist())):
        cells.setdefault(k, []).append(i)
    parent = {k: k for k in cells}

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    trees: dict[tuple, object] = {}
    for k, idx in cells.items():
        for d in _HALF_NEIGHBOURS:
            other = (k[0] + d[0], k[1] + d[1], k[2] + d[2])
            if other not in cells or find(k) == find(other):
                continue
            a, b = (k, other) if len(cells[k]) >= len(cells[other]) else (other, k)
            if a not in trees:
                trees[a] = cKDTree(unit[cells[a]])
            dist, _ = trees[a].query(unit[cells[b]], k=1, distance_upper_bound=chord)
            if np.isfinite(dist).any():
                parent[find(k)] = find(other)
    labels = np.empty(n, dtype=np.intp)
    first: dict[tuple, int] = {}
    for k, idx in cells.items():
        root = find(k)
        first[root] = min(first.get(root, n), idx[0])
    for k, idx in cells.items():
        labels[idx] = first[find(k)]
    return labels


#: Half of the cells that can hold a member within the chord (a cell's side is
#: the chord over the square root of 3, so up to two cells away along an axis):
#: each pair of cells is looked at once.
_HALF_NEIGHBOURS = [(dx, dy, dz) for dx in range(-2, 3) for dy in range(-2, 3) for dz in range(-2, 3)
                    if (dx, dy, dz) > (0, 0, 0)]


def _split_wide(unit: np.ndarray, idx: np.ndarray, cos_tol: float) -> list[DirectionalGroup]:
    mean = unit[idx].sum(axis=0)
    norm = math.hypot(*mean)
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
    if len(seeds) <= _DENSE_LIMIT:
        assign = np.argmax(pts @ pts[seeds].T, axis=1)
    else:  # the nearest seed from a KD-tree: no (members x seeds) matrix
        from scipy.spatial import cKDTree  # heavy: only many directions need it

        assign = cKDTree(pts[seeds]).query(pts, k=1)[1]
    out = []
    order = np.argsort(assign, kind="stable")  # members of each seed, in input order
    bounds = np.searchsorted(assign[order], np.arange(len(seeds) + 1))
    for k in range(len(seeds)):
        members = idx[order[bounds[k]:bounds[k + 1]]]
        d = unit[members].sum(axis=0)
        out.append(DirectionalGroup(d / math.hypot(*d), len(members),
                                    tuple(int(i) for i in members)))
    return out
