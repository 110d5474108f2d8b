"""Components of unit directions linked within twice the tolerance, for many
directions: cells of a grid and KD-trees, O(n log n) time and O(n) memory
(the grouping's all-pairs matrix is quicker for few)."""

from __future__ import annotations

import math
import threading

import numpy as np

__all__ = ["linked_components"]


def linked_components(unit: np.ndarray, tolerance_deg: float) -> np.ndarray:
    """Component labels (each component's smallest index) of unit directions
    (n, 3) linked when within twice ``tolerance_deg`` of each other, in
    O(n log n) time and O(n) memory: unit vectors within an angle a of each other are within the
    chord 2 sin(a / 2). Directions are binned in cells of a side so small that a
    cell's members are all linked (a cluster of repeats costs nothing). Two
    cells up to two apart are surely linked when their first members are
    within the chord, surely not when their bounding boxes are farther; only
    the pairs between, and only those not yet joined, are decided member by
    member. A sparse set (few members a cell) takes a KD-tree's pairs instead."""
    from scipy.sparse.csgraph import connected_components  # heavy: only sets of many directions need it

    n = len(unit)
    chord = 2.0 * math.sin(math.radians(tolerance_deg)) * (1 + 1e-12)  # the chord of twice the tolerance
    side = chord / math.sqrt(3.0)
    base = int(math.ceil(1.0 / side)) + 3
    width = 2 * base + 1
    k = np.floor(unit / side).astype(np.int64) + base
    packed = (k[:, 0] * width + k[:, 1]) * width + k[:, 2]
    order, starts, opens = _cells(packed)
    m = len(starts)
    if m == 1:
        return np.zeros(n, dtype=np.intp)
    cell_keys, first = packed[order[starts]], order[starts]
    occupancy = np.diff(np.append(starts, n))
    if int(occupancy @ occupancy) < _SPARSE_OCCUPANCY * n:  # few neighbours a member: its links are few
        return _pair_components(unit, chord)
    cell_of = np.empty(n, dtype=np.intp)
    cell_of[order] = np.cumsum(opens) - 1
    by_cell = unit[order]
    reps = by_cell[starts]
    neighbours = _Neighbours(cell_keys, width)

    def close(a, b):
        d = reps[a] - reps[b]
        return np.einsum("ij,ij->i", d, d) <= chord * chord

    def components(pa, pb):
        return connected_components(_graph(pa, pb, m), directed=False)[1]

    # Adjacent cells first: in a dense set they join nearly everything, and the
    # farther pairs are then looked at only between different components.
    a, b = neighbours.pairs(_ADJACENT)
    sure = close(a, b)
    la, lb = a[sure], b[sure]
    comp = components(la, lb)
    if comp.max() == 0:  # one component already (a dense ring, cap or sphere)
        return np.zeros(n, dtype=np.intp)
    a, b = neighbours.pairs(_HALF_NEIGHBOURS)
    apart = comp[a] != comp[b]
    a, b = a[apart], b[apart]
    if len(a):
        lo = np.minimum.reduceat(by_cell, starts, axis=0)
        hi = np.maximum.reduceat(by_cell, starts, axis=0)
        sure = close(a, b)
        gap = np.maximum(0.0, np.maximum(lo[b] - hi[a], lo[a] - hi[b]))
        maybe = ~sure & (np.einsum("ij,ij->i", gap, gap) <= chord * chord)
        la, lb = np.concatenate([la, a[sure]]), np.concatenate([lb, b[sure]])
        comp = components(la, lb)
        maybe &= comp[a] != comp[b]
        if maybe.any():
            pa, pb = a[maybe], b[maybe]
            linked = _cells_linked(by_cell, starts, occupancy, pa, pb, chord)
            if linked.any():
                comp = components(np.concatenate([la, pa[linked]]), np.concatenate([lb, pb[linked]]))
    smallest = np.full(comp.max() + 1, n, dtype=np.intp)
    np.minimum.at(smallest, comp, first)
    return smallest[comp][cell_of]


def _cells(packed: np.ndarray):
    """``(order, starts, opens)`` of cell keys (n,): the members sorted by cell,
    stably (so each cell's first is its smallest index), where each cell starts
    in that order, and whether a position starts a cell. One sort (np.unique
    and a second argsort did it twice)."""
    order = np.argsort(packed, kind="stable")
    in_order = packed[order]
    opens = np.empty(len(packed), dtype=bool)
    opens[0] = True
    np.not_equal(in_order[1:], in_order[:-1], out=opens[1:])
    return order, np.flatnonzero(opens), opens


