"""The procedure tree derived from 001's disassembly criteria (section 3.3).

001 finds each arc of its tree by disassembling a relation and keeping the
relation the part passes just before it. When several disassembly motions are
possible it chooses by three criteria:

1. a **direct detach** motion (one that at once breaks a face contact), if any;
2. else a **lateral** motion (one that keeps every contact) that breaks face
   contacts where a face ends;
3. among the motions criterion 1 or 2 allows, the one that removes the fewest
   face contacts.

Which faces a lateral motion leaves first depends on the faces' shapes, not on
the motion, so every outcome of a lateral motion is an arc (3d-e may lose any of
its contacts first: 3d-s, a, b, c or d). A direct detach is a choice of motion,
so criterion 3 applies to it.

The derivation runs over the polyhedral world of 001: each relation is
represented by every set of face normals along the six axis directions of a
box that forms it (64 sets hold all ten relations). With axis normals the
admissible cone is exact in integers: along an axis with normals on both sides
the part cannot move, with one it may move to that side, with none it is free.
Pure Python, no numpy: ``apo-kb validate`` runs it on every check.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from itertools import combinations

from ..geometry.relations import RELATION_NAMES, relation_from_dims

__all__ = ["DerivedArc", "TreeDifference", "derived_arcs", "tree_differences"]

#: The six face normals of the polyhedral world: (axis, side).
AXIS_NORMALS = tuple((axis, side) for axis in range(3) for side in (1, -1))
_AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class DerivedArc:
    """An arc the criteria give: the assembly ``from_`` -> ``to``, and why.

    Attributes
    ----------
    criterion : int
        1 (a direct detach) or 2 (a lateral motion whose outcome the faces'
        shapes decide).
    normals : tuple of str
        The face normals of the representative it was found on (``+z``: the
        environment's face pushes the part toward +z).
    broken : tuple of str
        The face contacts the motion breaks.
    motion : str
        The disassembly motion's direction.
    """

    from_: str
    to: str
    criterion: int
    normals: tuple
    broken: tuple
    motion: str

    @property
    def why(self) -> str:
        seen = f"disassembling {self.to} (contacts {' '.join(self.normals)}), "
        broken = " ".join(self.broken)
        if self.criterion == 1:
            return seen + f"a direct detach along {self.motion} breaks the fewest contacts ({broken}) and " \
                          f"leaves {self.from_}: criteria 1 and 3"
        return seen + f"no direct detach exists; sliding along {self.motion}, faces {broken} can end first " \
                      f"and leave {self.from_}: criterion 2, the faces' shapes decide"

    def to_dict(self) -> dict:
        return {"from": self.from_, "to": self.to, "criterion": self.criterion, "normals": list(self.normals),
                "broken": list(self.broken), "motion": self.motion, "why": self.why}


@dataclass(frozen=True)
class TreeDifference:
    """Where a tree of task models disagrees with the derived one.

    ``kind`` is ``missing`` (the criteria give the arc, no planar model makes
    it) or ``extra`` (a planar model makes an arc the criteria do not give);
    ``model`` names the extra arc's model and ``where`` its location.
    """

    kind: str
    from_: str
    to: str
    why: str
    model: str | None = None
    where: object = None

    def to_dict(self) -> dict:
        return {"kind": self.kind, "from": self.from_, "to": self.to, "model": self.model, "why": self.why,
                "source": str(self.where) if self.where else None}


def _relation(normals) -> str:
    sides = [{s for a, s in normals if a == axis} for axis in range(3)]
    dim = sum(len(s) < 2 for s in sides)
    lin = sum(not s for s in sides)
    return relation_from_dims(dim, lin)


def _name(normal) -> str:
    axis, side = normal
    return ("+" if side > 0 else "-") + _AXIS_NAMES[axis]


def _direction(normals) -> str:
    return "+".join(_name(n) for n in normals)


def _free_axis(normals) -> str:
    used = {a for a, _ in normals}
    return next(f"±{_AXIS_NAMES[a]}" for a in range(3) if a not in used)


def _disassemblies(normals):
    """The (criterion, broken contacts, motion) the criteria keep for one set of normals."""
    # A detach breaks contact i at once only when no other contact holds its
    # axis: the part must move to i's side, and a normal across would forbid it.
    one_sided = [n for n in normals if sum(a == n[0] for a, _ in normals) == 1]
    if one_sided:  # criterion 1; one contact alone is the fewest (criterion 3)
        return [(1, (n,), _name(n)) for n in one_sided]
    if len({a for a, _ in normals}) == 3:  # no axis is free: nothing slides (3d-i)
        return []
    lateral = _free_axis(normals)
    return [(2, s, lateral) for k in range(1, len(normals) + 1) for s in combinations(normals, k)]


@functools.cache
def derived_arcs(directions: tuple = AXIS_NORMALS) -> tuple[DerivedArc, ...]:
    """Every arc of the procedure tree that 001's criteria give, in the papers' order.

    Parameters
    ----------
    directions : tuple of (int, int)
        The face normals the representatives are made of, as (axis, side);
        their order decides only which representative explains an arc.

    Each arc is kept once, with the first (smallest) representative that gave it.
    """
    arcs: dict[tuple, DerivedArc] = {}
    for k in range(1, len(directions) + 1):
        for normals in combinations(directions, k):
            to = _relation(normals)
            for criterion, broken, motion in _disassemblies(normals):
                left = tuple(n for n in normals if n not in broken)
                frm = _relation(left)
                arcs.setdefault((frm, to), DerivedArc(frm, to, criterion, tuple(map(_name, normals)),
                                                      tuple(map(_name, broken)), motion))
    order = {r: i for i, r in enumerate(RELATION_NAMES)}
    return tuple(sorted(arcs.values(), key=lambda a: (order[a.to], order[a.from_])))


def tree_differences(models) -> list[TreeDifference]:
    """Where the planar models' arcs differ from the derived tree.

    Parameters
    ----------
    models : iterable of TaskModel
        Only the planar family is compared: curved and mechanical models are
        000's one-move shortcuts, outside the criteria.
    """
    derived = {(a.from_, a.to): a for a in derived_arcs()}
    planar = [m for m in models if m.family == "planar"]
    have = {(m.from_, m.to) for m in planar}
    out = [TreeDifference("missing", a.from_, a.to, f"no planar task model goes from {a.from_} to {a.to}, "
                                                    f"which the criteria give ({a.why})")
           for key, a in derived.items() if key not in have]
    reached = {}
    for a in derived.values():
        reached.setdefault(a.to, []).append(a)
    for m in planar:
        if (m.from_, m.to) not in derived:
            into = reached.get(m.to, [])
            how = (f"they reach {m.to} only from {', '.join(a.from_ for a in into)} ({into[0].why})" if into
                   else f"no disassembly motion leaves {m.to}")
            out.append(TreeDifference("extra", m.from_, m.to,
                                      f"planar task model {m.id!r} goes from {m.from_} to {m.to}, which 001's "
                                      f"disassembly criteria do not give: {how}", m.id, m.where))
    return out
