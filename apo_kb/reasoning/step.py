"""A recognised step as data: its arcs, the decision that chose them, the clean-up.

Everything here is a plain record; the reasoning that fills it is in
:mod:`apo_kb.reasoning.recognition`, the text that explains it in
:func:`Step.explain`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.poses import rotation_angle_deg
from ..geometry.vectors import json_rounded
from ..tolerances import mm_per_unit

__all__ = ["ArcStep", "Decision", "Correction", "Cleanup", "Settings", "Step"]


@dataclass
class ArcStep:
    """One arc of the recognised path: its model, the object's pose there, its slots."""

    model: object
    position: np.ndarray
    slots: dict = field(default_factory=dict)
    new_contacts: list = field(default_factory=list)


@dataclass(frozen=True)
class Decision:
    """How the path of task models was chosen.

    Attributes
    ----------
    rule : str
        ``specialised`` (a direct model whose conditions hold) or
        ``disassembly`` (a tree path decided by the disassembly test).
    candidates : tuple of tuple of str
        The candidate paths, each a tuple of model ids.
    observed : tuple of str
        The relations the disassembly test passed (disassembly only).
    withdrawal : (3,) float or None
        The withdrawal direction (disassembly only).
    extents : tuple of float
        How far each contact lasts when withdrawn (disassembly only).
    all_paths : int
        The paths of task models of every family from 3d-s to the end relation
        (what ``apo-kb transitions --from 3d-s --to REL`` lists).
    why_not : tuple of (str, str)
        Each candidate (a model id, or a path of ids joined by ``->``) that was
        not chosen, and why.
    source : str
        Where the chosen model is defined, when it is not shipped knowledge.
    """

    rule: str
    candidates: tuple
    observed: tuple = ()
    withdrawal: np.ndarray | None = None
    extents: tuple = ()
    all_paths: int = 0
    why_not: tuple = ()
    source: str = ""

    def to_dict(self) -> dict:
        return {"rule": self.rule, "candidates": [list(c) for c in self.candidates],
                "observed": list(self.observed), "withdrawal": json_rounded(self.withdrawal),
                "extents": [json_rounded(x) for x in self.extents], "all_paths": self.all_paths,
                "why_not": [{"candidate": c, "why": w} for c, w in self.why_not], "source": self.source}


@dataclass(frozen=True)
class Correction:
    """One contact's part of the clean-up: what it asked for."""

    contact: int
    kind: str
    offset: float
    axis_angle_deg: float | None = None

    def to_dict(self) -> dict:
        d = {"contact": self.contact, "kind": self.kind, "offset": json_rounded(self.offset)}
        if self.axis_angle_deg is not None:
            d["axis_angle_deg"] = json_rounded(self.axis_angle_deg)
        return d


