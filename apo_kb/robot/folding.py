"""Repeated cycles of a program, found for its text form: a nut driven home is
dozens of regrasp cycles (let go, withdraw, turn back, come down, close, turn),
each the one before moved a pitch's fraction along the axis. A person reads one
cycle, how often it repeats and how far each moves; the JSON program keeps
every command.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Fold", "folded"]

#: Fewest blocks in a row that are folded: fewer are written out.
MIN_REPEATS = 4
#: Longest cycle looked for, commands.
MAX_PERIOD = 12
#: Positions agree within this (scene units), orientations and numbers within this (relative).
_TOL = 1e-6


@dataclass(frozen=True)
class Fold:
    """``count`` more repeats of the ``period`` commands written before it, each
    moved by ``shift`` (3,) from the one before."""

    count: int
    period: int
    shift: np.ndarray


def _step(fa: dict, fb: dict):
    """The change of every printed field from ``fa`` to ``fb`` (name -> array),
    or None when they cannot be one step of a progression (other fields, other
    words)."""
    if fa.keys() != fb.keys():
        return None
    out = {}
    for k, va in fa.items():
        vb = fb[k]
        if not isinstance(va, np.ndarray) or not isinstance(vb, np.ndarray):   # a word, or nothing
            if not (type(va) is type(vb) and va == vb):
                return None
            continue
        if va.shape != vb.shape:
            return None
        out[k] = vb - va
    return out


def _shift(a, b):
    """The translation from command ``a`` to ``b`` (their tcp, else their object)."""
    ta, tb = (a.tcp, b.tcp) if a.tcp is not None and b.tcp is not None else (a.obj, b.obj)
    return tb[:3, 3] - ta[:3, 3]


def _same_step(d1: dict, d2: dict) -> bool:
    return d1.keys() == d2.keys() and all(np.allclose(d1[k], d2[k], atol=_TOL) for k in d1)


def _run(keys: list, values: list, start: int, period: int):
    """How many blocks of ``period`` from ``start`` are each the one before with
    every printed number changed by the same amount (a progression)."""
    if start + 2 * period > len(values):
        return 1
    steps = []
    for i in range(period):
        if keys[start + i] != keys[start + period + i]:
            return 1
        d = _step(values[start + i], values[start + period + i])
        if d is None:
            return 1
        steps.append(d)
    blocks = 2
    while start + (blocks + 1) * period <= len(values):
        first, second = start + (blocks - 1) * period, start + blocks * period
        ok = all(keys[first + i] == keys[second + i] and
                 (d := _step(values[first + i], values[second + i])) is not None and _same_step(d, steps[i])
                 for i in range(period))
        if not ok:
            break
        blocks += 1
    return blocks


def folded(commands, printed, min_repeats: int = MIN_REPEATS) -> list:
    """The commands with each run of ``min_repeats`` or more repeated blocks
    written as its first block, a :class:`Fold` and its last block.

    Parameters
    ----------
    commands : list of Command
    printed : callable
        ``printed(command) -> dict`` of what its line shows: field name to a
        number array (or a word); a block repeats when every field it prints
        changes by the same amount from one block to the next.

    Returns
    -------
    list of Command and Fold
    """
    values = [printed(c) for c in commands]
    keys = [(c.op, c.section) for c in commands]
    out, k, n = [], 0, len(commands)
    while k < n:
        best = None
        for period in range(1, min(MAX_PERIOD, (n - k) // min_repeats) + 1):
            blocks = _run(keys, values, k, period)
            if blocks >= min_repeats and (best is None or blocks * period > best[0] * best[1]):
                best = (blocks, period)
        if best is None:
            out.append(commands[k])
            k += 1
            continue
        blocks, period = best
        out += commands[k:k + period]
        out.append(Fold(blocks - 2, period, _shift(commands[k], commands[k + period])))
        out += commands[k + (blocks - 1) * period:k + blocks * period]
        k += blocks * period
    return out
