"""URScript for Universal Robots from the program contract.

Poses become ``p[x, y, z, rx, ry, rz]`` in metres with an axis-angle rotation
vector; straight lines ``movel``; rotations about a centre and screws become
``movel`` through waypoints every few degrees of the arc or helix; guarded moves
a ``force_mode`` descent that stops on the contact force or the maximum travel;
a press into a gear mesh ``apo_mesh``, which turns the tool a little each way
where the teeth stand on each other, and past a snap fit's catches
``apo_snap`` (docs/programs.md, ``mesh`` and ``snap``);
the gripper's ``apo_grasp`` and ``apo_release`` call its driver (a Robotiq 2F's
URCap functions, a tool digital output, or a message for the user to bind:
:data:`GRIPPER_DRIVERS`), the second hand's ``apo_hold`` is the user's to bind;
all are defined at the top of the script.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import UnknownNameError
from ...geometry.poses import rotvec_from_matrix
from ...tolerances import mm_per_unit
from ..waypoints import MESH_SEARCH_STEPS, arc, helix, pose_from_json
from .registry import exporter

__all__ = ["to_urscript", "GRIPPER_DRIVERS"]

#: Waypoints along arcs and helices, degrees apart.
ARC_STEP_DEG = 10.0
#: Tool speeds and accelerations of the generated moves (m/s, m/s^2).
SPEED, ACCEL, GUARD_SPEED = 0.1, 0.5, 0.01

#: The gripper's functions by driver (``--gripper-driver``): ``apo_grasp(force)``
#: closes with ``force`` newtons and halts if nothing is held, ``apo_release(opening)``
#: opens ``opening`` metres apart. ``log`` only says what to do, for a user to bind.
GRIPPER_DRIVERS = {
    "log": """\
# Bind these to your gripper's driver (apo-kb run --export urscript --gripper-driver ...):
def apo_grasp(force):
  textmsg("apo_grasp: close the gripper with force (N) ", force)
end
def apo_release(opening):
  textmsg("apo_release: open the gripper to (m) ", opening)
end
""",
    # Robotiq 2F-85/140 through its URCap's script functions (installed with the URCap):
    # force and opening on its 0-255 scale and in mm.
    "robotiq-2f": """\
# The gripper: a Robotiq 2F through its URCap's functions (install the URCap).
def apo_grasp(force):
  rq_set_speed_norm(50)
  rq_set_force_norm(floor(100 * (force - 20) / (235 - 20)))
  rq_close_and_wait()
  if not rq_is_object_detected():
    popup("apo_grasp: the gripper closed on nothing", error=True, blocking=True)
    halt
  end
end
def apo_release(opening):
  rq_move_and_wait_mm(opening * 1000)
end
""",
    # A pneumatic or electric gripper on a tool digital output (0: open, 1: closed).
    "digital-io": """\
# The gripper: on tool digital output 0 (True closes it); its force is the supply's.
def apo_grasp(force):
  set_tool_digital_out(0, True)
  sleep(0.5)
end
def apo_release(opening):
  set_tool_digital_out(0, False)
  sleep(0.5)
end
""",
}

_PRELUDE = """\
# apo-kb program, exported to URScript. Lengths in metres, rotations as axis-angle vectors.
%(gripper)s# Bind this to your fixture's driver (a second hand holding the part):
def apo_hold(at):
  textmsg("apo_hold: hold the part at ", at)
end
# A guarded move: along the unit direction at low speed until the contact force
# reaches force (N), failing after max_travel (m).
def apo_guarded(direction, force, max_travel):
  start = get_actual_tcp_pose()
  force_mode(tool_pose(), [1, 1, 1, 0, 0, 0], [0, 0, 0, 0, 0, 0], 2, [0.02, 0.02, 0.02, 0.1, 0.1, 0.1])
  while norm(get_tcp_force()) < force:
    if pose_dist(start, get_actual_tcp_pose()) > max_travel:
      end_force_mode()
      popup("apo_guarded: no contact within the maximum travel", error=True, blocking=True)
      halt
    end
    speedl([direction[0] * %(guard)s, direction[1] * %(guard)s, direction[2] * %(guard)s, 0, 0, 0], 0.5, 0.008)
  end
  stopl(1.0)
  end_force_mode()
end
# Pressed into a gear mesh: along the unit direction at low speed to target;
# where the contact force reaches force (N) short of it (the teeth stand on the
# other gear's), draw back 2 mm, turn the tool about the line through about
# (m) along direction by step (rad) more, alternately each way, up to tries
# steps each way, and press again.
# A press past a snap fit's catches: along the unit direction at low speed
# toward target, the force rising to at most limit (N) on the hooks' lead-ins;
# it ends where the part meets its seat (seat N) within 1 mm of target.
def apo_snap(target, direction, limit, seat, max_travel):
  start = get_actual_tcp_pose()
  while True:
    f = norm(get_tcp_force())
    left = pose_dist(get_actual_tcp_pose(), target)
    if f >= seat and f >= limit / 2 and left <= 0.001:
      stopl(1.0)
      return True
    end
    if f >= limit or pose_dist(start, get_actual_tcp_pose()) > max_travel:
      stopl(1.0)
      popup("apo_snap: the hooks did not give, or no seat within the travel", error=True, blocking=True)
      halt
    end
    speedl([direction[0] * %(guard)s, direction[1] * %(guard)s, direction[2] * %(guard)s, 0, 0, 0], 0.5, 0.008)
  end
