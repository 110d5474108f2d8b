"""Choosing among the task models of one transition: the engine's agenda."""

from __future__ import annotations

import logging

from .engine import Verdict, match

__all__ = ["choose", "evaluate"]

log = logging.getLogger("apo_kb.engine")


def _verdicts_of(engine, model_id):
    return engine.verdicts.get(model_id, (Verdict(model_id, None, False, "not a rule of this knowledge base"),))


def evaluate(model, report, kb) -> tuple:
    """The verdicts of ``model``'s conditions on a contact report."""
    _, engine = match(report, (model.from_, model.to), kb)
    return _verdicts_of(engine, model.id)


def choose(models, report, kb):
    """The best matching model of ``models`` (all of one transition) and every verdict.

    The agenda puts the matching models with the most conditions first, then
    the highest priority.

    Returns
    -------
    chosen : TaskModel or None
    verdicts : list of Verdict
        Every condition verdict of every model, in the order of ``models``.
    """
    if not models:
        return None, []
    agenda, engine = match(report, (models[0].from_, models[0].to), kb)
    wanted = {m.id: m for m in models}
    verdicts = [v for m in models for v in _verdicts_of(engine, m.id)]
    for act in agenda:
        if act.model in wanted:
            log.info("chose %s; agenda: %s", act.model, ", ".join(a.model for a in agenda))
            return wanted[act.model], verdicts
    return None, verdicts
