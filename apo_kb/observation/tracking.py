"""The moved part followed through the frames of its carry, so that the motion
decides between poses that fit its end equally well.

A symmetric part fits its final points as well in each of its symmetric poses
(the castle's block turned 90 degrees about its axis, the bar end for end).
The end state cannot tell them apart; the frames between can: starting at the
part's pose before the step, each frame's pose is fitted from the last one's,
a turn of a few degrees at a time, and the candidate nearest the followed pose
is the one the person made. Where the frames cannot tell (the part hidden in
too many of them, or turned between two frames by more than a quarter of the
angle between candidates, where the fit could jump to the other one)
:mod:`apo_kb.observation.pose_choice` takes the least motion and says why.

Arrays in, a decision out: a frame is a :class:`FrameView` over any source
with ``depth_mm(camera, k)``, so this module reads no file.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.poses import matrix_from_rotvec, rotation_angle_deg, rotvec_from_matrix
from .cameras import facing_pixels
from .registration import least_turn, loose_direction, point_to_plane_icp

__all__ = ["FrameView", "Track", "ended_turn", "track_pose"]

log = logging.getLogger("apo_kb.observation")

#: The followed part must be found in this share of the carry's frames.
MIN_SEEN_SHARE = 0.6
#: A frame's fit that turns the part by more than this from the frame before
#: is taken for a jump onto something else (a hand turns a part by a few
#: degrees a frame: 12 at 120 degrees a second and 10 frames a second).
MAX_FRAME_TURN_DEG = 30.0
#: The followed part must come within this many of its radii of where it ended,
#: its orientation within this of one of the poses fitted after the step.
NEAR_END = 2.5
MAX_END_TURN_DEG = 10.0
#: A frame's turn above this share of the least angle between two candidates
#: could have jumped to the other one: the motion cannot tell them apart.
MAX_STEP_SHARE = 0.25
#: A frame's fit counts when at least ``MIN_POINTS`` of the model's samples that
#: face a camera lie on its depth, and this share of those not hidden behind
#: something nearer (the fingers): a sample the camera sees past is in free space.
MIN_AGREEMENT = 0.8
#: ... and at most this share of its samples lies inside another object.
MAX_INSIDE = 0.05
MIN_POINTS = 30
#: Points of a frame fitted, and model samples compared with its depth images.
TRACK_POINTS = 250
PREFILTER_POINTS = 4000
SAMPLES = 1500
#: A part lost between two frames is looked for on a grid of shifts this far
#: (mm, or 1.5 times its last frame's travel) in this many cells each way, with
#: this many model samples; a fit from a cell's centre has a gate of a cell.
SEARCH_MM = 45.0
SEARCH_CELLS = 4
SEARCH_SAMPLES = 300
#: A part lost for this many frames in a row is no longer looked for on the grid
#: (a nut spun on its stud faster than a fit can follow: the search cost seconds
#: a step and found nothing), and after this many more it is given up.
SEARCH_FRAMES = 3
GIVE_UP_FRAMES = 8
#: A frame's fit whose stiffness along its loosest direction is below this
#: share of its stiffest (a stick seen from its side) is slid along it within
#: this many mm (the fit lagged 22 mm behind a bar carried along its axis).
LOOSE_STIFFNESS = 0.05
SLIDE_MM = 30.0
#: A lost part is looked for turned about each world axis by every this many
#: degrees (a 180 mm bar fits back from 3 degrees off, not from 6).
TURN_STEP_DEG = 3.0


@dataclass(frozen=True)
class Track:
    """The part followed through a step's moving frames.

    Attributes
    ----------
    poses : tuple of (4, 4) float
        The followed pose after each frame (where a frame did not show the
        part, where its last speed and turn took it).
    frames : int
        Frames followed.
    seen : int
        Frames whose fit counted (:data:`MIN_AGREEMENT`).
    largest_step_deg : float
        The largest turn a frame between two counted frames.
    end_gap : float
        How far the followed part's centre came from its centre after the
        step (inf when that was not given).
    radius : float
        The part's radius (its model's).
    end_turn_deg : float
        How far the followed pose's orientation ends from the nearest of the
        poses fitted after the step (set by :func:`ended_turn`).
    """

    poses: tuple
    frames: int
    seen: int
    largest_step_deg: float
    end_gap: float = np.inf
    radius: float = np.inf
    end_turn_deg: float = 0.0

    @property
    def final(self) -> np.ndarray:
        return self.poses[-1]

    @property
    def followed(self) -> bool:
        """Whether the part was found in enough of the frames and followed to
        near where it ended (:data:`MIN_SEEN_SHARE`, :data:`NEAR_END`)."""
        return (self.seen >= MIN_SEEN_SHARE * self.frames and self.end_gap <= NEAR_END * self.radius
                and self.end_turn_deg <= MAX_END_TURN_DEG)

    def to_dict(self) -> dict:
        return {"frames": self.frames, "seen": self.seen, "largest_step_deg": round(self.largest_step_deg, 2),
                "end_gap": None if not np.isfinite(self.end_gap) else round(self.end_gap, 2),
                "end_turn_deg": round(self.end_turn_deg, 2)}


class FrameView:
    """One frame of ``source`` as :func:`track_pose` reads it.

    ``befores`` are the cameras' still depth images (h, w) mm before the step;
    a pixel farther than it by more than ``level_mm`` shows what the part
    uncovered, and one within ``explained_mm`` of ``others`` (a cKDTree of the
    other objects' surfaces and their outward normals (n, 3), or (None, ...))
    shows another object: both are left out of the part's points."""

    def __init__(self, source, cameras, frame: int, befores, others, level_mm: float, explained_mm: float):
        self.cameras, self.befores = cameras, befores
        self.others, self.other_normals = others
        self.level, self.explained = level_mm, explained_mm
        self.depths = [np.asarray(source.depth_mm(cam, frame), float) for cam in cameras]

    def points_near(self, centre, radius):
        """Points (n, 3), normals (n, 3) and eyes (n, 3) of the part's candidates
        within ``radius`` of ``centre`` (3,)."""
        pts, nrm, eyes = [], [], []
        for cam, before, depth in zip(self.cameras, self.befores, self.depths):
            (u, v), z = (x[0] for x in cam.pixels_from_points(centre[None, :]))
            if not np.isfinite(z) or z <= radius:
                continue
            pad = int(np.ceil(radius * cam.K[0, 0] / (z - radius))) + 2
            box = np.zeros(depth.shape, bool)
            h, w = depth.shape
            box[max(0, int(v) - pad):min(h, int(v) + pad + 1), max(0, int(u) - pad):min(w, int(u) + pad + 1)] = True
            box &= (before <= 0) | (depth <= before + self.level)
            box &= depth > 0
            q = cam.points_from_depth(depth, box)
            near = np.linalg.norm(q - centre, axis=1) < radius
            if self.others is not None and near.any():
                d, _ = self.others.query(q[near], distance_upper_bound=self.explained)
                near[np.flatnonzero(near)[np.isfinite(d)]] = False
            v, u = np.nonzero(box)
            keep = np.zeros(depth.shape, bool)
            keep[v[near], u[near]] = True
            pts.append(q[near])
            nrm.append(cam.normals_from_depth(depth, keep))
            eyes.append(np.broadcast_to(cam.eye, (int(near.sum()), 3)))
        if not pts:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))
        return np.concatenate(pts), np.concatenate(nrm), np.concatenate(eyes)

    def agreement(self, points, normals, pose, tol: float) -> tuple[int, float, float]:
        """How the model's samples (object frame), posed, agree with what the
        cameras saw: the samples facing a camera that lie on its depth within
        ``tol``; their share of those not hidden behind something nearer (a
        sample the camera sees past is in free space: the pose is wrong); and
        their share of all facing samples (a part sunk into the table shows one
        face, its others hidden in the table)."""
        on = past = facing = 0
        for cam, depth in zip(self.cameras, self.depths):
            u, v, z = facing_pixels(points, normals, pose, cam)
            seen = depth[v, u]
            valid = seen > 0
            facing += int(np.count_nonzero(valid))
            on += int(np.count_nonzero(valid & (np.abs(seen - z) < tol)))
            past += int(np.count_nonzero(valid & (seen > z + tol)))
        return on, on / max(on + past, 1), on / max(facing, 1)

    def inside_others(self, points, pose, depth: float) -> float:
        """The share of the model's samples (object frame), posed, that lie more
        than ``depth`` inside another object (behind its nearest surface sample):
        a part fitted into the table below it."""
        if self.others is None:
            return 0.0
        p = points @ pose[:3, :3].T + pose[:3, 3]
        d, idx = self.others.query(p, distance_upper_bound=4.0 * depth)
        near = np.isfinite(d)
        if not near.any():
            return 0.0
        k = idx[near]
        behind = np.einsum("ij,ij->i", p[near] - self.others.data[k], self.other_normals[k]) < -depth
        return float(np.count_nonzero(behind)) / len(p)


