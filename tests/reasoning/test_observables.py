"""The observables registry: every id the knowledge names has its function and type."""

import pytest

from apo_kb import RecognitionError, load_kb, recognize
from apo_kb.reasoning.observables import OBSERVABLES, SlotContext, observe
from apo_kb.reasoning.vocabulary import vocabulary
from helpers import SCENES, scene_on_table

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
    """On the bolt step every observable can be computed but a turn's, which the
    knob's turn in place gives, a gear's, which the gear meshed with its
    pinion gives, a snap's, which the plug snapped in gives, and a bayonet's,
    which the cap locked gives; each has its declared shape."""
    bar = SCENES / "papers" / "000_bar"
    step = recognize(bar / "s1_bar_across_bodies.yaml", bar / "s2_bolt_into_body.yaml", kb=KB)
    ctx = SlotContext(step, step.arcs[-1], step.arcs[-1].position, step.arcs[-1].slots["AN"], step.grasp)
    knob = recognize(SCENES / "revolute" / "knob_on_shaft.yaml", SCENES / "revolute" / "knob_turned.yaml", kb=KB)
    turned = SlotContext(knob, knob.arcs[0], knob.arcs[0].position, None, knob.grasp)
    gear = recognize(SCENES / "cad" / "gear_pair_waiting.yaml", SCENES / "cad" / "gear_pair_meshed.yaml", kb=KB)
    meshed = SlotContext(gear, gear.arcs[-1], gear.arcs[-1].position, gear.arcs[-1].slots["AN"], gear.grasp)
    plug = recognize(SCENES / "snap" / "plug_waiting.yaml", SCENES / "snap" / "plug_seated.yaml", kb=KB)
    snapped = SlotContext(plug, plug.arcs[-1], plug.arcs[-1].position, plug.arcs[-1].slots["AN"], plug.grasp)
    cap = recognize(SCENES / "bayonet" / "cap_waiting.yaml", SCENES / "bayonet" / "cap_locked.yaml", kb=KB)
    locked = SlotContext(cap, cap.arcs[-1], cap.arcs[-1].position, cap.arcs[-1].slots["AN"], cap.grasp)
    with pytest.raises(RecognitionError, match="turns a part in place; the step of bolt is not a turn"):
        observe("turn-axis", ctx)
    with pytest.raises(RecognitionError, match="needs a mated gear; no contact of bolt mates"):
        observe("mesh-tooth-turns", ctx)
    assert observe("mesh-tooth-turns", meshed) == pytest.approx(1 / 24)
    assert observe("mesh-engagement", meshed) == pytest.approx(10.0, abs=0.01)
    for oid, o in OBSERVABLES.items():
        v = observe(oid, turned if oid.startswith("turn-") else meshed if oid.startswith("mesh-")
                    else snapped if oid.startswith("snap-") else locked if oid.startswith("bayonet-") else ctx)
        shape = {"scalar": (), "vector": (3,), "rotation": (3,)}[o.type]
        assert getattr(v, "shape", ()) == shape, oid


def test_an_unregistered_observable_is_a_clear_error():
    bar = SCENES / "papers" / "000_bar"
    step = recognize(bar / "s0_parts_waiting.yaml", bar / "s1_bar_across_bodies.yaml", kb=KB)
    ctx = SlotContext(step, step.arcs[0], step.arcs[0].position, None, step.grasp)
    with pytest.raises(RecognitionError, match="observable 'wind-speed' is not registered"):
        observe("wind-speed", ctx)


def _pin_scene(path, pin_z, length, depth):
    """A round pin (radius 4) standing in a blind bore of radius 4, ``depth``
    deep, in a block whose top is at z = 40."""
    path.write_text(scene_on_table("pin", f"""  - id: block
    fixed: true
    shape:
      difference:
        - {{box: {{size: [60, 60, 40]}}}}
        - {{cylinder: {{radius: 4, height: {depth}, segments: 64}}, pose: {{position: [0, 0, {20 - depth / 2}]}}}}
    pose: {{position: [0, 0, 20]}}
  - id: pin
    shape: {{cylinder: {{radius: 4, height: {length}, segments: 64}}}}
    pose: {{position: [0, 0, {pin_z}]}}
    grasps: [{{name: top, position: [0, 0, {length / 2 - 5}], approach: [0, 0, 1], opening: 20}}]
"""))
    return path


@pytest.mark.parametrize("length", [50.0, 70.0, 100.0])
def test_the_approach_distance_is_the_travel_into_the_bore(tmp_path, length):
    """A pin at the bottom of a bore 36 deep travels 36 into it, however long the
    pin: the approach starts where its end clears the bore, plus the clearance."""
    after = _pin_scene(tmp_path / "after.yaml", 40 - 36 + length / 2, length, 36)
    before = after.read_text().replace(f"position: [0, 0, {40 - 36 + length / 2}]", f"position: [-120, 0, {length / 2}]")
    (tmp_path / "before.yaml").write_text(before)
    step = recognize(tmp_path / "before.yaml", after, kb=KB)
    ad = [a.slots["AD"] for a in step.arcs if "AD" in a.slots]
    assert ad and ad[0] == pytest.approx(36.0 + step.settings.grasp_clearance, abs=0.05)
