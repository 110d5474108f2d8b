"""Warnings about the knowledge: what a user may mean but should know.

A warning is one small function registered in :data:`WARNINGS` under a stable
id, as the cross-checks are (:mod:`apo_kb.knowledge.checks`); it yields
:class:`KnowledgeWarning` data that ``apo-kb validate`` prints and never raises.
"""

from __future__ import annotations

from dataclasses import dataclass

from .criteria import tree_differences
from .model import KnowledgeBase

__all__ = ["KnowledgeWarning", "WARNINGS", "warnings_of"]


@dataclass(frozen=True)
class KnowledgeWarning:
    """Something in the knowledge a user may mean but should know: reported
    by ``apo-kb validate``, never raised. ``check`` is the warning's id."""

    check: str
    message: str
    file: str | None = None
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        loc = ":".join(str(x) for x in (self.file, self.line, self.column) if x is not None)
        return f"{loc}: warning: {self.message}" if loc else f"warning: {self.message}"


def warn_derived_tree(kb: KnowledgeBase):
    """A planar task model makes an arc that 001's disassembly criteria do not
    give (``apo-kb transitions --derive``)."""
    for d in tree_differences(kb.models.values()):
        if d.kind == "extra":
            w = d.where
            yield KnowledgeWarning("derived-tree", d.why, *((w.file, w.line, w.column) if w else ()))


#: The registered warnings, by stable id.
WARNINGS = {"derived-tree": warn_derived_tree}


def warnings_of(kb: KnowledgeBase) -> list[KnowledgeWarning]:
    """Every warning of every registered warning check, in file order."""
    out = [w for fn in WARNINGS.values() for w in fn(kb)]
    return sorted(out, key=lambda w: (w.file or "", w.line or 0, w.column or 0))
