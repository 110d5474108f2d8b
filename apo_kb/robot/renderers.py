"""Programs as text (the papers' Figure 10 style) and as JSON (the contract of
``docs/programs.md``, schema ``apo_kb/files/schemas/program.schema.json``).

The text form of each command comes from its primitive's ``text`` template in
the knowledge base (``task_models/macros.yaml``); its fields are the command's
(:data:`~apo_kb.knowledge.model.TEXT_FIELDS`) and the primitive's arguments,
vectors as comma-separated numbers with three decimals.
"""

from __future__ import annotations

import re

import numpy as np

from ..geometry.poses import RPY_CONVENTION, quaternion_from_matrix, rpy_deg_from_matrix
from ..errors import KnowledgeError
from ..geometry.vectors import json_rounded
from .folding import Fold, folded

__all__ = ["render_text", "commands_json", "pose_json", "program_json", "PROGRAM_FORMAT", "PROGRAM_VERSION"]

PROGRAM_FORMAT = "apo-kb-program"
PROGRAM_VERSION = 3

_FIELD = re.compile(r"\{([a-z_]+)\}")


def _number(x: float) -> str:
    s = f"{round(float(x), 9) + 0.0:.3f}"
    return "0.000" if s == "-0.000" else s


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    return ", ".join(_number(x) for x in np.atleast_1d(np.asarray(v, float)))


def _fields(c) -> dict:
    out = {}
    if c.tcp is not None:
        out.update(tcp=c.tcp[:3, 3], tcp_rpy=rpy_deg_from_matrix(c.tcp[:3, :3]),
                   tcp_quaternion=quaternion_from_matrix(c.tcp[:3, :3]))
    out.update(object=c.obj[:3, 3], object_rpy=rpy_deg_from_matrix(c.obj[:3, :3]))
    # the first version's names, for text forms written before the contract
    out.update(hand=out.get("tcp"), orientation=out["object_rpy"], yaw=out["object_rpy"][2])
    out.update(c.args)
    if "direction" in c.args:   # a motion's `along` argument is written as the direction it took
        out.setdefault("along", c.args["direction"])
    return out


def _printed(c, kb) -> dict:
    """What the line of ``c`` shows: each field its text form names, as numbers
    (or a word)."""
    prim = kb.primitives.get(c.op) if kb is not None else None
    names = _FIELD.findall(prim.text) if prim is not None and prim.text else ["tcp", "tcp_rpy"]
    fields = _fields(c)
    out = {}
    for name in names:
        v = fields.get(name)
        out[name] = v if isinstance(v, str) or v is None else np.atleast_1d(np.asarray(v, float))
    return out


def _line(c, kb) -> str:
    prim = kb.primitives.get(c.op) if kb is not None else None
    fields = _fields(c)
    if prim is None or prim.text is None:
        pose = "" if c.tcp is None else f"({_fmt(fields['tcp'])}), ({_fmt(fields['tcp_rpy'])})"
        return f"{c.op.upper()} (1, {pose})" if pose else f"{c.op.upper()} (1)"

    def fill(m):
        v = fields.get(m.group(1))
        if v is None:   # an empty field would print a command no robot reads
            given = sorted(k for k, x in fields.items() if x is not None)
            raise KnowledgeError(f"text form of primitive {c.op!r}: its command has no field {{{m.group(1)}}} "
                                 f"here; it has {', '.join('{' + k + '}' for k in given)}",
                                 *_where(prim))
        return _fmt(v)

    return _FIELD.sub(fill, prim.text)


def _where(prim) -> tuple:
    w = getattr(prim, "where", None)
    return (None, None, None) if w is None else (w.file, w.line, w.column)


def render_text(commands, kb, title: str | None = None, fold: bool = True) -> str:
    """The commands in the style of the papers' Figure 10, one line each, with
    a ``-- section`` line where a section begins. With ``fold``, a run of four
    or more repeated cycles (a nut's regrasps) is its first cycle, a line
    ``-- N more times ...`` and its last cycle (:mod:`apo_kb.robot.folding`)."""
    lines = [] if title is None else [f"-- {title}"]
    section = None
    for c in (folded(commands, lambda c: _printed(c, kb)) if fold else commands):
        if isinstance(c, Fold):
            lines.append(f"-- {c.count} more times the {c.period} lines above, each moved by ({_fmt(c.shift)}); "
                         "then its last time:")
            continue
        if c.section != section:
            section = c.section
            lines.append(f"-- {section}")
        lines.append(_line(c, kb))
        if getattr(c, "recovery", None):
            attempts, again = c.recovery
            lines.append(f"-- if it fails, up to {attempts} time(s): these lines, then it again")
            lines += ["   " + _line(r, kb) for r in again]
    return "\n".join(lines) + "\n"


