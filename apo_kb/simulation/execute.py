"""One step of a program (its JSON form, docs/programs.md) executed by the
cell's robot in pybullet.

Only the contract is read: each command's ``tcp`` pose, ``direction``,
``centre``, ``stop_force_n``, ``max_travel``, the screw's axis, pitch, angle and
handedness. Straight lines are cut into waypoints (the cell's resolution) that
inverse kinematics turns into joint targets; the robot follows them in joint
space. A guarded move advances until the contact force on the carried part
reaches its threshold. The part is held by the fingers' friction (or, with
``grasp: attach`` in the cell, by a rigid constraint). Environment objects are
static while a step runs, so a ``hold`` (a second hand) is already in effect; a
thread is not simulated: a guarded move onto a thread's start stops where the
program expects the contact, a screw's helix is the hand's path, the part
follows it in the fingers, and a part let go in its thread stays where it is.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .presses import PRESSES, PressFailure
from .holds import THREAD_HOLD_N, hold_in_place, in_fit, onto_thread, release_grip, set_collisions
from ..errors import PlanningError
from ..robot.waypoints import arc, helix, line, open_turn, pose_from_json
from .arm_plan import LINE_STEP_MM, SAFE_CLEARANCE_MM, TURN_STEP_DEG, plan_branches
from .motion_profile import RAMP_FREE_S, RAMP_S, ramp_share

__all__ = ["StepRun", "Executor"]

log = logging.getLogger("apo_kb.simulation")

#: Simulated seconds between two frames of a recording.
FRAME_S = 0.1
#: Waypoint spacing of a guarded move, mm: the overshoot before the force is read.
GUARD_STEP_MM = 0.1
#: How much higher than the safe height (arm_plan.SAFE_CLEARANCE_MM above
#: everything) the way to a step's first pose crosses where a joint move at
#: that height would dip, mm.
TRANSIT_LIFTS_MM = (0.0, 50.0, 100.0, 200.0, 300.0, 400.0)
#: Share of the joint speed for the last 2 mm of a guarded move.
GUARD_SLOW = 0.1
#: A guarded stop backs off half a guard step at a time, up to half this (mm).
EASE_MAX_MM = 2.0
FINGER_TOUCH_MM = 0.5  # a closed finger this near the part holds it (one that closes past it ends mm off)
#: What is left of the stop force after easing, as a share of it: half where
#: the part is let go next; a tenth where another guarded move slides it on
#: (with half, a block pushed to a wall by fingers closing across the push
#: turned in them under the table's friction and stopped 2 mm short).
EASE_LEFT, EASE_LEFT_SLIDING = 0.5, 0.1
#: How far a slide presses along ``keep`` to feel the contacts it keeps, mm.
KEEP_MAX_MM = 2.0
#: How far the fingers open beyond the part when they let go (without an
#: ``opening`` in the command, and at least), mm.
RELEASE_GAP_MM = 10.0
RELEASE_MIN_GAP_MM = 1.0


@dataclass
class StepRun:
    """What executing one step did.

    Attributes
    ----------
    object2world : (4, 4) float
        The manipulated object's pose after the step came to rest.
    peak_force_n : float
        The largest contact force on the part from anything but the robot.
    failures : list of str
        What went wrong, located by command (empty: the program ran).
    commands : int
    sim_time_s : float
        Simulated time.
    """

    object2world: np.ndarray
    peak_force_n: float = 0.0
    failures: list = field(default_factory=list)
    commands: int = 0
    sim_time_s: float = 0.0


class Executor:
    """Runs program steps with one robot on one set of bodies."""

    def __init__(self, p, client, robot, bodies, cell, gripper, on_frame=None):
        self.p, self.client, self.robot, self.bodies, self.cell = p, client, robot, bodies, robot.cell
        self.gripper = gripper
        self.mm = 1.0 / (1000.0 * bodies.scale)       # scene units per mm
        self.on_frame = on_frame
        self.tcp = None
        self.constraint = None
        self.part = None
        self.holding = False     # the fingers closed on the part
        self.peak = 0.0
        self.next_frame = 0.0    # simulated seconds: a frame every tenth of one

    # -- helpers ------------------------------------------------------------
    def _tick(self):
        if self.part is not None:
            f = self.part_force()
            if f > self.peak:
                self.peak = f
        if self.on_frame is not None and self.robot.sim_time >= self.next_frame - 1e-9:
            self.next_frame = self.robot.sim_time + FRAME_S
            self.on_frame()

    def part_force(self, direction=None) -> float:
        """Contact force (N) on the part from everything but the robot: the sum
        of the normal forces, or with ``direction`` what a wrist's force sensor
        feels against a motion along it: the forces opposing the motion on the
        part and on the hand (a block pushed along a table feels the table, but
        that does not stop a push toward a wall; fingers that land on a rim do)."""
        p, c = self.p, self.client
        part = self.bodies.ids[self.part]
        pts = p.getContactPoints(bodyA=part, physicsClientId=c)
        if direction is None:
            return float(sum(x[9] for x in pts if x[2] != self.robot.id))
        pts = [x for x in pts if x[2] != self.robot.id]
        pts += [x for x in p.getContactPoints(bodyA=self.robot.id, physicsClientId=c)
                if x[2] != part and x[2] != self.robot.id and x[3] in self.robot.hand_links]
        # contactNormalOnB points from the other body toward the part (or the hand)
        return float(sum(x[9] * max(0.0, -float(np.dot(x[7], direction))) for x in pts))

    def _follow(self, poses, watch=None, slow: float = 1.0) -> bool:
        q = self.robot.q
        done, n = 0.0, len(poses)
        ramp_s = RAMP_S if self.holding and self.constraint is None else RAMP_FREE_S
        for k, t in enumerate(poses):
            q_next = self.robot.ik(t, q, strict=True)
            # seconds this waypoint takes at the full joint speed; the waypoints of
            # a line, an arc or a helix are equally spaced, so what is left is
            # as many more of them
            took = float(np.abs(q_next - q).max()) / self.cell.joint_speed
            q = q_next
            speed = slow * ramp_share(done + took / 2.0, (n - k - 0.5) * took, slow, ramp_s)
            done += took
            if self.robot.drive(q, watch=watch, on_step=self._tick, settle=k == n - 1, speed=speed):
                return True
        return False

    def _line(self, t0, t1):
        return line(t0, t1, LINE_STEP_MM * self.mm, TURN_STEP_DEG)

    # -- commands -----------------------------------------------------------
    def run_step(self, step: dict, label: str = "", fit_axis=None) -> StepRun:
        """Execute one step of the program; ``fit_axis`` (3,) when the step ends
        in a fit free along that axis (3d-e, or 3d-b in the faces' plane): see
        :meth:`_hold_by_fit`."""
        self.part = step["manipulated"]
        self.fit_axis = None if fit_axis is None else np.asarray(fit_axis, float)
        releases = [k for k, c in enumerate(step["commands"]) if c["command"] == "release"]
        self.last_release = releases[-1] if releases else -1
        self.peak = 0.0
        started = self.robot.sim_time
        self.tcp = self.robot.tcp2world()
        self.fresh = True
        self.holding = False
        self.threaded = False
        self.unthread = None
        self.still = None
        failures = []
        try:
            self.plan = self._plan(step)
            commands = step["commands"]
            self.flip = self.plan[min(self.plan)][0] if self.plan else np.eye(4)
        except PlanningError as exc:
            failures.append(f"{label}no joint path through the step's poses: {exc}")
            commands = []
        for k, c in enumerate(commands):
            where = f"{label}command {k + 1} ({c['command']} in {c['section']})"
            self.thread_next = any(d["command"] == "screw" for d in commands[k + 1:k + 2])
            self.slide_next = any(d["command"] == "move-to-contact" for d in commands[k + 1:k + 2])
            try:
                if k in self.plan and not self.fresh:
                    self._regrip_branch(*self.plan[k])
                    if open_turn(commands, k):
                        continue      # the joint move above was the open hand's turn
                if k == self.last_release and self.fit_axis is not None:
                    self._hold_by_fit()
                self._recovering(c, where)
                if log.isEnabledFor(logging.DEBUG):
                    self._trace(where, c)
            except PlanningError as exc:
                failures.append(f"{where}: {exc}")
                break
            except (_Failure, PressFailure) as exc:
                failures.append(f"{where}: {exc}")
                break
        self._release_constraint()
        self.robot.set_time_step(self.cell.time_step)
        self.robot.wait(self.cell.settle_s, self._tick)
        if self.still is not None:   # the loop makes the part static for the steps after
            self._hold_still(False)
        obj = self.bodies.object2world(self.p, self.client, self.part)
        if self.unthread is not None:
            set_collisions(self.p, self.client, *self.unthread, True)
            self.unthread = None
        run = StepRun(obj, self.peak, failures, len(step["commands"]),
                      self.robot.sim_time - started)
        self.part = None
        return run

    def _trace(self, where, c):
        """Log how far the TCP and the part are from where the command says."""
        tcp = self.robot.tcp2world()
        obj = self.bodies.object2world(self.p, self.client, self.part)
        want_obj = pose_from_json(c["object"])
        fs = [x[3] for x in self.p.getJointStates(self.robot.id, self.robot.fingers, physicsClientId=self.client)]
        msg = f"{where}: fingers {', '.join(f'{x:.1f}' for x in fs)} N; part off by {np.linalg.norm(obj[:3, 3] - want_obj[:3, 3]) / self.mm:.2f} mm"
        if c.get("tcp") is not None:
            msg += f", tcp off by {np.linalg.norm(tcp[:3, 3] - pose_from_json(c['tcp'])[:3, 3]) / self.mm:.2f} mm"
        hits = {(x[3], x[2]) for x in self.p.getContactPoints(bodyA=self.robot.id, physicsClientId=self.client)}
        log.debug(msg + f", force {self.part_force():.1f} N; robot links touching (link, body): {sorted(hits)}")

    def _plan(self, step) -> dict:
        """Where the hand's joint branch is chosen: command index -> (flip, q,
        pose) (:func:`~apo_kb.simulation.arm_plan.plan_branches`)."""
        return plan_branches(self.robot, step["commands"], self._safe_height(), self.mm).starts

    def _safe_height(self) -> float:
        top = max(self.p.getAABB(b, physicsClientId=self.client)[1][2] for b in self.bodies.ids.values())
        return top / self.bodies.scale + SAFE_CLEARANCE_MM * self.mm

    def _command(self, c):
        op = c["command"]
        target = None if c.get("tcp") is None else pose_from_json(c["tcp"]) @ self.flip
        if op == "release":
            self._release(c)
        elif op == "grasp":
            self._grasp(float(c.get("force_n", self.gripper.closing_force)))
        elif op == "hold":
            log.debug("hold at %s: the environment is static during a step", c.get("at"))
        elif op == "move-to-contact":
            if c.get("keep") is not None:
                self._press_onto(target, np.asarray(c["keep"], float), float(c["keep_force_n"]))
            self._guarded(target, np.asarray(c["direction"], float), float(c["stop_force_n"]),
                          float(c["max_travel"]))
        elif op == "rotate":
            self._rotate(target, np.asarray(c["centre"], float))
        elif op == "screw":
            self._screw(c)
        elif op in PRESSES:
            PRESSES[op](self, c, target)
        elif target is not None and self.fresh:
            self._transit(target)
        elif target is not None:        # move, approach, depart and primitives added in YAML
            self._follow(self._line(self.tcp, target))
            self.tcp = target
        if target is not None:
            self.fresh = False

    def _recovering(self, c, where):
        """Command ``c``; where it fails and says what to do then
        (``on_failure``), that, and ``c`` again, at most ``attempts`` times."""
        recovery = c.get("on_failure") or {"attempts": 0, "commands": []}
        for attempt in range(int(recovery["attempts"]) + 1):
            try:
                self._command(c)
                return
            except (_Failure, PressFailure) as exc:
                if attempt == int(recovery["attempts"]):
                    if attempt:
                        raise type(exc)(f"{exc} ({attempt + 1} tries, its recovery between)") from None
                    raise
                log.info("%s failed (%s): its recovery, then again (%d of %d)", where, exc, attempt + 1,
                         recovery["attempts"])
                here = self.robot.tcp2world()   # from where it stopped
                here[:3, :3] = self.tcp[:3, :3]
                self.tcp = here
                for r in recovery["commands"]:
                    self._command(r)

    def _regrip_branch(self, flip, q, first):
        """The open hand onto the planned branch for the next piece of the step."""
        self.flip = flip
        self.robot.drive(q, on_step=self._tick, speed=0.5)
        self.tcp = first

    def _transit(self, target):
        """The way to a step's first pose, which the contract leaves to the
        executor: straight up to the safe height (50 mm over everything), across
        in joint space to the planned angles above the target, straight down.
        A joint move between far poses dips (from above one stud to the part
        table, 000's hand swept down to 6 mm through the bar and a head): the
        move across is made as much higher as keeps the hand above the top of
        everything by half the safe clearance on the kinematic copy."""
        _, q_over, over = self.plan[min(self.plan)]
        up = self.tcp.copy()
        up[2, 3] = max(up[2, 3], over[2, 3])
        if np.linalg.norm(up[:3, 3] - self.tcp[:3, 3]) > 1e-9:
            self._follow(self._line(self.tcp, up))
        floor = self._safe_height() - 0.5 * SAFE_CLEARANCE_MM * self.mm
        for lift in TRANSIT_LIFTS_MM:
            a, b = up.copy(), over.copy()
            a[2, 3] += lift * self.mm
            b[2, 3] += lift * self.mm
            try:
                q_a = self.robot.ik(a, self.robot.q, strict=True)
                q_b = self.robot.ik(b, q_over, strict=True)
            except PlanningError:
                continue
            if self.robot.lowest_between(q_a, q_b) >= floor:
                break
        else:
            raise PlanningError(f"no way across above everything to ({', '.join(f'{x:.1f}' for x in over[:3, 3])}): "
                                f"every joint move there dips below {floor:.1f}")
        if lift:
            log.debug("transit across %g mm higher: the joint move dips", lift)
            self._follow(self._line(up, a))
        self.robot.drive(q_b, on_step=self._tick, speed=0.5)
        if lift:
            self._follow(self._line(b, over))
        self._follow(self._line(over, target))
        self.tcp = target

    def _release(self, c):
        """Open the fingers to the command's ``opening`` (what the program's path
        checks assumed: wider, a finger landed on the bar beside a bolt's head),
        and at least ``RELEASE_MIN_GAP_MM`` off the part; without one, the whole
        stroke before a step's first motion, else ``RELEASE_GAP_MM`` off the part."""
        self._release_constraint()
        self.holding = False
        if self.threaded:
            self._hold_still(True)
        stroke, now = self.gripper.stroke * self.mm, self.robot.finger_opening()
        if c.get("opening") is not None:
            opening = max(float(c["opening"]), now + RELEASE_MIN_GAP_MM * self.mm)
        elif c.get("tcp") is None:
            opening = stroke
        else:
            opening = now + RELEASE_GAP_MM * self.mm
        self.robot.set_fingers(min(stroke, opening), self.cell.finger_force_open, self._tick)

    def _finger_contacts(self, enabled: bool):
        """Turn the contacts of the hand with the part off, the fingers held
        where they are, or on again with their grip."""
        self.robot.hold_fingers(not enabled)
        for link in self.robot.hand_links:
            self.p.setCollisionFilterPair(self.robot.id, self.bodies.ids[self.part], link, -1, int(enabled),
                                          physicsClientId=self.client)

    def _release_constraint(self):
        if self.constraint is not None:
            release_grip(self.p, self.client, self.constraint, self.bodies.ids[self.part])
            self.constraint = None

    def _hold_still(self, hold: bool, max_force: float = THREAD_HOLD_N):
        """Hold the part where it is, yielding above ``max_force`` (a part let go
        in its thread, which is not simulated, or in its fit), or let it go
        (``hold`` False) when the fingers take it again."""
        if self.still is not None:
            self.p.removeConstraint(self.still, physicsClientId=self.client)
            self.still = None
        if hold:
            self.still = hold_in_place(self.p, self.client, self.bodies.ids[self.part], max_force)

    def _hold_by_fit(self):
        """A part let go in its fit stays there (see :func:`holds.in_fit`)
        unless pushed with more than the cell's ``fit_hold_n``."""
        if self.cell.fit_hold_n <= 0 or self.still is not None:
            return
        part = self.bodies.ids[self.part]
        if not in_fit(self.p, self.client, part, [b for b in self.bodies.ids.values() if b != part], self.fit_axis):
            log.debug("%s: no walls on opposite sides; not held by its fit", self.part)
            return
        self._hold_still(True, self.cell.fit_hold_n)
        log.debug("%s: held by its fit (at most %g N)", self.part, self.cell.fit_hold_n)

    def _grasp(self, force):
        # The finger that touches first pushes the part alone until the other
        # comes; at the full force it tipped 000's head-2, standing on the part
        # table, a degree in the grasp, and a 0.1 mm fit takes a third of that.
        if 0 < self.cell.first_grip_n < force:
            self.robot.set_fingers(None, self.cell.first_grip_n / 2.0, self._tick)
        self.robot.set_fingers(None, force / 2.0, self._tick)
        body = self.bodies.ids[self.part]
        touching = self.robot.fingers_at(body, FINGER_TOUCH_MM / 1000.0)
        if len(touching) < len(self.robot.fingers):
            raise _Failure(f"the fingers close on {len(touching)} of {len(self.robot.fingers)} sides of "
                           f"{self.part}: the grasp misses it")
        self.holding = True
        if self.threaded:     # the thread lets go once the fingers hold the part
            self._hold_still(False)
        if self.cell.grasp == "attach":
            self._attach()

    def _attach(self):
        """Fix the part to the hand where it is now."""
        p, c = self.p, self.client
        body = self.bodies.ids[self.part]
        link = p.getLinkState(self.robot.id, self.cell.tcp_link, physicsClientId=c)
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=c)
        inv = p.invertTransform(link[4], link[5])
        rel = p.multiplyTransforms(inv[0], inv[1], pos, quat)
        self.constraint = p.createConstraint(self.robot.id, self.cell.tcp_link, body, -1, p.JOINT_FIXED,
                                             [0, 0, 0], rel[0], [0, 0, 0], rel[1], physicsClientId=c)
        p.changeConstraint(self.constraint, maxForce=1000, physicsClientId=c)

    def _guarded(self, target, direction, stop_force, max_travel):
        direction = direction / np.linalg.norm(direction)
        n = int(math.ceil(max_travel / (GUARD_STEP_MM * self.mm)))
        poses = []
        for k in range(1, n + 1):
            t = self.tcp.copy()
            t[:3, :3] = target[:3, :3]
            t[:3, 3] = self.tcp[:3, 3] + direction * k * GUARD_STEP_MM * self.mm
            poses.append(t)
        # Far from the expected contact the move is fast; the fine steps begin 2 mm before it.
        expected = float(direction @ (target[:3, 3] - self.tcp[:3, 3]))
        coarse = [t for t in poses[:: int(LINE_STEP_MM / GUARD_STEP_MM)]
                  if float(direction @ (t[:3, 3] - self.tcp[:3, 3])) < expected - 2.0 * self.mm]
        def touching():
            return self.part_force(direction) >= stop_force

        if self.thread_next:
            # A thread is not simulated, so nothing stops the part at the thread's
            # start, where the program expects the contact: it stops there.
            self._follow(self._line(self.tcp, target))
            self.tcp = target
            return

        if coarse and self._follow(coarse, watch=touching):
            self._ease(direction, stop_force, target)
            return
        fine = [t for t in poses if float(direction @ (t[:3, 3] - self.tcp[:3, 3])) >= expected - 2.0 * self.mm]
        # the last 2 mm slowly: a stiff contact overshoots the threshold by what
        # one physics step of travel presses into it
        if not self._follow(fine, watch=touching, slow=GUARD_SLOW):
            raise _Failure(f"no contact of {stop_force:g} N within {max_travel:g} of travel")
        self._ease(direction, stop_force, target)

    def _press_onto(self, target, keep, force):
        """Before a slide, along ``keep`` until the part is within a guard step
        of what it keeps contact with; not pressed (``force``) but in position
        from there: pressed, a block dragged in its channel jams (docs/simulation.md)."""
        keep, here = keep / np.linalg.norm(keep), self.robot.tcp2world()
        here[:3, :3] = target[:3, :3]
        for _ in range(int(KEEP_MAX_MM / GUARD_STEP_MM)):
            if self._gap_along(keep) <= GUARD_STEP_MM * self.mm:
                self.tcp = here
                return
            here = self._nudge(here, keep * GUARD_STEP_MM * self.mm)
        raise _Failure(f"the contacts it keeps are not felt within {KEEP_MAX_MM:g} mm along "
                       f"({', '.join(f'{x:.3f}' for x in keep)}); {force:g} N expected")

    def _gap_along(self, keep) -> float:
        """Scene units from the part to the nearest body facing it along ``keep`` (within 60 degrees)."""
        p, c = self.p, self.client
        part, reach = self.bodies.ids[self.part], KEEP_MAX_MM * self.mm * self.bodies.scale
        gaps = [x[8] for b in self.bodies.ids.values() if b != part
                for x in p.getClosestPoints(part, b, reach, physicsClientId=c) if float(np.dot(x[7], keep)) < -0.5]
        return min(gaps) / self.bodies.scale if gaps else math.inf

    def _ease(self, direction, stop_force, target):
        """After a guarded stop, back off until the contact force is a share of
        the threshold (``EASE_LEFT``): a position-controlled arm that stops on a
        force keeps pressing with what it overshot (tens of newtons), and the
        next move would drag the part along the surface it pressed on."""
        here = self.robot.tcp2world()
        here[:3, :3] = target[:3, :3]
        for _ in range(int(EASE_MAX_MM / GUARD_STEP_MM)):
            if self.part_force(direction) <= (EASE_LEFT_SLIDING if self.slide_next else EASE_LEFT) * stop_force:
                break
            here = self._nudge(here, -direction * GUARD_STEP_MM * self.mm / 2.0)
        self.tcp = here

    def _nudge(self, here, by):
        """The TCP pose ``here`` moved by ``by``, driven there at once."""
        here = here.copy()
        here[:3, 3] += by
        self.robot.drive(self.robot.ik(here, self.robot.q, strict=True), on_step=self._tick, settle=False)
        self.robot.step(2, self._tick)
        return here

    def _rotate(self, target, centre):
        self._follow(arc(self.tcp, centre, target, TURN_STEP_DEG))
        self.tcp = target

    def _screw(self, c):
        # The thread guides the part along the helix; it is not simulated, so the
        # part is held to the hand for the screw's duration (as by its thread),
        # and its thread is its contact: it meets nothing else while it turns.
        # (A nut a tenth of a millimetre off its stud's axis in the fingers was
        # forced through the stud by the helix, with kilonewtons, and slipped.)
        guide = self.constraint is None
        part = self.bodies.ids[self.part]
        others = [b for b in self.bodies.ids.values() if b != part]
        start = self.bodies.object2world(self.p, self.client, self.part)
        set_collisions(self.p, self.client, part, others, False)
        if guide:
            # fixed to the hand, the part needs no fingers: their contacts with a
            # CAD nut's 138 pieces made a physics step 40 times slower
            self._attach()
            self._finger_contacts(False)
        poses = helix(self.tcp, c, TURN_STEP_DEG)
        self._follow(poses)
        self.tcp = poses[-1]
        self.threaded = True
        # in its thread the part meets nothing but the fingers: the regrasp cycles
        # need no finer step than the fingers' grip on it
        self.robot.set_time_step(self.cell.thread_time_step or self.cell.time_step)
        if guide:
            self._finger_contacts(True)
            self._release_constraint()
        # In its thread the part meets nothing but the fingers until the step ends,
        # between the turns too: held there, it had nothing to meet, and a CAD nut's
        # 138 pieces against its bolt's mesh made every physics step 8 times slower.
        self.unthread = (part, others)
        onto_thread(self.p, self.client, self.bodies, self.part, start, c)


class _Failure(Exception):
    """A command that ran but did not do what the contract says (internal)."""
