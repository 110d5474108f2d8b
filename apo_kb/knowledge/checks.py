"""Cross-file checks of the knowledge base, for ``apo-kb validate``.

The schemas check each file on its own; these check that the files fit
together. Each check is one small function registered in :data:`CHECKS` under a
stable id; it yields located :class:`~apo_kb.errors.KnowledgeError` problems and
its docstring is its user documentation (``apo-kb validate --list-checks``).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from types import SimpleNamespace

import ast
import re

from ..errors import FormulaError, KnowledgeError
from .formulas import MAX_LENGTH, parse_formula
from .criteria import tree_differences
from .model import TEXT_FIELDS, KnowledgeBase, Vocabulary, Where

__all__ = ["CHECKS", "cross_check"]

def _err(where: Where | None, message: str, cls=KnowledgeError) -> KnowledgeError:
    if where is None:
        return cls(message)
    return cls(message, file=where.file, line=where.line, column=where.column)


def check_required_files(kb: KnowledgeBase, vocab: Vocabulary):
    """The knowledge base has a curvature-class file and a mating table."""
    if kb.curvature is None:
        yield KnowledgeError("expected a file of kind curvature_classes in the knowledge base; found none")
    if kb.mating is None:
        yield KnowledgeError("expected a file of kind mating_table in the knowledge base; found none")


def check_slots(kb: KnowledgeBase, vocab: Vocabulary):
    """Slot symbols are unique in a model, observables are known and of the slot's
    type, formulas parse over the other slots with the slot's type, and formulas
    do not depend on each other in a cycle."""
    for m in kb.models.values():
        types: dict[str, str] = {}
        for s in m.slots:
            if s.symbol in types:
                yield _err(s.where, f"expected each slot symbol once in task model {m.id!r}; "
                                    f"found {s.symbol!r} again")
            types[s.symbol] = s.type
        deps: dict[str, tuple[str, ...]] = {}
        for s in m.slots:
            if s.observe is not None:
                obs = vocab.observables.get(s.observe)
                if obs is None:
                    yield _err(s.where, f"unknown observable {s.observe!r} in slot {s.symbol}; "
                                        f"expected one of {', '.join(sorted(vocab.observables))}")
                elif obs != s.type:
                    yield _err(s.where, f"slot {s.symbol} is a {s.type} but observable "
                                        f"{s.observe!r} is a {obs}")
                continue
            if s.type == "rotation":
                yield _err(s.where, f"slot {s.symbol}: a rotation must be observed, not computed")
                continue
            others = {k: v for k, v in types.items() if k != s.symbol}
            w = s.formula_where or s.where
            try:
                f = parse_formula(s.formula, others, w.file, w.line, w.column)
            except FormulaError as exc:
                if s.symbol in str(exc) and s.symbol in s.formula:
                    exc = FormulaError(f"{exc.message} (a slot cannot use itself)",
                                       exc.file, exc.line, exc.column)
                yield exc
                continue
            if f.type != s.type:
                yield _err(w, f"slot {s.symbol} is a {s.type} but its formula "
                              f"{s.formula!r} is a {f.type}", FormulaError)
            deps[s.symbol] = f.symbols
        cycle = _find_cycle(deps)
        if cycle:
            yield _err(m.slot(cycle[0]).where,
                       f"slot formulas of task model {m.id!r} depend on each other in a cycle: "
                       + " -> ".join(cycle + [cycle[0]]), FormulaError)


def _find_cycle(deps):
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for d in deps.get(n, ()):
            if d not in deps:
                continue
            if state.get(d) == 1:
                return stack[stack.index(d):]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(deps):
        if n not in state:
            found = visit(n)
            if found:
                return list(found)
    return None


def check_macros(kb: KnowledgeBase, vocab: Vocabulary):
    """Macro steps name known primitives with exactly their arguments, and use
    only the macro's declared parameters."""
    for mac in kb.macros.values():
        for label, step, w in mac.every_step():
            yield from _step_problems(kb, step, w, mac.where, mac.parameters, f"macro {mac.id!r} ({label})")


