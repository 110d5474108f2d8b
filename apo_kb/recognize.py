"""Recognising one assembly step: from two world states to task models and their slots.

:func:`recognize` finds the manipulated object (the one that moved), its relation
where it waited (the part table) and after the step, and the task models that
achieve the step:

1. a specialised model from 3d-s straight to the end relation (curved or
   mechanical) whose invocation conditions hold on the end state's contacts;
2. otherwise a path of the procedure tree, decided by the disassembly test
   (:mod:`apo_kb.disassembly`): the shortest path whose relations contain the
   observed sequence, each arc's model chosen by its conditions.

Then every model's slots are filled from the world model: observed values from
:mod:`apo_kb.observables`, formulas through their compiled expressions. Before
that the observed pose is cleaned up: planar contacts are made exactly coplanar
(the least-squares translation that brings the manipulated faces onto their
environment planes), and the size of the correction is reported.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

__all__ = ["Step", "recognize", "recognize_sequence", "SETTINGS_MM"]

log = logging.getLogger("apo_kb.engine")

#: Settings in millimetres (scaled to the scene's unit): how far to lift before
#: a transfer, the open gripper's stand-off, the clearance above everything.
SETTINGS_MM = {"depart-distance": 30.0, "grasp-clearance": 20.0, "safe-clearance": 50.0}
_UNIT_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}


@dataclass
class ArcStep:
    """One arc of the recognised path: its model, the object's pose there, its slots."""

    model: object
    position: np.ndarray
    slots: dict = field(default_factory=dict)
    new_contacts: list = field(default_factory=list)


@dataclass
class Step:
    """A recognised assembly step.

    Attributes
    ----------
    manipulated : str
    start, end : ContactReport
        Contacts where the object waited and after the step.
    arcs : list of ArcStep
        The task models from 3d-s to the end relation, in order, with slots.
    decision : dict
        How the path was chosen: ``rule`` (``specialised`` or ``disassembly``),
        the candidate paths, the observed relation sequence.
    verdicts : list
        The condition verdicts of the direct candidates.
    corrections : dict
        Clean-up of the observed pose: ``translation`` (vector) and its size.
    settings : dict
        The settings used (safe height, distances).
    """

    manipulated: str
    before: object
    after: object
    start: object
    end: object
    arcs: list
    decision: dict
    verdicts: list
    corrections: dict
    settings: dict
    grasp: object = None
    grasp_report: list = field(default_factory=list)

    @property
    def transition(self) -> str:
        return f"{self.start.relation.name} -> 3d-s -> {self.end.relation.name}"

    def explain(self) -> list[str]:
        """The chain of decisions, one line each (what ``--explain`` prints)."""
        out = [f"manipulated object: {self.manipulated} (it moved between the two states)",
               f"relation before: {self.start.relation.name} on "
               f"{', '.join(sorted({c.environment for c in self.start.contacts})) or 'nothing'}; "
               f"after: {self.end.relation.name}",
               "contacts after: " + "; ".join(
                   f"{c.classes[0]}-{c.classes[1]} with {c.environment}"
                   + "".join(f" [{m['id']} {'mates' if m['ok'] else 'fails: ' + m['why']}]" for m in c.mates)
                   for c in self.end.contacts)]
        for v in self.verdicts:
            out.append(f"candidate {v.model}: {'matches' if v.ok else 'rejected'}"
                       + (" (" + "; ".join(v.reasons) + ")" if v.reasons else " (no conditions)"))
        d = self.decision
        if d["rule"] == "specialised":
            out.append(f"chosen: {self.arcs[0].model.id}, the most specific direct model whose "
                       "conditions hold")
        else:
            out.append(f"no specialised model applies; disassembly along "
                       f"({', '.join(f'{x:.3g}' for x in d['withdrawal'])}): contacts last "
                       f"{', '.join(f'{x:.3g}' for x in d['extents'])}; relations passed: "
                       f"{' -> '.join(d['observed'])}")
            out.append(f"{len(d['candidates_ids'])} tree path(s) from 3d-s to {self.end.relation.name}; "
                       f"chosen: {' -> '.join(a.model.id for a in self.arcs)}")
        return out

    def to_dict(self) -> dict:
        def vec(v):
            return None if v is None else np.round(np.asarray(v, float), 6).tolist()

        return {
            "manipulated": self.manipulated,
            "relation_before": self.start.relation.name,
            "relation_after": self.end.relation.name,
            "transition": self.transition,
            "models": [a.model.id for a in self.arcs],
            "decision": {k: (vec(v) if isinstance(v, np.ndarray) else v) for k, v in self.decision.items()
                         if k != "candidates"} | {"candidates": self.decision.get("candidates_ids", [])},
            "explanation": self.explain(),
            "parameters": [{"model": a.model.id, "slots": {k: (vec(v) if isinstance(v, np.ndarray) else v)
                                                            for k, v in a.slots.items()}} for a in self.arcs],
            "corrections": {k: (vec(v) if isinstance(v, np.ndarray) else v) for k, v in self.corrections.items()},
        }


