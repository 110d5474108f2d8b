"""How fast the executor drives the arm and the fingers: a motion speeds up and
slows down at constant acceleration whatever its waypoints' spacing, and the
fingers stop being waited for once they have stopped."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.simulation.motion_profile import RAMP_FLOOR, RAMP_FREE_S, RAMP_S, ramp_share

seconds = st.floats(0.0, 30.0, allow_nan=False)
shares = st.floats(0.05, 1.0, allow_nan=False)


def _duration(n: int, took: float, slow: float = 1.0, ramp_s: float = RAMP_S) -> float:
    """Seconds ``n`` equal waypoints of ``took`` full-speed seconds each take."""
    return sum(took / (slow * ramp_share(k * took + took / 2, (n - k - 0.5) * took, slow, ramp_s))
               for k in range(n))


@settings(max_examples=200, derandomize=True)
@given(seconds, seconds, shares)
def test_the_ramp_is_the_same_forwards_and_backwards_and_never_stops(a, b, slow):
    share = ramp_share(a, b, slow)
    assert share == ramp_share(b, a, slow)
    assert RAMP_FLOOR <= share <= 1.0


@settings(max_examples=200, derandomize=True)
@given(seconds, seconds, seconds, shares)
def test_the_ramp_speeds_up_with_the_way_gone_and_is_full_after_it(a, b, more, slow):
    assert ramp_share(a + more, b + more, slow) >= ramp_share(a, b, slow)
    # at constant acceleration a motion at a share of the speed reaches it in
    # that share of the ramp's time, over the square of the share of its way
    reach = slow * slow * RAMP_S / 2
    assert ramp_share(reach + a, reach + b, slow) == 1.0


@pytest.mark.parametrize("angle_deg, step_deg", [(170.0, 3.0), (85.0, 3.0), (170.0, 1.0), (340.0, 10.0)])
def test_a_long_turn_takes_its_angle_at_the_joint_speed_and_one_ramp(angle_deg, step_deg):
    """A screw's 170-degree turn of the wrist at 40 degrees a second, the part
    fixed to the hand: 4.25 s and the second of its ramps, however finely it is
    cut (a ramp of 12 waypoints, 36 degrees at each end, made it 7.8 s)."""
    speed = 40.0
    n = math.ceil(angle_deg / step_deg)
    took = angle_deg / n / speed
    full = angle_deg / speed
    assert full < _duration(n, took, ramp_s=RAMP_FREE_S) <= full + RAMP_FREE_S + took
    # carried by the fingers' friction it speeds up more gently
    assert _duration(n, took) > _duration(n, took, ramp_s=RAMP_FREE_S)


def test_a_short_move_is_slower_than_its_length_at_full_speed_but_not_by_much():
    """20 mm at 300 mm/s, 0.07 s at full speed: accelerating and braking at
    the ramp's rate it takes 2 sqrt(0.07 s x RAMP_S), under a second."""
    took = 0.01 / 0.3
    d = _duration(2, took)
    assert 2 * math.sqrt(2 * took * RAMP_S) * 0.5 <= d <= 2 * math.sqrt(2 * took * RAMP_S) * 1.5
