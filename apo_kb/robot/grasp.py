"""Grasp choice: the first grasp whose fingers close on the part and whose
gripper sweep to the approach point is free.

The object's grasps are sorted by the distance of the observed hand position
from each grasp's approach ray (000 section 4.5: the hand sits behind the grasp
point, on the side the gripper comes from), or, without one, from the highest
down. A grasp whose fingers would close past the part (a grasp point beside it)
is refused first: each finger's stroke, the hull of the finger at the grasp's
opening and at the grasp point, must meet the part; so is one whose open
gripper, coming down to the grasp point, cuts into the part itself (an
opening narrower than the part where the fingers come down, a palm below its
top). For each other, the gripper
(a two-finger model with real dimensions, :class:`Gripper`) is placed at the grasp
with the object at its final pose and swept to the approach position. The sweep
is a pure translation, and the sweep of a convex body under a translation is
exactly the convex hull of its two placements, so each of the gripper's convex
parts (two fingers, the palm) becomes one hull; their union is intersected with
every environmental object near the path (manifold3d). The first grasp with no
intersection deeper than touching is used; if none is free, the error names
every grasp and what blocks it (or which finger misses).
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import manifold3d as mf
import numpy as np

from ..errors import NoFreeGraspError
from ..geometry.vectors import perpendicular_to_vector
from ..knowledge.model import Gripper
from ..tolerances import mm_per_unit
from .collisions import blocking, gripper_parts

__all__ = ["choose_grasp", "grasp_frame", "grasp_chooser", "tcp_in_object", "hand_distance", "missed_sides",
           "cuts_part", "GraspVerdict"]


class GraspVerdict(NamedTuple):
    """What grasp choice found for one grasp: the objects its gripper's sweep
    cuts into, those it passes within ``GRASP_ROOM_MM`` of, the fingers
    (``"+x"``, ``"-x"``) that close on nothing of the part, and whether the
    open gripper's way to the grasp point cuts into the part itself."""

    name: str
    blocked: list
    near: list
    missed: tuple = ()
    cuts_part: bool = False
    #: What stops the cell's arm with this grasp (the arm check, :func:`apo_kb.check_arm`).
    arm: str = ""

    def reason(self) -> str:
        """Why the grasp was not taken (empty for a free one)."""
        if self.arm:
            return f"grasp {self.name}: the arm cannot do it: {self.arm}"
        if self.cuts_part:
            return (f"grasp {self.name} cuts into the part: the open gripper comes down through it "
                    f"(an opening narrower than the part where the fingers pass, or the palm below its top)")
        if self.missed:
            fingers = " and ".join(self.missed) + (" fingers miss" if len(self.missed) > 1 else " finger misses")
            return f"grasp {self.name} closes on nothing: its {fingers} the part"
        return f"grasp {self.name} is blocked by {', '.join(self.blocked)}" if self.blocked else ""


def grasp_name(grasps, g) -> str:
    """How reports name grasp ``g`` of the object's ``grasps``: its name, or ``#k``."""
    return g.name or f"#{grasps.index(g)}"


def hand_distance(grasp, object2world, hand) -> float:
    """Distance of the observed hand (3,) from the grasp's approach ray: the
    half-line from the grasp point (world) along its approach direction."""
    t = np.asarray(object2world, float)
    p = t[:3, :3] @ grasp.position + t[:3, 3]
    a = t[:3, :3] @ grasp.approach
    d = np.asarray(hand, float) - p
    along = max(0.0, float(d @ a))
    return float(np.linalg.norm(d - along * a))


def tcp_in_object(grasp) -> np.ndarray:
    """The tool centre point's pose (4, 4) in the object's frame at ``grasp``:
    origin the grasp point, z from the palm toward the fingertips (against the
    grasp's approach direction), x along the closing direction."""
    rot, origin = grasp_frame(grasp, np.eye(4))
    t = np.eye(4)
    # grasp_frame's z points toward the palm; the TCP's toward the fingertips.
    t[:3, :3] = rot @ np.diag([1.0, -1.0, -1.0])
    t[:3, 3] = origin
    return t


