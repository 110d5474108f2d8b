"""Whether a posed model agrees with what every camera saw (issue 29, item 3).

A pose explains the points it was fitted to; that alone does not make it
true. A stick seen from one low camera explains its visible side as well
28 mm higher, where its top would stand in front of the empty background
beyond it. Three tests a pose must pass in every camera that sees it:

* **hidden**: the share of the posed model's camera-facing surface that
  lies clearly in front of everything the camera saw about its pixel (it
  would hide the table or a part the camera saw behind it);
* **void**: the share that falls where the camera saw nothing over a patch
  of pixels (no return: empty space beyond the table, not one missing pixel
  at an edge);
* **unexplained**: the share of the points that arrived in the step (all
  cameras) that neither the posed part nor any other object explains.

"Clearly" is the camera's own measured noise: a sample hides what it is
in front of by more than ``4 mm + 3 sigma``. A camera that sees too few of
the part's samples is left out, with its reason.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import json_rounded
from .cameras import facing_pixels
from .registration import assess_fit, finish_fit, loose_direction, point_to_plane_icp

__all__ = ["ConfirmLimits", "CameraCheck", "Confirmation", "FreeSpace", "confirm", "agreeing_fit", "hide_margin_mm",
           "unexplained_share", "free_uncertainty", "doubt_of_freedom"]


@dataclass(frozen=True)
class ConfirmLimits:
    """What a pose may contradict and still count as confirmed.

    Attributes
    ----------
    hidden, void, unexplained : float
        Largest shares (see the module) a confirmed pose has in any camera.
    min_facing : int
        A camera that sees fewer of the part's samples than this is left out.
    void_patch : int
        A pixel is void when every pixel within this many of it has no depth.
    free_turn_deg, free_shift_mm : float
        The most a twist the contacts leave free may stay uncertain (three
        standard deviations of the fit, :func:`free_uncertainty`): past it the
        program may turn or shift the part by more than the truth allows.
    """

    hidden: float = 0.05
    void: float = 0.05
    unexplained: float = 0.10
    min_facing: int = 30
    void_patch: int = 2
    free_turn_deg: float = 1.0
    free_shift_mm: float = 1.0


def hide_margin_mm(noise_mm: float) -> float:
    """How far in front of what a camera saw a surface must be to hide it:
    the pixel footprint at a silhouette (4 mm) and three standard deviations
    of the camera's depth noise."""
    return 4.0 + 3.0 * float(noise_mm)


@dataclass(frozen=True)
class CameraCheck:
    """One camera's verdict on one pose.

    Attributes
    ----------
    camera : str
    facing : int
        The posed model's samples that face the camera inside its image.
    hidden, void : float
        Shares of them (see the module).
    left_out : str or None
        Why the camera does not count, None where it does.
    """

    camera: str
    facing: int
    hidden: float
    void: float
    left_out: str | None = None

    def to_dict(self) -> dict:
        return {"camera": self.camera, "facing": self.facing, "hidden": json_rounded(self.hidden),
                "void": json_rounded(self.void), "left_out": self.left_out}


@dataclass(frozen=True)
class Confirmation:
    """Every camera's verdict on a pose, and the share of the arrived points it
    leaves unexplained.

    Attributes
    ----------
    checks : tuple of CameraCheck
    unexplained : float
    limits : ConfirmLimits
    """

    checks: tuple
    unexplained: float
    limits: ConfirmLimits

    @property
    def contradictions(self) -> list[str]:
        """What contradicts the pose, one phrase each (none: it is confirmed)."""
        out, lim = [], self.limits
        for c in self.checks:
            if c.left_out is not None:
                continue
            if c.hidden > lim.hidden:
                out.append(f"camera {c.camera}: {100 * c.hidden:.0f}% of the part's surface facing it would hide "
                           f"what it saw behind (at most {100 * lim.hidden:.0f}%)")
            if c.void > lim.void:
                out.append(f"camera {c.camera}: {100 * c.void:.0f}% of the part's surface facing it stands where "
                           f"it saw nothing (at most {100 * lim.void:.0f}%)")
        if self.unexplained > lim.unexplained:
            out.append(f"{100 * self.unexplained:.0f}% of the points that arrived are explained by no object "
                       f"(at most {100 * lim.unexplained:.0f}%)")
        if all(c.left_out is not None for c in self.checks):
            out.append("no camera sees enough of the part: " + "; ".join(f"{c.camera} {c.left_out}"
                                                                         for c in self.checks))
        return out

    @property
    def confirmed(self) -> bool:
        return not self.contradictions

    @property
    def badness(self) -> float:
        """How far past its limits the worst test is (0 for a confirmed pose)."""
        lim, worst = self.limits, max(0.0, self.unexplained - self.limits.unexplained)
        for c in self.checks:
            if c.left_out is None:
                worst = max(worst, c.hidden - lim.hidden, c.void - lim.void)
        return worst

    def to_dict(self) -> dict:
        return {"confirmed": self.confirmed, "contradictions": self.contradictions,
                "unexplained": json_rounded(self.unexplained), "cameras": [c.to_dict() for c in self.checks]}


