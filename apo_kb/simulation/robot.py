"""The robot of a cell in pybullet: inverse kinematics, joint-space motion,
the fingers, and the contact forces a guarded move stops on.

Inverse kinematics is solved on a second, collision-free copy of the robot
(a kinematic ghost), so that each solution is checked by forward kinematics
before the real robot is driven toward it; the real robot follows the joint
path with position-controlled motors, one interpolated target per physics step.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..errors import InputError

from ..errors import PlanningError
from ..geometry.poses import matrix_from_quaternion, quaternion_from_matrix, rotvec_from_matrix

__all__ = ["Robot", "pose_from_bullet"]

log = logging.getLogger("apo_kb.simulation")

#: Simulated seconds a joint move waits at its end for the joints to arrive,
#: and the fingers take to open or close.
SETTLE_S = 0.25
GRIP_S = 0.4
#: The fingers have stopped when none moves faster than this (m/s) for this long (s).
FINGERS_STILL_M_S = 1e-4
FINGERS_STILL_S = 0.05


def _pose_m(t, scale):
    w, x, y, z = quaternion_from_matrix(t[:3, :3])
    return (np.asarray(t[:3, 3]) * scale).tolist(), [x, y, z, w]


def pose_from_bullet(pos, orn, scale) -> np.ndarray:
    """A pose (4, 4) in scene units (``scale`` metres each) from pybullet's
    position (m) and quaternion (x, y, z, w); the inverse of ``_pose_m``."""
    t = np.eye(4)
    t[:3, :3] = matrix_from_quaternion((orn[3], orn[0], orn[1], orn[2]))
    t[:3, 3] = np.asarray(pos) / scale
    return t


def _resolved(p, client, body, cell):
    """``cell`` with its TCP link and joints given by name turned into the
    URDF's numbers (a hand built on a mount link has names, not numbers)."""
    from dataclasses import replace
    n = p.getNumJoints(body, physicsClientId=client)
    info = [p.getJointInfo(body, j, physicsClientId=client) for j in range(n)]
    joints = {i[1].decode(): j for j, i in enumerate(info)}
    links = {i[12].decode(): j for j, i in enumerate(info)}

    def number(value, names, field, what):
        if not isinstance(value, str):
            return value
        if value not in names:
            raise InputError(f"{cell.where or 'cell'}: expected robot.{field} to name a {what} of {cell.robot}; "
                             f"found {value!r} (its {what}s: {', '.join(names)})")
        return names[value]

    return replace(cell, tcp_link=number(cell.tcp_link, links, "tcp_link", "link"),
                   arm_joints=tuple(number(j, joints, "arm_joints", "joint") for j in cell.arm_joints),
                   finger_joints=tuple(number(j, joints, "finger_joints", "joint") for j in cell.finger_joints))


def _check_indices(p, client, body, cell) -> None:
    """The cell's link and joint numbers name links and moving joints of its URDF."""
    n = p.getNumJoints(body, physicsClientId=client)
    kinds = [p.getJointInfo(body, j, physicsClientId=client)[2] for j in range(n)]
    where = f"cell {cell.id!r}"
    if not 0 <= cell.tcp_link < n:
        raise InputError(f"{where}: expected robot.tcp_link to be a link of {cell.robot} (0 to {n - 1}); "
                         f"found {cell.tcp_link}")
    for field, joints in (("arm_joints", cell.arm_joints), ("finger_joints", cell.finger_joints)):
        for j in joints:
            if not 0 <= j < n or kinds[j] == p.JOINT_FIXED:
                moving = [k for k in range(n) if kinds[k] != p.JOINT_FIXED]
                raise InputError(f"{where}: expected robot.{field} to be moving joints of {cell.robot} "
                                 f"({', '.join(map(str, moving))}); found {j}")


