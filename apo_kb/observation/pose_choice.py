"""Which of the poses that fit a symmetric part's end equally well the person
made: the one the motion followed (:mod:`apo_kb.observation.tracking`), else
the one nearest the observed hand, else the least turn, and what the least
turn leaves to chance."""

from __future__ import annotations

import logging

import numpy as np

from ..geometry.poses import rotation_angle_deg, rotvec_from_matrix
from ..robot.grasp import hand_distance
from .tracking import MAX_END_TURN_DEG, MAX_STEP_SHARE, MIN_SEEN_SHARE, NEAR_END, Track

__all__ = ["decide_pose", "differ_in_turn", "motion_choice", "turn_guess"]

log = logging.getLogger("apo_kb.observation")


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


#: Two poses that fit equally well and turn the part from before within this of
#: each other, deg: the least motion does not choose between them (the bar turned
#: a quarter either way about the vertical).
TIED_TURN_DEG = 10.0


def turn_guess(tied, chosen, r_prev, chosen_by: str) -> str | None:
    """What the least turn left to chance, as a step's problem, or None.

    Parameters
    ----------
    tied : list of Fit
        The poses that fit the end equally well, ``chosen`` among them.
    chosen : Fit
        The one :func:`decide_pose` took.
    r_prev : (3, 3) float
        The part's orientation before the step.
    chosen_by : str
        What chose it; only a "least turn" can be a guess.

    Where the frames could not tell, and another of the poses turns the part
    from before by as little (within ``TIED_TURN_DEG``), which way the person
    turned it is a coin's toss: the program may make a turn they did not.
    """
    if not chosen_by.startswith("least turn"):
        return None

    def turn(pose):
        return rotvec_from_matrix(np.asarray(pose, float)[:3, :3] @ np.asarray(r_prev, float).T)

    mine = turn(chosen.object2world)
    rivals = [turn(f.object2world) for f in tied if f is not chosen
              and rotation_angle_deg(chosen.object2world[:3, :3].T @ f.object2world[:3, :3]) > 1.0]
    rivals = [r for r in rivals if np.degrees(np.linalg.norm(r)) < np.degrees(np.linalg.norm(mine)) + TIED_TURN_DEG]
    if not rivals:
        return None

    def said(v):
        deg = float(np.degrees(np.linalg.norm(v)))
        axis = v / np.linalg.norm(v) if deg > 1e-6 else np.array([0.0, 0.0, 1.0])
        return f"{deg:.0f} degrees about ({', '.join(f'{a:.2f}' for a in np.round(axis, 2) + 0.0)})"

    why = chosen_by.split(", then the cameras")[0][len("least turn"):].strip() or "(no frames to follow)"
    return (f"which way the part turned is a guess: it turned {said(mine)} or {said(rivals[0])} in the world, "
            f"and the frames could not tell {why}; the program makes the first")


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
