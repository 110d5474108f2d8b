"""A known model located in one depth image (``apo-kb locate``): the pose that
puts the model's surface where a camera saw it.

This is the observer's registration (:mod:`.registration`) on a single frame,
with nothing before it to start from: the model is tried from the 24 turns of
a cube and then from seeded random orientations, each refined by point-to-plane
ICP; every distinct pose that explains the points is kept, best first, with the
poses the model's own symmetry makes equivalent. A real sensor's image shows
more than the part: a box (a detector's) or a mask keeps the points to fit, and
a pose is also judged by the free space it would fill (model surface in front of
what the camera saw there).

The frame is the camera's (OpenCV axes, mm): the pose found is BOP's
``cam_R_m2c`` / ``cam_t_m2c``.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..geometry.poses import rotation_angle_deg
from .cameras import Camera
from .confirmation import ConfirmLimits, FreeSpace
from .registration import (Fit, SurfaceModel, assess_fit, cube_rotations, point_to_plane_icp, register,
                           symmetric_poses, symmetries)

__all__ = ["LocateOptions", "Location", "locate_model", "check_box", "default_inlier_mm", "model_spacing_mm"]


@dataclass(frozen=True)
class LocateOptions:
    """How a model is located.

    Attributes
    ----------
    inlier_mm : float or None
        A point is explained when it lies this close to the posed surface; None:
        :func:`default_inlier_mm` of the points' depth (a Kinect's noise grows
        with the square of the distance).
    random_rounds : int
        Rounds of 24 seeded random orientations tried after the cube's 24 when
        no start explained nine points in ten.
    seed : int
    min_points : int
        Fewer points with depth than this is input that cannot be used.
    min_inliers : float
        Below this share of the points explained, nothing was found (exit 4).
    free_margin_mm : float
        Model surface this far in front of what the camera saw there is in
        free space (counted in :attr:`Fit.conflicts`); real depth lies a few mm
        off the true surface.
    """

    inlier_mm: float | None = None
    random_rounds: int = 3
    seed: int = 0
    min_points: int = 50
    min_inliers: float = 0.2
    free_margin_mm: float = 8.0


@dataclass(frozen=True)
class Location:
    """Where a model was found in a depth image.

    Attributes
    ----------
    model2camera : (4, 4) float
        The best pose, camera frame, mm.
    fit : Fit
        Its fit (``fit.object2world`` is ``model2camera``).
    alternatives : tuple of Fit
        The other distinct poses that were refined, best first.
    symmetric : tuple of (4, 4) float
        Poses the model's symmetries make equal to the best (the best excluded).
    points : int
        Points with depth that were fitted.
    inlier_mm : float
    found : bool
        The best pose explains at least ``min_inliers`` of the points.
    min_inliers : float
    camera2world : (4, 4) float or None
        Where the camera file gives it (BOP's ``cam_R_w2c``, inverted).
    """

    model2camera: np.ndarray
    fit: Fit
    alternatives: tuple = field(default=())
    symmetric: tuple = field(default=())
    points: int = 0
    inlier_mm: float = 0.0
    found: bool = True
    min_inliers: float = 0.2
    camera2world: np.ndarray | None = None

    @property
    def model2world(self) -> np.ndarray | None:
        """The best pose in the world, where the camera's pose is known."""
        return None if self.camera2world is None else self.camera2world @ self.model2camera

    def to_dict(self) -> dict:
        """Plain JSON: the pose as BOP writes it, the fit, the alternatives."""
        def pose(t):
            return {"cam_R_m2c": [round(float(x), 8) for x in t[:3, :3].reshape(-1)],
                    "cam_t_m2c": [round(float(x), 4) for x in t[:3, 3]]}

        def fit(f):
            return {"inliers": round(f.inliers, 4), "rms_mm": round(f.rms, 4) if np.isfinite(f.rms) else None,
                    "free_space_conflicts": round(f.conflicts, 4), "score": round(f.score, 4)}

        best = self.model2camera
        return {"found": self.found, "points": self.points, "inlier_mm": round(self.inlier_mm, 3),
                **pose(best), "fit": fit(self.fit),
                "alternatives": [{**pose(a.object2world), "fit": fit(a), **_apart(best, a.object2world)}
                                 for a in self.alternatives],
                "symmetric": [{**pose(s), **_apart(best, s)} for s in self.symmetric],
                "model2world": None if self.camera2world is None else
                [[round(float(x), 6) for x in row] for row in self.model2world]}


def _apart(a, b) -> dict:
    return {"from_best_mm": round(float(np.linalg.norm(a[:3, 3] - b[:3, 3])), 3),
            "from_best_deg": round(rotation_angle_deg(a[:3, :3].T @ b[:3, :3]), 3)}


def default_inlier_mm(depth_mm) -> float:
    """The inlier distance for points at depths ``depth_mm`` (n,): 2.5 mm a metre
    (a structured-light sensor's noise and quantisation there), at least 1.5 mm."""
    return max(1.5, 2.5e-3 * float(np.median(depth_mm)))


def model_spacing_mm(diameter_mm: float) -> float:
    """Sample spacing of a model of this diameter: a hundredth of it, 0.5 to 5 mm."""
    return float(min(5.0, max(0.5, diameter_mm / 100.0)))


def check_box(box, size) -> tuple[int, int, int, int]:
    """``box`` (x, y, w, h) pixels checked against the image ``size`` (w, h):
    whole numbers, positive extent, inside the image."""
    try:
        x, y, w, h = (int(v) for v in box)
        if any(int(v) != float(v) for v in box):
            raise ValueError
    except (TypeError, ValueError):
        raise InputError(f"expected a box of four whole numbers x,y,w,h (pixels); found {box!r}") from None
    if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > size[0] or y + h > size[1]:
        raise InputError(f"expected a box inside the {size[0]}x{size[1]} image with a positive width and height; "
                         f"found x={x}, y={y}, w={w}, h={h}")
    return x, y, w, h


def _off_plane_centre(pts, tol: float, seed: int) -> np.ndarray:
    """The mean of the points (n, 3) off their dominant plane (the table a part
    stands on, found by RANSAC), where that plane holds a fifth to nine tenths
    of them; else the mean of all. A box round a part holds table too, and the
    starts belong at the part."""
    rng = np.random.default_rng(seed)
    sub = pts[rng.choice(len(pts), min(2000, len(pts)), replace=False)]
    best, support = None, 0
    for _ in range(200):
        a, b, c = sub[rng.choice(len(sub), 3, replace=False)]
        n = np.cross(b - a, c - a)
        length = float(np.linalg.norm(n))
        if length < 1e-9:
            continue
        n /= length
        count = int(np.count_nonzero(np.abs((sub - a) @ n) < tol))
        if count > support:
            best, support = (a, n), count
    if best is None or not 0.2 <= support / len(sub) <= 0.9:
        return pts.mean(axis=0)
    off = np.abs((pts - best[0]) @ best[1]) >= tol
    return pts[off].mean(axis=0)


#: The best fits of the registration slid across the view (:func:`_slid`).
SLID = 3


def _slid(model: SurfaceModel, fit: Fit, pts, nrm, inlier: float, free_space) -> Fit:
    """``fit`` moved across the view by a few mm each way and refined again,
    the best by score. Point-to-plane ICP cannot feel a slide along the faces
    it sees (a cube's top and one side leave the other side's direction free);
    the free space the slid model would fill, beyond the silhouette, can."""
    eyes = np.zeros_like(pts)
    view = fit.object2world[:3, 3] / max(float(np.linalg.norm(fit.object2world[:3, 3])), 1e-9)
    across = np.linalg.svd(np.eye(3) - np.outer(view, view))[0][:, :2]
    best = fit
    for angle in np.radians(np.arange(0.0, 360.0, 45.0)):
        pose = fit.object2world.copy()
        pose[:3, 3] += 0.1 * model.radius * (across @ [np.cos(angle), np.sin(angle)])
        pose = point_to_plane_icp(model, pose, pts, nrm, eyes, (3.0 * inlier, inlier), 5)
        f = assess_fit(model, pose, pts, nrm, eyes, inlier, free_space)
        if f.score > best.score + 0.005:
            best = f
    return best


def _starts(opts: LocateOptions) -> list[list[np.ndarray]]:
    from scipy.spatial.transform import Rotation
    rounds = [cube_rotations()]
    for k in range(opts.random_rounds):
        rounds.append(list(Rotation.random(24, random_state=opts.seed + k).as_matrix()))
    return rounds


def locate_model(depth_mm, K, model: SurfaceModel, box=None, mask=None,
                 opts: LocateOptions = LocateOptions()) -> Location:
    """Locate ``model`` in one depth image.

    Parameters
    ----------
    depth_mm : (h, w) float
        Depth in mm along the optical axis; 0 where the sensor saw nothing.
    K : (3, 3) float
        The camera's intrinsics (``cam_K``).
    model : SurfaceModel
        The model's surface, mm.
    box : (4,) int, optional
        x, y, width, height in pixels: only the points inside are fitted.
    mask : (h, w) bool, optional
        Only these pixels are fitted.
    opts : LocateOptions

    Returns
    -------
    Location
        ``found`` is false when no pose explains ``opts.min_inliers`` of the points.

    Raises
    ------
    InputError
        A depth image that is not 2-D and finite, a box outside it, a mask of
        another size, or fewer than ``opts.min_points`` points with depth.
    """
    depth = np.asarray(depth_mm, float)
    if depth.ndim != 2 or not np.isfinite(depth).all() or (depth < 0).any():
        raise InputError(f"expected a depth image of one channel, finite and not negative; found shape "
                         f"{depth.shape}")
    h, w = depth.shape
    keep = depth > 0
    if box is not None:
        x, y, bw, bh = check_box(box, (w, h))
        inside = np.zeros_like(keep)
        inside[y:y + bh, x:x + bw] = True
        keep &= inside
    if mask is not None:
        mask = np.asarray(mask, bool)
        if mask.shape != depth.shape:
            raise InputError(f"expected a mask of the depth image's {w}x{h} pixels; found "
                             f"{mask.shape[1] if mask.ndim > 1 else 0}x{mask.shape[0]}")
        keep &= mask
    n = int(keep.sum())
    if n < opts.min_points:
        raise InputError(f"expected at least {opts.min_points} pixels with depth to fit the model to; found {n}"
                         + (" in the box" if box is not None else "") + (" in the mask" if mask is not None else ""))
    cam = Camera("locate", np.asarray(K, float), np.eye(4), (w, h), 1.0)
    pts = cam.points_from_depth(depth, keep)
    nrm = cam.normals_from_depth(depth, keep)
    inlier = opts.inlier_mm if opts.inlier_mm is not None else default_inlier_mm(pts[:, 2])
    # a single cluttered frame has holes everywhere: no void test
    space = FreeSpace(model, [cam], [depth], [opts.free_margin_mm], ConfirmLimits(min_facing=0), void=False)
    # no position-only finish: it put the 40 mm block at 149 degrees of yaw in 1.5 mm of
    # noise 2.4 mm off, against 1.2 mm without it (why, not known)
    fits = register(model, pts, nrm, np.zeros_like(pts), _starts(opts), inlier=inlier, free_space=space, seed=opts.seed,
                    finish=False, rank_free_space=True, centre=_off_plane_centre(pts, max(3.0, 2.0 * inlier), opts.seed))
    sub = np.random.default_rng(opts.seed).choice(len(pts), min(1000, len(pts)), replace=False)
    slid = [_slid(model, f, pts[sub], nrm[sub], inlier, space) for f in fits[:SLID]]
    fits = sorted(slid, key=lambda f: (-round(f.score, 3), f.rms)) + fits[SLID:]
    best = fits[0]
    same = symmetric_poses(model, best.object2world, symmetries(model)[1:])
    return Location(best.object2world, best, tuple(fits[1:]), tuple(same), n, float(inlier),
                    best.inliers >= opts.min_inliers, opts.min_inliers)
