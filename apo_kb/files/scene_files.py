"""Scene and demonstration files: read, schema-checked, built into worlds.

A scene file (``kind: scene``, schema ``apo_kb/files/schemas/scene.schema.json``)
describes one world state; a demonstration (``kind: demonstration``, or a folder
of scene files) lists the states of an assembly in order. Mesh files named by a
scene are read only from inside the scene's folder (links resolved first).
"""

from __future__ import annotations

import hashlib
import io
import logging
import os
from pathlib import Path

from ..errors import InputError
from ..tolerances import DEFAULT_MAX_TRIANGLES, MAX_COORDINATE, MAX_OBJECT_STATES
from .schema import schema_errors
from ..world.scene import World
from ..world.scene_build import world_from_change, world_from_document
from ..knowledge.yaml_source import parse_document
from .reading import read_bytes, read_document

__all__ = ["load_scene", "load_demonstration", "scene_documents", "example_scenes_dir", "mesh_loader_for",
           "max_triangles", "mesh_roots"]

log = logging.getLogger("apo_kb.scene")

#: SHA-256 digests of scene files that passed their schema in this process.
_VALID: set[bytes] = set()


def _raise_schema(errors):
    """The first schema problem of a scene or demonstration file, as an InputError."""
    first = errors[0]
    more = f" (and {len(errors) - 1} more problem(s))" if len(errors) > 1 else ""
    raise InputError(first.message + more, first.file, first.line, first.column)


def max_triangles() -> int:
    """The geometry budget: ``APO_KB_MAX_TRIANGLES``, else the default."""
    text = os.environ.get("APO_KB_MAX_TRIANGLES", "").strip()
    if not text:
        return DEFAULT_MAX_TRIANGLES
    if not text.isdigit() or not 0 < int(text) <= 10**9:
        raise InputError(f"APO_KB_MAX_TRIANGLES: expected a whole number from 1 to 1e9; found {text!r}")
    return int(text)


def mesh_roots(base: Path) -> list[Path]:
    """The folders a scene's mesh files or a demonstration's scenes may be read
    from: the file's own folder, and those in ``APO_KB_ROOTS`` (separated like
    ``PATH``), links resolved."""
    extra = [Path(p) for p in os.environ.get("APO_KB_ROOTS", "").split(os.pathsep) if p.strip()]
    roots = []
    for p in [base, *extra]:
        try:
            roots.append(p.resolve())
        except (OSError, RuntimeError):   # a loop of links, a name too long
            raise InputError(f"APO_KB_ROOTS: expected folders; found {str(p)[:200]!r}, a path that cannot be "
                             "resolved (a loop of links?)") from None
    return roots


def _read_inside(roots, root, file: str, where: str, what: str) -> tuple[Path, bytes]:
    """The path and bytes of ``file`` (relative to ``root``), which must lie in
    one of ``roots``; one message for any file that cannot be used."""
    path = (root / file).resolve()
    if not any(path.is_relative_to(r) for r in roots):
        raise InputError(f"{where}: expected a mesh file inside the scene's folder {root} (or a folder "
                         f"of APO_KB_ROOTS); found {file!r}, which is outside it")
    try:
        return path, read_bytes(path, what)
    except InputError:
        raise InputError(f"{where}: expected a readable {what}; found none that can be used "
                         f"at {file!r}") from None


