"""Temporal segmentation by brightness change (001 section 5.1): a step is a
run of frames in which the image changes; the frames around it are still.

A pixel changes between consecutive frames when its grey level moves by more
than ``level``: a floor, or five standard deviations of the camera's own noise
measured on its first frames (a cheap camera's grey noise of 3 levels passes a
fixed 12 in hundreds of pixels a frame); a frame pair is moving when more than
``min_pixels`` pixels of any camera change. Short still gaps inside a
motion (the hand slowing to grasp) are bridged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "changed_pixels", "grey_noise", "grey_level_for", "segments_from_changes"]


@dataclass(frozen=True)
class Segment:
    """One step's frames.

    Attributes
    ----------
    first, last : int
        The first and last frame that differ from the frame before them.
    still_before, still_after : tuple of int
        Still frames before ``first`` and from ``last`` on (at most a few each),
        for the range images of the states before and after.
    """

    first: int
    last: int
    still_before: tuple
    still_after: tuple

    def to_dict(self) -> dict:
        return {"first_frame": self.first, "last_frame": self.last,
                "still_before": list(self.still_before), "still_after": list(self.still_after)}


def changed_pixels(a: np.ndarray, b: np.ndarray, level: int = 12) -> int:
    """How many pixels' grey levels differ by more than ``level`` between two images (h, w)."""
    return int(np.count_nonzero(np.abs(a.astype(np.int16) - b.astype(np.int16)) > level))


#: A grey change counts when it exceeds this many standard deviations of the
#: difference of two still frames: noise alone then passes in about one pixel
#: of two million.
NOISE_SIGMAS = 5.0


def grey_noise(a: np.ndarray, b: np.ndarray) -> float:
    """The standard deviation of one frame's grey noise, from two frames (h, w)
    of a still scene: the standard deviation of their difference, clipped at
    three of itself until it settles (the pixels that did move fall out), made
    that of an unclipped normal (/ 0.9866) and of one frame (/ sqrt 2). Grey
    levels are whole numbers: a median absolute deviation moves in steps of a
    third of the noise, this does not."""
    # pixels at black or white in either frame are clipped: their noise is cut
    inside = (a > 0) & (a < 255) & (b > 0) & (b < 255)
    d = a[inside].astype(np.float64) - b[inside].astype(np.float64)
    if d.size < 2:
        return 0.0
    keep = np.ones(d.size, bool)
    for _ in range(10):
        mean, std = d[keep].mean(), d[keep].std()
        now = np.abs(d - mean) <= 3.0 * std + 0.5
        if (now == keep).all():
            break
        keep = now
    return float(d[keep].std() / 0.9866 / np.sqrt(2.0))


def grey_level_for(noise: float, floor: int) -> int:
    """The grey-level threshold of a camera whose frames carry ``noise``
    (standard deviation, grey levels): :data:`NOISE_SIGMAS` deviations of a
    two-frame difference, never under ``floor``."""
    return max(int(floor), int(np.ceil(NOISE_SIGMAS * np.sqrt(2.0) * noise)))


def segments_from_changes(changes, min_pixels: int = 30, bridge: int = 2, keep_still: int = 5) -> list[Segment]:
    """The steps of a recording from the changed-pixel counts of its frames.

    Parameters
    ----------
    changes : (n,) int
        ``changes[k]``: pixels changed from frame k - 1 to frame k (``changes[0]`` is 0).
    min_pixels : int
        A frame moves when more pixels than this change.
    bridge : int
        Still runs of at most this many frames inside a motion belong to it.
    keep_still : int
        Most still frames reported on each side.

    Returns
    -------
    list of Segment
        In time order; a motion that touches the first or last frame is not a
        step (its state before or after was not seen) and is left out.
    """
    c = np.asarray(changes)
    moving = c > min_pixels
    runs, k, n = [], 0, len(c)
    while k < n:
        if not moving[k]:
            k += 1
            continue
        start = k
        end = k
        while k < n:
            if moving[k]:
                end = k
                k += 1
            elif k - end <= bridge:
                k += 1
            else:
                break
        runs.append((start, end))
    out = []
    for i, (s, e) in enumerate(runs):
        lo = runs[i - 1][1] if i else 0
        hi = runs[i + 1][0] - 1 if i + 1 < len(runs) else n - 1
        before = tuple(range(max(lo, s - keep_still), s))
        after = tuple(range(e, min(hi, e + keep_still - 1) + 1))
        if s == 0 or not before or e >= n - 1 or len(after) < 2:
            continue
        out.append(Segment(s, e, before, after))
    return out
