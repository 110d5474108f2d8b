"""World states: the manipulated object between two states."""

import json
import math
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from apo_kb import (InputError, KnowledgeError, RecognitionError, build_shape, contacts, load_kb, load_scene,
                    manipulated_between)
from apo_kb.geometry.poses import matrix_from_rpy_deg
from helpers import HEAD, SCENES, write


def test_manipulated_must_be_named_when_ambiguous(tmp_path):
    path = write(tmp_path, "kind: scene\nobjects:\n"
                 "  - {id: a, shape: {box: {size: [10, 10, 10]}}}\n"
                 "  - {id: b, shape: {box: {size: [10, 10, 10]}}, pose: {position: [50, 0, 0]}}\n")
    with pytest.raises(InputError, match="expected the manipulated object to be named .* candidates: a, b"):
        contacts(load_scene(path))


def test_manipulated_between_two_states(tmp_path):
    before = load_scene(SCENES / "relations" / "3d-s_free.yaml")
    after = load_scene(SCENES / "relations" / "3d-a_block_on_table.yaml")
    assert manipulated_between(before, after) == "block"
    with pytest.raises(RecognitionError, match="no movable object moved"):
        manipulated_between(after, load_scene(SCENES / "relations" / "3d-a_block_on_table.yaml"))
    two = write(tmp_path, "kind: scene\nobjects:\n"
                "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 20]}}\n"
                "  - {id: other, shape: {box: {size: [10, 10, 10]}}, pose: {position: [90, 0, 5]}}\n"
                "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n")
    two_before = write(tmp_path, "kind: scene\nobjects:\n"
                       "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 100]}}\n"
                       "  - {id: other, shape: {box: {size: [10, 10, 10]}}, pose: {position: [-90, 0, 5]}}\n"
                       "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n",
                       name="before.yaml")
    with pytest.raises(RecognitionError, match=r"found several that moved: block \(moved 80 mm.*; other \(moved 180 mm"):
        manipulated_between(load_scene(two_before), load_scene(two))