def grasp_frame(grasp, object2world):
    """World rotation (3, 3; columns closing, side, approach) and origin of a grasp."""
    r = object2world[:3, :3]
    z = r @ grasp.approach
    z = z / np.linalg.norm(z)
    x = r @ (grasp.closing if grasp.closing is not None else perpendicular_to_vector(grasp.approach))
    x = x - (x @ z) * z
    x = x / np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1), r @ grasp.position + object2world[:3, 3]


def _sweep(gripper, grasp, object2world, shift, scale):
    rot, origin = grasp_frame(grasp, object2world)
    opening = grasp.opening if grasp.opening is not None else gripper.default_opening * scale
    parts = []
    for corners in gripper_parts(gripper, opening, scale):
        world = corners @ rot.T + origin
        pts = np.vstack([world, world + shift])
        parts.append(mf.Manifold.hull_points(pts.tolist()))
    out = parts[0]
    for p in parts[1:]:
        out = out + p
    return out


#: An overlap of the part's solid below this cube (mm) is a graze, not a meeting:
#: a finger that only grazes the part misses it, an open finger that grazes it
#: does not cut into it.
GRAZE_MM = 1e-2


def missed_sides(gripper, grasp, obj, scale) -> list[str]:
    """The fingers of ``grasp`` that close on nothing of ``obj`` (at its pose in
    its world): ``"+x"`` or ``"-x"`` (the closing direction's sense) for each
    finger whose stroke, from the grasp's opening to the grasp point, meets none
    of the part. A grasp point beside the part, or above a part lying low, is
    one the fingers close past: the step would lift nothing."""
    rot, origin = grasp_frame(grasp, obj.object2world)
    opening = grasp.opening if grasp.opening is not None else gripper.default_opening * scale
    eps = (GRAZE_MM * scale) ** 3
    out = []
    for side, open_, shut in zip(("+x", "-x"), gripper_parts(gripper, opening, scale)[:2],
                                 gripper_parts(gripper, 0.0, scale)[:2]):
        stroke = mf.Manifold.hull_points((np.vstack([open_, shut]) @ rot.T + origin).tolist())
        if (stroke ^ obj.solid).volume() <= eps:
            out.append(side)
    return out


def cuts_part(gripper, grasp, obj, pre: float, scale) -> bool:
    """Whether the gripper, open at the grasp's opening, cuts into ``obj`` on its
    way from ``pre`` (scene units) out along the grasp's approach to the grasp
    point. A grasp only the part's own solid blocks is not one a robot can take:
    the fingers would come down into the part (or the palm onto it)."""
    rot, _ = grasp_frame(grasp, obj.object2world)
    sweep = _sweep(gripper, grasp, obj.object2world, rot[:, 2] * pre, scale)
    return (sweep ^ obj.solid).volume() > (GRAZE_MM * scale) ** 3


#: A grasp has room when its gripper, this much larger all round, is still free (mm).
GRASP_ROOM_MM = 1.0


def _inflated(gripper, margin: float):
    """The gripper with every box ``margin`` larger on each side."""
    return replace(gripper, finger_thickness=gripper.finger_thickness + 2 * margin,
                   finger_width=gripper.finger_width + 2 * margin, finger_length=gripper.finger_length + 2 * margin,
                   tip_depth=gripper.tip_depth + margin, palm=tuple(x + 2 * margin for x in gripper.palm))


