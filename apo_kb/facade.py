"""The public conveniences: paths for worlds, the shipped knowledge by default.

Everything below this module takes its knowledge base and worlds as arguments
and reads no file; here ``kb=None`` means the shipped knowledge (plus
``APO_KB_PATH``), and a scene may be given as a path. Every function checks its
arguments and raises :class:`~apo_kb.errors.InputError` for one it cannot use.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import InputError

# The imports of the layers below are inside each function: ``import apo_kb``
# and a command-line query must not pay for numpy, sympy or manifold3d.

__all__ = ["load_kb", "validate", "load_scene", "load_demonstration", "contacts", "relation",
           "recognize", "recognize_sequence", "step_program", "render_text", "curvature_class",
           "curvature_class_of", "build_shape", "load_cell", "simulate", "record", "observe"]


def _paths(paths, what="paths") -> list:
    if paths is None:
        return []
    if isinstance(paths, (str, os.PathLike)):
        return [paths]
    try:
        out = list(paths)
    except TypeError:
        raise InputError(f"expected {what} as a path or a list of paths; found {type(paths).__name__}") from None
    for p in out:
        if not isinstance(p, (str, os.PathLike)):
            raise InputError(f"expected {what} as a path or a list of paths; found an item of type "
                             f"{type(p).__name__}")
    return out


def _path(value, what: str):
    """``value`` as a path, or an InputError that says what was expected."""
    if not isinstance(value, (str, os.PathLike)):
        raise InputError(f"expected {what} as a path; found {type(value).__name__}")
    return value


def _kb(kb):
    from .knowledge.model import KnowledgeBase

    if kb is None:
        return load_kb()
    if not isinstance(kb, KnowledgeBase):
        raise InputError(f"expected kb as a KnowledgeBase (apo_kb.load_kb()) or None; found {type(kb).__name__}")
    return kb


def _world(world, kb, what="world"):
    from .world.scene import World

    if isinstance(world, World):
        return world
    if isinstance(world, (str, os.PathLike)):
        return load_scene(world, kb)
    raise InputError(f"expected {what} as a World or a scene file path; found {type(world).__name__}")


def _worlds(states, kb) -> list:
    """Worlds of a demonstration file or folder, or of a list of Worlds or scene paths."""
    if isinstance(states, (str, os.PathLike)):
        return load_demonstration(states, kb)
    if isinstance(states, (list, tuple)):
        return [_world(w, kb, f"state {k}") for k, w in enumerate(states)]
    raise InputError(f"expected a demonstration path or a list of worlds; found {type(states).__name__}")


def _gripper(kb, gripper):
    """A Gripper from an id (or None: the knowledge base's default) or a Gripper."""
    from .knowledge.model import Gripper

    if gripper is None or isinstance(gripper, str):
        return kb.gripper(gripper)
    if not isinstance(gripper, Gripper):
        raise InputError(f"expected gripper as a gripper id or a Gripper; found {type(gripper).__name__}")
    return gripper


def load_kb(paths=None, builtin: bool = True, use_cache: bool = True):
    """Load, check and build the knowledge base.

    Parameters
    ----------
    paths : path-like or list of path-like, optional
        Knowledge files or folders to add (one path may be given alone).
    builtin : bool
        Include the shipped knowledge (and ``APO_KB_PATH``).
    use_cache : bool
        Use the in-process cache, the shipped snapshot and the disk cache.

    Raises
    ------
    ValidationFailed
        With every problem found, each ``file:line:col: message``.
    """
    from .files.knowledge_files import load_kb as load

    return load(_paths(paths), builtin=bool(builtin), use_cache=bool(use_cache))


def validate(paths=None, builtin: bool = True) -> list:
    """Every problem in the knowledge the paths name (empty when all is well)."""
    from .files.knowledge_files import validate as check

    return check(_paths(paths), builtin=bool(builtin))


def load_scene(path, kb=None):
    """A scene file as a :class:`~apo_kb.world.scene.World`."""
    from .files.scene_files import load_scene as load

    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"expected a scene file path; found {type(path).__name__}")
    return load(path, _kb(kb))


