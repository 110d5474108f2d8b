"""The pressed commands executed: ``mesh`` (a gear pressed into mesh, turned
where its teeth stand on the other's), ``snap`` (a part pressed past the
catches of its bending hooks) and ``search-insert`` (a part pressed into a
hole, searched for on a spiral where its rim stops it).

The program's ``tcp`` is where the gear ends, in the turn the observation saw;
``direction`` the way it is pressed (along its axis), ``about`` a point of the
axis, ``turns`` one tooth's turn. The gear is pressed in fine steps; where the
force on it reaches ``stop_force_n`` before the end, its teeth
stand on the other gear's: it is drawn back clear of them (2 mm), turned about its axis a
sixteenth of a tooth further from where it started, one side and then the
other, and pressed again, up to half a tooth each way, as a fitter's hand
rocks a gear until it drops. The gear then ends in the turn that meshes, which
the observation gives to within its error.
"""

from __future__ import annotations

import logging

import numpy as np

from ..geometry.poses import matrix_about_axis
from ..geometry.vectors import plane_basis_from_normal
from ..robot.waypoints import MESH_SEARCH_STEPS as SEARCH_STEPS, arc, line

__all__ = ["PRESSES", "press_to_mesh", "press_past_catch", "press_with_search", "spiral", "PressFailure",
           "PRESS_STEP_MM", "BACK_OFF_MM"]

log = logging.getLogger("apo_kb.simulation")

#: Waypoint spacing of the press, mm.
PRESS_STEP_MM = 0.25
#: The press's share of the arm's speed: slow, as a guarded move's last millimetres.
PRESS_SLOW = 0.1
#: A snap's press ends where its part meets its seat this near its programmed
#: end (mm), pressed with this share of its limit: its hooks sliding down their
#: walls push back less (a few newtons of friction), its seat more.
SEAT_MM = 1.0
SEAT_SHARE = 0.5
#: Physics steps a snap's force must last to stop the press.
HELD_STEPS = 3
#: How far the gear is drawn back before it is turned, mm.
BACK_OFF_MM = 2.0
#: A search-insert stopped more than this short of its end stands on the rim;
#: a press of its spiral that gets this far past the rim found the hole (mm).
SEARCH_SHORT_MM = 1.0
#: How far it is lifted off the rim to move across to the spiral's next point, mm.
SEARCH_LIFT_MM = 0.5


class PressFailure(Exception):
    """A pressed command did not get there: the teeth found no gap within half
    a tooth each way, the hooks did not give below the press's limit."""


def _turned(t, point, axis, angle_deg: float) -> np.ndarray:
    """Pose ``t`` (4, 4) turned by ``angle_deg`` about the line through ``point`` along ``axis``."""
    r = np.eye(4)
    r[:3, :3] = matrix_about_axis(axis, angle_deg)
    r[:3, 3] = point - r[:3, :3] @ point
    return r @ t


def press_to_mesh(ex, c, target) -> float:
    """Run mesh command ``c`` (program JSON) on executor ``ex`` to TCP pose
    ``target`` (4, 4): the angle (degrees) the gear was turned to mesh.

    Raises
    ------
    PressFailure
        When every turn up to half a tooth each way stops short.
    """
    axis = np.asarray(c["direction"], float)
    axis = axis / np.linalg.norm(axis)
    point = np.asarray(c["about"], float)
    step_deg = 360.0 * float(c["turns"]) / (2 * SEARCH_STEPS)
    stop = float(c["stop_force_n"])
    turned = 0.0
    for k in [0] + [s * j for j in range(1, SEARCH_STEPS + 1) for s in (1, -1)]:
        angle = k * step_deg
        if angle != turned:
            here = ex.robot.tcp2world()
            here[:3, :3] = ex.tcp[:3, :3]
            back = here.copy()
            back[:3, 3] -= axis * BACK_OFF_MM * ex.mm
            ex._follow(line(here, back, PRESS_STEP_MM * ex.mm, 3.0))
            goal = _turned(back, point, axis, angle - turned)
            centre = point + axis * float(axis @ (back[:3, 3] - point))
            ex._follow(arc(back, centre, goal, 1.0))
            ex.tcp, turned = goal, angle
        goal = _turned(target, point, axis, turned)
        if not ex._follow(line(ex.tcp, goal, PRESS_STEP_MM * ex.mm, 3.0), slow=PRESS_SLOW,
                          watch=lambda: ex.part_force(axis) >= stop):
            ex.tcp = goal
            if turned:
                log.info("mesh: the teeth dropped in turned %+.2f deg about the press direction", turned)
            return turned
        ex.tcp = ex.robot.tcp2world()
        log.debug("mesh: stopped %.2f short at %+.2f deg", float(axis @ (goal[:3, 3] - ex.tcp[:3, 3])) / ex.mm,
                  turned)
    raise PressFailure(f"the teeth found no gap within half a tooth ({SEARCH_STEPS * step_deg:.3g} deg) "
                      f"each way of the programmed turn")


