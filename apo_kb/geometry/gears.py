"""A spur gear measured from its tessellated teeth.

A spur gear's toothed rim is a band of faces parallel to its axis whose outer
profile repeats ``teeth`` times about it. At its tips, the vertices farthest
from the axis, the rim falls into as many equally spaced clusters as there are
teeth; the tips' radius ``ra`` and the count give the module of a standard
tooth (addendum one module: ``ra = m (z + 2) / 2``), and the roots, the rim's
innermost vertices, must lie a standard whole depth below the tips (2.25
modules; a root fillet or a stub tooth moves them, hence the band). The gear
is then kept as what the 000 paper's global surfaces make of it: one cylinder,
its pitch cylinder (radius ``m z / 2``), carrying its measurement. Internal
(ring) gears and helical gears are not measured: their rims stay as facets.
"""

from __future__ import annotations

import math

import numpy as np

from .vectors import plane_basis_from_normal

__all__ = ["measure_gear", "MIN_TEETH", "WHOLE_DEPTH_MODULES"]

#: Fewest teeth a measured gear has (a pinion of fewer undercuts its roots).
MIN_TEETH = 6
#: Most teeth: beyond, one tessellation chord spans a tooth.
MAX_TEETH = 400
#: The band of whole depths (tip to root, in modules) a standard tooth has:
#: 2.25 nominally, 2.0 for a stub tooth, up to 2.5 with a deep root fillet.
WHOLE_DEPTH_MODULES = (1.9, 2.6)
#: Faces whose normals lean from the plane across the axis by less than this
#: (its sine) are the rim's flanks, tips and roots.
SIDE_SINE = 0.05
#: Faces whose normals are nearer the axis than this (its cosine) are the
#: gear's ends, not its rim.
AXIAL_COSINE = 0.99
#: Rim faces reach this far (in modules) inside the measured root circle: a
#: chamfer at a root runs a quarter of a module below it.
ROOT_SLACK = 0.3
#: The tips: vertices within this share of the tip radius of it.
TIP_BAND = 0.01
#: Tips lie on their equal spacing to this share of the tooth pitch.
SPACING = 0.1


def measure_gear(tm, axes) -> dict | None:
    """The spur gear whose axis is one of ``axes``, or None.

    Parameters
    ----------
    tm : trimesh.Trimesh
        A closed mesh.
    axes : list of ((3,) float, (3,) float)
        Candidate axes as (point, unit direction): a bore's, a hub's; the mesh's
        own axis of inertia is tried after them.

    Returns
    -------
    dict or None
        ``axis`` (3,), ``point`` (3,) on the axis at the middle of the rim,
        ``module`` (measured), ``teeth``, ``tip_diameter``, ``root_diameter``,
        ``pitch_diameter``, ``width`` (along the axis), ``external`` (True),
        ``faces`` (k,) int: the rim's faces.
    """
    for point, axis in list(axes) + [_inertia_axis(tm)]:
        found = _gear_about(tm, np.asarray(point, float), np.asarray(axis, float) / np.linalg.norm(axis))
        if found is not None:
            return found
    return None


def _inertia_axis(tm):
    """The mesh's axis of revolution by inertia: the principal axis whose moment
    the other two do not share (a gear of three teeth or more has two equal)."""
    moments = np.asarray(tm.principal_inertia_components, float)
    vectors = np.asarray(tm.principal_inertia_vectors, float)
    spread = [abs(moments[(k + 1) % 3] - moments[(k + 2) % 3]) for k in range(3)]
    return np.asarray(tm.center_mass, float), vectors[int(np.argmin(spread))]


