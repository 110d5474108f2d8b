"""URScript for Universal Robots from the program contract.

Poses become ``p[x, y, z, rx, ry, rz]`` in metres with an axis-angle rotation
vector; straight lines ``movel``; rotations about a centre and screws become
``movel`` through waypoints every few degrees of the arc or helix; guarded moves
a ``force_mode`` descent that stops on the contact force or the maximum travel,
one that keeps contacts (``keep``) ``apo_slide``, compliant along ``keep`` only;
a press into a gear mesh ``apo_mesh``, which turns the tool a little each way
where the teeth stand on each other, past a snap fit's catches ``apo_snap``,
and into a hole ``apo_search``, on a spiral across the press where its rim
stops the part (docs/programs.md, ``mesh``, ``snap`` and ``search-insert``); a
search-insert's or a grasp's ``on_failure`` a loop that runs its recovery and
tries again;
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
from ...geometry.vectors import plane_basis_from_normal
from ...tolerances import mm_per_unit
from ..waypoints import MESH_SEARCH_STEPS, arc, helix, pose_from_json
from .registry import exporter

__all__ = ["to_urscript", "GRIPPER_DRIVERS"]

#: Waypoints along arcs and helices, degrees apart.
ARC_STEP_DEG = 10.0
#: Tool speeds and accelerations of the generated moves (m/s, m/s^2).
SPEED, ACCEL, GUARD_SPEED = 0.1, 0.5, 0.01

#: The gripper's functions by driver (``--gripper-driver``): ``apo_grasp(force)``
#: closes with ``force`` newtons and returns whether it holds something (a
#: driver that cannot tell returns True), ``apo_release(opening)``
#: opens ``opening`` metres apart. ``log`` only says what to do, for a user to bind.
GRIPPER_DRIVERS = {
    "log": """\
# Bind these to your gripper's driver (apo-kb run --export urscript --gripper-driver ...):
def apo_grasp(force):
  textmsg("apo_grasp: close the gripper with force (N) ", force)
  return True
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
  return rq_is_object_detected()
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
  return True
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
# A guarded slide: as apo_guarded, and pressed with keep_force (N) along the z
# axis of keep_frame (onto the contacts it keeps) all the way, compliant along
# it only; it stops on the force against its direction of travel.
def apo_slide(direction, force, max_travel, keep_frame, keep_force):
  start = get_actual_tcp_pose()
  force_mode(keep_frame, [0, 0, 1, 0, 0, 0], [0, 0, keep_force, 0, 0, 0], 2, [0.02, 0.02, 0.005, 0.1, 0.1, 0.1])
  f = get_tcp_force()
  while norm(f[0] * direction[0] + f[1] * direction[1] + f[2] * direction[2]) < force:
    if pose_dist(start, get_actual_tcp_pose()) > max_travel:
      end_force_mode()
      popup("apo_slide: no contact within the maximum travel", error=True, blocking=True)
      halt
    end
    speedl([direction[0] * %(guard)s, direction[1] * %(guard)s, direction[2] * %(guard)s, 0, 0, 0], 0.5, 0.008)
    f = get_tcp_force()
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
# A press toward goal along the unit direction at low speed: True where it
# gets there, False where the contact force reaches force (N) first.
def apo_press_to(goal, direction, force):
  while norm(get_tcp_force()) < force:
    if pose_dist(get_actual_tcp_pose(), goal) < 0.0002:
      stopl(1.0)
      return True
    end
    speedl([direction[0] * %(guard)s, direction[1] * %(guard)s, direction[2] * %(guard)s, 0, 0, 0], 0.5, 0.008)
  end
  stopl(1.0)
  return False
end
def apo_shifted(t, d, by):
  return p[t[0] + d[0] * by, t[1] + d[1] * by, t[2] + d[2] * by, t[3], t[4], t[5]]
