"""Polyhedral cones of contact normals: the minimum-norm point of their hull,
the deepest hull facet, antipodal pairs, a proof that directions surround the origin,
and the way in when no direction is free."""

from __future__ import annotations

import functools
import math

import numpy as np

from ..tolerances import BARYCENTRIC_EPS, ZERO_LENGTH
from .vectors import cross_rows, dot3, row_norms

__all__ = ["min_norm_point", "min_norm_simplex", "deepest_facet_direction", "antipodal_pairs", "pairs", "tetrahedron_depth", "surrounds_origin",
           "entry_direction"]

#: Squared size below which a simplex of unit-scale points is degenerate
#: (affinely dependent): ZERO_LENGTH squared.
DEGENERATE_SQ = ZERO_LENGTH * ZERO_LENGTH
#: Volume below which a tetrahedron of unit-scale points is flat.
DEGENERATE_VOLUME = BARYCENTRIC_EPS * BARYCENTRIC_EPS


def deepest_facet_direction(d: np.ndarray):
    """See :func:`_deepest_facet_exact`; above 24 directions from qhull's hull
    (O(g log g)) instead of every triple."""
    if len(d) <= 24:  # every triple: 2,024 facets at most
        return _deepest_facet_exact(d)
    from scipy.spatial import ConvexHull  # heavy: only many directions need it

    try:
        hull = ConvexHull(d)
    except Exception:  # qhull's errors for flat input: every triple decides
        return _deepest_facet_exact(d)
    normals, offsets = hull.equations[:, :3], hull.equations[:, 3]  # n . x + offset <= 0 inside
    best = int(np.argmax(offsets))  # the facet nearest the origin: delta = -offset
    return -normals[best], float(offsets[best])


def _deepest_facet_exact(d: np.ndarray):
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
    nrm = cross_rows(b - a, c - a)
    lens = row_norms(nrm)
    ok = lens > ZERO_LENGTH
    if not ok.any():
        return None, -1.0
    nrm = nrm[ok] / lens[ok, None]
    a = a[ok]
    side = d @ nrm.T - np.einsum("ij,ij->i", a, nrm)[None, :]  # (n, facets)
    eps = BARYCENTRIC_EPS
    outward = (side <= eps).all(axis=0)
    inward = (side >= -eps).all(axis=0)
    nrm = np.where(inward[:, None], -nrm, nrm)  # make every facet normal point out
    facet = outward | inward
    if not facet.any():
        return None, -1.0
    delta = np.einsum("ij,ij->i", a, nrm)[facet]  # distance of the plane from the origin
    best = int(np.argmin(delta))
    return -nrm[facet][best], -float(delta[best])


