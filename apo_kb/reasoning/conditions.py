"""Invocation conditions of task models, tested on the engine's working memory.

Each test is one small function registered by :func:`condition` under the stable
id that task models use (``{test: mating-pair}``), with the parameters it takes;
its docstring is its user documentation. A test reads the facts the engine holds
for the step's end state (:mod:`apo_kb.reasoning.facts`) and returns whether
some contact pair satisfies it, with the reason either way, so that an
explanation can say which condition failed and why.
"""

from __future__ import annotations

from dataclasses import dataclass

from .facts import ContactFact, CurvatureEqual, MateFact, Mating, Withdrawn

__all__ = ["ConditionTest", "CONDITIONS", "condition"]


@dataclass(frozen=True)
class ConditionTest:
    """A registered condition test: id, parameters and the function."""

    id: str
    parameters: tuple
    test: object

    @property
    def description(self) -> str:
        return " ".join((self.test.__doc__ or "").split())


#: The condition tests by stable id.
CONDITIONS: dict[str, ConditionTest] = {}


def condition(cid: str, parameters=()):
    """Register a condition test under ``cid``, taking ``parameters``."""
    def register(fn):
        CONDITIONS[cid] = ConditionTest(cid, tuple(parameters), fn)
        return fn
    return register


def _pairs(engine) -> dict:
    return {f.contact: (f.manipulated, f.environment) for f in engine.query(ContactFact)}


@condition("curved-surfaces")
def curved_surfaces(cond, model, engine):
    """Some contact pair has two curved surfaces (neither is planar)."""
    for c, (m, e) in _pairs(engine).items():
        if "PL" not in (m, e):
            return True, f"{m}-{e} (contact {c})"
    return False, "every contact has a planar surface"


@condition("equal-curvature")
def equal_curvature(cond, model, engine):
    """Some curved contact pair has equal curvature (same radius, opposite sense)."""
    eq = [f.contact for f in engine.query(CurvatureEqual)]
    if eq:
        m, e = _pairs(engine)[eq[0]]
        return True, f"{m}-{e} (contact {eq[0]})"
    return False, "no contact pair has equal curvature"


@condition("mating-pair")
def mating_pair(cond, model, engine):
    """Some contact pair is a curved entry of the mating table that lists the
    model's end relation."""
    pairs = _pairs(engine)
    seen = []
    for f in engine.query(Mating):
        if f.kind != "curved":
            continue
        m, e = pairs[f.contact]
        if model.to in f.relations:
            return True, f"{m}-{e} can form {model.to}"
        seen.append(f"{m}-{e} forms {', '.join(f.relations)}")
    return False, ("; ".join(dict.fromkeys(seen)) + f", not {model.to}") if seen else "no curved contact pair"


@condition("made-at-once")
def made_at_once(cond, model, engine):
    """Drawn out along the centre of its admissible directions, the part leaves
    every contact at once, and some contact is a line or a point (a rim, an
    edge, a round surface on another): it came in along that direction in one
    move, all its contacts made together. Faces on faces are made one at a time
    (the planar route: on the table first, then against the wall)."""
    for f in engine.query(Withdrawn):
        if not f.at_once:
            return False, "drawn out along the region's centre, the contacts break one after another"
        small = [k for k in f.kinds if k in ("line", "point")]
        if not small:
            return False, f"no line or point contact, {' and '.join(sorted(set(f.kinds)))} contacts only"
        return True, f"every contact breaks at once ({len(small)} line or point contact(s) of {len(f.kinds)})"
    return False, "the relation has no centre to draw the part out along"


@condition("surface-pair", parameters=("manipulated", "environment"))
def surface_pair(cond, model, engine):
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


@condition("mechanical-mate", parameters=("mate",))
def mechanical_mate(cond, model, engine):
    """Some contact pair's mechanical properties mate by the rule ``mate``."""
    why = []
    for f in engine.query(MateFact):
        if f.mate == cond["mate"]:
            if f.holds:
                return True, f"{f.mate} (contact {f.contact})"
            why.append(f.why)
    return False, "; ".join(dict.fromkeys(why)) or f"no contact pair carries {cond['mate']} properties"


@condition("no-mechanical-mate", parameters=("mate",))
def no_mechanical_mate(cond, model, engine):
    """No contact pair mates by the rule ``mate``."""
    ok, why = mechanical_mate(cond, model, engine)
    return (not ok), (f"but {why}" if ok else why)