def _step_problems(kb, step, w, where, parameters, owner):
    """The problems of one macro or recovery step (``owner`` says whose): an
    unknown primitive, unknown or missing arguments, a symbol that is not one
    of ``parameters``."""
    prim = kb.primitives.get(step["command"])
    if prim is None:
        yield _err(w.get("command", where), f"unknown primitive command {step['command']!r} in {owner}; "
                                            f"expected one of {', '.join(sorted(kb.primitives))}")
        return
    names = [a["name"] for a in prim.arguments]
    for k in step:
        if k != "command" and k not in names:
            yield _err(w.get(k, where), f"unknown argument {k!r} for command {prim.id!r}; expected "
                                        f"{', '.join(names) or 'no arguments'}")
    for a in (x["name"] for x in prim.arguments if not x.get("optional")):
        if a not in step:
            yield _err(w.get("command", where), f"missing argument {a!r} for command {prim.id!r} in {owner}")
    params = {p: "scalar" for p in parameters}
    for a in prim.arguments:
        if a["name"] not in step:
            continue
        try:
            # Types are checked per model (check_model_macros); here only names.
            _symbols_of(step[a["name"]], params, w.get(a["name"], where))
        except FormulaError as exc:
            yield exc


def _symbols_of(text, params, where):
    if len(str(text)) > MAX_LENGTH:  # checked before Python's parser sees it
        return parse_formula(text, params, where.file, where.line, where.column)
    try:
        tree = ast.parse(str(text).strip(), mode="eval")
    except SyntaxError:
        return parse_formula(text, params, where.file, where.line, where.column)
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id not in params and not _is_function(tree, node):
            col = None if where.column is None else where.column + node.col_offset
            raise FormulaError(f"formula {str(text)!r}: symbol {node.id!r} is not a parameter of "
                               f"the macro; declared: {', '.join(params) or 'none'}",
                               where.file, where.line, col)
    return None


def _is_function(tree, name_node):
    return any(isinstance(n, ast.Call) and n.func is name_node for n in ast.walk(tree))


def check_model_macros(kb: KnowledgeBase, vocab: Vocabulary):
    """Every model's macro exists, the model defines every parameter of it, and
    each step argument has the type its primitive command asks for."""
    for m in kb.models.values():
        mac = kb.macros.get(m.macro)
        if mac is None and not kb.partial:
            hint = ", ".join(sorted(kb.macros))
            yield _err(m.where, f"unknown macro {m.macro!r} in task model {m.id!r}; "
                                f"expected one of {hint}")
            continue
        if mac is None:
            continue
        types = {s.symbol: s.type for s in m.slots}
        missing = [p for p in mac.parameters if p not in types]
        if missing:
            yield _err(m.where, f"task model {m.id!r} uses macro {mac.id!r} but defines no slot "
                                f"for {', '.join(missing)}")
            continue
        params = {p: types[p] for p in mac.parameters}
        yield from _macro_arguments(kb, mac, params, f"with the slots of task model {m.id!r}", rotations=True)


def check_relations(kb: KnowledgeBase, vocab: Vocabulary):
    """Tree models change the relation; global models are a-to-s or s-to-s."""
    for m in kb.models.values():
        if m.in_tree and m.from_ == m.to:
            yield _err(m.where, f"task model {m.id!r} goes from {m.from_} to itself; only "
                                "global and revolute models may")
        if m.family == "global" and m.to != "3d-s":
            yield _err(m.where, f"global task model {m.id!r} must end in 3d-s (detach or "
                                f"transfer); found {m.to}")


def check_conditions(kb: KnowledgeBase, vocab: Vocabulary):
    """Conditions carry exactly the parameters their test needs, with known
    curvature classes and mates; only tests of one contact bind a contact
    variable, and a variable joins at least two conditions."""
    classes = set(kb.curvature.classes) if kb.curvature else None
    for m in kb.models.values():
        for i, c in enumerate(m.conditions):
            test = c["test"]
            if test not in vocab.conditions:
                yield _err(m.where, f"unknown condition test {test!r} in task model {m.id!r}; "
                                    f"expected one of {', '.join(sorted(vocab.conditions))}")
                continue
            want = set(vocab.conditions[test])
            got = set(c) - {"test", "contact"}
            if "contact" in c and test not in vocab.joinable:
                yield _err(m.where, f"condition {test!r} of task model {m.id!r} speaks of the whole step; "
                                    f"it takes no contact variable, found contact: {c['contact']!r}")
            for k in sorted(got - want):
                yield _err(m.where, f"condition {test!r} of task model {m.id!r} takes "
                                    f"{', '.join(sorted(want)) or 'no parameters'}; found {k!r}")
            for k in sorted(want - got):
                yield _err(m.where, f"condition {test!r} of task model {m.id!r} needs {k!r}")
            if classes is not None:
                for side in ("manipulated", "environment"):
                    for cls in c.get(side, []):
                        if cls not in classes:
                            yield _err(m.where, f"unknown curvature class {cls!r} in condition "
                                                f"{test!r} of task model {m.id!r}; expected one of "
                                                f"{', '.join(sorted(classes))}")
            if "mate" in c and c["mate"] not in kb.mates and not kb.partial:
                yield _err(m.where, f"unknown mate {c['mate']!r} in task model {m.id!r}; expected "
                                    f"one of {', '.join(sorted(kb.mates)) or 'none defined'}")
        uses = Counter(c["contact"] for c in m.conditions if "contact" in c)
        for var in sorted(v for v, n in uses.items() if n == 1):
            yield _err(m.where, f"contact variable {var!r} of task model {m.id!r} is named by one condition "
                                "only; expected it in two or more, which it joins on one contact (a typo?)")


