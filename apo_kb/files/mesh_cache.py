"""Mesh files closed and their surfaces recovered once, kept on disk by digest.

Closing a CAD export and recovering its surfaces (threads measured, profiles
cut) is most of a command's time on real parts: 2 s for a 23k-triangle nut and
its 65k-triangle bolt, each command again. :func:`cached_prepared_mesh` keeps
the result in the cache folder (:mod:`apo_kb.files.cache`) under the SHA-256 of
the mesh's vertices and triangles, its name and the code that makes it. An entry is
checked before it is used (triangle indices within the vertices, a surface for
every triangle, finite numbers) and made afresh when it does not pass: anyone
who can write the folder could have put it there.
"""

from __future__ import annotations

import hashlib
import json
import logging

import numpy as np

from .. import __version__
from ..geometry.bodies import GlobalSurface
from ..geometry.shapes import prepared_mesh
from .cache import cache_dir, cache_enabled, code_digest, read_entry, write_entry

__all__ = ["cached_prepared_mesh", "cached_prepared_step"]

log = logging.getLogger("apo_kb.files")

#: Bumped when the repair or the recovery changes what they make.
_FORMAT = "mesh-1"
#: Parameters that are vectors (arrays in a GlobalSurface).
_VECTORS = ("normal", "point", "axis", "centre")


#: The modules whose code makes an entry.
_CODE = ("apo_kb.geometry.mesh_repair", "apo_kb.geometry.mesh_surfaces", "apo_kb.geometry.surface_fits",
         "apo_kb.geometry.profiles", "apo_kb.geometry.threads", "apo_kb.geometry.gears",
         "apo_kb.geometry.shapes",
         "apo_kb.geometry.bodies", "apo_kb.files.mesh_cache")


_STEP_CODE = ("apo_kb.geometry.brep", "apo_kb.files.step_files")


def _key(vertices, faces, name) -> str:
    h = hashlib.sha256(f"{_FORMAT} {__version__} {code_digest(*_CODE)} {name!r}".encode())
    for a in (np.ascontiguousarray(vertices, np.float64), np.ascontiguousarray(faces, np.int64)):
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def cached_prepared_mesh(vertices, faces, name, where: str, file: str):
    """:func:`apo_kb.geometry.shapes.prepared_mesh`, from the cache when made before."""
    if not cache_enabled():
        return prepared_mesh(vertices, faces, name, where, file)
    return _cached(_key(vertices, faces, name), lambda: prepared_mesh(vertices, faces, name, where, file))


def cached_prepared_step(data: bytes, part, scale: float, name, make):
    """A STEP part prepared (``make()``, :func:`apo_kb.geometry.shapes.prepared_step`
    of the file read), from the cache when made before: keyed by the file's bytes,
    the part, the scale and the name, a warm load never imports OpenCASCADE."""
    if not cache_enabled():
        return make()
    h = hashlib.sha256(f"{_FORMAT} step {__version__} {code_digest(*_CODE, *_STEP_CODE)} {part!r} "
                       f"{float(scale)!r} {name!r}".encode())
    h.update(data)
    return _cached(h.hexdigest(), make)


def _cached(key, make):
    path = cache_dir() / f"{_FORMAT}-{key[:40]}.npz"
    found = _read(path, key)
    if found is not None:
        return found
    made = make()
    _write(path, key, made)
    return made


def _surface_json(srf) -> dict:
    def plain(v):
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, np.generic):
            return v.item()
        return v
    return {"kind": srf.kind, "convex": bool(srf.convex), "name": srf.name,
            "params": {k: plain(v) for k, v in srf.params.items()}}


def _surface(blob, index) -> GlobalSurface:
    params = {k: (np.asarray(v, float) if k in _VECTORS else v) for k, v in blob["params"].items()}
    for k in _VECTORS:
        if k in params and (params[k].shape != (3,) or not np.isfinite(params[k]).all()):
            raise ValueError(f"a surface's {k} is not three finite numbers")
    return GlobalSurface(index, str(blob["kind"]), params, convex=bool(blob["convex"]), name=blob["name"])


def _read(path, key):
    z = read_entry(path, key)
    if z is None:
        return None
    try:
        v, f, owner = np.asarray(z["vertices"], float), np.asarray(z["faces"], np.int64), \
            np.asarray(z["owner"], np.int64)
        meta = json.loads(str(z["meta"]))
        surfaces = [_surface(b, k) for k, b in enumerate(meta["surfaces"])]
        ok = (v.ndim == 2 and v.shape[1] == 3 and np.isfinite(v).all() and f.ndim == 2 and f.shape[1] == 3
              and len(f) and f.min() >= 0 and f.max() < len(v) and owner.shape == (len(f),)
              and owner.min() >= 0 and owner.max() < len(surfaces))
        if not ok:
            raise ValueError("its arrays do not make a mesh")
        return v, f, surfaces, owner, str(meta["repair"])
    except (ValueError, KeyError, TypeError) as exc:
        log.debug("ignoring the cache entry %s: %s", path.name, exc)
        return None


def _write(path, key, made) -> None:
    v, f, surfaces, owner, repair = made
    meta = json.dumps({"surfaces": [_surface_json(s) for s in surfaces], "repair": repair})
    write_entry(path, key, vertices=v, faces=f, owner=np.asarray(owner), meta=np.array(meta))
