"""Rebuild the snapshot of the shipped knowledge: ``python -m apo_kb.files.snapshot``.

The snapshot (``apo_kb/files/builtin_snapshot.json``) holds each shipped knowledge
file as parsed, schema-checked data with positions, keyed by the SHA-256 of its
bytes, so that loading the shipped knowledge needs neither YAML parsing nor
jsonschema. A file edited since is simply not found in it and is parsed as usual;
``tests/files/test_knowledge_files.py`` fails until the snapshot is rebuilt.
"""

from __future__ import annotations

import hashlib
import json
import logging

from .. import __version__
from ..errors import ValidationFailed
from .knowledge_files import _CACHE_FORMAT, SNAPSHOT, builtin_dirs, knowledge_files, read_documents, validate


def build_snapshot() -> dict:
    """The snapshot of the shipped knowledge as it is on disk now."""
    problems = validate(builtin=True)
    if problems:
        raise ValidationFailed(problems)
    files = knowledge_files(builtin=True)
    docs, _ = read_documents(files, use_cache=False)
    roots = [d.parent for d in builtin_dirs()]
    out = {}
    for f, doc in zip(files, docs):
        digest = hashlib.sha256(f.read_bytes()).hexdigest()
        rel = next((str(f.relative_to(r)) for r in roots if f.is_relative_to(r)), f.name)
        out[digest] = doc.to_json(path=rel)
    return {"format": _CACHE_FORMAT, "version": __version__, "documents": out}


log = logging.getLogger("apo_kb.knowledge.snapshot")


def main() -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    try:
        blob = build_snapshot()
    except ValidationFailed as exc:
        log.error("the shipped knowledge has problems; fix them first:\n%s", exc)
        return 2
    SNAPSHOT.write_text(json.dumps(blob, sort_keys=True) + "\n", "utf-8")
    log.info("wrote %s (%d documents)", SNAPSHOT, len(blob["documents"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
