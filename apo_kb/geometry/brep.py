"""Global surfaces of a tessellated B-rep: exact where the file has an equation.

A STEP file's planes, cylinders, cones, spheres and tori become global surfaces
with their axes, radii and angles as the file gives them; faces of the same
surface (a bore split at its seam) become one. B-spline faces go the mesh way
(:func:`apo_kb.geometry.mesh_surfaces.recover_surfaces`): a thread's flanks are
B-splines, and their helix is measured as for a mesh; a spur gear's rim is
measured so too and takes the exact tips, roots and fillets between its
flanks. A face the file names
(``ADVANCED_FACE('bore', ...)``) names its surface, so a feature can refer to
it. The triangles for contacts, pictures and simulation are the same B-rep's
tessellation.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from .bodies import GlobalSurface
from .mesh_repair import repair_mesh
from .mesh_surfaces import recover_surfaces

__all__ = ["surfaces_of_brep"]

#: Digits to which two faces' equations must agree to be one surface (mm).
SAME_SURFACE_DIGITS = 6


def surfaces_of_brep(brep, name=None):
    """The body of a :class:`~apo_kb.files.step_files.TessellatedBrep`.

    Returns
    -------
    vertices : (n, 3) float
    triangles : (m, 3) int
    surfaces : list of GlobalSurface
    surf_of_tri : (m,) int
    repair : MeshRepair
        What closing the tessellation took (faces meet at shared edges, so
        welding their vertices is usually all).
    """
    import trimesh  # heavy; only mesh and STEP files need it

    v, f, repair = repair_mesh(brep.vertices, brep.triangles)
    tm = trimesh.Trimesh(v, f, process=False)
    # Each repaired triangle's face: the original triangle at its centroid.
    _, nearest = cKDTree(brep.vertices[brep.triangles].mean(axis=1)).query(tm.triangles_center)
    face = brep.face_of_triangle[nearest]
    recovered, rec_of_tri = recover_surfaces(tm, name)
    # a gear's rim is one surface with its tips, roots and fillets, which the
    # file has as cylinders of their own between the B-spline flanks
    rim = np.isin(rec_of_tri, [k for k, s in enumerate(recovered) if "gear" in s.params])
    surfaces, surf_of_tri, keyed, named = [], -np.ones(len(f), dtype=int), {}, {}
    for k, spec in enumerate(brep.faces):
        mine = np.flatnonzero((face == k) & ~rim)
        if spec["kind"] == "other" or not len(mine):
            continue
        srf = _exact(spec, tm, mine)
        if srf is None:
            continue
        key = _key(spec, srf)
        if key not in keyed:
            keyed[key] = len(surfaces)
            surfaces.append(srf if name is None or srf.kind == "plane" else replace(srf, name=name))
        if spec.get("name") and not named.get(keyed[key]):     # the file's name for the face, the first given
            named[keyed[key]] = spec["name"]
            surfaces[keyed[key]] = replace(surfaces[keyed[key]], name=spec["name"])
        surf_of_tri[mine] = keyed[key]
    # The rest (B-spline faces, and any face whose equation is not used) as the mesh way found them;
    # a surface whose triangles all come from faces of one name takes it (a thread's named flanks).
    rest = np.flatnonzero(surf_of_tri < 0)
    face_names = np.array([spec.get("name", "") for spec in brep.faces] + [""], dtype=object)
    for k in np.unique(rec_of_tri[rest]):
        mine = rest[rec_of_tri[rest] == k]
        surf_of_tri[mine] = len(surfaces)
        given = set(face_names[face[mine]])
        one = given.pop() if len(given) == 1 else ""
        surfaces.append(replace(recovered[k], name=one) if one else recovered[k])
    return v, f, surfaces, surf_of_tri, repair


def _key(spec, srf):
    """What two faces share when they lie on one surface: its equation with
    the axis as a line (a direction either way, the point nearest the origin)
    and the side the solid is on."""
    def r(x):
        return tuple(np.round(np.asarray(x, float), SAME_SURFACE_DIGITS).ravel().tolist())

    kind, p = spec["kind"], srf.params
    if kind == "plane":
        n = p["normal"]
        return (kind, r(n), r(float(n @ p["point"])))
    if kind == "sphere":
        return (kind, srf.convex, r(p["centre"]), r(p["radius"]))
    axis = np.asarray(spec["axis"], float)
    axis = axis if (axis[np.argmax(np.abs(axis))] > 0) else -axis
    base = np.asarray(spec.get("point", spec.get("centre")), float)
    line = base - (base @ axis) * axis
    if kind == "cylinder":
        return (kind, srf.convex, r(axis), r(line), r(spec["radius"]))
    if kind == "cone":
        apex = base - spec["ref_radius"] / math.tan(spec["semi_angle"]) * np.asarray(spec["axis"], float)
        return (kind, srf.convex, r(axis), r(apex), r(abs(spec["semi_angle"])))
    return (kind, srf.convex, p["side"], r(axis), r(base), r(spec["major"]), r(spec["minor"]))


def _exact(spec, tm, faces):
    """The GlobalSurface of an analytic face from its equation; its extent and
    its side from its triangles (``faces``, indices into ``tm``)."""
    kind = spec["kind"]
    centres, normals, areas = tm.triangles_center[faces], tm.face_normals[faces], tm.area_faces[faces]
    verts = tm.vertices[np.unique(tm.faces[faces])]
    if kind == "plane":
        n = np.asarray(spec["normal"], float)
        if float(areas @ (normals @ n)) < 0:
            n = -n
        return GlobalSurface(0, "plane", {"normal": n, "point": np.asarray(spec["point"], float)})
    if kind == "sphere":
        d = centres - spec["centre"]
        out = float(areas @ ((d / np.linalg.norm(d, axis=1, keepdims=True)) * normals).sum(axis=1))
        return GlobalSurface(0, "sphere", {"centre": np.asarray(spec["centre"], float), "radius": spec["radius"]},
                             convex=out > 0)
    axis = np.asarray(spec["axis"], float)
    base = np.asarray(spec.get("point", spec.get("centre")), float)
    t = (verts - base) @ axis
    radial = centres - base
    radial -= np.outer(radial @ axis, axis)
    rho = np.linalg.norm(radial, axis=1)
    unit = radial / np.maximum(rho, 1e-300)[:, None]
    if kind == "cylinder":
        convex = float(areas @ (unit * normals).sum(axis=1)) > 0
        mid = (t.min() + t.max()) / 2.0
        return GlobalSurface(0, "cylinder", {"point": base + mid * axis, "axis": axis, "radius": spec["radius"],
                                             "height": float(np.ptp(t))}, convex=convex)
    if kind == "cone":
        lo, hi = float(t.min()), float(t.max())
        slope = math.tan(spec["semi_angle"])
        r_lo, r_hi = spec["ref_radius"] + lo * slope, spec["ref_radius"] + hi * slope
        outward = unit - slope * axis[None, :]
        convex = float(areas @ (outward * normals).sum(axis=1)) > 0
        return GlobalSurface(0, "cone", {"point": base + (lo + hi) / 2.0 * axis, "axis": axis,
                                         "radius_bottom": abs(r_lo), "radius_top": abs(r_hi), "height": hi - lo},
                             convex=convex)
    if kind == "torus":
        tube = base + spec["major"] * unit
        away = centres - tube
        away /= np.linalg.norm(away, axis=1, keepdims=True)
        convex = float(areas @ (away * normals).sum(axis=1)) > 0
        side = "outer" if float(areas @ (rho - spec["major"])) > 0 else "inner"
        return GlobalSurface(0, "torus", {"centre": base, "axis": axis, "major": spec["major"],
                                          "minor": spec["minor"], "side": side}, convex=convex)
    return None
