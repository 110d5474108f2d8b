"""The results table of a batch: one row an item, in ``results.jsonl`` and
``results.csv``.

Rows are appended to ``results.jsonl`` as items finish, each line whole and
flushed to the disk, so that a batch that is killed keeps every finished item;
a last line cut short by the kill is ignored when the batch resumes. At the
end both files are written again whole, the rows in the items' order.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import os
from pathlib import Path

from ..files.outputs import write_file

__all__ = ["COLUMNS", "TIMING", "STATUSES", "ResultsLog", "read_rows", "write_tables", "csv_text"]

log = logging.getLogger("apo_kb.batch")

#: The columns of a row, in the order the CSV gives them.
COLUMNS = ("item", "command", "status", "exit_status", "steps", "relations", "models", "seconds", "cpu_seconds",
           "peak_memory_mb", "error", "path", "outputs", "digest", "worker")

#: The columns that differ from one run of the same item to the next.
TIMING = ("seconds", "cpu_seconds", "peak_memory_mb", "worker")

#: Every status, with the exit status class of the command it stands for.
STATUSES = {"ok": 0, "bad_input": 2, "internal_error": 3, "not_recognised": 4, "timeout": None,
            "memory_limit": None, "crashed": None}

#: Statuses a resumed batch runs again: they may pass on another try.
RETRIED = ("timeout", "memory_limit", "crashed", "internal_error")


def read_rows(path) -> dict:
    """The rows of a ``results.jsonl`` by item name (the last row of an item
    wins; a line cut short or not a row is skipped)."""
    rows = {}
    p = Path(path)
    if not p.is_file():
        return rows
    with open(p, encoding="utf-8", errors="replace") as fh:
        for k, line in enumerate(fh, 1):
            try:
                row = json.loads(line)
            except ValueError:
                log.info("%s:%d: not a whole row (a batch killed while writing it); ignored", p, k)
                continue
            if isinstance(row, dict) and isinstance(row.get("item"), str):
                rows[row["item"]] = row
    return rows


class ResultsLog:
    """``results.jsonl`` opened for appending rows as items finish."""

    def __init__(self, path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = open(self.path, "a", encoding="utf-8")
        if self._fh.tell() and not self._ends_with_newline():
            self._fh.write("\n")   # a row cut short by a kill stays a line of its own

    def _ends_with_newline(self) -> bool:
        with open(self.path, "rb") as fh:
            fh.seek(-1, os.SEEK_END)
            return fh.read(1) == b"\n"

    def append(self, row: dict) -> None:
        self._fh.write(json.dumps(row, sort_keys=False) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _cell(row: dict, column: str) -> str:
    value = row.get(column)
    if value is None:
        return ""
    if column == "relations":   # a step not recognised (run --keep-going) is "-"
        return " ".join(v or "-" for v in value)
    if column == "models":
        return "; ".join(" -> ".join(m) for m in value)
    return str(value)


def csv_text(rows) -> str:
    """The rows as CSV, one column a field of :data:`COLUMNS`."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(row, c) for c in COLUMNS])
    return out.getvalue()


def write_tables(out, rows) -> None:
    """``results.jsonl`` and ``results.csv`` of ``out``, whole, rows in the given order."""
    write_file(Path(out) / "results.jsonl", "".join(json.dumps(r) + "\n" for r in rows))
    write_file(Path(out) / "results.csv", csv_text(rows))
