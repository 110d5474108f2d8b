"""The observer: from a recording's frames to the world state after every
step (000 and 001: segmentation, range difference, recognition of the moved
object, its pose, the parameter clean-up, the hand).

Arrays in, worlds out: the frames come from any object with ``grey(camera, k)``
and ``depth_mm(camera, k)`` (:class:`apo_kb.files.recording_files.Recording`
reads a folder); the step recogniser is passed in, so this module reads no
file.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError, RecognitionError
from ..geometry.poses import rotation_angle_deg
from .alignment import align_orientation
from .observed_step import NOT_SEEN, ObservedStep
from .cameras import facing_pixels
from .confirmation import (ConfirmLimits, FreeSpace, agreeing_fit, confirm, doubt_of_freedom, free_uncertainty,
                           hide_margin_mm)
from .changes import ChangeOptions, depth_change, object_points, still_depth
from .hand import cut_at_wrist, fit_superquadric, hand_region, held_inside, holding_point
from .registration import (cube_rotations, fit_covariance, least_turn, same_pose, register, starts_about,
                           symmetric_poses)
from .surface_cache import SurfaceCache
from .pose_choice import decide_pose, differ_in_turn, turn_guess
from .tracking import FrameView, ended_turn, track_pose
from .segmentation import changed_pixels, grey_level_for, grey_noise, segments_from_changes

__all__ = ["ObserveOptions", "ObservedStep", "observe_frames"]

log = logging.getLogger("apo_kb.observation")


#: The moved object is fitted where at least this many of its points arrived.
MIN_ARRIVED_POINTS = 30
#: A later step's part that ends within this of touching (the two radii) where
#: an unseen part arrived may touch it, mm.
NEAR_UNSEEN_MM = 20.0

#: A fitted hand longer than twice this is a fit gone astray (an adult's hand
#: is under 200 mm from wrist to fingertips).
MAX_HAND_HALF_MM = 120.0


@dataclass(frozen=True)
class ObserveOptions:
    """The observer's thresholds.

    Attributes
    ----------
    grey_level : int
        A pixel moves when its grey level changes by more than this, or by more
        than five standard deviations of its camera's measured noise.
    min_moving_pixels : int
        A frame moves when more pixels than this move (in any camera).
    change : ChangeOptions
    inlier_mm : float
        A point is explained by a posed model within this distance.
    tie : float
        Poses whose scores are within this of the best are alternatives (a symmetric part).
    hand_radius_mm : float
        The hand and its forearm are looked for this close to the placed
        object; the forearm is then cut off at the wrist.
    round_deg : float
        A turn from the previous orientation within this of a turn by multiples
        of 90 degrees about the world axes (none at all included) is taken as
        that turn: the observation resolves a few tenths of a degree, and a
        0.01-degree turn would put a rotation into the program. 0 keeps the
        turn as observed.
    confirm : ConfirmLimits
        What the chosen pose may contradict in the cameras and still be
        written as confirmed.
    """

    grey_level: int = 12
    min_moving_pixels: int = 30
    change: ChangeOptions = field(default_factory=ChangeOptions)
    inlier_mm: float = 1.5
    tie: float = 0.03
    hand_radius_mm: float = 300.0
    round_deg: float = 0.5
    confirm: ConfirmLimits = field(default_factory=ConfirmLimits)


def _grey_levels(source, cameras, n, opts) -> list[int]:
    """Each camera's grey threshold, from its noise on the first frames (a
    recording starts still; of its first pairs the stillest is taken)."""
    levels = []
    for cam in cameras:
        frames = [source.grey(cam, k) for k in range(min(n, 4))]
        noise = min((grey_noise(a, b) for a, b in zip(frames, frames[1:])), default=0.0)
        levels.append(grey_level_for(noise, opts.grey_level))
        log.info("camera %s: grey noise %.2f levels, a pixel moves past %d", cam.id, noise, levels[-1])
    return levels


def _segments(source, cameras, n, opts, on_progress):
    changes = np.zeros(n, dtype=np.int64)
    prev = [None] * len(cameras)
    levels = _grey_levels(source, cameras, n, opts)
    for k in range(n):
        for i, cam in enumerate(cameras):
            if changes[k] > opts.min_moving_pixels:   # moving already: the other cameras cannot change that
                prev[i] = None
                continue
            g = source.grey(cam, k)
            if prev[i] is None and k:
                prev[i] = source.grey(cam, k - 1)
            if prev[i] is not None:
                changes[k] = max(changes[k], changed_pixels(prev[i], g, levels[i]))
            prev[i] = g
        if on_progress is not None:
            on_progress("segmentation", k + 1, n)
    return segments_from_changes(changes, opts.min_moving_pixels), changes


def _left_votes(world, models, left_pts, tol) -> dict:
    votes = {}
    for oid, o in world.objects.items():
        if o.fixed or len(left_pts) == 0:
            continue
        local = (left_pts - o.object2world[:3, 3]) @ o.object2world[:3, :3]
        d, _ = models(oid).tree.query(local, distance_upper_bound=tol)
        votes[oid] = int(np.isfinite(d).sum())
    return votes


def _in_place_mask(model, pose, cam, after, tol=3.0):
    """Pixels of the after image that the posed model explains."""
    u, v, z = facing_pixels(model.points, model.normals, pose, cam)
    m = np.zeros(after.shape, bool)
    hit = np.abs(after[v, u] - z) < tol
    m[v[hit], u[hit]] = True
    return m


def _window(mask, pad: int):
    """The slices of ``mask``'s bounding box grown by ``pad`` pixels."""
    v, u = np.nonzero(mask)
    h, w = mask.shape
    return (slice(max(0, v.min() - pad), min(h, v.max() + pad + 1)),
            slice(max(0, u.min() - pad), min(w, u.max() + pad + 1)))


