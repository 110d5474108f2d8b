"""Bounding-volume trees of triangle meshes (python-fcl), for collision checks.

The one place that builds them: the world's objects
(:attr:`apo_kb.world.scene.SceneObject.collision_model`), the gripper's sweeps
(:mod:`apo_kb.robot.collisions`) and the path check (:mod:`apo_kb.robot.path_check`).
python-fcl is imported when a tree is first built: ``import apo_kb`` does not pay for it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bvh_model", "collision_object_of"]


def bvh_model(vertices, triangles):
    """A python-fcl bounding-volume tree of a mesh: ``vertices`` (n, 3), ``triangles`` (m, 3)."""
    import fcl  # about 5 MB of C++, heavy: only collision checks need it

    m = fcl.BVHModel()
    m.beginModel(len(vertices), len(triangles))
    m.addSubModel(np.ascontiguousarray(vertices, dtype=np.float64), np.ascontiguousarray(triangles, dtype=np.int32))
    m.endModel()
    return m


def collision_object_of(vertices, triangles):
    """A python-fcl collision object of a mesh placed as it is (identity transform)."""
    import fcl  # heavy (see bvh_model)

    return fcl.CollisionObject(bvh_model(vertices, triangles), fcl.Transform())
