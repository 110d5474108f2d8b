"""Global surfaces recovered from a mesh without analytic data (STL, OBJ).

Triangles are joined into smooth regions and each region is fitted with a plane,
a sphere or a cylinder; what fits nothing stays a set of planar facets. See
``docs/world-model.md`` for what that means for curved contacts.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .bodies import GlobalSurface
from .vectors import plane_basis_from_normal

__all__ = ["recover_surfaces"]

#: A region is a cylinder when its facet normals' smallest second moment, per
#: facet, is below this: the normals lie in one plane (normal to the axis).
CYLINDER_MOMENT = 1e-6


def recover_surfaces(tm, name=None, rtol: float = 0.01):
    """Global surfaces of a mesh without analytic data.

    Triangles are joined into smooth regions (neighbours meeting at less than
    30 degrees; a tessellated cylinder's strips meet at a few degrees, a box's
    faces at 90). A region whose normals all agree is a plane; otherwise it is
    fitted with a sphere, else a cylinder (axis: the direction normal to all its
    facet normals, then a circle across it), kept when every vertex lies within
    ``rtol`` of the radius. Regions that fit neither fall back to trimesh's
    coplanar facets and single planar facets.

    Returns
    -------
    surfaces : list of GlobalSurface
    surf_of_tri : (m,) int
    """
    import trimesh  # heavy; only mesh files need it

    n_faces = len(tm.faces)
    surf_of_tri = -np.ones(n_faces, dtype=int)
    surfaces: list[GlobalSurface] = []
    adj = tm.face_adjacency
    smooth = adj[tm.face_adjacency_angles < np.radians(30)]
    cos_flat = math.cos(math.radians(1.0))
    for g in trimesh.graph.connected_components(smooth, nodes=np.arange(n_faces), min_len=1):
        g = np.asarray(g)
        normals = tm.face_normals[g]
        mean = normals.mean(axis=0)
        mean /= np.linalg.norm(mean)
        if (normals @ mean).min() >= cos_flat:
            surf_of_tri[g] = len(surfaces)
            surfaces.append(GlobalSurface(0, "plane", {"normal": mean,
                                                       "point": tm.vertices[tm.faces[g[0]][0]].astype(float)}))
            continue
        fit = _fit_round(tm, g, rtol)
        if fit is not None:
            surf_of_tri[g] = len(surfaces)
            surfaces.append(fit if name is None else replace(fit, name=name))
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
    return surfaces, surf_of_tri


def _fit_round(tm, faces, rtol):
    if len(faces) < 4:
        return None
    verts = tm.vertices[np.unique(tm.faces[faces])]
    normals = tm.face_normals[faces]
    centres = tm.triangles_center[faces]
    # Sphere: |x|^2 = 2 c.x + (r^2 - |c|^2), linear least squares in c and k.
    a = np.hstack([2 * verts, np.ones((len(verts), 1))])
    sol, *_ = np.linalg.lstsq(a, (verts ** 2).sum(axis=1), rcond=None)
    c, k = sol[:3], sol[3]
    r2 = k + c @ c
    if r2 > 0:
        r = math.sqrt(r2)
        radial = centres - c
        radial /= np.linalg.norm(radial, axis=1, keepdims=True)
        # Vertices on two circles also lie on a sphere: the facet normals must
        # point along the radius too (within the facets' own tilt).
        along = np.abs((radial * normals).sum(axis=1))
        if (np.abs(np.linalg.norm(verts - c, axis=1) - r).max() <= rtol * r
                and along.min() >= math.cos(math.radians(15))):
            out = (radial * normals).sum(axis=1)
            return GlobalSurface(0, "sphere", {"centre": c, "radius": r}, convex=bool(np.median(out) > 0))
    # Cylinder: facet normals are normal to the axis.
    w, vecs = np.linalg.eigh(normals.T @ normals)
    axis = vecs[:, 0]
    if w[0] > CYLINDER_MOMENT * len(normals):
        return None
    e1, e2 = plane_basis_from_normal(axis)
    p2 = np.stack([verts @ e1, verts @ e2], axis=1)
    a = np.hstack([2 * p2, np.ones((len(p2), 1))])
    sol, *_ = np.linalg.lstsq(a, (p2 ** 2).sum(axis=1), rcond=None)
    c2, k = sol[:2], sol[2]
    r2 = k + c2 @ c2
    if r2 <= 0:
        return None
    r = math.sqrt(r2)
    if np.abs(np.linalg.norm(p2 - c2, axis=1) - r).max() > rtol * r:
        return None
    point = c2[0] * e1 + c2[1] * e2 + (verts @ axis).mean() * axis
    d = centres - point
    radial = d - np.outer(d @ axis, axis)
    out = (radial * normals).sum(axis=1)
    height = float(np.ptp(verts @ axis))
    return GlobalSurface(0, "cylinder", {"point": point, "axis": axis, "radius": r, "height": height},
                         convex=bool(np.median(out) > 0))
