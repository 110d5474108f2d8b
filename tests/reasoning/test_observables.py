"""The observables registry: every id the knowledge names has its function and type."""

import pytest

from apo_kb import RecognitionError, load_kb, recognize
from apo_kb.reasoning.observables import OBSERVABLES, SlotContext, observe
from apo_kb.reasoning.vocabulary import vocabulary
from helpers import SCENES

KB = load_kb()


def test_every_observable_has_a_type_a_description_and_a_function():
    for oid, o in OBSERVABLES.items():
        assert o.id == oid and o.type in ("scalar", "vector", "rotation") and o.description
        assert callable(o.compute)
    assert vocabulary().observables == {k: o.type for k, o in OBSERVABLES.items()}


def test_every_observable_the_knowledge_names_is_registered():
    named = {s.observe for m in KB.models.values() for s in m.slots if s.observe}
    named |= {oid for sec in KB.skeleton.sections for _, oid in sec.bind}
    assert named - set(OBSERVABLES) == set()


def test_each_observable_computes_a_value_of_its_type():
    """On the bolt step every observable can be computed; each has its declared shape."""
    bar = SCENES / "papers" / "000_bar"
    step = recognize(bar / "s1_bar_across_bodies.yaml", bar / "s2_bolt_into_body.yaml", kb=KB)
    ctx = SlotContext(step, step.arcs[-1], step.arcs[-1].position, step.arcs[-1].slots["AN"], step.grasp)
    for oid, o in OBSERVABLES.items():
        v = observe(oid, ctx)
        shape = {"scalar": (), "vector": (3,), "rotation": (3,)}[o.type]
        assert getattr(v, "shape", ()) == shape, oid


def test_an_unregistered_observable_is_a_clear_error():
    bar = SCENES / "papers" / "000_bar"
    step = recognize(bar / "s0_parts_waiting.yaml", bar / "s1_bar_across_bodies.yaml", kb=KB)
    ctx = SlotContext(step, step.arcs[0], step.arcs[0].position, None, step.grasp)
    with pytest.raises(RecognitionError, match="observable 'wind-speed' is not registered"):
        observe("wind-speed", ctx)
