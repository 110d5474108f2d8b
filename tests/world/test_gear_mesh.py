"""Two gears in mesh: the gear-mesh mate on module and centre distance, the model, the program."""

import numpy as np
import pytest

from apo_kb import contacts, load_kb, recognize, render_text, step_program
from apo_kb.knowledge.formulas import parse_formula
from apo_kb.knowledge.mates import Mate, axis_symbols
from helpers import SCENES

CAD = SCENES / "cad"
KB = load_kb()


def _gear_contacts(scene):
    report = contacts(scene)
    return report, [c for c in report.contacts if "gear" in c.properties["manipulated"]]


@pytest.mark.parametrize("variant", ["", "_step"])
def test_the_meshed_gear_mates_its_pinion_on_one_contact(variant):
    report, found = _gear_contacts(CAD / f"gear_pair_meshed{variant}.yaml")
    assert report.relation.name == "3d-h"
    (c,) = found
    assert c.environment == "pinion"
    assert c.properties["manipulated"]["gear"] == {"module": 2.0, "teeth": 24, "pressure_angle": 20.0}
    assert c.properties["environment"]["gear"]["teeth"] == 16
    assert [(m.mate, m.holds) for m in c.mates] == [("gear-mesh", True)]
    # the pitch cylinders touch on the line between the axes
    assert np.allclose(c.normals.mean(axis=0) / np.linalg.norm(c.normals.mean(axis=0)), [-1, 0, 0], atol=1e-2)


@pytest.mark.parametrize("variant", ["", "_step"])
def test_the_gear_is_slid_into_mesh_and_turned_to_mesh(variant):
    step = recognize(CAD / f"gear_pair_waiting{variant}.yaml", CAD / f"gear_pair_meshed{variant}.yaml")
    assert step.models == ["s-to-h-gear-mesh"]
    slots = step.arcs[-1].slots
    assert slots["TS"] == pytest.approx(1 / 24)
    assert slots["ME"] == pytest.approx(10.0, abs=0.01)             # the two 10 mm rims overlap whole
    assert np.allclose(slots["TP"][:2], [-20.05, 0.0], atol=1e-3)     # on the gear's axis
    cmds = step_program(step, KB)
    (mesh,) = [c for c in cmds if c.op == "mesh"]
    assert mesh.args["turns"] == pytest.approx(1 / 24)
    assert np.allclose(mesh.args["direction"], [0, 0, -1])
    assert np.allclose(mesh.tcp[:3, 3], [-20.05, 0, 15])              # the grasp 5 mm up the seated gear
    assert "MESHS (1, (-20.050, 0.000, 15.000)" in render_text(cmds, KB)


def _mate():
    mate = KB.mates["gear-mesh"]
    return mate, {"module": 2.0, "teeth": 24, "pressure_angle": 20.0}, {"module": 2.0, "teeth": 16,
                                                                        "pressure_angle": 20.0}


def _axis(x, tilt=0.0):
    a = np.array([np.sin(np.radians(tilt)), 0.0, np.cos(np.radians(tilt))])
    return {"axis": a, "point": np.array([x, 0.0, 5.0])}


def test_the_mate_holds_at_the_centre_distance_and_says_why_not_elsewhere():
    mate, a, b = _mate()
    ok = mate.verdict({"gear": a}, {"gear": b}, (_axis(0.0), _axis(40.1)))
    assert ok.holds, ok.why
    far = mate.verdict({"gear": a}, {"gear": b}, (_axis(0.0), _axis(41.05)))
    assert not far.holds
    assert far.why == "axes 41.05 apart, expected a_module * (a_teeth + b_teeth) / 2 = 40 within 0.5%"
    tilted = mate.verdict({"gear": a}, {"gear": b}, (_axis(0.0), _axis(40.0, tilt=2.0)))
    assert tilted.why == "axes 2 deg apart, not parallel within 0.5"
    other = mate.verdict({"gear": a}, {"gear": {**b, "module": 2.5}}, (_axis(0.0), _axis(45.0)))
    assert other.why == "module 2 vs 2.5"
    assert mate.verdict({"gear": a}, {}, (_axis(0.0), {})).why == (
        "the manipulated surface is a gear but the environment surface has no gear property")


def test_a_distance_formula_reads_both_properties_by_side():
    """``a_`` is the surface carrying the rule's first property, whichever is moved."""
    props = load_kb().properties
    symbols = axis_symbols(props["bolt"], props["nut"])
    assert {"a_pitch", "a_diameter", "b_depth"} <= set(symbols) and "a_hand" not in symbols
    rule = Mate("bolt-in-nut", ("bolt", "nut"), [], axes={"parallel_deg": 1.0, "distance": "a_diameter - b_diameter",
                                                          "relative_tolerance": 0.0})
    rule.distance = parse_formula(rule.axes["distance"], symbols)
    bolt, nut = {"diameter": 8.0, "pitch": 1.25}, {"diameter": 6.0, "pitch": 1.25}
    # the nut moved: the bolt (first of between) is still a_
    assert rule.verdict({"nut": nut}, {"bolt": bolt}, (_axis(2.0), _axis(0.0))).holds
    assert not rule.verdict({"nut": nut}, {"bolt": bolt}, (_axis(0.0), _axis(0.0))).holds


def test_a_gear_in_mesh_with_a_fixed_pinion_cannot_turn():
    """On its shaft alone the gear turns freely; its teeth in a fixed pinion's gaps,
    the two flanks that touch on the line of action hold it both ways."""
    from apo_kb.world.contact_points import rotational_freedom

    _, alone = rotational_freedom(contacts(CAD / "gear_on_shaft.yaml"), KB)
    freedom, meshed = rotational_freedom(contacts(CAD / "gear_pair_meshed.yaml"), KB)
    assert (alone.id, meshed.id) == ("free-about-axis", "fixed")
    assert freedom.cone_dim == 1          # it can only be lifted off


def test_a_gear_train_is_built_in_two_steps():
    """The pinion slid onto its shaft (a plain fit, no mesh yet), then the gear
    into mesh with it: the pinion, moved before, is the environment's gear."""
    from apo_kb import recognize_sequence

    first, second = recognize_sequence(CAD / "gear_train.demonstration.yaml")
    assert (first.manipulated, first.models) == ("pinion", ["s-to-e", "e-to-h"])
    assert (second.manipulated, second.models) == ("gear", ["s-to-h-gear-mesh"])