def check_priorities(kb: KnowledgeBase, vocab: Vocabulary):
    """Two models of the same transition with the same invocation conditions
    must declare different priorities, or the engine could not choose."""
    by_key = defaultdict(list)
    for m in kb.models.values():
        by_key[(m.from_, m.to, m.condition_key())].append(m)
    for (frm, to, _), ms in by_key.items():
        by_prio = defaultdict(list)
        for m in ms:
            by_prio[m.priority].append(m)
        for prio, same in by_prio.items():
            if len(same) > 1:
                names = ", ".join(repr(x.id) for x in same)
                yield _err(same[1].where, f"task models {names} both go from {frm} to {to} with "
                                          f"the same conditions and priority {prio}; declare "
                                          "different priorities")


def check_planar_tree(kb: KnowledgeBase, vocab: Vocabulary):
    """When the knowledge has planar models, every arc of the procedure tree
    that 001's disassembly criteria give (``apo-kb transitions --derive``) has one."""
    planar = [m for m in kb.models.values() if m.family == "planar"]
    if not planar:
        return
    where = Where(planar[0].where.file, 1, 1) if planar[0].where else None
    for d in tree_differences(planar):
        if d.kind == "missing":
            yield _err(where, f"the planar procedure tree lacks the arc {d.from_} -> {d.to}; expected a "
                              "planar task model for it (001, Table 3; the disassembly criteria give it: "
                              "apo-kb transitions --derive)")


def check_curvature_and_mating(kb: KnowledgeBase, vocab: Vocabulary):
    """Curvature classes do not overlap; the mating table names known classes,
    covers every ordered pair, and gives curved entries their relations."""
    if kb.curvature is None or kb.mating is None:
        return
    classes = kb.curvature.classes
    ids = list(classes)

    def covers(a, b):
        return a == "any" or b == "any" or a == b

    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            ca, cb = classes[a], classes[b]
            if covers(ca.gaussian, cb.gaussian) and covers(ca.mean, cb.mean):
                yield _err(kb.curvature.where, f"curvature classes {a} and {b} overlap "
                                               f"(K {ca.gaussian}/{cb.gaussian}, M {ca.mean}/{cb.mean})")
    for (mc, ec), e in kb.mating.entries.items():
        for cls in (mc, ec):
            if cls not in classes:
                yield _err(e.where, f"unknown curvature class {cls!r} in the mating table; "
                                    f"expected one of {', '.join(ids)}")
        if e.contact == "curved" and not e.relations:
            yield _err(e.where, f"curved mating pair {mc}-{ec} must list its relations")
        if e.contact != "curved" and e.relations:
            yield _err(e.where, f"{e.contact} mating pair {mc}-{ec} cannot list relations; "
                                "only curved pairs do")
    for a in ids:
        for b in ids:
            if (a, b) not in kb.mating.entries:
                yield _err(kb.mating.where, f"the mating table lacks the pair {a}-{b} "
                                            "(manipulated-environment); every pair must be listed")


