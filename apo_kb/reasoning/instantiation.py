"""Task instantiation: a recognised step's slots filled from the world model
(000 section 4.7), in reverse order through the compiled formulas."""

from __future__ import annotations

import numpy as np

from ..errors import FormulaError, RecognitionError
from ..geometry.classifier import classify
from ..geometry.cones import entry_direction
from ..geometry.relations import RELATIONS
from ..knowledge.formulas import parse_formula
from .observables import GRASP_OBSERVABLES, OBSERVABLES, SlotContext, kept_contacts, observe

__all__ = ["fill_slots", "slot_values", "evaluate_ready", "approach_direction"]


def fill_slots(step, kb, choose_grasp) -> None:
    """Fill every arc's slots; ``choose_grasp(step, final, approach)`` picks the
    grasp on the last arc's sweep, once its approach position is known."""
    # In reverse order: each earlier arc ends where the next one's final motion
    # starts, its approach position.
    for k in range(len(step.arcs) - 1, -1, -1):
        arc = step.arcs[k]
        if k < len(step.arcs) - 1:
            nxt = step.arcs[k + 1]
            arc.position = np.asarray(nxt.slots.get("AP", nxt.position), float)
        ctx = SlotContext(step, arc, arc.position, approach_direction(step, arc), step.grasp)
        types = {x.symbol: x.type for x in arc.model.slots}
        values: dict[str, object] = {s.symbol: observe(s.observe, ctx) for s in arc.model.slots
                                     if s.observe is not None and s.observe not in GRASP_OBSERVABLES}
        formulas = {s.symbol: parse_formula(s.formula, {kk: v for kk, v in types.items() if kk != s.symbol})
                    for s in arc.model.slots if s.formula is not None}
        evaluate_ready(formulas, values, arc.model)
        if step.grasp is None:
            step.grasp = choose_grasp(step, arc.position, values.get("AP", arc.position))
            ctx = SlotContext(step, arc, arc.position, ctx.approach, step.grasp)
        for s in arc.model.slots:
            if s.observe in GRASP_OBSERVABLES:
                values[s.symbol] = observe(s.observe, ctx)
        evaluate_ready(formulas, values, arc.model)
        if formulas:
            raise RecognitionError(f"task model {arc.model.id}: slot formula(s) "
                                   f"{', '.join(sorted(formulas))} depend on slots that have no value")
        arc.slots = values


def slot_values(model, ctx, overrides=()) -> tuple[dict, dict]:
    """All slot values of ``model`` in ``ctx`` (observed, then computed), with
    ``overrides`` (symbol -> observable id) observed in place of the model's own.

    Returns
    -------
    values : dict
        Symbol -> value.
    types : dict
        Symbol -> value type.
    """
    over = dict(overrides)
    types = {s.symbol: s.type for s in model.slots}
    values = {}
    for sym, oid in over.items():
        values[sym] = observe(oid, ctx)
        types[sym] = OBSERVABLES[oid].type
    for s in model.slots:
        if s.symbol not in over and s.observe is not None:
            values[s.symbol] = observe(s.observe, ctx)
    formulas = {s.symbol: parse_formula(s.formula, {k: v for k, v in types.items() if k != s.symbol})
                for s in model.slots if s.formula is not None and s.symbol not in over}
    evaluate_ready(formulas, values, model)
    if formulas:
        raise RecognitionError(f"task model {model.id}: slot formula(s) {', '.join(sorted(formulas))} "
                               f"depend on slots that have no value")
    return values, types


def evaluate_ready(formulas: dict, values: dict, model=None) -> None:
    """Evaluate (and remove) every formula whose symbols all have values, in
    dependency order; formulas still waiting for a value stay in ``formulas``.

    Raises
    ------
    FormulaError
        A NaN, infinite or complex value, naming the model, the slot and where
        its formula is.
    """
    progress = True
    while progress:
        progress = False
        for sym, f in list(formulas.items()):
            if all(x in values for x in f.symbols):
                try:
                    values[sym] = f.evaluate(**{x: values[x] for x in f.symbols})
                except FormulaError as exc:
                    slot = model.slot(sym) if model is not None else None
                    w = (slot.formula_where or slot.where) if slot is not None else None
                    raise FormulaError(f"task model {model.id if model else '?'}, slot {sym}: {exc.message}",
                                       *((w.file, w.line, w.column) if w else ())) from None
                del formulas[sym]
                progress = True


def _sliding(step, arc, direction: np.ndarray) -> np.ndarray:
    """``direction`` within the motions that keep the contacts the step's earlier
    arcs made, as the planar models say (slide on the a face, along the c
    faces' edge): its projection on the lineality space of their relation.
    Unchanged where it lies there already (a wall square to the table) or
    nothing of it is left; a new contact not square to the kept ones (a step's
    rounded edge, a groove's sloping face) would otherwise lift the part off
    them, and the earlier arc's guarded move would end in the air."""
    kept = kept_contacts(step, arc)
    lin = RELATIONS[arc.model.from_].lin
    if not kept or lin in (0, 3):
        return direction
    normals = np.vstack([c.normals for c in kept])
    if float(np.abs(normals @ direction).max()) <= 1e-9:
        return direction
    basis = np.linalg.svd(normals)[2][3 - lin:]
    p = basis.T @ (basis @ direction)
    length = float(np.linalg.norm(p))
    if length <= np.sin(np.radians(step.end.world.tolerances.angle_deg)):
        return direction
    return p / length


def approach_direction(step, arc) -> np.ndarray:
    """The direction the arc's final motion comes from (AN).

    For 3d-h the single admissible direction; for 3d-e the axis in the sense
    with free space (upward when the axis is not horizontal, else toward where
    the object came from); otherwise the centre of the admissible region of the
    contacts this arc makes, slid along those made before it; for 3d-i (no
    admissible direction: a snap fit) the side the contacts push it out to,
    summed by area (:func:`~apo_kb.geometry.cones.entry_direction`)."""
    end = step.end
    up = step.settings.up
    if arc.model.to == "3d-h" and "direction" in end.relation.directions:
        return np.asarray(end.relation.directions["direction"], float)
    if arc.model.to == "3d-e" and "axis" in end.relation.directions:
        axis = np.asarray(end.relation.directions["axis"], float)
        before = step.before.objects[step.manipulated]
        ref = up if abs(float(axis @ up)) > 0.1 else before.object2world[:3, 3] - arc.position
        return axis if float(axis @ ref) >= 0 else -axis
    new = arc.new_contacts or end.contacts
    if new:
        r = classify(np.vstack([c.normals for c in new]), tolerance_deg=end.world.tolerances.angle_deg)
        if r.centre is not None:
            return _sliding(step, arc, np.asarray(r.centre, float))
    c = end.relation.centre
    if c is None and end.relation.name == "3d-i" and end.contacts:
        return _entry_direction(end, up)
    return np.asarray(c if c is not None else up, float)


def _entry_direction(end, up) -> np.ndarray:
    """A 3d-i part's way in: against the area-weighted push of its contacts."""
    normals = np.vstack([c.normals for c in end.contacts])
    # a line or point contact pushes like a square millimetre
    weights = np.concatenate([np.full(len(c.normals), max(c.area, 1.0) / len(c.normals)) for c in end.contacts])
    return entry_direction(normals, weights, up)
