"""Invocation conditions of task models, tested on the engine's working memory.

Each test is one small function registered in :data:`CONDITIONS` under the stable
id that task models use (``{test: mating-pair}``); its docstring is its user
documentation. A test reads the facts the engine holds for the step's end state
(contacts, matings, mates; see :mod:`apo_kb.engine`) and returns whether some
contact pair satisfies it, with the reason either way, so that an explanation
can say which condition failed and why.

:func:`choose` runs the engine and picks, among the task models of one
transition whose conditions all hold, the most specific (most conditions), then
the highest priority.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass


__all__ = ["CONDITIONS", "Verdict", "evaluate", "choose"]

log = logging.getLogger("apo_kb.engine")


@dataclass
class Verdict:
    """Whether a task model's conditions hold, and why."""

    model: str
    ok: bool
    reasons: list  # one line per condition, "test: why"


def _pairs(engine, contact_ids=None):
    return {f[3]: (f[1], f[2]) for f in engine.query("contact")
            if contact_ids is None or f[3] in contact_ids}


def test_curved_surfaces(cond, model, engine, kb):
    """Some contact pair has two curved surfaces (neither is planar)."""
    for c, (m, e) in _pairs(engine).items():
        if "PL" not in (m, e):
            return True, f"{m}-{e} (contact {c})"
    return False, "every contact has a planar surface"


def test_equal_curvature(cond, model, engine, kb):
    """Some curved contact pair has equal curvature (same radius, opposite sense)."""
    eq = [f[1] for f in engine.query("curvature-equal")]
    if eq:
        m, e = _pairs(engine)[eq[0]]
        return True, f"{m}-{e} (contact {eq[0]})"
    return False, "no contact pair has equal curvature"


def test_mating_pair(cond, model, engine, kb):
    """Some contact pair is a curved entry of the mating table that lists the
    model's end relation."""
    pairs = _pairs(engine)
    seen = []
    for _, c, kind, relations, _eq in engine.query("mating"):
        if kind != "curved":
            continue
        m, e = pairs[c]
        if model.to in relations:
            return True, f"{m}-{e} can form {model.to}"
        seen.append(f"{m}-{e} forms {', '.join(relations)}")
    return False, ("; ".join(dict.fromkeys(seen)) + f", not {model.to}") if seen else "no curved contact pair"


def test_surface_pair(cond, model, engine, kb):
    """Some contact pair has a manipulated surface of one of the listed classes
    (``manipulated``) and an environment surface of one of the listed classes
    (``environment``)."""
    want_m, want_e = set(cond["manipulated"]), set(cond["environment"])
    pairs = _pairs(engine)
    for c, (m, e) in pairs.items():
        if m in want_m and e in want_e:
            return True, f"{m}-{e} (contact {c})"
    have = ", ".join(sorted({f"{m}-{e}" for m, e in pairs.values()})) or "no contacts"
    return False, f"no {'/'.join(sorted(want_m))}-{'/'.join(sorted(want_e))} pair among {have}"


def test_mechanical_mate(cond, model, engine, kb):
    """Some contact pair's mechanical properties mate by the rule ``mate``."""
    why = []
    for _, mid, c, ok, reason in engine.query("mate"):
        if mid == cond["mate"]:
            if ok:
                return True, f"{mid} (contact {c})"
            why.append(reason)
    return False, "; ".join(dict.fromkeys(why)) or f"no contact pair carries {cond['mate']} properties"


def test_no_mechanical_mate(cond, model, engine, kb):
    """No contact pair mates by the rule ``mate``."""
    ok, why = test_mechanical_mate(cond, model, engine, kb)
    return (not ok), (f"but {why}" if ok else why)


#: The condition tests, by the stable id task models use; each reads the
#: engine's working memory (see apo_kb.engine).
CONDITIONS = {
    "curved-surfaces": test_curved_surfaces,
    "equal-curvature": test_equal_curvature,
    "mating-pair": test_mating_pair,
    "surface-pair": test_surface_pair,
    "mechanical-mate": test_mechanical_mate,
    "no-mechanical-mate": test_no_mechanical_mate,
}
FACT_TESTS = CONDITIONS


def evaluate(model, report, kb) -> Verdict:
    """Whether ``model``'s conditions hold on a contact report (through the engine)."""
    from .engine import match

    _, engine = match(report, (model.from_, model.to), kb)
    ok, reasons = engine.verdicts.get(model.id, (False, ["not a rule of this knowledge base"]))
    return Verdict(model.id, ok, reasons)


def choose(models, report, kb):
    """The best matching model of ``models`` (all of one transition) and every verdict.

    Runs the forward-chaining engine on the report's facts; the agenda puts the
    matching models with the most conditions first, then the highest priority.

    Returns
    -------
    chosen : TaskModel or None
    verdicts : list of Verdict
    """
    from .engine import match

    if not models:
        return None, []
    transition = (models[0].from_, models[0].to)
    agenda, engine = match(report, transition, kb)
    wanted = {m.id for m in models}
    verdicts = [Verdict(m.id, *engine.verdicts.get(m.id, (False, ["not a rule"]))) for m in models]
    for mid, _ in agenda:
        if mid in wanted:
            log.info("chose %s; agenda: %s", mid, ", ".join(a for a, _ in agenda))
            return next(m for m in models if m.id == mid), verdicts
    return None, verdicts
