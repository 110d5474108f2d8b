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
import os
from pathlib import Path

__all__ = ["cache_enabled", "cache_dir", "code_digest"]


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
