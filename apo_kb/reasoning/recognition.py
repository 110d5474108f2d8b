"""Recognising an assembly step: from two world states to task models and their slots.

:func:`recognize_step` finds the manipulated object (the one that moved), its
relation where it waited (the part table) and after the step, and the task
models that achieve the step:

0. a revolute model, when the object kept its contacts and turned about the
   one axis they leave free (:mod:`apo_kb.reasoning.in_place`);
1. a specialised model from 3d-s straight to the end relation (curved or
   mechanical) whose invocation conditions hold on the end state's contacts;
2. otherwise a path of the procedure tree, decided by the disassembly test
   (:mod:`apo_kb.reasoning.disassembly`): the shortest path whose relations
   contain the observed sequence, each arc's model chosen by its conditions.

Then the observed pose is cleaned up (:mod:`apo_kb.reasoning.cleanup`) and every
model's slots are filled (:mod:`apo_kb.reasoning.instantiation`). Worlds and the
knowledge base come in as arguments; nothing is read here.
"""

from __future__ import annotations

import logging
from dataclasses import replace

import numpy as np

from ..errors import ApoError, InputError, NoTaskModelError, RecognitionError
from ..geometry.classifier import classify
from ..world.contact_report import find_contacts
from ..world.scene import manipulated_between
from .choice import choose
from .cleanup import cleanup, settle
from .disassembly import withdraw
from .in_place import in_place_turn
from .instantiation import fill_slots
from .step import ArcStep, Cleanup, Decision, Settings, Step

__all__ = ["recognize_step", "recognize_steps"]

log = logging.getLogger("apo_kb.engine")


def recognize_step(before, after, kb, choose_grasp, manipulated: str | None = None,
                   clean_up: bool = True) -> Step:
    """Recognise the step from world ``before`` to world ``after``.

    Parameters
    ----------
    before, after : World
    kb : KnowledgeBase
    choose_grasp : callable
        ``choose_grasp(step, final_position, approach_position) -> Grasp``.
    manipulated : str, optional
        The manipulated object (default: the scene's, else the one that moved).
    clean_up : bool
        Correct the observed pose from the relation (000 section 4.6); off, the
        observed pose is used as it is (to measure what the clean-up absorbs).

    Raises
    ------
    RecognitionError
        Nothing or several objects moved, the object ends free, no task model
        covers the step, no grasp is free, or the state interpenetrates.
    """
    if manipulated is not None and manipulated not in after.objects:   # a wrong argument, not a step
        raise InputError(f"expected the manipulated object to be one of {', '.join(after.objects)}; found "
                         f"{manipulated!r}")
    moved = manipulated_between(before, after, manipulated or after.manipulated)
    mid = manipulated or after.manipulated or moved
    if mid != moved:
        raise RecognitionError(f"{after.path} names {mid} as the manipulated object, but {moved} is the "
                               f"object that moved")
    start, end = find_contacts(before, kb, mid), find_contacts(after, kb, mid)
    turn = in_place_turn(before, after, start, end, kb)
    if turn is not None:
        return _turned(mid, before, after, start, end, kb, turn, choose_grasp)
    if clean_up:
        settling, end = settle(end, lambda w: find_contacts(w, kb, mid))
    rel = end.relation.name
    if rel == "3d-s":
        raise RecognitionError(f"{mid} ends free (3d-s) in {after.path}: no assembly relation to achieve")
    direct = [kb.model(p[0].model) for p in kb.tree.paths("3d-s", rel) if len(p) == 1]
    chosen, verdicts = choose(direct, end, kb)
    fix = settling.then(cleanup(end)) if clean_up else Cleanup(np.zeros(3), 0.0, ())
    cleaned = fix.cleaned_from_observed(after.objects[mid].object2world)
    if fix.angle_deg > 0.0:
        # the turn goes into the state (every orientation read from it is the
        # cleaned one); the translation stays the arcs' final position
        turned = cleaned.copy()
        turned[:3, 3] -= fix.translation
        after = after.with_poses({mid: turned}, manipulated=after.manipulated, path=after.path)
    np_end = cleaned[:3, 3]
    all_paths = len(kb.tree.paths("3d-s", rel))
    if chosen is not None and chosen.conditions:
        arcs = [ArcStep(chosen, np_end, new_contacts=list(end.contacts))]
        decision = Decision("specialised", tuple((m.id,) for m in direct), all_paths=all_paths,
                            why_not=tuple(_why_not(chosen, direct, verdicts)), source=_source(kb, chosen))
    else:
        arcs, decision = _tree_path(end, rel, kb, np_end, after.tolerances.distance)
        decision = replace(decision, all_paths=all_paths, source=_source(kb, arcs[-1].model),
                           why_not=tuple(_why_not(None, [m for m in direct if m.conditions], verdicts))
                           + decision.why_not)
    step = Step(mid, before, after, start, end, arcs, decision, verdicts, fix, Settings.for_world(after))
    fill_slots(step, kb, choose_grasp)
    log.info("step of %s: %s via %s", mid, rel, " -> ".join(step.models))
    return step


def _turned(mid, before, after, start, end, kb, turn, choose_grasp) -> Step:
    """A step done in place: the revolute model from the start relation to the end one."""
    frm, to = start.relation.name, end.relation.name
    models = sorted((m for m in kb.models.values() if m.family == "revolute" and (m.from_, m.to) == (frm, to)),
                    key=lambda m: (-m.priority, m.id))
    if not models:
        raise NoTaskModelError(f"{mid} turns {turn.angle_deg:.3g} degrees in place ({turn.relation}), but no "
                               f"revolute task model turns a part from {frm} to {to}")
    model = models[0]
    position = after.objects[mid].object2world[:3, 3].copy()
    decision = Decision("in-place", tuple((m.id,) for m in models), source=_source(kb, model),
                        why_not=tuple((m.id, f"its priority {m.priority} is below {model.id}'s") for m in models[1:]))
    step = Step(mid, before, after, start, end, [ArcStep(model, position)], decision, [],
                Cleanup(np.zeros(3), 0.0, ()), Settings.for_world(after), turn=turn)
    fill_slots(step, kb, choose_grasp)
    log.info("step of %s: turned %.3g degrees in place via %s", mid, turn.angle_deg, model.id)
    return step


