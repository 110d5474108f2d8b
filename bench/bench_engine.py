"""Benchmark: the engine against clipspy (CLIPS 6.4) on the same matches; one paper step end to end.

1. 10,000 observed steps (a relation transition from 3d-s and one to three contact
   pairs with random surface classes, equal curvature and bolt or nut properties
   of two pitches) are matched against the whole shipped knowledge base by
   apo_kb's engine and by CLIPS. The CLIPS rules are generated from the same
   YAML: one per mating-table entry, per mate, per tree task model. Both must
   choose the same task model (most conditions, then priority) on every step.
   clipspy's time includes its Python interface (a string assert per fact, the
   reset, reading the facts back), as a Python caller of CLIPS pays it.
2. The paper's bar example (000 Figures 6-10): the two scene files to the
   program, through load_scene, recognize and step_program.

Run: .venv/bin/pip install clipspy && .venv/bin/python bench/bench_engine.py [N]
(clipspy is used here only; apo_kb does not depend on it.)
"""

from __future__ import annotations

import sys
import time

import numpy as np

from types import MappingProxyType  # noqa: E402

from apo_kb import load_kb  # noqa: E402
from apo_kb.reasoning.engine import match_facts  # noqa: E402
from apo_kb.reasoning.facts import ContactFact, CurvatureEqual, SurfaceProperties  # noqa: E402

CLASSES = ["PL", "PL", "PL", "PC", "NC", "PE", "NE", "HY"]


def random_step(rng, relations):
    to = relations[rng.integers(0, len(relations))]
    facts = []
    for c in range(int(rng.integers(1, 4))):
        m, e = CLASSES[rng.integers(0, len(CLASSES))], CLASSES[rng.integers(0, len(CLASSES))]
        if rng.random() < 0.3:
            m, e = ("PC", "NC") if rng.random() < 0.7 else ("NC", "PC")
        facts.append(("contact", m, e, c))
        if "PL" not in (m, e) and rng.random() < 0.7:
            facts.append(("curvature-equal", c))
        if (m, e) in (("PC", "NC"), ("NC", "PC")) and rng.random() < 0.6:
            pitch = 1.25 if rng.random() < 0.7 else 1.0
            bolt_side, nut_side = ("manipulated", "environment") if m == "PC" else ("environment", "manipulated")
            facts.append(("property", "bolt", c, bolt_side, {"pitch": 1.25, "diameter": 8.0, "depth": 20.0, "hand": "right"}))
            if rng.random() < 0.8:
                facts.append(("property", "nut", c, nut_side, {"pitch": pitch, "diameter": 8.0, "depth": 25.0, "hand": "right"}))
    return ("3d-s", to), facts


def typed(facts):
    """The engine's named facts for the raw tuples CLIPS is given."""
    out, props = [], {}
    for f in facts:
        if f[0] == "contact":
            out.append(ContactFact(f[1], f[2], f[3]))
        elif f[0] == "curvature-equal":
            out.append(CurvatureEqual(f[1]))
        else:
            _, pid, c, side, params = f
            props.setdefault(c, {"manipulated": {}, "environment": {}})[side][pid] = params
    for c, sides in props.items():
        out.append(SurfaceProperties(c, MappingProxyType(sides["manipulated"]),
                                     MappingProxyType(sides["environment"])))
    return out


def ours(kb, transition, facts):
    agenda, _ = match_facts(facts, transition, kb)
    return agenda[0].model if agenda else None


# ------------------------------------------------------------------ CLIPS rules


def q(s):
    return '"' + s + '"'


