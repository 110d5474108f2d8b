"""The observables: what a task-model slot can be filled with from an observation.

A slot with ``observe: <id>`` takes its value from this registry: each entry is
registered by :func:`observable` with its id, its value type and what it is,
on the function that computes it from a :class:`SlotContext`. Adding an
observable is this one edit; the knowledge check refuses slots that name an id
not registered here. Settings (safe height, distances) are observables too:
they come from the step's settings rather than from a pose.

numpy is imported inside the compute functions: the knowledge check imports
this registry on every load, and a command-line query must not pay for numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import RecognitionError

__all__ = ["Observable", "OBSERVABLES", "observable", "SlotContext", "observe", "kept_contacts"]


@dataclass(frozen=True)
class Observable:
    """A registered observable: id, value type, description, compute function."""

    id: str
    type: str
    description: str
    compute: object


#: The observables by stable id.
OBSERVABLES: dict[str, Observable] = {}


def observable(oid: str, type_: str, description: str):
    """Register the decorated function as the compute function of ``oid``."""
    def register(fn):
        OBSERVABLES[oid] = Observable(oid, type_, description, fn)
        return fn
    return register


@dataclass(frozen=True)
class SlotContext:
    """What an observable is computed from.

    Attributes
    ----------
    step : Step
        The step being instantiated (worlds, contacts, settings, arcs so far).
    arc : ArcStep or None
        The arc whose slots are filled (None for the skeleton's own sections).
    position : (3,) float
        Where the arc ends: the object's position after it.
    approach : (3,) float or None
        The direction the arc's final motion comes from (AN).
    grasp : Grasp or None
        The chosen grasp, once known.
    """

    step: object
    arc: object
    position: object
    approach: object
    grasp: object = None

    @property
    def after(self):
        return self.step.after.objects[self.step.manipulated]

    @property
    def before(self):
        return self.step.before.objects[self.step.manipulated]

    @property
    def model_id(self) -> str:
        return self.arc.model.id if self.arc is not None else "the step skeleton"


def observe(oid: str, ctx: SlotContext):
    """The value of observable ``oid`` in ``ctx``."""
    try:
        obs = OBSERVABLES[oid]
    except KeyError:
        raise RecognitionError(f"observable {oid!r} is not registered (task model {ctx.model_id})") from None
    return obs.compute(ctx)


# ------------------------------------------------------------------ the object's pose


@observable("object-position", "vector", "final position of the manipulated object's body origin, world frame")
def _object_position(ctx):
    import numpy as np

    return np.array(ctx.position, dtype=float)


@observable("object-orientation", "rotation", "final orientation of the manipulated object")
def _object_orientation(ctx):
    from ..geometry.poses import rpy_deg_from_matrix

    return rpy_deg_from_matrix(ctx.after.object2world[:3, :3])


@observable("start-position", "vector", "position of the manipulated object before the step (on the part table)")
def _start_position(ctx):
    return ctx.before.object2world[:3, 3].copy()


@observable("start-orientation", "rotation", "orientation of the manipulated object before the step")
def _start_orientation(ctx):
    from ..geometry.poses import rpy_deg_from_matrix

    return rpy_deg_from_matrix(ctx.before.object2world[:3, :3])


@observable("start-support-direction", "vector",
            "admissible direction of the object's relation before the step (the part table's normal)")
def _start_support(ctx):
    import numpy as np

    c = ctx.step.start.relation.centre
    return np.asarray(c if c is not None else ctx.step.settings.up, float)


@observable("lifted-position", "vector",
            "position of the object before the step, lifted off its support by the depart distance")
def _lifted_position(ctx):
    return _start_position(ctx) + _start_support(ctx) * ctx.step.settings.depart_distance


# ------------------------------------------------------------------ directions


@observable("region-centre", "vector", "centre direction of the admissible region of the relation after the step")
def _region_centre(ctx):
    return ctx.approach


@observable("new-contact-direction", "vector",
            "centre direction of the admissible region of the contacts the step adds")
def _new_contact_direction(ctx):
    return ctx.approach


def kept_contacts(step, arc) -> list:
    """The contacts the arcs of ``step`` before ``arc`` made: what it keeps."""
    k = next((i for i, a in enumerate(step.arcs) if a is arc), 0)
    return [c for a in step.arcs[:k] for c in a.new_contacts]


@observable("kept-contact-direction", "vector",
            "centre direction of the admissible region of the contacts the step's earlier arcs made, "
            "which a slide keeps by pressing against it; zero where they admit no one direction to press "
            "(two opposite faces, a shaft in its hole) or none were made")
def _kept_contact_direction(ctx):
    import numpy as np

    from ..geometry.classifier import classify

    kept = kept_contacts(ctx.step, ctx.arc)
    if not kept:
        return np.zeros(3)
    normals = np.vstack([c.normals for c in kept])
    r = classify(normals, tolerance_deg=ctx.step.end.world.tolerances.angle_deg)
    if r.centre is None:
        return np.zeros(3)
    # pressed along it, the part must bear on a kept face and pull off none (a
    # shaft's centre is along its axis, square to every normal of its hole)
    along = normals @ np.asarray(r.centre, float)
    if along.max() <= math.sin(math.radians(ctx.step.end.world.tolerances.angle_deg)) or along.min() < -1e-9:
        return np.zeros(3)
    return np.asarray(r.centre, float)


@observable("insertion-axis", "vector",
            "axis of a 3d-e or 3d-h relation, pointing out toward where the object came from")
def _insertion_axis(ctx):
    return ctx.approach


@observable("approach-distance", "scalar",
            "how far the object moves along AN from where its contact surfaces clear the environment's "
            "to its place, plus the gripper's clearance")
def _approach_distance(ctx):
    import numpy as np

    # Along AN, the object's contact surfaces must start beyond the far end of
    # the environment's: a pin 70 long in a bore 36 deep travels 36, a peg
    # pushed 30 through a plate 9 thick travels 39, a block set on a table 0.
    step, an = ctx.step, ctx.approach
    travel = 0.0
    for c in (ctx.arc.new_contacts or step.end.contacts):
        near = ctx.after.surface_triangles(c.manipulated_surface.index).reshape(-1, 3) @ an
        far = step.after.objects[c.environment].surface_triangles(c.environment_surface.index).reshape(-1, 3) @ an
        if near.size and far.size:
            travel = max(travel, float(far.max() - near.min()))
    return travel + step.settings.grasp_clearance


@observable("approach-position", "vector", "the approach position of the step's own task model")
def _approach_position(ctx):
    first = ctx.step.arcs[0]
    return first.slots.get("AP", first.position)


# ------------------------------------------------------------------ the grasp


@observable("grasp-position", "vector", "grasp point of the chosen grasp, world frame")
def _grasp_position(ctx):
    return ctx.after.object2world[:3, :3] @ ctx.grasp.position + ctx.position


@observable("grasp-approach", "vector", "approach direction of the chosen grasp's gripper, world frame")
def _grasp_approach(ctx):
    return ctx.after.object2world[:3, :3] @ ctx.grasp.approach


@observable("start-grasp-position", "vector", "grasp point of the chosen grasp where the object waits, world frame")
def _start_grasp_position(ctx):
    t = ctx.before.object2world
    return t[:3, :3] @ ctx.grasp.position + t[:3, 3]


@observable("start-grasp-approach", "vector",
            "approach direction of the chosen grasp's gripper where the object waits, world frame")
def _start_grasp_approach(ctx):
    return ctx.before.object2world[:3, :3] @ ctx.grasp.approach


#: Observables that need the chosen grasp (filled after it is chosen).
GRASP_OBSERVABLES = frozenset({"grasp-position", "grasp-approach", "start-grasp-position", "start-grasp-approach"})


# ------------------------------------------------------------------ threads and hands


def _mated(ctx, what: str = "thread", prop: str | None = None):
    # the contact the model's mechanical-mate condition bound comes first
    contacts = ctx.step.end.contacts
    bound = [v.contact for v in ctx.step.verdicts if v.model == ctx.model_id and v.holds
             and v.condition == "mechanical-mate" and v.contact is not None]
    order = bound + [i for i in range(len(contacts)) if i not in bound]
    mates = [(contacts[i], m) for i in order for m in contacts[i].mates if m.holds
             and (prop is None or prop in contacts[i].properties["manipulated"])]
    if not mates:
        raise RecognitionError(f"task model {ctx.model_id} needs a mated {what}; no contact of "
                               f"{ctx.step.manipulated} mates")
    c, _ = mates[0]
    return c, {**c.properties["environment"], **c.properties["manipulated"]}


def _overlap(ctx, c) -> float:
    """How far contact ``c``'s two surfaces overlap along AN in the final pose."""
    out = ctx.approach  # AN: out of the mate, toward where the part came from
    m = ctx.after.surface_triangles(c.manipulated_surface.index).reshape(-1, 3) @ out
    e = ctx.step.after.objects[c.environment].surface_triangles(c.environment_surface.index).reshape(-1, 3) @ out
    return max(0.0, float(e.max() - m.min()))


@observable("thread-pitch", "scalar", "pitch of the mated bolt-nut thread")
def _thread_pitch(ctx):
    _, props = _mated(ctx)
    bolt, nut = props.get("bolt", {}), props.get("nut", {})
    return float(bolt.get("pitch", nut.get("pitch")))


@observable("thread-depth", "scalar", "the shorter threaded length of the mated bolt and nut (their properties)")
def _thread_depth(ctx):
    _, props = _mated(ctx)
    return float(min(props.get("bolt", {}).get("depth", math.inf), props.get("nut", {}).get("depth", math.inf)))


@observable("thread-engagement", "scalar",
            "how far the part travels along the axis from first engagement (its thread's leading end at the "
            "mating thread's entry) to the final pose")
def _thread_engagement(ctx):
    return _overlap(ctx, _mated(ctx)[0])


@observable("mesh-engagement", "scalar",
            "how far the part travels along the axis from where its teeth meet the mated gear's to the final pose")
def _mesh_engagement(ctx):
    return _overlap(ctx, _mated(ctx, "gear", "gear")[0])


@observable("snap-engagement", "scalar",
            "how far the part travels along the axis from where it first reaches into the mated object to the final pose")
def _snap_engagement(ctx):
    c, _ = _mated(ctx, "snap hook", "snap-hook")
    out = ctx.approach
    m = ctx.after.world_vertices @ out
    e = ctx.step.after.objects[c.environment].world_vertices @ out
    return max(0.0, float(e.max() - m.min()))


@observable("snap-push-force", "scalar", "the push (N) that bends every mated snap hook of the part past its catch")
def _snap_push_force(ctx):
    _mated(ctx, "snap hook", "snap-hook")
    hooks = {c.manipulated_surface.index: c.properties["manipulated"]["snap-hook"] for c in ctx.step.end.contacts
             if "snap-hook" in c.properties["manipulated"] and any(m.holds for m in c.mates)}
    return float(sum(float(h.get("force", 20.0)) for h in hooks.values()))


def _twist(ctx) -> float:
    """The mated bayonet's twist (degrees, counterclockwise about AN)."""
    _, props = _mated(ctx, "bayonet pin", "bayonet-pin")
    return float(props["bayonet-pin"]["twist"])


@observable("bayonet-entry-orientation", "rotation",
            "the part's orientation where its pins enter their slots: the final one turned back by the twist")
def _bayonet_entry_orientation(ctx):
    from ..geometry.poses import matrix_about_axis, rpy_deg_from_matrix

    back = matrix_about_axis(ctx.approach, -_twist(ctx))
    return rpy_deg_from_matrix(back @ ctx.after.object2world[:3, :3])


@observable("mesh-tooth-turns", "scalar", "one tooth's turn of the part's mated gear, 1 / its teeth")
def _mesh_tooth_turns(ctx):
    c, _ = _mated(ctx, "gear", "gear")
    return 1.0 / float(c.properties["manipulated"]["gear"]["teeth"])


@observable("mesh-axis-point", "vector", "a point of the axis of the part's mated gear, after the step")
def _mesh_axis_point(ctx):
    import numpy as np

    c, _ = _mated(ctx, "gear", "gear")
    return np.asarray(c.manipulated_surface.params["point"], float)


@observable("thread-handedness", "scalar", "+1 for a right-hand thread, -1 for a left-hand one")
def _thread_handedness(ctx):
    _, props = _mated(ctx)
    hand = props.get("bolt", props.get("nut", {})).get("hand", "right")
    return 1.0 if hand == "right" else -1.0


@observable("thread-start-orientation", "rotation",
            "the part's orientation where its thread first engages: the final one turned back by the turns "
            "the thread needs")
def _thread_start_orientation(ctx):
    from ..geometry.poses import matrix_about_axis, rpy_deg_from_matrix

    turns = _thread_engagement(ctx) / _thread_pitch(ctx)
    inward = -ctx.approach  # the part advances along -AN
    back = matrix_about_axis(inward, -_thread_handedness(ctx) * turns * 360.0)
    return rpy_deg_from_matrix(back @ ctx.after.object2world[:3, :3])


@observable("hold-position", "vector", "where the second hand holds the nut, from the observed hand positions")
def _hold_position(ctx):
    import numpy as np

    c, _ = _mated(ctx)
    hand = ctx.step.after.hand
    if hand is not None:
        return np.asarray(hand, float)
    env = ctx.step.after.objects[c.environment]
    return env.surface_triangles(c.environment_surface.index).reshape(-1, 3).mean(axis=0)


@observable("driver-direction", "vector", "approach direction of the screwdriver, from the observed hand positions")
def _driver_direction(ctx):
    _mated(ctx)
    return -ctx.approach


# ------------------------------------------------------------------ settings


@observable("safe-height", "scalar", "height above which space is free (a setting)")
def _safe_height(ctx):
    return ctx.step.settings.safe_height


@observable("up-direction", "vector", "the world's up direction (a setting)")
def _up_direction(ctx):
    return ctx.step.settings.up


@observable("depart-distance", "scalar", "how far to lift before a transfer (a setting)")
def _depart_distance(ctx):
    return ctx.step.settings.depart_distance


@observable("grasp-clearance", "scalar", "how far the open gripper stands off before grasping (a setting)")
def _grasp_clearance(ctx):
    return ctx.step.settings.grasp_clearance


# ------------------------------------------------------------------ a turn in place


def _turn(ctx):
    t = ctx.step.turn
    if t is None:
        raise RecognitionError(f"task model {ctx.model_id} turns a part in place; the step of "
                               f"{ctx.step.manipulated} is not a turn")
    return t


@observable("turn-axis", "vector",
            "the axis a part turned in place about, its sense that of the advance (of the turn for none)")
def _turn_axis(ctx):
    t = _turn(ctx)
    return -t.axis if t.advance < 0 else t.axis


@observable("turn-point", "vector", "a point of the axis a part turned in place about")
def _turn_point(ctx):
    return _turn(ctx).point


@observable("turn-turns", "scalar", "how far a part turned in place, in turns")
def _turn_turns(ctx):
    return _turn(ctx).angle_deg / 360.0


@observable("turn-pitch", "scalar", "how far a part turned in place advanced a turn (0 for a pure turn)")
def _turn_pitch(ctx):
    t = _turn(ctx)
    return abs(t.advance) / (t.angle_deg / 360.0)


@observable("turn-sense", "scalar",
            "+1 where a part turned in place turns right-handed about turn-axis, -1 left-handed")
def _turn_sense(ctx):
    return -1.0 if _turn(ctx).advance < 0 else 1.0
