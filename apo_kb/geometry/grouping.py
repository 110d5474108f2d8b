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
    assign = np.argmax(pts @ pts[seeds].T, axis=1)
    out = []
    for k in range(len(seeds)):
        members = idx[assign == k]
        d = unit[members].sum(axis=0)
        out.append(DirectionalGroup(d / math.hypot(*d), len(members),
                                    tuple(int(i) for i in members)))
    return out
