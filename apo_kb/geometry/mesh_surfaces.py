"""Global surfaces recovered from a mesh without analytic data (STL, OBJ, PLY, GLB).

Triangles are joined into smooth regions (neighbours meeting at less than
30 degrees: a tessellated cylinder's strips meet at a few degrees, a box's faces
at 90, a 45 degree chamfer at 45). A region is fitted whole with a plane, a
cylinder, a cone or a sphere (:mod:`apo_kb.geometry.surface_fits`). A region
that fits none, as where a fillet blends into a shaft and a shoulder, is cut
along its surface of revolution: the axis from its normal lines, then bands of
one profile slope (a cylinder, a cone, a plane across the axis, or one ring of
a fillet), and runs of bands whose profile is one circle become a torus or a
sphere. Regions swept by a helical motion, joined, are one thread: its axis,
pitch, handedness and diameters measured from the helix. A spur gear's teeth
are one rim: its pitch cylinder, module and tooth count. What fits nothing
stays a set of planar facets. See ``docs/cad.md`` for how far each fit goes.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .bodies import GlobalSurface
from .surface_fits import FitTolerance, Patch, fit_plane, fit_round, fit_screw_motion
from .profiles import cut_profile
from .gears import measure_gear
from .threads import measure_thread

__all__ = ["recover_surfaces", "SMOOTH_DEG", "BAND_DEG"]

log = logging.getLogger(__name__)

#: Neighbours meeting at less than this are one smooth region.
SMOOTH_DEG = 30.0
#: Neighbours whose normals' slopes to the axis differ by less than this are
#: one band of a surface of revolution.
BAND_DEG = 0.25
#: RMS angle (radians) of normal lines to a screw motion's velocity within
#: which a region is swept by it (a tessellation's chords tilt its normals).
SWEPT_RMS = 0.05
#: The same for a rotation, looser: the profile's vertices decide after
#: (chords between rings of unequal counts tilt the normals by degrees).
TURNED_RMS = 0.08
#: A motion of a pitch above this fraction of the part's size is helical,
#: not a rotation (an M1 thread's 0.25 mm on a 5 mm part is 0.05).
HELICAL_PITCH = 2e-3
#: Fewest triangles a thread has: a helix of a few turns.
MIN_THREAD_TRIANGLES = 60


def recover_surfaces(tm, name=None, rtol: float = 0.002):
    """Global surfaces of a mesh without analytic data.

    Parameters
    ----------
    tm : trimesh.Trimesh
        A closed mesh.
    name : str, optional
        The shape's name: its curved surfaces take it, a thread ``NAME.thread``.
    rtol : float
        Vertex residual allowed, relative to a fitted radius.

    Returns
    -------
    surfaces : list of GlobalSurface
    surf_of_tri : (m,) int
    """
    size = float(np.linalg.norm(np.ptp(tm.vertices, axis=0)))
    tol = FitTolerance(rtol=rtol, atol=max(2e-5 * size, 1e-9))
    surf_of_tri = -np.ones(len(tm.faces), dtype=int)
    surfaces: list[GlobalSurface] = []

    def add(surface, faces):
        surf_of_tri[faces] = len(surfaces)
        if name is not None and surface.kind != "plane":
            surface = replace(surface, name=name)
        surfaces.append(surface)

    swept, leftover = _fit_regions(tm, tol, size, add)
    for faces, fit in _threads(tm, swept, leftover, surf_of_tri, surfaces, tol, size):
        fit = replace(fit, name=f"{name}.thread" if name else "thread")
        surf_of_tri[faces] = len(surfaces)
        surfaces.append(fit)
    gear = _gear(tm, surfaces)
    if gear is not None:
        faces, fit = gear
        surf_of_tri[faces] = len(surfaces)
        surfaces.append(replace(fit, name=f"{name}.gear" if name else "gear"))
    for f, n in zip(tm.facets, tm.facets_normal):
        f = f[surf_of_tri[f] < 0]
        if len(f):
            surf_of_tri[f] = len(surfaces)
            surfaces.append(GlobalSurface(0, "plane", {"normal": np.asarray(n, float),
                                                       "point": tm.vertices[tm.faces[f[0]][0]].astype(float)}))
    for k in np.flatnonzero(surf_of_tri < 0):
        surf_of_tri[k] = len(surfaces)
        surfaces.append(GlobalSurface(0, "facet", {"normal": tm.face_normals[k].astype(float),
                                                   "point": tm.vertices[tm.faces[k][0]].astype(float)}))
    # Surfaces a thread took whole have no triangles left.
    used = np.unique(surf_of_tri)
    remap = -np.ones(len(surfaces), dtype=int)
    remap[used] = np.arange(len(used))
    surfaces, surf_of_tri = [surfaces[k] for k in used], remap[surf_of_tri]
    log.info("mesh %s: %d triangles -> %d surfaces (%s)", name or "", len(tm.faces), len(surfaces),
             ", ".join(f"{k} {sum(s.kind == k for s in surfaces)}"
                       for k in ("plane", "cylinder", "cone", "sphere", "torus", "facet")
                       if any(s.kind == k for s in surfaces)))
    return surfaces, surf_of_tri


def _fit_regions(tm, tol, size, add):
    """Each smooth region fitted whole, or cut along its profile when a
    rotation sweeps it; ``add(surface, faces)`` takes each surface found.
    Returns the helical regions and those that fit nothing (lists of faces),
    for the threads."""
    import trimesh  # heavy; only mesh files need it

    smooth = tm.face_adjacency[tm.face_adjacency_angles < math.radians(SMOOTH_DEG)]
    swept, leftover = [], []
    for g in trimesh.graph.connected_components(smooth, nodes=np.arange(len(tm.faces)), min_len=1):
        g = np.asarray(g)
        patch = Patch.of(tm, g)
        fit = fit_plane(patch, tol) or (fit_round(patch, tol) if len(g) >= 4 else None)
        if fit is not None:
            add(fit, g)
            continue
        motion = fit_screw_motion(patch.centres, patch.normals, patch.areas) if len(g) >= 4 else None
        if motion is None or motion.residual > TURNED_RMS:
            leftover.append(g)
            continue
        if abs(motion.pitch) > HELICAL_PITCH * size and motion.unique:
            (swept if motion.residual <= SWEPT_RMS else leftover).append(g)
            continue
        pieces = _split_revolution(tm, g, motion, tol)
        for faces, fit in pieces:
            add(fit, faces)
        rest = np.setdiff1d(g, np.concatenate([f for f, _ in pieces])) if pieces else g
        if len(rest):
            leftover.append(rest)
    return swept, leftover


def _components(faces, pairs, n_faces):
    """Connected components (lists of face indices) of ``faces`` joined by ``pairs`` (k, 2)."""
    local = -np.ones(n_faces, dtype=np.int64)
    local[faces] = np.arange(len(faces))
    pairs = pairs[(local[pairs] >= 0).all(axis=1)]
    m = len(faces)
    graph = coo_matrix((np.ones(len(pairs)), (local[pairs[:, 0]], local[pairs[:, 1]])), shape=(m, m))
    count, label = connected_components(graph, directed=False)
    order = np.argsort(label, kind="stable")
    bounds = np.searchsorted(label[order], np.arange(count + 1))
    return [faces[order[bounds[k]:bounds[k + 1]]] for k in range(count)], local, label


def _split_revolution(tm, g, motion, tol):
    """The faces of a smooth region swept by a rotation, cut along its profile
    (:func:`~apo_kb.geometry.profiles.cut_profile`): (faces, surface) pairs."""
    pieces = cut_profile(tm.vertices, tm.faces[g], tm.face_normals[g], motion.axis, motion.point, tol)
    return [(g[p.faces], p.surface) for p in pieces]


def _threads(tm, swept, leftover, surf_of_tri, surfaces, tol, size):
    """Helical regions joined through what fits nothing between them (a
    thread's flanks, its crest and root strips), each group fitted with one
    screw motion on its helical regions: a thread, kept as a cylinder of its
    nominal radius carrying its measurement in ``params['thread']``
    (:func:`~apo_kb.geometry.threads.measure_thread`). The unfitted strips and
    the crest and root cylinders about its axis within its radii are taken
    into it."""
    if not swept:
        return []
    helical = np.concatenate(swept)
    loose = np.concatenate(leftover) if leftover else np.zeros(0, dtype=int)
    is_helical = np.zeros(len(tm.faces), dtype=bool)
    is_helical[helical] = True
    out = []
    for comp in _components(np.concatenate([helical, loose]), tm.face_adjacency, len(tm.faces))[0]:
        flanks = comp[is_helical[comp]]
        if len(flanks) < MIN_THREAD_TRIANGLES:
            continue
        patch = Patch.of(tm, flanks)
        motion = fit_screw_motion(patch.centres, patch.normals, patch.areas)
        if motion is None or motion.residual > SWEPT_RMS or abs(motion.pitch) <= HELICAL_PITCH * size:
            continue
        thread = measure_thread(tm, [f for f in swept if is_helical[f].all() and np.isin(f, flanks).all()],
                                motion)
        if thread is None:
            continue
        faces = _within_band(tm, comp, motion, thread, tol)
        faces = _with_bordering_cylinders(tm, faces, motion, thread, surf_of_tri, surfaces, tol)
        log.info("thread: pitch %.4g, diameter %.4g (%.4g to %.4g), %s-handed, %s", thread["pitch"],
                 thread["diameter"], thread["minor_diameter"], thread["major_diameter"], thread["hand"],
                 "external" if thread["external"] else "internal")
        axis = thread["axis"]
        out.append((faces, GlobalSurface(0, "cylinder", {"point": thread["point"], "axis": axis,
                                                         "radius": thread["diameter"] / 2.0,
                                                         "height": thread["length"],
                                                         "thread": {k: v for k, v in thread.items()
                                                                    if k not in ("axis", "point")}},
                                         convex=thread["external"])))
    return out


def _gear(tm, surfaces):
    """A spur gear's toothed rim (:func:`~apo_kb.geometry.gears.measure_gear`
    about the axes of the cylinders and cones found: a bore's, a hub's), kept
    as its pitch cylinder carrying the measurement in ``params['gear']``:
    (faces, surface), or None."""
    axes = [(s.params["point"], s.params["axis"]) for s in surfaces if s.kind in ("cylinder", "cone")]
    gear = measure_gear(tm, axes)
    if gear is None:
        return None
    log.info("gear: module %.4g, %d teeth, tip diameter %.4g, root diameter %.4g", gear["module"],
             gear["teeth"], gear["tip_diameter"], gear["root_diameter"])
    params = {k: v for k, v in gear.items() if k not in ("axis", "point", "faces")}
    return gear["faces"], GlobalSurface(0, "cylinder", {"point": gear["point"], "axis": gear["axis"],
                                                        "radius": gear["pitch_diameter"] / 2.0,
                                                        "height": gear["width"], "gear": params},
                                        convex=True)


def _within_band(tm, faces, motion, thread, tol):
    """The faces whose vertices lie within the thread's radii about its axis."""
    d = tm.vertices[tm.faces[faces]] - thread["point"]
    axis = thread["axis"]
    t = d @ axis
    rho = np.linalg.norm(d - t[..., None] * axis, axis=2)
    slack = tol.limit(thread["major_diameter"] / 2.0)
    ok = ((rho >= thread["minor_diameter"] / 2.0 - slack) & (rho <= thread["major_diameter"] / 2.0 + slack)
          & (np.abs(t) <= thread["length"] / 2.0 + slack)).all(axis=1)
    return faces[ok]


