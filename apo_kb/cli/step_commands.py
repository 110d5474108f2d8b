"""Commands that load worlds and recognise steps: contacts, scene, recognize, run, demo."""

from __future__ import annotations

import json
import sys

from .. import __version__
from ..errors import InputError
from .parser import EXIT_BAD_INPUT, EXIT_NOT_RECOGNISED, EXIT_OK

# The layers below are imported inside each command: a query of the knowledge
# must not pay for numpy, sympy or manifold3d.

from .output import (_classification_text, _emit, _kb, _num, _output_files, _program_text, _steps_table, _vec3,
                     one_line, terminal_write)


def cmd_contacts(args) -> int:
    from ..facade import contacts, load_scene
    from ..geometry.relations import RELATIONS
    from ..world.contact_points import rotational_freedom
    from ..world.scene import manipulated_between

    kb = _kb(args)
    world = load_scene(args.scene, kb=kb)
    manipulated = args.manipulated
    if args.before and manipulated is None:
        manipulated = manipulated_between(load_scene(args.before, kb=kb), world)
    report = contacts(world, manipulated, kb=kb)
    freedom, rotational = rotational_freedom(report, kb)
    if args.json:
        d = report.to_dict()
        d["rotational"] = {"relation": rotational.id if rotational else None, **freedom.to_dict()}
        _emit(d)
        return EXIT_OK
    r = report.relation
    print(f"{world.path}: manipulated {report.manipulated}; examined "
          f"{', '.join(report.examined) or 'nothing nearby'}")
    print(f"{len(report.contacts)} contact(s):")
    for c in report.contacts:
        ms, es = c.manipulated_surface, c.environment_surface
        name = lambda s: s.name or f"#{s.index}"  # noqa: E731
        n = c.mean_normal
        normal = "normals all around an axis" if n is None else f"normal ({_vec3(n)})"
        line = (f"  {report.manipulated}:{name(ms)} ~ {c.environment}:{name(es)}  {c.kind} "
                f"{c.pair}  {normal}")
        if c.area:
            line += f"  area {_num(c.area)} {world.unit}^2"
        print(line)
        for side in ("manipulated", "environment"):
            for pid, params in c.properties[side].items():
                vals = ", ".join(f"{k}={v}" for k, v in params.items())
                print(f"      {side} {pid}: {vals}")
        for m in c.mates:
            print(f"      mate {m.mate}: {'yes' if m.holds else 'no, ' + m.why}")
    print(_classification_text(r, RELATIONS[r.name].example))
    print(_rotational_text(freedom, rotational, world.unit))
    return EXIT_OK


def _rotational_text(f, relation, unit) -> str:
    """The rotational relation and its twists, for ``contacts``."""
    head = f"rotational: {relation.id}: {relation.description}" if relation else "rotational: (no relation named)"
    return head + "\n  " + f.summary(unit)


def cmd_scene(args) -> int:
    from ..facade import load_scene
    from ..geometry.vectors import json_rounded

    world = load_scene(args.scene, kb=_kb(args))
    if args.json:
        _emit({"path": world.path, "unit": world.unit, "description": world.description,
               "tolerances": {"distance": world.tolerances.distance, "angle_deg": world.tolerances.angle_deg,
                              "penetration": world.tolerances.penetration},
               "manipulated": world.manipulated,
               "objects": [{"id": o.id, "fixed": o.fixed, "role": o.role,
                            "object2world": json_rounded(o.object2world),
                            "triangles": int(len(o.body.triangles)),
                            "surfaces": [s.to_dict() for s in o.body.surfaces],
                            "grasps": len(o.grasps)} for o in world.objects.values()]})
        return EXIT_OK
    print(f"{world.path}: {world.description}" if world.description else world.path)
    tol = world.tolerances
    print(f"  unit {world.unit}; tolerances: distance {tol.distance:g}, angle "
          f"{tol.angle_deg:g} deg, penetration {tol.penetration:g}")
    for o in world.objects.values():
        pos = o.object2world[:3, 3]
        print(f"  {o.id}: {'fixed' if o.fixed else 'movable'} {o.role}, at "
              f"({_num(pos[0], 'g')}, {_num(pos[1], 'g')}, {_num(pos[2], 'g')}), {len(o.body.triangles)} triangles, "
              f"{len(o.body.surfaces)} global surfaces, {len(o.grasps)} grasp(s)")
        for srf in o.body.surfaces:
            if srf.kind in ("plane", "facet") and not srf.name and not srf.properties:
                continue
            extra = "".join(f"  {pid}({', '.join(f'{k}={v}' for k, v in p.items())})"
                            for pid, p in srf.properties.items())
            r = f" r={srf.params['radius']:g} {world.unit}" if "radius" in srf.params else ""
            print(f"      {srf.name or '#' + str(srf.index)}: {srf.kind} {srf.curvature_class}{r}{extra}")
        planes = sum(1 for srf in o.body.surfaces if srf.kind in ("plane", "facet") and not srf.name)
        if planes:
            print(f"      ... and {planes} unnamed plane(s)")
    return EXIT_OK


