"""Meshes as CAD programs export them, made into closed solids.

A published STL, OBJ, PLY or GLB of a part is rarely one closed sheet: its
vertices are split where texture or normal seams run, subdivided faces meet in
T-junctions, slivers of no area and copied triangles are left in, a thread
fused to its core leaves edges that four triangles share, and a few tiny holes
stay open. :func:`repair_mesh` mends each of these the way it is known to arise
and says what it did in a :class:`MeshRepair`; what still does not close is
refused by :func:`check_closed` with where the open edges are.

Every step works on plain arrays: ``vertices : (n, 3) float``,
``faces : (m, 3) int``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import manifold3d as mf
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import InputError
from .winding import winding_numbers

__all__ = ["MeshRepair", "repair_mesh", "open_edges", "check_closed", "WELD_RTOL"]

#: Vertices closer than this fraction of the mesh's bounding-box diagonal are
#: one vertex: far below any feature of a part (1e-6 of a 100 mm part is
#: 0.1 micrometre), far above the float32 rounding of an STL (1e-7 relative).
WELD_RTOL = 1e-6
#: A vertex within this fraction of the diagonal of an open edge's line, and
#: strictly between its ends, is a T-junction on that edge.
T_JUNCTION_RTOL = 1e-5
#: The same where the mesh stays open with it: 1 micrometre at a 33 mm part, the
#: rounding of an OBJ in metres to six decimals (NVIDIA's Factory M12 nut, tight).
T_JUNCTION_LOOSE_RTOL = 3e-5
#: A hole is flat when its vertices lie within this fraction of the diagonal
#: of one plane (an OBJ written in metres to six decimals rounds to a micrometre).
FLAT_HOLE_RTOL = 1e-4
#: Most edges a hole may have around it to be closed by a fan of new triangles.
MAX_HOLE_EDGES = 8
#: Most edges of a flat hole (its vertices in one plane: a face left out),
#: triangulated in its plane.
MAX_FLAT_HOLE_EDGES = 512
#: How many open edges an error message lists by place.
SHOWN_OPEN_EDGES = 5


@dataclass(frozen=True)
class MeshRepair:
    """What :func:`repair_mesh` changed, by kind (counts).

    Attributes
    ----------
    welded : int
        Vertices merged into another at the same place (seams).
    t_junctions : int
        Edges split at a vertex lying on them.
    degenerate : int
        Triangles of no area dropped.
    duplicate : int
        Copies of another triangle dropped, and inner walls (triangles with
        solid on both sides).
    non_manifold : int
        Edges shared by four or more triangles, separated into sheets.
    holes : int
        Small holes closed by a fan of triangles.
    flipped : bool
        Whether the whole mesh was turned inside out (its volume was negative).
    """

    welded: int = 0
    t_junctions: int = 0
    degenerate: int = 0
    duplicate: int = 0
    non_manifold: int = 0
    holes: int = 0
    flipped: bool = False
    notes: tuple = field(default=())

    @property
    def changed(self) -> bool:
        return bool(self.welded or self.t_junctions or self.degenerate or self.duplicate
                    or self.non_manifold or self.holes or self.flipped)

    def describe(self) -> str:
        """One line: what was repaired, or ``nothing to repair``."""
        parts = [f"{n} {what}" for n, what in (
            (self.welded, "seam vertices merged"), (self.t_junctions, "T-junctions split"),
            (self.degenerate, "degenerate triangles dropped"), (self.duplicate, "duplicate triangles dropped"),
            (self.non_manifold, "edges shared by four triangles separated"),
            (self.holes, "small holes closed")) if n]
        if self.flipped:
            parts.append("turned outside out")
        return ", ".join(parts) if parts else "nothing to repair"

    def to_dict(self) -> dict:
        return {"welded": self.welded, "t_junctions": self.t_junctions, "degenerate": self.degenerate,
                "duplicate": self.duplicate, "non_manifold": self.non_manifold, "holes": self.holes,
                "flipped": self.flipped}


def repair_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray, MeshRepair]:
    """Close a mesh as CAD exports leave it.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    vertices : (n', 3) float
    faces : (m', 3) int
        Consistently wound, outward, each edge shared by two triangles where
        the repair could close it (see :func:`check_closed`).
    repair : MeshRepair
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    scale = float(np.linalg.norm(np.ptp(v, axis=0))) if len(v) else 1.0
    out = _repaired(v, f, scale, T_JUNCTION_RTOL)
    if len(open_edges(out[1])):
        # a file written to a micrometre puts a vertex meant to lie on an edge up
        # to half of one off it: again with that slack, kept where it closes more
        loose = _repaired(v, f, scale, T_JUNCTION_LOOSE_RTOL)
        if len(open_edges(loose[1])) < len(open_edges(out[1])):
            out = loose
    return out


def _repaired(v, f, scale, t_junction_rtol):
    v, f, welded = _weld(v, f, WELD_RTOL * scale)
    f, degenerate = _drop_degenerate(v, f, 1e-12 * scale * scale)
    f, duplicate = _drop_duplicates(f)
    v, f, t_junctions = _split_t_junctions(v, f, t_junction_rtol * scale)
    f, more = _drop_duplicates(f)
    duplicate += more
    f, walls = _drop_inner_walls(v, f, 1e-4 * scale)
    v, f, non_manifold = _separate_sheets(v, f)
    f, holes = _close_small_holes(v, f, FLAT_HOLE_RTOL * scale)
    f = _rejoin_open_copies(v, f)
    f, flipped = _orient(v, f)
    return v, f, MeshRepair(welded, t_junctions, degenerate, duplicate + walls, non_manifold, holes, flipped)


def open_edges(faces) -> np.ndarray:
    """The edges (k, 2) that not exactly two triangles share (vertex indices)."""
    e = np.sort(np.asarray(faces)[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    u, c = unique_rows(e, return_counts=True)
    return u[c != 2]


def check_closed(vertices, faces, where: str, name: str) -> None:
    """Raise :class:`InputError` naming where the mesh is open, if it is."""
    bad = open_edges(faces)
    if not len(bad):
        return
    mid = (vertices[bad[:, 0]] + vertices[bad[:, 1]]) / 2.0
    shown = "; ".join("(" + ", ".join(f"{x:.4g}" for x in p) + ")" for p in mid[:SHOWN_OPEN_EDGES])
    more = f" and {len(bad) - SHOWN_OPEN_EDGES} more" if len(bad) > SHOWN_OPEN_EDGES else ""
    raise InputError(f"{where}: expected a closed mesh (every edge shared by two triangles); {name} has "
                     f"{len(bad)} open edges after repair, at {shown}{more} (file units)")


def unique_rows(a, **flags):
    """``np.unique(a, axis=0, **flags)`` for rows of non-negative integers
    (edges, triangles), each row packed into one integer first: sorting one
    column of int64 is many times quicker than sorting rows."""
    a = np.asarray(a, dtype=np.int64)
    if a.ndim != 2 or not len(a):
        return np.unique(a, axis=0, **flags)
    base = int(a.max()) + 1
    if base ** a.shape[1] >= 2 ** 62:
        return np.unique(a, axis=0, **flags)
    key = np.zeros(len(a), dtype=np.int64)
    for k in range(a.shape[1]):
        key = key * base + a[:, k]
    out = np.unique(key, return_index=True, **{k: v for k, v in flags.items() if k != "return_index"})
    first, rest = out[1], out[2:]
    rows = a[first]
    extra = ((first,) if flags.get("return_index") else ()) + tuple(rest)
    return (rows, *extra) if extra else rows


def _weld(v, f, tol):
    """Merge vertices closer than ``tol`` (split seams); unused ones are dropped."""
    if len(v) == 0:
        return v, f, 0
    pairs = cKDTree(v).query_pairs(max(tol, 0.0), output_type="ndarray") if tol > 0 else np.zeros((0, 2), int)
    # Exact copies too (tol 0 finds none through query_pairs).
    _, first, inverse = np.unique(v, axis=0, return_index=True, return_inverse=True)
    n = len(v)
    rows = np.concatenate([pairs[:, 0], np.arange(n)])
    cols = np.concatenate([pairs[:, 1], first[inverse.ravel()]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    count, label = connected_components(graph, directed=False)
    used = np.unique(label[f.ravel()]) if len(f) else np.zeros(0, int)
    remap = -np.ones(count, dtype=np.int64)
    remap[used] = np.arange(len(used))
    # The first vertex of each group stands for it.
    rep = np.zeros(count, dtype=np.int64)
    rep[label[::-1]] = np.arange(n)[::-1]
    # Seams only: vertices at exactly one place are one already (an STL has no shared vertices).
    welded = int(len(np.unique(first[inverse.ravel()][f.ravel()])) - len(used)) if len(f) else 0
    return v[rep[used]], remap[label[f]], max(welded, 0)


def _drop_degenerate(v, f, min_area2):
    bad = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    tri = v[f]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    bad |= (cross * cross).sum(axis=1) <= min_area2
    return f[~bad], int(bad.sum())


def _drop_duplicates(f):
    """Triangles on the same three vertices: copies wound the same way are kept
    once; a pair wound opposite ways is an inner wall of no thickness (two
    solids fused face to face) and both go."""
    key = np.sort(f, axis=1)
    # The winding: whether the permutation that sorts the corners is even.
    code = np.argsort(f, axis=1) @ np.array([9, 3, 1])
    even = np.isin(code, [0 * 9 + 1 * 3 + 2, 1 * 9 + 2 * 3 + 0, 2 * 9 + 0 * 3 + 1])
    _, group, count = unique_rows(key, return_inverse=True, return_counts=True)
    group = group.ravel()
    keep = np.ones(len(f), dtype=bool)
    for g in np.flatnonzero(count > 1):
        members = np.flatnonzero(group == g)
        ups, downs = members[even[members]], members[~even[members]]
        pairs = min(len(ups), len(downs))
        keep[ups[:pairs]] = keep[downs[:pairs]] = False     # inner walls
        rest = np.concatenate([ups[pairs:], downs[pairs:]])
        keep[rest[1:]] = False                                # copies
    return f[keep], int((~keep).sum())


def _split_t_junctions(v, f, tol):
    """Split every edge that has an end of an unmatched edge (one that an odd
    number of triangles share) lying on it, until none has: the triangle of
    the edge becomes two."""
    total = 0
    for _ in range(64):  # each pass splits every edge at its nearest vertex
        e = f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        key = np.sort(e, axis=1)
        u, inv, c = unique_rows(key, return_inverse=True, return_counts=True)
        inv = inv.ravel()
        odd = np.flatnonzero(c[inv] % 2 == 1)       # half-edges of edges one side lacks
        if not len(odd):
            break
        # A T-junction's vertex ends edges that one side lacks; the edge it
        # lies on may be shared (by a wall's twin and a neighbour) or not.
        ends = np.unique(e[odd].ravel())
        tree = cKDTree(v[ends])
        a_all, b_all = v[e[:, 0]], v[e[:, 1]]
        mid_all = (a_all + b_all) / 2.0
        half_all = np.linalg.norm(b_all - a_all, axis=1) / 2.0
        hit = tree.query_ball_point(mid_all, half_all + tol)
        single = np.array([h for h in range(len(e)) if hit[h]], dtype=np.int64)
        if not len(single):
            break
        a, b = a_all[single], b_all[single]
        splits = {}
        for k, near in enumerate(hit[h] for h in single):
            he = single[k]
            best, best_t = None, None
            d = b[k] - a[k]
            length2 = float(d @ d)
            if length2 <= 0.0:
                continue
            for j in near:
                p = v[ends[j]]
                t = float((p - a[k]) @ d) / length2
                if not (1e-6 < t < 1 - 1e-6):
                    continue
                if np.linalg.norm(a[k] + t * d - p) > tol:
                    continue
                if best_t is None or abs(t - 0.5) < abs(best_t - 0.5):
                    best, best_t = ends[j], t
            if best is not None:
                splits[he // 3] = (he % 3, best)
        if not splits:
            break
        new = []
        keep = np.ones(len(f), dtype=bool)
        for tri, (side, p) in splits.items():
            i, j, k = f[tri, side], f[tri, (side + 1) % 3], f[tri, (side + 2) % 3]
            new += [(i, p, k), (p, j, k)]
            keep[tri] = False
        f = np.vstack([f[keep], np.asarray(new, dtype=np.int64)])
        total += len(splits)
    return v, f, total


def _drop_inner_walls(v, f, offset):
    """Triangles at edges shared by more than two with solid on both of
    their sides and no step of the winding number across them: an inner wall
    left where two solids were fused face to face (a thread's segments end to
    end), whose two sides may be triangulated differently, so that no copy
    finds the other. Solid is where the generalized winding number a little
    in front and behind is a half or more; a real face steps it by one.
    Repeated, with the triangles beside a wall gone and in its plane."""
    dropped = 0
    near = None                                   # triangles beside a wall gone, in its plane
    for _ in range(16):
        e = f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        key = np.sort(e, axis=1)
        _, inv, c = unique_rows(key, return_inverse=True, return_counts=True)
        inv = inv.ravel()
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        centre = tri.mean(axis=1)
        cand = (c[inv].reshape(-1, 3) > 2).any(axis=1)
        if near is not None:
            cand |= near
        at = np.flatnonzero(cand)
        if not len(at):
            break
        front = winding_numbers(tri, centre[at] + offset * n[at])
        back = winding_numbers(tri, centre[at] - offset * n[at])
        # A face of a shell steps the winding number by one across it; two
        # coincident faces of opposite sides (an inner wall) step it by nought.
        inner = at[(front >= INSIDE) & (back >= INSIDE) & (np.abs(front - back) < 0.5)]
        if not len(inner):
            break
        # The wall goes on past its edges in its own plane: the triangles
        # sharing an edge with one gone, parallel to it and in its plane.
        gone = np.zeros(len(f), dtype=bool)
        gone[inner] = True
        order = np.argsort(inv, kind="stable")
        first = np.searchsorted(inv[order], np.arange(len(c)))
        nxt = np.zeros(len(f), dtype=bool)
        for t in inner:
            for he in range(3 * t, 3 * t + 3):
                k = inv[he]
                for other in order[first[k]:first[k] + c[k]] // 3:
                    if not gone[other] and abs(float(n[other] @ n[t])) > 1 - 1e-6 \
                            and abs(float((centre[other] - centre[t]) @ n[t])) <= offset:
                        nxt[other] = True
        keep = ~gone
        f, near = f[keep], nxt[keep]
        dropped += len(inner)
    return f, dropped


#: A point is inside the solid where the winding number is at least this.
INSIDE = 0.5


def _separate_sheets(v, f):
    """Edges shared by four or more triangles (two sheets touching along a
    line, as a thread fused to its core) are cut so each triangle keeps the
    neighbour that turns the least from it with the edge the other way round;
    then every vertex whose triangles fall into several fans is copied once per
    fan."""
    e = f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    key = np.sort(e, axis=1)
    u, inv, c = unique_rows(key, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    many = np.flatnonzero(c > 2)
    if not len(many):
        return v, f, 0
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    centres = v[f].mean(axis=1)
    order = np.argsort(inv, kind="stable")
    starts = np.searchsorted(inv[order], np.arange(len(u)))
    # Which half-edge pairs stay joined: for ordinary edges the two; for the
    # shared ones, around the edge in angular order, each forward half-edge
    # with the next backward one.
    partner = -np.ones(len(e), dtype=np.int64)
    for k in range(len(u)):
        hs = order[starts[k]:starts[k] + c[k]]
        if c[k] == 2:
            partner[hs[0]], partner[hs[1]] = hs[1], hs[0]
            continue
        if c[k] < 2:
            continue
        a, b = v[u[k, 0]], v[u[k, 1]]
        length = float(np.linalg.norm(b - a))
        if length == 0.0:         # two copies of a vertex: no angle around it to pair by
            continue
        axis = (b - a) / length
        ref = centres[hs[0] // 3] - a
        ref -= (ref @ axis) * axis
        ref /= max(float(np.linalg.norm(ref)), 1e-300)
        other = np.cross(axis, ref)
        d = centres[hs // 3] - a
        ang = np.arctan2(d @ other, d @ ref)
        hs = hs[np.argsort(ang)]
        forward = e[hs, 0] == u[k, 0]
        for i in range(len(hs)):
            nxt = hs[(i + 1) % len(hs)]
            if partner[hs[i]] < 0 and partner[nxt] < 0 and forward[i] != forward[(i + 1) % len(hs)]:
                partner[hs[i]], partner[nxt] = nxt, hs[i]
    # Fans: nodes are the triangles' corners (slots); two slots are one vertex
    # copy when their triangles are joined through an edge holding it.
    he = np.flatnonzero(partner >= 0)
    other = partner[he]
    t1, s1 = np.divmod(he, 3)
    t2, s2 = np.divmod(other, 3)
    opposite = e[he, 0] == e[other, 1]
    rows = np.concatenate([t1 * 3 + s1, t1 * 3 + (s1 + 1) % 3])
    cols = np.concatenate([t2 * 3 + np.where(opposite, (s2 + 1) % 3, s2),
                           t2 * 3 + np.where(opposite, s2, (s2 + 1) % 3)])
    n = len(f) * 3
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    # One vertex per component, in the order of its first slot.
    first_slot = np.full(label.max() + 1, n, dtype=np.int64)
    np.minimum.at(first_slot, label, np.arange(n))
    rank = np.argsort(np.argsort(first_slot))
    source = f.ravel()[np.sort(first_slot)]
    return v[source], rank[label].reshape(-1, 3), int(len(many))


def _close_small_holes(v, f, flat_tol: float = 0.0):
    """Close each boundary cycle of at most MAX_HOLE_EDGES edges by a fan from
    its first vertex, and each of up to MAX_FLAT_HOLE_EDGES whose vertices lie
    within ``flat_tol`` of one plane (a face left out) by triangulating it in
    that plane (manifold3d's polygon triangulation)."""
    e = f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    key = np.sort(e, axis=1)
    _, inv, c = unique_rows(key, return_inverse=True, return_counts=True)
    single = e[c[inv.ravel()] == 1]
    if not len(single):
        return f, 0
    new, holes = [], 0
    for loop in _boundary_cycles(single):
        if len(loop) <= MAX_HOLE_EDGES:
            new += [(loop[0], loop[i], loop[i + 1]) for i in range(1, len(loop) - 1)]
            holes += 1
            continue
        p = v[loop]
        centre = p.mean(axis=0)
        vt = np.linalg.svd(p - centre, full_matrices=False)[2]
        if np.abs((p - centre) @ vt[2]).max() > flat_tol:
            continue
        uv = np.stack([(p - centre) @ vt[0], (p - centre) @ vt[1]], axis=1)
        area = 0.5 * float(np.sum(uv[:, 0] * np.roll(uv[:, 1], -1) - np.roll(uv[:, 0], -1) * uv[:, 1]))
        order = np.arange(len(loop)) if area > 0 else np.arange(len(loop))[::-1]
        tri = np.asarray(mf.triangulate([uv[order]]), dtype=np.int64)
        if len(tri) != len(loop) - 2:
            continue
        # Triangulated counter-clockwise in the plane, then turned back to the
        # loop's own sense: the new triangles face as their neighbours do.
        t = np.asarray(loop)[order][tri]
        new += [tuple(x) for x in (t if area > 0 else t[:, ::-1]).tolist()]
        holes += 1
    if not new:
        return f, 0
    return np.vstack([f, np.asarray(new, dtype=np.int64)]), holes


def _boundary_cycles(single):
    """The open half-edges (k, 2) as cycles of vertices, each edge used once;
    a hole runs against its neighbours' edges, and a vertex where two holes
    touch is passed through as often as it is entered."""
    out: dict[int, list[int]] = {}
    for a, b in single.tolist():
        out.setdefault(b, []).append(a)
    cycles = []
    for start in list(out):
        while out.get(start):
            cycle, cur = [start], out[start].pop()
            while cur != start and out.get(cur) and len(cycle) <= MAX_FLAT_HOLE_EDGES:
                cycle.append(cur)
                cur = out[cur].pop()
            if cur == start and len(cycle) >= 3:
                cycles.append(cycle)
    return cycles


def _rejoin_open_copies(v, f):
    """Where an open edge joins a vertex to a copy of it at the same place
    (a fan the sheets' separation cut off), the two are one again and the
    triangles that become degenerate go."""
    bad = open_edges(f)
    if not len(bad):
        return f
    same = np.all(v[bad[:, 0]] == v[bad[:, 1]], axis=1)
    if not same.any():
        return f
    remap = np.arange(len(v))
    for a, b in bad[same]:
        remap[max(a, b)] = remap[min(a, b)]
    g = remap[f]
    keep = (g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 0] != g[:, 2])
    g = g[keep]
    return g if len(open_edges(g)) < len(bad) else f


def _orient(v, f):
    """Turn the mesh outside out when its signed volume is negative (a
    consistently wound mesh whose triangles face inward)."""
    if not len(f):
        return f, False
    tri = v[f]
    volume = float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum()) / 6.0
    if volume < 0:
        return f[:, ::-1].copy(), True
    return f, False
