"""Commands that draw: plot, report, and the pictures of transitions and run."""

from __future__ import annotations

import io
import json
import os
import sys
import tempfile
from pathlib import Path

from ..errors import InputError
from .output import _kb, _parse_vector, escaped
from .parser import EXIT_OK

# The layers below (and matplotlib) are imported inside each command: a query
# of the knowledge must not pay for them.

__all__ = ["cmd_plot", "cmd_report", "write_report", "tree_svg"]


def _save(fig, out) -> None:
    from ..files.outputs import write_file

    if str(out) == "-":  # SVG on the standard output
        buf = io.StringIO()
        fig.savefig(buf, format="svg")
        sys.stdout.write(buf.getvalue())
        return
    suffix = Path(out).suffix.lower()
    if suffix not in (".svg", ".png", ".pdf"):
        raise InputError(f"{out}: expected a picture file ending in .svg, .png or .pdf")
    if suffix == ".svg":
        buf = io.StringIO()
        fig.savefig(buf, format="svg")
        write_file(out, buf.getvalue())
        return
    fd, tmp = tempfile.mkstemp(suffix=suffix, dir=str(Path(out).resolve().parent))
    os.close(fd)
    try:
        fig.savefig(tmp)
        os.replace(tmp, out)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"{out}: cannot write: {exc.strerror}") from None


def cmd_plot(args) -> int:
    from ..report import figures

    if args.what == "sphere":
        from ..geometry.classifier import classify

        if not args.inputs:   # as classify: a forgotten argument gets no picture
            raise InputError("plot sphere: expected contact normals X,Y,Z; found none")
        normals = [_parse_vector(t) for t in args.inputs]
        fig = figures.sphere_figure(classify(normals), normals)
    elif args.what == "tree":
        kb = _kb(args)
        if (args.start is None) != (args.goal is None):
            raise InputError("plot tree: --from and --to go together")
        fig = figures.tree_figure(kb.tree, start=args.start, goal=args.goal)
    else:
        from ..facade import contacts, load_scene

        if len(args.inputs) != 1:
            raise InputError(f"plot scene: expected one scene file; found {len(args.inputs)}")
        kb = _kb(args)
        world = load_scene(args.inputs[0], kb=kb)
        report = contacts(world, kb=kb)
        fig = figures.scene_figure(world, report.manipulated, report)
    _save(fig, args.out)
    if args.out == "-":
        return EXIT_OK
    if args.json:
        print(json.dumps({"wrote": str(args.out)}))
    else:
        print(f"wrote {args.out}")
    return EXIT_OK


def tree_svg(kb, args) -> str:
    """The procedure tree (or the paths of --from/--to) as SVG text."""
    from ..report.figures import tree_figure

    fig = tree_figure(kb.tree, start=args.start, goal=args.goal, families=args.family)
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    return buf.getvalue()


def write_report(folder, steps, programs, kb, title, observed=None, numbers=None, failed=()) -> str:
    """Write ``folder/report.html`` whole; returns its path."""
    from ..files.outputs import write_output_set
    from ..report.html import report_html

    write_output_set(folder, {"report.html": report_html(steps, programs, kb, title, observed, numbers, failed)})
    return str(Path(folder) / "report.html")


def _named_demonstration(args, record) -> Path:
    """The demonstration a report recognises again: ``--demonstration``, else the
    one ``steps.json`` names if it lies in the current folder. A steps.json is
    a file that may come from anyone; what it names is not read elsewhere."""
    if args.demonstration:
        return Path(args.demonstration)
    demo = record.get("demonstration") if isinstance(record, dict) else None
    if not isinstance(demo, str) or not demo or "\0" in demo:
        raise InputError(f"{args.steps}: expected the steps.json of 'apo-kb run --out' (a 'demonstration' "
                         f"path); found {type(demo).__name__ if not isinstance(demo, str) else 'an empty path'}")
    path = Path(demo)
    # judged by its words: links the user made in their own folder are theirs to follow
    if path.is_absolute() and path.is_relative_to(Path.cwd()):
        path = path.relative_to(Path.cwd())
    if path.is_absolute() or os.path.normpath(path).split(os.sep)[0] == "..":
        raise InputError(f"{args.steps}: expected the demonstration it names inside the current folder; found "
                         f"{escaped(demo)} (give it with --demonstration PATH)")
    return path


def cmd_report(args) -> int:
    from ..facade import recognize_sequence
    from ..robot.program import step_program
    from ..files.reading import read_json_document

    record = read_json_document(args.steps, "steps.json file").data
    path = _named_demonstration(args, record)
    kb = _kb(args)
    steps = recognize_sequence(str(path), kb=kb)
    then = [st.get("manipulated") for st in record.get("steps", []) if isinstance(st, dict)] \
        if isinstance(record.get("steps"), list) else None
    now = [st.manipulated for st in steps]
    if then is not None and then != now:
        raise InputError(f"{args.steps}: expected the demonstration of the run, whose steps moved "
                         f"{escaped(', '.join(map(str, then)))}; found {path}, whose steps move {', '.join(now)}")
    out = write_report(args.out, steps, [step_program(s, kb) for s in steps], kb, str(path))
    if args.json:
        print(json.dumps({"wrote": out}))
    else:
        print(f"wrote {out}")
    return EXIT_OK