def _hand(source, cameras, seg, afters, model, pose, opts):
    """The hand's superquadric in the earliest frame of the step's end in which
    the object is already in place (the hand has just let go of it), the point
    where it held the object, and that frame; the two cameras that see most of
    the placed object are used."""
    masks = [_in_place_mask(model, pose, cam, a) for cam, a in zip(cameras, afters)]
    views = sorted(range(len(cameras)), key=lambda i: -int(masks[i].sum()))[:2]
    views = [i for i in views if masks[i].sum() >= 20]
    centre = pose[:3, :3] @ model.centre + pose[:3, 3]

    def look(t):
        """(placed, hand points) at frame ``t``."""
        pts, seen = [], 0.0
        for i in views:
            cam, after, m = cameras[i], afters[i], masks[i]
            d = source.depth_mm(cam, t)
            valid = (d[m] > 0) & (after[m] > 0)
            agree = (np.abs(d[m] - after[m]) < 3.0)[valid]
            hidden = (d[m] < after[m] - 3.0)[valid]
            # in place where seen, hidden (by the hand) elsewhere
            if not valid.any() or (agree | hidden).mean() < 0.9:
                return False, None
            seen = max(seen, float(agree.mean()))
            win = _window(m, 200)
            region = np.zeros(d.shape, bool)
            region[win] = hand_region(d[win], after[win], 5.0)
            q = cam.points_from_depth(d, region)
            pts.append(q[np.linalg.norm(q - centre, axis=1) < opts.hand_radius_mm])
        return seen >= 0.3, (np.concatenate(pts) if pts else np.zeros((0, 3)))

    part = model.points @ pose[:3, :3].T + pose[:3, 3]

    if not views:
        return None, None, None
    # the object stays in place from the moment it is let go: the earliest such
    # frame by bisection, then the first from there on with enough of the hand
    lo, hi = seg.first, seg.last
    if not look(hi)[0]:
        return None, None, None
    while lo < hi:
        mid = (lo + hi) // 2
        if look(mid)[0]:
            hi = mid
        else:
            lo = mid + 1
    for t in range(hi, min(seg.last, hi + 5) + 1):
        placed, pts = look(t)
        if placed and len(pts) >= 60:
            hand, toward_arm = cut_at_wrist(pts, part)
            sq = fit_superquadric(hand)
            if sq is not None and float(np.max(sq.size)) > MAX_HAND_HALF_MM:
                log.info("the hand's fit is %.0f mm long, no hand: left out", 2 * float(np.max(sq.size)))
                return None, None, None
            if sq is None:
                return None, None, t
            end = holding_point(sq, toward_arm)
            inward = None if toward_arm is None else -np.asarray(toward_arm, float) / np.linalg.norm(toward_arm)
            return sq, (end if inward is None else held_inside(end, inward, part)), t
    return None, None, None


