"""Exporters of the program contract (docs/programs.md) to robot languages.

Each exporter registers itself in :mod:`apo_kb.robot.exporters.registry`;
:func:`export` writes a program with one by name.
"""

from __future__ import annotations

from ...errors import UnknownNameError
from . import ros2, urscript  # noqa: F401  (each registers itself)
from .registry import EXPORTERS, Exporter, exporter

__all__ = ["Exporter", "EXPORTERS", "exporter", "export", "export_files"]


def _exporter(name: str) -> Exporter:
    try:
        return EXPORTERS[name]
    except KeyError:
        raise UnknownNameError(f"unknown exporter {name!r}; known: {', '.join(sorted(EXPORTERS))}") from None


def _written(ex: Exporter, program: dict, options: dict):
    unknown = sorted(set(options) - set(ex.options))
    if unknown:
        raise UnknownNameError(f"exporter {ex.name!r} takes no option {unknown[0]!r}; its options: "
                               f"{', '.join(ex.options) or 'none'}")
    return ex.write(program, **options)


def export(name: str, program: dict, **options) -> tuple[str, str]:
    """``(file suffix, text)`` of ``program`` in the language of a one-file exporter ``name``."""
    ex = _exporter(name)
    text = _written(ex, program, options)
    if isinstance(text, dict):
        raise UnknownNameError(f"exporter {name!r} writes {len(text)} files ({', '.join(text)}); "
                               "use export_files")
    return ex.suffix, text


def export_files(name: str, program: dict, stem: str = "program", **options) -> dict:
    """``{file name: text}`` of ``program`` by exporter ``name``: ``STEM.SUFFIX``
    for a one-file exporter, the exporter's own names for one of several files."""
    ex = _exporter(name)
    text = _written(ex, program, options)
    return dict(text) if isinstance(text, dict) else {f"{stem}{ex.suffix}": text}
