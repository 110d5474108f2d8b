"""``apo-kb batch``: one command over many demonstrations or recordings.

Imports inside functions: the batch engine starts processes and may import
Dask, and a knowledge query must not pay for them.
"""

from __future__ import annotations

import signal
import sys
import time

from .output import _emit, one_line, terminal_write
from .parser import EXIT_NOT_RECOGNISED, EXIT_OK, UsageError, build_parser

#: The exit status of a batch stopped by SIGINT or SIGTERM (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130

#: Options of an item's command that the batch sets itself, or that belong before the ``--``.
_OWN = {"--out": "the batch gives each item its own DIR/items/NAME/", "--json": "the batch always keeps it",
        "--report": "not in a batch", "--frames": "not in a batch", "--gif": "not in a batch",
        "--gui": "not in a batch", "--kb": "give it before --, for the batch", "--no-builtin":
        "give it before --, for the batch", "--debug": "not in a batch", "--help": "see 'apo-kb COMMAND --help'"}


def check_item_options(command: str, options: list) -> None:
    """The options after ``--`` are ones ``apo-kb COMMAND`` takes, refused
    before any item runs."""
    for option in options:
        word = option.split("=", 1)[0]
        if word in _OWN or word == "-h":
            raise UsageError(f"expected options of 'apo-kb {command}' after --; found {word} ({_OWN.get(word, '')})"
                             .replace(" ()", ""))
    required = ["--out", "ITEM_OUT"] if command in ("observe", "record") else []
    build_parser().parse_args([command, "ITEM", *required, *options])


def _kb_argv(args) -> list:
    out = []
    for path in args.kb:
        out += ["--kb", path]
    return out + (["--no-builtin"] if args.no_builtin else [])


class Progress:
    """A progress line on a terminal: items done, failures, rate, time left."""

    def __init__(self):
        self.started = time.monotonic()
        self.failed = 0
        self.done = 0
        self.shown = sys.stderr.isatty()

    def __call__(self, row, done: int, total: int) -> None:
        self.failed += row["status"] != "ok"
        self.done = done
        if not self.shown:
            return
        elapsed = time.monotonic() - self.started
        left = elapsed / done * (total - done) if done else 0.0
        filled = int(30 * done / max(total, 1))
        terminal_write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {done}/{total} items, {self.failed} not ok, "
                       f"{done / max(elapsed, 1e-9):.2f}/s, {_duration(left)} left   "
                       + ("\n" if done >= total else ""))
        sys.stderr.flush()


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


def _list(args, kb_argv) -> int:
    from ..batch import plan_batch

    plan = plan_batch(args.batch_command, args.paths, args.out, args.item_options, kb_argv, args.retry_failed)
    rows = [{"item": it.name, "kind": it.kind, "path": it.path, "runs": it.name not in plan.kept,
             "last_status": plan.kept[it.name]["status"] if it.name in plan.kept else None} for it in plan.items]
    if args.json:
        _emit({"items": rows})
    else:
        for r in rows:
            print(f"{r['item']}  {r['kind']}  {r['path']}  "
                  + ("runs" if r["runs"] else f"kept (unchanged; last {r['last_status']})"))
        print(f"{len(rows)} item(s): {len(plan.todo)} to run, {len(plan.kept)} kept")
    return EXIT_OK


def cmd_batch(args) -> int:
    from ..batch import Limits, run_batch
    from ..errors import InputError

    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise InputError(f"expected --workers from 1 to 1024; found {args.workers}")
    for name in ("time_limit", "memory_limit"):
        if not 0 <= getattr(args, name) < 1e9:
            raise InputError(f"expected --{name.replace('_', '-')} of 0 (no limit) or more; "
                             f"found {getattr(args, name):g}")
    check_item_options(args.batch_command, args.item_options)
    kb_argv = _kb_argv(args)
    if args.list:
        return _list(args, kb_argv)
    limits = Limits(seconds=args.time_limit or None, memory_mb=args.memory_limit or None)
    progress = Progress()
    # A batch stopped by the user or by a job scheduler's SIGTERM keeps what it
    # finished (run_batch writes its tables on the way out) and says how to go on.
    previous = signal.signal(signal.SIGTERM, _interrupt)
    # started with them blocked (from a thread of a test runner or a service that
    # blocks signals), a SIGTERM would wait unseen until the batch ended
    mask = signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        summary = run_batch(args.batch_command, args.paths, args.out, workers=args.workers, cluster=args.cluster,
                            options=args.item_options, kb_argv=kb_argv, limits=limits,
                            retry_failed=args.retry_failed, on_row=progress)
    except KeyboardInterrupt:
        if progress.shown:
            terminal_write("\n")
        terminal_write(f"apo-kb: batch: stopped after {progress.done} item(s) of this run; they are kept in "
                       f"{args.out}/results.jsonl: the same command goes on with the others\n")
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    bad = [r for r in summary.rows if r["status"] != "ok"]
    if args.json:
        _emit({"results": f"{args.out}/results.jsonl", "items": len(summary.rows), "ran": summary.ran,
               "skipped": summary.skipped, "counts": summary.counts, "seconds": round(summary.seconds, 2)})
    else:
        counts = ", ".join(f"{n} {status}" for status, n in sorted(summary.counts.items()))
        print(f"{len(summary.rows)} item(s): {counts}; ran {summary.ran}, kept {summary.skipped} unchanged, "
              f"in {_duration(summary.seconds)}")
        for r in bad[:20]:
            print(f"  {r['item']}: {r['status']}: {one_line(r['error'] or '')}")
        if len(bad) > 20:
            print(f"  ... and {len(bad) - 20} more (see results.csv)")
        print(f"wrote {args.out}/results.jsonl, {args.out}/results.csv and {args.out}/items/")
    return EXIT_NOT_RECOGNISED if bad else EXIT_OK