def _round_turn(model, object2world, r_prev, within_deg: float):
    """The pose turned about the part's centre to the nearest orientation that is
    ``r_prev`` turned by a multiple of 90 degrees about the world axes, when it is
    within ``within_deg`` of it."""
    if within_deg <= 0:
        return object2world
    r = object2world[:3, :3]
    best = min((c @ r_prev for c in cube_rotations()), key=lambda q: rotation_angle_deg(q.T @ r))
    if rotation_angle_deg(best.T @ r) > within_deg:
        return object2world
    t = object2world.copy()
    c = r @ model.centre + t[:3, 3]
    t[:3, :3] = best
    t[:3, 3] = c - best @ model.centre
    return t


def observe_frames(source, cameras, n_frames: int, world, recognize, opts: ObserveOptions | None = None,
                   mm_per_unit: float = 1.0, on_progress=None) -> tuple[list, list]:
    """Observe a recording.

    Parameters
    ----------
    source : object
        ``grey(camera, k)`` (h, w) uint8 and ``depth_mm(camera, k)`` (h, w) float.
    cameras : list of Camera
    n_frames : int
    world : World
        The first world state (the library's objects at their first poses).
    recognize : callable
        ``recognize(before, after, manipulated) -> Step`` (raises RecognitionError):
        the recognised relation gives the clean-up and the grasp.
    mm_per_unit : float
        The world's unit; cameras and depth are in mm.
    on_progress : callable, optional
        ``on_progress(stage, done, total)``.

    Returns
    -------
    worlds : list of World
        The first state, then the state after every step found.
    steps : list of ObservedStep
    """
    if mm_per_unit != 1.0:
        raise InputError(f"expected a world in millimetres to observe (cameras and depth are in mm); found "
                         f"{world.unit}")
    opts = opts or ObserveOptions()
    segments, _ = _segments(source, cameras, n_frames, opts, on_progress)
    if not segments:
        raise InputError("expected at least one step in the recording (frames that change between still ones); "
                         "found none: every frame is still, or the motion touches the first or last frame")
    models = SurfaceCache(world)
    worlds, steps = [world], []
    for k, seg in enumerate(segments, 1):
        after, step = _observe_step(k, seg, worlds[-1], source, cameras, models, recognize, opts)
        worlds.append(after)
        steps.append(_near_not_seen(step, steps, models))
        if on_progress is not None:
            on_progress("steps", k, len(segments))
    return worlds, steps


def _difference(source, cameras, seg, opts):
    """The still range images around a step, their noise (the largest, and
    each camera's), and the points that left (before image, every camera's
    together) and arrived (after image, each camera's)."""
    befores, noise_b = zip(*[still_depth([source.depth_mm(c, f) for f in seg.still_before]) for c in cameras])
    afters, noise_a = zip(*[still_depth([source.depth_mm(c, f) for f in seg.still_after]) for c in cameras])
    noises = [float(max(b, a)) for b, a in zip(noise_b, noise_a)]
    noise = max(noises)
    left, arrived, masks = [], [], []
    for cam, b, a in zip(cameras, befores, afters):
        ch = depth_change(b, a, noise, opts.change)
        left.append(cam.points_from_depth(b, ch.left))
        arrived.append(cam.points_from_depth(a, ch.arrived))
        masks.append(ch.arrived)
    return befores, afters, (noise, noises), np.concatenate(left), arrived, masks


