"""A scene from an assembly STEP file: one object a part, at its placement.

``apo-kb import ASSEMBLY.step --out scene.yaml`` writes what
:func:`scene_from_step` returns: every part (a product that is no assembly) of
the file becomes an object whose shape is ``step: {file: ..., part: NAME}``
and whose pose is the part's placement through every assembly above it. The
scene is then edited as any other: grasps added, a part moved to where it
waits before its step.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from .step_files import step_parts

__all__ = ["scene_from_step", "step_in_scene", "object_id"]

#: Digits kept of a placement's entries (a micrometre at metre sizes).
POSE_DIGITS = 9


def object_id(name: str, taken: set) -> str:
    """A scene id for a part's name: letters, digits, ``_`` and ``-``, starting
    with a letter, not one of ``taken`` (which it joins)."""
    base = re.sub(r"[^A-Za-z0-9_-]+", "-", name).strip("-") or "part"
    if not base[0].isalpha():
        base = f"part-{base}"
    found, k = base, 1
    while found in taken:
        k += 1
        found = f"{base}-{k}"
    taken.add(found)
    return found


def step_in_scene(step: Path, scene: Path) -> Path:
    """Where the scene at ``scene`` reads the STEP file ``step`` from: where it
    is, when that lies in the scene's folder or below (a scene reads its parts
    from there only), else ``parts/`` beside the scene, where
    ``apo-kb import`` copies it."""
    folder = scene.resolve().parent
    target = step.resolve()
    return target if target.is_relative_to(folder) else folder / "parts" / step.name


def scene_from_step(step: Path, scene: Path, fixed=None) -> dict:
    """The scene document of the assembly ``step`` for a scene file at ``scene``.

    Parameters
    ----------
    step : Path
        The STEP file (a checked local path).
    scene : Path
        Where the scene will be written; its objects read the STEP file from
        :func:`step_in_scene`.
    fixed : iterable of str, optional
        Names of the parts that are fixed (the base the others are assembled
        on); by default the first part of the file.

    Raises
    ------
    InputError
        For a file that is no readable STEP assembly, or a ``fixed`` name that
        is no part.
    """
    parts = step_parts(step, str(step))
    names = [p.name for p in parts]
    fixed = [names[0]] if fixed is None else list(fixed)
    unknown = [f for f in fixed if f not in names]
    if unknown:
        raise InputError(f"--fixed: expected a part of {step.name}; found {unknown[0]!r} "
                         f"(its parts: {', '.join(names[:20])})")
    file = Path(os.path.relpath(step_in_scene(step, scene), scene.resolve().parent)).as_posix()
    taken: set = set()
    objects = []
    for part in parts:
        oid = object_id(part.name, taken)
        m = np.round(part.part2file, POSE_DIGITS) + 0.0
        objects.append({"id": oid, "fixed": part.name in fixed,
                        "shape": {"step": {"file": file, "part": part.name}, "name": oid},
                        "pose": {"position": m[:3, 3].tolist(), "matrix": m[:3, :3].tolist()}})
    return {"kind": "scene",
            "description": f"{step.name}: {len(parts)} parts at their placements in the file",
            "units": {"length": "mm"}, "objects": objects}
