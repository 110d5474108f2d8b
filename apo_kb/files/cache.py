"""Where apo_kb keeps what it can compute again: one folder, one switch.

``APO_KB_CACHE_DIR``, else ``$XDG_CACHE_HOME/apo_kb``, else ``~/.cache/apo_kb``;
``APO_KB_NO_CACHE=1`` turns the disk cache off. Anyone who can write that folder
can put any entry there, so every user of it checks an entry as it would check
the input it stands for, and computes afresh what does not pass.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import logging
import os
import zipfile
from pathlib import Path

__all__ = ["cache_enabled", "cache_dir", "code_digest", "read_entry", "write_entry"]

log = logging.getLogger("apo_kb.files")


def cache_enabled() -> bool:
    """Whether the disk cache is on (``APO_KB_NO_CACHE`` unset, empty or 0)."""
    return os.environ.get("APO_KB_NO_CACHE", "") in ("", "0")


def cache_dir() -> Path:
    """The cache folder (it may not exist yet)."""
    if os.environ.get("APO_KB_CACHE_DIR"):
        return Path(os.environ["APO_KB_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "apo_kb"


@functools.lru_cache(maxsize=None)
def code_digest(*modules: str) -> str:
    """The SHA-256 of the named modules' source files: part of an entry's key, so
    that an entry made by other code (an edited checkout, another version) is
    never taken for this code's."""
    h = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        origin = None if spec is None else spec.origin
        h.update(name.encode())
        if origin and os.path.isfile(origin):
            with open(origin, "rb") as f:
                h.update(f.read())
    return h.hexdigest()


def read_entry(path: Path, key: str) -> dict | None:
    """The arrays of the cache entry at ``path`` (a NumPy ``.npz``, no pickles),
    or None when there is none, it cannot be read or it was made for another
    ``key``. The caller still checks the arrays."""
    import numpy as np  # a knowledge query that finds its documents cached must not pay for it

    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        if str(arrays.get("key")) != key:
            raise ValueError("it was made for other content")
        return arrays
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        log.debug("ignoring the cache entry %s: %s", path.name, exc)
        return None


def write_entry(path: Path, key: str, **arrays) -> None:
    """Keep ``arrays`` with ``key`` at ``path`` whole (a temporary file renamed);
    a folder that cannot be written keeps nothing."""
    import numpy as np  # see read_entry

    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "wb") as out:
            np.savez(out, key=np.array(key), **arrays)
        os.replace(tmp, path)
    except OSError as exc:
        log.debug("cache entry not kept in %s: %s", path.parent, exc)
        tmp.unlink(missing_ok=True)
