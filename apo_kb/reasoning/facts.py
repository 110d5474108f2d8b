"""The engine's facts: named, immutable, one class a predicate.

An observed step asserts a :class:`Transition` (the relation transition to
achieve), a :class:`ContactFact` per contact pair, a :class:`CurvatureEqual` for
curved contacts of equal curvature and a :class:`SurfaceProperties` per contact
whose surfaces carry mechanical properties, and a :class:`Withdrawn` saying
how the contacts break when the part is drawn out (the disassembly test).
Rules derive :class:`Mating` (what
the contact's class pair can form) and :class:`MateFact` (whether the
properties mate). A rule is indexed on a fact's predicate and its leading
fields (``key``), so a fact meets only the rules that can use it.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import NamedTuple

__all__ = ["Transition", "ContactFact", "CurvatureEqual", "SurfaceProperties", "Withdrawn", "Mating",
           "MateFact", "facts_from_report"]


class Transition(NamedTuple):
    """The relation transition of the step: ``from_`` -> ``to``."""

    from_: str
    to: str
    predicate = "transition"


class ContactFact(NamedTuple):
    """Contact number ``contact`` pairs a ``manipulated`` and an ``environment`` class."""

    manipulated: str
    environment: str
    contact: int
    predicate = "contact"


class CurvatureEqual(NamedTuple):
    """Contact ``contact`` is a curved pair of equal curvature."""

    contact: int
    predicate = "curvature-equal"


class SurfaceProperties(NamedTuple):
    """The mechanical properties (id -> parameters) of both surfaces of a
    contact, and the surfaces' axes (``geometry``: a mapping of ``axis`` and
    ``point`` each, in the world frame, empty for a plane) for the mates that
    speak of axes."""

    contact: int
    manipulated: MappingProxyType
    environment: MappingProxyType
    geometry: tuple = (MappingProxyType({}), MappingProxyType({}))
    predicate = "properties"


class Withdrawn(NamedTuple):
    """Drawn out along its admissible region's centre, the part leaves every
    contact at once (``at_once``); ``kinds`` are the contacts' kinds (face,
    curved, line, point) in report order."""

    at_once: bool
    kinds: tuple
    predicate = "withdrawn"


class Mating(NamedTuple):
    """The mating-table entry of a contact: its kind and the relations it can form."""

    contact: int
    kind: str
    relations: tuple
    equal_required: bool
    predicate = "mating"


class MateFact(NamedTuple):
    """Whether the contact's properties mate by rule ``mate``, and why not."""

    mate: str
    contact: int
    holds: bool
    why: str
    predicate = "mate"


def _axis_of(surface) -> MappingProxyType:
    """A surface's axis and a point of it (tuples), or nothing."""
    params = getattr(surface, "params", None) or {}
    if params.get("axis") is None or params.get("point") is None:
        return MappingProxyType({})
    return MappingProxyType({"axis": tuple(float(x) for x in params["axis"]),
                             "point": tuple(float(x) for x in params["point"])})


def facts_from_report(report) -> list:
    """The observed facts of a step's end state (a ContactReport)."""
    out = []
    for i, c in enumerate(report.contacts):
        out.append(ContactFact(c.classes[0], c.classes[1], i))
        if c.kind == "curved" and c.mating.get("curvature_equal"):
            out.append(CurvatureEqual(i))
        if c.properties["manipulated"] or c.properties["environment"]:
            out.append(SurfaceProperties(i, MappingProxyType(dict(c.properties["manipulated"])),
                                         MappingProxyType(dict(c.properties["environment"])),
                                         tuple(_axis_of(s) for s in (c.manipulated_surface, c.environment_surface))))
    if report.contacts and report.relation.centre is not None:
        from .disassembly import withdraw  # heavy (numpy): a knowledge query loads the facts, not the geometry

        out.append(Withdrawn(withdraw(report).direct, tuple(c.kind for c in report.contacts)))
    return out