def cmd_recognize(args) -> int:
    import numpy as np

    from ..facade import recognize
    from ..robot.program import step_program
    from ..robot.renderers import program_json, commands_json, render_text

    kb = _kb(args)
    step = recognize(args.before, args.after, kb=kb, manipulated=args.manipulated)
    commands = step_program(step, kb)
    title = step.title
    if args.program:
        text = (json.dumps(program_json([step], [commands], kb.gripper(), step.after.unit), indent=2) + "\n"
                if args.program.endswith(".json") else render_text(commands, kb, title))
        from ..files.outputs import write_file

        if args.program == "-":  # the program alone on stdout
            sys.stdout.write(text)
            return EXIT_OK
        write_file(args.program, text)
    if args.json:
        d = step.to_dict()
        d["program"] = commands_json(commands)
        _emit(d)
        return EXIT_OK
    print(f"{step.title}; task model(s): {' -> '.join(a.model.id for a in step.arcs)}")
    fix = step.cleanup
    print(f"clean-up: turned the observed pose by {_num(fix.angle_deg, '.3g')} deg, then moved it by "
          f"({_vec3(fix.translation)}), {_num(fix.size, '.3g')} {step.after.unit}; left as observed: {fix.left_free}")
    for item in fix.items:
        extra = f", axes {_num(item.axis_angle_deg, '.3g')} deg apart" if item.axis_angle_deg is not None else ""
        print(f"  contact {item.contact} ({item.kind}): off by {_num(item.offset, '.3g')} {step.after.unit}{extra}")
    grasp = step.grasp
    chosen = grasp.name or "unnamed"
    print(f"grasp: {chosen} at ({_vec3(grasp.position)}) in the body frame; tried: "
          + "; ".join(f"{v.name} " + ("the arm cannot do it" if v.arm else
                                      "cuts into the part" if v.cuts_part else
                                      "misses the part (" + " and ".join(v.missed) + " finger)" if v.missed else
                                      "blocked by " + ", ".join(v.blocked) if v.blocked else
                                      "free, within 1 mm of " + ", ".join(v.near) if v.near else "free")
                      + (" [chosen]" if v.name == chosen else "")
                      for v in step.grasp_report))
    if args.explain:
        print("why:")
        for line in step.explain():
            print(f"  {line}")
    for a in step.arcs:
        print(f"slots of {a.model.id}:")
        for k, v in a.slots.items():
            u = _slot_unit(a.model.slot(k), step.after.unit)
            print(f"  {k} = {_vec3(v) if np.ndim(v) else _num(v)}{' ' + u if u else ''}")
    print(render_text(commands, kb, title), end="")
    return EXIT_OK


#: Words of a slot's name that make it a length, or an angle.
_LENGTH_WORDS = ("position", "distance", "height", "depth", "pitch", "engagement", "clearance", "start")


