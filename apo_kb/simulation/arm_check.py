"""The whole arm checked while the program is made: every waypoint reached
within the joint limits, no flip between two waypoints, no singular pose on
the way, no link of the arm in any object of the cell.

The arm is the cell's URDF as pybullet loads it (the loader the simulator
uses: what is checked is what is executed), kinematic only, never stepped:
its joint branch is :func:`~apo_kb.simulation.arm_plan.plan_branches`, the
executor's own, at a coarser spacing (:data:`ARM_LINE_STEP_MM`,
:data:`ARM_TURN_STEP_DEG`: a screw's 17 turns are 600 waypoints, not 2,000).
Each link's collision shapes become python-fcl objects in the scene's unit
and are collided with every object of the step's world but the part it
moves; the hand's links are left to the gripper's own check
(:mod:`apo_kb.robot.path_check`), which models the fingers as the program
opens them.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field

import numpy as np

from ..errors import PlanningError
from ..tolerances import mm_per_unit
from .arm_plan import SAFE_CLEARANCE_MM, plan_branches, recovery_paths
from .robot import Robot, pose_from_bullet

__all__ = ["ArmCheck", "ArmStep", "check_steps", "with_grasp_the_arm_can_do", "ARM_LINE_STEP_MM",
           "ARM_TURN_STEP_DEG", "ARM_CLEARANCE_MM", "FLIP_DEG", "SINGULAR_MM"]

#: Waypoint spacing of the check: straight lines (mm) and turns (degrees).
ARM_LINE_STEP_MM = 10.0
ARM_TURN_STEP_DEG = 10.0
#: A joint turning more than this between two waypoints flips (degrees): at
#: the check's spacing a smooth path turns a joint 2 to 12 degrees.
FLIP_DEG = 45.0
#: Nearest an arm link may come to an object, mm: the Panda's flange 0.1 mm
#: over the table in the lid's swing brushed it in the simulation, and the
#: xArm's wrist 5.9 mm over it left the lid 2.2 degrees short; every shipped
#: step that succeeds in both cells keeps its links 10 mm clear.
ARM_CLEARANCE_MM = 10.0
#: A pose whose Jacobian's least singular value is below this (mm of tool
#: travel per degree of joint turn, rotations weighted by 100 mm) is singular.
SINGULAR_MM = 0.05


@dataclass(frozen=True)
class ArmStep:
    """The arm's way through one step.

    Attributes
    ----------
    paths_deg : dict
        Command index -> the joint angles (degrees) at each of its waypoints,
        :data:`ARM_LINE_STEP_MM` and :data:`ARM_TURN_STEP_DEG` apart.
    recovery_paths_deg : dict
        Index of a command with a recovery -> one list a command of the
        recovery: its waypoints' joint angles (degrees), empty for a command
        that does not move the arm.
    """

    paths_deg: dict
    recovery_paths_deg: dict = field(default_factory=dict)

    @property
    def joints_deg(self) -> dict:
        """Command index -> the arm's joint angles (degrees) at the command's end."""
        return {k: path[-1] for k, path in self.paths_deg.items()}


class ArmCheck:
    """The arm of ``cell`` with ``gripper``'s hand, for the steps of one
    demonstration (length unit ``unit``); close it when done (a context manager)."""

    def __init__(self, cell, gripper, unit: str):
        from .bullet import pybullet_module
        from .hand_urdf import robot_urdf

        self.p, data = pybullet_module()
        self.mm = 1.0 / mm_per_unit(unit)
        self.scale = mm_per_unit(unit) / 1000.0    # metres per scene unit
        self._work = tempfile.TemporaryDirectory(prefix="apo-kb-arm-")
        self.client = self.p.connect(self.p.DIRECT)
        try:
            urdf = robot_urdf(cell, gripper, data.getDataPath(), self._work.name)
            self.robot = Robot(self.p, self.client, cell, self.scale, urdf)
        except BaseException:
            self.p.disconnect(physicsClientId=self.client)
            self._work.cleanup()
            raise
        self.cell = self.robot.cell     # its links and joints by number
        self.names = self.robot.names
        self.links = self._link_shapes(set(cell.hand_links))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        self.robot.close()
        self.p.disconnect(physicsClientId=self.client)
        self._work.cleanup()

    def check(self, step, commands) -> ArmStep:
        """The arm's way through ``step`` (:class:`~apo_kb.reasoning.step.Step`)
        and its ``commands`` (their JSON form).

        Raises
        ------
        PlanningError
            Naming the command and what stops the arm: a pose out of reach, a
            flip of a joint, a singular pose, a link and the object it hits.
        """
        top = max(o.aabb[1][2] for o in step.before.objects.values())
        obstacles = [o for o in step.before.objects.values() if o.id != step.manipulated]

        def accept(before, q, tcp):
            jump = np.degrees(np.abs(q - before))
            j = int(np.argmax(jump))
            if jump[j] > FLIP_DEG:
                raise PlanningError(f"joint {self.names[j]} turns {jump[j]:.0f} degrees between two waypoints "
                                    f"{ARM_LINE_STEP_MM:g} mm apart at ({_at(tcp)}): the arm flips there")
            least = self._least_singular_mm(q)
            if least < SINGULAR_MM:
                raise PlanningError(f"the arm passes a singular pose at ({_at(tcp)}) (least singular value "
                                    f"{least:.3f} mm a degree, below {SINGULAR_MM:g})")
            hit = self._link_near(q, obstacles)
            if hit is not None:
                name, oid, gap = hit
                what = "hits" if gap <= 0.0 else f"comes within {gap / self.mm:.1f} mm of"
                raise PlanningError(f"the arm's link {name} {what} {oid} with the tool centre point at "
                                    f"({_at(tcp)}) (the arm keeps {ARM_CLEARANCE_MM:g} mm clear)")

        plan = plan_branches(self.robot, commands, top + SAFE_CLEARANCE_MM * self.mm, self.mm,
                             ARM_LINE_STEP_MM, ARM_TURN_STEP_DEG, quick=True, accept=accept)
        paths = {}
        for k, _, q in plan.waypoints:
            paths.setdefault(k, []).append(_degrees(q))
        for k, (_, q0, _) in plan.starts.items():   # the open hand's turn between pieces: a joint move
            if k not in paths and commands[k].get("tcp") is not None:
                paths[k] = [_degrees(q0)]
        recoveries = recovery_paths(self.robot, commands, plan, self.mm, ARM_LINE_STEP_MM, ARM_TURN_STEP_DEG,
                                    accept=accept)
        return ArmStep(paths, {k: [[_degrees(q) for q in path] for path in r] for k, r in recoveries.items()})

    # -- the arm's kinematics and links ------------------------------------
    def _set(self, q) -> None:
        p, r = self.p, self.robot
        for j, v in zip(r.arm, q):
            p.resetJointState(r.ghost, j, float(v), physicsClientId=r.kin)

    def _least_singular_mm(self, q) -> float:
        p, r = self.p, self.robot
        self._set(q)
        qs = [x[0] for x in p.getJointStates(r.ghost, r.movable, physicsClientId=r.kin)]
        zero = [0.0] * len(qs)
        jl, ja = p.calculateJacobian(r.ghost, self.cell.tcp_link, [0.0, 0.0, 0.0], qs, zero, zero,
                                     physicsClientId=r.kin)
        cols = [r.movable.index(j) for j in r.arm]
        jac = np.vstack([np.asarray(jl)[:, cols], 0.1 * np.asarray(ja)[:, cols]])  # rotations at 100 mm
        return float(np.linalg.svd(jac, compute_uv=False).min()) * 1000.0 * math.radians(1.0)

    def _link_shapes(self, hand: set) -> list:
        """``(link index, name, [(fcl object, shape2link (4, 4))])`` of every arm
        link with a collision shape, but the hand's; vertices in scene units."""
        import fcl  # about 5 MB of C++: ``import apo_kb`` must not pay for it
        import trimesh
        from ..geometry.bvh import bvh_model
        p, r = self.p, self.robot
        out = []
        for link in range(-1, p.getNumJoints(r.ghost, physicsClientId=r.kin)):
            name = (p.getBodyInfo(r.ghost, physicsClientId=r.kin)[0] if link < 0 else
                    p.getJointInfo(r.ghost, link, physicsClientId=r.kin)[12]).decode()
            if name in hand:
                continue
            shapes = []
            for s in p.getCollisionShapeData(r.ghost, link, physicsClientId=r.kin):
                geom, dims, pos, orn = s[2], s[3], s[5], s[6]
                if geom == p.GEOM_MESH:
                    mesh = trimesh.load(s[4].decode(), force="mesh", process=False)
                    v = np.asarray(mesh.vertices) * np.asarray(dims) / self.scale
                    obj, lo, hi = bvh_model(v, mesh.faces), v.min(axis=0), v.max(axis=0)
                elif geom == p.GEOM_BOX:
                    half = np.asarray(dims) / 2.0 / self.scale
                    obj, lo, hi = fcl.Box(*(2.0 * half)), -half, half
                elif geom == p.GEOM_SPHERE:
                    radius = dims[0] / self.scale
                    obj, lo, hi = fcl.Sphere(radius), -np.full(3, radius), np.full(3, radius)
                elif geom in (p.GEOM_CYLINDER, p.GEOM_CAPSULE):
                    make = fcl.Cylinder if geom == p.GEOM_CYLINDER else fcl.Capsule
                    h, radius = dims[0] / self.scale, dims[1] / self.scale
                    obj = make(radius, h)
                    hi = np.array([radius, radius, h / 2.0 + (radius if geom == p.GEOM_CAPSULE else 0.0)])
                    lo = -hi
                else:
                    continue
                corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
                shapes.append((fcl.CollisionObject(obj, fcl.Transform()), pose_from_bullet(pos, orn, self.scale),
                               corners))
            if shapes:
                out.append((link, name, shapes))
        return out

    def _link_near(self, q, obstacles):
        """``(link name, object id, gap)`` of the first link nearer an obstacle
        than :data:`ARM_CLEARANCE_MM` at ``q`` (gap 0 where they touch), or None.
        Boxes first: a link's box clear of an object's by the clearance is clear."""
        import fcl  # about 5 MB of C++: ``import apo_kb`` must not pay for it
        p, r = self.p, self.robot
        self._set(q)
        clear = ARM_CLEARANCE_MM * self.mm
        boxes = np.array([o.aabb for o in obstacles]).reshape(-1, 2, 3)
        for link, name, shapes in self.links:
            if link < 0:
                pos, orn = p.getBasePositionAndOrientation(r.ghost, physicsClientId=r.kin)
            else:
                pos, orn = p.getLinkState(r.ghost, link, computeForwardKinematics=True, physicsClientId=r.kin)[:2]
            link2world = pose_from_bullet(pos, orn, self.scale)
            for obj, shape2link, corners in shapes:
                t = link2world @ shape2link
                w = corners @ t[:3, :3].T + t[:3, 3]
                near = ~((boxes[:, 0] > w.max(axis=0) + clear) | (boxes[:, 1] < w.min(axis=0) - clear)).any(axis=1)
                if not near.any():
                    continue
                obj.setTransform(fcl.Transform(t[:3, :3], t[:3, 3]))
                for k in np.flatnonzero(near):
                    gap = fcl.distance(obj, obstacles[k].collision_model, fcl.DistanceRequest(), fcl.DistanceResult())
                    if gap < clear:
                        return name, obstacles[k].id, max(0.0, float(gap))
        return None


