"""Bodies with two-level surfaces: triangles that know their global surface.

A :class:`Body` is a solid's mesh (the papers' approximate level) whose every
triangle points to a :class:`GlobalSurface` (the global level: a plane, a
cylinder with its axis and radius, a sphere, a cone, a torus). Built by
:mod:`apo_kb.geometry.shapes` and :mod:`apo_kb.geometry.mesh_surfaces`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .surfaces import Cylinder, Sphere, TorusPatch, curvature_class
from .vectors import json_rounded

__all__ = ["GlobalSurface", "Body"]


@dataclass
class GlobalSurface:
    """One global surface of a body, in the body frame.

    Attributes
    ----------
    index : int
        Its index in the body's surface list (the triangles' ``tri_surface``).
    kind : str
        ``plane``, ``cylinder``, ``sphere``, ``cone`` or ``facet`` (a planar
        triangle group without a global equation, from a mesh file).
    params : dict
        The equation: plane ``normal`` (outward), ``point``; cylinder ``point``,
        ``axis``, ``radius``; sphere ``centre``, ``radius``; cone ``point``,
        ``axis``, ``radius_bottom``, ``radius_top``, ``height``.
    convex : bool
        For curved surfaces: the solid is on the inside (a bar), not outside
        (a hole's wall).
    name : str or None
        Name from the scene file (``cradle``, ``bolt.side``), for features.
    properties : dict
        Mechanical properties by id, with their parameters.
    """

    index: int
    kind: str
    params: dict
    convex: bool = True
    name: str | None = None
    properties: dict = field(default_factory=dict)
    curvature_class: str | None = None

    def __repr__(self) -> str:
        r = f", r={self.params['radius']:g}" if "radius" in self.params else ""
        return f"GlobalSurface(#{self.index} {self.name or ''} {self.kind} {self.curvature_class or '?'}{r})"

    def principal_curvatures(self) -> tuple[float, float]:
        """(k1, k2), positive where the surface bends away from its outward
        normal; a cone's at its mid-height circle."""
        p = self.params
        if self.kind in ("plane", "facet"):
            return (0.0, 0.0)
        if self.kind == "cylinder":
            return Cylinder(p["radius"], self.convex).principal_curvatures()
        if self.kind == "cone":
            r = (p["radius_bottom"] + p["radius_top"]) / 2.0
            slant = math.atan2(abs(p["radius_bottom"] - p["radius_top"]), p["height"])
            k = math.cos(slant) / r
            return (k, 0.0) if self.convex else (-k, 0.0)
        if self.kind == "sphere":
            return Sphere(p["radius"], self.convex).principal_curvatures()
        if self.kind == "torus":
            return TorusPatch(p["major"], p["minor"], p["side"], self.convex).principal_curvatures()
        raise InputError(f"no principal curvatures for a {self.kind} surface")

    def classified(self, rules) -> "GlobalSurface":
        """The surface with its curvature class from the curvature ``rules``."""
        k1, k2 = self.principal_curvatures()
        return replace(self, curvature_class=curvature_class(k1 * k2, (k1 + k2) / 2.0, rules))

    def radius(self) -> float | None:
        return self.params.get("radius")

    def transformed(self, t: np.ndarray) -> "GlobalSurface":
        """The surface with its equation mapped by the 4x4 transform ``t``."""
        r, p = t[:3, :3], t[:3, 3]
        out = {}
        for k, v in self.params.items():
            if k in ("normal", "axis"):
                out[k] = r @ np.asarray(v)
            elif k in ("point", "centre"):
                out[k] = r @ np.asarray(v) + p
            else:
                out[k] = v
        return replace(self, params=out)

    def flipped(self) -> "GlobalSurface":
        params = dict(self.params)
        if "normal" in params:
            params["normal"] = -np.asarray(params["normal"])
        return replace(self, params=params, convex=not self.convex)

    def to_dict(self) -> dict:
        def conv(v):
            return json_rounded(v) if isinstance(v, (np.ndarray, float)) else v

        return {"index": self.index, "name": self.name, "kind": self.kind,
                "class": self.curvature_class, "convex": self.convex,
                "params": {k: conv(v) for k, v in self.params.items()},
                "properties": self.properties}


@dataclass
class Body:
    """A solid's mesh in its body frame and its global surfaces.

    Attributes
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
    tri_surface : (m,) int
        Global surface index of each triangle.
    surfaces : list of GlobalSurface
    """

    vertices: np.ndarray
    triangles: np.ndarray
    tri_surface: np.ndarray
    surfaces: list[GlobalSurface]

    @functools.cached_property
    def corners(self) -> np.ndarray:
        """The eight corners (8, 3) of the body-frame bounding box."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])

    @functools.cached_property
    def triangles_by_surface(self) -> tuple[np.ndarray, np.ndarray]:
        """(order (m,), starts (s + 1,)): the triangles of surface ``k`` are
        ``triangles[order[starts[k]:starts[k + 1]]]``, in their own order
        (found once: a part of thousands of surfaces is not scanned again for
        each)."""
        order = np.argsort(self.tri_surface, kind="stable")
        starts = np.searchsorted(self.tri_surface[order], np.arange(len(self.surfaces) + 1))
        return order, starts

    def surface_triangles(self, index: int) -> np.ndarray:
        """Vertex indices (k, 3) of the triangles of global surface ``index``."""
        order, starts = self.triangles_by_surface
        return self.triangles[order[starts[index]:starts[index + 1]]]

    def __repr__(self) -> str:
        return (f"Body({len(self.vertices)} vertices, {len(self.triangles)} triangles, "
                f"{len(self.surfaces)} global surfaces)")

    def triangle_normals(self) -> np.ndarray:
        """Outward unit normals (m, 3) of the triangles, body frame (found once;
        not to be written to)."""
        return self._triangle_normals

    @functools.cached_property
    def _triangle_normals(self) -> np.ndarray:
        v = self.vertices[self.triangles]
        n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def creases(self, kinds: tuple, angle_deg: float) -> tuple:
        """The edges two of its surfaces of ``kinds`` share at more than the
        angle, body frame: ``(start (e, 3), vector (e, 3), faces (e, 2) int,
        out (e, 3), convex (e,) bool)``, ``out`` the sum of the two faces'
        outward normals, ``convex`` where the second face falls away behind the
        first's plane (a box's edge, not a V-groove's bottom).
        Found once for each ``(kinds, angle_deg)``: an edge of a surface's
        outline lies in one of its triangles (a diagonal in two), and the
        mesh's faces share their vertices."""
        cache = self.__dict__.setdefault("_creases", {})
        if (kinds, angle_deg) not in cache:
            cache[kinds, angle_deg] = self._find_creases(kinds, angle_deg)
        return cache[kinds, angle_deg]

    def _find_creases(self, kinds: tuple, angle_deg: float) -> tuple:
        flat = np.array([s.kind in kinds for s in self.surfaces], dtype=bool)
        pick = np.flatnonzero(flat[self.tri_surface]) if len(self.surfaces) else np.zeros(0, dtype=np.intp)
        tri, face = self.triangles[pick], self.tri_surface[pick]
        a, b = tri.reshape(-1), np.roll(tri, -1, axis=1).reshape(-1)
        third = np.roll(tri, -2, axis=1).reshape(-1)
        face = np.repeat(face, 3)
        n = len(self.vertices)
        edge = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
        _, inverse, count = np.unique(edge * len(self.surfaces) + face, return_inverse=True, return_counts=True)
        outline = count[inverse.reshape(-1)] == 1
        e, f, start, end, third = edge[outline], face[outline], a[outline], b[outline], third[outline]
        order = np.argsort(e, kind="stable")
        e, f, start, end, third = e[order], f[order], start[order], end[order], third[order]
        _, first, count = np.unique(e, return_index=True, return_counts=True)
        i = first[count == 2]  # the outline of exactly two faces (and i + 1 the other)
        normals = np.array([np.asarray(s.params.get("normal", (0.0, 0.0, 0.0)), float)
                            for s in self.surfaces]).reshape(-1, 3)
        n1, n2 = normals[f[i]], normals[f[i + 1]]
        keep = np.einsum("ij,ij->i", n1, n2) < math.cos(math.radians(angle_deg))
        i = i[keep]
        p0, p1 = self.vertices[start[i]], self.vertices[end[i]]
        convex = np.einsum("ij,ij->i", n1[keep], self.vertices[third[i + 1]] - p0) < 0.0
        return p0, p1 - p0, np.stack([f[i], f[i + 1]], axis=1), n1[keep] + n2[keep], convex

    def convex_creases(self, angle_deg: float) -> tuple:
        """The convex edges where two different surfaces of any kind meet at
        more than the angle (a hole's rim, a groove's edges, a box's edges),
        body frame: ``(ends (e, 2) int, faces (e, 2) int, normals (e, 2, 3))``,
        the two vertices, the two surfaces, and the outward normals of the two
        triangles at each edge. Found once for each angle: each edge is the
        side of exactly two triangles of a closed mesh."""
        cache = self.__dict__.setdefault("_convex_creases", {})
        if angle_deg not in cache:
            cache[angle_deg] = self._find_convex_creases(angle_deg)
        return cache[angle_deg]

    def _find_convex_creases(self, angle_deg: float) -> tuple:
        i, j, a, b, opposite = self._sides
        owner = np.repeat(np.arange(len(self.triangles)), 3)
        fi, fj = self.tri_surface[owner[i]], self.tri_surface[owner[j]]
        normals = self.triangle_normals()
        ni, nj = normals[owner[i]], normals[owner[j]]
        v = self.vertices
        sharp = np.einsum("ij,ij->i", ni, nj) < math.cos(math.radians(angle_deg))
        convex = np.einsum("ij,ij->i", ni, v[opposite] - v[a]) < 0.0  # the other triangle falls away
        keep = (fi != fj) & sharp & convex
        return (np.stack([a[keep], b[keep]], axis=1), np.stack([fi[keep], fj[keep]], axis=1),
                np.stack([ni[keep], nj[keep]], axis=1))

    @functools.cached_property
    def _sides(self) -> tuple:
        """The mesh's edges as pairs of triangle sides: ``(i, j, a, b,
        opposite)``, side ``i`` (``3 triangle + k``) from vertex ``a`` to ``b``,
        side ``j`` the same edge in the other triangle, ``opposite`` that
        triangle's third vertex; each (p,) int."""
        tri, n = self.triangles, len(self.vertices)
        a, b = tri.reshape(-1), np.roll(tri, -1, axis=1).reshape(-1)
        opposite = np.roll(tri, -2, axis=1).reshape(-1)  # each side's third vertex
        key = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
        order = np.argsort(key, kind="stable")
        key = key[order]
        pair = np.flatnonzero(key[1:] == key[:-1])  # the two sides of one edge are adjacent once sorted
        i, j = order[pair], order[pair + 1]
        return i, j, a[i], b[i], opposite[j]

    @functools.cached_property
    def vertex_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """The triangles at each vertex: ``(start (n + 1,) int, around (3 m,)
        int)``, those at vertex ``v`` ``around[start[v]:start[v + 1]]``."""
        flat = self.triangles.reshape(-1)
        order = np.argsort(flat, kind="stable")
        start = np.searchsorted(flat[order], np.arange(len(self.vertices) + 1))
        return start, order // 3

    def bordering(self, kinds: tuple) -> np.ndarray:
        """Which surfaces (s,) bool share a vertex with a triangle of a surface
        whose kind is not in ``kinds`` (a cylinder's caps, for ``kinds`` the
        flat ones). Found once for each ``kinds``."""
        cache = self.__dict__.setdefault("_bordering", {})
        if kinds not in cache:
            other = np.array([x.kind not in kinds for x in self.surfaces], dtype=bool)
            at = np.zeros(len(self.vertices), dtype=bool)
            at[self.triangles[other[self.tri_surface]].reshape(-1)] = True
            out = np.zeros(len(self.surfaces), dtype=bool)
            out[self.tri_surface[at[self.triangles].any(axis=1)]] = True
            cache[kinds] = out & ~other
        return cache[kinds]

    @functools.cached_property
    def side_across(self) -> np.ndarray:
        """The triangle across each side (3 m,) int: side ``3 t + k`` runs from
        triangle ``t``'s corner ``k`` to ``k + 1``; ``t`` itself where no
        other triangle shares it."""
        i, j, *_ = self._sides
        across = np.repeat(np.arange(len(self.triangles)), 3)
        across[i], across[j] = j // 3, i // 3
        return across

    @functools.cached_property
    def is_convex(self) -> bool:
        """Whether the mesh bounds a convex solid: one closed surface (each
        edge the side of two triangles, Euler characteristic 2) without a
        reflex edge (across each edge the other triangle falls away behind
        this one's plane, to within a millionth of the body's size). A closed
        surface convex at every edge is the boundary of a convex solid."""
        i, j, a, _, opposite = self._sides
        f = len(self.triangles)
        if f == 0 or 2 * len(i) != 3 * f or len(np.unique(self.triangles)) - len(i) + f != 2:
            return False
        v = self.vertices
        size = float(np.ptp(v, axis=0).max())
        rise = np.einsum("ij,ij->i", self.triangle_normals()[i // 3], v[opposite] - v[a])
        return bool((rise <= 1e-6 * size).all())

    def surface(self, name: str) -> GlobalSurface:
        for s in self.surfaces:
            if s.name == name:
                return s
        known = sorted(s.name for s in self.surfaces if s.name)
        raise InputError(f"no surface named {name!r}; named surfaces: {', '.join(known) or 'none'}")