def _slot_unit(slot, unit: str) -> str:
    """The unit to print a slot's value with: the scene's length unit, degrees, or none (directions, counts)."""
    name = slot.name
    if slot.type == "rotation" or "orientation" in name:
        return "deg (roll, pitch, yaw)"
    if "direction" in name or "axis" in name or name in ("up", "turns", "handedness"):
        return ""
    if "force" in name:
        return "N"
    return unit if any(w in name for w in _LENGTH_WORDS) else ""


def _recognize_all(states, kb, progress: bool = False):
    """Recognise every step of a demonstration: (steps, programs)."""
    from ..facade import recognize_sequence
    from ..robot.program import step_program

    show = progress and sys.stderr.isatty() and len(states) > 4

    def bar(k, n):
        done = int(30 * (k - 1) / n)
        terminal_write(f"\r[{'#' * done}{'.' * (30 - done)}] step {k}/{n}")
        sys.stderr.flush()

    steps = recognize_sequence(states, kb=kb, on_step=bar if show else None)
    if show:
        terminal_write("\r" + " " * 60 + "\r")
    return steps, [step_program(s, kb) for s in steps]


def _states(args, kb):
    """The demonstration's world states, each observed step's note and the
    steps the observer marked (:func:`_doubtful`); a
    recording is observed first: the world states from its frames."""
    from ..facade import load_demonstration
    from ..files.recording_files import is_recording

    if not is_recording(args.demonstration):
        return load_demonstration(args.demonstration, kb=kb), {}, {}
    from ..facade import observe
    from .observe_commands import observed_note, progress

    states, observed_steps = observe(args.demonstration, kb=kb, on_progress=progress)
    return (states, {s.index: observed_note(s) for s in observed_steps},
            _doubtful(observed_steps, args.keep_going))


def _doubtful(observed_steps, keep_going: bool) -> dict:
    """{number: (object, why)} of the observed steps the observer marked (a
    pose the cameras contradict or leave uncertain where the contacts do
    not fix it, a state not recognised); without ``keep_going`` the first
    stops the run (exit 4)."""
    from ..errors import RecognitionError

    doubtful = {s.index: (s.manipulated, s.problem) for s in observed_steps if s.problem}
    if doubtful and not keep_going:
        k, (mid, why) = next(iter(doubtful.items()))
        raise RecognitionError(f"step {k} ({mid}): {why} (--keep-going writes the other steps' programs)")
    return doubtful


def _left_out(steps, programs, numbers, failed, doubtful):
    """The recognised steps without the ``doubtful`` ones, which join ``failed``;
    a doubtful step that failed too is said with the observer's reason (its
    object not seen where it arrived comes before its state not recognised)."""
    keep = [i for i, k in enumerate(numbers) if k not in doubtful]
    failed = [(k, mid, doubtful[k][1] if k in doubtful else why) for k, mid, why in failed]
    failed = sorted(failed + [(k, mid, why) for k, (mid, why) in doubtful.items() if k in numbers])
    return [steps[i] for i in keep], [programs[i] for i in keep], [numbers[i] for i in keep], failed


def _recognize_each(states, kb):
    """Every step recognised on its own, from the observed state before it:
    (steps, programs, numbers, failed), ``failed`` the (number, object, reason)
    of each step that is not recognised or planned."""
    from ..errors import RecognitionError
    from ..facade import recognize
    from ..robot.program import step_program

    steps, programs, numbers, failed = [], [], [], []
    for k, (before, after) in enumerate(zip(states, states[1:]), 1):
        try:
            step = recognize(before, after, kb=kb, manipulated=after.manipulated)
            programs.append(step_program(step, kb))
        except RecognitionError as exc:   # not recognised or planned; bad input still stops the run
            failed.append((k, after.manipulated, exc.message))
            continue
        steps.append(step)
        numbers.append(k)
    return steps, programs, numbers, failed


def _arm_checked(steps, programs, numbers, failed, kb, args):
    """The steps the cell's arm can do, their programs and numbers, and the arm
    check's joints; with --keep-going the others join ``failed``, else the
    first stops the run (exit 4)."""
    from ..facade import check_arm, load_cell

    before = len(failed)
    steps, programs, arm = check_arm(steps, programs, load_cell(args.cell), kb, numbers=numbers,
                                     failed=failed if args.keep_going else None)
    left_out = {k for k, _, _ in failed[before:]}
    failed.sort(key=lambda f: f[0])
    return steps, programs, [k for k in numbers if k not in left_out], arm


