"""Local parallelism: a pool of worker processes, each item with a time and a
memory limit.

Each worker is a process of its own (:mod:`apo_kb.batch.child`, started with
``subprocess``, so a pool also starts inside a cluster's daemonic worker) that
keeps its knowledge base from item to item. An item that goes past its time is
ended by killing its worker, which is then started again; an item that
crashes its worker (a segmentation fault, the kernel's out-of-memory killer)
is reported so. Neither stops the others.
"""

from __future__ import annotations

import collections
import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait

from .child import reference_of

__all__ = ["Limits", "map_local", "call_in_worker", "default_workers"]

log = logging.getLogger("apo_kb.batch")

#: One thread a worker for the numerical libraries: the pool is the parallelism.
_THREADS = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


@dataclass(frozen=True)
class Limits:
    """What one item may take.

    Attributes
    ----------
    seconds : float or None
        Wall time; past it the item's worker is killed (status ``timeout``).
    memory_mb : float or None
        Memory allocated beyond what the worker held before the item; past it
        an allocation fails (status ``memory_limit``).
    """

    seconds: float | None = None
    memory_mb: float | None = None


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:   # not Linux
        return max(1, os.cpu_count() or 1)


def failure(status: str, error: str, seconds: float = 0.0, worker: str | None = None) -> dict:
    """The outcome of an item that did not finish in its worker."""
    return {"status": status, "value": None, "error": error, "seconds": round(seconds, 3), "cpu_seconds": None,
            "peak_memory_mb": None, "worker": worker}


def _signal_name(code: int) -> str:
    try:
        return signal.Signals(-code).name
    except ValueError:
        return f"signal {-code}"


class _Worker:
    """One worker process and the item it is doing."""

    def __init__(self, setup: dict):
        self.setup = setup
        self.process = None
        self.index = None
        self.started = 0.0

    def start(self) -> None:
        to_child, from_parent = os.pipe()
        to_parent, from_child = os.pipe()
        env = dict(os.environ)
        for key, value in _THREADS.items():
            env.setdefault(key, value)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "apo_kb.batch.child", str(to_child), str(from_child)],
            pass_fds=(to_child, from_child), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL if not log.isEnabledFor(logging.DEBUG) else None, env=env, close_fds=True)
        os.close(to_child)
        os.close(from_child)
        self.outbox, self.inbox = Connection(from_parent, readable=False), Connection(to_parent, writable=False)
        self.outbox.send(self.setup)

    @property
    def name(self) -> str:
        return f"{socket.gethostname()}:{self.process.pid}" if self.process else "-"

    def give(self, index: int, task) -> None:
        if self.process is None:
            self.start()
        self.index, self.started = index, time.monotonic()
        self.outbox.send((index, task))

    def check(self, now: float, seconds: float | None):
        """The outcome of the item if it ended (done, crashed or out of time), else None."""
        if self.inbox.poll():
            try:
                index, outcome = self.inbox.recv()
            except (EOFError, OSError):
                return self._crashed(now)
            self.index = None
            if outcome["status"] == "memory_limit":   # its heap may be spent: start afresh
                self.stop()
            return outcome
        if self.process.poll() is not None:
            return self._crashed(now)
        if seconds is not None and now - self.started > seconds:
            worker = self.name
            self.stop(kill=True)
            self.index = None
            return failure("timeout", f"took more than {seconds:g} s; its worker was stopped", now - self.started,
                           worker)
        return None

    def _crashed(self, now: float) -> dict:
        worker = self.name
        code = self.process.wait()
        self.stop(kill=True)
        self.index = None
        how = f"was killed by {_signal_name(code)}" if code < 0 else f"exited with status {code}"
        hint = " (perhaps out of memory)" if code == -signal.SIGKILL else ""
        return failure("crashed", f"its worker {how}{hint}", now - self.started, worker)

    def stop(self, kill: bool = False) -> None:
        if self.process is None:
            return
        try:
            if not kill and self.process.poll() is None:
                self.outbox.send(None)
                self.process.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            kill = True
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        for c in (self.outbox, self.inbox):
            c.close()
        self.process = None


def _setup(function, limits: Limits, initializer, initargs, sys_path=None) -> dict:
    return {"sys_path": list(sys.path if sys_path is None else sys_path), "function": reference_of(function),
            "initializer": reference_of(initializer) if initializer else None, "initargs": tuple(initargs),
            "memory_mb": limits.memory_mb}


def map_local(function, tasks, workers: int | None = None, limits: Limits = Limits(), initializer=None,
              initargs=()):
    """Run ``function(task)`` for every task on a pool of worker processes.

    Parameters
    ----------
    function, initializer : module-level functions or ``"module:name"``
        ``initializer(*initargs)`` runs once in each worker.
    tasks : sequence
        Picklable tasks.
    workers : int, optional
        Processes (default: the cores); never more than the tasks.

    Yields
    ------
    (int, dict)
        The index of a task and its outcome (see :mod:`apo_kb.batch.child`), in
        the order they finish.
    """
    tasks = list(tasks)
    setup = _setup(function, limits, initializer, initargs)
    pool = [_Worker(setup) for _ in range(max(1, min(workers or default_workers(), len(tasks) or 1)))]
    queue = collections.deque(enumerate(tasks))
    try:
        while queue or any(w.index is not None for w in pool):
            for w in pool:
                if w.index is None and queue:
                    w.give(*queue.popleft())
            busy = [w for w in pool if w.index is not None]
            wait([w.inbox for w in busy], timeout=_poll(busy, limits.seconds))
            now = time.monotonic()
            for w in busy:
                index, outcome = w.index, w.check(now, limits.seconds)
                if outcome is not None:
                    yield index, outcome
    finally:
        for w in pool:
            w.stop(kill=w.index is not None)


def _poll(busy, seconds) -> float:
    """How long to wait for the next outcome: at most until the nearest deadline."""
    if seconds is None:
        return 1.0
    left = min(w.started + seconds for w in busy) - time.monotonic()
    return min(1.0, max(0.01, left))


_LOCAL = threading.local()


def call_in_worker(function, task, limits: Limits = Limits(), initializer=None, initargs=(), sys_path=None) -> dict:
    """Run one task on this thread's own worker process (started once and kept),
    with the same limits and outcome as :func:`map_local`: what a cluster's
    worker does with each item it is given. ``sys_path`` is added to the
    process's own (the batch's, where the function's module may be found)."""
    setup = _setup(function, limits, initializer, initargs, sys_path)
    worker = getattr(_LOCAL, "worker", None)
    if worker is None or worker.setup != setup:
        if worker is not None:
            worker.stop()
        worker = _LOCAL.worker = _Worker(setup)
    worker.give(0, task)
    while True:
        wait([worker.inbox], timeout=_poll([worker], limits.seconds))
        outcome = worker.check(time.monotonic(), limits.seconds)
        if outcome is not None:
            return outcome