def press_past_catch(ex, c, target) -> float:
    """Run snap command ``c`` (program JSON) on executor ``ex`` to TCP pose
    ``target`` (4, 4): pressed slowly along ``direction``, the force rising as
    the part's hooks bend on their lead-ins and dropping as they pass their
    catches, until the part meets its seat (half ``limit``, at least
    ``stop_force_n``) within a millimetre of ``target`` (a guarded move's end: pressed on to the position,
    the cover was forced 170 N onto its walls by the part's offset in the
    fingers). Returns the highest force before the seat (N), the hooks' peak.

    Raises
    ------
    PressFailure
        When the force reaches ``limit`` short of the end (the hooks did not
        give), or ``max_travel`` passes with no seat.
    """
    axis = np.asarray(c["direction"], float)
    axis = axis / np.linalg.norm(axis)
    limit, seat = float(c["limit"]), float(c["stop_force_n"])
    near = SEAT_MM * ex.mm
    trace = []   # (distance left, force) along the press

    def left() -> float:
        return float(axis @ (target[:3, 3] - ex.robot.tcp2world()[:3, 3]))

    def stop() -> bool:
        f, d = ex.part_force(axis), left()
        trace.append((d, f))
        # what the press has felt for HELD_STEPS steps, not an impact's spike of
        # one step (the plug's hooks met at 47 N for 4 ms, then at 5 to 28)
        f = min(x for _, x in trace[-HELD_STEPS:])
        return f >= limit or (f >= max(seat, SEAT_SHARE * limit) and d <= near)

    end = target.copy()
    end[:3, 3] += axis * float(c.get("max_travel", 0.0) - np.linalg.norm(target[:3, 3] - ex.tcp[:3, 3]))
    if ex._follow(line(ex.tcp, end, PRESS_STEP_MM * ex.mm, 3.0), slow=PRESS_SLOW, watch=stop):
        if left() > near:
            raise PressFailure(f"the press reached {limit:g} N {left() / ex.mm:.2f} short of its end: "
                              f"the hooks did not give")
    else:
        raise PressFailure(f"no seat felt within {float(c['max_travel']) / ex.mm:g} of travel: the part went past "
                          f"its place")
    ex._ease(axis, max(seat, SEAT_SHARE * limit), target)   # a stiff arm keeps pressing with what it overshot
    way = [(d, f) for d, f in trace if d > near]           # before the seat
    if way:
        k = max(range(len(way)), key=lambda i: way[i][1])
        after = min((f for _, f in way[k:]), default=way[k][1])
        log.info("snap: the force peaked at %.1f N %.2f before the end and dropped to %.1f N as the hooks passed "
                 "their catches; seated at %.1f N", way[k][1], way[k][0] / ex.mm, after, trace[-1][1])
    return max((f for d, f in way), default=0.0)


