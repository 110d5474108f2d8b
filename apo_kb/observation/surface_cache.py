"""Every object's surface samples, symmetries and nearby surfaces, built once
for an observation (a model is sampled once, not once a step).

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

import numpy as np

from .registration import surface_model, symmetries, symmetry_axes

__all__ = ["SurfaceCache"]


class SurfaceCache:
    """Surface samples of every object, built once."""

    def __init__(self, world):
        self.world = world
        self.cache: dict = {}

    def __call__(self, oid, spacing=0.8):
        if (oid, spacing) not in self.cache:
            b = self.world.objects[oid].body
            self.cache[oid, spacing] = surface_model(b.vertices, b.triangles, spacing)
        return self.cache[oid, spacing]

    def symmetries(self, oid):
        """The object's discrete symmetry rotations (see symmetries)."""
        if ("symmetries", oid) not in self.cache:
            self.cache["symmetries", oid] = symmetries(self(oid), axes=self.axes(oid))
        return self.cache["symmetries", oid]

    def axes(self, oid):
        """The object's axes of continuous symmetry (see symmetry_axes)."""
        if ("axes", oid) not in self.cache:
            self.cache["axes", oid] = symmetry_axes(self(oid))
        return self.cache["axes", oid]

    def others(self, world, oid, centre, radius, normals: bool = False):
        """A cKDTree of the surfaces of every object but ``oid``, posed in
        ``world``, within ``radius`` of ``centre`` (None if there are none);
        with ``normals``, also their outward normals (n, 3)."""
        from scipy.spatial import cKDTree
        pts, nrm = [np.zeros((0, 3))], [np.zeros((0, 3))]
        for o, obj in world.objects.items():
            lo, hi = obj.aabb
            if o == oid or np.any(centre < lo - radius) or np.any(centre > hi + radius):
                continue
            t, sm = obj.object2world, self(o, 1.0)
            p = sm.points @ t[:3, :3].T + t[:3, 3]
            near = np.linalg.norm(p - centre, axis=1) < radius
            pts.append(p[near])
            nrm.append(sm.normals[near] @ t[:3, :3].T)
        pts = np.concatenate(pts)
        tree = cKDTree(pts) if len(pts) else None
        return (tree, np.concatenate(nrm)) if normals else tree
