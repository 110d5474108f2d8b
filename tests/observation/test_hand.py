"""The hand cut at the wrist: the forearm's points are left out, the hand's
superquadric sits on the hand, and the holding point at the fingers' end, in
any frame and with the points in any order."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.geometry.poses import matrix_from_rotvec
from apo_kb.observation.hand import cut_at_wrist, fit_superquadric, held_inside, holding_point
from normal_sets import random_rotation

HALF = np.array([22.0, 40.0, 45.0])  # the hand, in its tool frame: centre 60 behind the tool point
ARM_RADIUS, ARM_FROM, ARM_TO = 28.0, 95.0, 300.0


def hand_and_arm(rng, n=6000):
    """Surface points of a hand (an ellipsoid) and its forearm (a cylinder) in
    the tool frame (the forearm along +z here), and points of a held block."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    hand = d * HALF + [0, 0, 60.0]
    hand = hand[(hand[:, 0] ** 2 + hand[:, 1] ** 2 > ARM_RADIUS ** 2) | (hand[:, 2] < ARM_FROM)]
    a = rng.uniform(0, 2 * np.pi, n)
    arm = np.c_[ARM_RADIUS * np.cos(a), ARM_RADIUS * np.sin(a), rng.uniform(ARM_FROM, ARM_TO, n)]
    block = rng.uniform([-15, -15, -30], [15, 15, 0], size=(2000, 3))
    return hand, arm, block


@settings(max_examples=15)
@given(seed=st.integers(0, 2**16))
def test_the_forearm_is_cut_off_in_any_frame(seed):
    rng = np.random.default_rng(seed)
    hand, arm, block = hand_and_arm(rng)
    r, t = random_rotation(rng), rng.uniform(-500, 500, 3)
    pts = np.vstack([hand, arm])[rng.permutation(len(hand) + len(arm))]
    cut, toward_arm = cut_at_wrist(pts @ r.T + t, block @ r.T + t)
    local = (cut - t) @ r
    assert local[:, 2].max() < ARM_FROM + 15.0  # at most a slice of the forearm
    assert len(local) >= 0.9 * len(hand)
    np.testing.assert_allclose(toward_arm, r[:, 2], atol=0.05)
    sq = fit_superquadric(cut)
    assert np.linalg.norm((sq.centre - t) @ r - [0, 0, 60.0]) < 10.0
    grip = (holding_point(sq, toward_arm) - t) @ r
    assert np.linalg.norm(grip - [0, 0, 15.0]) < 10.0  # the hand's end at the block


def test_without_a_forearm_in_view_the_hand_is_kept_whole():
    rng = np.random.default_rng(0)
    hand, _, block = hand_and_arm(rng)
    cut, _ = cut_at_wrist(hand, block)
    assert len(cut) == len(hand)


def _box_surface(size, n=4000, seed=0):
    """Points (n, 3) on the surface of a box of ``size`` (3,) about the origin."""
    rng = np.random.default_rng(seed)
    p = rng.uniform(-0.5, 0.5, (n, 3)) * size
    face = rng.integers(0, 3, n)
    p[np.arange(n), face] = np.sign(rng.uniform(-1, 1, n)) * 0.5 * np.asarray(size)[face]
    return p


@settings(max_examples=20, derandomize=True)
@given(rotvec=st.tuples(*[st.floats(-3.0, 3.0)] * 3), shift=st.tuples(*[st.floats(-300.0, 300.0)] * 3))
def test_the_held_point_is_inside_the_part_on_the_hands_line_in_any_frame(rotvec, shift):
    """A hand ending on a 30 mm high base, reaching down: it holds the base
    10 mm in (the middle of the 20 mm its fingers reach past the top); a 16 mm
    bar across the line is held on its axis; a line down a hole, or a part
    70 mm beyond the hand, leaves the hand's end. The same in any pose."""
    r = matrix_from_rotvec(np.asarray(rotvec))
    t = np.asarray(shift)

    def world(p):
        return np.asarray(p, float) @ r.T + t

    down = r @ [0.0, 0.0, -1.0]
    base = world(_box_surface([60.0, 60.0, 30.0]))
    np.testing.assert_allclose(held_inside(world([2.0, -3.0, 15.0]), down, base), world([2.0, -3.0, 5.0]), atol=0.6)
    bar = world(_box_surface([180.0, 16.0, 16.0]))
    np.testing.assert_allclose(held_inside(world([10.0, 1.0, 9.0]), down, bar), world([10.0, 1.0, 0.0]), atol=0.6)
    plate = _box_surface([60.0, 60.0, 30.0])
    ring = world(plate[np.abs(plate[:, :2]).max(axis=1) > 10.0])   # a 20 mm square hole down its middle
    np.testing.assert_allclose(held_inside(world([0.0, 0.0, 15.0]), down, ring), world([0.0, 0.0, 15.0]))
    np.testing.assert_allclose(held_inside(world([0.0, 0.0, 85.0]), down, base), world([0.0, 0.0, 85.0]))
    # a hand's end 40 mm short (its fit kept some forearm) still held the base 10 mm in
    np.testing.assert_allclose(held_inside(world([0.0, 0.0, 55.0]), down, base), world([0.0, 0.0, 5.0]), atol=0.6)