def load_demonstration(path, kb=None) -> list:
    """The world states of a demonstration file or folder, in order."""
    from .files.scene_files import load_demonstration as load

    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"expected a demonstration file or folder path; found {type(path).__name__}")
    return load(path, _kb(kb))


def contacts(world, manipulated: str | None = None, kb=None):
    """The contacts of the manipulated object in ``world`` (a World or a scene
    path) and their relation: a ContactReport."""
    from .world.contact_report import find_contacts

    kb = _kb(kb)
    if manipulated is not None and not isinstance(manipulated, str):
        raise InputError(f"expected manipulated as an object id; found {type(manipulated).__name__}")
    return find_contacts(_world(world, kb), kb, manipulated)


def relation(world, manipulated: str | None = None, kb=None):
    """The assembly relation (a Classification) of the manipulated object."""
    return contacts(world, manipulated, kb).relation


def recognize(before, after, kb=None, manipulated: str | None = None, gripper=None, clean_up: bool = True):
    """Recognise the step from ``before`` to ``after`` (Worlds or scene paths): a Step.
    ``clean_up=False`` uses the observed pose as it is, uncorrected."""
    from .reasoning.recognition import recognize_step
    from .robot.grasp import grasp_chooser

    kb = _kb(kb)
    if manipulated is not None and not isinstance(manipulated, str):
        raise InputError(f"expected manipulated as an object id; found {type(manipulated).__name__}")
    return recognize_step(_world(before, kb, "before"), _world(after, kb, "after"), kb,
                          grasp_chooser(_gripper(kb, gripper)), manipulated, bool(clean_up))


def propose(before, after, out=None, kb=None, manipulated: str | None = None, model_id: str | None = None):
    """Propose a task model for the step from ``before`` to ``after`` (Worlds or
    scene paths): a :class:`~apo_kb.reasoning.proposal.Proposal`. With ``out``
    (a folder), also write it there as ``task_models/ID.yaml`` and
    ``task_models/ID.macro.yaml``, checked with ``kb``; load it with
    ``load_kb([out])``."""
    from .reasoning.proposal import propose_model

    kb = _kb(kb)
    for name, value in (("manipulated", manipulated), ("model_id", model_id)):
        if value is not None and not isinstance(value, str):
            raise InputError(f"expected {name} as a string; found {type(value).__name__}")
    proposal = propose_model(_world(before, kb, "before"), _world(after, kb, "after"), kb, manipulated, model_id)
    if out is not None:
        from .files.proposal_files import write_proposal

        if not isinstance(out, (str, os.PathLike)):
            raise InputError(f"expected out as a folder path; found {type(out).__name__}")
        write_proposal(proposal, out, kb)
    return proposal


def recognize_sequence(states, kb=None, on_step=None, gripper=None) -> list:
    """Recognise every step of a demonstration: a list of Step.

    ``states`` is a demonstration file or folder, or a list of Worlds or scene paths.
    """
    from .reasoning.recognition import recognize_steps
    from .robot.grasp import grasp_chooser

    kb = _kb(kb)
    return recognize_steps(_worlds(states, kb), kb, grasp_chooser(_gripper(kb, gripper)), on_step)


def step_program(step, kb=None) -> list:
    """The robot program (a list of Command) of a recognised step."""
    from .reasoning.step import Step
    from .robot.program import step_program as expand

    if not isinstance(step, Step):
        raise InputError(f"expected a recognised Step (apo_kb.recognize); found {type(step).__name__}")
    return expand(step, _kb(kb))


def render_text(commands, kb=None, title: str | None = None, fold: bool = True) -> str:
    """A program as text in the style of the papers' Figure 10; with ``fold``,
    four or more repeated cycles (a nut's regrasps) written once, with how
    often they repeat and how far each moves."""
    from .robot.renderers import render_text as render

    from .robot.program import Command

    if not isinstance(commands, (list, tuple)) or not all(isinstance(c, Command) for c in commands):
        raise InputError(f"expected commands as a list of Command (apo_kb.step_program); found "
                         f"{type(commands).__name__}")
    return render(list(commands), _kb(kb), title, fold=bool(fold))


