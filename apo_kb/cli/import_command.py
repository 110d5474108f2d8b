"""``apo-kb import``: a scene from an assembly STEP file."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .output import _emit
from .parser import EXIT_OK

# The layers below are imported inside the command: a query of the knowledge
# must not pay for numpy or OpenCASCADE.


def cmd_import(args) -> int:
    import yaml

    from ..files.outputs import write_file
    from ..files.reading import read_bytes
    from ..files.step_import import scene_from_step, step_in_scene

    if args.step == "-":
        raise InputError("ASSEMBLY.step: expected a STEP file's path; the standard input cannot be read as one")
    step, out = Path(args.step), Path(args.out)
    data = read_bytes(step, "STEP file")         # a missing or unreadable file: one message
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out: expected a scene file ending in .yaml or .yml; found {args.out!r}")
    if out.exists() and not args.force:
        raise InputError(f"--out: {out} exists; add --force to replace it (nothing written)")
    local = step_in_scene(step, out)
    copy = local != step.resolve()
    if copy and local.exists() and local.read_bytes() != data and not args.force:
        raise InputError(f"--out: {local} exists and is another file; add --force to replace it (nothing written)")
    doc = scene_from_step(step, out, fixed=args.fixed)
    text = (f"# written by apo-kb import {step.name}: add grasps, and move the parts to where\n"
            f"# they wait before their steps; docs/cad.md\n") + yaml.safe_dump(doc, sort_keys=False,
                                                                            default_flow_style=None)
    made = copy and not local.exists()
    if copy:
        try:
            local.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{local.parent}: cannot make the folder: {exc.strerror}") from None
        write_file(local, data)
    try:
        write_file(out, text)
    except InputError:
        if made:            # nothing half-written: the copy goes with the scene
            local.unlink(missing_ok=True)
        raise
    objects = doc["objects"]
    if args.json:
        _emit({"scene": str(out), "step": str(step), "copied_to": str(local) if copy else None,
               "parts": [{"id": o["id"], "part": o["shape"]["step"]["part"], "fixed": o["fixed"],
                          "position": o["pose"]["position"]} for o in objects]})
        return EXIT_OK
    print(f"wrote {out}: {len(objects)} parts of {step.name}" + (f" (copied to {local})" if copy else ""))
    for o in objects:
        x, y, z = o["pose"]["position"]
        print(f"  {o['id']}: {'fixed' if o['fixed'] else 'movable'}, part {o['shape']['step']['part']!r} "
              f"at ({x:g}, {y:g}, {z:g})")
    return EXIT_OK
