"""The items of a batch: the demonstrations and recordings under the given
paths, each with a stable name and the digest of its inputs.

A path is a demonstration file (YAML with ``kind: demonstration``), a recording
folder (holding ``recording.json``), a list file (any other file: one path a
line, relative to the list, ``#`` starts a comment) or a folder, searched for
the other two: a recording folder is an item and is not searched further, and
a folder with scenes but no demonstration file is an item when it is given
itself. Links to folders are not followed, so a loop of links ends the search.
"""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..errors import InputError

__all__ = ["Item", "find_items", "digest_of", "KINDS"]

#: Which items each command takes.
KINDS = {"run": ("demonstration", "recording"), "observe": ("recording",), "record": ("demonstration",),
         "simulate": ("demonstration",)}

#: Most entries a search looks at, and most items a batch holds.
MAX_ENTRIES, MAX_ITEMS = 1_000_000, 100_000

_DEMONSTRATION = re.compile(rb"^kind:\s*['\"]?demonstration['\"]?\s*(#.*)?$", re.MULTILINE)
_YAML = (".yaml", ".yml")
#: Folders a search skips: a recording's truth is for evaluation, never an input.
_SKIP = {"truth", "__pycache__", "node_modules"}


@dataclass(frozen=True)
class Item:
    """One demonstration or recording of a batch.

    Attributes
    ----------
    name : str
        Unique and stable: the path below the folder the search started from,
        without ``.yaml``, a ``demonstration.yaml`` named by its folder
        (``data/castle_07``, ``data/more/bar.demonstration``); the item's outputs
        go to ``OUT/items/NAME/``.
    path : str
        What the command is given.
    kind : str
        ``demonstration`` or ``recording``.
    """

    name: str
    path: str
    kind: str


def _is_demonstration(path: Path) -> bool:
    if path.suffix not in _YAML or not path.is_file():
        return False
    with open(path, "rb") as fh:
        return bool(_DEMONSTRATION.search(fh.read(1 << 16)))


def _kind_of(path: Path) -> str | None:
    if path.is_dir() and (path / "recording.json").is_file():
        return "recording"
    if _is_demonstration(path):
        return "demonstration"
    return None


def _search(top: Path, budget: list, exclude: str | None) -> list:
    """(path, kind) of every item below the folder ``top``, in name order
    (the folder ``exclude``, a batch's own outputs, is not searched)."""
    found, stack = [], [top]
    while stack:
        folder = stack.pop()
        try:
            entries = sorted(os.scandir(folder), key=lambda e: e.name, reverse=True)
        except OSError as exc:
            raise InputError(f"{folder}: cannot read the folder: {exc.strerror}") from None
        budget[0] += len(entries)
        if budget[0] > MAX_ENTRIES:
            raise InputError(f"expected at most {MAX_ENTRIES:,} files and folders below the batch's paths; "
                             f"found more below {top}")
        for e in entries:
            if e.name.startswith(".") or e.name in _SKIP:
                continue
            p = Path(e.path)
            if e.is_dir(follow_symlinks=False):
                if exclude and os.path.realpath(p) == exclude:
                    continue
                if (p / "recording.json").is_file():
                    found.append((p, "recording"))
                else:
                    stack.append(p)
            elif e.name.endswith(_YAML) and _is_demonstration(p):
                found.append((p, "demonstration"))
    return sorted(found, key=lambda f: str(f[0]))


def _list_file(path: Path) -> list[Path]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: expected a list of paths, one a line; cannot read it ({exc})") from None
    out = []
    for k, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        p = (path.parent / line) if not os.path.isabs(line) else Path(line)
        if not os.path.lexists(p):
            raise InputError(f"expected a demonstration or recording; found no such path {line!r}", str(path), k, 1)
        out.append(p)
    return out