def curvature_class(gaussian: float, mean: float, kb=None) -> str:
    """The curvature class (PL, PC, NC, PE, NE, HY) of Gaussian and mean curvature."""
    from .geometry.surfaces import curvature_class as classify_curvature

    return classify_curvature(gaussian, mean, _kb(kb).curvature)


def curvature_class_of(surface, kb=None) -> str:
    """The curvature class of an analytic surface (Plane, Cylinder, Sphere, TorusPatch)."""
    from .geometry.surfaces import curvature_class_of as classify_surface

    return classify_surface(surface, _kb(kb).curvature)


def build_shape(spec, kb=None, mesh_dir=None):
    """A shape specification (a scene file's ``shape``) built into a Body; mesh
    files are read from inside ``mesh_dir`` (default: none may be read)."""
    from .files.scene_files import mesh_loader_for
    from .geometry.shapes import build_shape as build

    from .files.schema import definition_errors

    if not isinstance(spec, dict):
        raise InputError(f"expected a shape specification (a mapping); found {type(spec).__name__}")
    problems = definition_errors(spec, "scene", "shape", "build_shape")
    if problems:   # the rules a scene file's shape meets, not a bare ValueError deep inside
        raise InputError(problems[0].message)
    loader = None if mesh_dir is None else mesh_loader_for(Path(mesh_dir))
    return build(spec, _kb(kb).curvature, mesh_loader=loader)


def load_cell(path=None):
    """A robot cell file (default: the shipped Panda cell, ``cells/panda.yaml``)."""
    from .files.cell_files import load_cell as load

    return load(None if path is None else _path(path, "a cell file"))


def simulate(states, kb=None, cell=None, gripper=None, on_frame=None, on_step=None, gui: bool = False) -> list:
    """Execute a demonstration's program with the cell's robot in pybullet and
    recognise what each executed step produced: a list of SimulatedStep (pose
    error, relation, models, peak contact force, success).

    ``states`` is a demonstration file or folder, or a list of Worlds or scene
    paths; ``cell`` a Cell or a cell file (default: the shipped Panda);
    ``on_frame(p, client)`` is called ten times a simulated second (to render
    frames), ``on_step(k, n)`` after each step.
    """
    from .simulation.loop import simulate_steps

    cell = _cell(cell)    # a bad cell is refused before the recognition
    kb = _kb(kb)
    grip = _gripper(kb, gripper)
    worlds = _worlds(states, kb)
    steps, program = _program_of(worlds, kb, grip, cell)
    return simulate_steps(worlds, steps, program, kb, cell, grip, _recognise_executed(kb), on_frame=on_frame,
                          on_step=on_step, gui=gui)


def _cell(cell):
    from .simulation.cell import Cell

    if cell is None or isinstance(cell, (str, os.PathLike)):
        return load_cell(cell)
    if not isinstance(cell, Cell):
        raise InputError(f"expected cell as a Cell (apo_kb.load_cell()), a cell file or None; found "
                         f"{type(cell).__name__}")
    return cell


def check_arm(steps, programs, cell=None, kb=None, gripper=None, numbers=None, failed=None):
    """The whole arm of ``cell`` (default: the shipped Panda) checked along
    each recognised step's program: every waypoint within the joint limits,
    no flip, no singular pose, no link nearer an object than 10 mm. A step the
    arm cannot do with its grasp is recognised again with the next free grasp
    (in the order grasp choice tried them) that it can do.

    Returns
    -------
    steps, programs : list
        As given, but a step whose grasp the arm could not take is recognised
        with one it can (its ``grasp_report`` says why the others were not).
    arm : dict
        :func:`~apo_kb.robot.renderers.program_json`'s ``arm``: ``{"cell", "joints",
        "joint_speed_deg_s", "steps": [{command: end angles (deg)}], "paths":
        [{command: each waypoint's angles}], "recoveries": [{command: [each
        waypoint's angles, one list a command of its recovery]}]}``.

    Raises
    ------
    PlanningError
        ``step K (OBJECT): the arm of cell ... cannot do it: command N (...):
        what stops it`` (the pose out of reach and the joint at its limit, the
        joint that flips, the link and the object it comes near); with a list
        ``failed``, such steps go into it as ``(K, OBJECT, why)`` instead.
    """
    from .simulation.arm_check import check_steps

    cell, kb = _cell(cell), _kb(kb)
    return check_steps(steps, programs, cell, kb, _gripper(kb, gripper), numbers, failed)


