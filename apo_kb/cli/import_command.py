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
    from ..files.step_import import scene_from_step

    if args.step == "-":
        raise InputError("ASSEMBLY.step: expected a STEP file's path; the standard input cannot be read as one")
    step, out = Path(args.step), Path(args.out)
    read_bytes(step, "STEP file")         # a missing or unreadable file: one message
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out: expected a scene file ending in .yaml or .yml; found {args.out!r}")
    if out.exists() and not args.force:
        raise InputError(f"--out: {out} exists; add --force to replace it (nothing written)")
    doc = scene_from_step(step, out, fixed=args.fixed)
    text = (f"# written by apo-kb import {step.name}: add grasps, and move the parts to where\n"
            f"# they wait before their steps; docs/cad.md\n") + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    write_file(out, text)
    objects = doc["objects"]
    if args.json:
        _emit({"scene": str(out), "step": str(step),
               "parts": [{"id": o["id"], "part": o["shape"]["step"]["part"], "fixed": o["fixed"],
                          "position": o["pose"]["position"]} for o in objects]})
        return EXIT_OK
    print(f"wrote {out}: {len(objects)} parts of {step.name}")
    for o in objects:
        x, y, z = o["pose"]["position"]
        print(f"  {o['id']}: {'fixed' if o['fixed'] else 'movable'}, part {o['shape']['step']['part']!r} "
              f"at ({x:g}, {y:g}, {z:g})")
    return EXIT_OK
