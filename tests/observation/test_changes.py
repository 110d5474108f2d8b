"""Range differences of still frames."""

import numpy as np

from apo_kb.observation.changes import ChangeOptions, depth_change, still_depth


def test_still_depth_averages_valid_pixels_and_measures_its_noise():
    rng = np.random.default_rng(3)
    truth = np.full((50, 60), 700.0)
    frames = truth + rng.normal(0, 1.0, (5, 50, 60))
    frames[0, 10, 10] = 0.0   # missing in one frame
    mean, noise = still_depth(frames)
    assert abs(mean[10, 10] - 700) < 2.5
    assert noise == np.float64(noise) and 0.35 < noise < 0.55   # 1 mm over sqrt(5)
    assert np.abs(mean - truth).mean() < 0.5


def test_depth_change_finds_what_left_and_what_arrived():
    before = np.full((40, 40), 800.0)
    after = before.copy()
    before[5:12, 5:12] = 780.0    # a part stood here (nearer the camera)
    after[25:30, 20:32] = 790.0   # and now stands here
    after[0, 0] = 0.0             # a missing pixel is no change
    ch = depth_change(before, after, 0.3, ChangeOptions())
    assert ch.left.sum() == 49 and ch.left[5:12, 5:12].all()
    assert ch.arrived.sum() == 60 and ch.arrived[25:30, 20:32].all()
    small = before.copy()
    small[2, 30] = 790.0          # one pixel: noise, not a part
    assert depth_change(before, small, 0.3, ChangeOptions()).arrived.sum() == 0
