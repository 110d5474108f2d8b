"""The orientation half of the papers' parameter clean-up (000 section 4.6:
"the vertices of one face lie on the other", "their axes are parallel"),
before the contacts are looked for.

A fitted pose is a fraction of a degree to a few degrees off where few points
see a part (a bolt's head); contacts are found within 1.5 degrees only, so the
observed part is first turned, about its own centre, until its faces that lie
nearly on an environment face are parallel to it and its shafts nearly in an
environment bore are parallel to that bore. The translation is the
recognition's clean-up (:mod:`apo_kb.reasoning.cleanup`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.poses import rotation_angle_deg, rotation_onto

__all__ = ["Alignment", "align_orientation"]


@dataclass(frozen=True)
class Alignment:
    """The turn applied.

    Attributes
    ----------
    object2world : (4, 4) float
        The turned pose.
    angle_deg : float
    pairs : tuple of str
        ``"<surface kind> on <environment object>"`` for each pair used.
    """

    object2world: np.ndarray
    angle_deg: float
    pairs: tuple


def _box(tris, pad):
    pts = tris.reshape(-1, 3)
    return pts.min(axis=0) - pad, pts.max(axis=0) + pad


def _pairs(world, manipulated, max_deg, gap):
    """(direction of the part, direction it should have, weight, label) for every
    nearly parallel, nearly touching surface pair."""
    m = world.objects[manipulated]
    cos_max = math.cos(math.radians(max_deg))
    out = []
    for ms in m.world_surfaces:
        mt = m.surface_triangles(ms.index)
        centre = mt.reshape(-1, 3).mean(axis=0)
        for oid, o in world.objects.items():
            if oid == manipulated:
                continue
            for es in o.world_surfaces:
                if ms.kind == "plane" and es.kind == "plane":
                    nm, ne = ms.params["normal"], es.params["normal"]
                    if float(nm @ ne) > -cos_max:
                        continue
                    lo, hi = _box(o.surface_triangles(es.index), gap)
                    if abs(float((centre - es.params["point"]) @ ne)) > gap or np.any(centre < lo) or np.any(centre > hi):
                        continue
                    area = float(np.linalg.norm(np.cross(mt[:, 1] - mt[:, 0], mt[:, 2] - mt[:, 0]), axis=1).sum())
                    out.append((nm, -ne, area, f"plane on {oid}"))
                elif ms.kind == "cylinder" and es.kind == "cylinder":
                    am, ae = ms.params["axis"], es.params["axis"]
                    if abs(float(am @ ae)) < cos_max:
                        continue
                    d = ms.params["point"] - es.params["point"]
                    off = float(np.linalg.norm(d - (d @ ae) * ae))
                    if off > abs(es.params["radius"] - ms.params["radius"]) + gap:
                        continue
                    lo, hi = _box(o.surface_triangles(es.index), gap + ms.params["radius"])
                    if np.any(centre < lo) or np.any(centre > hi):
                        continue
                    weight = 2.0 * math.pi * ms.params["radius"] * ms.params.get("height", 1.0)
                    out.append((am, ae if am @ ae > 0 else -ae, weight, f"cylinder in {oid}"))
    return out


def align_orientation(world, manipulated: str, max_deg: float = 4.0, gap: float = 3.0) -> Alignment:
    """Turn the manipulated object about its centre so that the surface pairs
    within ``max_deg`` and ``gap`` (scene units) of touching are parallel.

    Returns
    -------
    Alignment
        The pose unchanged (angle 0) when no pair is found.
    """
    t = world.objects[manipulated].object2world.copy()
    pairs = _pairs(world, manipulated, max_deg, gap)
    if not pairs:
        return Alignment(t, 0.0, ())
    r = rotation_onto([p[0] for p in pairs], [p[1] for p in pairs], [p[2] for p in pairs])
    angle = rotation_angle_deg(r)
    if angle > max_deg:
        return Alignment(t, 0.0, ())
    o = world.objects[manipulated]
    c = o.world_vertices.mean(axis=0)
    new = t.copy()
    new[:3, :3] = r @ t[:3, :3]
    new[:3, 3] = r @ (t[:3, 3] - c) + c
    return Alignment(new, angle, tuple(dict.fromkeys(p[3] for p in pairs)))