def mesh_loader_for(base: Path, limit: int | None = None):
    """A ``mesh_loader(file, where, step=False, part=None)`` that reads mesh files
    (or, with ``step``, STEP files, the whole or one ``part``) below ``base`` (or a folder of ``APO_KB_ROOTS``)
    only, of at most ``limit`` triangles."""
    roots = mesh_roots(base)
    root = roots[0]
    limit = max_triangles() if limit is None else limit

    def load(file: str, where: str, step: bool = False, part: str | None = None):
        import numpy as np
        import trimesh  # heavy; only scenes with mesh files need it

        path, raw = _read_inside(roots, root, file, where, "mesh file")
        if step:
            from .step_files import read_step  # OpenCASCADE is heavy: only STEP shapes need it
            brep = read_step(path, where, part=part)
            if len(brep.triangles) > limit:
                raise InputError(f"{where}: expected at most {limit} triangles (the geometry budget, "
                                 f"APO_KB_MAX_TRIANGLES); {path.name} tessellates to {len(brep.triangles)}")
            return brep
        try:
            tm = trimesh.load(io.BytesIO(raw), file_type=path.suffix.lstrip(".").lower() or None,
                              force="mesh")
        except Exception as exc:  # trimesh raises many kinds for bad files
            raise InputError(f"{where}: cannot read {path.name} as a mesh: {type(exc).__name__}") from None
        if not hasattr(tm, "faces") or len(tm.faces) == 0:
            raise InputError(f"{where}: expected a mesh with triangles; {path.name} has none")
        if len(tm.faces) > limit:
            raise InputError(f"{where}: expected at most {limit} triangles (the geometry budget, "
                             f"APO_KB_MAX_TRIANGLES); {path.name} has {len(tm.faces)}")
        v = np.asarray(tm.vertices, dtype=float)
        if not np.isfinite(v).all() or np.abs(v).max() > MAX_COORDINATE:
            raise InputError(f"{where}: expected finite vertex coordinates of magnitude at most "
                             f"{MAX_COORDINATE:g} in {path.name}")
        return tm

    from .mesh_cache import cached_prepared_mesh, cached_prepared_step

    def prepared_step(file: str, where: str, part, scale: float, name):
        from ..geometry.shapes import prepared_step as make

        path, data = _read_inside(roots, root, file, where, "STEP file")
        made = cached_prepared_step(data, part, scale, name,
                                    lambda: make(load(file, where, step=True, part=part), scale, name, where, file))
        if len(made[1]) > limit:
            raise InputError(f"{where}: expected at most {limit} triangles (the geometry budget, "
                             f"APO_KB_MAX_TRIANGLES); {path.name} tessellates to {len(made[1])}")
        return made

    load.prepared = cached_prepared_mesh      # closed and recovered once: apo_kb.files.mesh_cache
    load.prepared_step = prepared_step        # and a STEP part, without OpenCASCADE when kept
    return load


def load_scene(path, kb, bodies: dict | None = None) -> World:
    """Read a scene file into a :class:`~apo_kb.world.scene.World`.

    Raises
    ------
    ApoError
        One located error for the first problem: YAML or schema errors, an
        unknown or malformed shape, an unusable mesh file, a NaN or
        non-orthonormal rotation, a mechanical property the surface cannot carry.
    """
    raw = read_bytes(path, "YAML file")
    digest = hashlib.sha256(raw).digest()
    try:
        doc = parse_document(raw.decode("utf-8"), str(path), cls=InputError)
    except UnicodeDecodeError as exc:
        raise InputError(f"expected UTF-8 text; found {exc.reason} at byte {exc.start}", file=str(path)) from None
    if digest not in _VALID:  # the schema check of a scene is kept by content
        errors = schema_errors(doc, kinds=("scene",))
        if errors:
            _raise_schema(errors)
        _VALID.add(digest)
    budget = max_triangles()
    if bodies is not None:  # the shared bodies hold mesh files of this folder only
        bodies = bodies.setdefault(str(Path(path).resolve().parent), {})
    world = world_from_document(doc, kb, mesh_loader=mesh_loader_for(Path(path).parent, budget),
                                max_triangles=budget, bodies=bodies)
    log.debug("scene %s: %d objects", path, len(world.objects))
    return world


