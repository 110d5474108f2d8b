"""Task functions for the batch engine's tests, run in its worker processes
(importable there: the workers get the tests' sys.path)."""

import os
import time

#: Set by ``remember``: the worker's initializer ran here.
STARTED = []


def remember(tag):
    STARTED.append(tag)


def task(spec):
    """``(kind, x)``: ``double`` 2x, ``sleep`` x seconds, ``allocate`` x MB,
    ``kill`` the worker, ``raise`` an error, ``pid`` the worker's process and
    how often its initializer ran."""
    kind, x = spec
    if kind == "double":
        return 2 * x
    if kind == "sleep":
        time.sleep(x)
        return x
    if kind == "allocate":
        return len(bytearray(int(x * 2**20)))
    if kind == "kill":
        os.kill(os.getpid(), 9)
    if kind == "raise":
        raise ValueError(f"no {x}\n here")
    if kind == "pid":
        return os.getpid(), len(STARTED)
    raise AssertionError(kind)
