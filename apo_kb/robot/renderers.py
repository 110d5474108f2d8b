"""Programs as text (the papers' Figure 10) and as JSON-ready data.

The text form of each command comes from its primitive's ``text`` template in
the knowledge base (``task_models/macros.yaml``): ``{hand}``, ``{object}``,
``{orientation}``, ``{yaw}`` and the primitive's arguments are filled in,
vectors as comma-separated numbers with three decimals. The JSON form follows
``apo_kb/files/schemas/program.schema.json``.
"""

from __future__ import annotations

import re

import numpy as np

from ..geometry.vectors import json_rounded

__all__ = ["render_text", "render_json"]

_FIELD = re.compile(r"\{([a-z_]+)\}")


def _number(x: float) -> str:
    s = f"{x:.3f}"
    return "0.000" if s == "-0.000" else s


def _fmt(v) -> str:
    a = np.atleast_1d(np.asarray(v, float))
    return ", ".join(_number(x) for x in a)


def _fields(c) -> dict:
    yaw = c.orientation[2] if c.orientation is not None else 0.0
    out = {"hand": c.hand, "object": c.obj, "orientation": c.orientation, "yaw": yaw}
    out.update(c.args)
    return out


def _line(c, kb) -> str:
    prim = kb.primitives.get(c.op) if kb is not None else None
    fields = _fields(c)
    if prim is None or prim.text is None:
        pose = "" if c.hand is None else f"({_fmt(c.hand)}, {_number(fields['yaw'])})"
        return f"{c.op.upper()} ({pose})"

    def fill(m):
        v = fields.get(m.group(1))
        return "" if v is None else _fmt(v)

    return _FIELD.sub(fill, prim.text)


def render_text(commands, kb, title: str | None = None) -> str:
    """The commands in the style of the papers' Figure 10, one line each, with
    a ``-- section`` line where a section begins."""
    lines = [] if title is None else [f"-- {title}"]
    section = None
    for c in commands:
        if c.section != section:
            section = c.section
            lines.append(f"-- {section}")
        lines.append(_line(c, kb))
    return "\n".join(lines) + "\n"


def render_json(commands) -> list[dict]:
    """The commands as JSON-ready dictionaries."""
    return [{"command": c.op, "section": c.section, "hand": json_rounded(c.hand),
             "object": json_rounded(c.obj), "orientation_rpy_deg": json_rounded(c.orientation),
             **{k: (json_rounded(v) if isinstance(v, (np.ndarray, float)) else v) for k, v in c.args.items()}}
            for c in commands]
