"""Steps done in place: a knob turned on its shaft, a nut turned down its stud.
The rotational relation of the start state finds them, a revolute model programs
them without detaching or carrying the part, and the Panda does them."""

import numpy as np
import pytest

import apo_kb
from apo_kb import load_scene, recognize, step_program
from normal_sets import random_rotation

from helpers import edit

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
REV = ROOT / "scenes" / "revolute"
KNOB, TURNED = REV / "knob_on_shaft.yaml", REV / "knob_turned.yaml"


def screwed(commands):
    turns = [c for c in commands if c.op == "screw"]
    return sum(c.args["angle_deg"] for c in turns), turns


def turn_slots(step, model, axis):
    """The step's slots, after checking its model and its turn axis."""
    assert step.models == [model] and step.decision.rule == "in-place"
    np.testing.assert_allclose(step.arcs[0].slots["TA"], axis, atol=1e-9)
    return step.arcs[0].slots


def program_ends_as_observed(step):
    commands = step_program(step)
    np.testing.assert_allclose(commands[-1].obj, step.after.objects[step.manipulated].object2world, atol=1e-6)
    return commands


def test_a_knob_turned_on_its_shaft():
    step = recognize(KNOB, TURNED)
    assert step.turn.relation == "free-about-axis" and step.turn.angle_deg == pytest.approx(90.0)
    s = turn_slots(step, "turn-in-blind-hole", [0, 0, 1])
    assert (s["TN"], s["PI"], s["HD"]) == (pytest.approx(0.25), pytest.approx(0.0, abs=1e-9), 1.0)
    commands = program_ends_as_observed(step)
    assert {c.section for c in commands} == {"grasp", "turn-in-blind-hole", "ungrasp"}  # not lifted nor carried
    total, turns = screwed(commands)
    assert total == pytest.approx(90.0) and all(c.args["pitch"] == 0.0 for c in turns)


def test_the_other_way_turns_about_the_other_sense(tmp_path):
    back = tmp_path / "knob_back.yaml"
    back.write_text(TURNED.read_text())
    edit(back, "rpy: [0, 0, 90]", "rpy: [0, 0, -60]")
    step = recognize(KNOB, back)
    np.testing.assert_allclose(step.arcs[0].slots["TA"], [0, 0, -1], atol=1e-9)
    assert step.turn.angle_deg == pytest.approx(60.0)


def test_a_nut_turned_down_its_stud_is_a_screw():
    step = recognize(REV / "nut_up_the_stud.yaml", REV / "nut_turned_down.yaml")
    assert step.turn.relation == "screw-about-axis"
    s = turn_slots(step, "turn-in-through-hole", [0, 0, -1])
    assert (s["PI"], s["HD"]) == (pytest.approx(1.25), 1.0)
    program_ends_as_observed(step)


def test_a_knob_turned_and_lifted_is_not_a_turn_in_place(tmp_path):
    lifted = tmp_path / "knob_lifted.yaml"
    lifted.write_text(TURNED.read_text())
    edit(lifted, "pose: {position: [0, 0, 45], rpy: [0, 0, 90]}", "pose: {position: [0, 0, 50], rpy: [0, 0, 90]}")
    step = recognize(KNOB, lifted)
    assert step.turn is None and step.decision.rule != "in-place"


@pytest.mark.parametrize("seed", [3, 4])
def test_a_turned_cell_turns_the_axis(seed):
    kb = apo_kb.load_kb()
    t = np.eye(4)
    t[:3, :3] = random_rotation(np.random.default_rng(seed))
    t[:3, 3] = [30.0, -20.0, 100.0]

    def moved(path):
        w = load_scene(path, kb=kb)
        return w.with_poses({k: t @ o.object2world for k, o in w.objects.items()}, manipulated=w.manipulated,
                            path=w.path)

    step = recognize(moved(KNOB), moved(TURNED), kb=kb)
    assert step.turn is not None and step.turn.angle_deg == pytest.approx(90.0, abs=1e-6)
    np.testing.assert_allclose(step.arcs[0].slots["TA"], t[:3, :3] @ [0, 0, 1], atol=1e-6)


def test_the_panda_turns_the_knob():
    (result,) = apo_kb.simulate(apo_kb.load_demonstration(REV / "knob.demonstration.yaml"))
    assert result.success, result.failures
    assert result.models == ["turn-in-blind-hole"]
    assert result.position_error_mm <= 1.0 and result.angle_error_deg <= 1.0


def test_the_panda_closes_the_lid():
    (result,) = apo_kb.simulate(apo_kb.load_demonstration(REV / "lid.demonstration.yaml"))
    assert result.success, result.failures
    assert result.models == ["turn-in-through-hole"]
    assert result.position_error_mm <= 1.0 and result.angle_error_deg <= 1.0


def test_a_stop_the_part_leans_on_does_not_hide_its_hinge():
    """Of the open lid's contacts the closed one keeps its hinge, and leaves the
    stop it leaned on: the hinge alone gives the turn's axis."""
    from apo_kb.reasoning.in_place import _kept

    start, end = apo_kb.contacts(REV / "lid_open.yaml"), apo_kb.contacts(REV / "lid_closed.yaml")
    kept = [c.environment_surface.name for c in start.contacts if _kept(c, end)]
    assert kept == ["pin"]


def test_a_lid_closed_on_its_hinge_swings_about_the_pin():
    # the hinge misses the lid's origin, and lies across the hand's own axis:
    # one swing of the arm, no wrist cycles; the open lid leans on a stop, which
    # bounds the turn one way: the hinge it keeps gives the axis
    step = recognize(REV / "lid_open.yaml", REV / "lid_closed.yaml")
    s = turn_slots(step, "turn-in-through-hole", [0, 1, 0])
    np.testing.assert_allclose(s["TP"], [-49, 0, 43], atol=1e-6)
    assert s["TN"] == pytest.approx(100 / 360)
    commands = program_ends_as_observed(step)
    total, turns = screwed(commands)
    assert len(turns) == 1 and total == pytest.approx(100.0)
    np.testing.assert_allclose(turns[0].args["axis_point"], [-49, 0, 43], atol=1e-6)
    assert not [c for c in commands if c.op == "rotate"]  # no regrasp
