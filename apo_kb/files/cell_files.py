"""Robot cell files: the shipped ``cells/panda.yaml`` or a user's own, read,
checked against ``cell.schema.json`` and turned into a
:class:`~apo_kb.simulation.cell.Cell`.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from ..errors import InputError
from .reading import read_document
from .schema import schema_errors

__all__ = ["default_cell_path", "load_cell"]


def default_cell_path() -> Path:
    """The shipped cell (a Panda beside the scenes' table)."""
    here = Path(__file__).resolve().parents[2] / "cells" / "panda.yaml"
    if here.is_file():   # a source checkout: the file users edit
        return here
    return Path(str(resources.files("apo_kb.cells").joinpath("panda.yaml")))


def load_cell(path=None):
    """The cell of ``path`` (default: the shipped one).

    Raises
    ------
    InputError
        For an unusable file or one that breaks the schema, located.
    """
    from ..simulation.cell import cell_from_data
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise InputError(f"expected a cell file as a path; found {type(path).__name__}")
    path = Path(path) if path is not None else default_cell_path()
    doc = read_document(path, cls=InputError)
    problems = schema_errors(doc, kinds=("cell",))
    if problems:
        raise InputError(str(problems[0]))
    return cell_from_data(doc.data, where=str(path))