def recognize(before, after, kb=None, manipulated: str | None = None) -> Step:
    """Recognise the step from ``before`` to ``after`` (World objects or scene paths)."""
    from .conditions import choose
    from .contacts import contacts
    from .disassembly import withdraw
    from .scene import load_scene, manipulated_between

    if kb is None:
        from .kb.loader import load_kb

        kb = load_kb()
    if not hasattr(before, "objects"):
        before = load_scene(before, kb=kb)
    if not hasattr(after, "objects"):
        after = load_scene(after, kb=kb)
    moved = manipulated_between(before, after)
    mid = manipulated or after.manipulated or moved
    if mid != moved:
        raise InputError(f"{after.path} names {mid} as the manipulated object, but {moved} is the "
                         f"object that moved")
    start, end = contacts(before, mid, kb=kb), contacts(after, mid, kb=kb)
    rel = end.relation.name
    if rel == "3d-s":
        raise InputError(f"{mid} ends free (3d-s) in {after.path}: no assembly relation to achieve")
    tree = kb.tree
    direct = [kb.model(p[0].model) for p in tree.paths("3d-s", rel) if len(p) == 1]
    chosen, verdicts = choose(direct, end, kb)
    cleanup = _cleanup(end)
    np_end = after.objects[mid].object2world[:3, 3] + cleanup["translation"]
    if chosen is not None and chosen.conditions:
        arcs = [ArcStep(chosen, np_end)]
        arcs[0].new_contacts = list(end.contacts)
        decision = {"rule": "specialised", "candidates_ids": [[m.id] for m in direct]}
    else:
        candidates = tree.paths("3d-s", rel, families=["planar"])
        if not candidates:
            raise InputError(f"no task model covers the step of {mid} from 3d-s to {rel}: the "
                             f"procedure tree has no path there")
        w = withdraw(end)
        path = _pick_path(candidates, w.relations)
        # Contacts were made in the order they break last first when withdrawn,
        # then supports first (normals facing up); each arc makes the shortest
        # run of them that forms its target relation.
        order = sorted(range(len(end.contacts)),
                       key=lambda i: (-round(w.extents[i] / after.distance_tol), -float(end.contacts[i].normal[2])))
        arcs, made = [], 0
        for k, a in enumerate(path):
            models = [kb.model(x.model) for x in tree.arcs_from(a.from_) if x.to == a.to and x.family == "planar"]
            m, _ = choose(models, end, kb)
            upto = len(order) if k == len(path) - 1 else _prefix_forming(end, order, made, a.to)
            arc = ArcStep(m or kb.model(a.model), np_end)
            arc.new_contacts = [end.contacts[i] for i in order[made:upto]]
            made = upto
            arcs.append(arc)
        decision = {"rule": "disassembly", "withdrawal": w.direction, "extents": w.extents,
                    "observed": w.relations, "candidates_ids": [[x.model for x in p] for p in candidates]}
    settings = _settings(after)
    step = Step(mid, before, after, start, end, arcs, decision, verdicts, cleanup, settings)
    _fill_slots(step, kb)
    log.info("step of %s: %s via %s", mid, rel, " -> ".join(a.model.id for a in arcs))
    return step


