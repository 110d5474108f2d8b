"""Robot programs: a recognised step's macros expanded into primitive commands.

One step (000 section 4.7) is: grasp the object where it waits, detach it
(a-to-s), carry it above the safe height to the approach position (s-to-s), the
task models' macros (s-to-X, and the arcs after it), and let go. Each macro step
is a primitive command whose arguments are formulas over the model's slots;
they are evaluated here into numbers. Positions in macros are of the object's
body origin; the hand's position adds the chosen grasp's offset.

Two renderers: :func:`render_text`, in the style of the papers' Figure 10
(``DEPARTS (1, (30))``, ``MOVES (1, (x, y, z))``, ``ROTATES``, ``APPROACHS``,
``CLOSE (1)``, ``OPEN (1)``; a guarded move-to-contact is ``APPROACHS (2, ...)``,
holding and screwing ``HOLDS`` and ``SCREWS``), and :func:`render_json` for a
robot driver or a simulator (schema ``apo_kb/kb/schemas/program.schema.json``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

__all__ = ["Command", "step_program", "render_text", "render_json"]


@dataclass
class Command:
    """One primitive command with numeric arguments.

    Attributes
    ----------
    op : str
        The primitive's id (move, rotate, approach, depart, move-to-contact,
        grasp, release, hold, screw).
    section : str
        The part of the step it belongs to (``grasp``, ``a-to-s``, ``s-to-s``, a
        task model id, ``ungrasp``).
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


_HAND_FRAME = {"grasp", "ungrasp"}  # macros whose positions are the hand's


def step_program(step, kb) -> list[Command]:
    """The commands of one recognised step (see the module docstring)."""
    after = step.after.objects[step.manipulated]
    before = step.before.objects[step.manipulated]
    g = step.grasp
    r0, p0 = before.object2world[:3, :3], before.object2world[:3, 3]
    r1 = after.object2world[:3, :3]
    from .recognize import _rpy_deg

    settings = step.settings
    support = step.start.relation.centre
    support = np.asarray(support if support is not None else settings["up-direction"], float)
    lifted = p0 + support * settings["depart-distance"]
    first_ap = np.asarray(step.arcs[0].slots.get("AP", step.arcs[0].position), float)
    state = {"obj": p0.copy(), "rot": r0.copy(), "rpy": _rpy_deg(r0)}
    sections = [
        ("grasp", kb.macro("grasp"), {"GP": r0 @ g.position + p0, "GN": r0 @ g.approach,
                                      "GD": settings["grasp-clearance"]}, {}),
        ("a-to-s", kb.macro(kb.model("a-to-s").macro), {"SN": support, "DD": settings["depart-distance"]}, {}),
        ("s-to-s", kb.macro(kb.model("s-to-s").macro), {"SP": lifted, "AP": first_ap,
                                                         "SH": settings["safe-height"],
                                                         "UP": settings["up-direction"]}, {}),
    ]
    for arc in step.arcs:
        types = {s.symbol: s.type for s in arc.model.slots}
        sections.append((arc.model.id, kb.macro(arc.model.macro), dict(arc.slots), types))
    sections.append(("ungrasp", kb.macro("ungrasp"), {"GN": r1 @ g.approach, "GD": settings["grasp-clearance"]}, {}))
    out: list[Command] = []
    for name, macro, values, types in sections:
        for st in macro.steps:
            out.append(_command(name, macro, st, values, types, kb, state, g))
    return out


def _command(section, macro, st, values, types, kb, state, grasp) -> Command:
    from .kb.formulas import parse_formula

    prim = kb.primitives[st["command"]]
    args = {}
    for a in prim.arguments:
        text = st[a["name"]]
        if a["type"] == "rotation":
            args[a["name"]] = np.asarray(values[str(text).strip()], float)
            continue
        syms = {k: types.get(k, "scalar" if np.ndim(v) == 0 else "vector") for k, v in values.items()}
        f = parse_formula(text, {k: syms[k] for k in syms if k in macro.parameters})
        try:
            args[a["name"]] = f.evaluate(**{s: values[s] for s in f.symbols})
        except KeyError as exc:
            raise InputError(f"macro {macro.id}: no value for {exc.args[0]} in {section}") from None
    hand_frame = macro.id in _HAND_FRAME
    cmd = Command(prim.id, section, orientation=state["rpy"].copy())
    if prim.id == "rotate":
        from .poses import matrix_from_rpy_deg

        state["rpy"] = np.asarray(args["orientation"], float)
        state["rot"] = matrix_from_rpy_deg(state["rpy"])
        cmd.orientation = state["rpy"].copy()
        cmd.obj = state["obj"].copy()
    elif "to" in args:
        target = np.asarray(args["to"], float)
        if hand_frame:
            cmd.hand = target
        else:
            cmd.obj = target
            state["obj"] = target.copy()
    elif prim.id == "depart":
        d = np.asarray(args["along"], float) * float(args["distance"])
        state["obj"] = state["obj"] + d
        cmd.obj = state["obj"].copy()
        cmd.args["distance"] = float(args["distance"])
    for k in ("along", "axis", "at"):
        if k in args:
            cmd.args[k] = np.asarray(args[k], float)
    if "turns" in args:
        cmd.args["turns"] = float(args["turns"])
        if "NP" in values:  # the screw drives the object home
            state["obj"] = np.asarray(values["NP"], float).copy()
            cmd.obj = state["obj"].copy()
    if cmd.hand is None and cmd.obj is not None:
        cmd.hand = state["rot"] @ grasp.position + cmd.obj
    return cmd


def _fmt(v) -> str:
    return ", ".join(f"{x:.3f}" for x in v)


def render_text(commands, title: str | None = None) -> str:
    """The commands in the style of the papers' Figure 10."""
    lines = [] if title is None else [f"-- {title}"]
    section = None
    for c in commands:
        if c.section != section:
            section = c.section
            lines.append(f"-- {section}")
        yaw = c.orientation[2] if c.orientation is not None else 0.0
        pose = None if c.hand is None else f"({_fmt(c.hand)}, {yaw:.3f})"
        if c.op == "move":
            lines.append(f"MOVES (1, ({_fmt(c.hand)}))")
        elif c.op == "rotate":
            lines.append(f"ROTATES (1, ({_fmt(c.hand)}, {_fmt(c.orientation)}))")
        elif c.op == "approach":
            lines.append(f"APPROACHS (1, {pose})")
        elif c.op == "move-to-contact":
            lines.append(f"APPROACHS (2, {pose})")
        elif c.op == "depart":
            lines.append(f"DEPARTS (1, ({c.args['distance']:.3f}))")
        elif c.op == "grasp":
            lines.append("CLOSE (1)")
        elif c.op == "release":
            lines.append("OPEN (1)")
        elif c.op == "hold":
            lines.append(f"HOLDS (2, ({_fmt(c.args['at'])}))")
        elif c.op == "screw":
            lines.append(f"SCREWS (2, ({_fmt(c.args['axis'])}, {c.args['turns']:.3f}))")
        else:  # a primitive added in YAML without a text form
            lines.append(f"{c.op.upper()} ({pose or ''})")
    return "\n".join(lines) + "\n"


def render_json(commands) -> list[dict]:
    """The commands as JSON-ready dictionaries."""
    def vec(v):
        return None if v is None else np.round(np.asarray(v, float), 6).tolist()

    return [{"command": c.op, "section": c.section, "hand": vec(c.hand), "object": vec(c.obj),
             "orientation_rpy_deg": vec(c.orientation),
             **{k: (vec(v) if isinstance(v, np.ndarray) else v) for k, v in c.args.items()}}
            for c in commands]
