"""The arm's joint branch through a step's poses: where the executor starts
each piece of a step, and the joint angles at every waypoint.

One planner for the executor (:mod:`apo_kb.simulation.execute`) and the arm
check made with the program (:mod:`apo_kb.simulation.arm_check`): what is
checked is what is executed.

A step is cut at each turn of the open hand about its own tool axis (a
screw's turn back between regrasps); for each piece the hand's turn about the
tool axis (0 or 180 degrees: the fingers are symmetric, both are the same
grasp) and the joint angles at its start are chosen so that every waypoint
follows from the one before within the joint limits: the wrist's 340 degrees
reach a piece's turns from one start and not from another. The open hand's
turn itself is made in joint space, mostly by the wrist, whichever way
reaches the next piece's start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import PlanningError
from ..robot.waypoints import arc, helix, line, pieces, pose_from_json

__all__ = ["BranchPlan", "plan_branches", "recovery_paths", "LINE_STEP_MM", "TURN_STEP_DEG", "SAFE_CLEARANCE_MM"]

#: Waypoint spacing of straight lines (mm) and turns (degrees).
LINE_STEP_MM = 2.0
TURN_STEP_DEG = 3.0
#: How far above everything the way to a step's first pose runs, mm.
SAFE_CLEARANCE_MM = 50.0


@dataclass
class BranchPlan:
    """The joint branch of one step.

    Attributes
    ----------
    starts : dict
        Command index -> ``(flip (4, 4), joint angles (n,), TCP pose (4, 4))``
        where a piece starts.
    waypoints : list of (int, (4, 4) float, (n,) float)
        Each waypoint's command index, TCP pose (flipped: the pose the arm
        takes) and joint angles, in order.
    """

    starts: dict = field(default_factory=dict)
    waypoints: list = field(default_factory=list)
    #: Index in ``waypoints`` of each piece's first waypoint -> the piece's start angles.
    breaks: dict = field(default_factory=dict)


def plan_branches(robot, commands, safe_height: float, mm: float, line_step_mm: float = LINE_STEP_MM,
                  turn_step_deg: float = TURN_STEP_DEG, quick: bool = False, accept=None) -> BranchPlan:
    """The branch of a step's ``commands`` (their JSON form) for ``robot``
    (:class:`~apo_kb.simulation.robot.Robot`); ``safe_height`` (scene units)
    the height a step's first pose is come down to from, ``mm`` scene units a
    millimetre; waypoints ``line_step_mm`` and ``turn_step_deg`` apart; with
    ``quick``, each waypoint's angles by Newton steps from the last
    (:meth:`~apo_kb.simulation.robot.Robot.ik_near`), not the executor's solve;
    ``accept(q_before, q, tcp)`` raises PlanningError for a waypoint the arm
    must not take (a link in an object), and the next start is tried.

    Raises
    ------
    PlanningError
        When no start of a piece reaches all its waypoints within the joint
        limits; the message names the command and the pose.
    """
    half = np.diag([-1.0, -1.0, 1.0, 1.0])
    plan, tcp, q_end = BranchPlan(), None, None
    for start, stop in pieces(commands):
        seeds = _seeds(robot, q_end)
        problem = None
        for flip in (np.eye(4), half):
            piece = commands[start:stop]
            turn = piece[0]["command"] == "rotate" and start > 0
            offset = start + 1 if turn else start
            poses, first, end = _nominal_path(piece[1:] if turn else piece,
                                              pose_from_json(piece[0]["tcp"]) if turn else tcp, flip,
                                              safe_height, mm, line_step_mm, turn_step_deg)
            if first is None:
                break
            # the piece's start nearest where the last piece ended first: the
            # first start that reaches every waypoint is the nearest that does
            starts = []
            for seed in seeds:
                try:
                    q0 = robot.ik(first, seed)
                except PlanningError as exc:
                    problem = _located(exc, commands, offset + poses[0][0] if poses else start)
                    continue
                starts.append((0.0 if q_end is None else float(np.abs(q0 - q_end).sum()), len(starts), q0))
            reached = None
            for _, _, q0 in sorted(starts, key=lambda x: x[:2]):
                at, q, qs = start, q0, []
                try:
                    for k, t in poses:
                        at = offset + k
                        before, q = q, robot.ik_near(t, q) if quick else robot.ik(t, q, strict=True)
                        if accept is not None:
                            accept(before, q, t)
                        qs.append(q)
                except PlanningError as exc:
                    problem = _located(exc, commands, at)
                    continue
                reached = (q0, qs)
                break
            if reached is not None:
                q0, qs = reached
                q_end = qs[-1] if qs else q0
                plan.starts[start] = (flip, q0, first)
                plan.breaks[len(plan.waypoints)] = q0
                plan.waypoints += [(offset + k, t, q) for (k, t), q in zip(poses, qs)]
                break
        else:
            raise problem
        tcp = end if end is not None else tcp
    return plan


def recovery_paths(robot, commands, plan, mm: float, line_step_mm: float = LINE_STEP_MM,
                   turn_step_deg: float = TURN_STEP_DEG, accept=None) -> dict:
    """The joint angles through each recovery (``on_failure``) of a step's
    ``commands``, on ``plan`` (their :func:`plan_branches`): command index ->
    a list, one entry a command of its recovery, of its waypoints' angles
    ((n,) float each; empty for a command that does not move the arm).

    A recovery's poses are made from where its command starts, as the path
    check reads them: each is walked from the joint angles the command starts
    with, on its piece's hand turn, and so is the command tried again after it.

    Raises
    ------
    PlanningError
        Naming the command, the recovery's command and the pose that stops the arm.
    """
    last, out = {}, {}
    for k, t, q in plan.waypoints:
        last[k] = (t, q)
    for k, c in enumerate(commands):
        recovery = (c.get("on_failure") or {}).get("commands") or []
        if not recovery:
            continue
        before = [i for i in last if i < k]
        if not before:   # before the first motion the arm's state is the cell's
            continue
        flip = plan.starts[max(s for s in plan.starts if s <= k)][0]
        tcp, q = last[max(before)]
        poses, _, _ = _nominal_path([*recovery, c], tcp @ flip, flip, 0.0, mm, line_step_mm, turn_step_deg)
        paths = [[] for _ in recovery]
        try:
            for i, t in poses:
                before_q, q = q, robot.ik_near(t, q)
                if accept is not None:
                    accept(before_q, q, t)
                if i < len(recovery):
                    paths[i].append(q)
        except PlanningError as exc:
            what = recovery[i] if i < len(recovery) else c
            again = f"its recovery's command {i + 1} ({what['command']})" if i < len(recovery) else "it again"
            raise PlanningError(f"command {k + 1} ({c['command']} in {c['section']}), {again}: {exc}") from None
        out[k] = paths
    return out


def _located(exc, commands, k) -> PlanningError:
    c = commands[k]
    return PlanningError(f"command {k + 1} ({c['command']} in {c['section']}): {exc}")


def _seeds(robot, q_end):
    """Starting angles for a piece: the rest pose (first piece), or the end of
    the piece before with the wrist anywhere in its range."""
    wrist = np.eye(len(robot.rest))[-1]
    if q_end is None:
        return [robot.rest + wrist * a for a in (0.0, -math.pi / 2, math.pi / 2, -math.pi, math.pi)]
    lo, hi = robot.lower[-1], robot.upper[-1]
    return [q_end + wrist * (a - q_end[-1]) for a in np.linspace(lo + 0.05, hi - 0.05, 9)]


def _nominal_path(commands, tcp, flip, safe_height, mm, step_mm, step_deg):
    """The waypoints of ``commands`` as the program states them, starting at
    nominal TCP pose ``tcp`` (None: above the first pose, at the safe height):
    ``(poses, first pose, nominal end pose)``, flipped by ``flip``; each
    waypoint ``(index in commands, pose)``."""
    first, out = None, []
    cur = None if tcp is None else tcp @ flip
    if cur is not None:
        first = cur
    for k, c in enumerate(commands):
        if c.get("tcp") is None:
            continue
        target = pose_from_json(c["tcp"]) @ flip
        op = c["command"]
        if cur is None:
            first = target.copy()
            first[2, 3] = max(target[2, 3], safe_height)
            way = line(first, target, step_mm * mm, step_deg)
        elif op == "rotate":
            way = arc(cur, np.asarray(c["centre"], float), target, step_deg)
        elif op == "screw":
            way = helix(cur, c, step_deg)
            target = way[-1]
        else:
            way = line(cur, target, step_mm * mm, step_deg)
        out += [(k, t) for t in way]
        cur = target
    return out, first, None if cur is None else cur @ flip
