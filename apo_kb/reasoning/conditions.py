"""Invocation conditions of task models, tested on the engine's working memory.

Each test is one small function registered by :func:`condition` under the stable
id that task models use (``{test: mating-pair}``), with the parameters it takes;
its docstring is its user documentation. A test reads the facts the engine holds
for the step's end state (:mod:`apo_kb.reasoning.facts`).

Most tests speak of one contact pair. They return an :class:`Outcome`: the
contacts on which they hold, each with its reason, and why they hold on none.
A condition that names a contact variable (``{test: equal-curvature, contact:
thread}``) binds it, and the conditions that share the variable must hold on
the same contact, as a rule engine joins on a variable (:func:`judge`). Without
a variable a test holds on some contact (``every`` contact for a negation such
as ``no-mechanical-mate``). A few tests speak of the whole step
(``made-at-once``) and return ``(holds, why)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .facts import ContactFact, CurvatureEqual, MateFact, Mating, Withdrawn

__all__ = ["ConditionTest", "CONDITIONS", "Outcome", "condition", "judge"]


@dataclass(frozen=True)
class ConditionTest:
    """A registered condition test.

    Attributes
    ----------
    id : str
        The stable id task models name.
    parameters : tuple of str
        The parameters a condition of this test must carry.
    test : callable
        ``test(cond, model, engine)``: an :class:`Outcome` for a per-contact
        test, ``(holds, why)`` for a whole-step one.
    per_contact : bool
        The test speaks of one contact pair and may bind a contact variable.
    every : bool
        Unbound, the test must hold on every contact (a negation), not some.
    """

    id: str
    parameters: tuple
    test: object
    per_contact: bool = True
    every: bool = False

    @property
    def description(self) -> str:
        return " ".join((self.test.__doc__ or "").split())


@dataclass(frozen=True)
class Outcome:
    """Where a per-contact test holds: contact -> reason, and why it holds on none."""

    on: dict = field(default_factory=dict)
    why_not: str = ""


#: The condition tests by stable id.
CONDITIONS: dict[str, ConditionTest] = {}


def condition(cid: str, parameters=(), per_contact: bool = True, every: bool = False):
    """Register a condition test under ``cid``, taking ``parameters``."""
    def register(fn):
        CONDITIONS[cid] = ConditionTest(cid, tuple(parameters), fn, per_contact, every)
        return fn
    return register


def _pairs(engine) -> dict:
    return {f.contact: (f.manipulated, f.environment) for f in engine.query(ContactFact)}


@condition("curved-surfaces")
def curved_surfaces(cond, model, engine):
    """A contact pair has two curved surfaces (neither is planar)."""
    on = {c: f"{m}-{e}" for c, (m, e) in _pairs(engine).items() if "PL" not in (m, e)}
    return Outcome(on, "every contact has a planar surface")


@condition("equal-curvature")
def equal_curvature(cond, model, engine):
    """A curved contact pair has equal curvature (same radius, opposite sense)."""
    pairs = _pairs(engine)
    on = {f.contact: "-".join(pairs[f.contact]) for f in engine.query(CurvatureEqual)}
    return Outcome(on, "no contact pair has equal curvature")


@condition("mating-pair")
def mating_pair(cond, model, engine):
    """A contact pair is a curved entry of the mating table that lists the
    model's end relation."""
    pairs = _pairs(engine)
    on, seen = {}, []
    for f in engine.query(Mating):
        if f.kind != "curved":
            continue
        m, e = pairs[f.contact]
        if model.to in f.relations:
            on[f.contact] = f"{m}-{e} can form {model.to}"
        else:
            seen.append(f"{m}-{e} forms {', '.join(f.relations)}")
    why = ("; ".join(dict.fromkeys(seen)) + f", not {model.to}") if seen else "no curved contact pair"
    return Outcome(on, why)


@condition("made-at-once", per_contact=False)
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
    """A contact pair has a manipulated surface of one of the listed classes
    (``manipulated``) and an environment surface of one of the listed classes
    (``environment``)."""
    want_m, want_e = set(cond["manipulated"]), set(cond["environment"])
    pairs = _pairs(engine)
    on = {c: f"{m}-{e}" for c, (m, e) in pairs.items() if m in want_m and e in want_e}
    have = ", ".join(sorted({f"{m}-{e}" for m, e in pairs.values()})) or "no contacts"
    return Outcome(on, f"no {'/'.join(sorted(want_m))}-{'/'.join(sorted(want_e))} pair among {have}")


@condition("mechanical-mate", parameters=("mate",))
def mechanical_mate(cond, model, engine):
    """A contact pair's mechanical properties mate by the rule ``mate``."""
    on, why = {}, []
    for f in engine.query(MateFact):
        if f.mate == cond["mate"]:
            if f.holds:
                on[f.contact] = f.mate
            else:
                why.append(f.why)
    return Outcome(on, "; ".join(dict.fromkeys(why)) or f"no contact pair carries {cond['mate']} properties")


@condition("no-mechanical-mate", parameters=("mate",), every=True)
def no_mechanical_mate(cond, model, engine):
    """A contact pair's properties do not mate by the rule ``mate`` (unbound:
    no contact pair does)."""
    mated = mechanical_mate(cond, model, engine).on
    on = {c: f"no {cond['mate']}" for c in _pairs(engine) if c not in mated}
    return Outcome(on, f"but {cond['mate']} (contact {min(mated)})" if mated else "no contacts")


def judge(model, engine) -> list[tuple[str, bool, str, int | None]]:
    """Test every condition of ``model``, joining those that share a contact variable.

    Conditions are taken in order; a variable's contacts are narrowed by each
    condition that names it, and a condition fails where it leaves none.

    Returns
    -------
    list of (test, holds, why, contact)
        One entry per condition; ``contact`` is the contact a holding
        per-contact condition speaks of (the variable's binding), else None.
    """
    contacts = sorted(_pairs(engine))
    results, narrowed, by = [], {}, {}
    for cond in model.conditions:
        reg = CONDITIONS[cond["test"]]
        out = reg.test(cond, model, engine)
        var = cond.get("contact")
        if not reg.per_contact:
            results.append([cond, out[0], out[1], None])
        elif var is None:
            holds = set(out.on) >= set(contacts) if reg.every else bool(out.on)
            first = min(out.on) if out.on and not reg.every else None
            why = (f"{out.on[first]} (contact {first})" if first is not None else "every contact") if holds \
                else out.why_not
            results.append([cond, holds, why, first])
        else:
            before = narrowed.get(var, contacts)
            now = [c for c in before if c in out.on]
            if now:
                results.append([cond, True, out.on, var])
            elif var in narrowed and not before:
                results.append([cond, False, f"not tested: no contact is {var} (an earlier condition on it "
                                              f"failed)", None])
            elif out.on:
                where = ", ".join(str(c) for c in sorted(out.on))
                bound = ", ".join(str(c) for c in before)
                results.append([cond, False, f"holds on contact {where} only, but {', '.join(by[var])} "
                                              f"bound {var} to contact {bound}", None])
            else:
                results.append([cond, False, out.why_not, None])
            narrowed[var] = now
            by.setdefault(var, []).append(cond["test"])
    for r in results:  # a joined condition speaks of its variable's final binding
        if isinstance(r[2], dict):
            if narrowed[r[3]]:
                c = narrowed[r[3]][0]
                r[2], r[3] = f"{r[2][c]} ({r[3]} = contact {c})", c
            else:
                c = min(r[2])
                r[2], r[3] = f"{r[2][c]} (contact {c})", c
    return [(c["test"], holds, why, contact) for c, holds, why, contact in results]
