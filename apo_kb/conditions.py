"""Invocation conditions of task models, evaluated on an observed contact report.

Each test is one small function registered in :data:`CONDITIONS` under the stable
id that task models use (``{test: mating-pair}``); its docstring is its user
documentation. A test looks at the contacts of the step's end state and returns
whether some contact pair satisfies it, with the reason either way, so that an
explanation can say which condition failed and why.

:func:`choose` picks, among the task models of one transition whose conditions
all hold, the most specific (most conditions), then the highest priority.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from .errors import UnknownNameError

__all__ = ["CONDITIONS", "Verdict", "evaluate", "choose"]

log = logging.getLogger("apo_kb.engine")


@dataclass
class Verdict:
    """Whether a task model's conditions hold, and why."""

    model: str
    ok: bool
    reasons: list  # one line per condition, "test: why"


def _curved_pairs(report):
    return [c for c in report.contacts if c.kind == "curved"]


def test_curved_surfaces(cond, model, report, kb):
    """Some contact pair has two curved surfaces (neither is planar)."""
    hits = [c for c in report.contacts if "PL" not in c.classes]
    if hits:
        return True, f"{hits[0].classes[0]}-{hits[0].classes[1]} with {hits[0].environment}"
    return False, "every contact has a planar surface"


def test_equal_curvature(cond, model, report, kb):
    """Some curved contact pair has equal curvature (same radius, opposite sense)."""
    hits = [c for c in _curved_pairs(report) if c.mating.get("curvature_equal")]
    if hits:
        return True, f"{hits[0].classes[0]}-{hits[0].classes[1]} with {hits[0].environment}"
    return False, "no contact pair has equal curvature"


def test_mating_pair(cond, model, report, kb):
    """Some curved contact pair is a curved entry of the mating table that lists
    the model's end relation."""
    seen = []
    for c in _curved_pairs(report):
        rels = c.mating.get("relations", [])
        if c.mating.get("contact") == "curved" and model.to in rels:
            return True, f"{c.classes[0]}-{c.classes[1]} can form {model.to}"
        seen.append(f"{c.classes[0]}-{c.classes[1]} forms {', '.join(rels) or 'nothing curved'}")
    return False, ("; ".join(seen) + f", not {model.to}") if seen else "no curved contact pair"


def test_surface_pair(cond, model, report, kb):
    """Some contact pair has a manipulated surface of one of the listed classes
    (``manipulated``) and an environment surface of one of the listed classes
    (``environment``)."""
    want_m, want_e = set(cond["manipulated"]), set(cond["environment"])
    for c in report.contacts:
        if c.classes[0] in want_m and c.classes[1] in want_e:
            return True, f"{c.classes[0]}-{c.classes[1]} with {c.environment}"
    return False, (f"no {'/'.join(sorted(want_m))}-{'/'.join(sorted(want_e))} pair among "
                   f"{', '.join(sorted({f'{c.classes[0]}-{c.classes[1]}' for c in report.contacts})) or 'no contacts'}")


def test_mechanical_mate(cond, model, report, kb):
    """Some contact pair's mechanical properties mate by the rule ``mate``."""
    why = []
    for c in report.contacts:
        for m in c.mates:
            if m["id"] == cond["mate"]:
                if m["ok"]:
                    return True, f"{cond['mate']} with {c.environment}"
                why.append(m["why"])
    return False, "; ".join(why) or f"no contact pair carries {cond['mate']} properties"


def test_no_mechanical_mate(cond, model, report, kb):
    """No contact pair mates by the rule ``mate``."""
    ok, why = test_mechanical_mate(cond, model, report, kb)
    return (not ok), (f"but {why}" if ok else why)


#: The condition tests, by the stable id task models use.
CONDITIONS = {
    "curved-surfaces": test_curved_surfaces,
    "equal-curvature": test_equal_curvature,
    "mating-pair": test_mating_pair,
    "surface-pair": test_surface_pair,
    "mechanical-mate": test_mechanical_mate,
    "no-mechanical-mate": test_no_mechanical_mate,
}


def evaluate(model, report, kb) -> Verdict:
    """Evaluate every condition of ``model`` on a contact report."""
    reasons, ok = [], True
    for cond in model.conditions:
        fn = CONDITIONS.get(cond["test"])
        if fn is None:
            raise UnknownNameError(f"unknown condition test {cond['test']!r} in task model "
                                   f"{model.id!r}; expected one of {', '.join(CONDITIONS)}")
        holds, why = fn(cond, model, report, kb)
        reasons.append(f"{cond['test']}: {'holds' if holds else 'fails'} ({why})")
        ok &= holds
    log.debug("task model %s: %s", model.id, "matches" if ok else "does not match")
    return Verdict(model.id, ok, reasons)


def choose(models, report, kb):
    """The best matching model of ``models`` and every verdict.

    Returns
    -------
    chosen : TaskModel or None
        The matching model with the most conditions, then the highest priority.
    verdicts : list of Verdict
    """
    verdicts = [evaluate(m, report, kb) for m in models]
    matching = [m for m, v in zip(models, verdicts) if v.ok]
    matching.sort(key=lambda m: (-len(m.conditions), -m.priority, m.id))
    chosen = matching[0] if matching else None
    if chosen is not None:
        log.info("chose %s among %s", chosen.id, ", ".join(m.id for m in matching))
    return chosen, verdicts
