"""The disassembly test: which relations a step passed through (001 section 4.5).

When the observation shows only the start (3d-s) and the end of a step, every path
of the procedure tree between them is a candidate. The papers decide by applying
the disassembly motion to the end state: translate the manipulated object along
the direction that frees it (the admissible region's centre, or the insertion
axis) and watch the contact faces' boundary vertices. Contact ``i`` lasts while
the moving face still overlaps its partner, that is for a withdrawal distance up to

    extent_i = max over the environment face of u . x  -  min over the manipulated face of u . x

(``u`` the withdrawal direction). If every contact ends at once, the step went
straight from 3d-s to the end relation. Otherwise the contacts that last longer
were made first: classifying the contacts still alive at each distance gives the
sequence of relations the object passed on its way in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import RecognitionError
from ..geometry.classifier import classify
from ..geometry.vectors import perpendicular_to_vector

__all__ = ["Withdrawal", "withdraw"]


@dataclass
class Withdrawal:
    """The result of the disassembly test.

    Attributes
    ----------
    direction : (3,) float
        The withdrawal direction (out of the environment).
    extents : list of float
        How far each contact lasts, in the report's contact order.
    relations : list of str
        The relations passed, in assembly order: ``["3d-s", ..., end]``.
    direct : bool
        All contacts end together: the step went straight from 3d-s.
    """

    direction: np.ndarray
    extents: list
    relations: list
    direct: bool


def _contact_vertices(report, contact):
    world = report.world
    mv = world.objects[report.manipulated].surface_triangles(contact.manipulated_surface.index)
    ev = world.objects[contact.environment].surface_triangles(contact.environment_surface.index)
    return mv.reshape(-1, 3), ev.reshape(-1, 3)


def withdraw(report, direction=None, tolerance: float | None = None, up=(0.0, 0.0, 1.0)) -> Withdrawal:
    """Apply the disassembly motion to the end state of a step.

    Parameters
    ----------
    report : ContactReport
        The contacts of the step's end state.
    direction : (3,) float, optional
        Withdrawal direction (default: the relation's centre direction; between
        two parallel faces, 3d-b, the direction of their plane nearest ``up``).
    tolerance : float, optional
        Extents closer than this end together (default: the scene's distance
        tolerance).
    up : (3,) float, optional
        The world's up direction.
    """
    if direction is None:
        direction = report.relation.centre
    if direction is None and "pole" in report.relation.directions:
        direction = _in_plane_nearest(report.relation.directions["pole"], up)
    if direction is None:
        raise RecognitionError(f"a {report.relation.name} relation has no withdrawal direction")
    u = np.asarray(direction, float)
    u = u / np.linalg.norm(u)
    tol = report.world.tolerances.distance if tolerance is None else tolerance
    extents = []
    for c in report.contacts:
        mv, ev = _contact_vertices(report, c)
        # Faces whose mean normal is along u separate at once; others, and a
        # contact all around an axis (no mean normal), slide apart.
        n = c.mean_normal
        if n is not None and abs(float(n @ u)) > 0.5:
            extents.append(0.0)
        else:
            extents.append(max(0.0, float((ev @ u).max() - (mv @ u).min())))
    levels = sorted({round(x / tol) * tol for x in extents})
    relations = [report.relation.name]
    angle = report.world.tolerances.angle_deg
    for level in levels:
        alive = [c for c, x in zip(report.contacts, extents) if x > level + tol / 2]
        normals = np.vstack([c.normals for c in alive]) if alive else np.zeros((0, 3))
        name = classify(normals, tolerance_deg=angle).name
        if name != relations[-1]:
            relations.append(name)
    if relations[-1] != "3d-s":
        relations.append("3d-s")
    relations.reverse()
    return Withdrawal(u, extents, relations, direct=len(relations) == 2)


def _in_plane_nearest(pole, up) -> np.ndarray:
    """The unit direction normal to ``pole`` nearest ``up`` (any one when they are parallel)."""
    pole, up = np.asarray(pole, float), np.asarray(up, float)
    d = up - (up @ pole) * pole
    length = float(np.linalg.norm(d))
    return d / length if length > 1e-9 else perpendicular_to_vector(pole)