class _Neighbours:
    """Pairs of occupied cells at given offsets; cells packed as sorted keys of
    a grid ``width`` cells wide."""

    def __init__(self, cell_keys: np.ndarray, width: int):
        self.keys, self.width = cell_keys, width
        m = len(cell_keys)
        self.table = None
        if m > _TABLE_FROM and width ** 3 <= _TABLE_CELLS:  # a cell's neighbours by index, not by search
            self.table = _scratch_table(width ** 3)
            self.table[cell_keys] = np.arange(m, dtype=np.int32)

    def pairs(self, offsets) -> tuple[np.ndarray, np.ndarray]:
        """Index pairs (a, b) of occupied cells, ``b`` at one of ``offsets`` from
        ``a``, offset by offset (all offsets in one step)."""
        keys, w = self.keys, self.width
        shift = np.array([(dx * w + dy) * w + dz for dx, dy, dz in offsets], dtype=keys.dtype)
        want = shift[:, None] + keys[None, :]  # (offsets, cells)
        if self.table is not None:
            # The table is not cleared between calls: an entry is only a guess,
            # kept where the key at that position is the wanted one.
            pos = np.clip(self.table[want], 0, len(keys) - 1)
            found = keys[pos] == want
        else:
            pos = np.minimum(np.searchsorted(keys, want), len(keys) - 1)
            found = keys[pos] == want
        _, a = np.nonzero(found)
        return a, pos[found]


_SCRATCH = threading.local()


def _scratch_table(size: int) -> np.ndarray:
    """This thread's uninitialised int32 table of ``size`` entries, kept between
    calls (filling 8 MB with -1 cost a dense set's call a tenth of its time)."""
    table = getattr(_SCRATCH, "table", None)
    if table is None or len(table) < size:
        table = _SCRATCH.table = np.empty(size, dtype=np.int32)
    return table


def _pair_components(unit: np.ndarray, chord: float) -> np.ndarray:
    """Component labels (smallest index) from a KD-tree's pairs within the chord."""
    from scipy.sparse.csgraph import connected_components  # heavy: only sets of many directions need them
    from scipy.spatial import cKDTree

    n = len(unit)
    # an unbalanced tree builds in half the time and answers as quickly on directions
    linked = cKDTree(unit, balanced_tree=False, compact_nodes=False).query_pairs(chord, output_type="ndarray")
    comp = connected_components(_graph(linked[:, 0], linked[:, 1], n), directed=False)[1]
    smallest = np.full(comp.max() + 1, n, dtype=np.intp)
    np.minimum.at(smallest, comp, np.arange(n))
    return smallest[comp]


def _graph(a: np.ndarray, b: np.ndarray, m: int):
    """The sparse graph of ``m`` nodes and edges (a, b), as scipy's components
    read it (float weights: an integer matrix is converted on every call)."""
    from scipy.sparse import csr_matrix  # heavy: as above

    return csr_matrix((np.ones(len(a)), (a, b)), shape=(m, m))


#: The half of the cells next to a cell (sharing a face, an edge or a corner).
_ADJACENT = [(dx, dy, dz) for dx in range(-1, 2) for dy in range(-1, 2) for dz in range(-1, 2)
             if (dx, dy, dz) > (0, 0, 0)]

#: Below this many members on average in a member's cell (the sum of the
#: squared occupancies over the members; a KD-tree's pairs are about twice as
#: many a member), the links are looked for between members directly. Measured
#: on dense caps, hemispheres and balls of 1,024 to 16,384 normals: the tree is
#: quicker below 2.3, the cells from 3 (a cap of 4,096 at 3: 1.8 ms against 4.7).
_SPARSE_OCCUPANCY = 2.5

#: Grids of up to this many cells (a tolerance of a degree or more) find
#: neighbouring cells in a table (8 MB) instead of by binary search.
_TABLE_CELLS = 2_000_000
#: ... when there are more cells than this (for fewer, a search is as quick as filling it).
_TABLE_FROM = 256


def _cells_linked(by_cell, starts, counts, pa, pb, chord) -> np.ndarray:
    """For pairs of cells (pa, pb): whether some members are within the chord.
    Pairs of few members are compared all against all in one step; pairs of
    many through a KD-tree."""
    work = counts[pa] * counts[pb]
    small = work <= 256
    linked = np.zeros(len(pa), dtype=bool)
    if small.any():
        sa, sb, w = pa[small], pb[small], work[small]
        pair = np.repeat(np.arange(len(sa)), w)
        offset = np.arange(int(w.sum())) - np.repeat(np.cumsum(w) - w, w)
        cb = counts[sb][pair]
        ma = by_cell[starts[sa][pair] + offset // cb]
        mb = by_cell[starts[sb][pair] + offset % cb]
        diff = ma - mb
        close = np.einsum("ij,ij->i", diff, diff) <= chord * chord
        hit = np.zeros(len(sa), dtype=bool)
        hit[pair[close]] = True
        linked[np.flatnonzero(small)] = hit
    if not small.all():
        from scipy.spatial import cKDTree  # heavy: only large cells need it

        for k in np.flatnonzero(~small).tolist():
            i, j = int(pa[k]), int(pb[k])
            pi, pj = by_cell[starts[i]:starts[i] + counts[i]], by_cell[starts[j]:starts[j] + counts[j]]
            if len(pi) < len(pj):
                pi, pj = pj, pi
            d, _ = cKDTree(pi).query(pj, k=1, distance_upper_bound=chord)
            linked[k] = bool(np.isfinite(d).any())
    return linked


#: Half of the cells that can hold a member within the chord (a cell's side is
#: the chord over the square root of 3, so up to two cells away along an axis):
#: each pair of cells is looked at once.
_HALF_NEIGHBOURS = [(dx, dy, dz) for dx in range(-2, 3) for dy in range(-2, 3) for dz in range(-2, 3)
                    if (dx, dy, dz) > (0, 0, 0)]
