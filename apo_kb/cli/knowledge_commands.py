"""Commands that query and check the knowledge: transitions, models, classify, validate, init."""

from __future__ import annotations

import json
import re
import shutil
import sys
from pathlib import Path

from ..errors import InputError
from .parser import EXIT_BAD_INPUT, EXIT_OK

# The layers below are imported inside each command: a query of the knowledge
# must not pay for numpy, sympy or manifold3d.

from .output import _classification_text, _emit, _kb, _parse_vector, one_line


def cmd_transitions(args) -> int:
    from ..geometry.relations import check_relation_name

    fmt = "json" if args.json else (args.format or "text")
    if args.goal is not None and args.start is None:
        raise InputError("--to needs --from (--from alone lists what is reachable)")
    kb = _kb(args)
    if args.derive:
        return _derived_tree(kb, fmt, args)
    tree = kb.tree
    if fmt == "svg":
        from .picture_commands import tree_svg

        sys.stdout.write(tree_svg(kb, args))
        return EXIT_OK
    if args.start is not None and args.goal is None:
        start = check_relation_name(args.start)
        reach = tree.reachable(start, families=args.family)
        if fmt == "json":
            _emit({"from": start, "reachable": [{"to": r, "paths": len(tree.paths(start, r, families=args.family))}
                                                for r in reach]})
            return EXIT_OK
        if fmt == "dot":
            raise InputError("--format dot prints the whole tree; leave out --from")
        if not reach:
            print(f"nothing is reachable from {start}")
            return EXIT_OK
        print(f"reachable from {start} ({len(reach)} relation(s)):")
        for r in reach:
            n = len(tree.paths(start, r, families=args.family))
            print(f"  {r}  {n} path(s): apo-kb transitions --from {start} --to {r}")
        return EXIT_OK
    if args.start is not None:
        start, goal = check_relation_name(args.start), check_relation_name(args.goal)
        paths = tree.paths(start, goal, families=args.family)
        if fmt == "json":
            _emit({"from": start, "to": goal, "paths": [[a.to_dict() for a in p] for p in paths]})
            return EXIT_OK
        if fmt == "dot":
            raise InputError("--format dot prints the whole tree; leave out --from and --to")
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
        print("    relation transition " + f"{m.from_} -> {m.to}"
              + (" (turned in place about the axis its contacts leave free)" if m.family == "revolute" else ""))
        for c in m.conditions:
            extra = ", ".join(f"{k}={v}" for k, v in c.items() if k not in ("test", "contact"))
            print(f"    {c['test']}" + (f" ({extra})" if extra else "")
                  + (f" on contact {c['contact']}" if "contact" in c else ""))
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
    w = max([18] + [len(m.id) for m in models])
    print(f"{'id':<{w}} {'transition':<14} {'family':<11} {'macro':<16} {'prio':>4}  conditions")
    for m in models:
        conds = ", ".join(c["test"] for c in m.conditions) or "-"
        print(f"{m.id:<{w}} {m.from_ + ' -> ' + m.to:<14} {m.family:<11} {m.macro:<16} "
              f"{m.priority:>4}  {conds}")
    return EXIT_OK


def _derived_tree(kb, fmt, args) -> int:
    """``transitions --derive``: the criteria's tree, and where the planar models differ."""
    from ..knowledge.criteria import derived_arcs, tree_differences

    if fmt not in ("text", "json") or args.start or args.goal or args.family:
        raise InputError("--derive takes no --from, --to, --family or --format dot/svg; it prints the derived "
                         "tree as text or --json")
    arcs, diffs = derived_arcs(), tree_differences(kb.models.values())
    if fmt == "json":
        _emit({"equal": not diffs, "differences": [d.to_dict() for d in diffs],
               "arcs": [a.to_dict() for a in arcs]})
        return EXIT_OK
    print(f"procedure tree from 001's disassembly criteria ({len(arcs)} arcs):")
    for a in arcs:
        print(f"  {a.from_} -> {a.to}  {a.why}")
    planar = sum(m.family == "planar" for m in kb.models.values())
    if not diffs:
        print(f"equal to the tree of the loaded knowledge ({planar} planar task models)")
        return EXIT_OK
    print(f"the loaded knowledge's planar tree differs in {len(diffs)} arc(s):")
    for d in diffs:
        print(f"  {d.kind} {d.from_} -> {d.to}: {d.why}" + (f" ({d.where})" if d.where else ""))
    return EXIT_OK