def scene_documents(path) -> list[tuple[Path | None, str | None, object]]:
    """The states of a demonstration: ``(scene path, manipulated, where)`` in
    order; ``where`` locates the entry (a Document and a path); the scene path
    of a change of state is None."""
    p = Path(path)
    if p.is_dir():
        files = []
        root = p.resolve()
        for f in sorted(p.iterdir()):
            if f.suffix in (".yaml", ".yml") and f.resolve().is_relative_to(root):
                data = read_document(f, cls=InputError).data
                if isinstance(data, dict) and data.get("kind") == "scene":
                    files.append((f, None, None))
        if len(files) < 2:
            raise InputError(f"{p}: expected a demonstration folder with at least two scene files; "
                             f"found {len(files)}")
        return files
    doc = read_document(p, cls=InputError)
    if isinstance(doc.data, dict) and doc.data.get("kind") == "scene":
        raise doc.error("expected a demonstration (a file of kind demonstration, or a folder of scenes); found "
                        "one scene: to recognise one step, give two scenes to 'apo-kb recognize BEFORE AFTER'",
                        ("kind",), cls=InputError)
    errors = schema_errors(doc, kinds=("demonstration",))
    if errors:
        _raise_schema(errors)
    roots = mesh_roots(p.parent)
    out = []
    for i, st in enumerate(doc.data["states"]):
        if "change" in st:
            if i == 0:
                raise doc.error("expected the first state to be a scene file (a change needs a state before it); "
                                "found a change", ("states", 0, "change"), cls=InputError)
            out.append((None, st.get("manipulated"), (doc, ("states", i))))
            continue
        scene = p.parent / st["scene"]
        if not any(scene.resolve().is_relative_to(r) for r in roots):
            raise doc.error(f"expected a scene file inside the demonstration's folder {roots[0]} (or a folder of "
                            f"APO_KB_ROOTS); found {st['scene']!r}, which is outside it", ("states", i, "scene"),
                            cls=InputError)
        out.append((scene, st.get("manipulated"), (doc, ("states", i))))
    return out


def load_demonstration(path, kb) -> list[World]:
    """The world states of a demonstration, in order.

    ``path`` is a demonstration file (``kind: demonstration``, listing scene
    files relative to it) or a folder of scene files, taken in name order.
    Each state's ``manipulated`` (if given) names the object moved in the step
    that ends in it. A state given as a change of the one before shares the
    unchanged objects' bodies and pose-dependent data with it.
    """
    worlds, bodies, held = [], {}, 0
    for scene, manipulated, where in scene_documents(path):
        if worlds:
            held += len(worlds[-1].objects)
            if held > MAX_OBJECT_STATES:
                msg = (f"expected at most {MAX_OBJECT_STATES} objects over all states of a demonstration; the "
                       f"states before this one hold {held}")
                if where is None:
                    raise InputError(f"{scene}: {msg}")
                raise where[0].error(msg, where[1], cls=InputError)
        if scene is None:  # a change of the state before
            doc, at = where
            base = Path(doc.path).parent
            budget = max_triangles()
            w = world_from_change(worlds[-1], doc, at + ("change",), doc.data[at[0]][at[1]]["change"], kb,
                                  mesh_loader=mesh_loader_for(base, budget), max_triangles=budget,
                                  bodies=bodies.setdefault(str(base.resolve()), {}), manipulated=manipulated)
            worlds.append(w)
            continue
        if where is not None and not scene.is_file():
            doc, at = where
            raise doc.error("expected a scene file; found none that can be used", at + ("scene",),
                            cls=InputError)
        w = load_scene(scene, kb, bodies)
        if manipulated is not None:
            w.object(manipulated)
            w.manipulated = manipulated
        worlds.append(w)
    return worlds


def example_scenes_dir() -> Path:
    """The shipped example scenes: package data in a wheel, ``scenes/`` in a checkout."""
    package = Path(__file__).resolve().parent.parent
    for base in (package, package.parent):
        if (base / "scenes" / "papers").is_dir():
            return base / "scenes"
    raise InputError(f"the shipped example scenes are missing next to {package}; reinstall apo-kb")
