"""Reading input files: regular files only, with a size limit, one message for
every path that cannot be used."""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

from ..errors import InputError, KnowledgeError
from ..knowledge.yaml_source import Document, parse_document

__all__ = ["read_bytes", "read_document", "MAX_FILE_BYTES"]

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
