"""A small forward-chaining engine over the knowledge base's rules.

Facts are named tuples (:mod:`apo_kb.reasoning.facts`). Rules come from the
knowledge base's YAML, not from code:

* one **mating** rule per mating-table entry: a :class:`ContactFact` of its two
  classes derives a :class:`Mating`;
* one **mate** rule per mechanical mate: a contact's :class:`SurfaceProperties`
  derive a :class:`MateFact` by :meth:`Mate.verdict`, the one implementation
  the contact search uses too;
* one **task-model** rule per tree model: the :class:`Transition` it achieves
  and its invocation conditions (:mod:`apo_kb.reasoning.conditions`) put an
  activation on the agenda, with one :class:`Verdict` per condition; the
  conditions that name one contact variable are joined on the same contact.

Rules are indexed on their first condition (predicate and its constant leading
fields), so a fact is matched against the few rules that can use it. The agenda
orders activations by specificity (number of conditions), then declared
priority. Every firing is logged on the ``apo_kb.engine`` logger and kept in
:attr:`Engine.trace`.
"""

from __future__ import annotations

import logging
import weakref
from collections import defaultdict
from dataclasses import dataclass, field

from .conditions import judge
from .facts import MateFact, Mating, Transition, facts_from_report

__all__ = ["Verdict", "Rule", "Activation", "Engine", "build_engine", "match", "match_facts"]

log = logging.getLogger("apo_kb.engine")


@dataclass(frozen=True)
class Verdict:
    """Whether one invocation condition of a task model holds, and why.

    ``condition`` is the condition test's id, or None for a model without
    conditions (which then holds). ``contact`` is the contact a holding
    per-contact condition speaks of (joined conditions share it), else None.
    """

    model: str
    condition: str | None
    holds: bool
    why: str
    contact: int | None = None

    def to_dict(self) -> dict:
        return {"model": self.model, "condition": self.condition, "holds": self.holds, "why": self.why,
                "contact": self.contact}


@dataclass(frozen=True)
class Rule:
    """A rule: the first condition it is indexed on, and what it does.

    Attributes
    ----------
    id : str
        Stable id (``mating:PC-NC``, ``mate:bolt-nut``, ``model:s-to-e``).
    key : tuple
        The predicate and the constant leading fields a fact must have.
    fire : callable
        ``fire(engine, fact)`` asserts derived facts, or returns the verdicts
        of an activation.
    specificity, priority : int
        For the agenda (task-model rules).
    """

    id: str
    key: tuple
    fire: object
    specificity: int = 0
    priority: int = 0


@dataclass(frozen=True)
class Activation:
    """A task-model rule whose conditions all hold, with their verdicts."""

    rule: Rule
    verdicts: tuple

    @property
    def model(self) -> str:
        return self.rule.id.split(":", 1)[1]


@dataclass
class Engine:
    """Working memory, indexed rules, agenda, verdicts and trace."""

    rules: list = field(default_factory=list)
    facts: dict = field(default_factory=lambda: defaultdict(list))
    agenda: list = field(default_factory=list)
    verdicts: dict = field(default_factory=dict)
    trace: list = field(default_factory=list)
    _index: dict = field(default_factory=lambda: defaultdict(list))
    _arity: dict = field(default_factory=lambda: defaultdict(set))

    def add_rule(self, rule: Rule) -> None:
        self.rules.append(rule)
        self._index[rule.key].append(rule)
        self._arity[rule.key[0]].add(len(rule.key))

    def assert_fact(self, fact) -> None:
        """Add a fact and fire the rules indexed on it (forward chaining)."""
        self.facts[fact.predicate].append(fact)
        for n in sorted(self._arity.get(fact.predicate, ())):
            for rule in self._index.get((fact.predicate,) + tuple(fact[:n - 1]), ()):
                result = rule.fire(self, fact)
                if result is not None:
                    self.agenda.append(Activation(rule, result))

    def query(self, fact_type) -> list:
        """Every fact of one type (a fact class of :mod:`apo_kb.reasoning.facts`)."""
        return self.facts.get(fact_type.predicate, [])

    def note(self, line: str) -> None:
        self.trace.append(line)
        log.debug("%s", line)

    def run(self) -> list[Activation]:
        """The agenda in conflict-resolution order."""
        return sorted(self.agenda, key=lambda a: (-a.rule.specificity, -a.rule.priority, a.rule.id))


def _mating_rule(entry) -> Rule:
    def fire(engine, fact):
        engine.assert_fact(Mating(fact.contact, entry.contact, tuple(entry.relations), entry.equal_curvature))
        engine.note(f"mating {entry.manipulated}-{entry.environment} for contact {fact.contact}: {entry.contact}"
                    + (f" ({', '.join(entry.relations)})" if entry.relations else ""))

    return Rule(f"mating:{entry.manipulated}-{entry.environment}",
                ("contact", entry.manipulated, entry.environment), fire)


def _mate_rule(mate) -> Rule:
    def fire(engine, fact):
        result = mate.verdict(fact.manipulated, fact.environment, fact.geometry)
        if result is None:
            return
        engine.assert_fact(MateFact(mate.id, fact.contact, result.holds, result.why))
        engine.note(f"mate {mate.id} for contact {fact.contact}: "
                    + ("agrees" if result.holds else "fails: " + result.why))

    return Rule(f"mate:{mate.id}", ("properties",), fire)


def _model_rule(model) -> Rule:
    def fire(engine, fact):
        verdicts = [Verdict(model.id, *r) for r in judge(model, engine)]
        if not verdicts:
            verdicts.append(Verdict(model.id, None, True, "no conditions"))
        verdicts = tuple(verdicts)
        ok = all(v.holds for v in verdicts)
        engine.verdicts[model.id] = verdicts
        engine.note(f"model {model.id}: {'matches' if ok else 'rejected'} ("
                    + "; ".join(f"{v.condition or 'no conditions'}: {'holds' if v.holds else 'fails'}"
                                for v in verdicts) + ")")
        return verdicts if ok else None

    return Rule(f"model:{model.id}", ("transition", model.from_, model.to), fire,
                specificity=len(model.conditions), priority=model.priority)


# Rules depend only on the knowledge base: built once per knowledge base object.
_RULES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def build_engine(kb) -> Engine:
    """An engine with every rule of the knowledge base."""
    rules = _RULES.get(kb)
    if rules is None:
        rules = [_mating_rule(e) for e in kb.mating.entries.values()] if kb.mating else []
        rules += [_mate_rule(mate) for mate in kb.mates.values()]
        rules += [_model_rule(m) for m in kb.models.values() if m.in_tree]
        _RULES[kb] = rules
    eng = Engine()
    for r in rules:
        eng.add_rule(r)
    return eng


def match(report, transition, kb):
    """Run the engine on a step: the matching task models in agenda order.

    Parameters
    ----------
    report : ContactReport
        The contacts of the step's end state.
    transition : (str, str)
        The relation transition, e.g. ("3d-s", "3d-h").

    Returns
    -------
    agenda : list of Activation
    engine : Engine
        With ``verdicts`` (model id -> tuple of Verdict) and ``trace``.
    """
    return match_facts(facts_from_report(report), transition, kb)


def match_facts(facts, transition, kb):
    """:func:`match` on observed facts given directly."""
    eng = build_engine(kb)
    for f in facts:
        eng.assert_fact(f)
    eng.assert_fact(Transition(*transition))
    return eng.run(), eng