def check_steps(steps, programs, cell, kb, gripper, numbers=None, failed=None):
    """:func:`apo_kb.check_arm` on a resolved cell, knowledge and gripper."""
    from ..errors import InputError
    from ..robot.program import Command

    numbers = list(numbers) if numbers is not None else list(range(1, len(steps) + 1))
    for program in programs:
        if not all(isinstance(c, Command) for c in program):
            raise InputError(f"expected each program as the Command list of step_program(); found "
                             f"{type(program).__name__}")
    arm = {"cell": cell.id, "joints": [], "steps": [], "paths": [], "recoveries": [],
           "joint_speed_deg_s": round(math.degrees(cell.joint_speed), 6)}
    if not steps:
        return [], [], arm
    out_steps, out_programs = [], []
    with ArmCheck(cell, gripper, steps[0].after.unit) as checker:
        for k, step, program in zip(numbers, steps, programs):
            try:
                step, program, done = with_grasp_the_arm_can_do(checker, step, program, kb, gripper)
            except PlanningError as exc:
                if failed is None:
                    raise PlanningError(f"step {k} ({step.manipulated}): {exc.message}") from None
                failed.append((k, step.manipulated, exc.message))
                continue
            out_steps.append(step)
            out_programs.append(program)
            arm["steps"].append(done.joints_deg)
            arm["paths"].append(done.paths_deg)
            arm["recoveries"].append(done.recovery_paths_deg)
        arm["joints"] = list(checker.names)
    return out_steps, out_programs, arm


