"""A small forward-chaining engine over the knowledge base's rules.

Facts are tuples ``(predicate, value, ...)``. An observed step asserts

* ``("transition", from, to)``: the relation transition to achieve;
* ``("contact", c, manipulated_class, environment_class)``: one per contact pair;
* ``("curvature-equal", c)`` for curved contacts of equal curvature;
* ``("property", c, side, property_id, parameters)`` for each mechanical property
  (``side`` is ``manipulated`` or ``environment``).

Rules come from the knowledge base's YAML, not from code:

* one **mating** rule per mating-table entry: ``contact(c, M, E)`` derives
  ``("mating", c, contact, relations, equal_required)``;
* one **mate** rule per mechanical mate: ``property(c, side1, a, p)`` derives
  ``("mate", c, mate_id, ok, why)`` by comparing the parameters the YAML names;
* one **task-model** rule per tree model: ``transition(from, to)`` and its
  invocation conditions put an activation on the agenda.

Rules are indexed on their first condition (predicate and its constant
arguments), so a fact is matched against the few rules that can use it, not
against all of them. The agenda orders activations by specificity (number of
conditions), then declared priority. Every firing is logged on the
``apo_kb.engine`` logger and kept in :attr:`Engine.trace`, which is the chain of
reasons ``--explain`` prints.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from dataclasses import dataclass, field

__all__ = ["Rule", "Engine", "build_engine", "facts_from_report", "match", "match_facts", "mate_verdict"]

log = logging.getLogger("apo_kb.engine")


@dataclass
class Rule:
    """A rule: a first condition to index on, a test on the working memory, an action.

    Attributes
    ----------
    id : str
        Stable id (``mating:PC-NC``, ``mate:bolt-nut``, ``model:s-to-e``).
    key : tuple
        The first condition: the predicate and its constant leading arguments;
        a fact whose first elements equal ``key`` triggers the rule.
    fire : callable
        ``fire(engine, fact)`` asserts derived facts or returns an activation.
    specificity, priority : int
        For the agenda (task-model rules).
    """

    id: str
    key: tuple
    fire: object
    specificity: int = 0
    priority: int = 0


@dataclass
class Engine:
    """Working memory, indexed rules, agenda and trace."""

    rules: list = field(default_factory=list)
    facts: dict = field(default_factory=lambda: defaultdict(list))
    agenda: list = field(default_factory=list)
    trace: list = field(default_factory=list)
    _index: dict = field(default_factory=lambda: defaultdict(list))
    _arity: dict = field(default_factory=lambda: defaultdict(set))

    def add_rule(self, rule: Rule) -> None:
        self.rules.append(rule)
        self._index[rule.key].append(rule)
        self._arity[rule.key[0]].add(len(rule.key))

    def assert_fact(self, fact: tuple) -> None:
        """Add a fact and fire the rules indexed on it (forward chaining)."""
        self.facts[fact[0]].append(fact)
        for n in sorted(self._arity.get(fact[0], ())):
            for rule in self._index.get(fact[:n], ()):
                result = rule.fire(self, fact)
                if result is not None:
                    self.agenda.append((rule, result))

    def query(self, predicate: str):
        return self.facts.get(predicate, [])

    def note(self, line: str) -> None:
        self.trace.append(line)
        log.debug("%s", line)

    def run(self):
        """The agenda in conflict-resolution order: (rule, reasons) of matching models."""
        self.agenda.sort(key=lambda a: (-a[0].specificity, -a[0].priority, a[0].id))
        return list(self.agenda)


# ---------------------------------------------------------------------------- rules


def _mating_rule(entry) -> Rule:
    def fire(engine, fact):
        c = fact[3]
        engine.assert_fact(("mating", c, entry.contact, tuple(entry.relations), entry.equal_curvature))
        engine.note(f"mating {entry.manipulated}-{entry.environment} for contact {c}: {entry.contact}"
                    + (f" ({', '.join(entry.relations)})" if entry.relations else ""))

    # Facts: ("contact", M, E, c): indexed on the two classes.
    return Rule(f"mating:{entry.manipulated}-{entry.environment}",
                ("contact", entry.manipulated, entry.environment), fire)


def mate_verdict(mate, x: dict, y: dict) -> list[str]:
    """Why two properties' parameters do not mate by ``mate`` (empty: they do).

    ``x`` is the manipulated surface's parameters, ``y`` the environment's; each
    parameter the YAML names must agree (choices exactly, numbers within the
    relative tolerance)."""
    why = []
    for eq in mate.equal:
        name = eq["parameter"]
        u, v = x.get(name), y.get(name)
        if isinstance(u, str) or isinstance(v, str):
            if u != v:
                why.append(f"{name} {u} vs {v}")
            continue
        if u is None or v is None:
            why.append(f"{name} missing")
            continue
        if abs(u - v) > eq.get("relative_tolerance", 0.0) * max(abs(u), abs(v)):
            why.append(f"{name} {u:g} vs {v:g}")
    return why


def _mate_rule(mate) -> list[Rule]:
    a, b = mate.between

    def compare(x, y):
        return mate_verdict(mate, x, y)

    def fire(engine, fact):
        _, pid, c, side, params = fact
        other_id = b if pid == a else a
        other_side = "environment" if side == "manipulated" else "manipulated"
        partner = [f for f in engine.query("property") if f[2] == c and f[3] == other_side and f[1] == other_id]
        if not partner:
            # Either side may be seen first; decide when the whole contact is in.
            engine.pending_mates.append((mate, c, side, pid))
            return None
        mine, theirs = params, partner[0][4]
        why = compare(mine, theirs) if side == "manipulated" else compare(theirs, mine)
        engine.assert_fact(("mate", mate.id, c, not why, "; ".join(why)))
        engine.note(f"mate {mate.id} for contact {c}: " + ("agrees" if not why else "fails: " + "; ".join(why)))

    # Facts: ("property", pid, c, side, params): indexed on the property id.
    rules = [Rule(f"mate:{mate.id}", ("property", a), fire)]
    if b != a:
        rules.append(Rule(f"mate:{mate.id}", ("property", b), fire))
    return rules


def _model_rule(model, kb) -> Rule:
    from .conditions import FACT_TESTS

    tests = [(c, FACT_TESTS[c["test"]]) for c in model.conditions]

    def fire(engine, fact):
        reasons, ok = [], True
        for cond, test in tests:
            holds, why = test(cond, model, engine, kb)
            reasons.append(f"{cond['test']}: {'holds' if holds else 'fails'} ({why})")
            ok &= holds
        engine.verdicts[model.id] = (ok, reasons)
        engine.note(f"model {model.id}: {'matches' if ok else 'rejected'}"
                    + (f" ({'; '.join(reasons)})" if reasons else " (no conditions)"))
        return reasons if ok else None

    return Rule(f"model:{model.id}", ("transition", model.from_, model.to), fire,
                specificity=len(model.conditions), priority=model.priority)


def build_engine(kb) -> Engine:
    """An engine with every rule of the knowledge base (cached on the kb)."""
    cached = kb.__dict__.get("_engine_rules")
    if cached is None:
        rules = [_mating_rule(e) for e in kb.mating.entries.values()] if kb.mating else []
        for mate in kb.mates.values():
            rules += _mate_rule(mate)
        rules += [_model_rule(m, kb) for m in kb.models.values() if m.in_tree]
        kb.__dict__["_engine_rules"] = cached = rules
    eng = Engine()
    eng.pending_mates = []
    eng.verdicts = {}
    for r in cached:
        eng.add_rule(r)
    return eng


def facts_from_report(report) -> list[tuple]:
    """The observed facts of a step's end state (see the module docstring)."""
    out = []
    for i, c in enumerate(report.contacts):
        out.append(("contact", c.classes[0], c.classes[1], i))
        if c.kind == "curved" and c.mating.get("curvature_equal"):
            out.append(("curvature-equal", i))
        for side in ("manipulated", "environment"):
            for pid, params in c.properties[side].items():
                out.append(("property", pid, i, side, params))
    return out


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
    agenda : list of (model id, reasons)
    engine : Engine
        With ``verdicts`` (model id -> (ok, reasons)) and ``trace``.
    """
    return match_facts(facts_from_report(report), transition, kb)


def match_facts(facts, transition, kb):
    """:func:`match` on observed facts given directly (see the module docstring)."""
    eng = build_engine(kb)
    for f in facts:
        eng.assert_fact(f)
    _settle_mates(eng)
    eng.assert_fact(("transition",) + tuple(transition))
    return [(r.id.split(":", 1)[1], reasons) for r, reasons in eng.run()], eng


def _settle_mates(eng) -> None:
    """Properties whose partner never came: the mate fails, and says why."""
    done = {(f[1], f[2]) for f in eng.query("mate")}
    for mate, c, side, pid in eng.pending_mates:
        if (mate.id, c) in done:
            continue
        a, b = mate.between
        want = b if pid == a else a
        other = "environment" if side == "manipulated" else "manipulated"
        why = f"the {side} surface is a {pid} but the {other} surface has no {want} property"
        eng.assert_fact(("mate", mate.id, c, False, why))
        eng.note(f"mate {mate.id} for contact {c}: fails: {why}")
        done.add((mate.id, c))