@dataclass(frozen=True)
class Cleanup:
    """The clean-up of the observed pose (000 section 4.6): a turn about
    ``centre`` that makes the contacts' faces and axes parallel, then one
    translation that puts them onto each other.

    Attributes
    ----------
    translation : (3,) float
        Applied after the turn, scene units; ``size`` its length.
    items : tuple of Correction
    rotation : (3, 3) float
        The turn, in the world frame.
    centre : (3,) float
        The point it turns about (the part's centre, world).
    freedom : TwistFreedom or None
        The twists the contacts leave free, which the clean-up does not touch
        (:mod:`apo_kb.reasoning.cleanup`); None when nothing was cleaned up.
    """

    translation: np.ndarray
    size: float
    items: tuple = ()
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    freedom: object = None

    @property
    def angle_deg(self) -> float:
        """The turn's angle in degrees."""
        return rotation_angle_deg(self.rotation)

    @property
    def left_free(self) -> str:
        """In words, the twists the clean-up left as observed."""
        f = self.freedom
        if f is None:
            return "no face or shaft contact to clean up to"
        if not len(f.free):
            return "nothing: the contacts fix every twist"
        what = [f"{k} {name}{'s' if k > 1 else ''}" for k, name in ((f.rotations, "rotation"),
                                                                    (f.translations, "translation")) if k]
        about = "" if f.axis is None else " (the turn about " + ", ".join(f"{round(float(v), 6) + 0.0:.3g}" for v in f.axis) + ")"
        return " and ".join(what) + about

    def cleaned_from_observed(self, object2world) -> np.ndarray:
        """The cleaned pose (4, 4) of the part observed at ``object2world``."""
        t = np.array(object2world, float)
        out = t.copy()
        out[:3, :3] = self.rotation @ t[:3, :3]
        out[:3, 3] = self.rotation @ (t[:3, 3] - self.centre) + self.centre + self.translation
        return out

    def then(self, second: "Cleanup") -> "Cleanup":
        """This clean-up followed by ``second``, as one turn about this one's
        centre and one translation; this one's items (else ``second``'s) and
        ``second``'s freedom."""
        rot = second.rotation @ self.rotation
        t = second.rotation @ (self.centre + self.translation - second.centre) + second.centre \
            + second.translation - self.centre
        return Cleanup(t, float(np.linalg.norm(t)), self.items or second.items, rot, self.centre, second.freedom)

    def to_dict(self) -> dict:
        d = {"translation": json_rounded(self.translation), "size": json_rounded(self.size),
             "angle_deg": json_rounded(self.angle_deg), "items": [c.to_dict() for c in self.items]}
        if self.freedom is not None:
            d["left_free"] = {"rotations": self.freedom.rotations, "translations": self.freedom.translations}
        return d


#: Motion settings in millimetres (scaled to the scene's unit): how far to lift
#: before a transfer, the open gripper's stand-off, the clearance above everything.
SETTINGS_MM = {"depart-distance": 30.0, "grasp-clearance": 20.0, "safe-clearance": 50.0}


@dataclass(frozen=True)
class Settings:
    """The motion settings of one step, in the scene's unit."""

    depart_distance: float
    grasp_clearance: float
    safe_height: float
    up: np.ndarray

    @classmethod
    def for_world(cls, world) -> "Settings":
        k = 1.0 / mm_per_unit(world.unit)
        top = max(float(o.aabb[1][2]) for o in world.objects.values())
        return cls(SETTINGS_MM["depart-distance"] * k, SETTINGS_MM["grasp-clearance"] * k,
                   top + SETTINGS_MM["safe-clearance"] * k, np.array([0.0, 0.0, 1.0]))


