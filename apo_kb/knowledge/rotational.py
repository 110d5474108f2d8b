"""The rotational relations: named kinds of rotational freedom, declared in YAML.

Beside the ten relations of translation, a contact state allows some rotations
both ways (:mod:`apo_kb.geometry.twists`). ``surface_rules/rotational_relations.yaml``
names the kinds: each relation has conditions on the free rotations (how many,
the pitch of a single one, whether three share a point), and the first
relation, in file order, whose conditions hold names the state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .model import Where

__all__ = ["RotationalRelation", "RotationalTaxonomy"]


@dataclass(frozen=True)
class RotationalRelation:
    """One named kind of rotational freedom and when it holds."""

    id: str
    description: str
    example: str
    when: dict = field(default_factory=dict)
    where: Where | None = None

    def holds(self, freedom) -> bool:
        """Whether a :class:`~apo_kb.geometry.twists.TwistFreedom` meets every condition."""
        w = self.when
        if "rotations" in w and freedom.rotations not in _ints(w["rotations"]):
            return False
        if "translations" in w and freedom.translations not in _ints(w["translations"]):
            return False
        if "pitch" in w:
            screw = freedom.pitch is not None and abs(freedom.pitch) > 1e-6 * max(freedom.length, 1.0)
            if (w["pitch"] == "nonzero") != screw:
                return False
        if "common_point" in w and bool(w["common_point"]) != (freedom.centre is not None):
            return False
        return True

    def to_dict(self) -> dict:
        return {"id": self.id, "description": self.description, "example": self.example, "when": self.when}


def _ints(v) -> tuple:
    return tuple(v) if isinstance(v, (list, tuple)) else (v,)


@dataclass(frozen=True)
class RotationalTaxonomy:
    """The rotational relations in the order they are tried."""

    relations: tuple
    where: Where | None = None

    def name(self, freedom) -> RotationalRelation | None:
        """The first relation whose conditions hold, or None."""
        return next((r for r in self.relations if r.holds(freedom)), None)
