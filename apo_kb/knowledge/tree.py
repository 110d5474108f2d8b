"""The procedure tree: relations as nodes, task models as arcs.

Built from the task models' ``from`` and ``to`` (global models excluded), so a
task model added in YAML appears in the tree and in every path query. Between
two relations there can be several arcs (a planar, a curved and a mechanical
model of the same transition); a path is a sequence of arcs, one model each.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from ..geometry.relations import RELATION_NAMES, check_relation_name

__all__ = ["Arc", "ProcedureTree"]

_ORDER = {name: i for i, name in enumerate(RELATION_NAMES)}
_FAMILY_ORDER = {"planar": 0, "curved": 1, "mechanical": 2}


@dataclass(frozen=True)
class Arc:
    """One task model as an arc of the tree."""

    from_: str
    to: str
    model: str
    macro: str
    family: str
    priority: int = 0

    def to_dict(self) -> dict:
        return {"from": self.from_, "to": self.to, "model": self.model, "macro": self.macro,
                "family": self.family}


class ProcedureTree:
    """The relation-transition graph of the task models.

    Parameters
    ----------
    arcs : iterable of Arc
    """

    def __init__(self, arcs):
        self.arcs: list[Arc] = sorted(arcs, key=_arc_key)
        self._out: dict[str, list[Arc]] = defaultdict(list)
        for a in self.arcs:
            self._out[a.from_].append(a)

    @classmethod
    def from_models(cls, models) -> "ProcedureTree":
        return cls(Arc(m.from_, m.to, m.id, m.macro, m.family, m.priority)
                   for m in models if m.in_tree)

    def relations(self) -> list[str]:
        """The relations that appear on some arc, in the papers' order."""
        names = {a.from_ for a in self.arcs} | {a.to for a in self.arcs}
        return sorted(names, key=_ORDER.get)

    def arcs_from(self, relation: str) -> list[Arc]:
        return list(self._out.get(check_relation_name(relation), ()))

    def reachable(self, start: str, families=None) -> list[str]:
        """The relations some path of arcs leads to from ``start``, in the tree's order."""
        start = check_relation_name(start)
        fam = None if families is None else set(families)
        seen, todo = set(), [start]
        while todo:
            node = todo.pop()
            for a in self._out.get(node, ()):
                if (fam is None or a.family in fam) and a.to not in seen:
                    seen.add(a.to)
                    todo.append(a.to)
        return [r for r in RELATION_NAMES if r in seen and r != start]

    def paths(self, start: str, goal: str, families=None, max_paths: int = 10000) -> list[list[Arc]]:
        """Every simple path of arcs from ``start`` to ``goal``.

        Parameters
        ----------
        start, goal : str
            Relation names.
        families : iterable of str, optional
            Use only arcs of these families (planar, curved, mechanical).
        max_paths : int
            Stop after this many (a user's knowledge could make the count explode).

        Returns
        -------
        list of list of Arc
            Shortest first, then by the models' ids.
        """
        start = check_relation_name(start)
        goal = check_relation_name(goal)
        fam = None if families is None else set(families)
        out: list[list[Arc]] = []

        def walk(node, seen, path):
            if len(out) >= max_paths:
                return
            if node == goal and path:
                out.append(list(path))
                return
            for a in self._out.get(node, ()):
                if fam is not None and a.family not in fam:
                    continue
                if a.to in seen:
                    continue
                seen.add(a.to)
                path.append(a)
                walk(a.to, seen, path)
                path.pop()
                seen.discard(a.to)

        if start != goal:
            walk(start, {start}, [])
        out.sort(key=lambda p: (len(p), [_arc_key(a) for a in p]))
        return out

    # ------------------------------------------------------------------ rendering

    def render_text(self, root: str = "3d-s", families=None) -> str:
        """The tree as indented text from ``root``.

        Each relation's subtree is drawn once, under the arc that reaches it
        soonest (breadth first, as in the papers' figure); its other arcs end
        in ``(see above)`` or ``(see below)``.
        """
        root = check_relation_name(root)
        fam = None if families is None else set(families)

        def arcs_of(node):
            return [a for a in self._out.get(node, ()) if fam is None or a.family in fam]

        first_arc: dict[str, Arc] = {}
        frontier, seen = [root], {root}
        while frontier:
            nxt = []
            for node in frontier:
                for a in arcs_of(node):
                    if a.to not in seen:
                        seen.add(a.to)
                        first_arc[a.to] = a
                        nxt.append(a.to)
            frontier = nxt
        lines = [root]
        drawn: set[str] = {root}

        def walk(node, prefix):
            arcs = arcs_of(node)
            for i, a in enumerate(arcs):
                last = i == len(arcs) - 1
                branch = "└── " if last else "├── "
                fam_note = "" if a.family == "planar" else f" [{a.family}]"
                expand = first_arc.get(a.to) is a
                note = "" if expand else ("  (see above)" if a.to in drawn else "  (see below)")
                lines.append(f"{prefix}{branch}{a.to}  {a.model} ({a.macro}){fam_note}{note}")
                if expand:
                    drawn.add(a.to)
                    walk(a.to, prefix + ("    " if last else "│   "))

        walk(root, "")
        return "\n".join(lines)

    def render_dot(self, families=None) -> str:
        """The tree in Graphviz DOT; planar arcs solid, curved dashed, mechanical bold."""
        fam = None if families is None else set(families)
        style = {"planar": "solid", "curved": "dashed", "mechanical": "bold"}
        out = ["digraph procedure_tree {", "  rankdir=TB;",
               '  node [shape=ellipse, fontname="Helvetica"];',
               '  edge [fontname="Helvetica", fontsize=10];']
        for r in self.relations():
            out.append(f'  "{r}";')
        for a in self.arcs:
            if fam is not None and a.family not in fam:
                continue
            out.append(f'  "{a.from_}" -> "{a.to}" [label="{a.model}\\n{a.macro}", '
                       f'style={style.get(a.family, "solid")}];')
        out.append("}")
        return "\n".join(out) + "\n"


def _arc_key(a: Arc):
    return (_ORDER.get(a.from_, 99), _ORDER.get(a.to, 99), _FAMILY_ORDER.get(a.family, 9), a.model)