class Robot:
    """A robot of ``cell`` (its URDF from pybullet_data) on the cell's base.

    Parameters
    ----------
    p, client : the pybullet module and client id
    cell : Cell
    scale : float
        Metres per scene unit.
    pad_lever_m : float
        The fingers' torsional friction lever (pybullet's spinning friction), m.
    """

    def __init__(self, p, client, cell, scale: float, urdf: str | None = None, pad_lever_m: float = 0.0):
        self.p, self.client, self.cell, self.scale = p, client, cell, scale
        urdf = urdf or cell.robot
        self.link2tcp = cell.tcp_in_link(scale)
        self.base_rotation = cell.base2world()[:3, :3]
        pos, quat = _pose_m(cell.base2world(), 1.0)
        self.id = p.loadURDF(urdf, pos, quat, useFixedBase=True, physicsClientId=client)
        self.cell = cell = _resolved(p, client, self.id, cell)
        # The ghost lives in a physics client of its own: it is never stepped,
        # never collides and never shows up in a rendered frame.
        self.kin = p.connect(p.DIRECT)
        self.ghost = p.loadURDF(urdf, pos, quat, useFixedBase=True, physicsClientId=self.kin)
        self.arm = list(cell.arm_joints)
        self.fingers = list(cell.finger_joints)
        _check_indices(p, client, self.id, cell)
        info = [p.getJointInfo(self.id, j, physicsClientId=client) for j in self.arm]
        self.names = tuple(i[1].decode() for i in info)   # the arm's joints, in the URDF's words
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.max_force = [i[10] for i in info]
        self.rest = np.asarray(cell.rest_joints, float)
        # the links at and after the wrist's flange: what a wrist force sensor carries
        self.hand_links = set(range(self.arm[-1] + 1, p.getNumJoints(self.id, physicsClientId=client)))
        self.movable = [j for j in range(p.getNumJoints(self.id, physicsClientId=client))
                        if p.getJointInfo(self.id, j, physicsClientId=client)[2] != p.JOINT_FIXED]
        for j, q in zip(self.arm, self.rest):
            p.resetJointState(self.id, j, q, physicsClientId=client)
            p.resetJointState(self.ghost, j, q, physicsClientId=self.kin)
        for j in self.fingers:
            p.resetJointState(self.id, j, cell.finger_max, physicsClientId=client)
            # pybullet's few contact points give a finger pad no torsional friction:
            # a held block turned about the fingers' axis under the couple of two
            # contacts 14 mm apart; a pad's pressure resists turning with its mean lever
            p.changeDynamics(self.id, j, lateralFriction=cell.finger_friction, spinningFriction=pad_lever_m,
                             physicsClientId=client)
        if len(self.fingers) == 2:
            # The hand's fingers are geared to each other; pybullet does not enforce
            # the URDF's mimic, and two free fingers of equal force let a held part
            # drift between them until one finger reaches its stop.
            gear = p.createConstraint(self.id, self.fingers[0], self.id, self.fingers[1], p.JOINT_GEAR,
                                      [1, 0, 0], [0, 0, 0], [0, 0, 0], physicsClientId=client)
            p.changeConstraint(gear, gearRatio=-1, erp=0.1, maxForce=200, physicsClientId=client)
        self.q = self.rest.copy()
        self.time_step = cell.time_step
        self.sim_time = 0.0      # simulated seconds: the steps need not all be equal
        self.finger_target = cell.finger_max
        self.finger_force = cell.finger_force_open
        self._grip = None        # what hold_fingers keeps while it holds them
        self._command()

    # kinematics -------------------------------------------------------------
    def _tcp_of(self, ghost: bool) -> np.ndarray:
        body, client = (self.ghost, self.kin) if ghost else (self.id, self.client)
        s = self.p.getLinkState(body, self.cell.tcp_link, computeForwardKinematics=True,
                                physicsClientId=client)
        return pose_from_bullet(s[4], s[5], self.scale) @ self.link2tcp

    def tcp2world(self) -> np.ndarray:
        """The real robot's TCP pose (4, 4), scene units."""
        return self._tcp_of(False)

    def lowest_between(self, q0, q1, samples: int = 24) -> float:
        """The lowest height (scene units) that the TCP and the hand's link
        origins reach as the joints go from ``q0`` to ``q1`` in a straight line
        in joint space (on the kinematic copy): how far a joint move dips."""
        p, c = self.p, self.kin
        low = math.inf
        for s in np.linspace(0.0, 1.0, samples + 1):
            for j, v in zip(self.arm, np.asarray(q0) + s * (np.asarray(q1) - np.asarray(q0))):
                p.resetJointState(self.ghost, j, v, physicsClientId=c)
            low = min(low, float(self._tcp_of(True)[2, 3]))
            for link in self.hand_links:
                z = p.getLinkState(self.ghost, link, computeForwardKinematics=True, physicsClientId=c)[4][2]
                low = min(low, z / self.scale)
        return low

    def ik(self, tcp2world, seed, strict: bool = False) -> np.ndarray:
        """Joint angles (7,) that put the TCP at ``tcp2world``, near ``seed``;
        ``strict`` keeps to the seed's branch (a path's next waypoint), else the
        wrist's other branches are tried too.

        Raises
        ------
        PlanningError
            When no solution within the joint limits reaches the pose within
            the cell's IK tolerance.
        """
        link = tcp2world @ np.linalg.inv(self.link2tcp)
        pos, quat = _pose_m(link, self.scale)
        flip = np.zeros(len(self.arm))
        flip[-1] = math.pi
        starts = [np.asarray(seed, float)]
        if not strict:
            starts += [self.rest, self.rest - flip, self.rest + flip]
        for start in starts:
            # the path's own continuation first; the other branches of the wrist next
            q = self._solve(start, pos, quat, tcp2world)
            err, ang = self._error(self._tcp_of(True), tcp2world)
            if self._reaches(err, ang):
                return q
        raise PlanningError(f"no joint angles within the limits put the tool centre point at "
                            f"({', '.join(f'{x:.1f}' for x in tcp2world[:3, 3])}): off by "
                            f"{err * self.scale * 1000:.2f} mm, {ang:.2f} deg{self._at_limits(q)}; "
                            f"move the cell's base closer (cell file, base:)")

    def _at_limits(self, q) -> str:
        """``, with JOINT at its upper limit (X deg)`` for each joint of ``q``
        within half a degree of a limit: where the nearest solution stopped."""
        out = []
        for name, v, lo, hi in zip(self.names, q, self.lower, self.upper):
            for side, limit in (("lower", lo), ("upper", hi)):
                if abs(v - limit) < math.radians(0.5):
                    out.append(f"{name} at its {side} limit ({math.degrees(limit):.1f} deg)")
        return "".join(f", {n}" for n in out)

    def ik_near(self, tcp2world, q) -> np.ndarray:
        """Joint angles near ``q`` that put the TCP at ``tcp2world``, by Newton
        steps from ``q`` alone: a path's next waypoint, a few millimetres on,
        in a tenth of :meth:`ik`'s time (no pybullet solve first).

        Raises
        ------
        PlanningError
            As :meth:`ik`.
        """
        # to a tenth of the tolerance, not to the executor's tenth of a micrometre
        q = self._refine(np.clip(np.asarray(q, float), self.lower, self.upper), tcp2world,
                         within_m=self.cell.ik_tolerance_mm / 1e4)
        if self._reaches(*self._error(self._tcp_of(True), tcp2world)):
            return q
        return self.ik(tcp2world, q, strict=True)

    def _reaches(self, err: float, ang: float) -> bool:
        """Whether a solution ``err`` (scene units) and ``ang`` (degrees) off is within the cell's IK tolerance."""
        return err <= self.cell.ik_tolerance_mm / 1000.0 / self.scale and ang <= 0.1

    def _solve(self, q, pos, quat, tcp2world) -> np.ndarray:
        p, c = self.p, self.kin
        q = np.clip(q, self.lower, self.upper)
        for j, v in zip(self.arm, q):
            p.resetJointState(self.ghost, j, v, physicsClientId=c)
        ranges = (self.upper - self.lower).tolist()
        sol = p.calculateInverseKinematics(
            self.ghost, self.cell.tcp_link, pos, quat,
            lowerLimits=self.lower.tolist(), upperLimits=self.upper.tolist(),
            jointRanges=ranges, restPoses=q.tolist(), maxNumIterations=100,
            residualThreshold=1e-6, physicsClientId=c)
        return self._refine(np.clip(np.asarray(sol[:len(self.arm)]), self.lower, self.upper), tcp2world)

    def _refine(self, q, tcp2world, within_m: float = 1e-7) -> np.ndarray:
        """Newton steps on the ghost with the geometric Jacobian (damped least
        squares), from pybullet's solution to the tolerance: pybullet's own
        solver stops near 0.1 mm."""
        p, c = self.p, self.kin
        best, best_err = q, math.inf
        for _ in range(self.cell.ik_rounds):
            for j, v in zip(self.arm, q):
                p.resetJointState(self.ghost, j, v, physicsClientId=c)
            now = self._tcp_of(True)
            e_pos = (tcp2world[:3, 3] - now[:3, 3]) * self.scale
            e_rot = rotvec_from_matrix(tcp2world[:3, :3] @ now[:3, :3].T)
            size = float(np.linalg.norm(e_pos) + 0.1 * np.linalg.norm(e_rot))   # 0.1 m per radian
            if size < best_err:
                best, best_err = q, size
            if np.linalg.norm(e_pos) < within_m and np.linalg.norm(e_rot) < 10.0 * within_m:
                break
            states = p.getJointStates(self.ghost, self.movable, physicsClientId=c)
            qs = [x[0] for x in states]
            tcp_local = (self.link2tcp[:3, 3] * self.scale).tolist()
            jl, ja = p.calculateJacobian(self.ghost, self.cell.tcp_link, tcp_local, qs, [0.0] * len(qs),
                                         [0.0] * len(qs), physicsClientId=c)
            cols = [self.movable.index(j) for j in self.arm]
            # pybullet gives the Jacobian in the robot's base frame, not the world's
            base = self.base_rotation
            jac = np.vstack([base @ np.asarray(jl)[:, cols], base @ np.asarray(ja)[:, cols]])
            err = np.concatenate([e_pos, e_rot])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(6), err)
            dq *= min(1.0, 0.2 / max(float(np.abs(dq).max()), 1e-12))
            q = np.clip(q + dq, self.lower, self.upper)
        q = best
        for j, v in zip(self.arm, q):
            p.resetJointState(self.ghost, j, v, physicsClientId=c)
        return q

    @staticmethod
    def _error(a, b) -> tuple[float, float]:
        r = a[:3, :3].T @ b[:3, :3]
        ang = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
        return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), ang

    def close(self) -> None:
        """Disconnect the ghost's client."""
        self.p.disconnect(physicsClientId=self.kin)

    # motion -----------------------------------------------------------------
    def _command(self, q=None):
        p, c = self.p, self.client
        q = self.q if q is None else q
        p.setJointMotorControlArray(self.id, self.arm, p.POSITION_CONTROL, targetPositions=list(q),
                                    forces=self.max_force, positionGains=[self.cell.position_gain] * len(self.arm),
                                    physicsClientId=c)
        p.setJointMotorControlArray(self.id, self.fingers, p.POSITION_CONTROL,
                                    targetPositions=[self.finger_target] * len(self.fingers),
                                    forces=[self.finger_force] * len(self.fingers), physicsClientId=c)

    def step(self, n: int = 1, on_step=None):
        for _ in range(n):
            self.p.stepSimulation(physicsClientId=self.client)
            self.sim_time += self.time_step
            if on_step is not None:
                on_step()

    def wait(self, seconds: float, on_step=None):
        """Step the physics for ``seconds`` of simulated time."""
        self.step(int(round(seconds / self.time_step)), on_step)

    def set_time_step(self, seconds: float) -> None:
        """Step the physics ``seconds`` at a time from now on."""
        if seconds != self.time_step:
            self.p.setPhysicsEngineParameter(fixedTimeStep=seconds, physicsClientId=self.client)
            self.time_step = seconds

    def joints(self) -> np.ndarray:
        s = self.p.getJointStates(self.id, self.arm, physicsClientId=self.client)
        return np.array([x[0] for x in s])

    def drive(self, q_target, watch=None, on_step=None, settle: bool = True, speed: float = 1.0) -> bool:
        """Move the joints to ``q_target`` in joint space, at most the cell's
        joint speed; ``watch()`` returning True stops the motion early (a
        guarded move's contact), ``speed`` a share of the joint speed. Returns
        whether ``watch`` stopped it."""
        q0 = self.q.copy()
        q1 = np.asarray(q_target, float)
        n = max(1, int(math.ceil(np.abs(q1 - q0).max() / (speed * self.cell.joint_speed * self.time_step))))
        for k in range(1, n + 1):
            self.q = q0 + (q1 - q0) * k / n
            self._command()
            self.step(1, on_step)
            if watch is not None and watch():
                self.q = self.joints()
                self._command()
                return True
        for _ in range(int(round(SETTLE_S / self.time_step)) if settle else 0):
            if np.abs(self.joints() - q1).max() < 1e-4:
                break
            self.step(1, on_step)
            if watch is not None and watch():
                self.q = self.joints()
                self._command()
                return True
        return False

    def set_fingers(self, opening_units: float | None, force: float, on_step=None):
        """Drive each finger to half of ``opening_units`` (None: closed) with
        ``force`` newtons for ``GRIP_S``; opening, only until the fingers stop."""
        half = 0.0 if opening_units is None else opening_units * self.scale / 2.0
        self.finger_target = float(min(max(half, 0.0), self.cell.finger_max))
        self.finger_force = force
        self._command()
        # A closing grip gets its whole time: the geared fingers stand still while
        # the first to touch pushes the part alone, and the part settles between
        # them after (cut when they stopped, a published peg was held 6 degrees
        # askew and a gear missed its mesh). Opened, once no finger has moved for
        # FINGERS_STILL_S they are where they will be.
        still, least = 0, int(round(FINGERS_STILL_S / self.time_step))
        for _ in range(int(round(GRIP_S / self.time_step))):
            self.step(1, on_step)
            if opening_units is None:
                continue
            speeds = self.p.getJointStates(self.id, self.fingers, physicsClientId=self.client)
            still = still + 1 if max(abs(x[1]) for x in speeds) < FINGERS_STILL_M_S else 0
            if still >= least:
                break

    def hold_fingers(self, hold: bool) -> None:
        """Hold the fingers where they are (else, closing on a part that no
        longer touches them, they close through it), or give them back the
        grip they had."""
        if hold:
            self._grip = self.finger_target, self.finger_force
            self.finger_target = self.finger_opening() * self.scale / 2.0
        else:
            self.finger_target, self.finger_force = self._grip
        self._command()

    def finger_opening(self) -> float:
        """The fingers' opening, scene units."""
        s = self.p.getJointStates(self.id, self.fingers, physicsClientId=self.client)
        return sum(x[0] for x in s) / self.scale

    def fingers_at(self, body, within_m: float) -> list[int]:
        """The finger joints whose links lie within ``within_m`` metres of
        ``body``: a closed finger that holds a part. Distances, not this step's
        contact points: pybullet's manifold drops a finger's points now and
        then while it presses (0.16 mm from a bolt's head between two steps)."""
        return [j for j in self.fingers
                if self.p.getClosestPoints(self.id, body, within_m, linkIndexA=j, physicsClientId=self.client)]