def _with_bordering_cylinders(tm, comp, motion, thread, surf_of_tri, surfaces, tol):
    """``comp`` with the triangles of the cylinders about the motion's axis
    that share an edge with it (a thread's truncated crest and root)."""
    adj = tm.face_adjacency
    inside = np.zeros(len(tm.faces), dtype=bool)
    inside[comp] = True
    touching = np.unique(np.concatenate([adj[inside[adj[:, 0]], 1], adj[inside[adj[:, 1]], 0]]))
    taken = []
    for k in np.unique(surf_of_tri[touching]):
        if k < 0 or surfaces[k].kind != "cylinder":
            continue
        s = surfaces[k]
        axis = thread["axis"]
        d = s.params["point"] - thread["point"]
        off = np.linalg.norm(d - (d @ axis) * axis)
        slack = tol.limit(s.params["radius"])
        inside = thread["minor_diameter"] / 2.0 - slack <= s.params["radius"] <= thread["major_diameter"] / 2.0 + slack
        if abs(float(s.params["axis"] @ axis)) > math.cos(math.radians(1.0)) and off <= slack and inside:
            taken.append(np.flatnonzero(surf_of_tri == k))
    if not taken:
        return comp
    for faces in taken:
        surf_of_tri[faces] = -2  # absorbed: not left for the facets
    return np.concatenate([comp, *taken])
