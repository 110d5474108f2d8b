"""Convex pieces of a measured spur gear: a hub and one piece a tooth.

The sectors that :func:`~apo_kb.simulation.convex.convex_pieces` cuts about a
bore bridge the gaps between a gear's teeth: the simulated gear is a disc at
its tip circle, and no other gear's teeth can enter it. A gear whose rim was
measured (``params['gear']``, :mod:`apo_kb.geometry.gears`) is cut instead at
a circle a little above its root circle, below where the mating teeth reach
(their tips stop a quarter of a module, the clearance, short of the root):
each tooth outside it is one piece, its hull (an involute flank is convex),
and the hub inside the root circle is cut as any part with a bore. The band
between, a third of a millimetre at module 2, is not simulated: the pieces
are of one rigid body, and nothing fits into it.

Imports inside functions: manifold3d is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

import logging

import numpy as np

__all__ = ["gear_rims", "split_gear", "CUT_ABOVE_ROOT"]

log = logging.getLogger("apo_kb.simulation")

#: Where the teeth are cut from the hub, in modules above the root circle:
#: under the standard clearance of 0.25, so the mating tips clear the hub.
CUT_ABOVE_ROOT = 0.15
#: The hub ends this far under the root circle, in modules: a clean annulus.
HUB_BELOW_ROOT = 0.02


def gear_rims(surfaces) -> list:
    """The measured spur-gear rims among ``surfaces`` (GlobalSurface)."""
    return [s for s in surfaces if "gear" in s.params and s.params["gear"].get("external", True)]


def split_gear(vertices, triangles, rim):
    """The hub (vertices (n, 3), triangles (m, 3)) inside the cut circle of the
    measured rim ``rim``, and the teeth outside it (a list of (k, 3) vertex
    arrays, one a tooth); None when the cut does not give one piece a tooth."""
    import manifold3d as mf

    from .convex import _solid

    g = rim.params["gear"]
    axis = np.asarray(rim.params["axis"], float)
    point = np.asarray(rim.params["point"], float)
    root = g["root_diameter"] / 2.0
    radius = root + CUT_ABOVE_ROOT * g["module"]
    from ..geometry.vectors import plane_basis_from_normal

    e1, e2 = plane_basis_from_normal(axis)
    place = np.eye(4)
    place[:3, :3] = np.stack([e1, e2, axis], axis=1)
    place[:3, 3] = point
    height = 4.0 * float(np.ptp(vertices, axis=0).max()) + 1.0
    def cylinder(r):
        return mf.Manifold.cylinder(height, r, r, 32 * g["teeth"], True).transform(place[:3, :])

    solid = _solid(vertices, triangles)
    # the thin band between the two circles (the teeth's feet and root fillets)
    # is left out: its fillets' reflex edges cut the hub into hundreds of slivers
    hub, rest = solid ^ cylinder(root - HUB_BELOW_ROOT * g["module"]), solid - cylinder(radius)
    teeth = [np.asarray(piece.to_mesh().vert_properties, float)[:, :3] for piece in rest.decompose()]
    if len(teeth) != g["teeth"]:
        log.warning("gear of %d teeth cut into %d pieces at r %.4g: simulated as one solid",
                    g["teeth"], len(teeth), radius)
        return None
    mesh = hub.to_mesh()
    return (np.asarray(mesh.vert_properties, float)[:, :3], np.asarray(mesh.tri_verts, np.int64)), teeth
