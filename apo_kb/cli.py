"""``apo-kb``: query the knowledge base, classify contacts, validate YAML.

Exit status: 0 done, 2 bad input (arguments, knowledge, numbers), 3 an internal
error (a bug: please report it with the command line). No traceback is shown
unless ``--debug`` is given.
"""

from __future__ import annotations

import argparse
import json
import logging
import re
import sys

from . import __version__
from .errors import ApoError, ValidationFailed

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 2, 3

_EPILOG_EXIT = """exit status:
  0  done
  2  bad input: arguments, a knowledge file, a number (one message, no traceback)
  3  internal error (a bug; run again with --debug and report it)"""

_MAIN_HELP = """\
Assembly Plan from Observation: a knowledge base of assembly relations, task
models and motion macros, and the tools to query and check it.

examples:
  apo-kb demo                                   the built-in example
  apo-kb transitions                            the procedure tree
  apo-kb transitions --from 3d-s --to 3d-e      every path between two relations
  apo-kb models s-to-d-curved                   one task model with its slots
  apo-kb classify 1,0,0 -1,0,0 0,1,0 0,-1,0     the relation of contact normals
  apo-kb validate my_models/                    check your own YAML
  apo-kb init my_kb                             copy the shipped knowledge to edit
"""


def _parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("knowledge")
    g.add_argument("--kb", metavar="PATH", action="append", default=[],
                   help="a knowledge file or folder to add (repeatable; also APO_KB_PATH)")
    g.add_argument("--no-builtin", action="store_true",
                   help="do not load the shipped knowledge, only --kb and APO_KB_PATH")
    o = common.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print JSON instead of text")
    o.add_argument("-v", "--verbose", action="count", default=0,
                   help="log what happens (-v info, -vv debug) to stderr")
    o.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")

    p = argparse.ArgumentParser(
        prog="apo-kb", description=_MAIN_HELP, epilog=_EPILOG_EXIT,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"apo-kb {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def add(name, help_, description, epilog):
        return sub.add_parser(name, parents=[common], help=help_, description=description,
                              epilog=epilog + "\n\n" + _EPILOG_EXIT,
                              formatter_class=argparse.RawDescriptionHelpFormatter)

    t = add("transitions", "the procedure tree and the paths between relations",
            "Print the procedure tree built from the task models, or every path of\n"
            "task models between two relations.",
            "examples:\n"
            "  apo-kb transitions\n"
            "  apo-kb transitions --from 3d-s --to 3d-e\n"
            "  apo-kb transitions --from s --to h --family planar --json\n"
            "  apo-kb transitions --format dot | dot -Tsvg > tree.svg")
    t.add_argument("--from", dest="start", metavar="REL", help="start relation (3d-s or s)")
    t.add_argument("--to", dest="goal", metavar="REL", help="end relation")
    t.add_argument("--family", action="append", choices=["planar", "curved", "mechanical"],
                   help="use only models of this family (repeatable)")
    t.add_argument("--format", choices=["text", "dot", "json"], default=None,
                   help="output format (default text; --json is --format json)")
    t.set_defaults(func=cmd_transitions)

    m = add("models", "list the task models, or show one",
            "List the task models, or show one with its conditions, slots and formulas\n"
            "and the steps of its macro.",
            "examples:\n  apo-kb models\n  apo-kb models s-to-d-curved\n  apo-kb models --json")
    m.add_argument("model", nargs="?", metavar="ID", help="a task model id")
    m.set_defaults(func=cmd_models)

    c = add("classify", "the assembly relation of contact normals",
            "Classify contact normals (environment to manipulated object) into one of\n"
            "the ten assembly relations and print its admissible region.",
            "examples:\n"
            "  apo-kb classify 0,0,1                       3d-a: a block on a table\n"
            "  apo-kb classify 1,0,0 -1,0,0 0,0,1          3d-d: a block in a U-channel\n"
            "  apo-kb classify 1,0,0 -1,0,0 0,1,0 0,-1,0   3d-e: a peg through a hole\n"
            "  apo-kb classify --tolerance 3 0,0,1 0.05,0,1 --json")
    c.add_argument("normals", nargs="*", metavar="X,Y,Z", help="contact normals (none: 3d-s)")
    c.add_argument("--tolerance", type=float, default=None, metavar="DEG",
                   help="angular tolerance in degrees (default 1.5)")
    c.set_defaults(func=cmd_classify)

    v = add("validate", "check knowledge YAML files",
            "Check knowledge files against their schemas and against each other. With\n"
            "no PATH, checks the shipped knowledge (plus --kb and APO_KB_PATH); with\n"
            "PATHs, checks them together with the shipped knowledge unless --no-builtin.\n"
            "Every problem is printed as file:line:col: message.",
            "examples:\n"
            "  apo-kb validate\n"
            "  apo-kb validate my_models/\n"
            "  apo-kb validate --no-builtin my_knowledge/\n"
            "  apo-kb validate --list-checks")
    v.add_argument("paths", nargs="*", metavar="PATH", help="knowledge files or folders")
    v.add_argument("--list-checks", action="store_true", help="describe the cross-checks and exit")
    v.set_defaults(func=cmd_validate)

    ct = add("contacts", "the contacts of the manipulated object in a scene, and their relation",
             "Find the contact pairs between the manipulated object and the environment\n"
             "in a scene file, with their surface classes, mating pair and mechanical\n"
             "properties, and classify them into an assembly relation. With a second\n"
             "scene (--before), the manipulated object is the one that moved.",
             "examples:\n"
             "  apo-kb contacts scenes/curved/bar_across_cradles.yaml\n"
             "  apo-kb contacts scenes/relations/3d-e_peg_through_hole.yaml --json\n"
             "  apo-kb contacts after.yaml --before before.yaml")
    ct.add_argument("scene", metavar="SCENE", help="a scene file")
    ct.add_argument("--manipulated", metavar="ID", help="the manipulated object (default: the scene's)")
    ct.add_argument("--before", metavar="SCENE", help="the world before the step, to find the moved object")
    ct.set_defaults(func=cmd_contacts)

    sc = add("scene", "summarise a scene's objects and their global surfaces",
             "Load a scene file and list its objects: fixed or movable, pose, triangles,\n"
             "and every global surface with its class, equation and mechanical properties.",
             "examples:\n  apo-kb scene scenes/curved/bolt_in_threaded_hole.yaml\n"
             "  apo-kb scene scenes/relations/3d-a_block_on_table.yaml --json")
    sc.add_argument("scene", metavar="SCENE", help="a scene file")
    sc.set_defaults(func=cmd_scene)

    rc = add("recognize", "recognise one step from two world states: task models, slots, program",
             "Compare the world before and after a step: the object that moved, its\n"
             "relations, the task model(s) that achieve the step (a specialised model\n"
             "whose conditions hold, else a tree path chosen by the disassembly test),\n"
             "their instantiated slots and the robot program.",
             "examples:\n"
             "  apo-kb recognize scenes/papers/000_bar/s0_parts_waiting.yaml scenes/papers/000_bar/s1_bar_across_bodies.yaml\n"
             "  apo-kb recognize BEFORE AFTER --explain\n"
             "  apo-kb recognize BEFORE AFTER --json --program step.txt")
    rc.add_argument("before", metavar="BEFORE", help="scene file of the world before the step")
    rc.add_argument("after", metavar="AFTER", help="scene file of the world after the step")
    rc.add_argument("--manipulated", metavar="ID", help="the manipulated object (default: the one that moved)")
    rc.add_argument("--explain", action="store_true", help="print the chain of decisions that chose the models")
    rc.add_argument("--program", metavar="FILE", help="write the program (text; JSON if FILE ends in .json)")
    rc.set_defaults(func=cmd_recognize)

    rn = add("run", "recognise every step of a demonstration and print the whole program",
             "Recognise every step of a demonstration (a demonstration file or a folder of\n"
             "scene files) and print a table of the steps and the program of the whole\n"
             "assembly. With --out DIR, write program.txt, program.json and steps.json;\n"
             "nothing is written unless every step was recognised.",
             "examples:\n"
             "  apo-kb run scenes/papers/001_castle/demonstration.yaml\n"
             "  apo-kb run scenes/papers/000_bar --out out/")
    rn.add_argument("demonstration", metavar="DEMONSTRATION", help="a demonstration file or a folder of scenes")
    rn.add_argument("--out", metavar="DIR", help="write the program and a record of every step here")
    rn.add_argument("--explain", action="store_true", help="print the chain of decisions of every step")
    rn.set_defaults(func=cmd_run)

    i = add("init", "copy the shipped knowledge into a folder to edit",
            "Copy the shipped knowledge (task_models/ and surface_rules/) into DIR, to\n"
            "edit and then use with --no-builtin --kb DIR. Existing files are never\n"
            "overwritten.",
            "examples:\n  apo-kb init my_kb\n  apo-kb validate --no-builtin my_kb")
    i.add_argument("folder", metavar="DIR", help="where to copy the knowledge")
    i.set_defaults(func=cmd_init)

    d = add("demo", "the main job on the built-in demonstrations",
            "Show the procedure tree, then recognise the papers' demonstrations (the\n"
            "castle, the block and the stick of 001; the bar, a bolt and a head of 000):\n"
            "for each step the object that moved, its contacts, the task models chosen\n"
            "and why the others were not, and the robot program of the whole assembly.",
            "examples:\n  apo-kb demo\n  apo-kb demo --out out/\n  apo-kb demo --json")
    d.add_argument("--out", metavar="DIR", help="write each demonstration's programs (text, JSON) and steps")
    d.set_defaults(func=cmd_demo)
    return p


_VECTOR = re.compile(r"^[-+]?[\d.]")


def _protect_vectors(argv):
    """Move X,Y,Z arguments that start with '-' behind '--' so argparse takes them
    as values, not options (``apo-kb classify -1,0,0``)."""
    argv = list(argv)
    if "classify" not in argv or "--" in argv:
        return argv
    i = argv.index("classify")
    vectors = [a for a in argv[i + 1:] if a.startswith("-") and "," in a and _VECTOR.match(a[1:])]
    if not vectors:
        return argv
    rest = [a for a in argv[i + 1:] if a not in vectors]
    others = [a for a in rest if not ("," in a and _VECTOR.match(a.lstrip("-+")))]
    plain = [a for a in argv[i + 1:] if a not in others]
    return argv[:i + 1] + others + ["--"] + plain


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser()
    try:
        args = parser.parse_args(_protect_vectors(argv))
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    if not getattr(args, "command", None):
        parser.print_help()
        return EXIT_OK
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(name)s: %(message)s", stream=sys.stderr)
    try:
        return args.func(args)
    except ValidationFailed as exc:
        for p in exc.problems:
            print(f"apo-kb: {p}", file=sys.stderr)
        print(f"apo-kb: {len(exc.problems)} problem(s) in the knowledge base; "
              "run 'apo-kb validate' for the full list", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ApoError as exc:
        print(f"apo-kb: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # `apo-kb ... | head`
        return EXIT_OK
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # a bug: one line, unless --debug
        if args.debug:
            raise
        print(f"apo-kb: internal error: {type(exc).__name__}: {exc} "
              "(run again with --debug and report it)", file=sys.stderr)
        return EXIT_INTERNAL


def _kb(args):
    from .kb.loader import load_kb

    return load_kb(args.kb, builtin=not args.no_builtin)


def _emit(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2) + "\n")


# ------------------------------------------------------------------------ commands


def cmd_transitions(args) -> int:
    from .relations import check_relation_name

    fmt = "json" if args.json else (args.format or "text")
    if (args.start is None) != (args.goal is None):
        raise _usage("--from and --to go together")
    kb = _kb(args)
    tree = kb.tree
    if args.start is not None:
        start, goal = check_relation_name(args.start), check_relation_name(args.goal)
        paths = tree.paths(start, goal, families=args.family)
        if fmt == "json":
            _emit({"from": start, "to": goal, "paths": [[a.to_dict() for a in p] for p in paths]})
            return EXIT_OK
        if fmt == "dot":
            raise _usage("--format dot prints the whole tree; leave out --from and --to")
        if not paths:
            print(f"no path of task models from {start} to {goal}")
            return EXIT_OK
        print(f"{len(paths)} path(s) from {start} to {goal}:")
        for i, p in enumerate(paths, 1):
            steps = "  ->  ".join(f"{a.model} [{a.macro}]" for a in p)
            print(f"{i:3d}. {steps}")
        return EXIT_OK
    if fmt == "dot":
        sys.stdout.write(tree.render_dot(families=args.family))
        return EXIT_OK
    if fmt == "json":
        _emit({"relations": tree.relations(), "arcs": [a.to_dict() for a in tree.arcs]})
        return EXIT_OK
    if args.family:
        print(tree.render_text(families=args.family))
        return EXIT_OK
    print("procedure tree (planar task models, 001 Figure 8):")
    print(tree.render_text(families=["planar"]))
    special = [a for a in tree.arcs if a.family != "planar"]
    if special:
        print("\ncurved and mechanical task models (used instead of the planar route")
        print("when their invocation conditions hold):")
        for a in special:
            print(f"  {a.from_} -> {a.to}  {a.model} ({a.macro}) [{a.family}, priority {a.priority}]")
    return EXIT_OK


def cmd_models(args) -> int:
    kb = _kb(args)
    if args.model:
        m = kb.model(args.model)
        mac = kb.macro(m.macro) if m.macro in kb.macros else None
        if args.json:
            d = m.to_dict()
            d["macro_steps"] = mac.steps if mac else None
            _emit(d)
            return EXIT_OK
        print(f"{m.id}: {m.from_} -> {m.to}  ({m.family}, priority {m.priority})")
        if m.description:
            print(f"  {m.description}")
        print(f"  defined at {m.where}")
        print("  conditions:")
        print("    relation transition " + f"{m.from_} -> {m.to}")
        for c in m.conditions:
            extra = ", ".join(f"{k}={v}" for k, v in c.items() if k != "test")
            print(f"    {c['test']}" + (f" ({extra})" if extra else ""))
        print("  slots:")
        for s in m.slots:
            src = f"= {s.formula}" if s.formula is not None else f"observed: {s.observe}"
            print(f"    {s.symbol:<3} {s.name:<20} {s.type:<8} {src}")
            print(f"        {s.meaning}")
        print(f"  macro {m.macro}:")
        if mac:
            for step in mac.steps:
                argtext = ", ".join(f"{k}={v}" for k, v in step.items() if k != "command")
                print(f"    {step['command'].upper()}({argtext})")
        return EXIT_OK
    models = sorted(kb.models.values(), key=lambda m: (m.family != "global", m.family, m.from_, m.to, m.id))
    if args.json:
        _emit({"models": [m.to_dict() for m in models]})
        return EXIT_OK
    print(f"{'id':<18} {'transition':<14} {'family':<11} {'macro':<16} {'prio':>4}  conditions")
    for m in models:
        conds = ", ".join(c["test"] for c in m.conditions) or "-"
        print(f"{m.id:<18} {m.from_ + ' -> ' + m.to:<14} {m.family:<11} {m.macro:<16} "
              f"{m.priority:>4}  {conds}")
    return EXIT_OK


def _parse_vector(text: str):
    parts = text.split(",")
    if len(parts) != 3:
        raise _usage(f"expected a normal as X,Y,Z; found {text!r}")
    try:
        return [float(p) for p in parts]
    except ValueError:
        raise _usage(f"expected numbers in X,Y,Z; found {text!r}") from None


def cmd_classify(args) -> int:
    from .classifier import DEFAULT_TOLERANCE_DEG, classify
    from .relations import RELATIONS

    normals = [_parse_vector(t) for t in args.normals]
    tol = DEFAULT_TOLERANCE_DEG if args.tolerance is None else args.tolerance
    r = classify(normals, tolerance_deg=tol)
    if args.json:
        _emit(r.to_dict())
        return EXIT_OK
    print(_classification_text(r, RELATIONS[r.name].example))
    return EXIT_OK


def _classification_text(r, example: str) -> str:
    def vec(v):
        return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"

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


def cmd_validate(args) -> int:
    from .kb.checks import CHECKS
    from .kb.loader import validate

    if args.list_checks:
        for cid, fn in CHECKS.items():
            doc = " ".join((fn.__doc__ or "").split())
            print(f"{cid}\n    {doc}")
        return EXIT_OK
    problems = validate(list(args.kb) + list(args.paths), builtin=not args.no_builtin)
    if args.json:
        _emit({"ok": not problems, "problems": [
            {"file": p.file, "line": p.line, "column": p.column, "message": p.message}
            for p in problems]})
        return EXIT_BAD_INPUT if problems else EXIT_OK
    for p in problems:
        print(str(p), file=sys.stderr)
    if problems:
        print(f"{len(problems)} problem(s)", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .kb.loader import knowledge_files

    n = len(knowledge_files(list(args.kb) + list(args.paths), builtin=not args.no_builtin))
    print(f"ok: {n} knowledge file(s), no problems")
    return EXIT_OK


def cmd_contacts(args) -> int:
    from .contacts import contacts
    from .relations import RELATIONS
    from .scene import load_scene, manipulated_between

    kb = _kb(args)
    world = load_scene(args.scene, kb=kb)
    manipulated = args.manipulated
    if args.before and manipulated is None:
        manipulated = manipulated_between(load_scene(args.before, kb=kb), world)
    report = contacts(world, manipulated, kb=kb)
    if args.json:
        _emit(report.to_dict())
        return EXIT_OK
    r = report.relation
    print(f"{world.path}: manipulated {report.manipulated}; examined "
          f"{', '.join(report.examined) or 'nothing nearby'}")
    print(f"{len(report.contacts)} contact(s):")
    for c in report.contacts:
        ms, es = c.manipulated_surface, c.environment_surface
        name = lambda s: s.name or f"#{s.index}"  # noqa: E731
        n = c.normal
        line = (f"  {report.manipulated}:{name(ms)} ~ {c.environment}:{name(es)}  {c.kind} "
                f"{c.classes[0]}-{c.classes[1]}  normal ({n[0]:.3g}, {n[1]:.3g}, {n[2]:.3g})")
        if c.area:
            line += f"  area {c.area:.4g}"
        print(line)
        for side in ("manipulated", "environment"):
            for pid, params in c.properties[side].items():
                vals = ", ".join(f"{k}={v}" for k, v in params.items())
                print(f"      {side} {pid}: {vals}")
        for m in c.mates:
            print(f"      mate {m['id']}: {'yes' if m['ok'] else 'no, ' + m['why']}")
    print(_classification_text(r, RELATIONS[r.name].example))
    return EXIT_OK


def cmd_scene(args) -> int:
    from .scene import load_scene

    world = load_scene(args.scene, kb=_kb(args))
    if args.json:
        _emit({"path": world.path, "unit": world.unit, "description": world.description,
               "tolerances": {"distance": world.distance_tol, "angle_deg": world.angle_tol_deg,
                              "penetration": world.penetration_tol},
               "manipulated": world.manipulated,
               "objects": [{"id": o.id, "fixed": o.fixed, "role": o.role,
                            "object2world": o.object2world.round(9).tolist(),
                            "triangles": int(len(o.body.triangles)),
                            "surfaces": [s.to_dict() for s in o.body.surfaces],
                            "grasps": len(o.grasps)} for o in world.objects.values()]})
        return EXIT_OK
    print(f"{world.path}: {world.description}" if world.description else world.path)
    print(f"  unit {world.unit}; tolerances: distance {world.distance_tol:g}, angle "
          f"{world.angle_tol_deg:g} deg, penetration {world.penetration_tol:g}")
    for o in world.objects.values():
        pos = o.object2world[:3, 3]
        print(f"  {o.id}: {'fixed' if o.fixed else 'movable'} {o.role}, at "
              f"({pos[0]:g}, {pos[1]:g}, {pos[2]:g}), {len(o.body.triangles)} triangles, "
              f"{len(o.body.surfaces)} global surfaces, {len(o.grasps)} grasp(s)")
        for srf in o.body.surfaces:
            if srf.kind in ("plane", "facet") and not srf.name and not srf.properties:
                continue
            extra = "".join(f"  {pid}({', '.join(f'{k}={v}' for k, v in p.items())})"
                            for pid, p in srf.properties.items())
            r = f" r={srf.params['radius']:g}" if "radius" in srf.params else ""
            print(f"      {srf.name or '#' + str(srf.index)}: {srf.kind} {srf.curvature_class}{r}{extra}")
        planes = sum(1 for srf in o.body.surfaces if srf.kind in ("plane", "facet") and not srf.name)
        if planes:
            print(f"      ... and {planes} unnamed plane(s)")
    return EXIT_OK


def _atomic_write(path, text: str) -> None:
    import os
    from pathlib import Path

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise _usage(f"{path}: cannot write: {exc.strerror}") from None


def cmd_recognize(args) -> int:
    import numpy as np

    from .program import render_json, render_text, step_program
    from .recognize import recognize

    kb = _kb(args)
    step = recognize(args.before, args.after, kb=kb, manipulated=args.manipulated)
    commands = step_program(step, kb)
    title = f"{step.manipulated}: {step.start.relation.name} -> 3d-s -> {step.end.relation.name}"
    if args.program:
        text = (json.dumps({"steps": [{"title": title, "commands": render_json(commands)}]}, indent=2) + "\n"
                if args.program.endswith(".json") else render_text(commands, title))
        _atomic_write(args.program, text)
    if args.json:
        d = step.to_dict()
        d["program"] = render_json(commands)
        _emit(d)
        return EXIT_OK
    print(f"{step.manipulated}: {step.start.relation.name} on the part table -> {step.end.relation.name}; "
          f"task model(s): {' -> '.join(a.model.id for a in step.arcs)}")
    t = step.corrections["translation"]
    print(f"clean-up: moved the observed pose by ({_vec3(t)}), {step.corrections['size']:.3g} {step.after.unit}")
    for item in step.corrections["items"]:
        extra = f", axes {item['axis_angle_deg']:.3g} deg apart" if "axis_angle_deg" in item else ""
        print(f"  contact {item['contact']} ({item['kind']}): off by {item['offset']:.3g} {step.after.unit}{extra}")
    grasp = step.grasp
    print(f"grasp: {grasp.name or 'unnamed'} at ({_vec3(grasp.position)}) in the body frame; "
          + "; ".join(f"{n} {'blocked by ' + ', '.join(b) if b else 'free'}" for n, b in step.grasp_report))
    if args.explain:
        print("why:")
        for line in step.explain():
            print(f"  {line}")
    for a in step.arcs:
        print(f"slots of {a.model.id}:")
        for k, v in a.slots.items():
            print(f"  {k} = {_vec3(v) if np.ndim(v) else f'{v:.4g}'}")
    print(render_text(commands, title), end="")
    return EXIT_OK


def _vec3(v) -> str:
    import numpy as np

    return ", ".join(f"{x:.4g}" for x in np.asarray(v, float))


def _recognize_all(states, kb, progress: bool = False):
    """Recognise every step of a demonstration: (steps, programs)."""
    from .program import step_program
    from .recognize import recognize_sequence

    show = progress and sys.stderr.isatty() and len(states) > 4

    def bar(k, n):
        done = int(30 * (k - 1) / n)
        sys.stderr.write(f"\r[{'#' * done}{'.' * (30 - done)}] step {k}/{n}")
        sys.stderr.flush()

    steps = recognize_sequence(states, kb=kb, on_step=bar if show else None)
    if show:
        sys.stderr.write("\r" + " " * 60 + "\r")
    return steps, [step_program(s, kb) for s in steps]


def _program_text(steps, programs) -> str:
    from .program import render_text

    return "".join(render_text(p, f"step {k}: {s.manipulated} {s.start.relation.name} -> "
                                  f"{s.end.relation.name}")
                   for k, (s, p) in enumerate(zip(steps, programs), 1))


def _write_outputs(out, name, demonstration, steps, programs) -> list[str]:
    """Write NAMEprogram.txt, NAMEprogram.json and NAMEsteps.json, each whole."""
    from pathlib import Path

    from .program import render_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record = {"demonstration": str(demonstration), "steps": [s.to_dict() for s in steps]}
    prog = {"steps": [{"title": f"step {k}", "manipulated": s.manipulated, "commands": render_json(p)}
                      for k, (s, p) in enumerate(zip(steps, programs), 1)]}
    files = {f"{name}program.txt": _program_text(steps, programs),
             f"{name}program.json": json.dumps(prog, indent=2) + "\n",
             f"{name}steps.json": json.dumps(record, indent=2) + "\n"}
    for fname, text in files.items():
        _atomic_write(out / fname, text)
    return list(files)


def _steps_table(steps) -> str:
    lines = [f"{'step':>4}  {'object':<8} {'transition':<14} {'task models':<28} {'clean-up':>8}  grasp"]
    for k, s in enumerate(steps, 1):
        lines.append(f"{k:>4}  {s.manipulated:<8} {s.start.relation.name + ' -> ' + s.end.relation.name:<14} "
                     f"{' -> '.join(a.model.id for a in s.arcs):<28} {s.corrections['size']:>8.3g}  "
                     f"{s.grasp.name or '-'}")
    return "\n".join(lines)


def cmd_run(args) -> int:
    from .program import render_json
    from .scene import load_demonstration

    kb = _kb(args)
    states = load_demonstration(args.demonstration, kb=kb)
    steps, programs = _recognize_all(states, kb, progress=True)
    written = _write_outputs(args.out, "", args.demonstration, steps, programs) if args.out else []
    if args.json:
        _emit({"steps": [s.to_dict() for s in steps], "program": [render_json(p) for p in programs]})
        return EXIT_OK
    print(_steps_table(steps))
    if args.explain:
        for k, s in enumerate(steps, 1):
            print(f"step {k}:")
            for line in s.explain():
                print(f"  {line}")
    print()
    print(_program_text(steps, programs), end="")
    if written:
        print(f"wrote {', '.join(written)} to {args.out}")
    return EXIT_OK


def cmd_init(args) -> int:
    import shutil
    from pathlib import Path

    from .kb.loader import builtin_dirs

    target = Path(args.folder)
    plan = []
    for src in builtin_dirs():
        for f in sorted(src.glob("*.yaml")):
            dest = target / src.name / f.name
            if dest.exists():
                raise _usage(f"{dest}: expected a new file; found one already (nothing copied)")
            plan.append((f, dest))
    for f, dest in plan:
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, dest)
    print(f"copied {len(plan)} knowledge files to {target}/; edit them, then:\n"
          f"  apo-kb validate --no-builtin {target}\n"
          f"  apo-kb transitions --no-builtin --kb {target}")
    return EXIT_OK


#: The built-in demonstrations (in the shipped example scenes).
DEMONSTRATIONS = ("papers/001_castle/demonstration.yaml", "papers/000_assembly/demonstration.yaml",
                  "papers/000_bar/demonstration.yaml",
                  "curved/bolt_unthreaded.demonstration.yaml", "curved/nut_wrong_pitch.demonstration.yaml")


def cmd_demo(args) -> int:
    from .program import render_json
    from .scene import example_scenes_dir, load_demonstration

    kb = _kb(args)
    root = example_scenes_dir()
    runs = []
    for rel in DEMONSTRATIONS:
        states = load_demonstration(root / rel, kb=kb)
        steps, programs = _recognize_all(states, kb)
        runs.append((rel, steps, programs))
    # Everything is recognised before anything is written.
    written = []
    if args.out:
        for rel, steps, programs in runs:
            # papers/000_bar/demonstration.yaml -> 000_bar_; curved/x.demonstration.yaml -> x_
            parts = rel.split("/")
            name = (parts[-2] if parts[-1] == "demonstration.yaml" else parts[-1].split(".")[0]) + "_"
            written += _write_outputs(args.out, name, rel, steps, programs)
    if args.json:
        _emit({"demonstrations": [{"demonstration": rel, "steps": [s.to_dict() for s in steps],
                                   "program": [render_json(p) for p in programs]}
                                  for rel, steps, programs in runs]})
        return EXIT_OK
    tree = kb.tree
    print(f"apo-kb {__version__}: {len(kb.models)} task models, {len(kb.macros)} macros, "
          f"{len(kb.sources)} knowledge files\n")
    print("procedure tree (planar task models):")
    print(tree.render_text(families=["planar"]))
    for rel, steps, programs in runs:
        print(f"\n== {rel}")
        print(_steps_table(steps))
        for k, st in enumerate(steps, 1):
            end = st.end
            pairs = sorted({f"{c.classes[0]}-{c.classes[1]} with {c.environment}" for c in end.contacts})
            mates = sorted({f"{m['id']} {'mates' if m['ok'] else 'fails: ' + m['why']}"
                            for c in end.contacts for m in c.mates})
            print(f"step {k}: {st.after.description}")
            print(f"  contacts: {'; '.join(pairs) or 'none'}" + (f"; {'; '.join(mates)}" if mates else ""))
            chosen = {a.model.id for a in st.arcs}
            for v in st.verdicts:
                if v.model not in chosen and kb.model(v.model).conditions:
                    failed = [r for r in v.reasons if ": fails" in r]
                    print(f"  not {v.model}: {failed[0] if failed else 'less specific'}")
            print(f"  task model(s): {' -> '.join(a.model.id + ' [' + a.model.macro + ']' for a in st.arcs)}")
        print()
        print(_program_text(steps, programs), end="")
    if written:
        print(f"\nwrote {', '.join(written)} to {args.out}")
    return EXIT_OK


class _UsageError(ApoError):
    pass


def _usage(message: str) -> ApoError:
    return _UsageError(message)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
