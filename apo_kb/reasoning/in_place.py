"""Steps done in place: a part turned about the axis its contacts leave free.

A knob turned on its shaft keeps its contacts: its relation before and after
is the same (3d-h), and the ten relations see no step at all. The rotational
relations (:mod:`apo_kb.geometry.twists`) do: where the start state leaves one
rotation free both ways and the pose after is the pose before turned about
that axis (and advanced by its pitch, on a thread), the step is a turn, done
by a revolute task model without detaching or carrying the part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.poses import rotvec_from_matrix
from ..world.contact_points import rotational_freedom

__all__ = ["Turn", "in_place_turn"]


@dataclass(frozen=True)
class Turn:
    """A turn in place.

    Attributes
    ----------
    axis : (3,) float
        Unit axis, its sense that of the turn (right hand).
    point : (3,) float
        A point of the axis.
    angle_deg : float
        How far it turned, positive.
    advance : float
        How far it moved along ``axis`` (a screw's advance; 0 for a turn).
    relation : str
        The start state's rotational relation.
    """

    axis: np.ndarray
    point: np.ndarray
    angle_deg: float
    advance: float
    relation: str

    def to_dict(self) -> dict:
        return {"axis": [round(float(x), 6) + 0.0 for x in self.axis],
                "point": [round(float(x), 6) + 0.0 for x in self.point],
                "angle_deg": round(self.angle_deg, 6), "advance": round(self.advance, 6) + 0.0,
                "relation": self.relation}


def _kept(contact, end) -> bool:
    """Whether the end state has the same pair of surfaces in contact."""
    key = (contact.environment, contact.environment_surface.index, contact.manipulated_surface.index)
    return any((c.environment, c.environment_surface.index, c.manipulated_surface.index) == key
               for c in end.contacts)


def in_place_turn(before, after, start, end, kb) -> Turn | None:
    """The turn that takes the manipulated object from ``before`` to ``after``
    in place, or None when the step is not one.

    It is one when the object touches the same objects before and after, its
    start state leaves one rotation free both ways about an axis (through the
    part, or beside it: a lid's hinge), or the contacts it keeps from start to
    end do (a lid leaning on a stop turns away from it), and its pose after is its pose before
    turned about that axis (by more than the angular tolerance), advanced by
    the axis's pitch.
    """
    envs = {c.environment for c in start.contacts}
    if not envs or envs != {c.environment for c in end.contacts}:
        return None
    freedom, relation = rotational_freedom(start, kb)
    if freedom.rotations != 1 or freedom.point is None:
        # a stop it leaned on, a seat it closes on: a contact the turn leaves or
        # meets bounds the turn; the contacts it keeps (a hinge's) give the axis
        kept = [c for c in start.contacts if _kept(c, end)]
        if not kept or len(kept) == len(start.contacts):
            return None
        freedom, relation = rotational_freedom(replace(start, contacts=tuple(kept)), kb)
        if freedom.rotations != 1 or freedom.point is None:
            return None
    tol = after.tolerances
    m = start.manipulated
    t0, t1 = before.objects[m].object2world, after.objects[m].object2world
    motion = t1 @ np.linalg.inv(t0)
    rv = rotvec_from_matrix(motion[:3, :3])
    angle = float(np.linalg.norm(rv))
    if math.degrees(angle) <= tol.angle_deg:
        return None
    axis = np.asarray(freedom.axis, float)
    if float(abs(rv @ axis)) / angle < math.cos(math.radians(tol.angle_deg)):
        return None
    axis = axis if float(rv @ axis) > 0 else -axis
    point = np.asarray(freedom.point, float)
    moved = motion[:3, :3] @ point + motion[:3, 3] - point  # how far the axis moved
    advance = float(moved @ axis)
    if float(np.linalg.norm(moved - advance * axis)) > tol.distance:
        return None
    if abs(advance - freedom.pitch * angle) > tol.distance:
        return None
    if abs(advance) <= 1e-9 * max(1.0, float(np.linalg.norm(point))):
        advance = 0.0  # a pure turn: rounding must not pick the axis's sense
    return Turn(axis, point, math.degrees(angle), advance, relation.id if relation else "")
