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
``python -m apo_kb.kb.snapshot``), for others on disk (in ``APO_KB_CACHE_DIR``,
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
from .model import (CurvatureClass, CurvatureRules, KnowledgeBase, Macro, Mate, MatingEntry,
                    MatingTable, MechanicalProperty, Primitive, Slot, TaskModel, Where)

__all__ = ["knowledge_files", "builtin_dirs", "load_kb", "validate", "read_documents", "clear_cache"]

log = logging.getLogger("apo_kb.kb")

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
    for name in ("task_models", "surface_rules"):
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
        if src.is_file():
            files.append(src)
        elif src.is_dir():
            found = sorted(p for p in src.rglob("*") if p.suffix in (".yaml", ".yml") and p.is_file())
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


def read_documents(files, use_cache: bool = True):
    """Read and schema-check files: ``(documents, problems)``.

    A file whose content is in the snapshot or the disk cache is taken from
    there; it passed its schema when it was stored.
    """
    from .schema import schema_errors
    from .yamlsource import parse_document

    docs, problems = [], []
    for f in files:
        try:
            raw = f.read_bytes()
        except FileNotFoundError:
            problems.append(KnowledgeError("expected a YAML file; found no such file", file=str(f)))
            continue
        except OSError as exc:
            problems.append(KnowledgeError(f"cannot read the file: {exc}", file=str(f)))
            continue
        digest = hashlib.sha256(raw).hexdigest()
        doc = _cached_document(digest, str(f)) if use_cache else None
        if doc is not None:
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
    from .checks import cross_check

    docs, problems = read_documents(files, use_cache=use_cache)
    kb, build_problems = build_kb(docs)
    problems += build_problems
    problems += cross_check(kb, docs, complete=not problems)
    return kb, docs, _sorted(problems)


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
# building objects from documents


def build_kb(docs) -> tuple[KnowledgeBase, list[KnowledgeError]]:
    """Objects from schema-valid documents, with duplicate and singleton checks.

    A user's definition replaces a shipped one of the same id (and a user's
    curvature-class file or mating table the shipped one); two definitions of
    one id among the user's files, or among the shipped ones, are an error.
    """
    kb = KnowledgeBase()
    problems: list[KnowledgeError] = []
    shipped = [d.resolve() for d in builtin_dirs()]
    # Shipped files first, so that a user's file always comes after what it replaces.
    order = sorted(docs, key=lambda d: not _is_shipped(d.path, shipped))
    for doc in order:
        doc.shipped = _is_shipped(doc.path, shipped)
        kb.sources.append(doc.path)
        problems += _BUILDERS[doc.data["kind"]](kb, doc)
    return kb, problems


def _is_shipped(path: str, shipped) -> bool:
    p = Path(path).resolve()
    return any(p.is_relative_to(d) for d in shipped)


def _add(kb, table: dict, key, obj, doc, path, what) -> list[KnowledgeError]:
    """Put ``obj`` in ``table`` unless it clashes; a user's replaces a shipped one."""
    old = table.get(key)
    if old is not None:
        if getattr(doc, "shipped", False) or old.where.file not in kb.shipped_files:
            return [_dup(doc, path, what, key, old.where)]
        log.info("%s %r from %s replaces the shipped one (%s)", what, key, _where(doc, path), old.where)
    table[key] = obj
    if getattr(doc, "shipped", False):
        kb.shipped_files.add(doc.path)
    return []


def _where(doc, path=()) -> Where:
    line, col = doc.where(path)
    return Where(doc.path, line, col)


def _dup(doc, path, what, ident, first: Where) -> KnowledgeError:
    return doc.error(f"expected each {what} id once; found {ident!r} again (first at {first})",
                     path)


def _build_models(kb, doc):
    problems = []
    for i, m in enumerate(doc.data.get("models", [])):
        path = ("models", i)
        slots = []
        for j, s in enumerate(m["slots"]):
            sp = path + ("slots", j)
            fw = None
            if "formula" in s:
                line, col = doc.where(sp + ("formula",))
                style = doc.styles.get(sp + ("formula",))
                if col is not None and style in ("'", '"'):
                    col += 1
                fw = Where(doc.path, line, col)
            slots.append(Slot(symbol=s["symbol"], name=s["name"], type=s["type"],
                              meaning=s["meaning"], observe=s.get("observe"),
                              formula=None if "formula" not in s else str(s["formula"]),
                              where=_where(doc, sp), formula_where=fw))
        model = TaskModel(id=m["id"], from_=m["from"], to=m["to"], family=m["family"],
                          macro=m["macro"], slots=slots, priority=m.get("priority", 0),
                          description=m.get("description", ""),
                          conditions=[dict(c) for c in m.get("conditions", [])],
                          where=_where(doc, path))
        problems += _add(kb, kb.models, model.id, model, doc, path + ("id",), "task model")
    return problems


def _build_macros(kb, doc):
    problems = []
    for i, p in enumerate(doc.data.get("primitives", [])):
        path = ("primitives", i)
        prim = Primitive(id=p["id"], arguments=[dict(a) for a in p["arguments"]],
                         description=p.get("description", ""), where=_where(doc, path))
        problems += _add(kb, kb.primitives, prim.id, prim, doc, path + ("id",), "primitive")
    for i, m in enumerate(doc.data.get("macros", [])):
        path = ("macros", i)
        step_where = []
        for j, step in enumerate(m["steps"]):
            w = {}
            for k in step:
                line, col = doc.where(path + ("steps", j, k))
                style = doc.styles.get(path + ("steps", j, k))
                if col is not None and style in ("'", '"'):
                    col += 1
                w[k] = Where(doc.path, line, col)
            step_where.append(w)
        macro = Macro(id=m["id"], parameters=list(m["parameters"]),
                      steps=[dict(s) for s in m["steps"]], description=m.get("description", ""),
                      where=_where(doc, path), step_where=step_where)
        problems += _add(kb, kb.macros, macro.id, macro, doc, path + ("id",), "macro")
    return problems


def _singleton(kb, doc, attr, what):
    existing = getattr(kb, attr)
    if existing is None:
        return []
    if not getattr(doc, "shipped", False) and existing.where.file in kb.shipped_files:
        log.info("%s %s replaces the shipped one (%s)", what, doc.path, existing.where.file)
        return []
    return [doc.error(f"expected one {what} in the knowledge base; found a second one "
                      f"(first at {existing.where})", ("kind",))]


def _build_curvature(kb, doc):
    problems = _singleton(kb, doc, "curvature", "curvature-class file")
    if problems:
        return problems
    d = doc.data
    classes = {}
    for i, c in enumerate(d["classes"]):
        if c["id"] in classes:
            problems.append(_dup(doc, ("classes", i, "id"), "curvature class", c["id"],
                                 _where(doc, ("classes",))))
            continue
        classes[c["id"]] = CurvatureClass(c["id"], c["name"], c["gaussian"], c["mean"],
                                          c.get("example", ""))
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    kb.curvature = CurvatureRules(float(d["zero_tolerance"]["gaussian"]),
                                  float(d["zero_tolerance"]["mean"]), classes, _where(doc))
    return problems


def _build_mating(kb, doc):
    problems = _singleton(kb, doc, "mating", "mating table")
    if problems:
        return problems
    entries = {}
    for i, e in enumerate(doc.data["entries"]):
        key = (e["manipulated"], e["environment"])
        w = _where(doc, ("entries", i))
        if key in entries:
            problems.append(doc.error(f"expected each pair once in the mating table; found "
                                      f"{key[0]}-{key[1]} again (first at {entries[key].where})",
                                      ("entries", i)))
            continue
        entries[key] = MatingEntry(e["manipulated"], e["environment"], e["contact"],
                                   tuple(e.get("relations", ())), bool(e.get("equal_curvature", False)),
                                   e.get("otherwise", "plain"), e.get("note", ""), w)
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    kb.mating = MatingTable(entries, _where(doc))
    return problems


def _build_mechanical(kb, doc):
    problems = []
    for i, p in enumerate(doc.data.get("properties", [])):
        path = ("properties", i)
        prop = MechanicalProperty(p["id"], tuple(p["surface_classes"]),
                                  {q["name"]: dict(q) for q in p["parameters"]},
                                  p.get("description", ""), _where(doc, path))
        problems += _add(kb, kb.properties, prop.id, prop, doc, path + ("id",), "mechanical property")
    for i, m in enumerate(doc.data.get("mates", [])):
        path = ("mates", i)
        mate = Mate(m["id"], tuple(m["between"]), [dict(e) for e in m["equal"]],
                    m.get("description", ""), _where(doc, path))
        problems += _add(kb, kb.mates, mate.id, mate, doc, path + ("id",), "mate")
    return problems


_BUILDERS = {
    "task_models": _build_models,
    "macros": _build_macros,
    "curvature_classes": _build_curvature,
    "mating_table": _build_mating,
    "mechanical_properties": _build_mechanical,
}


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


def _cache_enabled() -> bool:
    return os.environ.get("APO_KB_NO_CACHE", "") in ("", "0")


def _cache_dir() -> Path:
    if os.environ.get("APO_KB_CACHE_DIR"):
        return Path(os.environ["APO_KB_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "apo_kb"


def _cache_file(digest: str) -> Path:
    return _cache_dir() / f"doc-{__version__}-{_CACHE_FORMAT}-{digest[:40]}.json"


def _cached_document(digest: str, path: str):
    from .yamlsource import Document

    blob = _snapshot().get(digest)
    if blob is None and _cache_enabled():
        try:
            blob = json.loads(_cache_file(digest).read_text("utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            log.debug("ignoring unreadable cache entry for %s: %s", path, exc)
            return None
    if blob is None:
        return None
    return Document.from_json(blob, path=path)


def _store_document(digest: str, doc) -> None:
    if not _cache_enabled() or digest in _snapshot():
        return
    target = _cache_file(digest)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps(doc.to_json()), "utf-8")
        os.replace(tmp, target)
    except OSError as exc:
        log.debug("cache entry for %s not written to %s: %s", doc.path, target.parent, exc)