def check_mechanical(kb: KnowledgeBase, vocab: Vocabulary):
    """Properties name known surface classes; mates name known properties and
    parameters that both have; choice parameters list their choices."""
    classes = set(kb.curvature.classes) if kb.curvature else None
    for p in kb.properties.values():
        if classes is not None:
            for cls in p.surface_classes:
                if cls not in classes:
                    yield _err(p.where, f"unknown curvature class {cls!r} for property {p.id!r}")
        for name, q in p.parameters.items():
            if q["type"] == "choice":
                if not q.get("choices"):
                    yield _err(p.where, f"choice parameter {name!r} of {p.id!r} needs choices")
                elif "default" in q and q["default"] not in q["choices"]:
                    yield _err(p.where, f"default {q['default']!r} of {p.id}.{name} is not one "
                                        f"of {', '.join(q['choices'])}")
    for mate in kb.mates.values():
        props = []
        for pid in mate.between:
            if pid not in kb.properties:
                yield _err(mate.where, f"unknown mechanical property {pid!r} in mate {mate.id!r}; "
                                       f"expected one of {', '.join(sorted(kb.properties))}")
            else:
                props.append(kb.properties[pid])
        if len(props) != 2:
            continue
        for eq in mate.equal:
            for p in props:
                if eq["parameter"] not in p.parameters:
                    yield _err(mate.where, f"mate {mate.id!r} compares {eq['parameter']!r}, which "
                                           f"property {p.id!r} does not have")


_FIELD = re.compile(r"\{([^{}]*)\}")
_COMMAND_WORD = re.compile(r"[A-Z][A-Z0-9_]*(\s|\(|\Z)")


def check_text_forms(kb: KnowledgeBase, vocab: Vocabulary):
    """A primitive's text form names only the command's fields (hand, object,
    orientation, yaw) and the primitive's own arguments, each as ``{name}``."""
    for prim in kb.primitives.values():
        if prim.text is None:
            continue
        allowed = set(TEXT_FIELDS) | {a["name"] for a in prim.arguments}
        for name in _FIELD.findall(prim.text):
            if name not in allowed:
                yield _err(prim.where, f"text form of primitive {prim.id!r}: unknown field "
                                       f"{{{name}}}; expected one of "
                                       f"{', '.join('{' + f + '}' for f in sorted(allowed))}")
        if not _COMMAND_WORD.match(prim.text):  # a program line is a command, never a section or a blank
            yield _err(prim.where, f"text form of primitive {prim.id!r}: expected a command word in capitals "
                                   f"first (MOVES, CLOSE); found {prim.text[:40]!r}")
        if _FIELD.sub("", prim.text).count("{") or _FIELD.sub("", prim.text).count("}"):
            yield _err(prim.where, f"text form of primitive {prim.id!r}: expected fields as "
                                   f"{{name}}; found an unmatched brace in {prim.text!r}")


def check_skeleton(kb: KnowledgeBase, vocab: Vocabulary):
    """The step skeleton has one ``arcs`` section; its models and macros exist;
    every parameter of a section's macro is a slot of its model or bound to an
    observable of the parameter's type."""
    sk = kb.skeleton
    if sk is None:
        if not kb.partial:
            yield KnowledgeError("expected a file of kind step_skeleton in the knowledge base; found none")
        return
    arcs = [s for s in sk.sections if s.is_arcs]
    if len(arcs) != 1:
        yield _err(sk.where, f"expected exactly one section without model or macro (the task "
                             f"models' arcs) in the step skeleton; found {len(arcs)}")
    for s in sk.sections:
        if s.is_arcs:
            if s.recovery is not None:
                yield _err(s.where, f"skeleton section {s.id!r} is the task models' arcs, whose macros say "
                                    f"their own recoveries; found on_failure")
            continue
        model = kb.models.get(s.model) if s.model else None
        if s.model and model is None:
            if not kb.partial:
                yield _err(s.where, f"unknown task model {s.model!r} in skeleton section {s.id!r}")
            continue
        macro_id = model.macro if model else s.macro
        mac = kb.macros.get(macro_id)
        if mac is None:
            if not kb.partial:
                yield _err(s.where, f"unknown macro {macro_id!r} in skeleton section {s.id!r}")
            continue
        bound = dict(s.bind)
        slots = {x.symbol for x in model.slots} if model else set()
        for sym in mac.parameters:
            if sym not in bound and sym not in slots:
                yield _err(s.where, f"skeleton section {s.id!r}: parameter {sym} of macro "
                                    f"{mac.id!r} is neither a slot nor bound")
        for sym, obs in bound.items():
            if sym not in mac.parameters:
                yield _err(s.where, f"skeleton section {s.id!r} binds {sym}, which macro "
                                    f"{mac.id!r} does not take ({', '.join(mac.parameters)})")
            if obs not in vocab.observables:
                yield _err(s.where, f"skeleton section {s.id!r}: unknown observable {obs!r}; "
                                    f"expected one of {', '.join(sorted(vocab.observables))}")
        if model is None and all(o in vocab.observables for o in bound.values()):
            yield from _macro_arguments(kb, mac, {sym: vocab.observables[o] for sym, o in bound.items()},
                                        f"in skeleton section {s.id!r}")
        yield from _section_recovery(kb, vocab, s, mac, model)


