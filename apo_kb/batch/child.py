"""The worker process of a batch: ``python -m apo_kb.batch.child IN_FD OUT_FD``.

It is started by :mod:`apo_kb.batch.pool` with two pipes of its own (its
standard output is free for what the item's code prints). The first message
names the item function, the initializer (run once, so that the knowledge base
is loaded once per worker) and the memory limit; then every message is one
``(index, task)``, answered by ``(index, outcome)``; ``None`` ends it.

An outcome is a dict: ``status`` (``"done"``, ``"error"`` or
``"memory_limit"``), ``value`` (what the function returned), ``error`` (one
line), ``seconds``, ``cpu_seconds``, ``peak_memory_mb`` and ``worker``
(``host:pid``).
"""

from __future__ import annotations

import importlib
import os
import resource
import socket
import sys
import time
from multiprocessing.connection import Connection

__all__ = ["call", "resolve", "reference_of"]


def reference_of(function) -> str:
    """``module:name`` of a module-level function (a string is kept). A
    script's function (``__main__``) is named by the script's file, which its
    folder on ``sys.path`` makes importable in the worker."""
    if isinstance(function, str):
        return function
    name = getattr(function, "__qualname__", "")
    if "<" in name or "." in name:
        raise TypeError(f"expected a module-level function to run in a worker; found {function!r}")
    module = function.__module__
    if module == "__main__":
        module = os.path.splitext(os.path.basename(sys.modules["__main__"].__file__))[0]
    return f"{module}:{name}"


def resolve(reference: str):
    """The function ``module:name`` names, imported."""
    module, _, name = reference.partition(":")
    return getattr(importlib.import_module(module), name)


def _status_kb(field: str) -> int | None:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Start the peak resident memory over (Linux: ``clear_refs`` 5)."""
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _peak_mb(reset_worked: bool) -> float:
    hwm = _status_kb("VmHWM") if reset_worked else None
    if hwm is None:   # no /proc: the process's peak since it started
        hwm = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return round(hwm / 1024, 1)


def _limit_data(memory_mb: float | None) -> None:
    """The item may use ``memory_mb`` of data more than the worker holds now;
    past it an allocation raises MemoryError (RLIMIT_DATA: heap and private maps)."""
    if not memory_mb:
        return
    _, hard = resource.getrlimit(resource.RLIMIT_DATA)
    now = (_status_kb("VmData") or 0) * 1024
    soft = now + int(memory_mb * 2**20)
    if hard != resource.RLIM_INFINITY:
        soft = min(soft, hard)
    resource.setrlimit(resource.RLIMIT_DATA, (soft, hard))


def _unlimit_data() -> None:
    _, hard = resource.getrlimit(resource.RLIMIT_DATA)
    resource.setrlimit(resource.RLIMIT_DATA, (hard, hard))


def call(function, task, memory_mb: float | None = None) -> dict:
    """Run ``function(task)`` and measure it; an exception becomes an outcome."""
    reset = _reset_peak()
    wall, cpu = time.perf_counter(), time.process_time()
    outcome = {"status": "done", "value": None, "error": None}
    try:
        _limit_data(memory_mb)
        outcome["value"] = function(task)
    except MemoryError:
        outcome.update(status="memory_limit", error=f"went past the memory limit of {memory_mb:g} MB")
    except Exception as exc:  # the item's failure is its outcome, never the batch's
        text = " ".join(str(exc).split())
        outcome.update(status="error", error=f"{type(exc).__name__}: {text}" if text else type(exc).__name__)
    finally:
        _unlimit_data()
    outcome.update(seconds=round(time.perf_counter() - wall, 3), cpu_seconds=round(time.process_time() - cpu, 3),
                   peak_memory_mb=_peak_mb(reset), worker=f"{socket.gethostname()}:{os.getpid()}")
    return outcome


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    inbox, outbox = Connection(int(argv[0]), writable=False), Connection(int(argv[1]), readable=False)
    setup = inbox.recv()
    sys.path[:] = list(dict.fromkeys(setup["sys_path"] + sys.path))
    function, init_error = None, None
    try:
        function = resolve(setup["function"])
        if setup.get("initializer"):
            resolve(setup["initializer"])(*setup.get("initargs", ()))
    except Exception as exc:  # every task then reports it
        init_error = f"the worker could not start: {type(exc).__name__}: {' '.join(str(exc).split())}"
    while True:
        try:
            message = inbox.recv()
        except EOFError:   # the batch went away
            return 0
        if message is None:
            return 0
        index, task = message
        if init_error:
            outcome = {"status": "error", "value": None, "error": init_error, "seconds": 0.0, "cpu_seconds": 0.0,
                       "peak_memory_mb": 0.0, "worker": f"{socket.gethostname()}:{os.getpid()}"}
        else:
            outcome = call(function, task, setup.get("memory_mb"))
        outbox.send((index, outcome))


if __name__ == "__main__":
    sys.exit(main())
