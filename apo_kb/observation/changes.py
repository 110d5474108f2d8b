"""What changed between the range images before and after a step (001 section
5.2): the regions that moved, which object left them, and the points of the
object where it arrived.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ChangeOptions", "Change", "depth_change", "still_depth", "object_points"]


@dataclass(frozen=True)
class ChangeOptions:
    """Thresholds of the range-image difference, mm.

    Attributes
    ----------
    level_mm : float
        A pixel changed when its depth moved by more than this (and by more than
        four times the noise the still frames show).
    min_pixels : int
        Smaller changed regions are noise.
    explained_mm : float
        A point within this of a known object's surface belongs to it.
    """

    level_mm: float = 3.0
    min_pixels: int = 6
    explained_mm: float = 2.0


def still_depth(frames) -> tuple[np.ndarray, float]:
    """The mean of still depth images (k, h, w) mm over their valid pixels (0 is
    missing), and its noise: the median over pixels of the standard deviation
    of the mean, mm (a frame's noise over the square root of the frames)."""
    a = np.asarray(frames, float)
    valid = a > 0
    count = valid.sum(axis=0)
    mean = np.where(count > 0, a.sum(axis=0) / np.maximum(count, 1), 0.0)
    if len(a) < 2:
        return mean, 0.0
    both = count >= 2
    dev = np.where(valid, a - mean, 0.0)
    var = (dev ** 2).sum(axis=0)[both] / (count[both] - 1) / count[both]
    return mean, float(np.sqrt(np.median(var))) if var.size else 0.0


@dataclass(frozen=True)
class Change:
    """One camera's difference.

    Attributes
    ----------
    left : (h, w) bool
        Pixels whose surface moved away (the depth grew): something left.
    arrived : (h, w) bool
        Pixels whose surface came nearer: something arrived.
    """

    left: np.ndarray
    arrived: np.ndarray


def depth_change(before, after, noise_mm: float, opts: ChangeOptions) -> Change:
    """The changed regions between two still depth images (h, w) mm."""
    from scipy import ndimage
    valid = (before > 0) & (after > 0)
    level = max(opts.level_mm, 6.0 * noise_mm)   # noise_mm: of each mean; their difference has sqrt 2 of it
    d = np.where(valid, after - before, 0.0)
    out = []
    for m in (d > level, d < -level):
        # no opening: a nut's ring on a stud is two pixels wide; the level is
        # five standard deviations of the difference, so noise alone seldom passes
        lab, n = ndimage.label(m)
        if n:
            sizes = ndimage.sum(m, lab, index=np.arange(1, n + 1))
            m = np.isin(lab, 1 + np.flatnonzero(sizes >= opts.min_pixels))
        out.append(m)
    return Change(out[0], out[1])


def object_points(after_points, after_normals, arrived_points, others_tree, radius: float, noise_mm: float,
                  opts: ChangeOptions) -> tuple[np.ndarray, np.ndarray]:
    """The after-image points (n, 3) and their normals (n, 3) that belong to the
    arrived object: within ``radius`` of the arrived points' centre and not on a
    known object's surface (``others_tree``, a cKDTree of surface samples, or None)."""
    if len(arrived_points) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    centre = np.median(arrived_points, axis=0)
    near = np.linalg.norm(after_points - centre, axis=1) < radius
    pts, nrm = after_points[near], after_normals[near]
    if others_tree is not None and len(pts):
        d, _ = others_tree.query(pts, distance_upper_bound=opts.explained_mm + 2.0 * noise_mm)
        pts, nrm = pts[~np.isfinite(d)], nrm[~np.isfinite(d)]
    return pts, nrm