def _pick_path(candidates, observed):
    """The shortest tree path whose relations contain the observed ones, in order."""
    def contains(path):
        rels = [path[0].from_] + [a.to for a in path]
        it = iter(rels)
        return all(any(r == x for x in it) for r in observed)

    for p in candidates:  # shortest first
        if contains(p):
            return p
    return candidates[0] if candidates else None


def _prefix_forming(end, order, made, relation):
    """The smallest count of contacts (in ``order``, at least ``made`` + 1) that
    forms ``relation``; all of them when none does."""
    from .classifier import classify

    for n in range(made + 1, len(order) + 1):
        normals = np.vstack([end.contacts[i].normals for i in order[:n]])
        if classify(normals, tolerance_deg=end.world.angle_tol_deg).name == relation:
            return n
    return len(order)


def _cleanup(report) -> dict:
    """Clean up the observed pose from the relation (000 section 4.6).

    PL-PL contacts: every manipulated face onto its environment plane; NC-PC
    contacts: the manipulated axis onto the environment axis (coaxial). Both as
    one least-squares translation. The angle between paired axes is reported
    (a rotation is not applied: the orientation comes from the observation).

    Returns
    -------
    dict
        ``translation`` (3,), its ``size``, and ``items``: one entry per contact
        with its kind, the offset it asked for, and for axes the angle.
    """
    rows, rhs, items = [], [], []
    world = report.world
    m = world.objects[report.manipulated]
    mv = m.world_vertices()
    for k, c in enumerate(report.contacts):
        es, ms = c.environment_surface, c.manipulated_surface
        if c.kind == "face":
            n, p = es.params["normal"], es.params["point"]
            verts = mv[m.body.triangles[m.body.tri_surface == ms.index]].reshape(-1, 3)
            off = -float(((verts - p) @ n).mean())
            rows.append(n)
            rhs.append(off)
            items.append({"contact": k, "kind": "PL-PL coplanar", "offset": abs(off)})
        elif c.kind == "curved" and es.kind == "cylinder" and ms.kind == "cylinder":
            axis = es.params["axis"]
            d = es.params["point"] - ms.params["point"]
            perp = d - (d @ axis) * axis
            a = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
            a /= np.linalg.norm(a)
            b = np.cross(axis, a)
            rows += [a, b]
            rhs += [float(perp @ a), float(perp @ b)]
            ang = math.degrees(math.acos(min(1.0, abs(float(ms.params["axis"] @ axis)))))
            items.append({"contact": k, "kind": f"{c.classes[0]}-{c.classes[1]} coaxial",
                          "offset": float(np.linalg.norm(perp)), "axis_angle_deg": ang})
    if not rows:
        return {"translation": np.zeros(3), "size": 0.0, "items": []}
    t, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
    return {"translation": t, "size": float(np.linalg.norm(t)), "items": items}


def _settings(world) -> dict:
    k = _UNIT_MM[world.unit] ** -1
    top = max(float(o.aabb()[1][2]) for o in world.objects.values())
    return {"depart-distance": SETTINGS_MM["depart-distance"] * k,
            "grasp-clearance": SETTINGS_MM["grasp-clearance"] * k,
            "safe-height": top + SETTINGS_MM["safe-clearance"] * k,
            "up-direction": np.array([0.0, 0.0, 1.0])}


def _choose_grasp(step, final_position, approach_position):
    """The first grasp, nearest the hand (else highest), whose gripper sweep from
    the final pose to the approach position is free (:mod:`apo_kb.grasp`)."""
    from .grasp import choose_grasp

    g, report = choose_grasp(step.after, step.manipulated, final_position, approach_position,
                             hand=step.after.hand, scale=1.0 / _UNIT_MM[step.after.unit])
    step.grasp_report = report
    return g


