"""Temporal segmentation by brightness change."""

import numpy as np
import pytest

from apo_kb.observation.segmentation import changed_pixels, segments_from_changes


def test_steps_are_the_runs_of_change_between_still_frames():
    c = np.zeros(40, int)
    c[5:12] = 500
    c[8] = 0            # the hand pauses one frame: the same step
    c[20:31] = 900
    segs = segments_from_changes(c)
    assert [(s.first, s.last) for s in segs] == [(5, 11), (20, 30)]
    assert segs[0].still_before == (0, 1, 2, 3, 4)
    assert segs[0].still_after == (11, 12, 13, 14, 15)
    assert segs[1].still_before == (15, 16, 17, 18, 19)   # never frames of the step before


def test_motion_touching_the_ends_is_not_a_step_and_noise_is_still():
    c = np.full(30, 10)   # sensor noise: a few pixels a frame
    c[0] = 0
    c[:4] = 400
    c[26:] = 400
    assert segments_from_changes(c) == []


def test_changed_pixels_counts_only_changes_above_the_level():
    a = np.full((10, 10), 100, np.uint8)
    b = a.copy()
    b[:2] = 200
    b[5, 5] = 105
    assert changed_pixels(a, b, level=12) == 20


@pytest.mark.parametrize("sigma", [0.0, 1.0, 3.0, 5.0])
def test_grey_noise_is_measured_from_two_still_frames_despite_a_moving_patch(sigma):
    from apo_kb.observation.segmentation import grey_level_for, grey_noise

    rng = np.random.default_rng(11)
    scene = rng.integers(40, 215, (240, 320)).astype(float)
    a = np.clip(np.rint(scene + rng.normal(0, sigma, scene.shape)), 0, 255)
    b = np.clip(np.rint(scene + rng.normal(0, sigma, scene.shape)), 0, 255)
    b[:30, :60] = 250 - b[:30, :60]                   # a hand passing through 2% of the picture
    est = grey_noise(a.astype(np.uint8), b.astype(np.uint8))
    assert est == pytest.approx(sigma, abs=0.15 + 0.1 * sigma)
    level = grey_level_for(est, 12)
    assert level >= 12 and (sigma < 1.5 or level > 4 * sigma)
    # with the measured level, the noise alone moves almost no pixel; the hand still does
    still = np.clip(np.rint(scene + rng.normal(0, sigma, scene.shape)), 0, 255).astype(np.uint8)
    assert changed_pixels(a.astype(np.uint8), still, level) <= 5
    assert changed_pixels(a.astype(np.uint8), b.astype(np.uint8), level) > 1000
