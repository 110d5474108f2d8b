"""The hand in a step's frames (000 section 4.5, grasp recognition): its region
in a frame while it still holds the placed object (that frame minus the still
frame after the step), cut at the wrist (the forearm is not the hand), a
superquadric fitted to what is left, and the point where the hand holds the
object, which orders the object's grasps.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.poses import matrix_from_rotvec

__all__ = ["Superquadric", "fit_superquadric", "hand_region", "cut_at_wrist", "holding_point", "held_inside",
           "HAND_LENGTH_MM", "TOUCH_MM", "FINGER_DEPTH_MM"]

#: From the fingers' end to the wrist (an adult's hand).
HAND_LENGTH_MM = 100.0
#: Hand points this near the placed part touch it.
TOUCH_MM = 25.0
#: How deep past where its line of reach enters a part a hand holds it, mm: the
#: point it holds lies between its fingertips, inside the part's outline. The
#: line meets the part where a surface sample lies within ``LINE_MM`` of it, and
#: only where it enters within ``ENTRY_MM`` of the hand's end (a hand's fit that
#: keeps some forearm ends up to 49 mm short of the part).
FINGER_DEPTH_MM = 20.0
LINE_MM = 4.0
ENTRY_MM = 60.0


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


def cut_at_wrist(points, part_points, hand_length_mm: float = HAND_LENGTH_MM, touch_mm: float = TOUCH_MM):
    """The hand of a moving region that holds a part: the points (n, 3) up to
    ``hand_length_mm`` from the region's end at the part, measured along the
    direction the region leaves it (the forearm's), and that direction.

    Parameters
    ----------
    points : (n, 3) float
        The moving region's points, the forearm's among them.
    part_points : (m, 3) float
        Points of the placed part (its posed model's surface).

    Returns
    -------
    hand : (k, 3) float
        The points from the part up to the wrist.
    toward_arm : (3,) float or None
        The unit direction from the hand to its forearm; None for an empty region.
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, float).reshape(-1, 3)
    if len(pts) == 0 or len(part_points) == 0:
        return pts, None
    gap, _ = cKDTree(np.asarray(part_points, float)).query(pts)
    near = gap <= touch_mm
    if not near.any():
        near = gap <= np.quantile(gap, 0.1)
    start = pts[near].mean(axis=0)
    far = np.linalg.norm(pts - start, axis=1) > 0.5 * hand_length_mm
    if not far.any():
        return pts, None
    d = pts[far].mean(axis=0) - start
    d /= max(float(np.linalg.norm(d)), 1e-9)
    along = (pts - start) @ d
    tip = float(np.quantile(along, 0.02))  # the region's end at the part: the fingers
    wrist = _wrist(pts, along, d, tip + hand_length_mm)
    return pts[along <= (tip + hand_length_mm if wrist is None else wrist)], d


def _wrist(pts, along, d, beyond):
    """Where the forearm begins, along ``d``: the forearm is the cylinder about
    ``d`` that the region's points beyond ``beyond`` lie on (a circle fitted
    across it); walking back toward the hand, the first slice whose points
    leave that cylinder is the wrist. None when too little of it is seen."""
    far = along > beyond
    if far.sum() < 50:
        return None
    e1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    uv = np.column_stack([pts @ e1, pts @ e2])
    # Kasa's circle fit: x^2 + y^2 = 2 a x + 2 b y + c
    q = uv[far]
    sol, *_ = np.linalg.lstsq(np.column_stack([2 * q, np.ones(len(q))]), (q ** 2).sum(axis=1), rcond=None)
    centre, radius = sol[:2], float(np.sqrt(max(sol[2] + sol[0] ** 2 + sol[1] ** 2, 0.0)))
    rho = np.linalg.norm(uv - centre, axis=1)
    on_arm = np.abs(rho - radius) <= max(4.0, 0.15 * radius)
    step, edge = 5.0, beyond
    while True:
        s = (along >= edge - step) & (along < edge)
        if s.sum() < 10 or on_arm[s].mean() < 0.9:
            return edge
        edge -= step


def holding_point(sq: Superquadric, toward_arm) -> np.ndarray:
    """Where a hand superquadric holds the part: from its centre away from the
    forearm, as far as its surface reaches that way (the fingers' end)."""
    c = np.asarray(sq.centre, float)
    if toward_arm is None:
        return c
    eta, omega = np.meshgrid(np.linspace(-np.pi / 2, np.pi / 2, 25), np.linspace(-np.pi, np.pi, 49))

    def f(angle, e):
        return np.sign(np.cos(angle)) * np.abs(np.cos(angle)) ** e, np.sign(np.sin(angle)) * np.abs(np.sin(angle)) ** e

    ce, se = f(eta, sq.shape[0])
    cw, sw = f(omega, sq.shape[1])
    local = np.stack([sq.size[0] * ce * cw, sq.size[1] * ce * sw, sq.size[2] * se], axis=-1).reshape(-1, 3)
    d = np.asarray(toward_arm, float)
    reach = float(-(local @ np.asarray(sq.rotation).T @ d).min())
    return c - reach * d


def held_inside(end, inward, surface) -> np.ndarray:
    """Where a hand held a part: from its end ``end`` (3,) along its reach
    ``inward`` (3,) unit (away from the forearm), the middle of the part's
    chord on that line from where it enters to ``FINGER_DEPTH_MM`` beyond (or
    where it leaves, if sooner). ``surface`` (n, 3) are the posed part's
    surface samples; ``end`` itself where the line misses the part (a hole
    along it) or enters it farther than ``ENTRY_MM`` from the end.

    The hand's end is its outline's, short of the point it holds: the
    castle's top grasp, 15 mm into its base, is that chord's middle.
    """
    end, inward = np.asarray(end, float), np.asarray(inward, float)
    rel = np.asarray(surface, float) - end
    t = rel @ inward
    near = np.linalg.norm(rel - np.outer(t, inward), axis=1) < LINE_MM
    if not near.any() or abs(float(t[near].min())) > ENTRY_MM:
        return end
    enter = float(t[near].min())
    leave = min(float(t[near].max()), enter + FINGER_DEPTH_MM)
    return end + 0.5 * (enter + leave) * inward
