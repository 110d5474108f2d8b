"""Waypoints of a program's motions, as the contract (docs/programs.md) defines
them: straight lines with the orientation turning uniformly, turns about a
stated centre, helices of screws; and where a step may change the hand's joint
branch (turns of the open hand about its own axis).

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["pose_from_json", "line", "rotation", "helix", "tcp_pose", "open_turn", "pieces",
           "LINE_STEP_MM", "TURN_STEP_DEG"]

#: Waypoint spacing of straight lines (mm) and turns (degrees).
LINE_STEP_MM = 2.0
TURN_STEP_DEG = 3.0


def pose_from_json(p) -> np.ndarray:
    """A contract pose (position, quaternion w x y z) as a (4, 4) matrix."""
    from scipy.spatial.transform import Rotation
    w, x, y, z = p["quaternion_wxyz"]
    t = np.eye(4)
    t[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
    t[:3, 3] = p["position"]
    return t


def line(t0, t1, mm: float, step_mm: float = LINE_STEP_MM):
    """Waypoints (4, 4) of a straight line from ``t0`` to ``t1`` (``mm``: scene
    units per mm), the orientation turning uniformly."""
    from scipy.spatial.transform import Rotation, Slerp
    d = float(np.linalg.norm(t1[:3, 3] - t0[:3, 3])) / mm
    ang = math.degrees(Rotation.from_matrix(t1[:3, :3] @ t0[:3, :3].T).magnitude())
    n = max(1, int(math.ceil(max(d / step_mm, ang / TURN_STEP_DEG))))
    slerp = Slerp([0, 1], Rotation.from_matrix([t0[:3, :3], t1[:3, :3]]))
    out = []
    for s in np.linspace(0, 1, n + 1)[1:]:
        t = np.eye(4)
        t[:3, :3] = slerp(s).as_matrix()
        t[:3, 3] = t0[:3, 3] + s * (t1[:3, 3] - t0[:3, 3])
        out.append(t)
    return out


def rotation(tcp, target, centre):
    """Waypoints of a turn about ``centre`` from ``tcp``'s orientation to ``target``'s."""
    from scipy.spatial.transform import Rotation, Slerp
    rot = target[:3, :3] @ tcp[:3, :3].T
    ang = math.degrees(Rotation.from_matrix(rot).magnitude())
    n = max(1, int(math.ceil(ang / TURN_STEP_DEG)))
    slerp = Slerp([0, 1], Rotation.from_matrix([np.eye(3), rot]))
    poses = []
    for s in np.linspace(0, 1, n + 1)[1:]:
        r = slerp(s).as_matrix()
        t = np.eye(4)
        t[:3, :3] = r @ tcp[:3, :3]
        t[:3, 3] = centre + r @ (tcp[:3, 3] - centre)
        poses.append(t)
    return poses

def helix(tcp, c):
    """Waypoints of a screw command from ``tcp``: a helix about its axis."""
    from scipy.spatial.transform import Rotation
    axis = np.asarray(c["axis"], float)
    point = np.asarray(c["axis_point"], float)
    sign = 1.0 if c["handedness"] == "right" else -1.0
    total = float(c["angle_deg"])
    n = max(1, int(math.ceil(total / TURN_STEP_DEG)))
    poses = []
    for a in np.linspace(0, total, n + 1)[1:]:
        m = np.eye(4)
        m[:3, :3] = Rotation.from_rotvec(axis * math.radians(sign * a)).as_matrix()
        m[:3, 3] = point - m[:3, :3] @ point + axis * float(c["pitch"]) * a / 360.0
        poses.append(m @ tcp)
    return poses


def tcp_pose(c) -> np.ndarray:
    return pose_from_json(c["tcp"])


def open_turn(commands, k) -> bool:
    """Command ``k`` turns the open hand about its own tool axis: the TCP stays
    where it was, and the turn's centre lies on the tool axis."""
    c = commands[k]
    if k == 0 or c["command"] != "rotate" or c.get("carried") or c.get("tcp") is None:
        return False
    before = next((d for d in reversed(commands[:k]) if d.get("tcp") is not None), None)
    if before is None:
        return False
    t, t0 = tcp_pose(c), tcp_pose(before)
    off = np.asarray(c["centre"], float) - t[:3, 3]
    on_axis = np.linalg.norm(np.cross(off, t[:3, 2])) < 1e-6 * max(1.0, float(np.linalg.norm(off)))
    return bool(on_axis and np.linalg.norm(t[:3, 3] - t0[:3, 3]) < 1e-6 and abs(t0[:3, 2] @ t[:3, 2]) > 1 - 1e-9)


def pieces(commands) -> list[tuple[int, int]]:
    """``(start, stop)`` command ranges of a step, cut before each turn of the
    open hand about its own tool axis."""
    cuts = [0] + [k for k in range(len(commands)) if open_turn(commands, k)] + [len(commands)]
    return [(a, b) for a, b in zip(cuts, cuts[1:]) if b > a]
