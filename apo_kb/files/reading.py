"""Reading input files: regular files only, with a size limit, one message for
every path that cannot be used."""

from __future__ import annotations

import json
import os
import stat
import sys
from pathlib import Path

from ..errors import InputError, KnowledgeError
from ..knowledge.yaml_source import MAX_DEPTH, Document, parse_document

__all__ = ["read_bytes", "read_document", "read_json_document", "MAX_FILE_BYTES"]

#: Largest input file read (YAML or mesh), in bytes: far above any real scene,
#: knowledge file or part mesh, far below what would exhaust memory.
MAX_FILE_BYTES = 64 * 1024 * 1024


def read_bytes(path, what: str = "file", cls=InputError, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes.

    A device, a FIFO, a folder, a missing or unreadable path all give the same
    message, so that an error says nothing about paths other than the one named.
    ``-`` is the standard input.
    """
    if str(path) == "-":
        data = sys.stdin.buffer.read(limit + 1)
        if len(data) > limit:
            raise cls(f"expected a {what} of at most {limit} bytes on the standard input; found more", file="-")
        return data
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        raise cls(f"expected a readable {what}; found none that can be used", file=str(path)) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise cls(f"expected a readable {what}; found none that can be used", file=str(path))
        if st.st_size > limit:
            raise cls(f"expected a {what} of at most {limit} bytes; found {st.st_size} bytes",
                      file=str(path))
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            total += len(chunk)
            if total > limit:  # grew while being read
                raise cls(f"expected a {what} of at most {limit} bytes; found more", file=str(path))
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError:
        raise cls(f"expected a readable {what}; found none that can be used", file=str(path)) from None
    finally:
        os.close(fd)


def read_document(path, cls=KnowledgeError) -> Document:
    """Read and parse one YAML file with positions.

    Raises
    ------
    KnowledgeError
        For an unusable file, text that is not UTF-8, a YAML syntax error or a
        duplicate key, located.
    """
    raw = read_bytes(path, "YAML file", cls=cls)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise cls(f"expected UTF-8 text; found {exc.reason} at byte {exc.start}", file=str(path)) from None
    return parse_document(text, str(path))


#: Largest JSON file whose error messages give a line and column: locating
#: re-reads the text as YAML, whose value budget a larger file would exceed.
LOCATED_JSON_BYTES = 2 * 1024 * 1024


class _JsonDocument(Document):
    """A JSON file's data; the positions are found only when an error needs them."""

    def __init__(self, path: str, data, text: str):
        super().__init__(path=path, data=data)
        self._text = text

    def where(self, path=(), key: bool = False):
        if self._text is not None:
            text, self._text = self._text, None
            if len(text) <= LOCATED_JSON_BYTES:
                located = parse_document(text, self.path)
                self.values, self.keys = located.values, located.keys
        return super().where(path, key)


def read_json_document(path, what: str = "JSON file", cls=InputError, limit: int = MAX_FILE_BYTES) -> Document:
    """Read and parse one JSON file (standard JSON: no NaN, no Infinity), nested
    at most as deep as a YAML file may be.

    Large files (a recording of 100,000 frames) are parsed by the standard
    library's JSON reader; a located message costs a second reading, made only
    for an error.
    """
    raw = read_bytes(path, what, cls=cls, limit=limit)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise cls(f"expected UTF-8 text; found {exc.reason} at byte {exc.start}", file=str(path)) from None
    def refuse(name):
        raise ValueError(f"{name}, which JSON does not have")

    deep = cls(f"expected {what} nested at most {MAX_DEPTH} deep; found deeper", file=str(path))
    try:
        data = json.loads(text, parse_constant=refuse)
    except RecursionError:  # the C parser checks its own depth
        raise deep from None
    except ValueError as exc:
        raise cls(f"expected {what} in standard JSON; found {exc}", file=str(path)) from None
    if _depth(data) > MAX_DEPTH:
        raise deep
    return _JsonDocument(str(path), data, text)


def _depth(data, level: int = 0) -> int:
    """How deep lists and mappings nest, counted no further than past MAX_DEPTH."""
    if level > MAX_DEPTH or not isinstance(data, (list, dict)):
        return level
    items = data.values() if isinstance(data, dict) else data
    return max((_depth(v, level + 1) for v in items if isinstance(v, (list, dict))), default=level + 1)