def antipodal_pairs(d: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``i < j`` (sorted) of directions within ``tol`` of opposite
    (``d_i`` near ``-d_j``), found with a KD-tree: each direction's nearest
    few antipodes, and all of them for the few that have more."""
    from scipy.spatial import cKDTree  # heavy: only many directions need it

    n = len(d)
    r = 2.0 * math.sin(math.radians(tol) / 2.0) * (1 + 1e-12)
    tree = cKDTree(d, balanced_tree=False)
    k = min(_NEAREST_ANTIPODES, n)
    dist, idx = tree.query(-d, k=k, distance_upper_bound=r)
    dist, idx = dist.reshape(n, k), idx.reshape(n, k)
    rows, cols = np.nonzero(np.isfinite(dist))
    i, j = rows, idx[rows, cols]
    crowded = np.flatnonzero(np.isfinite(dist[:, -1])) if k < n else np.zeros(0, dtype=np.intp)
    if len(crowded):  # k antipodes within reach: maybe more
        more = tree.query_ball_point(-d[crowded], r)
        i = np.concatenate([i, np.repeat(crowded, [len(m) for m in more])])
        j = np.concatenate([j, np.concatenate([np.asarray(m, dtype=np.intp) for m in more])])
    keep = i < j  # each pair is found from both ends
    key = np.unique(i[keep].astype(np.int64) * n + j[keep])
    return (key // n).astype(np.intp), (key % n).astype(np.intp)


#: Antipodes a direction's first query asks for (group directions are about a
#: tolerance apart, so rarely more lie within it).
_NEAREST_ANTIPODES = 8


def min_norm_point(p: np.ndarray, max_iter: int = 100) -> np.ndarray:
    """The point of the convex hull of the rows of ``p`` closest to the origin.

    Wolfe's (1976) algorithm: an active simplex grows by the most violating point
    and shrinks along the segment to its affine minimum-norm point; finite and
    exact up to floating point. In 3-D the simplex has at most four points, so
    the affine projections are closed forms, computed in plain floats (numpy's
    per-call overhead dominates at this size).

    Parameters
    ----------
    p : (n, 3) float
        Or a list of (3,) tuples.

    Returns
    -------
    x : (3,) float
        Zero when the origin is in the hull.
    """
    return np.array(min_norm_simplex(p, max_iter)[0])


def min_norm_simplex(p, max_iter: int = 100) -> tuple[tuple, list[int]]:
    """:func:`min_norm_point` as a tuple, with the indices of the points of the
    last active simplex: the origin lies inside it when the point is zero and
    four are active, on it when fewer are."""
    if len(p) > _PLAIN_LIMIT:  # the passes over every point are numpy's
        p = np.asarray(p)
        pts = _PointRows(p)
        first = int(np.argmin(np.einsum("ij,ij->i", p, p)))
        farthest = lambda x: int(np.argmin(p @ np.array(x)))  # noqa: E731
    else:
        pts = p if isinstance(p, list) else [tuple(r) for r in p.tolist()]
        sq = [a * a + b * b + c * c for a, b, c in pts]
        first = sq.index(min(sq))

        def farthest(x):
            u, v, w = x
            dots = [a * u + b * v + c * w for a, b, c in pts]
            return dots.index(min(dots))
    eps = ZERO_LENGTH
    active = [first]
    w = [1.0]
    for _ in range(max_iter):
        x = _combine(pts, active, w)
        xx = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
        if xx <= eps:
            return (0.0, 0.0, 0.0), active
        j = farthest(x)
        if xx - dot3(pts[j], x) <= ZERO_LENGTH * max(1.0, xx) or j in active:
            return x, active
        active.append(j)
        w.append(0.0)
        while True:
            v = _affine_min_norm_weights([pts[a] for a in active])
            if v is not None and min(v) > eps:
                w = v
                if len(active) == 4:
                    return (0.0, 0.0, 0.0), active
                break
            if v is None:  # degenerate simplex: drop the newest point's partner
                v = [0.0] * (len(active) - 1) + [1.0]
            theta = min(wi / (wi - vi) for wi, vi in zip(w, v) if vi <= eps)
            w = [(1 - theta) * wi + theta * vi for wi, vi in zip(w, v)]
            keep = [i for i, wi in enumerate(w) if wi > eps]
            active = [active[i] for i in keep]
            total = sum(w[i] for i in keep)
            w = [w[i] / total for i in keep]
    return _combine(pts, active, w), active


def tetrahedron_depth(tetra: list) -> float:
    """The least distance of the origin from the planes of a tetrahedron's
    faces (four (3,) sequences) when the origin lies inside it; 0 for a flat
    one or an origin outside. Inside, each vertex is farther from the plane
    of the face opposite it than the origin is: a flat tetrahedron, whose
    vertices' sides of the faces are rounding noise, never passes."""
    depth = math.inf
    for k in range(4):
        (px, py, pz), (ax, ay, az), (bx, by, bz), (cx, cy, cz) = (tetra[(k + m) % 4] for m in range(4))
        ux, uy, uz, vx, vy, vz = bx - ax, by - ay, bz - az, cx - ax, cy - ay, cz - az
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        length = math.sqrt(nx * nx + ny * ny + nz * nz)
        origin = -(ax * nx + ay * ny + az * nz)  # the two sides of the face p is opposite
        vertex = (px - ax) * nx + (py - ay) * ny + (pz - az) * nz
        if length <= ZERO_LENGTH or origin * vertex <= 0.0 or abs(vertex) <= abs(origin):
            return 0.0
        depth = min(depth, abs(origin) / length)
    return depth


#: A regular tetrahedron's vertex directions and their opposites: the
#: directions nearest them span a tetrahedron around the origin when the
#: directions cover the sphere.
_TETRAHEDRA = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1],
                        [-1, -1, -1], [-1, 1, 1], [1, -1, 1], [1, 1, -1]], dtype=float).T / math.sqrt(3.0)


def surrounds_origin(d: np.ndarray, depth: float) -> bool:
    """Whether four of the unit directions (n, 3) span a tetrahedron around
    the origin deeper than ``depth``: a proof that the directions' hull holds
    the origin that deep (a ball of directions, 3d-i), found in O(n) from the
    directions nearest a regular tetrahedron's vertices. ``False`` proves
    nothing."""
    nearest = np.argmax(d @ _TETRAHEDRA, axis=0).tolist()
    rows = d[nearest].tolist()
    return tetrahedron_depth(rows[:4]) > depth or tetrahedron_depth(rows[4:]) > depth


