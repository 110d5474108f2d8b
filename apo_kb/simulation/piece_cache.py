"""Convex pieces kept on disk by the digest of what made them.

Cutting a CAD gear into its 340 shrunk pieces takes about 20 s of CPU; the same
part in the same cell gives the same pieces. They are kept in the cache folder
(:mod:`apo_kb.files.cache`) under the SHA-256 of the simulated mesh, the cut's
settings, the clearance and the code that cuts it. An entry is checked before it is used (finite
points, within the part's box, the count it says) and computed afresh when it
does not pass: anyone who can write the folder could have put it there.
"""

from __future__ import annotations

import hashlib
import logging

import numpy as np

from .. import __version__
from ..files.cache import cache_dir, cache_enabled, code_digest, read_entry, write_entry

__all__ = ["pieces_key", "cached_pieces"]

log = logging.getLogger("apo_kb.simulation")

#: Bumped when the decomposition changes what it makes.
_FORMAT = "pieces-1"


#: The modules whose code makes an entry.
_CODE = ("apo_kb.simulation.convex", "apo_kb.simulation.gear_pieces", "apo_kb.simulation.bodies",
         "apo_kb.simulation.piece_cache")


def pieces_key(*parts) -> str:
    """The digest of the arrays and numbers that make a part's pieces, and of
    the code that cuts it."""
    h = hashlib.sha256(f"{_FORMAT} {__version__} {code_digest(*_CODE)}".encode())
    for part in parts:
        a = np.ascontiguousarray(np.asarray(part if part is not None else [], dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _file(key: str):
    return cache_dir() / f"{_FORMAT}-{key[:40]}.npz"


def cached_pieces(key: str, box, compute) -> list[np.ndarray]:
    """The pieces of ``key`` from the cache, else ``compute()``'s, then kept.

    Parameters
    ----------
    key : str
        From :func:`pieces_key`.
    box : (2, 3) float
        The part's bounding box with room for its pieces (an entry's points
        must lie inside it).
    compute : callable
        Returns the pieces, a list of (k, 3) float arrays.
    """
    if cache_enabled():
        found = _read(key, np.asarray(box, float))
        if found is not None:
            log.debug("convex pieces from the cache: %d", len(found))
            return found
    pieces = compute()
    if cache_enabled():
        _write(key, pieces)
    return pieces


def _read(key, box):
    z = read_entry(_file(key), key)
    if z is None or "points" not in z or "counts" not in z:
        return None
    points, counts = np.asarray(z["points"], float), np.asarray(z["counts"], np.int64)
    ok = (points.ndim == 2 and points.shape[1] == 3 and counts.ndim == 1 and (counts >= 4).all()
          and int(counts.sum()) == len(points) and np.isfinite(points).all()
          and (points >= box[0]).all() and (points <= box[1]).all())
    if not ok:
        log.debug("ignoring the cache entry %s: its pieces are not this part's", _file(key).name)
        return None
    return np.split(points, np.cumsum(counts)[:-1])


def _write(key, pieces) -> None:
    write_entry(_file(key), key, points=np.vstack(pieces), counts=np.array([len(q) for q in pieces], dtype=np.int64))