class FreeSpace:
    """The hidden and void tests of a posed model in every camera.

    Parameters
    ----------
    model : SurfaceModel
    cameras : list of Camera
    depths : list of (h, w) float
        What each camera saw, mm; 0 where it saw nothing.
    margins_mm : list of float
        How far in front of what each camera saw a sample hides it
        (:func:`hide_margin_mm` of the camera's measured noise).
    limits : ConfirmLimits
    void : bool
        Make the void test (a single cluttered frame with its box has holes
        everywhere: :mod:`locating` leaves it out, and every void share is 0).
    samples : int
        Model samples used (a seeded subset).
    """

    def __init__(self, model, cameras, depths, margins_mm, limits: ConfirmLimits = ConfirmLimits(),
                 void: bool = True, samples: int = 3000):
        from scipy import ndimage

        idx = np.random.default_rng(1).choice(len(model.points), min(samples, len(model.points)), replace=False)
        self.points, self.normals = model.points[idx], model.normals[idx]
        self.cameras, self.depths, self.limits = list(cameras), list(depths), limits
        self.margins = [float(m) for m in margins_mm]
        # the nearest depth seen about each pixel: a sample at a silhouette,
        # rounded onto the background beside it, hides nothing
        self.nearest = [ndimage.minimum_filter(np.where(d > 0, d, np.inf), size=3) for d in self.depths]
        self.voids = [ndimage.binary_erosion(d <= 0, iterations=limits.void_patch, border_value=1)
                      for d in self.depths] if void else None

    def checks(self, object2world) -> tuple:
        """Each camera's CameraCheck of the pose (4, 4)."""
        out = []
        for k, cam in enumerate(self.cameras):
            u, v, z = facing_pixels(self.points, self.normals, object2world, cam)
            n = len(z)
            if n < self.limits.min_facing:
                out.append(CameraCheck(cam.id, n, 0.0, 0.0, f"sees {n} of the part's samples (fewer than "
                                                            f"{self.limits.min_facing})"))
                continue
            near = self.nearest[k][v, u]
            hidden = np.count_nonzero(np.isfinite(near) & (z < near - self.margins[k])) / n
            void = np.count_nonzero(self.voids[k][v, u]) / n if self.voids is not None else 0.0
            out.append(CameraCheck(cam.id, n, hidden, void))
        return tuple(out)

    def __call__(self, object2world) -> float:
        """The share of every camera's facing samples that fail the hidden or
        void test (what :func:`register` ranks by)."""
        bad = total = 0.0
        for c in self.checks(object2world):
            bad += c.facing * (c.hidden + c.void)
            total += c.facing
        return bad / total if total else 0.0


def unexplained_share(points, model, object2world, others, tol: float) -> float:
    """The share of ``points`` (n, 3), world, farther than ``tol`` from the posed
    ``model`` and from the ``others`` (a cKDTree of the other objects'
    surfaces, or None)."""
    if len(points) == 0:
        return 0.0
    local = (np.asarray(points, float) - object2world[:3, 3]) @ object2world[:3, :3]
    far = ~np.isfinite(model.tree.query(local, distance_upper_bound=tol)[0])
    if others is not None and far.any():
        far[far] = ~np.isfinite(others.query(points[far], distance_upper_bound=tol)[0])
    return float(np.count_nonzero(far)) / len(points)


def confirm(free_space: FreeSpace, model, object2world, arrived, others, tol: float) -> Confirmation:
    """The Confirmation of a pose (4, 4) of ``model``: ``free_space``'s tests
    and the share of the ``arrived`` points (n, 3) it leaves unexplained (within
    ``tol``, with the ``others`` as :func:`unexplained_share` takes them)."""
    return Confirmation(free_space.checks(object2world), unexplained_share(arrived, model, object2world, others, tol),
                        free_space.limits)