def cmd_classify(args) -> int:
    from ..geometry.classifier import classify
    from ..geometry.relations import RELATIONS
    from ..tolerances import DEFAULT_ANGLE_DEG

    if not args.normals and not args.no_contact:  # a forgotten argument must not get an answer
        raise InputError("classify: expected contact normals X,Y,Z; found none (no contact at all, 3d-s, "
                         "is 'apo-kb classify --no-contact')")
    if args.normals and args.no_contact:
        raise InputError(f"classify: expected normals or --no-contact; found both ({len(args.normals)} normal(s))")
    normals = [_parse_vector(t) for t in args.normals]
    tol = DEFAULT_ANGLE_DEG if args.tolerance is None else args.tolerance
    r = classify(normals, tolerance_deg=tol)
    if args.json:
        _emit(r.to_dict())
        return EXIT_OK
    print(_classification_text(r, RELATIONS[r.name].example))
    return EXIT_OK


def cmd_validate(args) -> int:
    from ..facade import validate
    from ..knowledge.advice import WARNINGS
    from ..knowledge.checks import CHECKS

    if args.list_checks:
        for cid, fn in [*CHECKS.items(), *((f"{k} (warning)", f) for k, f in WARNINGS.items())]:
            doc = " ".join((fn.__doc__ or "").split())
            print(f"{cid}\n    {doc}")
        return EXIT_OK
    scenes, knowledge = _split_scenes(args.paths)
    sources = list(args.kb) + knowledge
    problems = validate(sources, builtin=not args.no_builtin) if knowledge or not scenes else []
    if scenes and not problems:
        problems = _validate_scenes(scenes, _kb(args))
    warnings = [] if problems or not (knowledge or not scenes) else _knowledge_warnings(sources, args)
    if args.json:
        _emit({"ok": not problems, "problems": [
            {"file": p.file, "line": p.line, "column": p.column, "message": p.message}
            for p in problems], "warnings": [
            {"file": w.file, "line": w.line, "column": w.column, "check": w.check, "message": w.message}
            for w in warnings]})
        return EXIT_BAD_INPUT if problems else EXIT_OK
    # The problems are the command's output; stderr gets the one-line verdict.
    for p in problems:
        print(one_line(str(p)))
    for w in warnings:
        print(one_line(str(w)))
    if problems:
        print(f"{len(problems)} problem(s)", file=sys.stderr)
        return EXIT_BAD_INPUT
    from ..files.knowledge_files import knowledge_files

    if scenes:
        print(f"ok: {len(scenes)} scene or demonstration file(s), no problems")
        if not knowledge:
            return EXIT_OK
    n = len(knowledge_files(sources, builtin=not args.no_builtin))
    print(f"ok: {n} knowledge file(s), no problems" + (f", {len(warnings)} warning(s)" if warnings else ""))
    return EXIT_OK


def _knowledge_warnings(sources, args) -> list:
    """What a valid knowledge base holds that a user may mean but should know."""
    from ..facade import load_kb
    from ..knowledge.advice import warnings_of

    return warnings_of(load_kb(sources, builtin=not args.no_builtin))