def _moved_points(cameras, afters, arrived, masks, others, model, noise, opts):
    """The moved object's points (n, 3), normals (n, 3) and the eye of the
    camera that saw each (n, 3), from the after images: the pixels that came
    nearer, and the unchanged ones near them that no other object explains (a
    part put down where it overlaps its old place)."""
    pts, nrm, eyes = [], [], []
    for cam, a, arr, came in zip(cameras, afters, arrived, masks):
        near = _near_mask(cam, a, arr, model.radius + 10.0)
        q, qn = object_points(cam.points_from_depth(a, near & ~came), cam.normals_from_depth(a, near & ~came), arr,
                              others, model.radius + 10.0, noise, opts.change)
        # a nut on a stud lies within a noise-wide band of the stud: what changed is the nut's
        q = np.vstack([cam.points_from_depth(a, near & came), q])
        qn = np.vstack([cam.normals_from_depth(a, near & came), qn])
        pts.append(q)
        nrm.append(qn)
        eyes.append(np.broadcast_to(cam.eye, q.shape))
    return np.concatenate(pts), np.concatenate(nrm), np.concatenate(eyes)


def _near_mask(cam, depth, arrived, radius):
    """Pixels (h, w) bool of the image box around where the arrived points
    project, grown by ``radius`` (scene units) at their depth."""
    mask = np.zeros(depth.shape, bool)
    if len(arrived) == 0:
        return mask
    uv, z = cam.pixels_from_points(arrived)
    pad = int(np.ceil(radius * cam.K[0, 0] / max(float(np.min(z)), 1.0))) + 3
    h, w = depth.shape
    u0, v0 = np.floor(uv.min(axis=0)).astype(int) - pad
    u1, v1 = np.ceil(uv.max(axis=0)).astype(int) + pad
    mask[max(0, v0):min(h, v1 + 1), max(0, u0):min(w, u1 + 1)] = True
    return mask


def _equal_fits(fits, model, models, m, r_prev, opts):
    """Every pose that fits as well as the best: its symmetric poses, exactly,
    and any other that scores as well; each turned least about the part's axes
    of continuous symmetry."""
    same = symmetric_poses(model, fits[0].object2world, models.symmetries(m))
    tied = [replace(fits[0], object2world=p) for p in same]
    tied += [f for f in fits[1:] if f.score >= fits[0].score - opts.tie
             and not any(same_pose(f.object2world, p) for p in same)]
    axes = models.axes(m)
    return [replace(f, object2world=least_turn(model, f.object2world, r_prev, axes)) for f in tied]


def _follow(k, seg, cur, m, model, models, tied, best, source, cameras, befores, centre, noise, opts):
    """The moved part followed through the step's frames (a Track), where its
    symmetric poses differ in turn, or could about an axis of revolution that a
    symmetry turns end for end (a bar turned a quarter either way); else None."""
    flips = any(float(a @ r @ a) < -0.5 for a in models.axes(m) for r in models.symmetries(m))
    if not (differ_in_turn([f.object2world for f in tied]) or flips):
        return None
    explained = opts.change.explained_mm + 2.0 * noise
    others = models.others(cur, m, centre, np.inf, normals=True)
    level = max(opts.change.level_mm, 6.0 * noise)
    views = (FrameView(source, cameras, f, befores, others, level, explained) for f in range(seg.first, seg.last + 1))
    track = track_pose(model, cur.objects[m].object2world, views, opts.inlier_mm + 2.0 * noise, best.object2world,
                       models.axes(m))
    log.debug("step %d: %s followed: %s", k, m, track.to_dict())
    return track


