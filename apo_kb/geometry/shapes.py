"""Solid shapes with two-level surfaces: triangles that know their global surface.

Each primitive (box, cylinder, sphere, cone) is built as a manifold3d solid whose
triangles carry a ``face_id``: the index of the *global surface* they approximate
(a plane, a cylinder with its axis and radius, a sphere, a cone). manifold3d keeps
``face_id`` through booleans, so after a CSG tree (union, difference,
intersection) every triangle of the result still points to its global surface:
the papers' approximate level (the facets) and global level (the equations).
A surface of a subtracted solid faces the other way in the result: a cylinder
cut out of a block is the concave wall of a hole (NC), not a bar (PC).

Mesh files (STL, OBJ, PLY, GLB, via trimesh) have no analytic data: they are
closed by :mod:`apo_kb.geometry.mesh_repair` and their surfaces are recovered
by :mod:`apo_kb.geometry.mesh_surfaces`. This module reads no file: a
mesh node is handed to the caller's ``mesh_loader``.

Every surface's curvature class comes from the knowledge base's curvature rules
(``surface_rules/curvature_classes.yaml``), through its principal curvatures.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

import manifold3d as mf
import numpy as np

from ..errors import InputError
from .bodies import Body, GlobalSurface
from .brep import surfaces_of_brep
from .mesh_repair import check_closed, repair_mesh
from .mesh_surfaces import recover_surfaces
from ..tolerances import MAX_COORDINATE as MAX_EXTENT
from .poses import transform_from_pose

__all__ = ["build_shape", "DEFAULT_SEGMENTS"]

log = logging.getLogger(__name__)

#: Facets around a full circle for cylinders, cones and spheres.
DEFAULT_SEGMENTS = 64
#: Deepest CSG tree accepted.
MAX_CSG_DEPTH = 32


def estimate_triangles(spec, segments: int = DEFAULT_SEGMENTS, where: str = "shape", depth: int = 0) -> int:
    """An upper estimate of the triangles a shape will have, from its
    specification alone (mesh files count 0: they are counted once read).

    Raises
    ------
    InputError
        For CSG nested deeper than :data:`MAX_CSG_DEPTH`.
    """
    if depth > MAX_CSG_DEPTH:
        raise InputError(f"{where}: expected CSG nested at most {MAX_CSG_DEPTH} deep; found deeper")
    if not isinstance(spec, dict):
        return 0
    for op in ("union", "difference", "intersection"):
        if isinstance(spec.get(op), list):
            # A boolean keeps its operands' triangles and cuts some along the
            # intersection curves: twice the sum bounds it in practice.
            return 2 * sum(estimate_triangles(c, segments, f"{where}.{op}[{i}]", depth + 1)
                           for i, c in enumerate(spec[op]))
    for kind, per in (("sphere", lambda s: s * s // 2 + s), ("torus", lambda s: 2 * s * s),
                      ("cylinder", lambda s: 4 * s), ("cone", lambda s: 4 * s)):
        if isinstance(spec.get(kind), dict):
            s = spec[kind].get("segments", segments)
            return per(int(s)) if isinstance(s, int) and not isinstance(s, bool) else 0
    return 12 if "box" in spec else 0






class _Builder:
    """Builds a CSG tree into one manifold, numbering global surfaces as it goes."""

    def __init__(self, mesh_loader, segments: int):
        self.mesh_loader = mesh_loader
        self.segments = segments
        self.surfaces: list[GlobalSurface] = []

    def add_surfaces(self, surfaces):
        first = len(self.surfaces)
        for k, s in enumerate(surfaces):
            self.surfaces.append(replace(s, index=first + k))
        return first

    def build(self, node, where: str):
        if not isinstance(node, dict):
            raise InputError(f"{where}: expected a shape mapping; found {node!r}")
        local = transform_from_pose(node.get("pose"))
        name = node.get("name")
        ops = [k for k in ("union", "difference", "intersection") if k in node]
        prims = [k for k in ("box", "cylinder", "sphere", "cone", "torus", "mesh", "step") if k in node]
        if len(ops) + len(prims) != 1:
            found = ", ".join(ops + prims) or "none"
            raise InputError(f"{where}: expected exactly one of box, cylinder, sphere, cone, torus, mesh, step, "
                             f"union, difference, intersection; found {found}")
        if ops:
            op = ops[0]
            children = node[op]
            if not isinstance(children, list) or len(children) < 2:
                raise InputError(f"{where}: {op} needs a list of at least two shapes")
            parts = []
            for i, child in enumerate(children):
                start = len(self.surfaces)
                m = self.build(child, f"{where}.{op}[{i}]")
                if op == "difference" and i > 0:
                    for k in range(start, len(self.surfaces)):
                        self.surfaces[k] = self.surfaces[k].flipped()
                parts.append(m)
            result = parts[0]
            for m in parts[1:]:
                result = result + m if op == "union" else (result - m if op == "difference" else result ^ m)
        else:
            kind = prims[0]
            result, surfaces = getattr(self, f"_{kind}")(node[kind], where, name)
            if surfaces is not None:  # mesh files come tagged
                result = self._tag(result, surfaces)
        if not np.allclose(local, np.eye(4)):
            self._transform_last(result, local)
            result = result.transform(local[:3, :].astype(float))
        return result

    def _transform_last(self, manifold, local):
        # The surfaces of this node are those whose ids its manifold carries;
        # ids a boolean removed are dropped at the end anyway.
        mesh = manifold.to_mesh64()
        present = set(np.unique(np.asarray(mesh.face_id)).tolist())
        for k in present:
            if k < len(self.surfaces):
                self.surfaces[k] = self.surfaces[k].transformed(local)

    def _tag(self, manifold, surfaces_and_assign):
        surfaces, assign = surfaces_and_assign
        first = self.add_surfaces(surfaces)
        mesh = manifold.to_mesh64()
        v = np.array(mesh.vert_properties, dtype=np.float64, order="C")[:, :3].copy(order="C")
        t = np.array(mesh.tri_verts, dtype=np.uint64, order="C")
        tri = v[t.astype(np.int64)]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        local_ids = assign(tri.mean(axis=1), normals)
        face_id = (np.asarray(local_ids, dtype=np.int64) + first).astype(np.uint64)
        return mf.Manifold(mf.Mesh64(v, t, face_id=face_id))

    # ---------------------------------------------------------------- primitives

    def _box(self, spec, where, name):
        size = _positive_vector(spec.get("size") if isinstance(spec, dict) else None, f"{where}.box.size")
        manifold = mf.Manifold.cube(size.tolist(), center=True)
        axes = [("+x", 0, 1), ("-x", 0, -1), ("+y", 1, 1), ("-y", 1, -1), ("+z", 2, 1), ("-z", 2, -1)]
        surfaces = []
        for label, ax, sign in axes:
            n = np.zeros(3)
            n[ax] = sign
            surfaces.append(GlobalSurface(0, "plane", {"normal": n, "point": n * size[ax] / 2},
                                          name=f"{name}.{label}" if name else None))

        def assign(centres, normals):
            ax = np.argmax(np.abs(normals), axis=1)
            sign = np.sign(normals[np.arange(len(normals)), ax])
            return ax * 2 + (sign < 0)

        return manifold, (surfaces, assign)

    def _cylinder(self, spec, where, name):
        r = _positive(_get(spec, "radius", where + ".cylinder"), f"{where}.cylinder.radius")
        h = _positive(_get(spec, "height", where + ".cylinder"), f"{where}.cylinder.height")
        seg = int(spec.get("segments", self.segments))
        manifold = mf.Manifold.cylinder(h, r, r, seg, True)
        return manifold, _round_surfaces("cylinder", {"point": np.zeros(3), "axis": np.array([0, 0, 1.0]),
                                                      "radius": r, "height": h}, h, name)

    def _cone(self, spec, where, name):
        r1 = _nonneg(_get(spec, "radius_bottom", where + ".cone"), f"{where}.cone.radius_bottom")
        r2 = _nonneg(spec.get("radius_top", 0.0), f"{where}.cone.radius_top")
        h = _positive(_get(spec, "height", where + ".cone"), f"{where}.cone.height")
        if r1 == 0 and r2 == 0:
            raise InputError(f"{where}.cone: expected a radius above zero; found both zero")
        seg = int(spec.get("segments", self.segments))
        manifold = mf.Manifold.cylinder(h, r1, r2, seg, True)
        return manifold, _round_surfaces("cone", {"point": np.zeros(3), "axis": np.array([0, 0, 1.0]),
                                                  "radius_bottom": r1, "radius_top": r2, "height": h}, h, name)

    def _sphere(self, spec, where, name):
        r = _positive(_get(spec, "radius", where + ".sphere"), f"{where}.sphere.radius")
        seg = int(spec.get("segments", self.segments))
        manifold = mf.Manifold.sphere(r, seg)
        surfaces = [GlobalSurface(0, "sphere", {"centre": np.zeros(3), "radius": r}, name=name)]
        return manifold, (surfaces, lambda c, n: np.zeros(len(c), dtype=int))

    def _torus(self, spec, where, name):
        big = _positive(_get(spec, "major", where + ".torus"), f"{where}.torus.major")
        small = _positive(_get(spec, "minor", where + ".torus"), f"{where}.torus.minor")
        if not big > small:
            raise InputError(f"{where}.torus: expected major > minor; found {big:g} and {small:g}")
        seg = int(spec.get("segments", self.segments))
        manifold = mf.CrossSection.circle(small, seg).translate([big, 0]).revolve(seg)
        base = {"centre": np.zeros(3), "axis": np.array([0, 0, 1.0]), "major": big, "minor": small}
        # One global surface per side: the outer half is elliptic, the inner
        # half (nearer the axis than the tube's centre line) hyperbolic.
        surfaces = [GlobalSurface(0, "torus", {**base, "side": "outer"}, name=name),
                    GlobalSurface(0, "torus", {**base, "side": "inner"},
                                  name=f"{name}.inner" if name else None)]

        def assign(centres, normals):
            return (np.hypot(centres[:, 0], centres[:, 1]) < big).astype(int)

        return manifold, (surfaces, assign)

    def _mesh(self, spec, where, name):
        file = str(_get(spec, "file", where + ".mesh"))
        if self.mesh_loader is None:
            raise InputError(f"{where}.mesh.file: this shape names a mesh file ({file}) but no mesh "
                             f"loader was given; load the scene through apo_kb.load_scene")
        tm = self.mesh_loader(file, f"{where}.mesh.file")
        scale = _positive(spec.get("scale", 1.0), f"{where}.mesh.scale")
        # a loader may keep what this makes (the scene files' keeps it on disk)
        prepare = getattr(self.mesh_loader, "prepared", None) or prepared_mesh
        v, f, surfaces, surf_of_tri, repair = prepare(np.asarray(tm.vertices, dtype=float) * scale,
                                                      np.asarray(tm.faces), name, f"{where}.mesh.file", file)
        if repair:
            log.warning("%s: %s repaired: %s", where, file, repair)
        first = self.add_surfaces(surfaces)
        v = np.ascontiguousarray(v, dtype=np.float64)
        t = np.ascontiguousarray(f, dtype=np.uint64)
        face_id = (surf_of_tri + first).astype(np.uint64)
        # Already tagged: the triangles are the file's own, in its order.
        return mf.Manifold(mf.Mesh64(v, t, face_id=face_id)), None

    def _step(self, spec, where, name):
        """A STEP file's part: its analytic faces exact, its B-spline faces the mesh way."""
        file = str(_get(spec, "file", where + ".step"))
        if self.mesh_loader is None:
            raise InputError(f"{where}.step.file: this shape names a STEP file ({file}) but no file "
                             f"loader was given; load the scene through apo_kb.load_scene")
        part = spec.get("part")
        if part is not None and (not isinstance(part, str) or not part.strip()):
            raise InputError(f"{where}.step.part: expected the name of a part of {file}; found {part!r}")
        scale = _positive(spec.get("scale", 1.0), f"{where}.step.scale")
        # a loader may keep what this makes, and so not read the file again
        kept = getattr(self.mesh_loader, "prepared_step", None)
        if kept is not None:
            v, t, surfaces, surf_of_tri, repair = kept(file, f"{where}.step.file", part, scale, name)
        else:
            brep = self.mesh_loader(file, f"{where}.step.file", step=True, part=part)
            v, t, surfaces, surf_of_tri, repair = prepared_step(brep, scale, name, f"{where}.step.file", file)
        if repair:
            log.info("%s: %s tessellation closed: %s", where, file, repair)
        first = self.add_surfaces(surfaces)
        face_id = (surf_of_tri + first).astype(np.uint64)
        return mf.Manifold(mf.Mesh64(np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(t, dtype=np.uint64),
                                     face_id=face_id)), None