def with_grasp_the_arm_can_do(arm, step, program, kb, gripper):
    """``(step, program, ArmStep)``: ``step`` and its ``program`` if ``arm``
    (an :class:`ArmCheck`) can do them, else the step recognised again with
    the next grasp that grasp choice finds free, until one the arm can do.

    Raises
    ------
    PlanningError
        ``the arm of cell ... cannot do it: ...``, with each grasp's reason.
    """
    import json

    from ..errors import NoFreeGraspError
    from ..reasoning.recognition import recognize_step
    from ..robot.grasp import grasp_chooser, grasp_name
    from ..robot.program import step_program as program_of
    from ..robot.renderers import commands_json

    def check(s, p):
        return arm.check(s, json.loads(json.dumps(commands_json(p))))

    grasps = step.after.objects[step.manipulated].grasps
    excluded = {}
    again = step
    while True:
        try:
            return again, program, check(again, program)
        except PlanningError as exc:
            excluded[grasp_name(grasps, again.grasp)] = exc.message
        while True:   # the next grasp that grasp choice finds free and whose program's paths are free
            try:
                again = recognize_step(step.before, step.after, kb, grasp_chooser(gripper, excluded),
                                       step.manipulated)
            except NoFreeGraspError:
                again = None
                break
            try:
                program = program_of(again, kb, gripper)
                break
            except PlanningError as exc:
                excluded[grasp_name(grasps, again.grasp)] = exc.message
        if again is None:
            break
    first = next(iter(excluded.values()))
    others = [f"grasp {name}: {why}" for name, why in list(excluded.items())[1:]]
    raise PlanningError(f"the arm of cell {arm.cell.id!r} cannot do it: {first}"
                        + (f" (nor with another grasp: {'; '.join(others)})" if others else ""))


def _degrees(q) -> tuple:
    return tuple(round(math.degrees(float(v)), 4) + 0.0 for v in q)


def _at(tcp) -> str:
    return ", ".join(f"{x:.1f}" for x in tcp[:3, 3])
