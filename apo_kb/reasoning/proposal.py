"""A task model proposed for an observed step that no model covers.

From the step's end state :func:`propose_model` writes down what the knowledge
would need to recognise it: the observed transition (3d-s to the end
relation), the surface classes, equal curvature and mating properties of each
kind of contact as conditions joined on one contact variable each, slots that
are observables and formulas of them, and a macro for the final motion that
the end relation calls for. The result is data (the YAML documents' content);
:mod:`apo_kb.files.proposal_files` writes it. Nothing is read here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import InputError, RecognitionError
from ..knowledge.model import condition_key
from ..world.contact_report import find_contacts
from ..world.scene import manipulated_between
from .in_place import in_place_turn

__all__ = ["Proposal", "propose_model", "PROPOSED_PRIORITY"]

#: Above the shipped models (20 at most): a proposal is for the step at hand.
PROPOSED_PRIORITY = 30

#: The final motion by end relation: (primitive, why). A part that ends with no
#: admissible direction was pushed past what resists it (a guarded move would
#: stop at the catch); an axis is followed by position; else a guarded move
#: ends where the faces meet.
_FINAL_MOTION = {
    "3d-i": ("approach", "push it home along -AN past what resists it (a guarded move would stop at the "
                         "catch)"),
    "3d-e": ("approach", "insert it along the axis, by position"),
}
_GUARDED = ("move-to-contact", "move it guarded along -AN until the faces meet")


@dataclass(frozen=True)
class Proposal:
    """A proposed task model and its macro, as the YAML documents hold them.

    Attributes
    ----------
    model : dict
        One entry of a ``task_models`` document's ``models``.
    macro : dict
        One entry of a ``macros`` document's ``macros``.
    relation : str
        The observed end relation.
    manipulated : str
        The object that moved.
    notes : tuple of str
        What was proposed and why, a line each.
    """

    model: dict
    macro: dict
    relation: str
    manipulated: str
    notes: tuple

    @property
    def id(self) -> str:
        return self.model["id"]


def _identifier(*words) -> str:
    text = re.sub(r"[^a-z0-9]+", "-", "-".join(words).lower()).strip("-")
    text = re.sub(r"^[^a-z]+", "", text)
    return text or "proposed"


def _condition_groups(report) -> list[list[dict]]:
    """One list of conditions per kind of contact (classes, equal curvature,
    mates), the conditions of a list joined on one contact variable."""
    kinds = {}
    for c in report.contacts:
        mates = tuple(sorted(m.mate for m in c.mates if m.holds))
        equal = c.kind == "curved" and bool(c.mating.get("curvature_equal"))
        kinds.setdefault((c.classes, equal, mates), c)
    groups = []
    for k, ((classes, equal, mates), _) in enumerate(kinds.items(), 1):
        group = [{"test": "surface-pair", "manipulated": [classes[0]], "environment": [classes[1]]}]
        if equal:
            group.append({"test": "equal-curvature"})
        group += [{"test": "mechanical-mate", "mate": m} for m in mates]
        if len(group) > 1:  # a variable joins two conditions or more
            for cond in group:
                cond["contact"] = f"c{k}"
        groups.append(group)
    return groups


def _family(report) -> str:
    if any(m.holds for c in report.contacts for m in c.mates):
        return "mechanical"
    if any("PL" not in c.classes for c in report.contacts):
        return "curved"
    return "planar"


def _slots(relation: str) -> list[dict]:
    axis = "insertion-axis" if relation in ("3d-e", "3d-h") else "new-contact-direction"
    return [
        {"symbol": "NP", "name": "object-position", "type": "vector", "observe": "object-position",
         "meaning": "final position of the manipulated object"},
        {"symbol": "NR", "name": "object-orientation", "type": "rotation", "observe": "object-orientation",
         "meaning": "final orientation of the manipulated object"},
        {"symbol": "AN", "name": "approach-direction", "type": "vector", "observe": axis,
         "meaning": "the direction the part came in from (out of the environment)"},
        {"symbol": "AD", "name": "approach-distance", "type": "scalar", "observe": "approach-distance",
         "meaning": "how far the part travels along AN from clear of the environment to its place, plus the "
                    "gripper clearance"},
        {"symbol": "AP", "name": "approach-position", "type": "vector", "formula": "NP + AD * AN",
         "meaning": "where the final motion starts"},
        {"symbol": "GP", "name": "grasp-position", "type": "vector", "observe": "grasp-position",
         "meaning": "grasp point of the chosen grasp, in the world frame"},
    ]


def propose_model(before, after, kb, manipulated: str | None = None, model_id: str | None = None) -> Proposal:
    """Propose a task model for the step from world ``before`` to world ``after``.

    Parameters
    ----------
    before, after : World
    kb : KnowledgeBase
        The knowledge the model joins (its ids must not clash).
    manipulated : str, optional
        The object that moved (default: the scene's, else the one that did).
    model_id : str, optional
        The model's id (default: from the transition and the objects).

    Raises
    ------
    RecognitionError
        Nothing or several objects moved, or the object ends free.
    """
    mid = manipulated_between(before, after, manipulated or after.manipulated)
    end = find_contacts(after, kb, mid)
    rel = end.relation.name
    env = list(dict.fromkeys(c.environment for c in end.contacts))
    start = find_contacts(before, kb, mid)
    turn = in_place_turn(before, after, start, end, kb)
    if turn is not None:
        return _turn_proposal(kb, mid, start, end, env, turn, model_id)
    if rel == "3d-s":
        raise RecognitionError(f"{mid} ends free (3d-s) in {after.path}: no assembly relation to propose a "
                               f"model for")
    new_id = _unique_id(kb, model_id or _identifier("s-to", rel[-1], mid, *env[:2]))
    primitive, why = _FINAL_MOTION.get(rel, _GUARDED)
    final = {"command": primitive, "to": "NP", "along": "-AN"}
    macro = {"id": f"{new_id}-motion",
             "description": f"proposed for {mid} from 3d-s to {rel}: move to the approach position, turn to "
                            f"the final orientation, then {why}",
             "parameters": ["NP", "NR", "AN", "AP"],
             "steps": [{"command": "move", "to": "AP"}, {"command": "rotate", "orientation": "NR"}, final]}
    groups = _condition_groups(end)
    family = _family(end)
    model = {"id": new_id, "from": "3d-s", "to": rel, "family": family, "macro": macro["id"],
             "priority": PROPOSED_PRIORITY,
             "description": f"proposed from the step of {mid} onto {', '.join(env)} ({before.path} -> "
                            f"{after.path})",
             "conditions": [c for g in groups for c in g], "slots": _slots(rel)}
    _check_new(kb, model)
    pairs = ", ".join("-".join(g[0]["manipulated"] + g[0]["environment"])
                      + (f" (joined on {g[0]['contact']}: {', '.join(c['test'] for c in g[1:])})"
                         if len(g) > 1 else "") for g in groups)
    notes = (f"{mid}: 3d-s -> {rel} on {', '.join(env)}; {len(end.contacts)} contact(s)",
             f"conditions: {pairs}",
             f"family {family}, priority {PROPOSED_PRIORITY} (above the shipped models)",
             f"macro {macro['id']}: move to AP, rotate to NR, then {why} ({primitive} to NP)")
    return Proposal(model, macro, rel, mid, notes)


def _unique_id(kb, base: str) -> str:
    """``base``, or ``base-2``, ``base-3``... where a model or its macro has it."""
    new_id, n = base, 1
    while new_id in kb.models or f"{new_id}-motion" in kb.macros:
        n += 1
        new_id = f"{base}-{n}"
    return new_id


def _check_new(kb, model) -> None:
    key = condition_key(model["conditions"])
    for m in kb.models.values():
        if (m.from_, m.to, m.priority, m.family) == (model["from"], model["to"], model["priority"],
                                                     model["family"]) and m.condition_key() == key:
            raise InputError(f"task model {m.id} ({m.where}) already has this step's transition, conditions "
                             f"and priority: recognise the step with it, or edit it")


def _turn_proposal(kb, mid, start, end, env, turn, model_id) -> Proposal:
    """A revolute model for a part turned in place (:mod:`apo_kb.reasoning.in_place`)."""
    frm, to = start.relation.name, end.relation.name
    new_id = _unique_id(kb, model_id or _identifier("turn", frm[-1], mid, *env[:2]))
    macro = {"id": f"{new_id}-motion",
             "description": f"proposed for {mid} turned in place: turn it about the axis its contacts leave free, "
                            f"advancing by the pitch a turn",
             "parameters": ["TA", "TP", "TN", "PI", "HD"],
             "steps": [{"command": "screw", "axis": "TA", "pitch": "PI", "turns": "TN", "hand": "HD",
                        "about": "TP"}]}
    slots = [{"symbol": s, "name": n, "type": t, "observe": o, "meaning": m} for s, n, t, o, m in (
        ("TA", "turn-axis", "vector", "turn-axis", "the axis the part turned about"),
        ("TP", "turn-point", "vector", "turn-point", "a point of that axis"),
        ("TN", "turns", "scalar", "turn-turns", "how far it turned, in turns"),
        ("PI", "pitch", "scalar", "turn-pitch", "how far it advanced a turn"),
        ("HD", "sense", "scalar", "turn-sense", "+1 right-handed about TA, -1 left"),
        ("NP", "object-position", "vector", "object-position", "its position after the turn"))]
    model = {"id": new_id, "from": frm, "to": to, "family": "revolute", "macro": macro["id"],
             "priority": PROPOSED_PRIORITY,
             "description": f"proposed from {mid} turned {turn.angle_deg:.4g} degrees in place on {', '.join(env)}",
             "conditions": [], "slots": slots}
    _check_new(kb, model)
    notes = (f"{mid}: turned {turn.angle_deg:.4g} degrees in place on {', '.join(env)} ({turn.relation}), "
             f"{frm} -> {to}",
             f"family revolute, priority {PROPOSED_PRIORITY} (above the shipped models)",
             f"macro {macro['id']}: screw about TA by TN turns, PI a turn (0: a pure turn)")
    return Proposal(model, macro, to, mid, notes)