@dataclass
class Step:
    """A recognised assembly step.

    Attributes
    ----------
    manipulated : str
    before, after : World
    start, end : ContactReport
        Contacts where the object waited and after the step.
    arcs : list of ArcStep
        The task models from 3d-s to the end relation, in order, with slots.
    decision : Decision
    verdicts : list of Verdict
        The condition verdicts of the direct candidates.
    cleanup : Cleanup
    settings : Settings
    grasp : Grasp
    grasp_report : list of GraspVerdict
        What grasp choice found for each grasp (:class:`apo_kb.robot.grasp.GraspVerdict`).
    turn : Turn or None
        For a step done in place, the turn (:mod:`apo_kb.reasoning.in_place`).
    """

    manipulated: str
    before: object
    after: object
    start: object
    end: object
    arcs: list
    decision: Decision
    verdicts: list
    cleanup: Cleanup
    settings: Settings
    grasp: object = None
    grasp_report: list = field(default_factory=list)
    turn: object = None

    @property
    def transition(self) -> str:
        if self.turn is not None:
            return f"{self.start.relation.name} -> {self.end.relation.name} (turned in place)"
        return f"{self.start.relation.name} -> 3d-s -> {self.end.relation.name}"

    @property
    def title(self) -> str:
        """Where the object came from and went: ``castle: part-table (3d-a) -> table (3d-a)``."""
        came = ", ".join(sorted({c.environment for c in self.start.contacts})) or "nowhere"
        went = ", ".join(sorted({c.environment for c in self.end.contacts})) or "nothing"
        return f"{self.manipulated}: {came} ({self.start.relation.name}) -> {went} ({self.end.relation.name})"

    @property
    def models(self) -> list[str]:
        return [a.model.id for a in self.arcs]

    def __repr__(self) -> str:
        return f"Step({self.manipulated!r}: {self.transition} via {' -> '.join(self.models)})"

    def explain(self) -> list[str]:
        """The chain of decisions, one line each (what ``--explain`` prints)."""
        out = [f"manipulated object: {self.manipulated} (it moved between the two states)",
               f"relation before: {self.start.relation.name} on "
               f"{', '.join(sorted({c.environment for c in self.start.contacts})) or 'nothing'}; "
               f"after: {self.end.relation.name}",
               "contacts after: " + "; ".join(
                   f"{c.pair} with {c.environment}"
                   + "".join(f" [{m.mate} {'mates' if m.holds else 'fails: ' + m.why}]" for m in c.mates)
                   for c in self.end.contacts)]
        by_model: dict[str, list] = {}
        for v in self.verdicts:
            by_model.setdefault(v.model, []).append(v)
        for model, vs in by_model.items():
            ok = all(v.holds for v in vs)
            reasons = "; ".join(f"{v.condition}: {'holds' if v.holds else 'fails'} ({v.why})"
                                for v in vs if v.condition is not None)
            out.append(f"candidate {model}: {'matches' if ok else 'rejected'}"
                       + (f" ({reasons})" if reasons else " (no conditions)"))
        d = self.decision
        end = self.end.relation.name
        if d.rule == "in-place":
            t = self.turn
            out.append(f"turned in place: {t.angle_deg:.4g} degrees about ({', '.join(f'{x:.3g}' for x in t.axis)})"
                       f", advancing {t.advance:.3g}, the one rotation its contacts leave free ({t.relation})")
            out.append(f"chosen: {self.arcs[0].model.id}, the revolute model from {self.start.relation.name} to "
                       f"{end}" + (f" (from your knowledge, {d.source})" if d.source else ""))
        elif d.rule == "specialised":
            out.append(f"chosen: {self.arcs[0].model.id}, the most specific direct model whose conditions hold"
                       + (f" (from your knowledge, {d.source})" if d.source else ""))
        else:
            out.append(f"no specialised model applies; disassembly along "
                       f"({', '.join(f'{x:.3g}' for x in d.withdrawal)}): contacts last "
                       f"{', '.join(f'{x:.3g}' for x in d.extents)}; relations passed: "
                       f"{' -> '.join(d.observed)}")
            out.append(f"{len(d.candidates)} planar tree path(s) from 3d-s to {end} (of {d.all_paths} with the "
                       f"curved and mechanical models: apo-kb transitions --from 3d-s --to {end}); chosen: "
                       f"{' -> '.join(self.models)}, the shortest that passes {', '.join(d.observed)}"
                       + (f" (from your knowledge, {d.source})" if d.source else ""))
        for cand, why in d.why_not:
            out.append(f"not {cand}: {why}")
        return out

    def to_dict(self) -> dict:
        return {
            "manipulated": self.manipulated,
            "relation_before": self.start.relation.name,
            "relation_after": self.end.relation.name,
            "transition": self.transition,
            "models": self.models,
            "decision": self.decision.to_dict(),
            "verdicts": [v.to_dict() for v in self.verdicts],
            "explanation": self.explain(),
            "parameters": [{"model": a.model.id, "slots": {k: json_rounded(v) for k, v in a.slots.items()}}
                           for a in self.arcs],
            "corrections": self.cleanup.to_dict(),
            "turn": None if self.turn is None else self.turn.to_dict(),
        }
