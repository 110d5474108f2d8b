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
import stat
import tempfile
from pathlib import Path

from ..errors import InputError

__all__ = ["check_output", "write_file", "write_output_set"]

log = logging.getLogger("apo_kb.files")


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


#: Longest output path accepted, and longest name in it (Linux's PATH_MAX and NAME_MAX).
MAX_PATH_CHARS, MAX_NAME_BYTES = 4096, 255


def _shown(path) -> str:
    text = str(path)
    return text if len(text) <= 120 else text[:60] + f"...({len(text)} characters)"


def check_output(path, kind: str = "folder", suffixes=(), option: str = "") -> Path:
    """Check, before any work, that ``path`` can be written as a ``kind``
    (``"folder"`` or ``"file"``, ending in one of ``suffixes`` if given): its
    length, what is there now, and that its nearest existing folder takes a
    new entry (tried, and removed again). ``option`` (``--out``) names it in
    messages.

    Returns
    -------
    Path
        The path to write: a symbolic link's target, so that the link stays.
    """
    text = str(path)
    name = f"{option} {_shown(path)}" if option else _shown(path)
    if len(text) > MAX_PATH_CHARS or any(len(part.encode("utf-8", "surrogateescape")) > MAX_NAME_BYTES
                                         for part in Path(text).parts):
        raise InputError(f"{name}: expected a path of at most {MAX_PATH_CHARS} characters and names "
                         f"of at most {MAX_NAME_BYTES} bytes; found {len(text)} characters")
    target = Path(text)
    if suffixes and target.suffix.lower() not in suffixes:
        raise InputError(f"{name}: expected a file name ending in {' or '.join(suffixes)}; "
                         f"found {target.suffix or 'no suffix'!r}")
    if target.is_symlink() and not target.exists():
        raise InputError(f"{name}: expected a {kind} to write or none; found a link to nothing")
    target = _real(target)
    if target.exists():
        if kind == "folder" and not target.is_dir():
            raise InputError(f"{name}: expected a folder for the outputs; found a file")
        if kind == "file" and not (target.is_file()):
            found = "a folder" if target.is_dir() else "something that is not a file"
            raise InputError(f"{name}: expected a file to write; found {found}")
    here = target.parent if kind == "file" or target.exists() else target
    while not here.exists() and here != here.parent:  # missing folders above an output are made
        here = here.parent
    if not here.is_dir():
        raise InputError(f"{name}: expected a folder above it; found {_shown(here)}, which is not one")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".apo-kb-check-", dir=here))
    except OSError as exc:
        raise InputError(f"{name}: cannot write there: {_reason(exc)}") from None
    return target


def _clear_leftovers(target: Path) -> None:
    """Remove the partial and previous sets of writers that were killed: their
    process no longer runs."""
    head = f".{target.name}."
    try:
        entries = [e for e in target.parent.iterdir() if e.name.startswith(head)]
    except OSError:
        return
    for entry in entries:
        kind, _, pid = entry.name[len(head):].rpartition("-")
        if kind in ("partial", "previous") and pid.isdigit() and not _running(int(pid)):
            _discard(entry)


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:   # another user's process
        return True
    return True


def _real(path) -> Path:
    """A link's target (the link is kept and written through), else the path."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def write_file(path, text) -> None:
    """Write ``text`` (or bytes) to ``path`` whole: into a temporary file beside
    it, then renamed. A link is written through; an existing file keeps its mode."""
    path = _real(path)
    if path.is_dir():
        raise InputError(f"{path}: expected a file to write; found a folder")
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _clear_leftovers(path)
        if isinstance(text, bytes):
            tmp.write_bytes(text)
        else:
            tmp.write_text(text, encoding="utf-8")
        if path.exists():
            os.chmod(tmp, stat.S_IMODE(path.stat().st_mode))
        os.replace(tmp, path)
    except OSError as exc:
        _discard(tmp)
        raise InputError(f"{path}: cannot write: {_reason(exc)}") from None


def write_output_set(folder, files: dict) -> list[str]:
    """Write ``files`` (name -> text, or bytes) into ``folder`` as one set.

    Files already in the folder that the set does not name are kept, and so
    are the folder's mode and a link to it (the set is written where it points).

    Returns
    -------
    list of str
        The names written.
    """
    target = _real(folder)
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: expected a folder for the outputs; found a file")
    parent = target.parent
    tmp = parent / f".{target.name}.partial-{os.getpid()}"
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _clear_leftovers(target)
        _discard(tmp)
        tmp.mkdir()
        if target.is_dir():
            os.chmod(tmp, stat.S_IMODE(target.stat().st_mode))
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