def _candidates(path: Path, budget: list, exclude: str | None = None) -> list:
    """(path, kind, root) of the items a path given to the batch names."""
    if not os.path.lexists(path):
        raise InputError(f"expected a demonstration, a recording, a folder or a list file; found no such path "
                         f"{str(path)!r}")
    # a/demonstration.yaml is named by its folder, as a search below a/.. names it
    root = path.parent.parent if path.stem == "demonstration" and path.suffix in _YAML else path.parent
    kind = _kind_of(path)
    if kind:
        return [(path, kind, root)]
    if path.is_file():
        if path.suffix in _YAML:
            raise InputError(f"{path}: expected a demonstration file (kind: demonstration) or a list of paths; "
                             "found a YAML file of another kind")
        return [(p, k, r) for listed in _list_file(path) for p, k, r in _candidates(listed, budget, exclude)]
    found = [(p, k, root) for p, k in _search(path, budget, exclude)]
    if not found and any(e.suffix in _YAML for e in path.iterdir()):   # a folder of scenes, named itself
        found = [(path, "demonstration", root)]
    return found


def _name(path: Path, root: Path, kind: str) -> str:
    rel = Path(os.path.relpath(path, root))
    if kind == "demonstration" and rel.suffix in _YAML:   # a/demonstration.yaml is a; a/b.yaml is a/b
        rel = rel.parent if rel.stem == "demonstration" and rel.parent.parts else rel.with_suffix("")
    parts = [p for p in rel.parts if p not in ("..", ".")] or [path.name]
    return "/".join(parts)


def find_items(paths, command: str, exclude=None) -> list[Item]:
    """The items of ``command`` (``run``, ``observe``, ``record``, ``simulate``)
    under ``paths``, each once, in the order the paths give them; the folder
    ``exclude`` (the batch's outputs) is not searched.

    Raises
    ------
    InputError
        A path that does not exist, a list line that names none, a batch with
        no item, or an item the command cannot take.
    """
    if command not in KINDS:
        raise InputError(f"expected a batch command, one of {', '.join(KINDS)}; found {command!r}")
    budget, items, seen, names = [0], [], set(), set()
    exclude = os.path.realpath(exclude) if exclude else None
    for given in paths:
        for p, kind, root in _candidates(Path(given), budget, exclude):
            key = os.path.realpath(p)
            if key in seen:
                continue
            if kind not in KINDS[command]:
                raise InputError(f"{p}: expected a {' or a '.join(KINDS[command])} for 'batch {command}'; "
                                 f"found a {kind}")
            seen.add(key)
            name, n = _name(p, root, kind), 2
            base = name
            while name in names:
                name, n = f"{base}-{n}", n + 1
            names.add(name)
            items.append(Item(name, str(p), kind))
            if len(items) > MAX_ITEMS:
                raise InputError(f"expected at most {MAX_ITEMS:,} items in one batch; found more")
    if not items:
        raise InputError(f"expected at least one {' or '.join(KINDS[command])} under {', '.join(map(str, paths))}; "
                         "found none")
    return items


def _files(item: Item) -> list[Path]:
    """The files an item's command reads: its folder (a demonstration's scenes
    and meshes sit beside it), a recording's but its truth."""
    p = Path(item.path)
    top = p if p.is_dir() else p.parent
    out, stack = [], [top]
    while stack:
        folder = stack.pop()
        for e in os.scandir(folder):
            if e.is_dir(follow_symlinks=False):
                if not e.name.startswith(".") and e.name not in _SKIP:
                    stack.append(Path(e.path))
            elif e.is_file():
                out.append(Path(e.path))
    return sorted(out)


def digest_of(item: Item, settings: str) -> str:
    """The digest of an item's inputs: its files' names and contents, the
    apo_kb version and ``settings`` (the command, its options, the knowledge's digest)."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"{__version__}\n{settings}\n".encode())
    p = Path(item.path)
    top = p if p.is_dir() else p.parent
    h.update(f"{os.path.relpath(p, top)}\n".encode())
    for f in _files(item):
        h.update(f"{f.relative_to(top).as_posix()}\0".encode())
        with open(f, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
        h.update(b"\0")
    return h.hexdigest()