def prepared_mesh(vertices, faces, name, where: str, file: str):
    """A mesh file's triangles closed and their surfaces recovered.

    Parameters
    ----------
    vertices : (n, 3) float
        In the scene's unit.
    faces : (m, 3) int
    name : str or None
        The shape's name, for its curved surfaces.
    where, file : str
        For the message when the mesh cannot be closed.

    Returns
    -------
    vertices : (n', 3) float
    triangles : (m', 3) int
    surfaces : list of GlobalSurface
    surf_of_tri : (m',) int
    repair : str
        What was repaired, or ''.
    """
    import trimesh  # heavy; only mesh files need it

    v, f, repair = repair_mesh(vertices, faces)
    check_closed(v, f, where, file)
    tm = trimesh.Trimesh(v, f, process=False)
    surfaces, surf_of_tri = recover_surfaces(tm, name)
    return np.asarray(tm.vertices, float), np.asarray(tm.faces), surfaces, surf_of_tri, \
        repair.describe() if repair.changed else ""


def prepared_step(brep, scale: float, name, where: str, file: str):
    """A STEP part's tessellation scaled, closed and made surfaces: its analytic
    faces exact, the rest the mesh way. Returns what :func:`prepared_mesh` does."""
    if scale != 1.0:
        brep = replace(brep, vertices=brep.vertices * scale,
                       faces=tuple(_scaled_equation(f, scale) for f in brep.faces))
    v, t, surfaces, surf_of_tri, repair = surfaces_of_brep(brep, name)
    check_closed(v, t, where, file)
    return v, t, surfaces, surf_of_tri, repair.describe() if repair.changed else ""


