"""End to end: the motion decides between the poses a symmetric part fits
equally well, so that an observed program turns the part as the person did,
and only then (low-resolution recordings with one or two cameras)."""

import json
import re
import shutil
import subprocess
import sys

import pytest

from apo_kb import load_demonstration, load_kb, observe
from apo_kb.observation.evaluation import evaluate
from helpers import SCENES

CASTLE = SCENES / "papers/001_castle"
BAR = SCENES / "papers/000_bar/demonstration.yaml"


def _record(demonstration, rec, *options):
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "record", str(demonstration), "--out", str(rec),
                          "--size", "320x240", *options], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    truth = json.loads((rec / "truth" / "truth.json").read_text())
    shutil.rmtree(rec / "truth")     # the observer must not read it
    return truth


def _turned_castle(folder):
    """001's castle put on the table turned a quarter about its axis, then the
    block against it: the castle looks the same turned, only the frames show it."""
    shutil.copytree(CASTLE, folder)
    s2 = folder / "s2_block_against_castle.yaml"
    text = s2.read_text()
    castle_at = "  pose:\n    position: [0, 0, 15]\n  grasps:"
    assert text.count(castle_at) == 1
    s2.write_text(text.replace(castle_at, "  pose:\n    position: [0, 0, 15]\n    rpy: [0, 0, 90]\n  grasps:"))
    demo = folder / "turned.demonstration.yaml"
    demo.write_text("kind: demonstration\nstates:\n- {scene: s0_parts_waiting.yaml}\n"
                    "- change:\n    move:\n    - {id: castle, pose: {position: [0, 0, 15], rpy: [0, 0, 90]}}\n"
                    "- {scene: s2_block_against_castle.yaml, manipulated: block}\n")
    return demo


@pytest.mark.slow
@pytest.mark.pybullet
@pytest.mark.parametrize("case, options", [
    ("turned castle", ("--cameras", "1", "--noise", "2", "--seed", "8")),
    ("turned castle", ("--cameras", "3", "--noise", "1", "--seed", "2")),
    ("bar", ("--cameras", "2", "--noise", "1", "--seed", "21")),
    ("bar", ("--cameras", "3", "--noise", "1", "--seed", "3")),
])
def test_the_observed_program_turns_the_part_as_the_person_did(tmp_path, case, options):
    demo = _turned_castle(tmp_path / "castle") if case == "turned castle" else BAR
    truth = _record(demo, tmp_path / "rec", *options)
    kb = load_kb()
    worlds, steps = observe(tmp_path / "rec", kb=kb)
    ev = evaluate(truth, worlds, steps, load_demonstration(demo, kb=kb), kb, kb.gripper())
    assert (ev.found, ev.same_models, ev.program) == (ev.steps,) * 3, [s.chosen_by for s in steps]
    # each symmetric part that was carried was followed (the bolt's poses
    # differ about its axis of revolution only: nothing to tell); the long bar,
    # lifted 30 mm in one frame with the hand over its middle, is lost now and
    # then at 320x240, and then says so
    by = {s.manipulated: s.chosen_by for s in steps}
    followed = ["castle", "block"] if case == "turned castle" else ["head"]
    assert all(by[m] == "motion" for m in followed), by
    assert "bar" not in by or by["bar"] == "motion" or re.fullmatch(r"least turn \(.+\)", by["bar"]), by


@pytest.mark.slow
@pytest.mark.pybullet
def test_where_the_frames_cannot_tell_the_step_says_so(tmp_path):
    """The bar, 320x240 from two cameras at 2 mm of depth noise: lost as it is
    lifted, its quarter turn's direction is the least turn's guess, and the
    step says that the motion could not tell and why."""
    truth = _record(BAR, tmp_path / "rec", "--cameras", "2", "--noise", "2", "--seed", "4")
    worlds, steps = observe(tmp_path / "rec")
    assert [s.manipulated for s in steps] == [t["manipulated"] for t in truth["steps"]]
    assert re.fullmatch(r"least turn \((the part was found in \d+ of \d+ frames|the part was followed only to \d+ mm "
                        r"of where it ended)\)", steps[0].chosen_by), steps[0].chosen_by
    # a quarter turn either way is as little: the step is marked (run REC stops there)
    assert re.search(r"which way the part turned is a guess: it turned 90 degrees about \(0.00, 0.00, (-)?1.00\) "
                    r"or 90 degrees about \(0.00, 0.00, (-)?1.00\)", steps[0].problem), steps[0].problem
