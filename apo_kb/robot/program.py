"""Robot programs: a recognised step expanded into commands a robot can execute.

A step's program follows the knowledge base's step skeleton
(``task_models/step_skeleton.yaml``, 000 section 4.7): grasp the object where it
waits, detach it (a-to-s), carry it above the safe height to the approach
position (s-to-s), the task models' macros, and let go. Each macro step is a
primitive command whose arguments are formulas over the section's values.

Every command carries, in the world frame and the scene's units, the tool
centre point's pose and the manipulated object's pose at its end, and whether
the object is carried (the contract of ``docs/programs.md``): positions in the
macros are of the object's origin (or, in sections with ``frame: hand``, of the
tool centre point), and the TCP follows from the grasp while the object is
carried. Commands that change nothing are left out; a screw longer than the
wrist's turn is split into regrasp cycles. Every motion is checked for
collisions before the program is returned (:mod:`apo_kb.robot.path_check`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import FormulaError, KnowledgeError, RecognitionError
from ..geometry.poses import matrix_about_axis, matrix_from_rpy_deg, rotation_angle_deg
from ..knowledge.formulas import parse_formula
from ..reasoning.instantiation import slot_values
from ..reasoning.observables import OBSERVABLES, SlotContext, observe
from ..tolerances import mm_per_unit
from .grasp import tcp_in_object
from .path_check import PATH_STEP_DEG, PATH_STEP_MM, PathScene, check_paths, poses_along
from .paths import blocking, gripper_solid, translation_sweep

__all__ = ["Command", "step_program", "GUARD_OVERTRAVEL_MM", "KEEP_FORCE_SHARE", "SCREW_TORQUE_NM", "SEARCH_RADIUS_MM", "SEARCH_PITCH_MM"]

#: How far past the expected contact a guarded move may travel before it is a
#: failure, in mm (scaled to the scene's unit).
GUARD_OVERTRAVEL_MM = 5.0
#: Torque limit of a screwing turn, newton metres (an M8 bolt's seating torque).
SCREW_TORQUE_NM = 2.0
#: How far across its direction a search-insert looks for the hole, and the
#: pitch of its spiral, mm: the position an observation gives is good to about
#: a millimetre (docs/observation.md), a peg's clearance in its bore a few tenths.
SEARCH_RADIUS_MM = 3.0
SEARCH_PITCH_MM = 0.5
#: How hard a slide presses onto the contacts it keeps, as a share of the
#: contact force that stops a guarded move: enough to stay on them, little
#: enough that their friction does not turn the part in the fingers.
KEEP_FORCE_SHARE = 0.1
#: Below this, a translation (scene units) or a turn (degrees) is no motion.
_STILL = 1e-9


@dataclass
class Command:
    """One executable command.

    Attributes
    ----------
    op : str
        The primitive's id (move, rotate, approach, depart, move-to-contact,
        grasp, release, hold, screw, or one added in YAML).
    section : str
        The part of the step it belongs to (a skeleton section's id, or a task
        model id for the recognised arcs).
    tcp : (4, 4) float or None
        The tool centre point's pose at the end of the command; None before
        the first motion.
    obj : (4, 4) float
        The manipulated object's pose at the end of the command.
    carried : bool
        Whether the gripper holds the object at the end of the command.
    args : dict
        The command's own fields (``direction``, ``distance``, ``centre``,
        ``stop_force_n``, ``max_travel``, ``axis``, ``axis_point``, ``pitch``,
        ``angle_deg``, ``handedness``, ``torque_nm``, ``opening``, ``at`` and the arguments
        of primitives added in YAML).
    recovery : (int, list of Command) or None
        What to do when the command fails, from its macro step's ``on_failure``:
        how many more tries, and the commands before each (made from the
        state the command starts in).
    """

    op: str
    section: str
    tcp: np.ndarray | None
    obj: np.ndarray
    carried: bool
    args: dict = field(default_factory=dict)
    recovery: tuple | None = None

    def __repr__(self) -> str:
        at = "" if self.tcp is None else " tcp at (" + ", ".join(f"{round(float(x), 3) + 0.0:g}" for x in self.tcp[:3, 3]) + ")"
        return f"Command({self.op} in {self.section}{at}{', carrying' if self.carried else ''})"


@dataclass
class _State:
    obj: np.ndarray
    tcp: np.ndarray | None
    grasp: np.ndarray          # the TCP in the object's frame, while carried
    carried: bool = False


def step_program(step, kb, gripper=None) -> list[Command]:
    """The commands of one recognised step (see the module docstring)."""
    if kb.skeleton is None:
        raise KnowledgeError("expected a step skeleton (kind: step_skeleton) in the knowledge base; found none")
    gripper = gripper or kb.gripper()
    before = step.before.objects[step.manipulated]
    state = _State(before.object2world.copy(), None, tcp_in_object(step.grasp))
    ctx = SlotContext(step, None, step.arcs[-1].position, None, step.grasp)
    out: list[Command] = []
    for name, macro, values, types, frame, fallback in _sections(step, kb, ctx):
        for idx, st in enumerate(macro.steps):
            where = macro.step_where[idx] if idx < len(macro.step_where) else {}
            start = replace(state, obj=state.obj.copy(), tcp=None if state.tcp is None else state.tcp.copy())
            made = _expanded(kb, macro, st, where, values, types, (name, frame), state, step, gripper)
            # the section's recovery is for the commands that can fail (a grasp on nothing)
            rec = macro.recovery.get(idx, fallback if kb.primitives[st["command"]].fails else None)
            if rec is not None and made:
                # a step made of several commands (a screw's cycles) recovers at its first
                again = [c for r, w in zip(rec.steps, rec.step_where)
                         for c in _expanded(kb, macro, r, w, values, types, (name, frame), start, step, gripper,
                                            keep=True)]
                made[0] = replace(made[0], recovery=(rec.attempts, again))
            out.extend(made)
    check_paths(out, step, gripper)
    for k, c in enumerate(out):
        if c.recovery and k:   # its motions from where the failed command starts
            check_paths([out[k - 1], *c.recovery[1]], step, gripper)
    return out


def _expanded(kb, macro, st, where, values, types, section, state, step, gripper, keep=False) -> list[Command]:
    """The commands of macro step ``st`` (its arguments' places ``where``);
    ``state`` moves to their end."""
    name, frame = section
    prim = kb.primitives[st["command"]]
    args = _arguments(macro, st, where, prim, values, types, name)
    return _commands(name, prim.id, args, frame, state, step, gripper, keep)


def _sections(step, kb, ctx):
    """(name, macro, values, types, frame, recovery) of each section of the
    skeleton; ``recovery`` the section's, for its macro steps without one."""
    for s in kb.skeleton.sections:
        if step.turn is not None and not s.in_place:  # turned in place: not detached nor carried
            continue
        if s.is_arcs:
            for arc in step.arcs:
                yield (arc.model.id, kb.macro(arc.model.macro), dict(arc.slots),
                       {x.symbol: x.type for x in arc.model.slots}, s.frame, None)
        elif s.model is not None:
            model = kb.model(s.model)
            values, types = slot_values(model, ctx, s.bind)
            yield s.id, kb.macro(model.macro), values, types, s.frame, s.recovery
        else:
            values = {sym: observe(oid, ctx) for sym, oid in s.bind}
            types = {sym: OBSERVABLES[oid].type for sym, oid in s.bind}
            yield s.id, kb.macro(s.macro), values, types, s.frame, s.recovery


def _arguments(macro, st, where, prim, values, types, section) -> dict:
    args = {}
    for a in prim.arguments:
        if a["name"] not in st:   # an optional argument the macro step leaves out
            continue
        text = st[a["name"]]
        if a["type"] == "rotation":
            args[a["name"]] = np.asarray(values[str(text).strip()], float)
            continue
        syms = {k: types.get(k, "scalar" if np.ndim(v) == 0 else "vector") for k, v in values.items()}
        w = where.get(a["name"])
        loc = (w.file, w.line, w.column) if w else ()
        f = parse_formula(text, {k: syms[k] for k in syms if k in macro.parameters}, *loc)
        missing = [s for s in f.symbols if s not in values]
        if missing:
            raise RecognitionError(f"macro {macro.id}: no value for {', '.join(missing)} in {section}")
        try:
            args[a["name"]] = f.evaluate(**{s: values[s] for s in f.symbols})
        except FormulaError as exc:
            raise FormulaError(f"macro {macro.id}, command {st['command']}, argument {a['name']} (in {section}): "
                               f"{exc.message}", *loc) from None
    return args


def _emit(section, op, state, **args) -> Command:
    return Command(op, section, None if state.tcp is None else state.tcp.copy(), state.obj.copy(),
                   state.carried, args)


def _move_tcp(state, tcp):
    state.tcp = tcp
    if state.carried:
        state.obj = tcp @ np.linalg.inv(state.grasp)


def _move_obj(state, obj):
    state.obj = obj
    if state.carried:
        state.tcp = obj @ state.grasp


def _translated(t, v):
    out = t.copy()
    out[:3, 3] = out[:3, 3] + v
    return out


def _commands(section, op, args, frame, state, step, gripper, keep: bool = False) -> list[Command]:
    """The commands of one macro step; the state moves to their end. With
    ``keep`` (a recovery's, made from where its command starts, run from where
    the robot stopped) a motion to where the state already is is kept."""
    if op == "screw":
        return _screw(section, args, state, step, gripper)
    if state.tcp is None:
        if op == "release":   # before the first motion
            return [_emit(section, op, state, opening=opening_of(step, gripper))]
        if op in ("grasp", "hold") and "to" not in args:
            return [_emit(section, op, state, **_plain(args))]
        state.tcp = state.obj @ state.grasp  # the grasp's orientation; the first motion sets the place
    if "orientation" in args:  # turn the object in place, about its origin
        target = matrix_from_rpy_deg(args["orientation"])
        if rotation_angle_deg(target.T @ state.obj[:3, :3]) <= _STILL and not keep:
            return []
        centre = state.obj[:3, 3].copy()
        new = state.obj.copy()
        new[:3, :3] = target
        _move_obj(state, new)
        return [_emit(section, op, state, centre=centre)]
    if "to" in args:
        target = np.asarray(args["to"], float)
        current = (state.tcp if frame == "hand" else state.obj)[:3, 3]
        # A user's primitive may have arguments beside its target (a press's
        # force): they are kept, and such a command is kept where it stays put.
        others = _plain({k: v for k, v in args.items() if k != "to"})
        still = np.linalg.norm(target - current) <= _STILL
        if still and set(others) <= {"along"} and not keep:
            return []
        if frame == "hand":
            _move_tcp(state, _translated(state.tcp, target - current))
        else:
            _move_obj(state, _translated(state.obj, target - current))
        extra = {k: v for k, v in others.items() if k != "along"}
        if (op == "move-to-contact" or "along" in args) and not still:
            d = target - current
            extra["direction"] = d / np.linalg.norm(d)
        elif "along" in args:   # in place: the direction it was told
            extra["direction"] = others["along"] / np.linalg.norm(others["along"])
        if op in ("move-to-contact", "mesh", "snap", "search-insert"):   # the force that says a contact is met
            scale = 1.0 / _mm(step)
            extra.update(stop_force_n=gripper.contact_force,
                         max_travel=float(np.linalg.norm(target - current)) + GUARD_OVERTRAVEL_MM * scale)
        keep = extra.pop("keep", None)
        if keep is not None and np.linalg.norm(keep) > _STILL:   # pressed onto the contacts it keeps
            extra.update(keep=keep / np.linalg.norm(keep), keep_force_n=KEEP_FORCE_SHARE * gripper.contact_force)
        if op == "search-insert":   # how far off the observation may have put the hole
            extra.update(search_radius=SEARCH_RADIUS_MM * scale, search_pitch=SEARCH_PITCH_MM * scale)
        return [_emit(section, op, state, **extra)]
    if "distance" in args and "along" in args:
        along = np.asarray(args["along"], float)
        along = along / np.linalg.norm(along)
        _move_tcp(state, _translated(state.tcp, along * float(args["distance"])))
        return [_emit(section, op, state, direction=along, distance=float(args["distance"]))]
    if op == "grasp":
        state.carried = True
        state.tcp = state.obj @ state.grasp
        return [_emit(section, op, state, force_n=gripper.closing_force)]
    if op == "release":
        state.carried = False
        return [_emit(section, op, state, opening=opening_of(step, gripper))]
    return [_emit(section, op, state, **_plain(args))]


def _plain(args) -> dict:
    return {k: (float(v) if np.ndim(v) == 0 else np.asarray(v, float)) for k, v in args.items()}


def opening_of(step, gripper) -> float:
    """How far apart (scene units) the fingers open to let go of and to come
    to the step's part: its grasp's opening, else the gripper's default; the
    width every path check of the step assumes."""
    if step.grasp is not None and step.grasp.opening is not None:
        return float(step.grasp.opening)
    return gripper.default_opening / _mm(step)


def _mm(step) -> float:
    return mm_per_unit(step.after.unit)


def _screw(section, args, state, step, gripper) -> list[Command]:
    """Turns about the thread axis through the object's origin, advancing by the
    pitch: a helix. Each cycle turns as far as the closed gripper, carried along
    the helix, meets nothing but the part, and as the wrist allows; then the
    gripper lets go, withdraws, turns back to where the next cycle has the most
    room and its fingers come down freely, and closes again."""
    axis = np.asarray(args["axis"], float)
    axis = axis / np.linalg.norm(axis)
    pitch, turns, hand = float(args["pitch"]), float(args["turns"]), 1.0 if float(args["hand"]) >= 0 else -1.0
    helix = _Helix(state, step, gripper, axis, pitch, hand, np.asarray(args["about"], float))
    total = abs(turns) * 360.0
    if abs(float(state.tcp[:3, 2] @ axis)) < _WRIST_AXIS_COS:
        return [_swing(section, state, step, helix, total)]
    span = gripper.wrist_turn_deg
    wrist = span / 2.0  # the wrist's turn within its range: a grasp is made at mid-range
    out, done = [], 0.0
    while total - done > _STILL:
        limit = min(span - wrist, total - done)
        angle = helix.room(state.tcp, state.obj, limit)
        if angle < min(_MIN_CYCLE_DEG, limit) - _STILL:  # no room this way: regrasp first
            back = helix.best_back_turn(state, wrist, total - done)
            out.extend(_regrasp(section, state, axis, -hand * back, step, gripper, helix.line_point(state.obj)))
            wrist -= back
            limit = min(span - wrist, total - done)
            angle = helix.room(state.tcp, state.obj, limit)
        if angle < min(_MIN_CYCLE_DEG, limit) - _STILL:
            raise RecognitionError(f"no room to screw {step.manipulated}: the gripper's fingers meet "
                                   f"something within {angle:.0f} degrees of the grasp")
        point = helix.line_point(state.obj)
        _move_obj(state, helix.turn(state.obj, angle) @ state.obj)
        out.append(_emit(section, "screw", state, axis=axis, axis_point=point, pitch=pitch, angle_deg=angle,
                         handedness="right" if hand > 0 else "left", torque_nm=SCREW_TORQUE_NM))
        done += angle
        wrist += angle
        if total - done > _STILL:
            back = helix.best_back_turn(state, wrist, total - done)
            out.extend(_regrasp(section, state, axis, -hand * back, step, gripper, helix.line_point(state.obj)))
            wrist -= back
    return out


def _swing(section, state, step, helix, total) -> Command:
    """A turn about an axis across the hand's own (a lid on its hinge): the
    arm carries the hand round the axis, the wrist's turn does not run out,
    so it is one motion, free of collisions all the way."""
    angle = helix.room(state.tcp, state.obj, total)
    if angle < total - _STILL:
        raise RecognitionError(f"no room to turn {step.manipulated} about its axis: the gripper meets "
                               f"something {angle:.0f} degrees into the {total:.0f}")
    point = helix.line_point(state.obj)
    _move_obj(state, helix.turn(state.obj, total) @ state.obj)
    return _emit(section, "screw", state, axis=helix.axis, axis_point=point, pitch=helix.pitch, angle_deg=total,
                 handedness="right" if helix.hand > 0 else "left", torque_nm=SCREW_TORQUE_NM)


#: A turn axis within this of the hand's approach axis is the wrist's to turn
#: (cycles and regrasps); farther from it, the arm swings the hand round it.
_WRIST_AXIS_COS = 0.9

#: The shortest turn of a screwing cycle worth a regrasp, degrees.
_MIN_CYCLE_DEG = 10.0
#: Angular step of the collision search along the helix, degrees.
_ARC_STEP_DEG = 5.0
#: Step between the candidate back-turns of a regrasp, degrees; where none of
#: them is free, the finer step (fingers beside an obstacle are free in a few
#: degrees of the turn only: 000_bar's bolt seats beside the bar).
_BACK_STEP_DEG = 15.0
_FINE_BACK_STEP_DEG = 5.0


class _Helix:
    """The screw's helix and the gripper's collisions along it."""

    def __init__(self, state, step, gripper, axis, pitch, hand, about):
        self.step, self.gripper, self.axis, self.pitch, self.hand = step, gripper, axis, pitch, hand
        self.about = about
        self.scale = 1.0 / _mm(step)
        self.opening = opening_of(step, gripper)
        self._blocking, self._solid, self._sweep = blocking, gripper_solid, translation_sweep
        self._paths = None

    @property
    def paths(self) -> PathScene:
        """The step's scene for the path check's criterion (built when first needed)."""
        if self._paths is None:
            self._paths = PathScene(self.step, self.gripper, self.opening)
        return self._paths

    def _cuts(self, tcps, obj_pose=None) -> bool:
        """Whether the gripper at any of ``tcps`` (n, 4, 4) cuts into something
        by the path check's measure (the part at ``obj_pose`` an obstacle too)."""
        return bool(self.paths.gripper_collisions(np.asarray(tcps), obj_pose, first=True))

    def line_point(self, obj) -> np.ndarray:
        """The point of the axis (through ``about``) nearest ``obj``'s origin."""
        d = obj[:3, 3] - self.about
        return self.about + (d @ self.axis) * self.axis

    def turn(self, obj, angle) -> np.ndarray:
        """The rigid motion (4, 4) of ``angle`` degrees along the helix about the axis."""
        point = self.line_point(obj)
        t = np.eye(4)
        t[:3, :3] = matrix_about_axis(self.axis, self.hand * angle)
        t[:3, 3] = point - t[:3, :3] @ point + self.axis * self.pitch * angle / 360.0
        return t

    def _free(self, tcp) -> bool:
        if not self.paths.gripper_touches(tcp):  # no box meets anything: nothing to cut into
            return True
        g = self._solid(self.gripper, self.opening, tcp, self.scale)
        return not self._blocking(self.step.after, g, exclude=(self.step.manipulated,))

    def turns(self, obj, angles) -> np.ndarray:
        """:meth:`turn` for each of ``angles`` (n,) at once: (n, 4, 4)."""
        from scipy.spatial.transform import Rotation  # heavy: import apo_kb must not pay for it
        angles = np.asarray(angles, float)
        point = self.line_point(obj)
        out = np.repeat(np.eye(4)[None], len(angles), axis=0)
        r = Rotation.from_rotvec(np.outer(np.radians(self.hand * angles), self.axis)).as_matrix()
        out[:, :3, :3] = r
        out[:, :3, 3] = point - r @ point + np.outer(angles * self.pitch / 360.0, self.axis)
        return out

    def room(self, tcp, obj, limit) -> float:
        """How far (degrees, up to ``limit``) the closed gripper can turn along
        the helix: free at each of the search's steps and, between them, at the
        path check's resolution."""
        grid = [min(float(d), limit) for d in np.arange(_ARC_STEP_DEG, limit + _ARC_STEP_DEG, _ARC_STEP_DEG)]
        # the path check's samples of every step at once (one call, not one a step)
        between, step_of = [], []
        for k, (a, b) in enumerate(zip([0.0] + grid, grid)):
            n = max(1, int(np.ceil((b - a) / PATH_STEP_DEG)))
            between.extend(np.linspace(a, b, n + 1)[1:])
            step_of.extend([k] * n)
        hit = self.paths.gripper_collisions(self.turns(obj, between) @ tcp, None, first=True)
        cut = step_of[hit[0][0]] if hit else len(grid)
        done = 0.0
        for k, d in enumerate(grid):
            if k == cut or not self._free(self.turn(obj, d) @ tcp):
                return done
            done = d
        return float(limit)

    def best_back_turn(self, state, wrist, remaining) -> float:
        """The back-turn (at most the wrist's present turn ``wrist``) after which
        the open fingers come down freely and the next cycle has the most room."""
        coarse = np.arange(wrist, _ARC_STEP_DEG / 2, -_BACK_STEP_DEG)
        best, room = self._best_of(coarse, state, wrist, remaining)
        if best is None or room < min(_MIN_CYCLE_DEG, remaining) - _STILL:
            fine = [b for b in np.arange(wrist, _ARC_STEP_DEG / 2, -_FINE_BACK_STEP_DEG)
                    if not np.isclose(coarse, b).any()]
            other, more = self._best_of(fine, state, wrist, remaining)
            if other is not None and more > room + _STILL:
                best = other
        if best is None:
            raise RecognitionError(f"no free regrasp for {self.step.manipulated} while screwing: the fingers "
                                   f"meet something at every turn back")
        return best

    def _best_of(self, candidates, state, wrist, remaining) -> tuple:
        """``(back-turn, room)``: of the back-turns ``candidates``, the one after
        which the open fingers come down freely and the next cycle has the most
        room (None and -1 where none is free)."""
        span = self.gripper.wrist_turn_deg
        up = -state.tcp[:3, 2]
        lift = self.step.settings.grasp_clearance
        best, room = None, -1.0
        for b in candidates:
            rot = np.eye(4)  # a turn of the open gripper alone: no advance
            rot[:3, :3] = matrix_about_axis(self.axis, -self.hand * b)
            point = self.line_point(state.obj)
            rot[:3, 3] = point - rot[:3, :3] @ point
            down = rot @ state.tcp
            above = _translated(down, up * lift)
            sweep = self._sweep(self.gripper, self.opening, above, down, self.scale)
            if self._blocking(self.step.after, sweep, exclude=(self.step.manipulated,)) or \
                    self._cuts(poses_along(above, down, PATH_STEP_MM * self.scale), state.obj):
                continue
            limit = min(span - (wrist - b), remaining)
            here = self.room(down, state.obj, limit)
            if here > room + _STILL:
                best, room = float(b), here
            if room >= limit - _STILL:
                break
        return best, room


def _regrasp(section, state, axis, angle, step, gripper, point) -> list[Command]:
    """Open, withdraw the fingers off the part, turn the wrist back by ``angle``
    about the axis, come back and close."""
    state.carried = False
    lift = step.settings.grasp_clearance
    out = [_emit(section, "release", state, opening=opening_of(step, gripper))]
    up = -state.tcp[:3, 2]  # from the fingertips toward the palm
    _move_tcp(state, _translated(state.tcp, up * lift))
    out.append(_emit(section, "depart", state, direction=up, distance=lift))
    back = np.eye(4)
    back[:3, :3] = matrix_about_axis(axis, angle)
    point = np.asarray(point, float)  # on the thread's axis
    back[:3, 3] = point - back[:3, :3] @ point
    state.tcp = back @ state.tcp
    out.append(_emit(section, "rotate", state, centre=point.copy()))
    _move_tcp(state, _translated(state.tcp, -up * lift))
    out.append(_emit(section, "approach", state, direction=-up))
    state.grasp = np.linalg.inv(state.obj) @ state.tcp
    state.carried = True
    out.append(_emit(section, "grasp", state, force_n=gripper.closing_force))
    return out
