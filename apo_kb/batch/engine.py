"""The batch: every item of a command run once, on a local pool or a cluster,
into one results table, resumable.

>>> from apo_kb.batch import run_batch                       # doctest: +SKIP
>>> summary = run_batch("run", ["data/"], "results/", workers=2)
>>> summary.counts                                          # doctest: +SKIP
{'ok': 198, 'not_recognised': 2}
"""

from __future__ import annotations

import hashlib
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ApoInternalError, InputError
from .item import prepare_worker, row_of, run_item
from .items import Item, digest_of, find_items
from .pool import Limits, map_local
from .table import RETRIED, ResultsLog, read_rows, write_tables

__all__ = ["run_batch", "plan_batch", "BatchPlan", "map_tasks", "map_values", "BatchSummary", "cluster_address"]

log = logging.getLogger("apo_kb.batch")


def cluster_address(cluster: str | None = None) -> str | None:
    """The cluster to use: ``cluster``, else ``APO_KB_CLUSTER``, else none (local)."""
    return cluster or os.environ.get("APO_KB_CLUSTER") or None


def map_tasks(function, tasks, workers: int | None = None, cluster: str | None = None, limits: Limits = Limits(),
              initializer=None, initargs=()):
    """Run ``function(task)`` for every task, on a local pool of ``workers``
    processes or on the Dask cluster at ``cluster`` (or ``APO_KB_CLUSTER``);
    yields ``(index, outcome)`` as they finish (:mod:`apo_kb.batch.child`).
    The benches and the batch both run through it."""
    address = cluster_address(cluster)
    if address:
        from .cluster import map_cluster   # heavy: only for a cluster

        return map_cluster(function, tasks, address, limits, initializer, initargs)
    return map_local(function, tasks, workers, limits, initializer, initargs)


def map_values(function, tasks, workers: int | None = None, cluster: str | None = None, limits: Limits = Limits(),
               initializer=None, initargs=()) -> list:
    """:func:`map_tasks`, gathered: the outcome of every task in the tasks'
    order. A task that did not finish raises :class:`ApoInternalError`
    naming it (a bench's task has no failure of its own to report)."""
    tasks = list(tasks)
    outcomes = [None] * len(tasks)
    for k, outcome in map_tasks(function, tasks, workers, cluster, limits, initializer, initargs):
        if outcome["status"] != "done":
            raise ApoInternalError(f"task {k} {tasks[k]!r}: {outcome['status']}: {outcome['error']}")
        outcomes[k] = outcome
    return outcomes


@dataclass
class BatchSummary:
    """What a batch did.

    Attributes
    ----------
    rows : list of dict
        One row an item, in the items' order (:data:`apo_kb.batch.table.COLUMNS`).
    ran, skipped : int
        Items run now, and items whose earlier row was kept (inputs unchanged).
    seconds : float
        Wall time of the batch.
    """

    rows: list
    ran: int = 0
    skipped: int = 0
    seconds: float = 0.0
    counts: dict = field(default_factory=dict)


def _knowledge_digest(kb_argv) -> str:
    from ..files.knowledge_files import knowledge_files

    paths = [kb_argv[k + 1] for k, a in enumerate(kb_argv) if a == "--kb"]
    h = hashlib.blake2b(digest_size=16)
    for f in knowledge_files(paths, builtin="--no-builtin" not in kb_argv):
        h.update(str(f.name).encode() + b"\0" + Path(f).read_bytes() + b"\0")
    return h.hexdigest()


def _option_files_digest(options: list) -> str:
    """The contents of the files the options name (a cell): inputs of every item."""
    h = hashlib.blake2b(digest_size=16)
    for _, _, path in _path_values(options):
        if Path(path).is_file():
            h.update(Path(path).read_bytes())
    return h.hexdigest()


def _check_out(out: Path, items) -> None:
    # An item's digest covers its whole folder: outputs written there would
    # change it on every run.
    for item in items:
        p = Path(item.path).resolve()
        top = p if p.is_dir() else p.parent
        if out.is_relative_to(top):
            raise InputError(f"expected --out outside the batch's inputs; found {out} inside {item.path}")


@dataclass(frozen=True)
class BatchPlan:
    """What a batch will do: its items, each one's digest, the rows kept from
    the last run (inputs unchanged) and the items to run."""

    items: list
    digests: dict
    kept: dict
    todo: list
    options: list