end
# A search-insert: pressed toward target; where the contact force stops it more
# than 1 mm short (on the rim of a hole a little off), lifted 0.5 mm, moved
# across on a spiral (pitch apart, out to radius, m; u and v the unit vectors
# across direction), pressed 1 mm past the rim at each point, and where a press
# gets there, on to target moved across as far. True where it got in.
def apo_search(target, direction, u, v, radius, pitch, force):
  if apo_press_to(target, direction, force):
    return True
  end
  rim = get_actual_tcp_pose()
  rim = p[rim[0], rim[1], rim[2], target[3], target[4], target[5]]
  if pose_dist(rim, target) <= 0.001:
    return True
  end
  grow = pitch / 6.283185
  theta = 0
  r = 0
  while r <= radius:
    turn = pitch / 2 / sqrt(r * r + grow * grow)
    theta = theta + pitch / 2 / sqrt((r + grow * turn / 2) * (r + grow * turn / 2) + grow * grow)
    r = grow * theta
    if r <= radius:
      off = p[r * cos(theta) * u[0] + r * sin(theta) * v[0], r * cos(theta) * u[1] + r * sin(theta) * v[1], r * cos(theta) * u[2] + r * sin(theta) * v[2], 0, 0, 0]
      at = p[rim[0] + off[0], rim[1] + off[1], rim[2] + off[2], rim[3], rim[4], rim[5]]
      movel(apo_shifted(at, direction, -0.0005), a=0.5, v=%(guard)s)
      if apo_press_to(apo_shifted(at, direction, 0.001), direction, force):
        goal = p[target[0] + off[0], target[1] + off[1], target[2] + off[2], target[3], target[4], target[5]]
        return apo_press_to(goal, direction, force)
      end
    end
  end
  return False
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
            if c.get("on_failure"):
                lines += _recovering(c, tcp, k, step, program)
            else:
                lines += _command_lines(c, tcp, k, program)
            tcp = pose_from_json(c["tcp"]) if c["tcp"] is not None else tcp
    lines += ["end", "apo_program()", ""]
    return "\n".join(lines)


def _search_call(c, k) -> str:
    """The call of ``apo_search`` for search-insert command ``c``: True where it got in."""
    d = np.asarray(c["direction"], float)
    u, v = plane_basis_from_normal(d / np.linalg.norm(d))

    def vec(x):
        return "[" + ", ".join(f"{a:.6f}" for a in x) + "]"

    return (f"apo_search({_pose(pose_from_json(c['tcp']), k)}, {vec(d)}, {vec(u)}, {vec(v)}, "
            f"{c['search_radius'] * k:.6f}, {c['search_pitch'] * k:.6f}, {c['stop_force_n']:g})")


def _recovering(c, tcp, k, step, program) -> list[str]:
    """A command with a recovery: tried, and where it fails its recovery's
    commands and it again, ``attempts`` times; then the program halts."""
    tried = {"search-insert": lambda: _search_call(c, k), "grasp": lambda: f"apo_grasp({c.get('force_n', 0):g})"}
    if c["command"] not in tried:
        raise UnknownNameError(f"{step['title']}: the URScript export runs the recovery of a "
                               f"{' or a '.join(tried)}; found one on {c['command']!r}")
    rec = c["on_failure"]
    lines = ["  tries = 0", f"  while not {tried[c['command']]()}:",
             f"    if tries >= {int(rec['attempts'])}:",
             f'      popup("{c["command"]} failed, its recovery tried", error=True, blocking=True)',
             "      halt", "    end"]
    here = tcp
    for r in rec["commands"]:
        lines += ["  " + x for x in _command_lines(r, here, k, program)]
        here = pose_from_json(r["tcp"]) if r["tcp"] is not None else here
    return lines + ["    tries = tries + 1", "  end"]


def _command_lines(c, tcp, k, program) -> list[str]:
    """The lines of one command, from the tool pose ``tcp`` before it."""
    lines = []
    end = None if c["tcp"] is None else pose_from_json(c["tcp"])
    op = c["command"]
    if op == "grasp":
        lines += [f"  if not apo_grasp({c.get('force_n', 0):g}):",
                  '    popup("apo_grasp: the gripper closed on nothing", error=True, blocking=True)', "    halt",
                  "  end"]
    elif op == "release":
        opening = c.get("opening", program["gripper"].get("stroke_mm", 0.0) / 1000.0 / k)
        lines.append(f"  apo_release({opening * k:.6f})")
    elif op == "hold":
        lines.append(f"  apo_hold(p[{', '.join(f'{x * k:.6f}' for x in c['at'])}, 0, 0, 0])")
    elif op == "move-to-contact" and c.get("keep") is not None:
        d = c["direction"]
        # the task frame's z along keep: the one compliant axis
        u, v = plane_basis_from_normal(np.asarray(c["keep"], float))
        frame = np.eye(4)
        frame[:3, :3] = np.column_stack([u, v, np.cross(u, v)])
        lines.append(f"  apo_slide([{d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}], {c['stop_force_n']:g}, "
                     f"{c['max_travel'] * k:.6f}, {_pose(frame, k)}, {c['keep_force_n']:g})")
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
    elif op == "search-insert" and end is not None:
        lines += [f"  if not {_search_call(c, k)}:",
                  '    popup("apo_search: no hole within the search", error=True, blocking=True)',
                  "    halt", "  end"]
    elif end is not None:
        lines.append(f"  movel({_pose(end, k)}, a={ACCEL}, v={SPEED})  # {op}")
    return lines
