"""The hand in a step's frames (000 section 4.5, grasp recognition): its region
in a frame while it still holds the placed object (that frame minus the still
frame after the step), a superquadric fitted to the region's points, and the
hand's position, which orders the object's grasps.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.poses import matrix_from_rotvec

__all__ = ["Superquadric", "fit_superquadric", "hand_region"]


@dataclass(frozen=True)
class Superquadric:
    """A superquadric ``((x/a1)^(2/e2) + (y/a2)^(2/e2))^(e2/e1) + (z/a3)^(2/e1) = 1``
    in its own frame.

    Attributes
    ----------
    centre : (3,) float
        World frame.
    rotation : (3, 3) float
        Its frame in the world.
    size : (3,) float
        Half-axes a1, a2, a3.
    shape : (2,) float
        Exponents e1, e2.
    rms : float
        Root mean square of the fit's residuals.
    points : int
        How many points it was fitted to.
    """

    centre: np.ndarray
    rotation: np.ndarray
    size: np.ndarray
    shape: np.ndarray
    rms: float
    points: int

    def to_dict(self) -> dict:
        from ..geometry.vectors import json_rounded
        return {"centre": json_rounded(self.centre), "size": json_rounded(self.size),
                "shape": json_rounded(self.shape), "rms": json_rounded(self.rms), "points": self.points}


def _inside_outside(x, pts):
    c, rv, a, e = x[:3], x[3:6], x[6:9], x[9:11]
    local = (pts - c) @ matrix_from_rotvec(rv)
    ax, ay, az = (np.abs(local) / a).T + 1e-12
    f = (ax ** (2 / e[1]) + ay ** (2 / e[1])) ** (e[1] / e[0]) + az ** (2 / e[0])
    return f, a


def fit_superquadric(points, max_points: int = 1500, seed: int = 0) -> Superquadric | None:
    """Fit a superquadric to points (n, 3) on one side of a body (Solina's
    ``sqrt(a1 a2 a3) (F^e1 - 1)`` residual, scipy.optimize.least_squares);
    None for fewer than 30 points."""
    from scipy.optimize import least_squares
    pts = np.asarray(points, float)
    if len(pts) < 30:
        return None
    if len(pts) > max_points:
        pts = pts[np.random.default_rng(seed).choice(len(pts), max_points, replace=False)]
    c0 = pts.mean(axis=0)
    w, v = np.linalg.eigh(np.cov((pts - c0).T))
    if np.linalg.det(v) < 0:
        v[:, 0] = -v[:, 0]
    from scipy.spatial.transform import Rotation
    rv0 = Rotation.from_matrix(v).as_rotvec()
    a0 = np.clip(2.0 * np.sqrt(np.maximum(w, 1e-6)), 5.0, 300.0)
    x0 = np.concatenate([c0, rv0, a0, [1.0, 1.0]])
    lo = np.concatenate([c0 - 300, [-2 * np.pi] * 3, [2.0] * 3, [0.2, 0.2]])
    hi = np.concatenate([c0 + 300, [2 * np.pi] * 3, [400.0] * 3, [1.9, 1.9]])

    def residual(x):
        f, a = _inside_outside(x, pts)
        return np.sqrt(np.prod(a)) * (f ** x[9] - 1.0)

    res = least_squares(residual, np.clip(x0, lo, hi), bounds=(lo, hi), max_nfev=300)
    x = res.x
    return Superquadric(x[:3], matrix_from_rotvec(x[3:6]), x[6:9], x[9:11],
                        float(np.sqrt(np.mean(res.fun ** 2))) / float(np.sqrt(np.prod(x[6:9]))), len(pts))


def hand_region(during, after, level_mm: float, min_pixels: int = 40) -> np.ndarray:
    """Pixels (h, w) bool where something is in front of the still after-image:
    the hand (and its arm) in a frame during the step."""
    from scipy import ndimage
    m = (during > 0) & (after > 0) & (during < after - level_mm)
    m |= (during > 0) & (after == 0)
    m = ndimage.binary_opening(m, structure=np.ones((3, 3)))
    lab, n = ndimage.label(m)
    if not n:
        return m
    sizes = ndimage.sum(m, lab, index=np.arange(1, n + 1))
    return np.isin(lab, 1 + np.flatnonzero(sizes >= min_pixels))