def _check_export(args) -> None:
    """What an export needs, before anything is recognised."""
    from ..errors import InputError
    from ..robot.exporters import EXPORTERS

    if not args.export:
        if args.gripper_driver:
            raise InputError("expected --gripper-driver with --export urscript; found no --export")
        return
    many = EXPORTERS[args.export].files
    if many and not args.out:
        raise InputError(f"expected --out DIR with --export {args.export}: it writes {', '.join(many)}")
    if args.gripper_driver and "gripper_driver" not in EXPORTERS[args.export].options:
        raise InputError(f"expected --gripper-driver only with --export urscript; found it with --export "
                         f"{args.export}")
    if args.export == "ros2" and args.no_arm_check:
        raise InputError("expected the arm check for --export ros2 (its trajectories are the arm's "
                         "joints); found --no-arm-check")


def cmd_run(args) -> int:
    _check_export(args)
    kb = _kb(args)
    states, observed, doubtful = _states(args, kb)
    if args.keep_going:
        steps, programs, numbers, failed = _recognize_each(states, kb)
        steps, programs, numbers, failed = _left_out(steps, programs, numbers, failed, doubtful)
    else:
        steps, programs = _recognize_all(states, kb, progress=True)
        numbers, failed = list(range(1, len(steps) + 1)), []
    arm = None
    if not args.no_arm_check:
        steps, programs, numbers, arm = _arm_checked(steps, programs, numbers, failed, kb, args)
    written = []
    files = _output_files("", args.demonstration, steps, programs, kb, numbers, failed, arm)
    if args.export:
        from ..robot.exporters import export_files

        options = {"gripper_driver": args.gripper_driver} if args.gripper_driver else {}
        exported = export_files(args.export, json.loads(files["program.json"]), **options)
        if not args.out:
            sys.stdout.write(next(iter(exported.values())))
            return EXIT_OK
        files.update(exported)
    if args.out:
        from ..files.outputs import write_output_set

        written = write_output_set(args.out, files)
    if args.report:
        from .picture_commands import write_report

        written.append(write_report(args.report, steps, programs, kb, str(args.demonstration), observed, numbers,
                                    failed))
    status = EXIT_NOT_RECOGNISED if failed else EXIT_OK
    if failed:
        say_failed = "; ".join(f"step {k} ({mid}): {one_line(why)}" for k, mid, why in failed)
    if args.json:
        _emit({"steps": [dict(s.to_dict(), step=k) for k, s in zip(numbers, steps)],
               # the commands of program.json, made once (a screwing step's thousands of poses)
               "program": [s["commands"] for s in json.loads(files["program.json"])["steps"]],
               "not_recognised": [{"step": k, "manipulated": mid, "reason": why} for k, mid, why in failed],
               **({"observed": [{"step": k, "note": n} for k, n in observed.items()]} if observed else {})})
        if failed:
            print(f"apo-kb: {len(failed)} step(s) not recognised: {say_failed}", file=sys.stderr)
        return status
    print(_steps_table(steps, numbers, failed))
    for k, note in observed.items():
        if "least turn (" in note:   # the frames could not tell: the turn is a guess
            print(f"  step {k}: {note}")
    if args.explain:
        for k, s in enumerate(steps, 1):
            print(f"step {k}:")
            for line in s.explain():
                print(f"  {line}")
    print()
    print(_program_text(steps, programs, kb, numbers, failed), end="")
    if written:
        print(f"wrote {', '.join(written)}" + (f" to {args.out}" if args.out else ""))
    if failed:
        print(f"apo-kb: {len(failed)} step(s) not recognised: {say_failed}", file=sys.stderr)
    return status


