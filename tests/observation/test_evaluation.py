"""Comparing programs within 1 mm and 1 degree."""

import copy
import json
import subprocess
import sys

import pytest

from apo_kb.geometry.poses import matrix_about_axis, quaternion_from_matrix
from apo_kb.observation.evaluation import Evaluation, same_program
from apo_kb.robot.waypoints import pose_from_json
from helpers import SCENES


@pytest.fixture(scope="module")
def program():
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "run", str(SCENES / "papers/001_castle/demonstration.yaml"),
                          "--json"], capture_output=True, text=True)
    return json.loads(out.stdout)["program"][0]


def _turned(command, deg):
    c = copy.deepcopy(command)
    c["command"] = "rotate"
    for key in ("tcp", "object"):
        t = pose_from_json(c[key])
        r = matrix_about_axis((0, 0, 1), deg) @ t[:3, :3]
        c[key]["quaternion_wxyz"] = [float(x) for x in quaternion_from_matrix(r)]
    return c


def test_a_turn_within_a_degree_is_no_turn(program):
    k = next(i for i, c in enumerate(program) if c["command"] == "move" and i > 2)
    small = program[:k + 1] + [_turned(program[k], 0.6)] + program[k + 1:]
    big = program[:k + 1] + [_turned(program[k], 5.0)] + program[k + 1:]
    assert same_program(program, program) == (True, True)
    assert same_program(small, program) == (True, True)
    assert same_program(big, program) == (False, False)
    moved = copy.deepcopy(program)
    moved[k]["tcp"]["position"][0] += 2.0
    assert same_program(moved, program) == (False, False)


@pytest.mark.parametrize("change, silent", [
    ({}, False),                                   # all equal, nothing reported
    ({"pose_mm": 1.2}, True),                      # a pose off by more than 1 mm, exit 0
    ({"pose_deg": 1.5}, True),
    ({"found": 2}, True),                          # a step missed, exit 0
    ({"program": 2}, True),
    ({"program": 2, "reported": 1}, False),        # the observer said so: exit 4
    ({"pose_mm": 5.0, "reported": 3}, False),
])
def test_a_silent_failure_is_a_wrong_world_with_nothing_reported(change, silent):
    ev = Evaluation(**{**dict(steps=3, found=3, identified=3, same_models=3, program=3, program_positions=3,
                              pose_mm=0.1, pose_deg=0.2), **change})
    assert ev.silent_failure is silent