def _section_recovery(kb, vocab, s, mac, model):
    """A skeleton section's recovery: its steps as a macro's, over the
    parameters of the section's macro, each bound or a slot of its model."""
    if s.recovery is None:
        return
    owner = f"the recovery of skeleton section {s.id!r}"
    steps = [(f"step {i + 1}", r, w) for i, (r, w) in enumerate(zip(s.recovery.steps, s.recovery.step_where))]
    for _, r, w in steps:
        yield from _step_problems(kb, r, w, s.where, mac.parameters, owner)
    bound = dict(s.bind)
    types = {x.symbol: x.type for x in model.slots} if model else {}
    types.update({sym: vocab.observables[o] for sym, o in bound.items() if o in vocab.observables})
    yield from _macro_arguments(kb, mac, types, f"in {owner}", steps=steps)


def _macro_arguments(kb, mac, params, user, rotations=False, steps=None):
    """Each argument of ``mac``'s steps (or of ``steps``, (label, step, where)
    triples) parses with ``params`` (``user`` says whose) and has the type its
    primitive asks for; unknown symbols are reported once, by check_macros."""
    for _, step, w in (mac.every_step() if steps is None else steps):
        prim = kb.primitives.get(step["command"])
        if prim is None:
            continue
        for a in prim.arguments:
            if a["name"] not in step or (a["type"] == "rotation" and not rotations):
                continue
            aw = w.get(a["name"], mac.where)
            try:
                f = parse_formula(step[a["name"]], params, aw.file, aw.line, aw.column)
            except FormulaError as exc:
                if "not a parameter" not in str(exc) and "unknown symbol" not in str(exc):
                    yield exc
                continue
            if f.type != a["type"]:
                yield _err(aw, f"argument {a['name']!r} of {prim.id!r} must be a {a['type']}; "
                               f"{user}, {f.text!r} is a {f.type}", FormulaError)


def check_rotational(kb: KnowledgeBase, vocab: Vocabulary):
    """The rotational relations name every kind of freedom a contact state can
    have (0 to 3 free rotations and translations, a screw or a turn, about a
    point or not)."""
    if kb.rotational is None:
        return
    for r, t, pitch, centre in _freedom_kinds():
        case = SimpleNamespace(rotations=r, translations=t, pitch=pitch, centre=centre, length=1.0)
        if kb.rotational.name(case) is None:
            what = (f"{r} free rotation(s) and {t} free translation(s)" + (", a screw" if pitch else "")
                    + (", about one point" if centre is not None else ""))
            yield _err(kb.rotational.where, f"no rotational relation names a state with {what}; expected "
                                            "one whose conditions hold (a last one without conditions names "
                                            "the rest)")
            return


def _freedom_kinds():
    """Every kind of twist freedom: (rotations, translations, pitch, centre)."""
    for r in range(4):
        for t in range(4):
            for pitch in ((None,) if r != 1 else (0.0, 0.1)):
                for centre in ((None, (0.0, 0.0, 0.0)) if r == 3 and t == 0 else (None,)):
                    yield r, t, pitch, centre


#: The registered cross-checks, by stable id, in the order they run.
CHECKS = {
    "required-files": check_required_files,
    "slots": check_slots,
    "macros": check_macros,
    "model-macros": check_model_macros,
    "relations": check_relations,
    "conditions": check_conditions,
    "priorities": check_priorities,
    "planar-tree": check_planar_tree,
    "curvature-and-mating": check_curvature_and_mating,
    "mechanical": check_mechanical,
    "text-forms": check_text_forms,
    "skeleton": check_skeleton,
    "rotational": check_rotational,
}


def cross_check(kb: KnowledgeBase, vocab: Vocabulary, complete: bool = True) -> list[KnowledgeError]:
    """Run every registered check against the code's ``vocab``; ``complete`` is
    false when some files failed their schema, and then the checks that need the
    whole base are skipped."""
    problems: list[KnowledgeError] = []
    kb.partial = not complete
    for cid, fn in CHECKS.items():
        if not complete and cid in ("required-files", "planar-tree", "curvature-and-mating"):
            continue
        problems.extend(fn(kb, vocab))
    return problems
