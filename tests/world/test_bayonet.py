"""A bayonet: a cap's pins pushed down its cup's slots and twisted along them
until they lock; the mate on the twist, the model's entry orientation, the
twist made in simulation against the slots' faces."""

import numpy as np
import pytest

import apo_kb
from apo_kb import load_kb, recognize, step_program
from apo_kb.geometry.poses import matrix_from_rpy_deg, rotation_angle_deg
from helpers import SCENES

BAYONET = SCENES / "bayonet"
KB = load_kb()


def test_the_cap_is_pushed_down_its_slots_and_twisted_home():
    step = recognize(BAYONET / "cap_waiting.yaml", BAYONET / "cap_locked.yaml")
    assert step.end.relation.name == "3d-i" and step.models == ["s-to-i-bayonet"]
    s = step.arcs[-1].slots
    # the entry: the locked orientation (yaw 30) turned back by the twist
    assert rotation_angle_deg(matrix_from_rpy_deg(s["NS"]).T @ matrix_from_rpy_deg([0, 0, 0])) == pytest.approx(0, abs=1e-6)
    ops = [(c.op, c.section) for c in step_program(step, KB) if c.section == "s-to-i-bayonet"]
    # pushed down as an insertion searched for: the skirt has 0.1 mm to spare in the bore
    assert [op for op, _ in ops] == ["rotate", "search-insert", "rotate"]
    last = [c for c in step_program(step, KB) if c.section == "s-to-i-bayonet"][-1]
    np.testing.assert_allclose(last.obj[:3, :3], matrix_from_rpy_deg([0, 0, 30]), atol=1e-9)


def test_pins_and_slots_of_other_twists_do_not_mate():
    mate = KB.mates["bayonet"]
    pin, slot = {"twist": 30.0, "width": 5.0}, {"twist": -30.0, "width": 6.0}
    assert mate.verdict({"bayonet-pin": pin}, {"bayonet-slot": slot}).why == "twist 30 vs -30"
    assert mate.verdict({"bayonet-pin": pin}, {"bayonet-slot": {**slot, "twist": 30.0}}).holds


def test_the_panda_locks_the_cap():
    """The twist is a turn of the held cap with its pins against the slots'
    faces (no guide): it ends locked, as observed."""
    (run,) = apo_kb.simulate(BAYONET / "cap.demonstration.yaml")
    assert run.success, run.failures
    assert run.relation == "3d-i" and run.models == ["s-to-i-bayonet"]
    assert run.position_error_mm < 0.5 and run.angle_error_deg < 1.0