def _scaled_equation(face, k):
    out = dict(face)
    for key in ("point", "centre"):
        if key in out:
            out[key] = np.asarray(out[key]) * k
    for key in ("radius", "ref_radius", "major", "minor"):
        if key in out:
            out[key] = out[key] * k
    return out


def _round_surfaces(kind, side_params, h, name):
    surfaces = [
        GlobalSurface(0, kind, side_params, name=name),
        GlobalSurface(0, "plane", {"normal": np.array([0, 0, 1.0]), "point": np.array([0, 0, h / 2])},
                      name=f"{name}.top" if name else None),
        GlobalSurface(0, "plane", {"normal": np.array([0, 0, -1.0]), "point": np.array([0, 0, -h / 2])},
                      name=f"{name}.bottom" if name else None),
    ]

    def assign(centres, normals):
        out = np.zeros(len(normals), dtype=int)
        cap = np.abs(normals[:, 2]) > 0.999
        out[cap & (normals[:, 2] > 0)] = 1
        out[cap & (normals[:, 2] < 0)] = 2
        return out

    return surfaces, assign


def _get(spec, key, where):
    if not isinstance(spec, dict) or key not in spec:
        raise InputError(f"{where}: missing required field {key!r}")
    return spec[key]


def _positive(v, where):
    try:
        x = float(v)
    except (TypeError, ValueError, OverflowError):
        x = float("nan")
    if not (math.isfinite(x) and 0 < x <= MAX_EXTENT):
        raise InputError(f"{where}: expected a positive number of at most {MAX_EXTENT:g}; found {v!r}")
    return x


