"""The loop closed: a demonstration's program executed step by step, and what
each executed step produced recognised again by the same pipeline.

A step succeeds when the program ran to its end, the re-recognised relation and
task models equal the observed ones, and the part rests within the pose
tolerance of its observed after-pose (or of a pose its shape cannot be told
apart from: a hex nut a sixth of a turn further).

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import logging
import math
import tempfile
from dataclasses import dataclass, field

import numpy as np

from ..errors import RecognitionError
from ..robot.renderers import pose_json
from ..world.scene import World
from .bodies import add_world
from .bullet import pybullet_module, session
from .execute import Executor
from ..robot.waypoints import pose_from_json
from .hand_urdf import pad_lever_m, robot_urdf
from .robot import Robot

__all__ = ["SimulatedStep", "simulate_steps", "POSITION_TOLERANCE_MM", "ANGLE_TOLERANCE_DEG"]

log = logging.getLogger("apo_kb.simulation")

#: A step succeeds when its part rests this close to the observed after-pose.
POSITION_TOLERANCE_MM = 1.0
ANGLE_TOLERANCE_DEG = 1.0


@dataclass
class SimulatedStep:
    """One executed step, recognised again.

    Attributes
    ----------
    title, manipulated : str
    position_error_mm, angle_error_deg : float
        The part's rest pose against the observed after-pose; the angle is to
        the nearest pose of the same shape (a symmetric equivalent counts).
    relation, models : str, list of str
        Re-recognised from the simulated world (None, [] when recognition failed).
    observed_relation, observed_models : str, list of str
    peak_force_n : float
    failures : list of str
        Commands that failed, and a re-recognition that failed.
    sim_time_s, cpu_time_s : float
    object2world, observed2world : (4, 4) float
        The part's simulated rest pose and its observed after-pose.
    """

    title: str
    manipulated: str
    position_error_mm: float
    angle_error_deg: float
    relation: str | None
    models: list
    observed_relation: str
    observed_models: list
    peak_force_n: float
    failures: list = field(default_factory=list)
    sim_time_s: float = 0.0
    cpu_time_s: float = 0.0
    object2world: np.ndarray | None = None
    observed2world: np.ndarray | None = None

    @property
    def success(self) -> bool:
        return (not self.failures and self.relation == self.observed_relation
                and self.models == self.observed_models
                and self.position_error_mm <= POSITION_TOLERANCE_MM
                and self.angle_error_deg <= ANGLE_TOLERANCE_DEG)

    def to_dict(self) -> dict:
        r = lambda x: round(float(x), 3) + 0.0  # noqa: E731
        return {"title": self.title, "manipulated": self.manipulated, "success": self.success,
                "position_error_mm": r(self.position_error_mm), "angle_error_deg": r(self.angle_error_deg),
                "relation": self.relation, "observed_relation": self.observed_relation,
                "models": self.models, "observed_models": self.observed_models,
                "peak_force_n": r(self.peak_force_n), "failures": list(self.failures),
                "sim_time_s": r(self.sim_time_s), "cpu_time_s": r(self.cpu_time_s),
                "pose": pose_json(self.object2world), "observed_pose": pose_json(self.observed2world)}


def _with_poses(world: World, poses: dict) -> World:
    return world.with_poses(poses, path=world.path + " (simulated)")


def _angle_deg(a, b) -> float:
    r = a[:3, :3].T @ b[:3, :3]
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))


def pose_error(obj, sim2world, observed2world, mm_per_unit: float) -> tuple[float, float]:
    """Position error (mm) of the part's centre, and its angle error (degrees),
    0 when the shape at the simulated pose, moved onto the observed centre,
    fills the same space (within 0.05 mm of mean deviation)."""
    from .convex import _solid
    c = obj.body.vertices.mean(axis=0)
    pos = float(np.linalg.norm((sim2world[:3, :3] @ c + sim2world[:3, 3])
                               - (observed2world[:3, :3] @ c + observed2world[:3, 3]))) * mm_per_unit
    ang = _angle_deg(sim2world, observed2world)
    if ang > ANGLE_TOLERANCE_DEG:
        shifted = sim2world.copy()
        shifted[:3, 3] += (observed2world[:3, :3] @ c + observed2world[:3, 3]) - (sim2world[:3, :3] @ c + sim2world[:3, 3])
        v, t = obj.body.vertices, obj.body.triangles
        a = _solid(v @ shifted[:3, :3].T + shifted[:3, 3], t)
        b = _solid(v @ observed2world[:3, :3].T + observed2world[:3, 3], t)
        deviation = ((a - b).volume() + (b - a).volume()) / max(b.surface_area(), 1e-12)
        if deviation * mm_per_unit <= 0.05:
            ang = 0.0
    return pos, ang


def simulate_steps(states, steps, program: dict, kb, cell, gripper, recognize, on_frame=None,
                   on_step=None, gui: bool = False) -> list[SimulatedStep]:
    """Execute ``program`` (its JSON form) step by step from the first of
    ``states`` and recognise each result with ``recognize(before, after,
    manipulated, grasp)`` (``grasp``: the one the step was executed with); ``on_frame(p, client)`` is called ten times a simulated
    second, and its ``begin_step(k, n, title, place_m, size_m)`` if it has one
    before step ``k`` of ``n`` (``place_m`` (3,) where the part goes, metres);
    ``on_step(k, n)`` after each step."""
    from ..tolerances import mm_per_unit
    p, data = pybullet_module()
    mpu = mm_per_unit(states[0].unit)
    with session(gui, cell.time_step) as client, tempfile.TemporaryDirectory(prefix="apo-kb-sim-") as work:
        bodies = add_world(p, client, states[0], cell, work)
        robot = Robot(p, client, cell, bodies.scale, robot_urdf(cell, gripper, data.getDataPath(), work),
                      pad_lever_m=pad_lever_m(gripper))
        try:
            out = _run(p, client, robot, bodies, states, steps, program, cell, gripper, recognize,
                       on_frame, on_step, mpu)
        finally:
            robot.close()
    return out


def _fit_axis(step):
    """A direction the part is free along in an observed zero-clearance fit,
    which holds it by friction: a 3d-e's axis; between two parallel faces
    (3d-b, a plate clamped in a slot off the floor) the direction it was drawn
    out along, in their plane. None for any other relation."""
    rel = step.end.relation
    if rel.name == "3d-e":
        return rel.centre
    if rel.name == "3d-b":
        return step.decision.withdrawal
    return None


def _hold(p, client, bodies, oid, still: bool) -> None:
    """Make an object static (``still``) or give it back its mass; a static
    body keeps the velocity it had, so that is zeroed first."""
    body = bodies.ids[oid]
    if still:
        p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=client)
    p.changeDynamics(body, -1, mass=0.0 if still else bodies.mass[oid], physicsClientId=client)


def _only_with(p, client, bodies, moving: str) -> None:
    """Let the bodies collide only with ``moving``: a part made still keeps
    being tested against what it rests on, and 000's fourth nut paid at every
    physics step for the three screwed before it on their studs (230 s of CPU
    against the first's 18)."""
    ids = list(bodies.ids.values())
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            p.setCollisionFilterPair(a, b, -1, -1, int(bodies.ids[moving] in (a, b)), physicsClientId=client)


def _run(p, client, robot, bodies, states, steps, program, cell, gripper, recognize, on_frame, on_step, mpu):
    import time
    out = []
    frame = None if on_frame is None else (lambda: on_frame(p, client))
    ex = Executor(p, client, robot, bodies, cell, gripper, frame)
    # The parts first come to rest where they were observed (a part's collision
    # shape is the clearance smaller, so it sits that much lower), then stand still.
    for oid in bodies.ids:
        if bodies.mass[oid] > 0:
            _hold(p, client, bodies, oid, still=False)
    robot.wait(cell.settle_s)
    for oid in bodies.ids:
        _hold(p, client, bodies, oid, still=True)
    current = _with_poses(states[0], {oid: bodies.object2world(p, client, oid) for oid in bodies.ids})
    for k, (step, prog) in enumerate(zip(steps, program["steps"])):
        t0 = time.process_time()
        mid = step.manipulated
        for oid in bodies.ids:   # only the part moves during its step
            _hold(p, client, bodies, oid, still=oid != mid)
        _only_with(p, client, bodies, mid)
        begin = getattr(on_frame, "begin_step", None)
        if begin is not None:   # a recorder aims at where the part goes and titles its frames
            box = step.after.objects[mid].aabb * mpu / 1000.0
            begin(k + 1, len(steps), step.title,
                  pose_from_json(prog["object_after"])[:3, 3] * mpu / 1000.0, float((box[1] - box[0]).max()))
        run = ex.run_step(prog, f"step {k + 1}: ", fit_axis=_fit_axis(step))
        _hold(p, client, bodies, mid, still=True)
        poses = {oid: bodies.object2world(p, client, oid) for oid in bodies.ids}
        after = _with_poses(step.after, poses)
        observed = pose_from_json(prog["object_after"])
        pos, ang = pose_error(step.after.objects[mid], poses[mid], observed, mpu)
        failures = list(run.failures)
        relation, models = None, []
        try:
            again = recognize(current, after, mid, step.grasp)
            relation, models = again.end.relation.name, [a.model.id for a in again.arcs]
        except RecognitionError as exc:
            failures.append(f"step {k + 1}: the simulated result is not recognised: {exc}")
        out.append(SimulatedStep(prog.get("title", f"step {k + 1}"), mid, pos, ang, relation, models,
                                 step.end.relation.name, [a.model.id for a in step.arcs],
                                 run.peak_force_n, failures, run.sim_time_s, time.process_time() - t0,
                                 poses[mid], observed))
        log.info("%s: %s", out[-1].title, "success" if out[-1].success else "failure")
        current = after
        if on_step is not None:
            on_step(k + 1, len(steps))
    return out