def pose_json(t) -> dict | None:
    """A pose (4, 4) as ``position``, ``quaternion_wxyz`` and ``rpy_deg``."""
    if t is None:
        return None
    return {"position": json_rounded(t[:3, 3]), "quaternion_wxyz": json_rounded(quaternion_from_matrix(t[:3, :3]), 9),
            "rpy_deg": json_rounded(rpy_deg_from_matrix(t[:3, :3]))}


def _value(v):
    if isinstance(v, str):
        return v
    return json_rounded(v)


def commands_json(commands, joints_deg=None, paths_deg=None, recoveries_deg=None) -> list[dict]:
    """The commands as JSON-ready dictionaries (a list, for json.dumps): the
    ``commands`` of a step in the contract; ``joints_deg`` (command index ->
    the arm's joint angles at its end, degrees), ``paths_deg`` (-> at each
    of its waypoints) and ``recoveries_deg`` (-> a list, one a command of its
    recovery, of its waypoints' angles) from the arm check."""
    joints_deg, paths_deg, recoveries_deg = joints_deg or {}, paths_deg or {}, recoveries_deg or {}

    def recovery(i, rec):
        paths = {j: p for j, p in enumerate(recoveries_deg.get(i, ())) if p}
        return commands_json(rec, {j: p[-1] for j, p in paths.items()}, paths)

    return [{"command": c.op, "section": c.section, "tcp": pose_json(c.tcp), "object": pose_json(c.obj),
             "carried": c.carried, **{k: _value(v) for k, v in c.args.items()},
             **({"on_failure": {"attempts": c.recovery[0], "commands": recovery(i, c.recovery[1])}}
                if c.recovery else {}),
             **({"joints_deg": list(joints_deg[i])} if i in joints_deg else {}),
             **({"joint_path_deg": [list(q) for q in paths_deg[i]]} if i in paths_deg else {})}
            for i, c in enumerate(commands)]


def program_json(steps, programs, gripper, unit: str, numbers=None, arm=None) -> dict:
    """A whole program: the header of the contract and each step's commands,
    with the object's pose before and the observed pose after the step.
    ``numbers`` are the steps' numbers in their demonstration (default 1, 2,
    ...; ``run --keep-going`` leaves out the steps it could not recognise);
    ``arm`` what :func:`apo_kb.check_arm` returned: each motion then carries
    the arm's ``joints_deg``, and the header the cell and its joints."""
    numbers = list(numbers) if numbers is not None else list(range(1, len(steps) + 1))
    joints = arm["steps"] if arm else [None] * len(steps)
    paths = arm.get("paths", [None] * len(steps)) if arm else [None] * len(steps)
    recoveries = arm.get("recoveries", [None] * len(steps)) if arm else [None] * len(steps)
    head = {"arm": {"cell": arm["cell"], "joints": list(arm["joints"]),
                    **({"joint_speed_deg_s": arm["joint_speed_deg_s"]} if "joint_speed_deg_s" in arm else {})}
            } if arm else {}
    return {
        "format": PROGRAM_FORMAT, "version": PROGRAM_VERSION, "frame": "world",
        "units": {"length": unit, "angle": "deg", "force": "N", "torque": "N m"},
        "rpy_convention": RPY_CONVENTION, "quaternion_order": "w, x, y, z",
        "tcp_frame": "origin between the fingertips; z from the palm toward the fingertips; x along the closing direction",
        "gripper": gripper.to_dict(), **head,
        "steps": [{"title": f"step {k}", "manipulated": s.manipulated,
                   "object_before": pose_json(s.before.objects[s.manipulated].object2world),
                   "object_after": pose_json(s.after.objects[s.manipulated].object2world),
                   "commands": commands_json(p, q, w, r)}
                  for k, s, p, q, w, r in zip(numbers, steps, programs, joints, paths, recoveries)],
    }