def _gear_about(tm, point, axis):
    normals = tm.face_normals
    side = np.flatnonzero(np.abs(normals @ axis) < SIDE_SINE)
    if len(side) < 4 * MIN_TEETH:
        return None
    e1, e2 = plane_basis_from_normal(axis)
    rel = tm.vertices - point
    rho = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
    verts = np.unique(tm.faces[side])
    ra = float(rho[verts].max())
    if ra <= 0:
        return None
    tips = verts[rho[verts] >= ra * (1.0 - TIP_BAND)]
    teeth, centres = _clusters(np.arctan2(rel[tips] @ e2, rel[tips] @ e1))
    if not MIN_TEETH <= teeth <= MAX_TEETH or not _evenly_spaced(centres, teeth):
        return None
    module = 2.0 * ra / (teeth + 2)
    rf = _root_radius(tm, side, point, axis, e1, e2, teeth)
    lo, hi = WHOLE_DEPTH_MODULES
    if not lo * module <= ra - rf <= hi * module:
        return None     # a hex's corners, a knurl: not a tooth's depth
    # the rim: every face not across the axis that lies outside the root
    # circle, with the chamfers and fillets at the teeth's ends
    rim = np.flatnonzero((np.abs(normals @ axis) < AXIAL_COSINE)
                         & (rho[tm.faces] >= rf - ROOT_SLACK * module).all(axis=1))
    radial = tm.triangles_center[rim] - point
    radial -= np.outer(radial @ axis, axis)
    if float(np.sum((radial * normals[rim]).sum(axis=1) * tm.area_faces[rim])) <= 0:
        return None     # the teeth face inward: a ring gear
    t = rel[np.unique(tm.faces[rim])] @ axis
    middle = 0.5 * (float(t.min()) + float(t.max()))
    return {"axis": axis, "point": point + middle * axis, "module": module, "teeth": int(teeth),
            "tip_diameter": 2.0 * ra, "root_diameter": 2.0 * rf, "pitch_diameter": module * teeth,
            "width": float(t.max() - t.min()), "external": True, "faces": rim}


def _root_radius(tm, side, point, axis, e1, e2, teeth) -> float:
    """The outer profile's lowest point: over narrow sectors (a sixteenth of a
    tooth pitch), the radius of the farthest point of the side faces, least over
    the sectors (a bore's faces lie behind the rim in every sector). A side
    face seen along the axis is a segment; it is sampled at half a sector's
    width, so that a hex's long flat has points in every sector it spans."""
    tri = tm.vertices[tm.faces[side]] - point
    flat = np.stack([tri @ e1, tri @ e2], axis=-1)              # (k, 3, 2)
    ends = np.array([[0, 1], [1, 2], [0, 2]])
    lengths = np.linalg.norm(flat[:, ends[:, 0]] - flat[:, ends[:, 1]], axis=-1)
    pick = ends[np.argmax(lengths, axis=1)]
    a = flat[np.arange(len(side)), pick[:, 0]]
    b = flat[np.arange(len(side)), pick[:, 1]]
    sector = 2.0 * math.pi / (16 * teeth)
    reach = float(np.linalg.norm(flat, axis=-1).max())
    count = np.clip(np.ceil(lengths.max(axis=1) / (0.5 * sector * reach)).astype(int), 1, 4096) + 1
    owner = np.repeat(np.arange(len(side)), count)
    t = (np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)) / np.repeat(count - 1, count)
    pts = a[owner] + t[:, None] * (b[owner] - a[owner])
    rho = np.linalg.norm(pts, axis=1)
    bins = np.minimum((np.mod(np.arctan2(pts[:, 1], pts[:, 0]), 2.0 * math.pi) / sector).astype(int),
                      16 * teeth - 1)
    outer = np.full(16 * teeth, -np.inf)
    np.maximum.at(outer, bins, rho)
    return float(outer[np.isfinite(outer)].min())


def _clusters(angles) -> tuple[int, np.ndarray]:
    """How many clusters angles (k,) in radians fall into about the circle, and
    their centres: split where the gap to the next is over half the largest."""
    a = np.sort(np.mod(angles, 2.0 * math.pi))
    if len(a) < 2:
        return len(a), a
    gaps = np.diff(np.concatenate([a, [a[0] + 2.0 * math.pi]]))
    cut = gaps > 0.5 * gaps.max()
    starts = np.flatnonzero(np.roll(cut, 1))
    if not len(starts):
        return 1, a[:1]
    centres = []
    for k, s in enumerate(starts):
        e = starts[(k + 1) % len(starts)]
        idx = np.arange(s, e if e > s else e + len(a)) % len(a)
        x = np.unwrap(a[idx])
        centres.append(float(np.mean(x)))
    return len(starts), np.asarray(centres)


def _evenly_spaced(centres, teeth: int) -> bool:
    """Whether the clusters' centres (k,) lie on ``teeth`` equal steps about the circle."""
    pitch = 2.0 * math.pi / teeth
    phase = np.mod(centres - centres[0] + 0.5 * pitch, pitch) - 0.5 * pitch
    return bool(np.abs(phase).max() <= SPACING * pitch)
