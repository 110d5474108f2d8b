"""Where apo_kb keeps what it can compute again: one folder, one switch.

``APO_KB_CACHE_DIR``, else ``$XDG_CACHE_HOME/apo_kb``, else ``~/.cache/apo_kb``;
``APO_KB_NO_CACHE=1`` turns the disk cache off. Anyone who can write that folder
can put any entry there, so every user of it checks an entry as it would check
the input it stands for, and computes afresh what does not pass.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_enabled", "cache_dir"]


def cache_enabled() -> bool:
    """Whether the disk cache is on (``APO_KB_NO_CACHE`` unset, empty or 0)."""
    return os.environ.get("APO_KB_NO_CACHE", "") in ("", "0")


def cache_dir() -> Path:
    """The cache folder (it may not exist yet)."""
    if os.environ.get("APO_KB_CACHE_DIR"):
        return Path(os.environ["APO_KB_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "apo_kb"
