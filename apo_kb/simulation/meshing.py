"""The ``mesh`` command executed: a gear pressed into mesh, turned where its teeth stand on the other's.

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
from ..robot.waypoints import MESH_SEARCH_STEPS as SEARCH_STEPS, arc, line

__all__ = ["press_to_mesh", "MeshFailure", "PRESS_STEP_MM", "BACK_OFF_MM"]

log = logging.getLogger("apo_kb.simulation")

#: Waypoint spacing of the press, mm.
PRESS_STEP_MM = 0.25
#: The press's share of the arm's speed: slow, as a guarded move's last millimetres.
PRESS_SLOW = 0.1
#: How far the gear is drawn back before it is turned, mm.
BACK_OFF_MM = 2.0


class MeshFailure(Exception):
    """The teeth found no gap within half a tooth each way."""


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
    MeshFailure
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
    raise MeshFailure(f"the teeth found no gap within half a tooth ({SEARCH_STEPS * step_deg:.3g} deg) "
                      f"each way of the programmed turn")