#: Up to this many points, Wolfe's passes run on plain floats.
_PLAIN_LIMIT = 64


class _PointRows:
    """Rows of an (n, 3) array as float tuples, converted when first read."""

    def __init__(self, p: np.ndarray):
        self._p = p
        self._rows: dict[int, tuple] = {}

    def __getitem__(self, i: int) -> tuple:
        row = self._rows.get(i)
        if row is None:
            row = self._rows[i] = tuple(self._p[i].tolist())
        return row


def _combine(pts, active, w):
    x0 = x1 = x2 = 0.0
    for a, wi in zip(active, w):
        q = pts[a]
        x0 += wi * q[0]
        x1 += wi * q[1]
        x2 += wi * q[2]
    return (x0, x1, x2)


def _affine_min_norm_weights(q):
    """Barycentric weights of the minimum-norm point of the affine hull of ``q``.

    ``q`` has 1 to 4 points; returns None when they are affinely dependent.
    """
    k = len(q)
    if k == 1:
        return [1.0]
    (ax, ay, az), (bx, by, bz) = q[0], q[1]
    ux, uy, uz = bx - ax, by - ay, bz - az
    if k == 2:
        dd = ux * ux + uy * uy + uz * uz
        if dd <= DEGENERATE_SQ:
            return None
        t = -(ax * ux + ay * uy + az * uz) / dd
        return [1.0 - t, t]
    cx, cy, cz = q[2]
    vx, vy, vz = cx - ax, cy - ay, cz - az
    if k == 3:
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        nn = nx * nx + ny * ny + nz * nz
        if nn <= DEGENERATE_SQ:
            return None
        # The origin's projection x on the plane, then its barycentric coordinates.
        s = (nx * ax + ny * ay + nz * az) / nn
        x, y, z = nx * s, ny * s, nz * s
        w1 = _triple(cx - x, cy - y, cz - z, ax - x, ay - y, az - z, nx, ny, nz) / nn
        w2 = _triple(ax - x, ay - y, az - z, bx - x, by - y, bz - z, nx, ny, nz) / nn
        return [1.0 - w1 - w2, w1, w2]
    dx, dy, dz = q[3]
    ex, ey, ez = dx - ax, dy - ay, dz - az
    vol = _triple(vx, vy, vz, ex, ey, ez, ux, uy, uz)
    if abs(vol) <= DEGENERATE_VOLUME:
        return None
    # Barycentric coordinates of the origin in the tetrahedron.
    wb = _triple(vx, vy, vz, ex, ey, ez, -ax, -ay, -az) / vol
    wc = _triple(-ax, -ay, -az, ex, ey, ez, ux, uy, uz) / vol
    wd = _triple(vx, vy, vz, -ax, -ay, -az, ux, uy, uz) / vol
    return [1.0 - wb - wc - wd, wb, wc, wd]


def _triple(ax, ay, az, bx, by, bz, cx, cy, cz) -> float:
    """``(a x b) . c``."""
    return (ay * bz - az * by) * cx + (az * bx - ax * bz) * cy + (ax * by - ay * bx) * cz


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
def pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays of the pairs i < j of n items (cached: np.triu_indices is slow)."""
    i, j = np.triu_indices(n, 1)
    i.setflags(write=False)
    j.setflags(write=False)
    return i, j



def entry_direction(normals: np.ndarray, weights: np.ndarray, up) -> np.ndarray:
    """The way into a state that leaves no admissible direction (3d-i).

    A snap fit, a ball stud in a socket that holds it past its equator, a part
    pressed into a closed pocket: the part came in from the side where the
    least surface resists it, against which the environment's surfaces push
    it out, summed by area: the direction of ``sum w_i n_i``. Where the
    surfaces balance (a block in a closed box) no side is freer, and ``up``
    is taken.

    Parameters
    ----------
    normals : (n, 3) float
        Unit contact normals, from the environment into the part.
    weights : (n,) float
        Each normal's share of its contact's area.
    up : (3,) float
        The world's up direction.

    Returns
    -------
    direction : (3,) float
        A unit vector.
    """
    n = np.asarray(normals, float).reshape(-1, 3)
    w = np.asarray(weights, float).reshape(-1)
    r = w @ n if len(n) else np.zeros(3)
    length = float(np.linalg.norm(r))
    if length <= 1e-6 * max(float(np.abs(w).sum()), ZERO_LENGTH):
        up = np.asarray(up, float)
        return up / np.linalg.norm(up)
    return r / length