def _fill_slots(step, kb):
    from .kb.formulas import parse_formula

    obj_after = step.after.objects[step.manipulated]
    obj_before = step.before.objects[step.manipulated]
    r_after = obj_after.object2world[:3, :3]
    end = step.end
    centre = end.relation.centre
    mates = [(c, m) for c in end.contacts for m in c.mates if m["ok"]]
    grasp_slots = ("grasp-position", "grasp-approach")
    # In reverse order (000 section 4.7): each earlier arc ends where the next
    # one's final motion starts, its approach position. The grasp is chosen on
    # the last arc's sweep, once its approach position is known.
    for k in range(len(step.arcs) - 1, -1, -1):
        arc = step.arcs[k]
        if k < len(step.arcs) - 1:
            nxt = step.arcs[k + 1]
            arc.position = np.asarray(nxt.slots.get("AP", nxt.position), float)
        np_k = arc.position
        an = _approach_direction(step, arc, obj_before, np_k)
        types = {x.symbol: x.type for x in arc.model.slots}
        values: dict[str, object] = {}
        for s in arc.model.slots:
            if s.observe is not None and s.observe not in grasp_slots:
                values[s.symbol] = _observe(s.observe, step, arc, np_k, an, r_after, None, mates, centre)
        formulas = {s.symbol: parse_formula(s.formula, {kk: v for kk, v in types.items() if kk != s.symbol})
                    for s in arc.model.slots if s.formula is not None}
        _evaluate_ready(formulas, values)
        if step.grasp is None:
            step.grasp = _choose_grasp(step, np_k, values.get("AP", np_k))
        for s in arc.model.slots:
            if s.observe in grasp_slots:
                values[s.symbol] = _observe(s.observe, step, arc, np_k, an, r_after, step.grasp, mates, centre)
        _evaluate_ready(formulas, values)
        if formulas:
            raise InputError(f"task model {arc.model.id}: slot formula(s) "
                             f"{', '.join(sorted(formulas))} depend on slots that have no value")
        arc.slots = values


def _evaluate_ready(formulas: dict, values: dict) -> None:
    """Evaluate (and remove) every formula whose symbols all have values, in
    dependency order; formulas still waiting for a value stay in ``formulas``."""
    progress = True
    while progress:
        progress = False
        for sym, f in list(formulas.items()):
            if all(x in values for x in f.symbols):
                values[sym] = f.evaluate(**{x: values[x] for x in f.symbols})
                del formulas[sym]
                progress = True


def _approach_direction(step, arc, obj_before, np_k):
    """The direction the arc's final motion comes from (AN).

    For 3d-h the single admissible direction; for 3d-e the axis in the sense
    with free space (upward when the axis is not horizontal, else toward where
    the object came from); otherwise the centre of the admissible region of the
    contacts this arc makes."""
    from .classifier import classify

    end = step.end
    up = step.settings["up-direction"]
    if arc.model.to == "3d-h" and "direction" in end.relation.directions:
        return np.asarray(end.relation.directions["direction"], float)
    if arc.model.to == "3d-e" and "axis" in end.relation.directions:
        axis = np.asarray(end.relation.directions["axis"], float)
        ref = up if abs(float(axis @ up)) > 0.1 else obj_before.object2world[:3, 3] - np_k
        return axis if float(axis @ ref) >= 0 else -axis
    new = arc.new_contacts or end.contacts
    if new:
        r = classify(np.vstack([c.normals for c in new]), tolerance_deg=end.world.angle_tol_deg)
        if r.centre is not None:
            return np.asarray(r.centre, float)
    c = end.relation.centre
    return np.asarray(c if c is not None else up, float)


