"""Knowledge objects from schema-valid documents, with duplicate and singleton checks.

Pure: the documents come parsed (:mod:`apo_kb.knowledge.yaml_source`), and which
of them are shipped is the caller's word (``doc.shipped``). A user's definition
replaces a shipped one of the same id; two definitions of one id among the
user's files, or among the shipped ones, are an error.
"""

from __future__ import annotations

import logging

from ..errors import FormulaError, KnowledgeError
from .formulas import parse_formula
from .model import (CurvatureClass, CurvatureRules, Fit, Gripper, KnowledgeBase, Macro, MatingEntry, Recovery,
                    MatingTable, MechanicalProperty, Primitive, SkeletonSection, Slot, StepSkeleton,
                    TaskModel, Where)
from .mates import Mate, axis_symbols
from .rotational import RotationalRelation, RotationalTaxonomy

__all__ = ["build_kb"]

log = logging.getLogger("apo_kb.knowledge")


def build_kb(docs) -> tuple[KnowledgeBase, list[KnowledgeError]]:
    """A :class:`KnowledgeBase` from documents (each with ``shipped`` set).

    Returns
    -------
    kb : KnowledgeBase
    problems : list of KnowledgeError
    """
    kb = KnowledgeBase()
    problems: list[KnowledgeError] = []
    # Shipped files first, so that a user's file always comes after what it replaces.
    for doc in sorted(docs, key=lambda d: not getattr(d, "shipped", False)):
        kb.sources.append(doc.path)
        problems += _BUILDERS[doc.data["kind"]](kb, doc)
    problems += _mate_distances(kb)
    return kb, problems


def _mate_distances(kb) -> list[KnowledgeError]:
    """Each mate's ``axes.distance`` checked over both properties' parameters,
    once every file has given its properties."""
    problems = []
    for mate in kb.mates.values():
        text = (mate.axes or {}).get("distance")
        if text is None or any(p not in kb.properties for p in mate.between):
            continue                          # an unknown property: check_mechanical says so
        w = mate.axes_where or mate.where
        try:
            mate.distance = parse_formula(text, axis_symbols(*(kb.properties[p] for p in mate.between)),
                                          w.file, w.line, w.column)
        except FormulaError as exc:
            problems.append(exc)
    return problems


def _located(doc, path, key: str) -> Where:
    """Where the value at ``path + (key,)`` starts, inside its quotes if quoted."""
    line, col = doc.where(path + (key,))
    if col is not None and doc.styles.get(path + (key,)) in ("'", '"'):
        col += 1
    return Where(doc.path, line, col)


def _add(kb, table: dict, key, obj, doc, path, what) -> list[KnowledgeError]:
    """Put ``obj`` in ``table`` unless it clashes; a user's replaces a shipped one."""
    old = table.get(key)
    if old is not None:
        if getattr(doc, "shipped", False) or old.where.file not in kb.shipped_files:
            return [_dup(doc, path, what, key, old.where)]
        log.info("%s %r from %s replaces the shipped one (%s)", what, key, _where(doc, path), old.where)
    table[key] = obj
    if getattr(doc, "shipped", False):
        kb.shipped_files.add(doc.path)
    return []


def _where(doc, path=()) -> Where:
    line, col = doc.where(path)
    return Where(doc.path, line, col)


def _dup(doc, path, what, ident, first: Where) -> KnowledgeError:
    return doc.error(f"expected each {what} id once; found {ident!r} again (first at {first})",
                     path)


def _build_models(kb, doc):
    problems = []
    for i, m in enumerate(doc.data.get("models", [])):
        path = ("models", i)
        slots = []
        for j, s in enumerate(m["slots"]):
            sp = path + ("slots", j)
            fw = _located(doc, sp, "formula") if "formula" in s else None
            slots.append(Slot(symbol=s["symbol"], name=s["name"], type=s["type"],
                              meaning=s["meaning"], observe=s.get("observe"),
                              formula=None if "formula" not in s else str(s["formula"]),
                              where=_where(doc, sp), formula_where=fw))
        model = TaskModel(id=m["id"], from_=m["from"], to=m["to"], family=m["family"],
                          macro=m["macro"], slots=slots, priority=m.get("priority", 0),
                          description=m.get("description", ""),
                          conditions=[dict(c) for c in m.get("conditions", [])],
                          where=_where(doc, path))
        problems += _add(kb, kb.models, model.id, model, doc, path + ("id",), "task model")
    return problems