def plan_batch(command: str, paths, out, options=(), kb_argv=(), retry_failed: bool = False) -> BatchPlan:
    """The items of a batch and which of them :func:`run_batch` would run."""
    out = Path(out).resolve()
    items = find_items(paths, command, exclude=out)
    _check_out(out, items)
    options = _absolute_options(options)
    settings = f"{command}\n{' '.join(options)}\n{_option_files_digest(options)}\n{_knowledge_digest(list(kb_argv))}"
    digests = {it.name: digest_of(it, settings) for it in items}
    old = read_rows(out / "results.jsonl")
    keep = {it.name: old[it.name] for it in items
            if it.name in old and old[it.name].get("digest") == digests[it.name]
            and not (retry_failed and old[it.name].get("status") in RETRIED)}
    return BatchPlan(items, digests, keep, [it for it in items if it.name not in keep], options)


def run_batch(command: str, paths, out, workers: int | None = None, cluster: str | None = None, options=(),
              kb_argv=(), limits: Limits = Limits(), retry_failed: bool = False, on_row=None) -> BatchSummary:
    """Run ``apo-kb COMMAND`` on every demonstration or recording under ``paths``.

    Parameters
    ----------
    command : str
        ``run``, ``observe``, ``record`` or ``simulate``.
    paths : list of path-like
        Folders, demonstration files, recordings, list files (:mod:`apo_kb.batch.items`).
    out : path-like
        ``results.jsonl``, ``results.csv`` and ``items/NAME/`` go here.
    options : list of str
        The command's own options, as on its command line (``--keep-going``).
    kb_argv : list of str
        ``--kb PATH`` and ``--no-builtin``, for every item.
    retry_failed : bool
        Run again the items whose earlier row ended in a timeout, a crash, the
        memory limit or an internal error.
    on_row : callable, optional
        ``on_row(row, done, total)`` after each item (a progress bar).
    """
    out = Path(out).resolve()
    plan = plan_batch(command, paths, out, options, kb_argv, retry_failed)
    items, digests, keep, todo, options = plan.items, plan.digests, plan.kept, plan.todo, plan.options
    log.info("%d items, %d unchanged since the last run, %d to run", len(items), len(keep), len(todo))
    started, rows = time.monotonic(), dict(keep)
    tasks = [_task(command, it, out, options, list(kb_argv)) for it in todo]
    try:
        with ResultsLog(out / "results.jsonl") as results:
            for k, outcome in map_tasks(run_item, tasks, workers, cluster, limits, prepare_worker,
                                        (list(kb_argv),)):
                it = todo[k]
                row = row_of(it, command, outcome, digests[it.name], tasks[k]["outputs_rel"])
                results.append(row)
                rows[it.name] = row
                log.info("%s: %s in %.1f s%s", it.name, row["status"], row["seconds"] or 0.0,
                         f": {row['error']}" if row["error"] else "")
                if on_row:
                    on_row(row, len(rows) - len(keep), len(todo))
    finally:   # interrupted too: the table of what finished, in the items' order
        ordered = [rows[it.name] for it in items if it.name in rows]
        write_tables(out, ordered)
    counts = {}
    for r in ordered:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return BatchSummary(ordered, ran=len(todo), skipped=len(keep), seconds=time.monotonic() - started, counts=counts)


def _task(command: str, item: Item, out: Path, options: list, kb_argv: list) -> dict:
    rel = f"items/{item.name}"
    return {"command": command, "path": str(Path(item.path).resolve()), "outputs": str(out / rel),
            "outputs_rel": rel, "options": options, "kb_argv": [_absolute(a) for a in kb_argv]}


def _absolute(arg: str) -> str:
    """A path as any worker sees it (a cluster's worker has its own folder)."""
    return arg if arg.startswith("-") else str(Path(arg).resolve())


#: Options after ``--`` whose value is a path.
_PATH_OPTIONS = ("--cell",)


def _path_values(options: list):
    """``(index, prefix, path)`` of each path an option names: ``--cell=X``
    (prefix ``--cell=``) or ``--cell X`` (prefix empty)."""
    for k, a in enumerate(options):
        word, eq, value = a.partition("=")
        if word in _PATH_OPTIONS and eq:
            yield k, f"{word}=", value
        elif k and options[k - 1] in _PATH_OPTIONS:
            yield k, "", a


def _absolute_options(options: list) -> list:
    out = list(options)
    for k, prefix, path in _path_values(options):
        out[k] = prefix + _absolute(path)
    return out
