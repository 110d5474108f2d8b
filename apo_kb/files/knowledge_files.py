"""The one loader of knowledge: find the YAML files, check them, build the objects.

Knowledge comes from the shipped folders (``task_models/`` and
``surface_rules/``, installed as package data), from the folders in the
``APO_KB_PATH`` environment variable (separated like ``PATH``), and from paths
given by the caller (``--kb`` on the command line). Every ``*.yaml`` file below
a folder is read; its top-level ``kind`` says what it holds.

:func:`load_kb` is cached at two levels. In the process, a knowledge base is kept
by its files' contents. Below that, each file that passed its schema is kept as
parsed data with positions, by the SHA-256 of its bytes: for the shipped files in
a snapshot inside the package (``builtin_snapshot.json``, rebuilt with
``python -m apo_kb.files.snapshot``), for others on disk (in ``APO_KB_CACHE_DIR``,
else ``$XDG_CACHE_HOME/apo_kb``, else ``~/.cache/apo_kb``; ``APO_KB_NO_CACHE=1``
turns the disk cache off). A hit skips YAML parsing and the schema check, so a
command-line query never imports jsonschema; the cross-checks run on every load.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import os
from pathlib import Path

from .. import __version__
from ..errors import KnowledgeError, ValidationFailed
from ..knowledge.build import build_kb
from ..knowledge.model import KnowledgeBase
from .cache import cache_dir, cache_enabled
from .reading import read_bytes

__all__ = ["knowledge_files", "builtin_dirs", "load_kb", "validate", "read_documents", "clear_cache"]

log = logging.getLogger("apo_kb.knowledge")

_MEMO: dict[str, KnowledgeBase] = {}
_CACHE_FORMAT = 1


def builtin_dirs() -> list[Path]:
    """The shipped knowledge folders.

    In an installed wheel they are package data (``apo_kb/task_models``,
    ``apo_kb/surface_rules``); in a source checkout or an editable install they
    are the repository's top-level folders of the same names.
    """
    package = Path(__file__).resolve().parent.parent
    out = []
    # package data in a wheel, the repository's top-level folders in a checkout
    for name in ("task_models", "surface_rules", "grippers"):
        for base in (package, package.parent):
            if (base / name).is_dir():
                out.append(base / name)
                break
        else:
            raise KnowledgeError(f"the shipped knowledge folder {name}/ is missing next to "
                                 f"{package}; reinstall apo-kb")
    return out


def knowledge_files(paths=None, builtin: bool = True) -> list[Path]:
    """Every knowledge file the sources name, in a stable order.

    Parameters
    ----------
    paths : iterable of path-like, optional
        Extra files or folders.
    builtin : bool
        Include the shipped knowledge.

    Raises
    ------
    KnowledgeError
        For a path that does not exist, or a folder without YAML files.
    """
    sources: list[Path] = list(builtin_dirs()) if builtin else []
    env = os.environ.get("APO_KB_PATH", "")
    sources += [Path(p) for p in env.split(os.pathsep) if p.strip()]
    sources += [Path(p) for p in (paths or [])]
    files: list[Path] = []
    for src in sources:
        try:
            kind = "file" if src.is_file() else "folder" if src.is_dir() else None
        except OSError:  # a name too long, a loop of links: no path that can be used
            kind = None
        if kind == "file":
            files.append(src)
        elif kind == "folder":
            found = _yaml_files(src)
            if not found:
                raise KnowledgeError("expected a knowledge folder with *.yaml files; found none",
                                     file=str(src))
            files.extend(found)
        else:
            raise KnowledgeError("expected a knowledge file or folder; found no such path",
                                 file=str(src))
    seen, unique = set(), []
    for f in files:
        key = f.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(f)
    return unique


#: Most entries (files and folders) walked in one knowledge folder: a hundred
#: times the shipped knowledge; ``APO_KB_PATH=/`` must end in a message, not a walk of the disk.
MAX_FOLDER_ENTRIES = 10_000


def _yaml_files(folder: Path) -> list[Path]:
    """The YAML files below ``folder``, sorted: links that lead out of it are not
    part of it, links to folders are not followed, and the walk is bounded."""
    root = folder.resolve()
    found, seen = [], 0
    for here, dirs, names in os.walk(folder):
        dirs.sort()
        seen += len(dirs) + len(names)
        if seen > MAX_FOLDER_ENTRIES:
            raise KnowledgeError(f"expected a knowledge folder of at most {MAX_FOLDER_ENTRIES} files and folders; "
                                 "found more (name the folder of your YAML files)", file=str(folder))
        for name in names:
            p = Path(here) / name
            if p.suffix in (".yaml", ".yml") and p.is_file() and p.resolve().is_relative_to(root):
                found.append(p)
    return sorted(found)


def read_documents(files, use_cache: bool = True):
    """Read and schema-check files: ``(documents, problems)``.

    A file whose content is in the snapshot or the disk cache is taken from
    there; it passed its schema when it was stored.
    """
    # jsonschema and the YAML parser only when some file is not cached: a
    # command-line query on the shipped knowledge imports neither.
    from .schema import schema_errors
    from ..knowledge.yaml_source import parse_document

    shipped = [d.resolve() for d in builtin_dirs()]
    docs, problems = [], []
    for f in files:
        try:
            raw = read_bytes(f, "YAML file", cls=KnowledgeError)
        except KnowledgeError as exc:
            problems.append(exc)
            continue
        digest = hashlib.sha256(raw).hexdigest()
        doc = _cached_document(digest, str(f)) if use_cache else None
        if doc is not None:
            doc.shipped = _is_shipped(f, shipped)
            docs.append(doc)
            continue
        try:
            doc = parse_document(raw.decode("utf-8"), str(f))
        except UnicodeDecodeError as exc:
            problems.append(KnowledgeError(f"expected UTF-8 text; found {exc.reason} at byte "
                                           f"{exc.start}", file=str(f)))
            continue
        except KnowledgeError as exc:
            problems.append(exc)
            continue
        errs = schema_errors(doc)
        problems.extend(errs)
        if not errs:
            doc.shipped = _is_shipped(f, shipped)
            docs.append(doc)
            if use_cache:
                _store_document(digest, doc)
    return docs, problems


def validate(paths=None, builtin: bool = True) -> list[KnowledgeError]:
    """Every problem in the knowledge the sources name, in file order.

    Schema problems of each file, then the cross-checks of
    :mod:`apo_kb.kb.checks` over the files that passed their schema. Never
    raises for a problem in the knowledge; returns an empty list when all is well.
    Always parses and checks the files afresh (no cache).
    """
    try:
        files = knowledge_files(paths, builtin)
    except KnowledgeError as exc:
        return [exc]
    return _check(files, use_cache=False)[2]


def _check(files, use_cache: bool = True):
    """Read, schema-check, build and cross-check: ``(kb, docs, problems)``."""
    from ..knowledge.checks import cross_check
    from ..reasoning.vocabulary import vocabulary

    docs, problems = read_documents(files, use_cache=use_cache)
    kb, build_problems = build_kb(docs)
    problems += build_problems
    problems += cross_check(kb, vocabulary(), complete=not problems)
    return kb, docs, _sorted(problems)


def _is_shipped(path, shipped) -> bool:
    p = Path(path).resolve()
    return any(p.is_relative_to(d) for d in shipped)


def _sorted(problems):
    """In file order, each problem once (a list reused through a YAML alias
    would otherwise report its problem once per use)."""
    seen, out = set(), []
    for e in problems:
        if str(e) not in seen:
            seen.add(str(e))
            out.append(e)
    return sorted(out, key=lambda e: (e.file or "", e.line or 0, e.column or 0))


def load_kb(paths=None, builtin: bool = True, use_cache: bool = True) -> KnowledgeBase:
    """Load, check and build the knowledge base.

    Parameters
    ----------
    paths : iterable of path-like, optional
        Extra knowledge files or folders (added to the shipped knowledge unless
        ``builtin`` is false).
    builtin : bool
        Include the shipped knowledge.
    use_cache : bool
        Use the in-process cache, the snapshot and the disk cache.

    Returns
    -------
    KnowledgeBase

    Raises
    ------
    ValidationFailed
        With every problem found, each ``file:line:col: message``.
    """
    files = knowledge_files(paths, builtin)
    key = None
    if use_cache:
        h = hashlib.sha256()
        for f in files:
            st = f.stat()
            h.update(f"{f.resolve()}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
        key = h.hexdigest()
        if key in _MEMO:
            return _MEMO[key]
    kb, docs, problems = _check(files, use_cache=use_cache)
    if problems:
        raise ValidationFailed(problems)
    if key is not None:
        _MEMO[key] = kb
    log.debug("knowledge base: %d models, %d macros from %d files",
              len(kb.models), len(kb.macros), len(files))
    return kb


def clear_cache() -> None:
    """Forget the in-process cache (the document caches are keyed by content)."""
    _MEMO.clear()






















# ----------------------------------------------------------------------------------
# document caches: the shipped snapshot and the disk cache, keyed by content

SNAPSHOT = Path(__file__).with_name("builtin_snapshot.json")


@functools.cache
def _snapshot() -> dict:
    try:
        blob = json.loads(SNAPSHOT.read_text("utf-8"))
    except (OSError, ValueError):
        return {}
    if blob.get("format") != _CACHE_FORMAT or blob.get("version") != __version__:
        return {}
    return blob.get("documents", {})


def _cache_file(digest: str) -> Path:
    return cache_dir() / f"doc-{__version__}-{_CACHE_FORMAT}-{digest[:40]}.json"


def _cached_document(digest: str, path: str):
    from ..knowledge.yaml_source import Document

    blob = _snapshot().get(digest)
    if blob is not None:
        return Document.from_json(blob, path=path)
    if not cache_enabled() or not _cache_file(digest).exists():
        return None
    # An entry on disk is checked like the file it stands for: anyone who can
    # write the cache folder could have put it there.
    from .schema import schema_errors

    try:
        blob = json.loads(read_bytes(_cache_file(digest), "cache entry", cls=KnowledgeError))
        if blob.get("digest") != digest:
            raise ValueError("it was made for other content")
        doc = Document.from_json(blob, path=path)
    except (KnowledgeError, ValueError, TypeError, KeyError, AttributeError) as exc:
        log.debug("ignoring the cache entry for %s: %s", path, exc)
        return None
    if schema_errors(doc):
        log.debug("ignoring the cache entry for %s: it does not pass its schema", path)
        return None
    return doc


def _store_document(digest: str, doc) -> None:
    if not cache_enabled() or digest in _snapshot():
        return
    target = _cache_file(digest)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps(doc.to_json() | {"digest": digest}), "utf-8")
        os.replace(tmp, target)
    except OSError as exc:
        log.debug("cache entry for %s not written to %s: %s", doc.path, target.parent, exc)
