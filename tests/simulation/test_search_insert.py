"""A part the observation put a little off its hole is searched into it, and a
command that fails runs the recovery its macro names (issue 30, item 3)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from apo_kb import load_cell, load_demonstration, load_kb, recognize, step_program
from apo_kb.reasoning.recognition import recognize_step
from apo_kb.robot.renderers import pose_json, program_json, render_text
from apo_kb.simulation.loop import simulate_steps
from apo_kb.simulation.presses import spiral

ROOT = Path(__file__).resolve().parents[2]
CASTLE = ROOT / "scenes/papers/001_castle/demonstration.yaml"


@pytest.fixture(scope="module")
def castle():
    kb = load_kb()
    return kb, load_cell(), load_demonstration(CASTLE, kb)


def _observed_off(castle, dx, dy):
    """The castle's third step (the stick into the block's hole) recognised from
    an after-state with the stick (dx, dy) mm off, without the clean-up: the
    program aims beside the hole. Its program as the contract's JSON."""
    kb, _, states = castle
    before, after = states[2], states[3]
    seen = after.objects["stick"].object2world.copy()
    seen[:2, 3] += (dx, dy)
    step = recognize(before, after.with_poses({"stick": seen}), kb=kb, clean_up=False)
    assert step.models == ["s-to-e"]
    doc = json.loads(json.dumps(program_json([step], [step_program(step, kb)], kb.gripper(), after.unit)))
    doc["steps"][0]["object_after"] = pose_json(after.objects["stick"].object2world)
    return step, doc


def _executed(castle, step, doc):
    """The program run by the Panda from the true state before, against the true after."""
    kb, cell, states = castle

    def again(b, a, m, grasp):
        return recognize_step(b, a, kb, lambda *_: grasp, m)

    (run,) = simulate_steps([states[2], states[3]], [step], doc, kb, cell, kb.gripper(), again)
    return run


def test_the_insertion_searches_and_names_its_recovery():
    """The program of an insertion: a search-insert with its reach, and what to
    do when the search finds no hole (back to the approach position, once)."""
    kb = load_kb()
    states = load_demonstration(CASTLE, kb)
    step = recognize(states[2], states[3], kb=kb)
    doc = program_json([step], [step_program(step, kb)], kb.gripper(), "mm")
    (search,) = [c for c in doc["steps"][0]["commands"] if c["command"] == "search-insert"]
    assert search["search_radius"] == 3.0 and search["search_pitch"] == 0.5
    assert search["on_failure"]["attempts"] == 1
    (back,) = search["on_failure"]["commands"]
    commands = doc["steps"][0]["commands"]
    before = commands[commands.index(search) - 1]     # at the approach position
    assert back["command"] == "move" and back["tcp"] == before["tcp"]
    text = render_text(step_program(step, kb), kb)
    assert re.search(r"\nSEARCHS \(1, \(50\.000, 0\.000, 80\.000\), .*, 3\.000, 0\.500, 10\.000\)\n"
                     r"-- if it fails, up to 1 time\(s\): these lines, then it again\n"
                     r"   MOVES \(1, \(50\.000, 0\.000, 130\.000\)", text), text


@pytest.mark.pybullet
@pytest.mark.parametrize("dx, dy", [(1.0, 0.0), (0.0, -1.5), (-0.7, 0.7)])
def test_a_stick_observed_off_its_hole_is_searched_into_it(castle, dx, dy):
    """Aimed up to 1.5 mm beside the hole (its rim stops the stick 30 mm up),
    the stick goes in on the search's spiral and ends within 0.5 mm of where
    the person put it; pressed straight down, it was knocked over (29-32 mm
    off, 29-57 degrees)."""
    step, doc = _observed_off(castle, dx, dy)
    run = _executed(castle, step, doc)
    assert run.failures == [] and run.success, run.failures
    assert run.position_error_mm < 0.5 and run.angle_error_deg < 0.5
    assert run.relation == "3d-e"


@pytest.mark.pybullet
def test_a_hole_beyond_the_search_fails_after_its_recovery(castle):
    """Searched only 0.2 mm across for a hole 1 mm off: the search fails, the
    recovery takes the stick back to the approach position, the search fails
    again, and the step says so, naming the command."""
    step, doc = _observed_off(castle, 1.0, 0.0)
    for c in doc["steps"][0]["commands"]:
        if c["command"] == "search-insert":
            c["search_radius"] = 0.2
    run = _executed(castle, step, doc)
    assert not run.success
    assert any(re.search(r"command \d+ \(search-insert in s-to-e\): no hole within 0\.2 across the press: every "
                         r"point of the spiral stopped on the rim \(2 tries, its recovery between\)", f)
               for f in run.failures), run.failures


@settings(max_examples=30, derandomize=True)
@given(radius=st.floats(0.5, 5.0), pitch=st.floats(0.1, 1.0))
def test_the_spiral_covers_its_disc_a_pitch_apart(radius, pitch):
    """Every point of the disc it searches lies within a pitch of one of the
    spiral's points, none of which lies outside it, each about half a pitch
    from the one before: a hole of the peg's clearance is not stepped over."""
    points = spiral(radius, pitch, 0.5 * pitch)
    assert len(points) and np.all(np.linalg.norm(points, axis=1) <= radius + 1e-9)
    assert np.all(np.linalg.norm(np.diff(points, axis=0), axis=1) <= 1.05 * 0.5 * pitch)
    grid = np.mgrid[-radius:radius:25j, -radius:radius:25j].reshape(2, -1).T
    disc = grid[np.linalg.norm(grid, axis=1) <= radius - pitch]
    d, _ = cKDTree(np.vstack([[0.0, 0.0], points])).query(disc)
    assert np.all(d <= pitch), float(d.max())


@pytest.mark.pybullet
def test_a_grasp_that_closes_on_nothing_is_made_again_by_the_skeletons_recovery(castle):
    """The step skeleton's grasp section says what to do when the fingers close
    on nothing: open, back off, approach again. Its approach sent 40 mm too
    high, the first grasp closes above the stick; the recovery's own approach
    (made from the program's poses) takes the hand down to it, the grasp is
    made again, and the step ends as observed."""
    kb, _, states = castle
    step = recognize(states[2], states[3], kb=kb)
    doc = json.loads(json.dumps(program_json([step], [step_program(step, kb)], kb.gripper(), "mm")))
    commands = doc["steps"][0]["commands"]
    grasp = next(c for c in commands if c["command"] == "grasp")
    assert [r["command"] for r in grasp["on_failure"]["commands"]] == ["release", "move", "approach"]
    approach = commands[commands.index(grasp) - 1]
    approach["tcp"]["position"][2] += 40.0
    run = _executed(castle, step, doc)
    assert run.failures == [] and run.success, run.failures
    assert run.position_error_mm < 1.0 and run.angle_error_deg < 1.0