def _observe(oid, step, arc, np_k, an, r_after, grasp, mates, centre):
    after_obj = step.after.objects[step.manipulated]
    before_obj = step.before.objects[step.manipulated]
    if oid == "object-position":
        return np.asarray(np_k, float)
    if oid == "object-orientation":
        return _rpy_deg(r_after)
    if oid in ("region-centre", "new-contact-direction", "insertion-axis"):
        return an
    if oid == "approach-distance":
        # The contact patches' extent along AN (the manipulated faces bound the
        # overlap; environment vertices inside the object's box count too),
        # plus the open gripper's clearance.
        box = after_obj.aabb()
        tol = step.after.distance_tol
        pts = []
        for c in (arc.new_contacts or step.end.contacts):
            tri = after_obj.body.triangles[after_obj.body.tri_surface == c.manipulated_surface.index]
            pts.append(after_obj.world_vertices()[tri].reshape(-1, 3))
            env = step.after.objects[c.environment]
            etri = env.body.triangles[env.body.tri_surface == c.environment_surface.index]
            ev = env.world_vertices()[etri].reshape(-1, 3)
            pts.append(ev[((ev >= box[0] - tol) & (ev <= box[1] + tol)).all(axis=1)])
        proj = np.vstack(pts) @ an if pts else np.zeros(1)
        return float(proj.max() - proj.min()) + step.settings["grasp-clearance"]
    if oid == "grasp-position":
        return after_obj.object2world[:3, :3] @ grasp.position + np_k
    if oid == "grasp-approach":
        return after_obj.object2world[:3, :3] @ grasp.approach
    if oid == "start-position":
        return before_obj.object2world[:3, 3].copy()
    if oid == "start-orientation":
        return _rpy_deg(before_obj.object2world[:3, :3])
    if oid == "start-support-direction":
        c = step.start.relation.centre
        return np.asarray(c if c is not None else [0.0, 0.0, 1.0], float)
    if oid == "approach-position":
        first = step.arcs[0]
        return first.slots.get("AP", first.position)
    if oid == "safe-height":
        return step.settings["safe-height"]
    if oid == "up-direction":
        return step.settings["up-direction"]
    if oid == "depart-distance":
        return step.settings["depart-distance"]
    if oid == "grasp-clearance":
        return step.settings["grasp-clearance"]
    if oid in ("thread-pitch", "thread-depth", "hold-position", "driver-direction"):
        if not mates:
            raise InputError(f"task model {arc.model.id} needs a mated thread; no contact of "
                             f"{step.manipulated} mates")
        c, _ = mates[0]
        props = {**c.properties["environment"], **c.properties["manipulated"]}
        bolt = props.get("bolt", {})
        nut = props.get("nut", {})
        if oid == "thread-pitch":
            return float(bolt.get("pitch", nut.get("pitch")))
        if oid == "thread-depth":
            return float(min(bolt.get("depth", math.inf), nut.get("depth", math.inf)))
        if oid == "driver-direction":
            return -an
        hand = step.after.hand
        if hand is not None:
            return np.asarray(hand, float)
        env = step.after.objects[c.environment]
        tri = env.body.triangles[env.body.tri_surface == c.environment_surface.index]
        return env.world_vertices()[tri].reshape(-1, 3).mean(axis=0)
    raise InputError(f"observable {oid!r} is not computed yet (task model {arc.model.id})")


def _rpy_deg(r) -> np.ndarray:
    """Roll, pitch, yaw in degrees of a rotation (inverse of matrix_from_rpy_deg)."""
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, -r[2, 0]))))
    if abs(r[2, 0]) < 1 - 1e-9:
        roll = math.degrees(math.atan2(r[2, 1], r[2, 2]))
        yaw = math.degrees(math.atan2(r[1, 0], r[0, 0]))
    else:
        roll, yaw = 0.0, math.degrees(math.atan2(-r[0, 1], r[1, 1]))
    return np.array([roll, pitch, yaw])


def recognize_sequence(states, kb=None, on_step=None) -> list[Step]:
    """Recognise every step of a demonstration.

    Parameters
    ----------
    states : list of World or path-like, or a demonstration file or folder
        The world states in order.
    on_step : callable, optional
        Called as ``on_step(k, n)`` before step ``k`` of ``n`` (a progress bar).

    Returns
    -------
    list of Step

    Raises
    ------
    InputError
        Naming the first step that is not recognised (nothing moved, two objects
        moved, no task model covers it, no free grasp).
    """
    from .scene import load_demonstration, load_scene

    if kb is None:
        from .kb.loader import load_kb

        kb = load_kb()
    if not isinstance(states, (list, tuple)):
        states = load_demonstration(states, kb=kb)
    worlds = [w if hasattr(w, "objects") else load_scene(w, kb=kb) for w in states]
    if len(worlds) < 2:
        raise InputError(f"expected at least two world states; found {len(worlds)}")
    steps = []
    for k, (before, after) in enumerate(zip(worlds, worlds[1:]), 1):
        if on_step is not None:
            on_step(k, len(worlds) - 1)
        try:
            steps.append(recognize(before, after, kb=kb, manipulated=after.manipulated))
        except InputError as exc:
            raise InputError(f"step {k} ({before.path} -> {after.path}) is not recognised: "
                             f"{exc}") from None
    return steps