def _better(best, candidate):
    return candidate if candidate is not None and (best is None or candidate[0] > best[0]) else best


def _slid(view, pose, direction, samples, normals, step: float):
    """``pose`` slid along ``direction`` (3,) (every ``step`` within
    ``SLIDE_MM`` each way) to where it agrees best with the frame, the samples
    it sees past counted against it: ICP cannot feel a slide along a stick's
    axis, and a hand that carries the stick along it leaves the fit behind."""
    best, score = pose, -1.0
    for d in np.arange(-SLIDE_MM, SLIDE_MM + 1e-9, step):
        guess = pose.copy()
        guess[:3, 3] += d * direction
        on, share, _ = view.agreement(samples, normals, guess, step)
        if on * share > score + 1e-9 * abs(d):
            best, score = guess, on * share
    return best


def _refine(view, model, guess, samples, normals, inlier, velocity, rng, wide: bool = False):
    """``(agreeing samples, pose)`` fitted from ``guess`` to the frame's points
    near it, or None where the fit does not agree with the frame. A guess from
    the part's last speed is near: a gate of a few inlier distances keeps the
    fingers beside it out; a ``wide`` one, from the search, may be a cell of
    its grid off."""
    reach = model.radius + max(4.0 * inlier, 0.5 * float(np.linalg.norm(velocity)))
    q, qn, eyes = view.points_near(guess[:3, :3] @ model.centre + guess[:3, 3], reach)
    gate = max(4.0 * inlier, SEARCH_MM / SEARCH_CELLS) if wide else 4.0 * inlier
    if len(q) > PREFILTER_POINTS:
        sub = rng.choice(len(q), size=PREFILTER_POINTS, replace=False)
        q, qn, eyes = q[sub], qn[sub], eyes[sub]
    if len(q) >= MIN_POINTS:
        # the arm and the hand fill the sphere about a small part: only what lies
        # near the posed model's surface can be the part
        d, _ = model.tree.query((q - guess[:3, 3]) @ guess[:3, :3], distance_upper_bound=gate)
        q, qn, eyes = q[np.isfinite(d)], qn[np.isfinite(d)], eyes[np.isfinite(d)]
    if len(q) < MIN_POINTS:
        return None
    sub = rng.choice(len(q), size=min(TRACK_POINTS, len(q)), replace=False)
    gates = (gate, 4.0 * inlier, 2.0 * inlier)[0 if wide else 1:]
    new = point_to_plane_icp(model, guess, q[sub], qn[sub], eyes[sub], gates, 5)
    loose, stiff = loose_direction(model, new, q[sub], qn[sub], eyes[sub], inlier)
    if stiff < LOOSE_STIFFNESS:
        new = _slid(view, new, loose, samples[:SEARCH_SAMPLES], normals[:SEARCH_SAMPLES], 2.0 * inlier)
    on, share, _ = view.agreement(samples, normals, new, 2.0 * inlier)
    inside = view.inside_others(samples[:SEARCH_SAMPLES], new, 2.0 * inlier)
    log.debug("frame fit: %d samples on, %.2f of those not hidden, %.2f inside another object", on, share, inside)
    return (on, new) if on >= MIN_POINTS and share >= MIN_AGREEMENT and inside <= MAX_INSIDE else None