def _tree_path(end, rel, kb, np_end, distance_tol):
    """The arcs of the tree path the disassembly test decides, and the decision."""
    tree = kb.tree
    candidates = tree.paths("3d-s", rel, families=["planar"])
    if not candidates:
        raise NoTaskModelError(f"no task model covers the step of {end.manipulated} from 3d-s to {rel}: "
                               f"the procedure tree has no path there (apo-kb propose BEFORE AFTER --out DIR "
                               f"writes one)")
    w = withdraw(end, up=Settings.for_world(end.world).up)
    path = _pick_path(candidates, w.relations)
    # Contacts were made in the order they break last first when withdrawn,
    # then supports first (mean normals facing up; a contact all around an
    # axis supports nothing); each arc makes the shortest run of them that
    # forms its target relation.
    order = sorted(range(len(end.contacts)),
                   key=lambda i: (-round(w.extents[i] / distance_tol), -_uplift(end.contacts[i])))
    arcs, made = [], 0
    for k, a in enumerate(path):
        models = [kb.model(x.model) for x in tree.arcs_from(a.from_) if x.to == a.to and x.family == "planar"]
        m, _ = choose(models, end, kb)
        upto = len(order) if k == len(path) - 1 else _prefix_forming(end, order, made, a.to)
        arcs.append(ArcStep(m or kb.model(a.model), np_end,
                            new_contacts=[end.contacts[i] for i in order[made:upto]]))
        made = upto
    why = []
    for p in candidates:
        if p is path:
            continue
        rels = [p[0].from_] + [a.to for a in p]
        missing = [r for r in w.relations if r not in rels]
        why.append((" -> ".join(a.model for a in p),
                    f"does not pass {', '.join(missing)}" if missing else f"longer ({len(p)} arcs, not {len(path)})"))
    decision = Decision("disassembly", tuple(tuple(x.model for x in p) for p in candidates),
                        tuple(w.relations), w.direction, tuple(w.extents), why_not=tuple(why))
    return arcs, decision


def _source(kb, model) -> str:
    """The file of a model that is not shipped knowledge, else ""."""
    w = model.where
    return "" if w is None or w.file in kb.shipped_files else str(w)


def _why_not(chosen, models, verdicts) -> list[tuple[str, str]]:
    """Why each direct candidate but ``chosen`` lost: a failed condition, fewer
    conditions, a lower priority."""
    out = []
    for m in models:
        if chosen is not None and m.id == chosen.id:
            continue
        failed = [v for v in verdicts if v.model == m.id and not v.holds]
        if failed:
            out.append((m.id, f"{failed[0].condition}: fails ({failed[0].why})"))
        elif chosen is None:
            out.append((m.id, "its conditions hold, but a tree path is taken without a specialised model"))
        elif len(m.conditions) < len(chosen.conditions):
            out.append((m.id, f"its conditions hold, but it has {len(m.conditions)} where {chosen.id} has "
                              f"{len(chosen.conditions)} (the more specific wins)"))
        elif m.priority < chosen.priority:
            out.append((m.id, f"its conditions hold, but its priority {m.priority} is below {chosen.id}'s "
                              f"{chosen.priority}"))
        else:
            out.append((m.id, f"ties with {chosen.id}, which comes first by id"))
    return out


def _uplift(contact) -> float:
    n = contact.mean_normal
    return 0.0 if n is None else float(n[2])


def _pick_path(candidates, observed):
    """The shortest tree path whose relations contain the observed ones, in order."""
    def contains(path):
        it = iter([path[0].from_] + [a.to for a in path])
        return all(any(r == x for x in it) for r in observed)

    for p in candidates:  # shortest first
        if contains(p):
            return p
    return candidates[0]


def _prefix_forming(end, order, made, relation):
    """The smallest count of contacts (in ``order``, at least ``made`` + 1) that
    forms ``relation``; all of them when none does."""
    for n in range(made + 1, len(order) + 1):
        normals = np.vstack([end.contacts[i].normals for i in order[:n]])
        if classify(normals, tolerance_deg=end.world.tolerances.angle_deg).name == relation:
            return n
    return len(order)


def recognize_steps(worlds, kb, choose_grasp, on_step=None) -> list[Step]:
    """Recognise every step of a demonstration given as its world states.

    Parameters
    ----------
    worlds : list of World
        The world states in order; each state's ``manipulated`` (if set)
        names the object moved in the step that ends in it.
    on_step : callable, optional
        Called as ``on_step(k, n)`` before step ``k`` of ``n`` (a progress bar).

    Raises
    ------
    ApoError
        Naming the first step that is not recognised, of the class of the
        underlying error.
    """
    if len(worlds) < 2:
        raise RecognitionError(f"expected at least two world states; found {len(worlds)}")
    steps = []
    for k, (before, after) in enumerate(zip(worlds, worlds[1:]), 1):
        if on_step is not None:
            on_step(k, len(worlds) - 1)
        try:
            steps.append(recognize_step(before, after, kb, choose_grasp, manipulated=after.manipulated))
        except ApoError as exc:
            raise type(exc)(f"step {k} ({before.path} -> {after.path}) is not recognised: "
                            f"{exc.message}", exc.file, exc.line, exc.column) from None
    return steps
