"""How well an observation did: its steps, poses and program against the truth
a recording carries (``truth/truth.json``) and the program the true world models
give. For benchmarks, tests and ``apo-kb demo --observe``; the observer itself
never sees the truth."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.poses import rotation_angle_deg
from ..reasoning.recognition import recognize_steps
from ..robot.grasp import grasp_chooser
from ..robot.program import step_program
from ..robot.renderers import commands_json
from ..robot.waypoints import pose_from_json
from .observed_step import NOT_SEEN
from .registration import pose_error, surface_model, symmetry_axes

__all__ = ["Evaluation", "evaluate", "same_program"]


def _significant(commands, mm, deg):
    """The commands without the motions that move the tool and the object by less
    than ``mm`` and ``deg`` (a 0.9-degree turn is within 1 degree of none)."""
    out, last = [], None
    for c in commands:
        if c["command"] in ("move", "rotate") and last is not None and c.get("tcp") and last.get("tcp"):
            small = True
            for key in ("tcp", "object"):
                p, q = pose_from_json(c[key]), pose_from_json(last[key])
                small &= (np.linalg.norm(p[:3, 3] - q[:3, 3]) <= mm
                          and rotation_angle_deg(p[:3, :3].T @ q[:3, :3]) <= deg)
            if small:
                continue
        out.append(c)
        last = c
    return out


def same_program(a, b, mm: float = 1.0, deg: float = 1.0) -> tuple[bool, bool]:
    """``(equal, equal in positions)`` of two steps' commands (contract JSON):
    the same commands once motions smaller than ``mm`` and ``deg`` are left out,
    every tool-centre-point and object position within ``mm``, and (for
    ``equal``) every orientation within ``deg``."""
    a, b = _significant(a, mm, deg), _significant(b, mm, deg)
    if [c["command"] for c in a] != [c["command"] for c in b]:
        return False, False
    exact = positions = True
    for x, y in zip(a, b):
        for key in ("tcp", "object"):
            if (x.get(key) is None) != (y.get(key) is None):
                return False, False
            if x.get(key) is None:
                continue
            px, py = pose_from_json(x[key]), pose_from_json(y[key])
            if np.linalg.norm(px[:3, 3] - py[:3, 3]) > mm:
                positions = exact = False
            if rotation_angle_deg(px[:3, :3].T @ py[:3, :3]) > deg:
                exact = False
    return exact, positions


@dataclass
class Evaluation:
    """One observed recording against its truth.

    Attributes
    ----------
    steps, found, identified : int
        Steps in the truth, found by the observer, with the right moved object.
    frame_error : int
        Largest error of a step's first or last frame.
    fit_mm, fit_deg, pose_mm, pose_deg : float
        Largest pose errors as registered and after the clean-up, modulo
        symmetry, of the steps whose moved object was seen where it arrived.
    same_models, program, program_positions : int
        Steps whose relation, models and grasp, whose program, and whose program's
        positions equal the truth's.
    reported : int
        Steps the observer marked with a problem (its exit status 4).
    hands : list of float
        For each step whose hand was seen, how far the point it held the part
        at lies from the tool's point at release in the truth (mm).
    """

    steps: int
    found: int
    identified: int = 0
    frame_error: int = 0
    fit_mm: float = 0.0
    fit_deg: float = 0.0
    pose_mm: float = 0.0
    pose_deg: float = 0.0
    same_models: int = 0
    program: int = 0
    program_positions: int = 0
    reported: int = 0
    hands: list = field(default_factory=list)

    @property
    def all_equal(self) -> bool:
        return self.found == self.steps == self.identified == self.same_models == self.program

    @property
    def silent_failure(self) -> bool:
        """The observation says nothing is wrong (no step marked, exit 0), and
        its world or program differs from the truth: a step missed or given the
        wrong object, a pose off by more than 1 mm or 1 degree modulo the
        part's symmetry, or a program not equal to the true one."""
        wrong = not self.all_equal or self.pose_mm > 1.0 or self.pose_deg > 1.0
        return self.reported == 0 and wrong


def _programs(worlds, kb, gripper):
    steps = recognize_steps(worlds, kb, grasp_chooser(gripper))
    return steps, [commands_json(step_program(s, kb, gripper)) for s in steps]


def evaluate(truth: dict, worlds, observed, true_worlds, kb, gripper=None) -> Evaluation:
    """Compare an observation (its ``worlds`` and ObservedStep list) with the
    recording's ``truth`` and the program of ``true_worlds``."""
    ev = Evaluation(len(truth["steps"]), len(observed))
    models = {}
    for s, ts in zip(observed, truth["steps"]):
        ev.frame_error = max(ev.frame_error, abs(s.segment.first - ts["first_frame"]),
                             abs(s.segment.last - ts["last_frame"]))
        if s.manipulated != ts["manipulated"]:
            continue
        ev.identified += 1
        if s.hand_at is not None and ts.get("hand_at_release") is not None:
            ev.hands.append(float(np.linalg.norm(np.asarray(s.hand_at, float) - ts["hand_at_release"])))
        if s.chosen_by == NOT_SEEN:   # no pose to compare: the step says so
            continue
        if s.manipulated not in models:
            b = true_worlds[0].objects[s.manipulated].body
            m = surface_model(b.vertices, b.triangles)
            models[s.manipulated] = (m, symmetry_axes(m))
        m, axes = models[s.manipulated]
        t = np.array(truth["states"][s.index][s.manipulated])
        fix = s.cleaned2world @ np.linalg.inv(s.fitted2world)
        for key, pose, equal in (("fit", s.fitted2world, s.equal_fits),
                                 ("pose", s.cleaned2world, [fix @ f for f in s.equal_fits])):
            mm, deg = pose_error(m, pose, t, equal, axes)
            setattr(ev, f"{key}_mm", max(getattr(ev, f"{key}_mm"), mm))
            setattr(ev, f"{key}_deg", max(getattr(ev, f"{key}_deg"), deg))
    ev.reported = sum(1 for s in observed if s.problem)
    if len(observed) == ev.steps and not ev.reported:
        o_steps, o_prog = _programs(worlds, kb, gripper)
        t_steps, t_prog = _programs(true_worlds, kb, gripper)
        for a, b, pa, pb in zip(o_steps, t_steps, o_prog, t_prog):
            ev.same_models += (a.end.relation.name == b.end.relation.name and a.models == b.models
                               and getattr(a.grasp, "name", None) == getattr(b.grasp, "name", None))
            exact, positions = same_program(pa, pb)
            ev.program += exact
            ev.program_positions += positions
    return ev