def spiral(radius: float, pitch: float, spacing: float) -> np.ndarray:
    """Points (n, 2) of an Archimedean spiral out from the origin, ``pitch``
    between its turns and about ``spacing`` apart along it, to ``radius``."""
    out, theta = [], 0.0
    while True:
        r = pitch * theta / (2.0 * np.pi)
        if r > radius:
            return np.array(out).reshape(-1, 2)
        if r > 0:
            out.append((r * np.cos(theta), r * np.sin(theta)))
        # the step along the spiral, its radius's growth included, is about ``spacing``
        grow = pitch / (2.0 * np.pi)
        turn = spacing / np.hypot(r, grow)
        theta += spacing / np.hypot(r + 0.5 * grow * turn, grow)


def press_with_search(ex, c, target) -> float:
    """Run search-insert command ``c`` (program JSON) on executor ``ex`` to TCP
    pose ``target`` (4, 4): pressed slowly along ``direction``; where the
    force on the part reaches ``stop_force_n`` more than ``SEARCH_SHORT_MM``
    short of the end (its tip on the rim), it is lifted ``SEARCH_LIFT_MM``,
    moved across the press to the next point of a spiral (``search_pitch``
    apart, out to ``search_radius``) and pressed again, until a press passes
    the rim by ``SEARCH_SHORT_MM``: the hole. From there it is pressed on to
    the end, moved across as the hole was. Returns how far across (scene units).

    Raises
    ------
    PressFailure
        When no point of the spiral lets the part past the rim.
    """
    axis = np.asarray(c["direction"], float)
    axis = axis / np.linalg.norm(axis)
    stop, short = float(c["stop_force_n"]), SEARCH_SHORT_MM * ex.mm

    def pressed(goal) -> bool:
        return ex._follow(line(ex.tcp, goal, PRESS_STEP_MM * ex.mm, 3.0), slow=PRESS_SLOW,
                          watch=lambda: ex.part_force(axis) >= stop)

    if not pressed(target) or float(axis @ (target[:3, 3] - ex.robot.tcp2world()[:3, 3])) <= short:
        ex.tcp = target
        return 0.0
    rim = ex.robot.tcp2world()
    rim[:3, :3] = target[:3, :3]
    u, v = plane_basis_from_normal(axis)
    points = spiral(float(c["search_radius"]), float(c["search_pitch"]), 0.5 * float(c["search_pitch"]))
    log.info("search-insert: stopped %.2f short on the rim; a spiral of %d points out to %g",
             float(axis @ (target[:3, 3] - rim[:3, 3])) / ex.mm, len(points), float(c["search_radius"]) / ex.mm)
    for x, y in points:
        offset = x * u + y * v
        lifted = rim.copy()
        lifted[:3, 3] += offset - axis * SEARCH_LIFT_MM * ex.mm
        ex.tcp = ex.robot.tcp2world()
        ex.tcp[:3, :3] = target[:3, :3]
        ex._follow(line(ex.tcp, lifted, PRESS_STEP_MM * ex.mm, 3.0), slow=PRESS_SLOW)
        ex.tcp = lifted
        past = rim.copy()
        past[:3, 3] += offset + axis * short
        if pressed(past):
            continue
        end = target.copy()
        end[:3, 3] += offset
        ex.tcp = past
        if pressed(end) and float(axis @ (end[:3, 3] - ex.robot.tcp2world()[:3, 3])) > short:
            ex.tcp = ex.robot.tcp2world()
            raise PressFailure(f"the part went into the hole {np.linalg.norm(offset) / ex.mm:.2f} across and "
                              f"jammed {float(axis @ (end[:3, 3] - ex.tcp[:3, 3])) / ex.mm:.2f} short of its end")
        ex.tcp = end
        log.info("search-insert: the hole %.2f across the programmed position", np.linalg.norm(offset) / ex.mm)
        return float(np.linalg.norm(offset))
    ex.tcp = ex.robot.tcp2world()
    raise PressFailure(f"no hole within {float(c['search_radius']) / ex.mm:g} across the press: every point of "
                       f"the spiral stopped on the rim")


#: The pressed commands by primitive id: ``fn(executor, command, target)``.
PRESSES = {"mesh": press_to_mesh, "snap": press_past_catch, "search-insert": press_with_search}
