"""The parameter clean-up (000 section 4.6): the observed pose made consistent
with the recognised relation."""

from __future__ import annotations

import math

import numpy as np

from ..geometry.vectors import plane_basis_from_normal
from .step import Cleanup, Correction

__all__ = ["cleanup", "CLEANUP_RCOND"]

#: Directions whose constraint is weaker than this share of the strongest are
#: left as observed (a pose is constrained by contacts, or not at all).
CLEANUP_RCOND = 0.1


def cleanup(report) -> Cleanup:
    """Clean up the observed pose of the report's manipulated object.

    PL-PL contacts: every manipulated face onto its environment plane; NC-PC
    contacts: the manipulated axis onto the environment axis (coaxial). Both as
    one least-squares translation. The angle between paired axes is reported
    (a rotation is not applied: the orientation comes from the observation).
    """
    rows, rhs, items = [], [], []
    m = report.world.objects[report.manipulated]
    for k, c in enumerate(report.contacts):
        es, ms = c.environment_surface, c.manipulated_surface
        if c.kind == "face":
            n, p = es.params["normal"], es.params["point"]
            verts = m.surface_triangles(ms.index).reshape(-1, 3)
            off = -float(((verts - p) @ n).mean())
            rows.append(n)
            rhs.append(off)
            items.append(Correction(k, "PL-PL coplanar", abs(off)))
        elif c.kind == "curved" and es.kind == "cylinder" and ms.kind == "cylinder":
            axis = es.params["axis"]
            d = es.params["point"] - ms.params["point"]
            perp = d - (d @ axis) * axis
            a, b = plane_basis_from_normal(axis)
            rows += [a, b]
            rhs += [float(perp @ a), float(perp @ b)]
            ang = math.degrees(math.acos(min(1.0, abs(float(ms.params["axis"] @ axis)))))
            items.append(Correction(k, f"{c.pair} coaxial", float(np.linalg.norm(perp)), ang))
    if not rows:
        return Cleanup(np.zeros(3), 0.0, ())
    # A direction no contact constrains (along a shaft) must not move: with an
    # observed axis 0.06 degrees off, a plain least-squares solve turned a
    # 0.02 mm disagreement between a face and a shaft into a 60 mm slide along
    # it. Singular values below CLEANUP_RCOND of the largest are dropped.
    t, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=CLEANUP_RCOND)
    return Cleanup(t, float(np.linalg.norm(t)), tuple(items))