#: The built-in demonstrations (in the shipped example scenes).
DEMONSTRATIONS = ("papers/001_castle/demonstration.yaml", "papers/000_assembly/demonstration.yaml",
                  "papers/000_bar/demonstration.yaml",
                  "curved/bolt_unthreaded.demonstration.yaml", "curved/nut_wrong_pitch.demonstration.yaml")


def cmd_demo(args) -> int:
    from ..facade import load_demonstration
    from ..files.scene_files import example_scenes_dir
    from ..robot.renderers import commands_json

    kb = _kb(args)
    root = example_scenes_dir()
    runs = []
    for rel in DEMONSTRATIONS:
        states = load_demonstration(root / rel, kb=kb)
        steps, programs = _recognize_all(states, kb, progress=True)
        runs.append((rel, steps, programs))
    simulated = _simulate_all(root, runs, kb) if args.simulate else {}
    observed = {}
    if args.observe:
        from .observe_commands import observe_all
        observed = observe_all(root, DEMONSTRATIONS, kb)
    # Everything is recognised before anything is written.
    written = []
    if args.out:
        from ..files.outputs import write_output_set

        files = {}
        for rel, steps, programs in runs:
            # papers/000_bar/demonstration.yaml -> 000_bar_; curved/x.demonstration.yaml -> x_
            parts = rel.split("/")
            name = (parts[-2] if parts[-1] == "demonstration.yaml" else parts[-1].split(".")[0]) + "_"
            files.update(_output_files(name, rel, steps, programs, kb))
        written = write_output_set(args.out, files)
    if args.json:
        _emit({"demonstrations": [{"demonstration": rel, "steps": [s.to_dict() for s in steps],
                                   "program": [commands_json(p) for p in programs]}
                                  | ({"simulation": [r.to_dict() for r in simulated[rel]]} if simulated else {})
                                  | ({"observation": vars(observed[rel])} if observed else {})
                                  for rel, steps, programs in runs]})
        return _status(simulated, observed)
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
            pairs = sorted({f"{c.pair} with {c.environment}" for c in end.contacts})
            mates = sorted({f"{m.mate} {'mates' if m.holds else 'fails: ' + m.why}"
                            for c in end.contacts for m in c.mates})
            print(f"step {k}: {st.after.description}")
            print(f"  contacts: {'; '.join(pairs) or 'none'}" + (f"; {'; '.join(mates)}" if mates else ""))
            chosen = set(st.models)
            for model in dict.fromkeys(v.model for v in st.verdicts):
                if model in chosen or not kb.model(model).conditions:
                    continue
                failed = [v for v in st.verdicts if v.model == model and not v.holds]
                print(f"  not {model}: " + (f"{failed[0].condition}: fails ({failed[0].why})"
                                             if failed else "less specific"))
            print(f"  task model(s): {' -> '.join(a.model.id + ' [' + a.model.macro + ']' for a in st.arcs)}")
        print()
        print(_program_text(steps, programs, kb), end="")
    _print_simulated(simulated)
    if observed:
        from .observe_commands import observed_summary
        print("\n== the demonstrations recorded (3 cameras, 1 mm depth noise) and observed from their frames")
        print(observed_summary(observed))
    if written:
        print(f"\nwrote {', '.join(written)} to {args.out}")
    return _status(simulated, observed)


def _simulate_all(root, runs, kb) -> dict:
    """Each demonstration of ``runs`` executed in pybullet: {name: [SimulatedStep]}."""
    from ..facade import simulate
    from .simulate_command import _progress

    return {rel: simulate(root / rel, kb=kb, on_step=_progress) for rel, _, _ in runs}


def _print_simulated(simulated) -> None:
    from .simulate_command import _table

    for rel, results in simulated.items():
        print(f"\n== {rel}, executed in pybullet")
        print(_table(results))


def _status(simulated, observed) -> int:
    """0, or 4 when a simulated step did not succeed or an observation's program
    differs from the true one."""
    from .parser import EXIT_NOT_RECOGNISED
    ok = all(r.success for results in simulated.values() for r in results)
    ok = ok and all(e.all_equal for e in observed.values())
    return EXIT_OK if ok else EXIT_NOT_RECOGNISED
