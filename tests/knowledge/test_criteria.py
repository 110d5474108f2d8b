"""The procedure tree derived from 001's disassembly criteria: equal to the shipped
tree, each arc for the criterion the paper names, and told apart from a user's tree."""

import itertools
import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import classify, load_kb
from apo_kb.knowledge.criteria import AXIS_NORMALS, _relation, derived_arcs, tree_differences
from normal_sets import random_rotation

ARCS = {(a.from_, a.to): a for a in derived_arcs()}
AXIS_SETS = [s for k in range(1, 7) for s in itertools.combinations(AXIS_NORMALS, k)]


def vectors(normals):
    out = np.zeros((len(normals), 3))
    for i, (axis, side) in enumerate(normals):
        out[i, axis] = side
    return out


def test_the_shipped_tree_equals_the_derived_one():
    assert tree_differences(load_kb().models.values()) == []


@pytest.mark.parametrize("into, froms, criterion", [
    ("3d-a", {"3d-s"}, 1), ("3d-b", {"3d-s", "3d-a"}, 2), ("3d-c", {"3d-a"}, 1), ("3d-d", {"3d-b"}, 1),
    ("3d-e", {"3d-s", "3d-a", "3d-b", "3d-c", "3d-d"}, 2), ("3d-f", {"3d-c"}, 1), ("3d-g", {"3d-d"}, 1),
    ("3d-h", {"3d-e"}, 1), ("3d-i", set(), None)])
def test_each_relation_is_reached_as_001_says(into, froms, criterion):
    # 3d-c: a detach breaking both faces reaches 3d-s, but one face is fewer (criterion 3);
    # 3d-g: breaking the floor and the stop reaches 3d-b, breaking one reaches 3d-d
    got = {f for f, t in ARCS if t == into}
    assert got == froms
    assert {ARCS[(f, into)].criterion for f in froms} <= {criterion}


def test_a_lateral_arc_says_the_shapes_decide():
    why = ARCS[("3d-c", "3d-e")].why
    assert why.startswith("disassembling 3d-e (contacts +x -x +y -y), no direct detach exists; sliding along ±z")
    assert why.endswith("criterion 2, the faces' shapes decide")


@settings(max_examples=60)
@given(index=st.integers(0, len(AXIS_SETS) - 1), seed=st.integers(0, 2**16))
def test_the_integer_cone_agrees_with_the_classifier_in_any_frame(index, seed):
    normals = AXIS_SETS[index]
    r = random_rotation(np.random.default_rng(seed))
    v = vectors(normals) @ r.T
    assert classify(v).name == _relation(normals)
    assert classify(np.vstack([v, v[:1]])).name == _relation(normals)  # a repeated face changes nothing


@settings(max_examples=20)
@given(order=st.permutations(AXIS_NORMALS))
def test_the_derived_tree_does_not_depend_on_the_order_of_the_faces(order):
    assert {(a.from_, a.to, a.criterion) for a in derived_arcs(tuple(order))} == \
        {(a.from_, a.to, a.criterion) for a in derived_arcs()}


USER_MODEL = """\
kind: task_models
models:
  - id: s-to-c-slide
    from: 3d-s
    to: 3d-c
    family: planar
    macro: move-to-contact
    priority: 5
    description: put a block straight into a floor-wall corner
    slots:
      - {symbol: NP, name: object-position, type: vector, observe: object-position, meaning: final position}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation, meaning: turn}
      - {symbol: AN, name: approach-direction, type: vector, observe: new-contact-direction, meaning: approach}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance, meaning: distance}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN, meaning: start}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position, meaning: grasp}
"""


def cli(*args):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *args], capture_output=True, text=True)


def test_cli_derive_says_equal_for_the_shipped_knowledge():
    out = cli("transitions", "--derive", "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["equal"] is True and d["differences"] == []
    assert len(d["arcs"]) == 13


def test_a_user_arc_the_criteria_do_not_give_is_a_warning_not_an_error(tmp_path):
    (tmp_path / "corner.yaml").write_text(USER_MODEL)
    out = cli("validate", str(tmp_path))
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.splitlines()[0] == (
        f"{tmp_path / 'corner.yaml'}:3:5: warning: planar task model 's-to-c-slide' goes from 3d-s to 3d-c, "
        "which 001's disassembly criteria do not give: they reach 3d-c only from 3d-a (disassembling 3d-c "
        "(contacts +x +y), a direct detach along +x breaks the fewest contacts (+x) and leaves 3d-a: "
        "criteria 1 and 3)")
    assert out.stdout.splitlines()[-1].endswith("no problems, 1 warning(s)")
    d = json.loads(cli("--kb", str(tmp_path), "transitions", "--derive", "--json").stdout)
    assert d["equal"] is False
    assert [(x["kind"], x["from"], x["to"], x["model"]) for x in d["differences"]] == [
        ("extra", "3d-s", "3d-c", "s-to-c-slide")]
    assert json.loads(cli("validate", "--json", str(tmp_path)).stdout)["warnings"][0]["check"] == "derived-tree"


def test_derive_refuses_path_options():
    out = cli("transitions", "--derive", "--from", "s")
    assert out.returncode == 2
    assert out.stderr.strip() == ("apo-kb: --derive takes no --from, --to, --family or --format dot/svg; it "
                                  "prints the derived tree as text or --json")
