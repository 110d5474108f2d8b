"""The façade checks its arguments: the project's own errors, never a bare
TypeError, AttributeError, KeyError, ValueError or OverflowError."""

import numpy as np
import pytest

import apo_kb
from apo_kb import InputError
from apo_kb.knowledge.formulas import parse_formula
from helpers import SCENES


@pytest.mark.parametrize("call, match", [
    (lambda: apo_kb.load_scene(None), "expected a scene file path; found NoneType"),
    (lambda: apo_kb.load_demonstration(3), "expected a demonstration file or folder path; found int"),
    (lambda: apo_kb.recognize(None, None), "expected before as a World or a scene file path; found NoneType"),
    (lambda: apo_kb.contacts(42), "expected world as a World or a scene file path; found int"),
    (lambda: apo_kb.contacts(SCENES / "relations/3d-a_block_on_table.yaml", manipulated=3),
     "expected manipulated as an object id; found int"),
    (lambda: apo_kb.load_kb(7), "expected paths as a path or a list of paths; found int"),
    (lambda: apo_kb.load_kb([None]), "found an item of type NoneType"),
    (lambda: apo_kb.load_kb("/no/such/knowledge"), "found no such path"),
    (lambda: apo_kb.step_program("a step"), "expected a recognised Step"),
    (lambda: apo_kb.classify([[10**400, 0, 0]]), "contact normals must be numbers"),
    (lambda: apo_kb.classify("abc"), "contact normals must be numbers"),
    (lambda: apo_kb.build_shape([1, 2]), "expected a shape specification"),
    (lambda: apo_kb.recognize_sequence(5), "expected a demonstration path or a list of worlds"),
    (lambda: apo_kb.curvature_class("x", 0), "curvatures must be numbers"),
    (lambda: apo_kb.load_scene(SCENES / "relations/3d-a_block_on_table.yaml", kb="mine"), "expected kb as a KnowledgeBase"),
    (lambda: apo_kb.observe(None), r"expected recording \(a recording folder\) as a path; found NoneType"),
    (lambda: apo_kb.observe(123), "as a path; found int"),
    (lambda: apo_kb.observe(np.zeros(3)), "as a path; found ndarray"),
    (lambda: apo_kb.observe(SCENES, out=123), r"expected out \(the folder to write\) as a path; found int"),
    (lambda: apo_kb.load_recording(float("nan")), "expected a recording folder as a path; found float"),
    (lambda: apo_kb.load_cell(float("nan")), "expected a cell file as a path; found float"),
    (lambda: apo_kb.simulate(SCENES / "papers/000_bar", cell=123), r"expected cell as a Cell \(apo_kb.load_cell\(\)\)"),
    (lambda: apo_kb.record(SCENES / "papers/000_bar", "/nonexistent/r", size=(float("nan"), float("nan"))),
     r"expected size as \(width, height\), whole pixels from 8 to 4096; found \(nan, nan\)"),
    (lambda: apo_kb.build_shape({"cylinder": {"radius": 2, "height": 3, "segments": "many"}}),
     "expected shape.cylinder.segments to be a whole number; found 'many'"),
    (lambda: apo_kb.build_shape({"cylinder": {"radius": 2, "height": 3, "segments": 2}}),
     "expected shape.cylinder.segments >= 3; found 2"),
    (lambda: apo_kb.build_shape({"box": {"size": [1, 1, 1]}, "pose": "up"}), "expected shape.pose to be a mapping"),
    (lambda: apo_kb.build_shape({"box": {"size": [float("nan"), 1, 1]}}),
     r"expected a finite number at shape.box.size\[0\]; found nan"),
    (lambda: apo_kb.render_text(5), "expected commands as a list of Command"),
])
def test_bad_arguments_raise_input_error(call, match):
    with pytest.raises(apo_kb.ApoError, match=match):
        call()


def test_a_string_path_to_load_kb_is_one_path(tmp_path):
    kb = apo_kb.load_kb(str(SCENES.parent / "docs" / "tutorial" / "my_kb"))
    assert "s-to-e-keyed" in kb.models


def test_a_path_or_a_world_for_contacts():
    path = SCENES / "relations/3d-a_block_on_table.yaml"
    assert apo_kb.contacts(str(path)).relation.name == apo_kb.contacts(apo_kb.load_scene(path)).relation.name == "3d-a"


def test_formula_evaluation_with_a_wrong_shape():
    f = parse_formula("NP + AD * AN", {"NP": "vector", "AD": "scalar", "AN": "vector"})
    with pytest.raises(apo_kb.FormulaError, match="expected a finite real vector"):
        f.evaluate(NP=np.zeros(2), AD=1.0, AN=np.zeros(2))
    with pytest.raises(apo_kb.FormulaError, match="expected numbers"):
        f.evaluate(NP="here", AD=1.0, AN=np.zeros(3))
    assert isinstance(InputError("x"), ValueError)  # callers that caught ValueError still do
