"""Mating rules of mechanical properties (``mates`` of ``surface_rules/mechanical_properties.yaml``).

A rule names two properties and the parameters that must agree (a bolt and a
nut of one pitch). It may also speak of the two surfaces' axes (``axes``):
that they lie parallel, and that they stand the distance apart which a formula
of both properties' parameters gives (two gears mesh at ``m (z1 + z2) / 2``).
The formula's symbols are the parameters prefixed ``a_`` (the surface carrying
the first property of ``between``) and ``b_`` (the other).

numpy and sympy are imported where a rule on axes is judged: the knowledge is
loaded by command-line queries that must not pay for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .formulas import Formula
from .model import Where

__all__ = ["Mate", "MateResult", "axis_symbols"]


@dataclass(frozen=True)
class MateResult:
    """Whether two surfaces' mechanical properties mate by a rule, and why not."""

    mate: str
    holds: bool
    why: str = ""

    def to_dict(self) -> dict:
        return {"id": self.mate, "ok": self.holds, **({"why": self.why} if self.why else {})}


def _value(formula: Formula, values: dict) -> float:
    """The formula's value: its checked sympy expression with numbers put in
    for its symbols (``a_module`` is no slot symbol, and lambdify's code
    generation takes only those)."""
    import sympy  # heavy: only a rule on axes pays for it

    out = formula.expr.xreplace({sympy.Symbol(s): sympy.Float(values[s]) for s in formula.symbols})
    return float(out)


def axis_symbols(first, second) -> dict[str, str]:
    """The symbols an ``axes.distance`` formula may use: ``a_NAME`` and
    ``b_NAME`` for the numeric parameters of properties ``first`` and ``second``
    (:class:`~apo_kb.knowledge.model.MechanicalProperty`), all scalars."""
    return {f"{side}_{name}": "scalar" for side, prop in (("a", first), ("b", second))
            for name, q in prop.parameters.items() if q["type"] != "choice"}


@dataclass
class Mate:
    """A mating rule of mechanical properties (a bolt and a nut of one pitch).

    Attributes
    ----------
    axes : dict or None
        ``parallel_deg`` (the axes' largest angle), ``distance`` (formula text)
        and ``relative_tolerance``; None when the rule does not speak of axes.
    distance : Formula or None
        ``axes.distance`` checked and built (:mod:`apo_kb.knowledge.formulas`).
    """

    id: str
    between: tuple[str, str]
    equal: list[dict]
    description: str = ""
    where: Where | None = None
    axes: dict | None = None
    distance: Formula | None = None
    axes_where: Where | None = None

    def disagreements(self, x: dict, y: dict) -> list[str]:
        """Why two properties' parameters do not mate (empty: they do).

        ``x`` is the manipulated surface's parameters, ``y`` the environment's;
        each parameter the rule names must agree
        (choices exactly, numbers within the relative tolerance)."""
        why = []
        for eq in self.equal:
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

    def axis_disagreements(self, x: dict, y: dict, gx: dict, gy: dict) -> list[str]:
        """Why the two surfaces' axes do not stand as the rule says (empty: they do).

        ``x`` is the parameters of the surface carrying the rule's first
        property, ``y`` the other's; ``gx``, ``gy`` the two
        surfaces' geometry (``axis`` (3,), ``point`` (3,)) in one frame."""
        if self.axes is None:
            return []
        import numpy as np  # heavy: the knowledge is loaded by queries that must not pay for numpy

        if any(g.get("axis") is None or g.get("point") is None for g in (gx, gy)):
            return ["the surfaces have no axes"]
        a, b = np.asarray(gx["axis"], float), np.asarray(gy["axis"], float)
        angle = math.degrees(math.acos(min(1.0, abs(float(a @ b)) / (np.linalg.norm(a) * np.linalg.norm(b)))))
        limit = float(self.axes.get("parallel_deg", 1.0))
        if angle > limit:
            return [f"axes {angle:.3g} deg apart, not parallel within {limit:g}"]
        if self.distance is None:
            return []
        values = {f"{side}_{k}": v for side, params in (("a", x), ("b", y)) for k, v in params.items()
                  if isinstance(v, (int, float)) and not isinstance(v, bool)}
        missing = [s for s in self.distance.symbols if s not in values]
        if missing:
            return [f"{', '.join(missing)} missing for the distance {self.distance.text}"]
        want = _value(self.distance, values)
        a = a / np.linalg.norm(a)
        d = np.asarray(gy["point"], float) - np.asarray(gx["point"], float)
        have = float(np.linalg.norm(d - (d @ a) * a))
        tol = float(self.axes.get("relative_tolerance", 0.0))
        if abs(have - want) > tol * abs(want):
            return [f"axes {have:.4g} apart, expected {self.distance.text} = {want:.4g} "
                    f"within {100 * tol:g}%"]
        return []

    def verdict(self, manipulated: dict, environment: dict, geometry=None) -> MateResult | None:
        """The rule on one contact, from both surfaces' properties (id ->
        parameters) and, for a rule on axes, their geometry ``geometry``
        ((manipulated params, environment params)); None when neither surface
        carries a property of the rule.

        One side carrying half of the rule (a bolt in an unthreaded hole) fails,
        and says so."""
        a, b = self.between
        gm, ge = geometry if geometry is not None else ({}, {})
        if a in manipulated and b in environment:
            x, y, gx, gy = manipulated[a], environment[b], gm, ge
        elif b in manipulated and a in environment:
            x, y, gx, gy = environment[a], manipulated[b], ge, gm
        else:
            for side, mine, other in (("manipulated", manipulated, environment),
                                      ("environment", environment, manipulated)):
                for have, want in ((a, b), (b, a)):
                    if have in mine and want not in other:
                        where = "environment" if side == "manipulated" else "manipulated"
                        return MateResult(self.id, False, f"the {side} surface is a {have} but the "
                                                          f"{where} surface has no {want} property")
            return None
        why = self.disagreements(manipulated[a if a in manipulated else b],
                                 environment[b if a in manipulated else a])
        if not why:
            why = self.axis_disagreements(x, y, gx, gy)
        return MateResult(self.id, not why, "; ".join(why))
