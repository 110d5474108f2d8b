"""One item of a batch, in its worker: the command run on it exactly as
``apo-kb COMMAND PATH --json`` runs, its outputs in a folder of its own, and
its row of the results table.

The outputs are written into a partial folder beside the item's and renamed
into place when the command ends, so that ``OUT/items/NAME/`` always holds
the whole outputs of one run: the command's own files and ``result.json``
(what ``--json`` printed: the steps, or the error).
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import shutil
import sys
from pathlib import Path

from ..cli.dispatch import run_command

__all__ = ["prepare_worker", "run_item", "row_of"]

#: The exit status of a command -> the row's status.
_STATUS = {0: "ok", 2: "bad_input", 3: "internal_error", 4: "not_recognised"}

#: Commands that write an output folder (``--out``).
_WRITES = ("run", "observe", "record")


def prepare_worker(kb_argv) -> None:
    """Once in each worker: logging to the worker's own standard error, and the
    knowledge base loaded (later items find it in the process's cache)."""
    logging.basicConfig(level=logging.WARNING, stream=sys.__stderr__, format="%(name)s: %(message)s")
    from ..facade import load_kb   # heavy (numpy, sympy): the batch's own process must not pay for it

    paths = [kb_argv[k + 1] for k, a in enumerate(kb_argv) if a == "--kb"]
    load_kb(paths, builtin="--no-builtin" not in kb_argv)


def _replace(partial: Path, target: Path) -> None:
    previous = target.parent / f".{target.name}.previous-{os.getpid()}"
    if target.exists():
        os.rename(target, previous)
    os.rename(partial, target)
    shutil.rmtree(previous, ignore_errors=True)


def run_item(task: dict) -> dict:
    """Run ``task["command"]`` on ``task["path"]``: the command's exit status,
    its JSON output and its error line; the outputs in ``task["outputs"]``."""
    target = Path(task["outputs"])
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.parent / f".{target.name}.partial-{os.getpid()}"
    shutil.rmtree(partial, ignore_errors=True)
    argv = [task["command"], task["path"]]
    if task["command"] in _WRITES:
        argv += ["--out", str(partial)]
    argv += ["--json", *task["options"], *task["kb_argv"]]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = run_command(argv)
    try:
        result = json.loads(out.getvalue())
    except ValueError:
        result = {"output": out.getvalue()}
    partial.mkdir(exist_ok=True)
    (partial / "result.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    _replace(partial, target)
    errors = [line.removeprefix("apo-kb: ") for line in err.getvalue().splitlines() if line.startswith("apo-kb:")]
    return {"exit_status": status, "result": result, "error": errors[0] if errors else None}


def _steps(command: str, result: dict) -> tuple:
    """(steps, relations, models) of a command's JSON output."""
    steps = result.get("steps") or []
    if command == "run":
        done = {s.get("step", k): s for k, s in enumerate(steps, 1)}
        missing = {n["step"] for n in result.get("not_recognised", [])}
        n = max(list(done) + list(missing) + [0])
        relations = [done[k]["relation_after"] if k in done else None for k in range(1, n + 1)]
        models = [done[k]["models"] if k in done else [] for k in range(1, n + 1)]
        return n, relations, models
    if command == "simulate":
        return len(steps), [s.get("relation") for s in steps], [s.get("models") or [] for s in steps]
    return len(steps), None, None


def _not_recognised(command: str, result: dict) -> str | None:
    """Why a command that prints no error line ended in exit status 4."""
    steps = result.get("steps", [])
    if command == "simulate":
        return f"not repeated in simulation: {', '.join(s.get('title', '?') for s in steps if not s.get('success'))}"
    if command == "observe":
        return "; ".join(f"step {s.get('step')}: {s['problem']}" for s in steps if s.get("problem")) or None
    return None


def row_of(item, command: str, outcome: dict, digest: str, outputs: str) -> dict:
    """The results row of an item from its worker's outcome."""
    row = {"item": item.name, "command": command, "status": outcome["status"], "exit_status": None, "steps": None,
           "relations": None, "models": None, "seconds": outcome.get("seconds"),
           "cpu_seconds": outcome.get("cpu_seconds"), "peak_memory_mb": outcome.get("peak_memory_mb"),
           "error": outcome.get("error"), "path": item.path, "outputs": outputs, "digest": digest,
           "worker": outcome.get("worker")}
    value = outcome.get("value")
    if outcome["status"] == "done" and value is not None:
        result = value["result"] if isinstance(value["result"], dict) else {}
        row["exit_status"] = value["exit_status"]
        row["status"] = _STATUS.get(value["exit_status"], "internal_error")
        if "error" not in result:   # a command that failed has no steps to tell
            row["steps"], row["relations"], row["models"] = _steps(command, result)
        row["error"] = value["error"]
        if row["status"] == "not_recognised" and not row["error"]:
            row["error"] = _not_recognised(command, result)
    elif outcome["status"] == "error":
        row["status"] = "internal_error"
    return row