def _best_guesses(view, guesses, samples, normals, tol: float, depth: float, keep: int = 4):
    """The ``keep`` of ``guesses`` (list of (4, 4) float) that agree best with
    the frame within ``tol`` (before any fit) and lie no deeper than ``depth``
    in another object."""
    scored = []
    for guess in guesses:
        on, share, _ = view.agreement(samples, normals, guess, tol)
        if on * share > 0:
            scored.append((on * share, guess))
    scored.sort(key=lambda x: -x[0])
    # a part sunk into the table below it agrees with the table's top: left out
    out = []
    for _, guess in scored:
        if len(out) == keep:
            break
        if view.inside_others(samples, guess, depth) <= MAX_INSIDE:
            out.append(guess)
    return out


def _around(pose, reach: float):
    """``pose`` shifted on a grid within ``reach`` (``SEARCH_CELLS`` cells each
    way), and the grid's step."""
    step = reach / SEARCH_CELLS
    ticks = np.arange(-reach, reach + 1e-9, step)
    out = []
    for dx in ticks:
        for dy in ticks:
            for dz in ticks:
                guess = pose.copy()
                guess[:3, 3] += (dx, dy, dz)
                out.append(guess)
    return out, step


def _turned(pose, model, degrees):
    """``pose`` turned about the world axes through the part's centre by each of
    ``degrees``: the guesses for a part a hand turns where it stands."""
    centre = pose[:3, :3] @ model.centre + pose[:3, 3]
    out = []
    for axis in np.eye(3):
        for deg in degrees:
            r = matrix_from_rotvec(np.radians(deg) * axis)
            t = pose.copy()
            t[:3, :3] = r @ pose[:3, :3]
            t[:3, 3] = centre - t[:3, :3] @ model.centre
            out.append(t)
    return out


