"""What the observer found in one step: the moved object, its poses as fitted,
aligned and cleaned up, how they were chosen and confirmed, and the step's
problem; written to ``observation.json``.

Imports inside functions: the program's renderers pull in the robot package,
which a knowledge query must not pay for."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import json_rounded

__all__ = ["NOT_SEEN", "ObservedStep"]

#: ``chosen_by`` of a step whose moved object no camera saw where it arrived.
NOT_SEEN = "not seen"


@dataclass
class ObservedStep:
    """What the observer found in one step (all lengths in the world's unit).

    The poses: ``fitted2world`` as registered, ``observed2world`` after the
    orientation clean-up (``aligned_deg``), ``cleaned2world`` after the
    recognition's translation clean-up (the pose written to the scene).
    ``equal_fits`` are the registered poses that explain the points as well
    (the chosen one first): a symmetric part's equivalents; ``chosen_by`` what
    chose among them: ``"motion"`` (the part followed through the frames),
    ``"hand"`` (the observed hand near a grasp), ``"least turn (why the frames
    could not tell)"``, ``"only fit"``; ``followed`` how the part was followed
    (:meth:`apo_kb.observation.tracking.Track.to_dict`), None where it was not.
    ``hand`` is the superquadric of the hand cut at the wrist, ``hand_at``
    where it touched the part (the scene's ``hand:``). ``confirmation`` is
    every camera's verdict on the pose written
    (:class:`apo_kb.observation.confirmation.Confirmation`); a pose they
    contradict is the step's ``problem``. ``free_uncertainty`` is three
    standard deviations (degrees, mm) of the fit in the twists the contacts
    leave free (:func:`apo_kb.observation.confirmation.free_uncertainty`);
    past ``ObserveOptions.confirm``'s limits it is a problem too.
    ``arrived_at`` is the median of the points that arrived in the step (all
    cameras), None where none did. A step whose moved object was not seen
    where it arrived (``chosen_by`` is ``NOT_SEEN``) keeps its pose from
    before, and says so in its problem.
    """

    index: int
    segment: object
    manipulated: str
    votes: dict
    fitted2world: np.ndarray
    aligned_deg: float
    observed2world: np.ndarray
    cleaned2world: np.ndarray
    inliers: float
    rms: float
    conflicts: float
    points: int
    noise_mm: float
    hand: object = None
    hand_frame: int | None = None
    grasp: str | None = None
    problem: str | None = None
    seconds: float = 0.0
    equal_fits: tuple = ()
    chosen_by: str = "only fit"
    followed: dict | None = None
    hand_at: np.ndarray | None = None
    confirmation: object = None
    free_uncertainty: tuple = (0.0, 0.0)
    arrived_at: np.ndarray | None = None

    @property
    def cleanup_mm(self) -> float:
        """How far the recognition's clean-up moved the observed pose."""
        return float(np.linalg.norm(self.cleaned2world[:3, 3] - self.observed2world[:3, 3]))

    def to_dict(self) -> dict:
        from ..robot.renderers import pose_json
        return {"step": self.index, **self.segment.to_dict(), "manipulated": self.manipulated,
                "votes": self.votes, "fitted_pose": pose_json(self.fitted2world),
                "aligned_deg": json_rounded(self.aligned_deg), "observed_pose": pose_json(self.observed2world),
                "cleaned_pose": pose_json(self.cleaned2world),
                "cleanup_mm": json_rounded(self.cleanup_mm),
                "fit": {"inliers": json_rounded(self.inliers), "rms": json_rounded(self.rms),
                        "conflicts": json_rounded(self.conflicts), "alternatives": len(self.equal_fits),
                        "points": self.points},
                "chosen_by": self.chosen_by, "followed": self.followed,
                "equal_fits": [pose_json(self.cleaned2world @ np.linalg.inv(self.fitted2world) @ f)
                               for f in self.equal_fits],
                "depth_noise_mm": json_rounded(self.noise_mm),
                "hand": None if self.hand is None else dict(self.hand.to_dict(), frame=self.hand_frame,
                                                            holds_at=json_rounded(self.hand_at)),
                "confirmation": None if self.confirmation is None else self.confirmation.to_dict(),
                # None: the points leave it open altogether
                "free_uncertainty": dict(zip(("turn_deg", "shift_mm"), (
                    json_rounded(v) if np.isfinite(v) else None for v in self.free_uncertainty))),
                "arrived_at": None if self.arrived_at is None else json_rounded(self.arrived_at),
                "grasp": self.grasp, "problem": self.problem, "seconds": json_rounded(self.seconds)}