def _confirmed(fit, chosen_by, model, seen, space, arrived, others, noise, opts):
    """The decided fit, what chose it, and its Confirmation by every camera; a
    fit the cameras contradict is replaced by one slid along its loose
    direction that they confirm, where there is one."""
    inlier = opts.inlier_mm + 2.0 * noise
    tol = opts.change.explained_mm + 2.0 * noise

    def judge(pose):
        return confirm(space, model, pose, arrived, others, tol)

    verdict = judge(fit.object2world)
    if verdict.confirmed:
        return fit, chosen_by, verdict
    slid = agreeing_fit(fit, model, seen, inlier, space, judge)
    if slid is None:
        log.info("the observed pose is not confirmed: %s", "; ".join(verdict.contradictions))
        return fit, chosen_by, verdict
    first = verdict.contradictions[0]
    log.info("the fitted pose was contradicted (%s): slid %.1f mm to one the cameras confirm", first,
             float(np.linalg.norm(slid[0].object2world[:3, 3] - fit.object2world[:3, 3])))
    return slid[0], f"{chosen_by}, then the cameras (the fit was contradicted: {first})", slid[1]


def _not_seen(k, seg, cur, m, votes, n, noise, arrived_at, t0):
    """The world after a step whose moved object ``m`` the cameras did not see
    where it arrived (``n`` points): ``m`` kept where it was, and the step's
    problem says so."""
    pose = cur.objects[m].object2world
    problem = (f"{m} was not seen where it arrived: {n} of its points in the cameras, {MIN_ARRIVED_POINTS} "
               f"needed; its pose after the step is unknown (kept where it was before)")
    log.info("step %d: %s", k, problem)
    after = cur.with_poses({m: pose}, manipulated=m, path=f"<observed step {k}>")
    return after, ObservedStep(k, seg, m, votes, pose, 0.0, pose, pose, 0.0, 0.0, 0.0, n, noise, problem=problem,
                               seconds=time.process_time() - t0, chosen_by=NOT_SEEN, arrived_at=arrived_at)


def _near_not_seen(step, earlier, models):
    """``step``, marked where its moved object ends near where a part that an
    ``earlier`` step did not see arrived (anywhere, where no point arrived):
    its contacts with that part are unknown."""
    model = models(step.manipulated)
    centre = step.cleaned2world[:3, :3] @ model.centre + step.cleaned2world[:3, 3]
    near = [f"{step.manipulated} may touch {s.manipulated}, which was not seen where it arrived in step {s.index}"
            for s in earlier if s.chosen_by == NOT_SEEN and s.manipulated != step.manipulated
            and (s.arrived_at is None or np.linalg.norm(centre - s.arrived_at)
                 <= model.radius + models(s.manipulated).radius + NEAR_UNSEEN_MM)]
    if not near:
        return step
    return replace(step, problem="; ".join(p for p in (step.problem, *near) if p))


