"""How fast the executor drives the arm: a motion speeds up from rest and
slows to its end at constant acceleration, whatever its waypoints' spacing.

Kept apart from the executor (:mod:`apo_kb.simulation.execute`) so that the
profile is read and tested without pybullet.
"""

from __future__ import annotations

import math

__all__ = ["ramp_share", "RAMP_S", "RAMP_FREE_S", "RAMP_FLOOR"]

#: Seconds a motion takes to reach the joint speed from rest (and to stop from
#: it) at constant acceleration, and the slowest share of the speed a waypoint
#: is driven at: with a part held by the fingers' friction, which slips in them
#: when turned harder (the xArm's stick 0.42 mm off after its swing upright at
#: 1 s, and jammed at its hole; 0.28 mm at 2.5 s), and with the hand empty or
#: the part fixed to it (a screw's turn, the regrasps between).
RAMP_S = 2.5
RAMP_FREE_S = 1.0
RAMP_FLOOR = 0.1


def ramp_share(since_start: float, to_end: float, slow: float = 1.0, ramp_s: float = RAMP_S) -> float:
    """The share of ``slow`` (a share of the joint speed) a waypoint is driven
    at, ``since_start`` and ``to_end`` seconds of travel at the full joint speed
    from the motion's start and to its end: what constant acceleration from rest
    to ``slow`` in ``slow * ramp_s`` seconds reaches, and the same to stop. A
    slower motion reaches its speed sooner; a screw's 170-degree turn takes 5.0 s
    (``RAMP_FREE_S``), where a ramp of 12 waypoints took 36 degrees at each end
    and 7.8 s.
    """
    reach = slow * slow * ramp_s / 2.0      # the full-speed seconds the ramp covers
    share = math.sqrt(max(0.0, min(since_start, to_end)) / reach) if reach > 0 else 1.0
    return max(RAMP_FLOOR, min(1.0, share))
