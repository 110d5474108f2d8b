"""The registry of exporters of the program contract (docs/programs.md) to robot languages.

An exporter is one function registered by :func:`exporter` under a stable name,
taking the program as the contract's JSON data and returning the text of a file
(or, for a form of several files, ``{file name: text}``).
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
    #: The names of the files an exporter of several writes (empty: one, ``program`` + suffix).
    files: tuple = ()
    #: The keyword options ``write`` takes (``gripper_driver``).
    options: tuple = ()


#: The exporters by name.
EXPORTERS: dict[str, Exporter] = {}


def exporter(name: str, suffix: str, description: str, files: tuple = (), options: tuple = ()):
    """Register the decorated ``write(program, **options) -> str`` (or ``->
    {file: text}`` with ``files`` its names) as exporter ``name``."""
    def register(fn):
        EXPORTERS[name] = Exporter(name, suffix, fn, description, tuple(files), tuple(options))
        return fn
    return register