def _build_macros(kb, doc):
    problems = []
    for i, p in enumerate(doc.data.get("primitives", [])):
        path = ("primitives", i)
        prim = Primitive(id=p["id"], arguments=[dict(a) for a in p["arguments"]],
                         description=p.get("description", ""), text=p.get("text"),
                         where=_where(doc, path), fails=p.get("fails", ""))
        problems += _add(kb, kb.primitives, prim.id, prim, doc, path + ("id",), "primitive")
    for i, m in enumerate(doc.data.get("macros", [])):
        path = ("macros", i)
        step_where = [{k: _located(doc, path + ("steps", j), k) for k in step if k != "on_failure"}
                      for j, step in enumerate(m["steps"])]
        recovery = {j: _recovery(doc, step, path + ("steps", j)) for j, step in enumerate(m["steps"])
                    if "on_failure" in step}
        macro = Macro(id=m["id"], parameters=list(m["parameters"]),
                      steps=[{k: v for k, v in s.items() if k != "on_failure"} for s in m["steps"]],
                      description=m.get("description", ""), where=_where(doc, path), step_where=step_where,
                      recovery=recovery)
        problems += _add(kb, kb.macros, macro.id, macro, doc, path + ("id",), "macro")
    return problems


def _recovery(doc, data, path) -> Recovery | None:
    """The :class:`Recovery` of the ``on_failure`` of ``data`` (a macro step or
    a skeleton section at ``path`` in ``doc``), or None."""
    if "on_failure" not in data:
        return None
    rec, rp = data["on_failure"], path + ("on_failure", "steps")
    return Recovery(int(rec["attempts"]), [dict(r) for r in rec["steps"]],
                    [{k: _located(doc, rp + (n,), k) for k in r} for n, r in enumerate(rec["steps"])])


def _singleton(kb, doc, attr, what):
    existing = getattr(kb, attr)
    if existing is None:
        return []
    if not getattr(doc, "shipped", False) and existing.where.file in kb.shipped_files:
        log.info("%s %s replaces the shipped one (%s)", what, doc.path, existing.where.file)
        return []
    return [doc.error(f"expected one {what} in the knowledge base; found a second one "
                      f"(first at {existing.where})", ("kind",))]


def _build_curvature(kb, doc):
    problems = _singleton(kb, doc, "curvature", "curvature-class file")
    if problems:
        return problems
    d = doc.data
    classes = {}
    for i, c in enumerate(d["classes"]):
        if c["id"] in classes:
            problems.append(_dup(doc, ("classes", i, "id"), "curvature class", c["id"],
                                 _where(doc, ("classes",))))
            continue
        classes[c["id"]] = CurvatureClass(c["id"], c["name"], c["gaussian"], c["mean"],
                                          c.get("example", ""))
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    kb.curvature = CurvatureRules(float(d["zero_tolerance"]["gaussian"]),
                                  float(d["zero_tolerance"]["mean"]), classes, _where(doc))
    return problems


def _build_mating(kb, doc):
    problems = _singleton(kb, doc, "mating", "mating table")
    if problems:
        return problems
    entries = {}
    for i, e in enumerate(doc.data["entries"]):
        key = (e["manipulated"], e["environment"])
        w = _where(doc, ("entries", i))
        if key in entries:
            problems.append(doc.error(f"expected each pair once in the mating table; found "
                                      f"{key[0]}-{key[1]} again (first at {entries[key].where})",
                                      ("entries", i)))
            continue
        entries[key] = MatingEntry(e["manipulated"], e["environment"], e["contact"],
                                   tuple(e.get("relations", ())), bool(e.get("equal_curvature", False)),
                                   e.get("otherwise", "plain"), e.get("note", ""), w)
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    f = doc.data.get("fit", {})
    fit = Fit(float(f.get("radial_clearance", 0.0)), float(f.get("relative_tolerance", 0.02)),
              tuple(f.get("fits", ())))
    kb.mating = MatingTable(entries, _where(doc), fit)
    return problems


