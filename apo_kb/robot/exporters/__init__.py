"""Exporters of the program contract (docs/programs.md) to robot languages.

Each exporter registers itself in :mod:`apo_kb.robot.exporters.registry`;
:func:`export` writes a program with one by name.
"""

from __future__ import annotations

from ...errors import UnknownNameError
from . import urscript  # noqa: F401  (registers itself)
from .registry import EXPORTERS, Exporter, exporter

__all__ = ["Exporter", "EXPORTERS", "exporter", "export"]


def export(name: str, program: dict) -> tuple[str, str]:
    """``(file suffix, text)`` of ``program`` in the language of exporter ``name``."""
    try:
        ex = EXPORTERS[name]
    except KeyError:
        raise UnknownNameError(f"unknown exporter {name!r}; known: {', '.join(sorted(EXPORTERS))}") from None
    return ex.suffix, ex.write(program)