end
def apo_turned(t, about, direction, angle):
  r = p[0, 0, 0, direction[0] * angle, direction[1] * angle, direction[2] * angle]
  to = p[about[0], about[1], about[2], 0, 0, 0]
  back = p[-about[0], -about[1], -about[2], 0, 0, 0]
  return pose_trans(pose_trans(pose_trans(to, r), back), t)
end
def apo_mesh(target, direction, about, step, tries, force):
  n = 0
  turned = 0
  while n <= 2 * tries:
    j = floor((n + 1) / 2)
    want = j * step
    if n - 2 * floor(n / 2) == 0:
      want = -j * step
    end
    if want != turned:
      here = get_actual_tcp_pose()
      drawn = p[here[0] - direction[0] * 0.002, here[1] - direction[1] * 0.002, here[2] - direction[2] * 0.002, here[3], here[4], here[5]]
      movel(drawn, a=0.5, v=%(guard)s)
      movel(apo_turned(drawn, about, direction, want - turned), a=0.5, v=%(guard)s)
      turned = want
    end
    goal = apo_turned(target, about, direction, turned)
    while norm(get_tcp_force()) < force:
      if pose_dist(get_actual_tcp_pose(), goal) < 0.0002:
        stopl(1.0)
        movel(goal, a=0.5, v=%(guard)s)
        return turned
      end
      speedl([direction[0] * %(guard)s, direction[1] * %(guard)s, direction[2] * %(guard)s, 0, 0, 0], 0.5, 0.008)
    end
    stopl(1.0)
    n = n + 1
  end
  popup("apo_mesh: the teeth found no gap within half a tooth", error=True, blocking=True)
  halt
end
"""


def _pose(t, k) -> str:
    v = rotvec_from_matrix(t[:3, :3])
    x = t[:3, 3] * k
    return "p[" + ", ".join(f"{c:.6f}" for c in (*x, *v)) + "]"


@exporter("urscript", ".urscript", "URScript for Universal Robots (movel, force_mode, the gripper's calls)",
          options=("gripper_driver",))
def to_urscript(program: dict, gripper_driver: str = "log") -> str:
    """The program as a URScript program, the gripper called through
    ``gripper_driver`` (a key of :data:`GRIPPER_DRIVERS`)."""
    try:
        driver = GRIPPER_DRIVERS[gripper_driver]
    except KeyError:
        raise UnknownNameError(f"unknown gripper driver {gripper_driver!r}; known: "
                               f"{', '.join(sorted(GRIPPER_DRIVERS))}") from None
    k = mm_per_unit(program["units"]["length"]) / 1000.0
    lines = [_PRELUDE % {"guard": GUARD_SPEED, "gripper": driver}, "def apo_program():"]
    tcp = None
    for step in program["steps"]:
        lines.append(f"  # {step['title']}: {step['manipulated']}")
        for c in step["commands"]:
            end = None if c["tcp"] is None else pose_from_json(c["tcp"])
            op = c["command"]
            if op == "grasp":
                lines.append(f"  apo_grasp({c.get('force_n', 0):g})")
            elif op == "release":
                opening = c.get("opening", program["gripper"].get("stroke_mm", 0.0) / 1000.0 / k)
                lines.append(f"  apo_release({opening * k:.6f})")
            elif op == "hold":
                lines.append(f"  apo_hold(p[{', '.join(f'{x * k:.6f}' for x in c['at'])}, 0, 0, 0])")
            elif op == "move-to-contact":
                d = c["direction"]
                lines.append(f"  apo_guarded([{d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}], {c['stop_force_n']:g}, "
                             f"{c['max_travel'] * k:.6f})")
            elif op == "rotate" and tcp is not None:
                for t in arc(tcp, np.asarray(c["centre"], float), end, ARC_STEP_DEG):
                    lines.append(f"  movel({_pose(t, k)}, a={ACCEL}, v={SPEED})")
            elif op == "mesh" and end is not None:
                d, a = c["direction"], [x * k for x in c["about"]]
                steps = MESH_SEARCH_STEPS
                lines.append(f"  apo_mesh({_pose(end, k)}, [{d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}], "
                             f"[{a[0]:.6f}, {a[1]:.6f}, {a[2]:.6f}], {2 * math.pi * c['turns'] / (2 * steps):.6f}, "
                             f"{steps}, {c['stop_force_n']:g})")
            elif op == "snap" and end is not None:
                d = c["direction"]
                lines.append(f"  apo_snap({_pose(end, k)}, [{d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}], {c['limit']:g}, "
                             f"{c['stop_force_n']:g}, {c['max_travel'] * k:.6f})")
            elif op == "screw" and tcp is not None:
                lines.append(f"  # screw {c['angle_deg']:g} deg, pitch {c['pitch']:g}, torque limit {c['torque_nm']:g} N m")
                for t in helix(tcp, c, ARC_STEP_DEG):
                    lines.append(f"  movel({_pose(t, k)}, a={ACCEL}, v={GUARD_SPEED})")
            elif end is not None:
                lines.append(f"  movel({_pose(end, k)}, a={ACCEL}, v={SPEED})  # {op}")
            tcp = end if end is not None else tcp
    lines += ["end", "apo_program()", ""]
    return "\n".join(lines)