def _frame_fit(view, model, pose, spin, velocity, sampled, inlier, axes, rng, held, since: int = 1,
               search: bool = True, end=None):
    """The part's fit in one frame, ``(agreeing samples, pose)`` or None, and
    the guess from its last speed and turn (where a lost part goes on). ``held``
    is the pose it was last found at, ``since`` frames ago; ``end`` (3,) the
    part's centre after the step, where known; the searches (turns about the
    world axes, a grid of shifts) only with ``search``."""
    samples, sample_normals = sampled
    best = None
    # the part's last speed and turn go on, or a hand that stops or turns a
    # corner broke them: each guess fitted near, then wide
    guesses = [pose.copy()]
    guesses[0][:3, :3] = spin @ pose[:3, :3]
    guesses[0][:3, 3] += velocity
    speed = float(np.linalg.norm(velocity))
    if speed > inlier or rotation_angle_deg(spin) > 1.0:
        guesses.append(pose.copy())
    if since > 1:      # lost: where it was last seen, the hand stopped there
        guesses.append(held.copy())
    if end is not None and speed > inlier:
        # the corner before the end (carried over its place, then lowered onto
        # it): on at the same speed, toward where it ended
        toward = end - (pose[:3, :3] @ model.centre + pose[:3, 3])
        far = float(np.linalg.norm(toward))
        if far > 2.0 * inlier:
            guesses.append(pose.copy())
            guesses[-1][:3, 3] += toward / far * min(speed, far)
    for wide in (False, True):
        for guess in guesses:
            best = _better(best, _refine(view, model, guess, samples, sample_normals, inlier, velocity, rng,
                                         wide=wide))
        if best is not None:
            break
    if best is None and search:
        # a hand that starts turning the part where it stands (the bar's quarter
        # turn after its lift): the fit's reach in turn is a few degrees for a
        # long thin part, so every few degrees about each world axis is scored
        reach = min(MAX_FRAME_TURN_DEG * since, 2.0 * MAX_FRAME_TURN_DEG)
        turns = [d for d in np.arange(-reach, reach + 1e-9, TURN_STEP_DEG) if abs(d) > 1e-9]
        for guess in _best_guesses(view, _turned(held, model, turns), samples[:SEARCH_SAMPLES],
                                   sample_normals[:SEARCH_SAMPLES], 2.0 * inlier, 2.0 * inlier):
            best = _better(best, _refine(view, model, guess, samples, sample_normals, inlier, velocity, rng,
                                         wide=True))
    if best is None and search:
        # or starts at full speed, or turns a corner: a grid of shifts
        shifted, step = _around(pose, max(SEARCH_MM, 1.5 * float(np.linalg.norm(velocity))))
        for guess in _best_guesses(view, shifted, samples[:SEARCH_SAMPLES], sample_normals[:SEARCH_SAMPLES],
                                   0.5 * step, 2.0 * inlier):
            best = _better(best, _refine(view, model, guess, samples, sample_normals, inlier, velocity, rng,
                                         wide=True))
    if best is not None and len(axes):
        best = (best[0], least_turn(model, best[1], held[:3, :3], axes))
    if best is not None and rotation_angle_deg(held[:3, :3].T @ best[1][:3, :3]) > MAX_FRAME_TURN_DEG * since:
        best = None     # a jump to another part of the scene, not a turn of the hand
    return best, guesses[0]