def _split_scenes(paths):
    """The paths that are scene or demonstration files, as (path, kind), and the
    others (knowledge). A file's kind is peeked at from its first lines; the
    check proper reads it again."""
    scenes, knowledge = [], []
    for p in paths:
        kind = None
        if Path(p).suffix in (".yaml", ".yml") and Path(p).is_file():
            try:
                head = Path(p).read_text("utf-8", errors="replace")[:4096]
                kind = next((ln.split(":", 1)[1].strip() for ln in head.splitlines() if ln.startswith("kind:")), None)
            except OSError:
                kind = None
        if kind in ("scene", "demonstration"):
            scenes.append((p, kind))
        else:
            knowledge.append(p)
    return scenes, knowledge


def _validate_scenes(paths, kb) -> list:
    """Every scene or demonstration file loaded as the other commands would: the
    first problem of each, or every property name the knowledge lacks."""
    from ..errors import ApoError
    from ..facade import load_demonstration, load_scene

    from ..files.reading import read_document
    from ..world.scene_build import unknown_properties

    problems = []
    for p, kind in paths:
        try:
            # names the knowledge lacks, all of them: a user's own properties
            # without their --kb are several at once
            missing = [] if kind == "demonstration" else unknown_properties(read_document(p, cls=InputError), kb)
            problems.extend(missing)
            if not missing:
                (load_demonstration if kind == "demonstration" else load_scene)(p, kb=kb)
        except ApoError as exc:
            problems.append(exc)
    return problems


def cmd_init(args) -> int:
    from ..files.knowledge_files import builtin_dirs

    target = Path(args.folder)
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: expected a folder to copy the knowledge into; found a file")
    plan = []
    for src in builtin_dirs():
        for f in sorted(src.glob("*.yaml")):
            dest = target / src.name / f.name
            if dest.exists() or dest.is_symlink():
                raise InputError(f"{dest}: expected a new file; found one already (nothing copied)")
            plan.append((f, dest))
    done = []
    try:
        for f, dest in plan:
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(f, dest)
            done.append(dest)
    except OSError as exc:
        for d in done:  # nothing half-copied is left behind
            d.unlink(missing_ok=True)
        raise InputError(f"{target}: cannot copy the knowledge there: {exc.strerror or type(exc).__name__}") from None
    if args.json:
        _emit({"folder": str(target), "copied": [str(d) for _, d in plan]})
        return EXIT_OK
    print(f"copied {len(plan)} knowledge files to {target}/; edit them, then:\n"
          f"  apo-kb validate --no-builtin {target}\n"
          f"  apo-kb transitions --no-builtin --kb {target}")
    return EXIT_OK


def cmd_propose(args) -> int:
    from ..facade import propose
    from ..files.outputs import check_output

    kb = _kb(args)
    check_output(args.out, "folder", option="--out")
    if args.model_id is not None and not re.fullmatch(r"[a-z][a-z0-9]*(-[a-z0-9]+)*", args.model_id):
        raise InputError(f"--id: expected lower-case words joined by hyphens (s-to-i-snap); found "
                         f"{args.model_id!r}")
    if args.model_id in kb.models:
        raise InputError(f"--id: expected a new model id; {args.model_id!r} is defined at "
                         f"{kb.models[args.model_id].where}")
    p = propose(args.before, args.after, out=args.out, kb=kb, manipulated=args.manipulated, model_id=args.model_id)
    files = [str(Path(args.out) / "task_models" / name) for name in (f"{p.id}.yaml", f"{p.id}.macro.yaml")]
    if args.json:
        _emit({"model": p.id, "relation": p.relation, "manipulated": p.manipulated, "files": files,
               "task_model": p.model, "macro": p.macro})
        return EXIT_OK
    print(f"proposed task model {p.id}:")
    for line in p.notes:
        print(f"  {line}")
    print(f"wrote {files[0]} and {files[1]}; check it and recognise the step with it:")
    print(f"  apo-kb validate {args.out}")
    print(f"  apo-kb recognize --kb {args.out} {args.before} {args.after}")
    return EXIT_OK
