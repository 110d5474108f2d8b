"""The registry of exporters of the program contract (docs/programs.md) to robot languages.

An exporter is one function registered by :func:`exporter` under a stable name,
taking the program as the contract's JSON data and returning the text of a file.
Others (RAPID, KRL, a ROS message) join by registering theirs.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Exporter", "EXPORTERS", "exporter"]


@dataclass(frozen=True)
class Exporter:
    name: str
    suffix: str
    write: object
    description: str


#: The exporters by name.
EXPORTERS: dict[str, Exporter] = {}


def exporter(name: str, suffix: str, description: str):
    """Register the decorated ``write(program) -> str`` as exporter ``name``."""
    def register(fn):
        EXPORTERS[name] = Exporter(name, suffix, fn, description)
        return fn
    return register