def _recognise_executed(kb):
    """Recognition of an executed step's result, with the grasp it was executed
    with: whether that grasp would still be chosen where the part now rests (a
    finger a tenth of a millimetre nearer the plate) says nothing of what the
    step achieved."""
    from .reasoning.recognition import recognize_step

    def again(before, after, manipulated, grasp):
        return recognize_step(before, after, kb, lambda *_: grasp, manipulated)

    return again


def _program_of(worlds, kb, grip, cell=None) -> dict:
    """The contract program (plain JSON, as a file would give it) of a
    demonstration; with ``cell``, checked for its arm (:func:`check_arm`)."""
    import json

    from .reasoning.recognition import recognize_steps
    from .robot.grasp import grasp_chooser
    from .robot.program import step_program as program_of
    from .robot.renderers import program_json

    steps = recognize_steps(worlds, kb, grasp_chooser(grip))
    programs = [program_of(s, kb, grip) for s in steps]
    arm = None
    if cell is not None:
        steps, programs, arm = check_arm(steps, programs, cell, kb, grip)
    return steps, json.loads(json.dumps(program_json(steps, programs, grip, worlds[0].unit, arm=arm)))


def record(demonstration, out, cameras: int = 3, noise_mm: float = 0.0, fps: float = 10.0, seed: int = 0,
           size=(640, 480), kb=None, gripper=None, on_frame=None, elevation_deg=None) -> dict:
    """Render a demonstration (a demonstration file or folder) into a recording
    folder ``out`` (docs/observation.md): its cameras, frames, model library and
    first state, and the truth for evaluation. ``on_frame(k)`` is called after
    each frame; ``elevation_deg`` puts every camera that high above the parts
    (default: 60 degrees over all the parts, 45 round where they arrive).
    Returns the truth (step frames, poses)."""
    import json

    from .files.recording_files import RecordingWriter, check_recording_target
    from .files.reading import read_document
    from .files.scene_files import scene_documents
    from .simulation.recorder import RecordOptions, record_frames
    from .tolerances import mm_per_unit

    if not isinstance(demonstration, (str, os.PathLike)):
        raise InputError(f"expected a demonstration file or folder path; found {type(demonstration).__name__}")
    _path(out, "out (the recording folder)")
    size = _image_size(size)
    opts = RecordOptions(fps=_positive(fps, "fps", 1.0, 120.0), noise_mm=_positive(noise_mm, "noise", 0.0, 20.0),
                         seed=_whole(seed, "seed", 0, 2 ** 32 - 1))
    n = _whole(cameras, "cameras", 1, 16)
    check_recording_target(out)
    kb = _kb(kb)
    grip = _gripper(kb, gripper)
    worlds = load_demonstration(demonstration, kb)
    first = read_document(scene_documents(demonstration)[0][0], cls=InputError).data
    for o in first["objects"]:
        if "mesh" in json.dumps(o.get("shape", {})):
            raise InputError(f"{o['id']}: expected shapes without mesh files to record (a recording does not "
                             "carry mesh files yet); found a mesh shape")
    mpu = mm_per_unit(worlds[0].unit)
    _, program = _program_of(worlds, kb, grip)
    moved = [st["manipulated"] for st in program["steps"]]
    cams = _recording_cameras(worlds, moved, n, size, mpu,
                              None if elevation_deg is None else _positive(elevation_deg, "elevation", 5.0, 90.0))
    writer = RecordingWriter(out)

    def frame(k, t, cam, grey, depth):
        writer.frame(k, t, cam, grey, depth)
        if on_frame is not None and cam is cams[-1]:
            on_frame(k)

    try:
        truth = record_frames(worlds, program["steps"], cams, opts, frame, mpu)
        library = {"kind": "model_library", "description": f"the objects of {demonstration}",
                   "units": first.get("units", {"length": "mm"}),
                   "objects": [{k: v for k, v in o.items() if k != "pose"} for o in first["objects"]]}
        truth.update(demonstration=str(demonstration), noise_mm=opts.noise_mm, seed=opts.seed, fps=opts.fps)
        writer.finish(f"recorded from {demonstration}", library, first, truth)
    except BaseException:
        writer.abort()
        raise
    return truth