def _observe_step(k, seg, cur, source, cameras, models, recognize, opts):
    """The world after step ``k`` (segment ``seg``) and what was found in it."""
    t0 = time.process_time()
    befores, afters, (noise, noises), left, arrived, masks = _difference(source, cameras, seg, opts)
    votes = _left_votes(cur, models, left, opts.change.explained_mm + 2.0 * noise)
    if not votes or max(votes.values()) < 10:
        raise InputError(f"step {k} (frames {seg.first}-{seg.last}): expected an object of the library to "
                         f"have left the changed region; found none (votes {votes})")
    m = max(votes, key=votes.get)
    model = models(m)
    everything = np.concatenate(arrived)
    centre = np.median(everything, axis=0) if len(everything) else np.zeros(3)
    others = models.others(cur, m, centre, model.radius + 15.0)
    pts, nrm, eyes = _moved_points(cameras, afters, arrived, masks, others, model, noise, opts)
    if len(pts) < MIN_ARRIVED_POINTS:
        return _not_seen(k, seg, cur, m, votes, len(pts), noise, centre if len(everything) else None, t0)
    r_prev = cur.objects[m].object2world[:3, :3]
    space = FreeSpace(model, cameras, afters, [hide_margin_mm(n) for n in noises], opts.confirm)
    fits = register(model, pts, nrm, eyes, starts_about(r_prev), inlier=opts.inlier_mm + 2.0 * noise,
                    free_space=space)
    log.debug("step %d: %d poses fit: %s", k, len(fits),
              "; ".join(f"score {f.score:.3f} at {np.round(f.object2world[:3, 3], 2)}" for f in fits))
    tied = _equal_fits(fits, model, models, m, r_prev, opts)
    sq, hand, hand_frame = _hand(source, cameras, seg, afters, model, fits[0].object2world, opts)
    track = _follow(k, seg, cur, m, model, models, tied, fits[0], source, cameras, befores, centre, noise, opts)
    if track is not None:
        # the poses equal to the fit nearest the followed one: about an axis of
        # revolution the least turn from before could be the other way round
        nearest = _equal_fits(fits, model, models, m, track.final[:3, :3], opts)
        track = ended_turn(track, [f.object2world for f in nearest])
        if track.followed:
            tied += [f for f in nearest if not any(same_pose(f.object2world, g.object2world) for g in tied)]
    decided, chosen_by = decide_pose(tied, r_prev, cur.objects[m].grasps, hand, track)
    fit, chosen_by, verdict = _confirmed(decided, chosen_by, model, (pts, nrm, eyes), space, np.concatenate(arrived),
                                         others, noise, opts)
    if fit is not decided:   # the poses equal to it, slid alike
        fix = fit.object2world @ np.linalg.inv(decided.object2world)
        tied = [fit if f is decided else replace(f, object2world=fix @ f.object2world) for f in tied]
    aligned = align_orientation(cur.with_poses({m: fit.object2world}), m)
    observed = _round_turn(model, aligned.object2world, r_prev, opts.round_deg)
    after = cur.with_poses({m: observed}, manipulated=m, hand=hand, path=f"<observed step {k}>")
    cleaned, grasp = observed, None
    problem = "; ".join(p for p in (None if verdict.confirmed else "not confirmed by the cameras: "
                                    + "; ".join(verdict.contradictions),
                                    turn_guess(tied, fit, r_prev, chosen_by)) if p) or None
    unsure = (0.0, 0.0)
    try:
        step = recognize(cur, after, m)
        cleaned = step.cleanup.cleaned_from_observed(observed)
        grasp = getattr(step.grasp, "name", None)
        after = cur.with_poses({m: cleaned}, manipulated=m, hand=hand, path=after.path)
        cov = fit_covariance(model, fit.object2world, pts, nrm, eyes, opts.inlier_mm + 2.0 * noise)
        unsure = free_uncertainty(cov, step.cleanup.freedom, [cleaned[:3, :3] @ a for a in models.axes(m)])
        problem = "; ".join(p for p in (problem, doubt_of_freedom(*unsure, opts.confirm)) if p) or None
    except RecognitionError as exc:
        problem = "; ".join(p for p in (problem, str(exc)) if p)
    log.info("step %d: %s moved (frames %d-%d), %d points, inliers %.2f, rms %.2f mm", k, m, seg.first,
             seg.last, len(pts), fit.inliers, fit.rms)
    # the chosen pose first, then the others that fit as well (a symmetric part)
    equal = (fit.object2world,) + tuple(f.object2world for f in tied if f is not fit)
    return after, ObservedStep(k, seg, m, votes, fit.object2world, aligned.angle_deg, observed, cleaned,
                               fit.inliers, fit.rms, fit.conflicts, len(pts), noise, sq, hand_frame,
                               grasp, problem, time.process_time() - t0, equal, chosen_by,
                               None if track is None else track.to_dict(), hand, verdict, unsure, centre)
