"""The gripper's geometry for collision checks, and what a volume cuts into.

The one home of both, for grasp choice (:mod:`apo_kb.robot.grasp`) and the
program's paths (:mod:`apo_kb.robot.paths`).
"""

from __future__ import annotations

import numpy as np

from ..geometry.bvh import collision_object_of

__all__ = ["gripper_parts", "gripper_parts_tcp", "blocking"]


def gripper_parts(gripper, opening: float, scale: float = 1.0) -> list[np.ndarray]:
    """Corner points (8, 3) of each convex part of ``gripper`` (two fingers, the
    palm), in the grasp frame (x closing, z from the fingertips to the palm,
    origin the grasp point), fingers ``opening`` apart; ``scale`` converts mm to
    the scene's unit."""
    t, w, length, d = (scale * v for v in (gripper.finger_thickness, gripper.finger_width,
                                           gripper.finger_length, gripper.tip_depth))
    px, py, pz = (scale * v for v in gripper.palm)
    half = opening / 2.0
    boxes = [
        ((half, half + t), (-w / 2, w / 2), (-d, length - d)),
        ((-half - t, -half), (-w / 2, w / 2), (-d, length - d)),
        ((-px / 2, px / 2), (-py / 2, py / 2), (length - d, length - d + pz)),
    ]
    return [np.array([[x, y, z] for x in bx for y in by for z in bz]) for bx, by, bz in boxes]


def gripper_parts_tcp(gripper, opening: float, scale: float = 1.0) -> list[np.ndarray]:
    """The corners of :func:`gripper_parts` in the tool centre point's frame,
    whose z points from the palm to the fingertips (the grasp frame's z points
    the other way; x, the closing direction, is shared)."""
    return [c * np.array([1.0, -1.0, -1.0]) for c in gripper_parts(gripper, opening, scale)]


def blocking(world, sweep, exclude=()) -> list[str]:
    """The objects of ``world`` (but ``exclude``) that ``sweep`` cuts into:
    their overlap's volume is more than the cube of the distance tolerance.
    Bounding boxes, then the two surfaces' bounding-volume trees, rule out
    most first; a sweep whose surface meets none of an object's triangles
    cuts into it only when it lies inside it whole (or it inside the sweep),
    which the boolean below still decides."""
    import fcl  # about 5 MB of C++, heavy: ``import apo_kb`` must not pay for it

    lo, hi = np.asarray(sweep.bounding_box()).reshape(2, 3)
    eps = world.tolerances.distance ** 3
    out, mine = [], None
    for other in world.objects.values():
        if other.id in exclude:
            continue
        box = other.aabb
        if (box[0] > hi).any() or (box[1] < lo).any():
            continue
        if mine is None:
            mesh = sweep.to_mesh64()
            mine = collision_object_of(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts))
        inside = ((box[0] <= lo).all() and (box[1] >= hi).all()) or ((lo <= box[0]).all() and (hi >= box[1]).all())
        if not inside and not fcl.collide(mine, other.collision_model, fcl.CollisionRequest(),
                                          fcl.CollisionResult()):
            continue
        if (sweep ^ other.solid).volume() > eps:
            out.append(other.id)
    return out
