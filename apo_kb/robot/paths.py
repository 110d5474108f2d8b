"""Collision checks of the gripper's motions, for the program generator.

The sweep of a convex body under a pure translation is exactly the convex hull
of its two placements, so each of the gripper's convex parts (two fingers, the
palm) becomes one hull; their union is intersected with every object near the
path (manifold3d). Contact below the world's distance tolerance cubed in volume
counts as touching.
"""

from __future__ import annotations

import manifold3d as mf
import numpy as np

from .collisions import blocking, gripper_parts_tcp

__all__ = ["translation_sweep", "gripper_solid", "blocking"]


def translation_sweep(gripper, opening: float, tcp0, tcp1, scale: float = 1.0):
    """The volume the gripper sweeps moving in a straight line from TCP pose
    ``tcp0`` to ``tcp1`` (4, 4) of the same orientation."""
    out = None
    for c in gripper_parts_tcp(gripper, opening, scale):
        a = c @ tcp0[:3, :3].T + tcp0[:3, 3]
        b = c @ tcp1[:3, :3].T + tcp1[:3, 3]
        hull = mf.Manifold.hull_points(np.vstack([a, b]).tolist())
        out = hull if out is None else out + hull
    return out


def gripper_solid(gripper, opening: float, tcp, scale: float = 1.0):
    """The gripper at TCP pose ``tcp`` (4, 4), fingers ``opening`` apart."""
    return translation_sweep(gripper, opening, tcp, tcp, scale)