def build_clips(kb):
    import clips

    env = clips.Environment()
    params = sorted({p for prop in kb.properties.values() for p in prop.parameters})
    env.build("(deftemplate transition (slot from) (slot to))")
    env.build("(deftemplate contact (slot m) (slot e) (slot c))")
    env.build("(deftemplate curvature-equal (slot c))")
    env.build("(deftemplate property (slot pid) (slot c) (slot side) "
              + " ".join(f"(slot {p})" for p in params) + ")")
    env.build("(deftemplate mating (slot c) (slot kind) (multislot rels))")
    env.build("(deftemplate mate (slot id) (slot c))")
    env.build("(deftemplate candidate (slot model) (slot spec) (slot prio))")
    k = 0
    for e in kb.mating.entries.values():
        k += 1
        env.build(f"(defrule mating-{k} (contact (m {q(e.manipulated)}) (e {q(e.environment)}) (c ?c)) => "
                  f"(assert (mating (c ?c) (kind {q(e.contact)}) (rels {' '.join(q(r) for r in e.relations)}))))")
    for mate in kb.mates.values():
        a, b = mate.between
        bind_a = " ".join(f"({eq['parameter']} ?a{i})" for i, eq in enumerate(mate.equal))
        bind_b = " ".join(f"({eq['parameter']} ?b{i})" for i, eq in enumerate(mate.equal))
        tests = []
        for i, eq in enumerate(mate.equal):
            if kb.properties[a].parameters[eq["parameter"]]["type"] == "choice":
                tests.append(f"(eq ?a{i} ?b{i})")
            else:
                tol = eq.get("relative_tolerance", 0.0)
                tests.append(f"(<= (abs (- ?a{i} ?b{i})) (* {tol} (max (abs ?a{i}) (abs ?b{i}))))")
        env.build(f"(defrule mate-{mate.id} (property (pid {q(a)}) (c ?c) (side ?s) {bind_a}) "
                  f"(property (pid {q(b)}) (c ?c) (side ?s2&~?s) {bind_b}) "
                  f"(test {tests[0] if len(tests) == 1 else '(and ' + ' '.join(tests) + ')'}) "
                  f"=> (assert (mate (id {q(mate.id)}) (c ?c))))")
    for m in kb.models.values():
        if not m.in_tree:
            continue
        pats = [f"(transition (from {q(m.from_)}) (to {q(m.to)}))"]
        for i, cond in enumerate(m.conditions):
            t = cond["test"]
            if t == "curved-surfaces":
                pats.append(f'(contact (m ?m{i}&~"PL") (e ?e{i}&~"PL"))')
            elif t == "equal-curvature":
                pats.append("(curvature-equal)")
            elif t == "mating-pair":
                pats.append(f'(mating (kind "curved") (rels $? {q(m.to)} $?))')
            elif t == "surface-pair":
                mm = "|".join(q(x) for x in cond["manipulated"])
                ee = "|".join(q(x) for x in cond["environment"])
                pats.append(f"(contact (m {mm}) (e {ee}))")
            elif t == "mechanical-mate":
                pats.append(f"(mate (id {q(cond['mate'])}))")
            else:
                raise SystemExit(f"no CLIPS form for condition {t}")
        env.build(f"(defrule model-{m.id} {' '.join(pats)} => "
                  f"(assert (candidate (model {q(m.id)}) (spec {len(m.conditions)}) (prio {m.priority}))))")
    return env


def theirs(env, transition, facts):
    env.reset()
    env.assert_string(f"(transition (from {q(transition[0])}) (to {q(transition[1])}))")
    for f in facts:
        if f[0] == "contact":
            env.assert_string(f"(contact (m {q(f[1])}) (e {q(f[2])}) (c {f[3]}))")
        elif f[0] == "curvature-equal":
            env.assert_string(f"(curvature-equal (c {f[1]}))")
        else:
            _, pid, c, side, params = f
            slots = " ".join(f"({k} {q(v) if isinstance(v, str) else v})" for k, v in params.items())
            env.assert_string(f"(property (pid {q(pid)}) (c {c}) (side {q(side)}) {slots})")
    env.run()
    cands = {(f["model"], f["spec"], f["prio"]) for f in env.facts() if f.template.name == "candidate"}
    if not cands:
        return None
    return sorted(cands, key=lambda x: (-x[1], -x[2], x[0]))[0][0]


def bar_step(kb):
    from apo_kb import load_scene, recognize, render_text, step_program
    from apo_kb.files.scene_files import example_scenes_dir

    root = example_scenes_dir() / "papers" / "000_bar"
    before = load_scene(root / "s0_parts_waiting.yaml", kb=kb)
    after = load_scene(root / "s1_bar_across_bodies.yaml", kb=kb)
    step = recognize(before, after, kb=kb)
    return render_text(step_program(step, kb), kb)


def main(n: int = 10000) -> int:
    kb = load_kb()
    relations = sorted({m.to for m in kb.models.values() if m.in_tree and m.from_ == "3d-s"})
    rng = np.random.default_rng(20261214)
    steps = [random_step(rng, relations) for _ in range(n)]
    try:
        env = build_clips(kb)
    except ImportError:
        print("clipspy is not installed: .venv/bin/pip install clipspy")
        return 1
    named = [typed(f) for _, f in steps]
    a = [ours(kb, t, f) for (t, _), f in zip(steps[:50], named)]  # warm
    t0 = time.perf_counter()
    a = [ours(kb, t, f) for (t, _), f in zip(steps, named)]
    t1 = time.perf_counter()
    b = [theirs(env, t, f) for t, f in steps]
    t2 = time.perf_counter()
    same = sum(x == y for x, y in zip(a, b))
    print(f"engine vs clipspy (CLIPS), {n} observed steps against the full knowledge base")
    print(f"{'engine':<10} {'total s':>8} {'us/step':>8}")
    print(f"{'apo_kb':<10} {t1 - t0:>8.3f} {(t1 - t0) / n * 1e6:>8.1f}")
    print(f"{'clipspy':<10} {t2 - t1:>8.3f} {(t2 - t1) / n * 1e6:>8.1f}")
    print(f"same chosen model: {same} of {n}; apo_kb is {(t2 - t1) / (t1 - t0):.2f}x clipspy's speed")
    for (t, f), x, y in [(s, x, y) for s, x, y in zip(steps, a, b) if x != y][:3]:
        print("  differs:", t, f, x, y)
    env.clear()
    bar_step(kb)
    best = min(_timed(lambda: bar_step(kb)) for _ in range(3))
    print(f"\nbar example (000 Figures 6-10), two scene files to program: {best * 1e3:.1f} ms (best of 3)")
    return 0 if same == n else 1


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


if __name__ == "__main__":
    raise SystemExit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 10000))