def _recording_cameras(worlds, moved, n: int, size, mpu: float, elevation_deg) -> list:
    import numpy as np

    from .observation.cameras import demonstration_cameras

    def box(objs):
        return (np.min([o.aabb[0] for o in objs], axis=0) * mpu - 30.0,
                np.max([o.aabb[1] for o in objs], axis=0) * mpu + 30.0)

    movable = [o for w in worlds for o in w.objects.values() if not o.fixed]
    arrived = [w.objects[m] for w, m in zip(worlds[1:], moved)]
    return demonstration_cameras(box(movable), box(arrived or movable), n, size, elevation_deg)


def _image_size(size) -> tuple:
    """(width, height) of whole pixels, 8 to 4096 each (the recording schema's)."""
    try:
        w, h = size
        ok = all(not isinstance(v, bool) and isinstance(v, (int, float)) and float(v).is_integer() for v in (w, h))
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or not all(8 <= int(v) <= 4096 for v in (w, h)):
        raise InputError(f"expected size as (width, height), whole pixels from 8 to 4096; found {size!r}")
    return int(w), int(h)


def _whole(value, what, lo, hi) -> int:
    """``value`` as a whole number from ``lo`` to ``hi``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"expected {what} as a whole number from {lo} to {hi}; found {value!r}")
    if not lo <= value <= hi:
        raise InputError(f"expected {what} from {lo} to {hi}; found {value}")
    return value


def _positive(value, what, lo, hi) -> float:
    import math
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected {what} as a number; found {value!r}") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        raise InputError(f"expected {what} from {lo:g} to {hi:g}; found {v:g}")
    return v


def observe(recording, out=None, kb=None, gripper=None, on_progress=None):
    """Observe a recording folder (docs/observation.md): the world state after
    every step found in its frames, from the cameras, the model library and
    the first state alone (never its truth). With ``out``, also write the
    observed demonstration there (``demonstration.yaml``, one scene a state,
    ``observation.json``), as one set.

    Returns
    -------
    worlds : list of World
        The first state, then one a step, each naming its manipulated object and
        the observed hand.
    steps : list of ObservedStep
        What was found: frames, votes, fit, clean-up, hand, grasp.
    """
    from .files.recording_files import load_recording
    from .observation.observer import observe_frames
    from .tolerances import mm_per_unit

    _path(recording, "recording (a recording folder)")
    if out is not None:
        _path(out, "out (the folder to write)")
    kb = _kb(kb)
    grip = _gripper(kb, gripper)
    rec = load_recording(recording)
    world = _initial_world(rec, kb)

    def again(before, after, manipulated):
        return recognize(before, after, kb, manipulated=manipulated, gripper=grip)

    worlds, steps = observe_frames(rec, rec.cameras, len(rec.frame_ids), world, again,
                                   mm_per_unit=mm_per_unit(world.unit), on_progress=on_progress)
    if out is not None:
        from .files.outputs import write_output_set
        from .files.reading import read_document
        from .files.recording_files import observed_demonstration_files

        first = read_document(rec.initial_scene, cls=InputError).data
        write_output_set(out, observed_demonstration_files(first, worlds, steps, str(recording)))
    return worlds, steps


def _initial_world(rec, kb):
    """The recording's first state, its objects checked against the model library."""
    from .files.reading import read_document
    from .files.schema import schema_errors

    doc = read_document(rec.library, cls=InputError)
    problems = schema_errors(doc, kinds=("model_library",))
    if problems:
        raise InputError(str(problems[0]))
    world = load_scene(rec.initial_scene, kb)
    library = {o["id"] for o in doc.data["objects"]}
    missing = [oid for oid in world.objects if oid not in library]
    if missing:
        raise doc.error(f"expected every object of the first state in the model library; found no model for "
                        f"{', '.join(missing)}", ("objects",), cls=InputError)
    return world