def _span(vectors, tol: float = 1e-6) -> np.ndarray:
    """An orthonormal basis (3, r) of the span of ``vectors`` (k, 3)."""
    if len(vectors) == 0:
        return np.zeros((3, 0))
    u, sv, _ = np.linalg.svd(np.asarray(vectors, float).T, full_matrices=False)
    return u[:, sv > tol * max(1.0, float(sv.max()))]


def doubt_of_freedom(turn_deg: float, shift_mm: float, limits: ConfirmLimits) -> str | None:
    """What the step cannot claim, in words, where ``free_uncertainty``'s
    figures exceed the ``limits``; None where they do not."""
    out = []
    if turn_deg > limits.free_turn_deg:
        out.append(f"its free turn by {turn_deg:.1f} degrees (at most {limits.free_turn_deg:g})")
    if shift_mm > limits.free_shift_mm:
        out.append(f"its free shift by {shift_mm:.1f} mm (at most {limits.free_shift_mm:g})")
    if not out:
        return None
    return ("the cameras leave what the contacts leave free uncertain (three standard deviations of the fit): "
            + " and ".join(out) + "; the program may move the part by as much")


def free_uncertainty(cov, freedom, axes=()) -> tuple[float, float]:
    """Three standard deviations (degrees, scene units) of a fit with covariance
    ``cov`` (6, 6) (see :func:`fit_covariance`) in the twists its contacts leave
    free (a TwistFreedom, or None): the worst free turn and the worst free
    shift. The clean-up squares the other twists to the contacts; these stay
    as the cameras saw them (a hex nut's turn on its stud). A turn about one
    of the part's ``axes`` (3,) of continuous symmetry (world) changes nothing
    and does not count (a peg's turn in its bore)."""
    if freedom is None or not len(freedom.free):
        return 0.0, 0.0
    w0 = freedom.free[:, 3:] / freedom.length
    w = w0
    for a in axes:
        a = np.asarray(a, float) / np.linalg.norm(a)
        w = w - np.outer(w @ a, a)
    turns = _span(w)
    # the free twists that turn nothing: coefficients in the null space of w0
    _, sv, vt = np.linalg.svd(w0.T)
    null = vt[int(np.count_nonzero(sv > 1e-6)):]
    shifts = _span(null @ freedom.free[:, :3])

    def worst(basis, block):
        if basis.shape[1] == 0:
            return 0.0
        return 3.0 * float(np.sqrt(max(float(np.max(np.linalg.eigvalsh(basis.T @ block @ basis))), 0.0)))

    return float(np.degrees(worst(turns, cov[:3, :3]))), worst(shifts, cov[3:, 3:])


#: Refinement of a slid fit, as :func:`register`'s fine stage refines.
ICP_ITERATIONS = 10


def agreeing_fit(fit, model, seen, inlier: float, free_space, judge, slides=(0.2, 0.4, 0.6, 0.8, 1.0)):
    """A contradicted ``fit`` (a Fit) slid along its loose direction (see
    :func:`loose_direction`) by ``slides`` times the model's radius each way
    and refined again: of the poses ``judge(pose)`` (a Confirmation) confirms,
    the one that explains the most points (none that explains a tenth fewer)
    and its Confirmation; None where none is confirmed. ``seen`` is the
    (points, normals, eyes) (n, 3) each the fit was made to; ``free_space``
    scores the slid fits as :func:`register` does."""
    q, qn, eyes = seen
    e, _ = loose_direction(model, fit.object2world, q, qn, eyes, inlier)
    best = None
    for s in slides:
        for sign in (1.0, -1.0):
            pose = fit.object2world.copy()
            pose[:3, 3] += sign * s * model.radius * e
            pose = point_to_plane_icp(model, pose, q, qn, eyes, (3.0 * inlier, inlier), ICP_ITERATIONS)
            pose = finish_fit(model, pose, q, qn, eyes, inlier)
            f = assess_fit(model, pose, q, qn, eyes, inlier, free_space)
            if f.inliers < fit.inliers - 0.1 or (best is not None and f.inliers <= best[0].inliers):
                continue
            v = judge(pose)
            if v.confirmed:
                best = (f, v)
    return best
