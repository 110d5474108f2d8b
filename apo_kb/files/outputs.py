"""Writing output files: whole files, and whole sets of files.

A set of outputs (``program.txt``, ``program.json``, ``steps.json``) is written
into a temporary folder beside the target and renamed into place, so that an
interruption leaves either the previous outputs or the new ones, never a mix.
Every OS error becomes one :class:`~apo_kb.errors.InputError` naming the path.
"""

from __future__ import annotations

import logging
import os
import shutil
from pathlib import Path

from ..errors import InputError

__all__ = ["write_file", "write_output_set"]

log = logging.getLogger("apo_kb.files")


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def write_file(path, text) -> None:
    """Write ``text`` (or bytes) to ``path`` whole: into a temporary file beside it, then renamed."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: expected a file to write; found a folder")
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    try:
        if isinstance(text, bytes):
            tmp.write_bytes(text)
        else:
            tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        _discard(tmp)
        raise InputError(f"{path}: cannot write: {_reason(exc)}") from None


def write_output_set(folder, files: dict) -> list[str]:
    """Write ``files`` (name -> text, or bytes) into ``folder`` as one set.

    Files already in the folder that the set does not name are kept.

    Returns
    -------
    list of str
        The names written.
    """
    target = Path(folder)
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: expected a folder for the outputs; found a file")
    parent = target.parent
    tmp = parent / f".{target.name}.partial-{os.getpid()}"
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _discard(tmp)
        tmp.mkdir()
        for name, content in files.items():
            if isinstance(content, bytes):   # pictures: frames, an animation
                (tmp / name).write_bytes(content)
            else:
                (tmp / name).write_text(content, encoding="utf-8")
        if not target.exists():
            os.rename(tmp, target)
            return list(files)
        for entry in target.iterdir():  # keep what the set does not replace
            if entry.name not in files:
                dest = tmp / entry.name
                if entry.is_dir() and not entry.is_symlink():
                    shutil.copytree(entry, dest, symlinks=True)
                else:
                    shutil.copy2(entry, dest, follow_symlinks=False)
        previous = parent / f".{target.name}.previous-{os.getpid()}"
        os.rename(target, previous)
        os.rename(tmp, target)
        shutil.rmtree(previous, ignore_errors=True)
    except OSError as exc:
        _discard(tmp)
        raise InputError(f"{target}: cannot write the outputs: {_reason(exc)}") from None
    return list(files)


def _discard(path: Path) -> None:
    if not os.path.lexists(path):
        return
    try:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink(missing_ok=True)
    except OSError as exc:  # the error that matters is the caller's; this one is only logged
        log.warning("could not remove the partial output %s: %s", path, _reason(exc))
