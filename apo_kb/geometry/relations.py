"""The ten assembly relations: names, the shape of their admissible regions, examples.

A contact between the manipulated object and its environment, with the unit normal
``N`` pointing from the environment into the manipulated object, allows only the
translations ``dT`` with ``N . dT >= 0``. All contacts together allow the polyhedral
cone ``C = {x : N_i . x >= 0}``; its trace on the Gaussian sphere is the *admissible
region*. Its shape falls into exactly ten classes, fixed by ``dim(C)`` and the
dimension ``lin(C)`` of the largest subspace inside it (000, section 2.3).
This module is the table; :mod:`apo_kb.classifier` finds the relation of a set of
normals. It imports nothing heavy, so command-line queries stay fast.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError, UnknownNameError

__all__ = ["RELATION_NAMES", "RELATIONS", "RelationInfo", "check_relation_name",
           "relation_from_dims"]

@dataclass(frozen=True)
class RelationInfo:
    """What one of the ten relations is.

    Attributes
    ----------
    name : str
        ``3d-s`` ... ``3d-i``.
    dim : int
        Dimension of the admissible cone.
    lin : int
        Dimension of its lineality space.
    region : str
        The admissible region's shape on the Gaussian sphere.
    example : str
        A physical configuration with this relation.
    directions : tuple of str
        Names of the representative directions a classification reports.
    """

    name: str
    dim: int
    lin: int
    region: str
    example: str
    directions: tuple[str, ...]


RELATIONS: dict[str, RelationInfo] = {
    r.name: r
    for r in (
        RelationInfo("3d-s", 3, 3, "whole sphere", "a free object", ()),
        RelationInfo("3d-a", 3, 2, "hemisphere", "a block on a table", ("normal",)),
        RelationInfo("3d-c", 3, 1, "crescent (lune)",
                     "a block on the floor against a wall", ("centre", "edge_axis")),
        RelationInfo("3d-f", 3, 0, "convex spherical polygon",
                     "a block in a corner of three walls", ("centre", "corners")),
        RelationInfo("3d-b", 2, 2, "whole great circle",
                     "a plate between two parallel walls", ("pole",)),
        RelationInfo("3d-d", 2, 1, "half great circle",
                     "a block in a U-channel; a bar in a half-round cradle",
                     ("centre", "plane_normal", "ends")),
        RelationInfo("3d-g", 2, 0, "arc shorter than a half circle",
                     "a block in a U-channel against an end stop",
                     ("centre", "ends")),
        RelationInfo("3d-e", 1, 1, "pair of antipodal points",
                     "a peg through a hole", ("axis",)),
        RelationInfo("3d-h", 1, 0, "one point",
                     "a peg in a blind hole; a bolt head down on a surface",
                     ("direction",)),
        RelationInfo("3d-i", 0, 0, "empty", "a fully enclosed object", ()),
    )
}

#: The ten names in the papers' order (from free to fixed).
RELATION_NAMES: tuple[str, ...] = (
    "3d-s", "3d-a", "3d-b", "3d-c", "3d-d", "3d-e", "3d-f", "3d-g", "3d-h", "3d-i")

_BY_DIMS = {(r.dim, r.lin): r.name for r in RELATIONS.values()}


def check_relation_name(name: str) -> str:
    """Return ``name`` if it is one of the ten relations, else raise.

    Accepts the short forms ``s`` ... ``i`` and ``3d-S`` spelling variants.

    Raises
    ------
    UnknownNameError
        Quoting the name and listing the valid ones.
    """
    if isinstance(name, str):
        key = name.strip().lower()
        if len(key) == 1:
            key = "3d-" + key
        if key in RELATIONS:
            return key
    raise UnknownNameError(
        f"unknown relation {name!r}; expected one of {', '.join(RELATION_NAMES)}")


def relation_from_dims(dim: int, lin: int) -> str:
    """The relation with admissible-cone dimension ``dim`` and lineality ``lin``."""
    try:
        return _BY_DIMS[(int(dim), int(lin))]
    except KeyError:
        raise InputError(f"no relation has dim={dim} and lin={lin}; "
                         "expected 0 <= lin <= dim <= 3 with lin = 3 only for dim = 3") from None
