"""What holds a part the fingers let go of where the simulation has no
physics for it: a thread (not simulated) and a fit of zero clearance (the
simulated fit has the cell's clearance, so its friction is missing).

Imports inside functions: scipy and pybullet are heavy, and a knowledge query
must not pay for them.
"""

from __future__ import annotations

import math

import numpy as np

from ..robot.waypoints import pose_from_json

__all__ = ["hold_in_place", "in_fit", "onto_thread", "release_grip", "set_collisions", "THREAD_HOLD_N"]

#: The force that keeps a part let go in its thread where it is, N.
THREAD_HOLD_N = 1000.0
#: A fit's walls: across its axis (|cos| below), on opposite sides (cos below minus),
#: within this gap of the part (mm; the simulated fit has the cell's clearance).
FIT_ACROSS_COS = 0.3
FIT_OPPOSITE_COS = 0.9
FIT_GAP_MM = 0.5


def hold_in_place(p, client, body: int, max_force: float) -> int:
    """A fixed constraint of ``body`` to the world where it is now, yielding
    to more than ``max_force`` newtons: its id."""
    pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=client)
    cid = p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos,
                             childFrameOrientation=quat, physicsClientId=client)
    p.changeConstraint(cid, maxForce=max_force, physicsClientId=client)
    return cid


def in_fit(p, client, body: int, others, axis) -> bool:
    """Whether ``body`` sits in a fit along ``axis`` (3,): walls of ``others``
    (body ids) on opposite sides across the axis within ``FIT_GAP_MM``. A
    part let go in a fit (3d-e, free only along the axis) is held there by the
    friction of the observed zero-clearance fit (001's stick half-way down a
    through hole); without walls on both sides it did not go in."""
    pts = [x for b in others for x in p.getClosestPoints(body, b, FIT_GAP_MM / 1000.0, physicsClientId=client)]
    n = np.array([x[7] for x in pts], float).reshape(-1, 3)
    n = n[np.abs(n @ np.asarray(axis, float)) < FIT_ACROSS_COS]
    return len(n) >= 2 and float((n @ n.T).min()) <= -FIT_OPPOSITE_COS


def onto_thread(p, client, bodies, part: str, start, c) -> None:
    """Put ``part`` where its thread holds it after screw command ``c``, which
    began with the part at ``start`` (4, 4): the thread couples the advance to
    the turn and keeps the part on its axis, so the part goes to the pose the
    program states for the screw's end, turned by what the hand turned short of
    or past the command. (Held by a constraint in the fingers, a simulated part
    sags a little each cycle: 2 mm over a bolt's 60 regrasps.)"""
    from scipy.spatial.transform import Rotation
    axis = np.asarray(c["axis"], float)
    point = np.asarray(c["axis_point"], float)
    sign = 1.0 if c["handedness"] == "right" else -1.0
    now = bodies.object2world(p, client, part)
    turned = math.degrees(float(Rotation.from_matrix(now[:3, :3] @ start[:3, :3].T).as_rotvec() @ axis)) * sign
    short = turned - float(c["angle_deg"])
    short = (short + 180.0) % 360.0 - 180.0
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(axis * math.radians(sign * short)).as_matrix()
    m[:3, 3] = point - m[:3, :3] @ point + axis * float(c["pitch"]) * short / 360.0
    pos, quat = bodies.body2world(part, m @ pose_from_json(c["object"]))
    p.resetBasePositionAndOrientation(bodies.ids[part], pos, quat, physicsClientId=client)


def set_collisions(p, client, body: int, others, enabled: bool) -> None:
    """Turn the collisions of ``body`` with each of ``others`` (body ids) off
    or on again (a part turning in its thread, whose contact is the thread)."""
    for other in others:
        p.setCollisionFilterPair(body, other, -1, -1, int(enabled), physicsClientId=client)


def release_grip(p, client, constraint: int, body: int) -> None:
    """Remove the constraint that fixed ``body`` to the hand."""
    p.removeConstraint(constraint, physicsClientId=client)
    # A constraint turns off collisions between the hand and the part, and the
    # broadphase forgets their overlapping pairs; removing it brings them back
    # only once the boxes part and meet again, so closing fingers passed
    # through the part. Putting the part where it is re-registers it.
    pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=client)
    lin, ang = p.getBaseVelocity(body, physicsClientId=client)
    p.resetBasePositionAndOrientation(body, pos, quat, physicsClientId=client)
    p.resetBaseVelocity(body, lin, ang, physicsClientId=client)