def track_pose(model, start2world, frames, inlier: float, end2world=None, axes=()) -> Track:
    """Follow ``model`` from ``start2world`` (4, 4) through ``frames``, up to
    the last frame where it comes about as near ``end2world`` (4, 4), its pose
    fitted in the still frames after the step, as it comes at all (once within
    the part's radius after it was away, it stops): from there the hand lets go
    and leaves, and a part lost on its way down is no longer needed.

    Parameters
    ----------
    model : SurfaceModel
    start2world : (4, 4) float
        The part's pose in the still frames before the step.
    frames : iterable of FrameView
        The step's moving frames, in order.
    inlier : float
        A point is explained within this distance (scene units).
    end2world : (4, 4) float, optional
    axes : list of (3,) float
        The part's axes of continuous symmetry (object frame): its turn about
        them cannot be seen, and each frame's pose is turned back about them to
        the orientation nearest the frame before's.

    Returns
    -------
    Track
    """
    pose = np.asarray(start2world, float).copy()
    end = None if end2world is None else np.asarray(end2world, float)[:3, :3] @ model.centre + end2world[:3, 3]
    velocity = np.zeros(3)
    rng = np.random.default_rng(0)
    pick = rng.choice(len(model.points), size=min(SAMPLES, len(model.points)), replace=False)
    samples, sample_normals = model.points[pick], model.normals[pick]
    spin, held, since = np.eye(3), pose, 1
    poses, found, turns, gaps = [], [], [], []
    for view in frames:
        lost = len(found) - (max((k for k, f in enumerate(found) if f), default=-1) + 1)
        if lost >= GIVE_UP_FRAMES:
            break
        best, guess = _frame_fit(view, model, pose, spin, velocity, (samples, sample_normals), inlier, axes, rng,
                                 held, since, search=lost < SEARCH_FRAMES, end=end)
        # the turn a frame since the last frame the part was found in
        turns.append(0.0 if best is None else rotation_angle_deg(held[:3, :3].T @ best[1][:3, :3]) / since)
        if best is not None:
            velocity = (best[1][:3, 3] - held[:3, 3]) / since
            spin = matrix_from_rotvec(rotvec_from_matrix(best[1][:3, :3] @ held[:3, :3].T) / since)
            pose = held = best[1]
            since = 1
        else:
            pose = guess   # lost: it goes on as it went
            since += 1
        found.append(best is not None)
        poses.append(pose.copy())
        gaps.append(np.inf if end is None else float(np.linalg.norm(pose[:3, :3] @ model.centre + pose[:3, 3] - end)))
        if gaps[-1] < model.radius and max(gaps) > 2.0 * model.radius:
            break
    n = len(poses)
    if end is not None and poses:
        # the last frame about as near the end as the nearest (a part turned
        # where it stood starts near its end too)
        n = 1 + max(k for k, g in enumerate(gaps) if g <= min(gaps) + 0.5 * model.radius)
    return Track(tuple(poses[:n]), n, int(sum(found[:n])), max(turns[:n], default=0.0),
                 min(gaps[:n], default=np.inf), model.radius)


def ended_turn(track: Track, equal2world) -> Track:
    """``track`` with how far its followed orientation ends from the nearest of
    ``equal2world`` (list of (4, 4) float, the poses equal to the fit after the
    step, each turned about the part's axes of revolution nearest the followed one)."""
    off = min(rotation_angle_deg(track.final[:3, :3].T @ np.asarray(p, float)[:3, :3]) for p in equal2world)
    return replace(track, end_turn_deg=float(off))