def choose_grasp(world, manipulated: str, final_position, approach_position, hand=None,
                 gripper=None, scale: float = 1.0, start=None, exclude=None):
    """The first grasp (nearest the hand, else highest) whose fingers close on
    the part (:func:`missed_sides`), whose open gripper comes down to it
    without cutting into the part (:func:`cuts_part`) and whose sweeps are free, preferring one
    with room: free also for a gripper ``GRASP_ROOM_MM`` larger all round.

    Parameters
    ----------
    world : World
        The state after the step (the object at its final pose).
    manipulated : str
    final_position, approach_position : (3,) float
        The object's final and approach positions; the sweep is their difference.
    hand : (3,) float, optional
        The observed hand position.
    start : (World, float), optional
        The state before the step and the pre-grasp distance: the gripper's
        approach to the grasp where the object waits must be free too.
    exclude : dict, optional
        Grasp name -> why the cell's arm cannot take it (the arm check): not tried.

    Returns
    -------
    grasp : Grasp
    report : list of GraspVerdict

    Raises
    ------
    NoFreeGraspError
        For an object without grasps, or when every grasp is blocked, cuts
        into the part or closes on nothing.
    """
    gripper = gripper or Gripper()
    obj = world.objects[manipulated]
    if not obj.grasps:
        raise NoFreeGraspError(f"{manipulated} has no grasp points; add grasps: to it in the scene")
    t = obj.object2world.copy()
    t[:3, 3] = np.asarray(final_position, float)

    if hand is not None:
        order = sorted(obj.grasps, key=lambda g: hand_distance(g, t, hand))
    else:
        order = sorted(obj.grasps, key=lambda g: -float((t[:3, :3] @ g.position + t[:3, 3])[2]))
    shift = np.asarray(approach_position, float) - np.asarray(final_position, float)
    report, fallback = [], None
    exclude = exclude or {}
    for g in order:
        name = grasp_name(obj.grasps, g)
        v = (GraspVerdict(name, [], [], arm=exclude[name]) if name in exclude else
             _verdict(name, g, world, manipulated, t, shift, gripper, scale, start))
        report.append(v)
        if v.reason():
            continue
        if not v.near:
            return g, report
        fallback = fallback or g
    if fallback is not None:
        return fallback, report
    raise NoFreeGraspError(f"no free grasp for {manipulated}: " + "; ".join(v.reason() for v in report))


def _verdict(name, g, world, manipulated, t, shift, gripper, scale, start) -> GraspVerdict:
    """What grasp choice finds for grasp ``g`` with the part at ``t`` (4, 4)
    and its approach ``shift`` (3,) from there."""
    obj = world.objects[manipulated]
    pre = start[1] if start is not None else 0.0
    missed = missed_sides(gripper, g, obj, scale)
    if missed or cuts_part(gripper, g, obj, pre, scale):
        return GraspVerdict(name, [], [], tuple(missed), not missed)
    blocked = blocking(world, _sweep(gripper, g, t, shift, scale), exclude=(manipulated,))
    if start is not None:
        before, pre = start
        t0 = before.objects[manipulated].object2world
        lift = t0[:3, :3] @ g.approach * pre
        blocked += [b for b in blocking(before, _sweep(gripper, g, t0, lift, scale), exclude=(manipulated,))
                    if b not in blocked]
    # A free grasp whose fingers only graze something (a finger sliding over the
    # castle's top while the block is pushed against its side) is kept for last.
    roomy = _inflated(gripper, GRASP_ROOM_MM)
    near = [] if blocked else blocking(world, _sweep(roomy, g, t, shift, scale), exclude=(manipulated,))
    return GraspVerdict(name, blocked, near)


def grasp_chooser(gripper=None, exclude=None):
    """The grasp choice of a recognised step, for :func:`recognize_step`:
    ``choose(step, final_position, approach_position) -> Grasp``, which also
    keeps the per-grasp report on the step; ``exclude`` as :func:`choose_grasp`'s."""
    gripper = gripper or Gripper()

    def choose(step, final_position, approach_position):
        g, report = choose_grasp(step.after, step.manipulated, final_position, approach_position,
                                 hand=step.after.hand, gripper=gripper,
                                 scale=1.0 / mm_per_unit(step.after.unit),
                                 start=(step.before, step.settings.grasp_clearance), exclude=exclude)
        step.grasp_report = report
        return g

    return choose
