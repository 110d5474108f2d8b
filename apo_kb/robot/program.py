"""Robot programs: a recognised step expanded into primitive commands.

A step's program follows the knowledge base's step skeleton
(``task_models/step_skeleton.yaml``, 000 section 4.7): grasp the object where it
waits, detach it (a-to-s), carry it above the safe height to the approach
position (s-to-s), the task models' macros, and let go. Each macro step is a
primitive command whose arguments are formulas over the section's values;
they are evaluated here into numbers. Positions in macros are of the object's
body origin unless the section's frame is the hand; the hand's position adds
the chosen grasp's offset.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import FormulaError, KnowledgeError, RecognitionError
from ..geometry.poses import matrix_from_rpy_deg, rpy_deg_from_matrix
from ..knowledge.formulas import parse_formula
from ..reasoning.instantiation import slot_values
from ..reasoning.observables import OBSERVABLES, SlotContext, observe

__all__ = ["Command", "step_program"]


@dataclass
class Command:
    """One primitive command with numeric arguments.

    Attributes
    ----------
    op : str
        The primitive's id (move, rotate, approach, depart, move-to-contact,
        grasp, release, hold, screw, or one added in YAML).
    section : str
        The part of the step it belongs to (a skeleton section's id, or a task
        model id for the recognised arcs).
    hand : (3,) float or None
        The hand's (tool centre point's) target position, world frame.
    obj : (3,) float or None
        The object's target position, world frame.
    orientation : (3,) float
        The object's orientation, roll, pitch, yaw in degrees.
    args : dict
        Other arguments (``along``, ``distance``, ``turns``, ``axis``, ``at``).
    """

    op: str
    section: str
    hand: np.ndarray | None = None
    obj: np.ndarray | None = None
    orientation: np.ndarray | None = None
    args: dict = field(default_factory=dict)


def step_program(step, kb) -> list[Command]:
    """The commands of one recognised step (see the module docstring)."""
    if kb.skeleton is None:
        raise KnowledgeError("expected a step skeleton (kind: step_skeleton) in the knowledge base; found none")
    before = step.before.objects[step.manipulated]
    r0, p0 = before.object2world[:3, :3], before.object2world[:3, 3]
    state = {"obj": p0.copy(), "rot": r0.copy(), "rpy": rpy_deg_from_matrix(r0)}
    ctx = SlotContext(step, None, step.arcs[-1].position, None, step.grasp)
    out: list[Command] = []
    for name, macro, values, types, frame in _sections(step, kb, ctx):
        for idx in range(len(macro.steps)):
            out.append(_command(name, macro, idx, values, types, kb, state, step.grasp, frame))
    return out


def _sections(step, kb, ctx):
    """(name, macro, values, types, frame) of each section of the skeleton."""
    for s in kb.skeleton.sections:
        if s.is_arcs:
            for arc in step.arcs:
                yield (arc.model.id, kb.macro(arc.model.macro), dict(arc.slots),
                       {x.symbol: x.type for x in arc.model.slots}, s.frame)
        elif s.model is not None:
            model = kb.model(s.model)
            values, types = slot_values(model, ctx, s.bind)
            yield s.id, kb.macro(model.macro), values, types, s.frame
        else:
            values = {sym: observe(oid, ctx) for sym, oid in s.bind}
            types = {sym: OBSERVABLES[oid].type for sym, oid in s.bind}
            yield s.id, kb.macro(s.macro), values, types, s.frame


def _arguments(macro, idx, prim, values, types, section) -> dict:
    st = macro.steps[idx]
    args = {}
    for a in prim.arguments:
        text = st[a["name"]]
        if a["type"] == "rotation":
            args[a["name"]] = np.asarray(values[str(text).strip()], float)
            continue
        syms = {k: types.get(k, "scalar" if np.ndim(v) == 0 else "vector") for k, v in values.items()}
        w = macro.step_where[idx].get(a["name"]) if idx < len(macro.step_where) else None
        loc = (w.file, w.line, w.column) if w else ()
        f = parse_formula(text, {k: syms[k] for k in syms if k in macro.parameters}, *loc)
        missing = [s for s in f.symbols if s not in values]
        if missing:
            raise RecognitionError(f"macro {macro.id}: no value for {', '.join(missing)} in {section}")
        try:
            args[a["name"]] = f.evaluate(**{s: values[s] for s in f.symbols})
        except FormulaError as exc:
            raise FormulaError(f"macro {macro.id}, step {idx + 1}, argument {a['name']} (in {section}): "
                               f"{exc.message}", *loc) from None
    return args


def _command(section, macro, idx, values, types, kb, state, grasp, frame) -> Command:
    prim = kb.primitives[macro.steps[idx]["command"]]
    args = _arguments(macro, idx, prim, values, types, section)
    cmd = Command(prim.id, section, orientation=state["rpy"].copy())
    if "orientation" in args:  # a rotation turns the held object in place
        state["rpy"] = np.asarray(args["orientation"], float)
        state["rot"] = matrix_from_rpy_deg(state["rpy"])
        cmd.orientation = state["rpy"].copy()
        cmd.obj = state["obj"].copy()
    elif "to" in args:
        target = np.asarray(args["to"], float)
        if frame == "hand":
            cmd.hand = target
        else:
            cmd.obj = target
            state["obj"] = target.copy()
    elif "distance" in args and "along" in args:
        state["obj"] = state["obj"] + np.asarray(args["along"], float) * float(args["distance"])
        cmd.obj = state["obj"].copy()
    for k, v in args.items():
        if k not in ("to", "orientation"):
            cmd.args[k] = float(v) if np.ndim(v) == 0 else np.asarray(v, float)
    if "turns" in args:
        if "NP" in values:  # the screw drives the object home
            state["obj"] = np.asarray(values["NP"], float).copy()
            cmd.obj = state["obj"].copy()
    if cmd.hand is None and cmd.obj is not None:
        cmd.hand = state["rot"] @ grasp.position + cmd.obj
    return cmd
