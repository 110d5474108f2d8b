"""Output helpers of the command line: JSON, numbers, tables, whole output files."""

from __future__ import annotations

import json
import sys

from ..errors import InputError
from ..files.schema import CONTROL_CODES, escaped
from .parser import EXIT_BAD_INPUT, EXIT_OK

# The layers below are imported inside each command: a query of the knowledge
# must not pay for numpy, sympy or manifold3d.


def _kb(args):
    from ..facade import load_kb

    return load_kb(args.kb, builtin=not args.no_builtin)


def _emit(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2) + "\n")


def _parse_vector(text: str):
    parts = text.split(",")
    if len(parts) != 3:
        raise InputError(f"expected a normal as X,Y,Z; found {text!r}")
    try:
        return [float(p) for p in parts]
    except ValueError:
        raise InputError(f"expected numbers in X,Y,Z; found {text!r}") from None


#: Control characters but line feed and tab, each with the escape that shows it.
_VISIBLE = {c: repr(chr(c))[1:-1] for c in CONTROL_CODES}


class EscapingStream:
    """A text stream that shows control characters as escapes (``\\x1b``):
    whatever a file or a path holds, the command line never sends a terminal
    an escape sequence of someone else's. JSON output is unchanged (it escapes
    its own)."""

    def __init__(self, raw):
        self.raw = raw

    def write(self, text: str) -> int:
        return self.raw.write(text.translate(_VISIBLE))

    def __getattr__(self, name):
        return getattr(self.raw, name)


def terminal_write(text: str) -> None:
    """Write our own control characters (a progress line's carriage return, the
    colour of ``apo-kb:``) to the standard error, past the escaping."""
    getattr(sys.stderr, "raw", sys.stderr).write(text)


def one_line(text: str) -> str:
    """A message on one line: what follows a line break (YAML's context lines,
    a reader's detail) joined with ``; ``."""
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip())


#: Printed numbers are rounded to this many decimals first: a micrometre's
#: thousandth in millimetre scenes, far below any tolerance; what is smaller is
#: the float noise of a fit or a turn (a dowel's clean-up of 6e-09 mm is 0).
PRINT_DECIMALS = 6


def _num(x, spec: str = ".4g") -> str:
    """A number for people: float noise and -0 written as 0."""
    return format(round(float(x), PRINT_DECIMALS) + 0.0, spec)


def _classification_text(r, example: str) -> str:
    def vec(v):
        return "(" + ", ".join(_num(x) for x in v) + ")"

    lines = [f"relation {r.name}: {r.region} (dim {r.dim}, lin {r.lin})",
             f"  example: {example}"]
    for key, v in r.directions.items():
        if getattr(v, "ndim", 1) == 2:
            lines.append(f"  {key}: " + ", ".join(vec(x) for x in v))
        else:
            lines.append(f"  {key}: {vec(v)}")
    if r.margin_deg is not None and r.dim == 3 and r.groups:
        lines.append(f"  margin: {r.margin_deg:.3f} deg")
    lines.append(f"  directional groups ({len(r.groups)}, tolerance {r.tolerance_deg:g} deg):")
    shown = r.groups if len(r.groups) <= 12 else r.groups[:10]
    for g in shown:
        lines.append(f"    {vec(g.direction)}  x{g.count}")
    if len(shown) < len(r.groups):
        lines.append(f"    ... and {len(r.groups) - len(shown)} more (--json lists them all)")
    return "\n".join(lines)


def _vec3(v) -> str:
    import numpy as np

    return ", ".join(_num(x) for x in np.asarray(v, float))


def _program_text(steps, programs, kb, numbers=None, failed=()) -> str:
    """The program of every step, titled with its number; a step left out
    (``failed``: (number, object, reason)) is a line saying why."""
    from ..robot.renderers import render_text

    numbers = list(numbers) if numbers is not None else list(range(1, len(steps) + 1))
    parts = [(k, render_text(p, kb, f"step {k}: {s.title}")) for k, s, p in zip(numbers, steps, programs)]
    parts += [(k, f"-- step {k}: {mid} not recognised, no program: {one_line(why)}\n") for k, mid, why in failed]
    return "".join(text for _, text in sorted(parts, key=lambda x: x[0]))


def _output_files(name, demonstration, steps, programs, kb, numbers=None, failed=(), arm=None) -> dict[str, str]:
    """NAMEprogram.txt, NAMEprogram.json and NAMEsteps.json: name -> text;
    ``arm`` the arm check's joints (:func:`apo_kb.check_arm`), if it ran."""
    from ..robot.renderers import program_json

    record = {"demonstration": str(demonstration), "steps": [s.to_dict() for s in steps]}
    if failed:
        record["not_recognised"] = [{"step": k, "manipulated": mid, "reason": why} for k, mid, why in failed]
    unit = steps[0].after.unit if steps else "mm"
    prog = program_json(steps, programs, kb.gripper(), unit, numbers, arm)
    files = {f"{name}program.txt": _program_text(steps, programs, kb, numbers, failed),
             f"{name}program.json": json.dumps(prog, indent=2) + "\n",
             f"{name}steps.json": json.dumps(record, indent=2) + "\n"}
    return files


def _steps_table(steps, numbers=None, failed=()) -> str:
    from ..tolerances import mm_per_unit

    numbers = list(numbers) if numbers is not None else list(range(1, len(steps) + 1))
    rows = []
    for k, s in zip(numbers, steps):
        # the clean-up's shift in micrometres at most: what lies below is float noise, not a correction
        moved = f"{round(s.cleanup.size * mm_per_unit(s.after.unit), 3) + 0.0:.3f} mm"
        rows.append((k, f"{k:>4}  {s.manipulated:<8} {s.start.relation.name + ' -> ' + s.end.relation.name:<14} "
                        f"{' -> '.join(a.model.id for a in s.arcs):<28} {moved:>10}  {s.grasp.name or '-'}"))
    rows += [(k, f"{k:>4}  {mid or '-':<8} not recognised: {one_line(why)}") for k, mid, why in failed]
    head = f"{'step':>4}  {'object':<8} {'transition':<14} {'task models':<28} {'clean-up':>10}  grasp"
    return "\n".join([head] + [r for _, r in sorted(rows, key=lambda x: x[0])])