def _build_mechanical(kb, doc):
    problems = []
    if doc.data.get("standard_threads"):
        kb.standard_threads = tuple(sorted(set(kb.standard_threads) | {(float(d), float(p))
                                                                    for d, p in doc.data["standard_threads"]}))
    if doc.data.get("standard_modules"):
        kb.standard_modules = tuple(sorted(set(kb.standard_modules) | {float(m) for m in doc.data["standard_modules"]}))
    for i, p in enumerate(doc.data.get("properties", [])):
        path = ("properties", i)
        prop = MechanicalProperty(p["id"], tuple(p["surface_classes"]),
                                  {q["name"]: dict(q) for q in p["parameters"]},
                                  p.get("description", ""), _where(doc, path), p.get("measured"))
        problems += _add(kb, kb.properties, prop.id, prop, doc, path + ("id",), "mechanical property")
    for i, m in enumerate(doc.data.get("mates", [])):
        path = ("mates", i)
        mate = Mate(m["id"], tuple(m["between"]), [dict(e) for e in m["equal"]],
                    m.get("description", ""), _where(doc, path), m.get("axes"),
                    axes_where=_located(doc, path + ("axes",), "distance") if "distance" in m.get("axes", {}) else None)
        problems += _add(kb, kb.mates, mate.id, mate, doc, path + ("id",), "mate")
    return problems


def _build_skeleton(kb, doc):
    problems = _singleton(kb, doc, "skeleton", "step skeleton")
    if problems:
        return problems
    sections = []
    for i, s in enumerate(doc.data["sections"]):
        sections.append(SkeletonSection(s["id"], s.get("model"), s.get("macro"),
                                        tuple(sorted(s.get("bind", {}).items())),
                                        s.get("frame", "object"), _where(doc, ("sections", i)),
                                        bool(s.get("in_place", True)),
                                        _recovery(doc, s, ("sections", i))))
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    kb.skeleton = StepSkeleton(tuple(sections), _where(doc))
    return problems


def _build_grippers(kb, doc):
    problems = []
    for i, g in enumerate(doc.data["grippers"]):
        path = ("grippers", i)
        f = g["finger"]
        grip = Gripper(g["id"], float(f["thickness"]), float(f["width"]), float(f["length"]),
                       float(g.get("tip_depth", 0.0)), tuple(float(x) for x in g["palm"]["size"]),
                       float(g["stroke"]), float(g.get("default_opening", min(40.0, g["stroke"]))),
                       float(g["tcp_offset"]), float(g["closing_force"]), float(g["contact_force"]),
                       float(g["wrist_turn_deg"]), g.get("description", ""), _where(doc, path))
        if grip.default_opening > grip.stroke:
            problems.append(doc.error(f"gripper {grip.id!r}: expected default_opening at most the stroke "
                                      f"{grip.stroke:g}; found {grip.default_opening:g}", path + ("default_opening",)))
        problems += _add(kb, kb.grippers, grip.id, grip, doc, path + ("id",), "gripper")
    return problems


def _build_rotational(kb, doc):
    problems = _singleton(kb, doc, "rotational", "rotational-relations file")
    if problems:
        return problems
    rels, seen = [], {}
    for i, r in enumerate(doc.data["relations"]):
        if r["id"] in seen:
            problems.append(_dup(doc, ("relations", i, "id"), "rotational relation", r["id"], seen[r["id"]]))
            continue
        rel = RotationalRelation(r["id"], r.get("description", ""), r.get("example", ""), dict(r.get("when", {})),
                                 _where(doc, ("relations", i)))
        seen[rel.id] = rel.where
        rels.append(rel)
    if doc.shipped:
        kb.shipped_files.add(doc.path)
    kb.rotational = RotationalTaxonomy(tuple(rels), _where(doc))
    return problems


_BUILDERS = {
    "task_models": _build_models,
    "macros": _build_macros,
    "curvature_classes": _build_curvature,
    "mating_table": _build_mating,
    "mechanical_properties": _build_mechanical,
    "step_skeleton": _build_skeleton,
    "gripper": _build_grippers,
    "rotational_relations": _build_rotational,
}
