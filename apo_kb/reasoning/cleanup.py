"""The parameter clean-up (000 section 4.6): the observed pose made consistent
with the recognised relation."""

from __future__ import annotations

import math

import numpy as np

from ..geometry.poses import rotation_angle_deg, rotation_onto
from ..geometry.vectors import plane_basis_from_normal
from .step import Cleanup, Correction

__all__ = ["cleanup", "CLEANUP_RCOND", "NO_TURN_DEG"]

#: Directions whose constraint is weaker than this share of the strongest are
#: left as observed (a pose is constrained by contacts, or not at all).
CLEANUP_RCOND = 0.1

#: A turn below this (degrees) is the rounding of an exact scene and is not applied.
NO_TURN_DEG = 1e-5


def cleanup(report) -> Cleanup:
    """Clean up the observed pose of the report's manipulated object.

    First the turn (about the part's centre) that makes every PL-PL pair's
    faces parallel and every NC-PC pair's axes parallel ("the vertices of one
    face lie on the other", "their axes are parallel"); directions no contact
    fixes (about a face's normal, about a shaft) are not turned. Then, on the
    turned part, one least-squares translation: every manipulated face onto its
    environment plane, every manipulated axis onto its environment axis.
    """
    m = report.world.objects[report.manipulated]
    src, dst = [], []
    for c in report.contacts:
        es, ms = c.environment_surface, c.manipulated_surface
        if c.kind == "face":
            src.append(ms.params["normal"])
            dst.append(-es.params["normal"])
        elif _coaxial(c):
            am, ae = ms.params["axis"], es.params["axis"]
            src.append(am)
            dst.append(ae if float(am @ ae) > 0 else -ae)
    if not src:
        return Cleanup(np.zeros(3), 0.0, ())
    rot = rotation_onto(src, dst)
    if rotation_angle_deg(rot) < NO_TURN_DEG:
        rot = np.eye(3)  # an exact scene's rounding, not a turn
    centre = m.world_vertices.mean(axis=0)

    def turned(points):
        return (np.asarray(points, float) - centre) @ rot.T + centre

    rows, rhs, items = [], [], []
    for k, c in enumerate(report.contacts):
        es, ms = c.environment_surface, c.manipulated_surface
        if c.kind == "face":
            n, p = es.params["normal"], es.params["point"]
            verts = turned(m.surface_triangles(ms.index).reshape(-1, 3))
            off = -float(((verts - p) @ n).mean())
            rows.append(n)
            rhs.append(off)
            items.append(Correction(k, "PL-PL coplanar", abs(off)))
        elif _coaxial(c):
            axis = es.params["axis"]
            d = es.params["point"] - turned(ms.params["point"])
            perp = d - (d @ axis) * axis
            a, b = plane_basis_from_normal(axis)
            rows += [a, b]
            rhs += [float(perp @ a), float(perp @ b)]
            ang = math.degrees(math.acos(min(1.0, abs(float(ms.params["axis"] @ axis)))))
            items.append(Correction(k, f"{c.pair} coaxial", float(np.linalg.norm(perp)), ang))
    # A direction no contact constrains (along a shaft) must not move: with an
    # observed axis 0.06 degrees off, a plain least-squares solve turned a
    # 0.02 mm disagreement between a face and a shaft into a 60 mm slide along
    # it. Singular values below CLEANUP_RCOND of the largest are dropped.
    t, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=CLEANUP_RCOND)
    return Cleanup(t, float(np.linalg.norm(t)), tuple(items), rot, centre)


def _coaxial(contact) -> bool:
    return (contact.kind == "curved" and contact.environment_surface.kind == "cylinder"
            and contact.manipulated_surface.kind == "cylinder")
