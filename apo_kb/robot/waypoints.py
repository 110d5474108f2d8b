"""The motions of the program contract (docs/programs.md) as waypoints, for
everything that executes or translates a program (the simulator, the URScript
exporter): straight lines with the orientation turning uniformly, turns about a
stated centre, screws' helices; and where a step may change the hand's joint
branch (turns of the open hand about its own tool axis).

Quaternions and orientations go through scipy (Rotation, Slerp), imported
inside the functions: heavy, and ``import apo_kb`` must not pay for it. The
simulation's outcome depends on the waypoints to the last bit (the castle's
block ends 0.28 mm or 1.1 mm from its pose with matrix_from_quaternion's
rounding instead of scipy's), so both users share this one arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.poses import matrix_from_rotvec

__all__ = ["pose_from_json", "line", "arc", "helix", "open_turn", "pieces", "MESH_SEARCH_STEPS"]

#: A ``mesh`` command's search (docs/programs.md): the turns tried each way, a
#: sixteenth of a tooth apart, so half a tooth at most.
MESH_SEARCH_STEPS = 8


def pose_from_json(p) -> np.ndarray:
    """A contract pose (``position``, ``quaternion_wxyz``) as a (4, 4) matrix;
    the inverse of :func:`apo_kb.robot.renderers.pose_json`."""
    from scipy.spatial.transform import Rotation
    w, x, y, z = p["quaternion_wxyz"]
    t = np.eye(4)
    t[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
    t[:3, 3] = p["position"]
    return t


def _slerp(r0, r1):
    """``(turn(s), angle)``: the orientation a share ``s`` of the way from
    ``r0`` to ``r1`` (3, 3), and the whole turn in degrees."""
    from scipy.spatial.transform import Rotation, Slerp
    slerp = Slerp([0, 1], Rotation.from_matrix([r0, r1]))
    return (lambda s: slerp(s).as_matrix()), math.degrees(float(Rotation.from_matrix(r1 @ r0.T).magnitude()))


def line(t0, t1, step: float, step_deg: float) -> list[np.ndarray]:
    """Waypoints (4, 4) of a straight line from ``t0`` to ``t1``, at most ``step``
    (scene units) and ``step_deg`` apart, the orientation turning uniformly."""
    turn, angle = _slerp(t0[:3, :3], t1[:3, :3])
    n = max(1, math.ceil(max(float(np.linalg.norm(t1[:3, 3] - t0[:3, 3])) / step, angle / step_deg)))
    out = []
    for s in np.linspace(0, 1, n + 1)[1:]:
        t = np.eye(4)
        t[:3, :3] = turn(s)
        t[:3, 3] = t0[:3, 3] + s * (t1[:3, 3] - t0[:3, 3])
        out.append(t)
    return out


def arc(t0, centre, t1, step_deg: float) -> list[np.ndarray]:
    """Waypoints (4, 4) of the TCP turning about ``centre`` from ``t0``'s
    orientation to ``t1``'s, ``step_deg`` apart at most."""
    turn, angle = _slerp(np.eye(3), t1[:3, :3] @ t0[:3, :3].T)
    out = []
    for s in np.linspace(0, 1, max(1, math.ceil(angle / step_deg)) + 1)[1:]:
        r = turn(s)
        t = np.eye(4)
        t[:3, :3] = r @ t0[:3, :3]
        t[:3, 3] = centre + r @ (t0[:3, 3] - centre)
        out.append(t)
    return out


def helix(t0, c, step_deg: float) -> list[np.ndarray]:
    """Waypoints (4, 4) of screw command ``c`` from TCP pose ``t0``: the turn
    about its axis (right-hand rule for a right-hand thread) with the advance of
    its pitch, ``step_deg`` apart at most."""
    axis, point = np.asarray(c["axis"], float), np.asarray(c["axis_point"], float)
    sign = 1.0 if c["handedness"] == "right" else -1.0
    total = float(c["angle_deg"])
    out = []
    for a in np.linspace(0, total, max(1, math.ceil(total / step_deg)) + 1)[1:]:
        m = np.eye(4)
        m[:3, :3] = matrix_from_rotvec(axis * math.radians(sign * a))
        m[:3, 3] = point - m[:3, :3] @ point + axis * float(c["pitch"]) * a / 360.0
        out.append(m @ t0)
    return out


def open_turn(commands, k) -> bool:
    """Command ``k`` turns the open hand about its own tool axis: the TCP stays
    where it was, and the turn's centre lies on the tool axis."""
    c = commands[k]
    if k == 0 or c["command"] != "rotate" or c.get("carried") or c.get("tcp") is None:
        return False
    before = next((d for d in reversed(commands[:k]) if d.get("tcp") is not None), None)
    if before is None:
        return False
    t, t0 = pose_from_json(c["tcp"]), pose_from_json(before["tcp"])
    off = np.asarray(c["centre"], float) - t[:3, 3]
    on_axis = np.linalg.norm(np.cross(off, t[:3, 2])) < 1e-6 * max(1.0, float(np.linalg.norm(off)))
    return bool(on_axis and np.linalg.norm(t[:3, 3] - t0[:3, 3]) < 1e-6 and abs(t0[:3, 2] @ t[:3, 2]) > 1 - 1e-9)


def pieces(commands) -> list[tuple[int, int]]:
    """``(start, stop)`` command ranges of a step, cut before each turn of the
    open hand about its own tool axis."""
    cuts = [0] + [k for k in range(len(commands)) if open_turn(commands, k)] + [len(commands)]
    return [(a, b) for a, b in zip(cuts, cuts[1:]) if b > a]
