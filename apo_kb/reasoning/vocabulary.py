"""The vocabulary the knowledge may name: the registered observables and conditions."""

from __future__ import annotations

import functools

from ..knowledge.model import Vocabulary
from .conditions import CONDITIONS
from .observables import OBSERVABLES

__all__ = ["vocabulary"]


@functools.cache
def vocabulary() -> Vocabulary:
    """The :class:`Vocabulary` of this code: observable types and condition parameters."""
    return Vocabulary(observables={k: o.type for k, o in OBSERVABLES.items()},
                      conditions={k: c.parameters for k, c in CONDITIONS.items()},
                      joinable=frozenset(k for k, c in CONDITIONS.items() if c.per_contact))
