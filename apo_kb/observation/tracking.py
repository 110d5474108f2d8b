"""The moved part followed through the frames of its carry, so that the motion
decides between poses that fit its end equally well.

A symmetric part fits its final points as well in each of its symmetric poses
(the castle's block turned 90 degrees about its axis, the bar end for end).
The end state cannot tell them apart; the frames between can: starting at the
part's pose before the step, each frame's pose is fitted from the last one's,
a turn of a few degrees at a time, and the candidate nearest the followed pose
is the one the person made. Where the frames cannot tell (the part hidden in
too many of them, or turned between two frames by more than a quarter of the
angle between candidates, where the fit could jump to the other one) the
observer takes the least motion and says why.

Arrays in, a decision out: a frame is a :class:`FrameView` over any source
with ``depth_mm(camera, k)``, so this module reads no file.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.poses import matrix_from_rotvec, rotation_angle_deg, rotvec_from_matrix
from ..robot.grasp import hand_distance
from .cameras import facing_pixels
from .registration import point_to_plane_icp, least_turn

__all__ = ["FrameView", "Track", "decide_pose", "differ_in_turn", "ended_turn", "motion_choice", "track_pose"]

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
    on, share, _ = view.agreement(samples, normals, new, 2.0 * inlier)
    inside = view.inside_others(samples[:SEARCH_SAMPLES], new, 2.0 * inlier)
    log.debug("frame fit: %d samples on, %.2f of those not hidden, %.2f inside another object", on, share, inside)
    return (on, new) if on >= MIN_POINTS and share >= MIN_AGREEMENT and inside <= MAX_INSIDE else None


def _around(view, model, pose, samples, normals, reach: float, depth: float, keep: int = 4):
    """The ``keep`` poses on a grid of shifts of ``pose`` within ``reach`` that
    agree best with the frame (before any fit) and lie no deeper than ``depth``
    in another object."""
    step = reach / SEARCH_CELLS
    ticks = np.arange(-reach, reach + 1e-9, step)
    scored = []
    for dx in ticks:
        for dy in ticks:
            for dz in ticks:
                guess = pose.copy()
                guess[:3, 3] += (dx, dy, dz)
                on, share, _ = view.agreement(samples, normals, guess, 0.5 * step)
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


def _frame_fit(view, model, pose, spin, velocity, sampled, inlier, axes, rng, search: bool = True):
    """The part's fit in one frame, ``(agreeing samples, pose)`` or None, and
    the guess from its last speed and turn (where a lost part goes on); the
    grid search only with ``search``."""
    samples, sample_normals = sampled
    best = None
    # the part's last speed and turn go on, or a hand that stops or turns a
    # corner broke them: both guesses, each fitted near, then wide
    guesses = [pose.copy()]
    guesses[0][:3, :3] = spin @ pose[:3, :3]
    guesses[0][:3, 3] += velocity
    if np.linalg.norm(velocity) > inlier or rotation_angle_deg(spin) > 1.0:
        guesses.append(pose.copy())
    for wide in (False, True):
        for guess in guesses:
            best = _better(best, _refine(view, model, guess, samples, sample_normals, inlier, velocity, rng,
                                         wide=wide))
        if best is not None:
            break
    if best is None and search:
        # lost (a hand that starts at full speed, a corner): look around the last pose
        for guess in _around(view, model, pose, samples[:SEARCH_SAMPLES], sample_normals[:SEARCH_SAMPLES],
                             max(SEARCH_MM, 1.5 * float(np.linalg.norm(velocity))), 2.0 * inlier):
            best = _better(best, _refine(view, model, guess, samples, sample_normals, inlier, velocity, rng,
                                         wide=True))
    if best is not None and len(axes):
        best = (best[0], least_turn(model, best[1], pose[:3, :3], axes))
    if best is not None and rotation_angle_deg(pose[:3, :3].T @ best[1][:3, :3]) > MAX_FRAME_TURN_DEG:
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
                                 search=lost < SEARCH_FRAMES)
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


def _least_apart(rots) -> float:
    return min((rotation_angle_deg(a.T @ b) for i, a in enumerate(rots) for b in rots[i + 1:]), default=0.0)


def differ_in_turn(candidates, deg: float = 1.0) -> bool:
    """Whether any two of the poses (4, 4) differ by a turn of more than ``deg``:
    only then can the motion tell them apart."""
    return len(candidates) > 1 and _least_apart([np.asarray(c, float)[:3, :3] for c in candidates]) > deg


def motion_choice(track: Track | None, candidates) -> tuple[int | None, str]:
    """Which of ``candidates`` (list of (4, 4) float poses that fit the end
    equally well) the motion made, and why: ``(index, "motion")``, or ``(None,
    reason)`` where the frames cannot tell."""
    if track is None or track.frames == 0:
        return None, "no frames to follow"
    if track.seen < MIN_SEEN_SHARE * track.frames:
        return None, f"the part was found in {track.seen} of {track.frames} frames"
    if track.end_gap > NEAR_END * track.radius:
        gap = "" if not np.isfinite(track.end_gap) else f"to {track.end_gap:.0f} mm of where it ended"
        return None, f"the part was followed only {gap}".rstrip()
    if track.end_turn_deg > MAX_END_TURN_DEG:
        return None, f"the followed pose ends {track.end_turn_deg:.0f} degrees from any pose fitted after the step"
    rots = [np.asarray(c, float)[:3, :3] for c in candidates]
    off = [rotation_angle_deg(track.final[:3, :3].T @ r) for r in rots]
    if not differ_in_turn(candidates):      # followed, and it agrees with the one turn there is
        return int(np.argmin(off)), "motion"
    apart = _least_apart(rots)
    if track.largest_step_deg > MAX_STEP_SHARE * apart:
        return None, (f"it turned {track.largest_step_deg:.0f} degrees between two frames, the poses are "
                      f"{apart:.0f} apart")
    best = int(np.argmin(off))
    log.debug("followed %d of %d frames; the candidates %s deg from the followed pose", track.seen,
              track.frames, [round(d, 1) for d in off])
    if off[best] > MAX_STEP_SHARE * apart:
        return None, f"the followed pose is {off[best]:.0f} degrees from the nearest candidate"
    return best, "motion"


#: An observed hand decides between a symmetric part's poses only when one of
#: their grasps' approaches passes this close to it, mm: a hand fitted to the
#: forearm too (280 mm off) told the castle's turned poses apart by noise.
HAND_TRUST_MM = 40.0


def decide_pose(tied, r_prev, grasps, hand, track=None) -> tuple:
    """One of the poses that fit equally well (a symmetric part) and what chose
    it: the one the part was followed to through the frames ("motion"), else
    the one that puts a grasp's approach nearest the observed hand, where that
    hand is near one ("hand"), else the one the person turned least ("least
    turn (why the motion could not tell)"; "only fit" when only one pose fits)."""
    def turn(f):
        return rotation_angle_deg(r_prev.T @ f.object2world[:3, :3])

    if len(tied) == 1:
        return tied[0], "only fit"
    why = ""
    if track is not None or differ_in_turn([f.object2world for f in tied]):
        k, why = motion_choice(track, [f.object2world for f in tied])
        if k is not None:
            return tied[k], why
        why = f" ({why})"
    near = [min(hand_distance(g, f.object2world, hand) for g in grasps) for f in tied] \
        if hand is not None and grasps else []
    log.debug("tied poses: turns %s deg, the hand %s mm from their nearest grasp",
              [round(turn(f), 1) for f in tied], [round(d, 1) for d in near])
    least = min(tied, key=turn)
    if not near or min(near) > HAND_TRUST_MM:
        return least, f"least turn{why}"
    best = min(zip(tied, near), key=lambda fd: (round(fd[1] / 5.0), turn(fd[0])))[0]
    return best, "hand" if best is not least else f"least turn{why}"