def _nonneg(v, where):
    try:
        x = float(v)
    except (TypeError, ValueError, OverflowError):
        x = float("nan")
    if not (math.isfinite(x) and 0 <= x <= MAX_EXTENT):
        raise InputError(f"{where}: expected a number from 0 to {MAX_EXTENT:g}; found {v!r}")
    return x


def _positive_vector(v, where):
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError, OverflowError):
        a = np.full(1, np.nan)
    if a.shape != (3,) or not np.isfinite(a).all() or (a <= 0).any() or (a > MAX_EXTENT).any():
        raise InputError(f"{where}: expected 3 positive numbers of at most {MAX_EXTENT:g}; found {v!r}")
    return a


def build_shape(spec, rules, mesh_loader=None, segments: int = DEFAULT_SEGMENTS,
                where: str = "shape") -> Body:
    """Build a shape specification (a scene file's ``shape``) into a :class:`Body`.

    Parameters
    ----------
    spec : dict
        The shape: a primitive, a mesh node or a CSG tree.
    rules : CurvatureRules
        The knowledge base's curvature classes, for each surface's class.
    mesh_loader : callable, optional
        ``mesh_loader(file, where) -> trimesh.Trimesh`` for mesh nodes; it
        decides which files may be read (the façade confines them to the
        scene's folder).
    segments : int
        Facets around a full circle.

    Raises
    ------
    InputError
        For an unknown or malformed shape, an unreadable or open mesh, or a
        CSG result that is empty.
    """
    b = _Builder(mesh_loader, segments)
    manifold = b.build(spec, where)
    if manifold.is_empty():
        raise InputError(f"{where}: the shape is empty (a difference or intersection removed everything)")
    mesh = manifold.to_mesh64()
    v = np.array(mesh.vert_properties, dtype=float)[:, :3]
    t = np.array(mesh.tri_verts, dtype=np.int64)
    fid = np.array(mesh.face_id, dtype=np.int64)
    present = np.unique(fid)
    remap = {int(old): k for k, old in enumerate(present)}
    surfaces = [replace(b.surfaces[int(old)], index=k).classified(rules) for k, old in enumerate(present)]
    tri_surface = np.array([remap[int(f)] for f in fid], dtype=np.int64)
    return Body(vertices=v, triangles=t, tri_surface=tri_surface, surfaces=surfaces)
