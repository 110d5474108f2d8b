"""Every motion of a step's program checked against the step's environment
before the program is emitted (python-fcl).

The gripper's three boxes and, while it is carried, the object are placed at
poses sampled along each command as a robot moves (docs/programs.md: straight
lines with the orientation turning uniformly, turns about the stated centre,
the screw's helix) at most :data:`PATH_STEP_MM` and :data:`PATH_STEP_DEG`
apart, and collided with every other object (python-fcl's bounding-volume
trees; a query costs microseconds where nothing is near). Where python-fcl
finds two bodies touching, manifold3d measures how deep: each piece of their
overlap's extent along its least principal axis (a slab's thickness, in any
orientation). Touching to :data:`PATH_CONTACT_MM` is contact and allowed;
deeper is a collision.

Where the step makes contact, contact is the point, so a carried object's
contacts with the objects it touched where it waited are not collisions from
the grasp to the end of the first motion that takes it away, nor its contacts
with the objects it touches at the end anywhere in the recognised task models'
sections (the guarded moves that end there, the insertions along the
relation's free direction, the screw in its thread).

python-fcl (about 5 MB) is imported when a check starts, not with
``import apo_kb``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import manifold3d as mf
import numpy as np

from ..errors import PlanningError
from ..tolerances import mm_per_unit
from ..geometry.bvh import bvh_model
from .collisions import gripper_parts_tcp
from .waypoints import helix

__all__ = ["PathCollision", "PathScene", "path_collisions", "check_paths", "poses_along",
           "PATH_STEP_MM", "PATH_STEP_DEG", "PATH_CONTACT_MM"]

log = logging.getLogger("apo_kb.robot")

#: Most the sampled poses of a motion are apart: mm of travel and degrees of turn.
PATH_STEP_MM = 1.0
PATH_STEP_DEG = 2.0
#: Deepest touch (mm) that is contact rather than collision.
PATH_CONTACT_MM = 0.5


@dataclass(frozen=True)
class PathCollision:
    """A sampled pose of a command where a moving body cuts into an object.

    Attributes
    ----------
    command : int
        The command's index in the step's program (0-based).
    op, section : str
        The command's primitive and section.
    body : str
        ``gripper`` or the carried object's id.
    obstacle : str
        The object it cuts into.
    depth : float
        How deep, in the scene's unit.
    at : (3,) float
        The tool centre point's position there.
    unit : str
        The scene's length unit.
    """

    command: int
    op: str
    section: str
    body: str
    obstacle: str
    depth: float
    at: tuple
    unit: str = "mm"

    def __str__(self) -> str:
        p = ", ".join(f"{x:.1f}" for x in self.at)
        return (f"command {self.command + 1} ({self.op} in {self.section}): the {self.body} cuts "
                f"{self.depth:.2f} {self.unit} into {self.obstacle} with the tool centre point at ({p})")


def check_paths(commands, step, gripper) -> None:
    """Raise :class:`~apo_kb.errors.PlanningError` naming the first command
    that collides, its deepest pose and what it cuts into; nothing if every
    motion is free."""
    found = path_collisions(commands, step, gripper, first_only=True)
    if found:
        worst = max(found, key=lambda f: f.depth)
        raise PlanningError(f"no collision-free program for {step.manipulated}: {worst}")


def path_collisions(commands, step, gripper, first_only: bool = False) -> list[PathCollision]:
    """The collisions of every motion of ``commands`` (the step's program,
    :class:`~apo_kb.robot.program.Command` list), in command order."""
    opening = next((c.args["opening"] for c in commands if c.op == "release" and "opening" in c.args),
                   gripper.default_opening / mm_per_unit(step.after.unit))
    scene = PathScene(step, gripper, opening)
    out: list[PathCollision] = []
    tcp, lift_until = None, -1
    for k, c in enumerate(commands):
        if c.op == "grasp":
            lift_until = next((j for j in range(k + 1, len(commands)) if commands[j].tcp is not None), k)
        allowed = set()
        if k <= lift_until:
            allowed |= scene.waited_on
        if c.section in scene.place_sections:
            allowed |= scene.ends_on
        if tcp is not None and c.tcp is not None and (c.op == "screw" or not np.allclose(c.tcp, tcp)):
            rel = np.linalg.inv(c.tcp) @ c.obj if c.carried else None
            tcps = np.array(_samples(c, tcp, scene.step_length))
            for i, body, obstacle, depth in scene.collisions(tcps, rel, c.obj, allowed):
                out.append(PathCollision(k, c.op, c.section, body, obstacle, depth,
                                         tuple(float(x) for x in tcps[i, :3, 3]), step.after.unit))
            if first_only and out:
                return out
        if c.tcp is not None:
            tcp = c.tcp
    log.debug("%s: %d commands checked, %d collisions", step.manipulated, len(commands), len(out))
    return out


def _samples(c, tcp0, step_length: float) -> list[np.ndarray]:
    """TCP poses (4, 4) along command ``c`` from ``tcp0`` (not included) to
    ``c.tcp``, ``step_length`` (scene units) and :data:`PATH_STEP_DEG` apart."""
    if c.op == "screw":
        return helix(tcp0, c.args, PATH_STEP_DEG)
    return poses_along(tcp0, c.tcp, step_length, c.args.get("centre"))


def poses_along(t0, t1, step_length: float, centre=None) -> np.ndarray:
    """The poses (n, 4, 4) of :func:`~apo_kb.robot.waypoints.line` (``centre``
    None) or :func:`~apo_kb.robot.waypoints.arc` (turning about ``centre``
    (3,)), the orientations interpolated in one call (the simulator's
    waypoints take one call a pose, a millisecond each here)."""
    from scipy.spatial.transform import Rotation, Slerp  # heavy: import apo_kb must not pay for it
    rot = t1[:3, :3] @ t0[:3, :3].T
    turn = math.degrees(Rotation.from_matrix(rot).magnitude())
    if centre is None:
        travel = float(np.linalg.norm(t1[:3, 3] - t0[:3, 3])) / step_length
    else:   # the arc's length, the tool centre point's distance from the centre times the turn
        travel = float(np.linalg.norm(t0[:3, 3] - np.asarray(centre, float))) * math.radians(turn) / step_length
    n = max(1, math.ceil(max(travel, turn / PATH_STEP_DEG)))
    s = np.linspace(0.0, 1.0, n + 1)[1:]
    out = np.repeat(t0[None], n, axis=0)
    r = Slerp([0, 1], Rotation.from_matrix([np.eye(3), rot]))(s).as_matrix() if turn > 1e-9 else np.repeat(np.eye(3)[None], n, 0)
    out[:, :3, :3] = r @ t0[:3, :3]
    if centre is None:
        out[:, :3, 3] = t0[:3, 3] + s[:, None] * (t1[:3, 3] - t0[:3, 3])
    else:
        centre = np.asarray(centre, float)
        out[:, :3, 3] = centre + (r @ (t0[:3, 3] - centre))
    out[-1] = t1   # the end is the command's pose, not its rounding (a turn below 1e-9 degrees is none)
    return out


class PathScene:
    """The step's environment as python-fcl objects, and the moving bodies
    (the gripper's boxes with the fingers ``opening`` apart, the part); also
    the screw's cycles' check (:mod:`apo_kb.robot.program`)."""

    def __init__(self, step, gripper, opening: float):
        import fcl  # about 5 MB of C++: ``import apo_kb`` must not pay for it
        self.fcl = fcl
        scale = 1.0 / mm_per_unit(step.after.unit)
        self.step_length = PATH_STEP_MM * scale
        self.contact = PATH_CONTACT_MM * scale
        self.manipulated = step.manipulated
        self.waited_on = {c.environment for c in step.start.contacts}
        self.ends_on = {c.environment for c in step.end.contacts}
        self.place_sections = {a.model.id for a in step.arcs}
        self.objects = {o.id: o for o in step.after.objects.values()}
        self.placed = {oid: o.collision_model for oid, o in self.objects.items() if oid != step.manipulated}
        part = step.after.objects[step.manipulated]
        self.part = fcl.CollisionObject(bvh_model(part.body.vertices, part.body.triangles), fcl.Transform())
        self.part_world = step.before.objects[step.manipulated]
        self.part_corners = part.body.corners
        self.ids = sorted(self.placed)
        self.lows = np.array([self.objects[i].aabb[0] for i in self.ids]).reshape(-1, 3)
        self.highs = np.array([self.objects[i].aabb[1] for i in self.ids]).reshape(-1, 3)
        self.request = fcl.CollisionRequest()
        self.boxes = []
        for c in gripper_parts_tcp(gripper, opening, scale):
            lo, hi = c.min(axis=0), c.max(axis=0)
            self.boxes.append((c, (lo + hi) / 2.0, fcl.CollisionObject(fcl.Box(*(hi - lo)), fcl.Transform())))
        self.box_corners = np.array([c for c, _, _ in self.boxes])   # (boxes, 8, 3)

    def collisions(self, tcps, rel, obj_pose, allowed):
        """``(sample, body, obstacle, depth)`` of each collision at the TCP
        poses ``tcps`` (n, 4, 4) of one command; ``rel`` (4, 4) is the carried
        object in the TCP frame, or None (then the part at ``obj_pose`` is an
        obstacle of the gripper); contact with the objects ``allowed`` is no
        collision of the carried object."""
        out = self.gripper_collisions(tcps, obj_pose if rel is None else None)
        if rel is not None:
            out += self._part_collisions(tcps @ rel, allowed)
        return sorted(out, key=lambda x: x[0])

    def gripper_collisions(self, tcps, obj_pose=None, first: bool = False) -> list:
        """``(sample, "gripper", obstacle, depth)`` of the gripper at the TCP
        poses ``tcps`` (n, 4, 4) against the placed objects and, where
        ``obj_pose`` (4, 4) is given, the part there; only the first with
        ``first``."""
        fcl = self.fcl
        ids, lows, highs = self.ids, self.lows, self.highs
        if obj_pose is not None:
            w = self.part_corners @ obj_pose[:3, :3].T + obj_pose[:3, 3]
            ids = ids + [self.manipulated]
            lows, highs = np.vstack([lows, w.min(axis=0)]), np.vstack([highs, w.max(axis=0)])
            self.part.setTransform(fcl.Transform(obj_pose[:3, :3], obj_pose[:3, 3]))
        r, t = tcps[:, :3, :3], tcps[:, :3, 3]
        world = np.einsum("nij,bkj->nbki", r, self.box_corners) + t[:, None, None, :]
        near = _overlaps(world.min(axis=2), world.max(axis=2), lows, highs, self.contact)  # (n, boxes, objects)
        out = []
        for i in np.flatnonzero(near.any(axis=(1, 2))):
            hits = set()
            for b, j in zip(*np.nonzero(near[i])):
                if ids[j] in hits:
                    continue
                _, centre, box = self.boxes[b]
                box.setTransform(fcl.Transform(r[i], r[i] @ centre + t[i]))
                if fcl.collide(box, self._obstacle(ids[j]), self.request, fcl.CollisionResult()):
                    hits.add(ids[j])
            for oid in sorted(hits):
                other = self._solid(oid, obj_pose)
                depth = max(_depth(g, other) for g in self._gripper_solids(tcps[i]))
                if depth > self.contact:
                    out.append((int(i), "gripper", oid, depth))
                    if first:
                        return out
        return out

    def gripper_touches(self, tcp) -> bool:
        """Whether the gripper's boxes at TCP pose ``tcp`` (4, 4) may meet a
        placed object: a box's surface meets one's triangles, or a box lies
        within one's bounding box (inside a solid no surface meets). False
        means nothing is cut into, without a boolean."""
        fcl = self.fcl
        world = self.box_corners @ tcp[:3, :3].T + tcp[:3, 3]               # (boxes, 8, 3)
        lo, hi = world.min(axis=1), world.max(axis=1)
        near = _overlaps(lo[None], hi[None], self.lows, self.highs, 0.0)[0]  # (boxes, objects)
        for b, j in zip(*np.nonzero(near)):
            if (lo[b] >= self.lows[j]).all() and (hi[b] <= self.highs[j]).all():
                return True
            _, centre, box = self.boxes[b]
            box.setTransform(fcl.Transform(tcp[:3, :3], tcp[:3, :3] @ centre + tcp[:3, 3]))
            if fcl.collide(box, self.placed[self.ids[j]], self.request, fcl.CollisionResult()):
                return True
        return False

    def _part_collisions(self, poses, allowed) -> list:
        """``(sample, part id, obstacle, depth)`` of the carried part at
        ``poses`` (n, 4, 4) against the placed objects but ``allowed``."""
        fcl = self.fcl
        w = np.einsum("nij,kj->nki", poses[:, :3, :3], self.part_corners) + poses[:, None, :3, 3]
        near = _overlaps(w.min(axis=1)[:, None], w.max(axis=1)[:, None], self.lows, self.highs, self.contact)[:, 0]
        near[:, [k for k, oid in enumerate(self.ids) if oid in allowed]] = False
        out = []
        for i, j in zip(*np.nonzero(near)):
            self.part.setTransform(fcl.Transform(poses[i, :3, :3], poses[i, :3, 3]))
            if fcl.collide(self.part, self.placed[self.ids[j]], self.request, fcl.CollisionResult()):
                depth = _depth(self._part_solid(poses[i]), self.objects[self.ids[j]].solid)
                if depth > self.contact:
                    out.append((int(i), self.manipulated, self.ids[j], depth))
        return out

    def _obstacle(self, oid):
        return self.part if oid == self.manipulated else self.placed[oid]

    def _solid(self, oid, obj_pose):
        return self._part_solid(obj_pose) if oid == self.manipulated else self.objects[oid].solid

    def _part_solid(self, pose):
        t = pose @ np.linalg.inv(self.part_world.object2world)
        return self.part_world.solid.transform(t[:3, :4].tolist())

    def _gripper_solids(self, tcp) -> list:
        """Each of the gripper's boxes at ``tcp`` as a solid."""
        return [mf.Manifold.hull_points((corners @ tcp[:3, :3].T + tcp[:3, 3]).tolist())
                for corners, _, _ in self.boxes]


def _overlaps(lo, hi, lows, highs, margin) -> np.ndarray:
    """Which boxes ``lo``-``hi`` (n, b, 3) come within ``margin`` of which
    boxes ``lows``-``highs`` (m, 3): (n, b, m) bool."""
    apart = (lows[None, None] > hi[:, :, None] + margin) | (highs[None, None] < lo[:, :, None] - margin)
    return ~apart.any(axis=3)


def _depth(a, b) -> float:
    """How deep solids ``a`` and ``b`` overlap: of each connected piece of
    their overlap, its extent along the least of its vertices' principal axes
    (a slab's thickness, whatever its orientation); the deepest piece."""
    inter = a ^ b
    if inter.is_empty():
        return 0.0
    out = 0.0
    for piece in inter.decompose():
        v = np.asarray(piece.to_mesh().vert_properties)[:, :3]
        centred = v - v.mean(axis=0)
        axes = np.linalg.eigh(centred.T @ centred)[1]
        along = centred @ axes
        out = max(out, float((along.max(axis=0) - along.min(axis=0)).min()))
    return out
