"""Fuzzing (hypothesis, seeded) of formulas, knowledge files, scene files and
command lines: every outcome is a value or one of the project's errors, never
another exception; on the command line, exit 0, 2 or 4 and at most one line on
stderr."""

import re
import shutil
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from apo_kb import ApoError, FormulaError, load_kb, load_scene, validate
from apo_kb.cli import main
from apo_kb.files.knowledge_files import builtin_dirs
from apo_kb.knowledge.formulas import FUNCTIONS, parse_formula

REPO = Path(__file__).resolve().parents[2]
SCENES = sorted((REPO / "scenes").rglob("*.yaml"))
SYMBOLS = {"NP": "vector", "AN": "vector", "AD": "scalar", "CL": "scalar", "NR": "rotation"}
TOKENS = (list(SYMBOLS) + list(FUNCTIONS) + ["+", "-", "*", "/", "**", "(", ")", ",", "0", "1", "2.5", "1e308",
          "-1", "10", "9", "x", "__import__", "'os'", ".", "[", "]", "lambda", ":", "==", "if", "None", "\n", " "])
KB = load_kb()


@settings(max_examples=300)
@given(st.lists(st.sampled_from(TOKENS), max_size=30))
def test_formulas_parse_or_fail_cleanly(tokens):
    text = " ".join(tokens)
    try:
        f = parse_formula(text, SYMBOLS)
    except FormulaError:
        return
    values = {"NP": np.array([1.0, 2, 3]), "AN": np.array([0, 0, 1.0]), "AD": 5.0, "CL": 0.0,
              "NR": np.zeros(3)}
    try:
        v = f.evaluate(**{s: values[s] for s in f.symbols})
    except FormulaError:
        return
    assert np.isfinite(v).all() and np.shape(v) == (() if f.type == "scalar" else (3,))


def _mutate(text, ops):
    lines = text.splitlines()
    for kind, i, junk in ops:
        if not lines:
            break
        i %= len(lines)
        if kind == "drop":
            del lines[i]
        elif kind == "dup":
            lines.insert(i, lines[i])
        elif kind == "number":
            lines[i] = re.sub(r"-?\d+(\.\d+)?", junk, lines[i], count=1)
        elif kind == "indent":
            lines[i] = "  " + lines[i]
        else:
            lines[i] = lines[i] + junk
    return "\n".join(lines) + "\n"


JUNK = st.sampled_from([".nan", "-.inf", "1.0e+300", "-5", "0", "&a", "*a", "!!binary x", "{", "[", "'", "~",
                        "999999999999", "true", ": x", "- y", "\t"])
OPS = st.lists(st.tuples(st.sampled_from(["drop", "dup", "number", "indent", "append"]), st.integers(0, 10**6),
                         JUNK), min_size=1, max_size=6)


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(["planar.yaml", "macros.yaml", "mechanical.yaml", "step_skeleton.yaml",
                             "mating_table.yaml", "curvature_classes.yaml"]), ops=OPS)
def test_mutated_knowledge_files_validate_cleanly(tmp_path_factory, name, ops):
    kb = tmp_path_factory.mktemp("kb")
    for d in builtin_dirs():
        shutil.copytree(d, kb / d.name)
    f = next(kb.rglob(name))
    f.write_text(_mutate(f.read_text(), ops))
    problems = validate([kb], builtin=False)
    assert all(isinstance(p, ApoError) and p.file for p in problems)


@settings(max_examples=80, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(path=st.sampled_from(SCENES), ops=OPS)
def test_mutated_scene_files_load_cleanly(tmp_path_factory, path, ops):
    d = tmp_path_factory.mktemp("scene")
    f = d / path.name
    f.write_text(_mutate(path.read_text(), ops))
    try:
        load_scene(f, KB)
    except ApoError as exc:
        assert str(exc)


WORDS = st.sampled_from(["transitions", "models", "classify", "validate", "contacts", "scene", "recognize", "run",
                         "init", "demo", "--from", "--to", "3d-s", "3d-e", "s", "--json", "--kb", "--family", "curved",
                         "--format", "dot", "1,0,0", "-1,0,0", "0,0,nan", "--tolerance", "90", "x", "",
                         "--manipulated", "--no-builtin", "--explain", "-v", "/dev/zero", "/nonexistent",
                         str(REPO / "scenes/relations/3d-a_block_on_table.yaml")])


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(WORDS, min_size=1, max_size=6))
def test_command_lines_end_cleanly(capsys, argv):
    if "demo" in argv or "init" in argv or "run" in argv:
        argv = [a for a in argv if a not in ("demo", "init", "run")] or ["models"]  # slow or writing: elsewhere
    code = main(argv)
    err = capsys.readouterr().err
    assert code in (0, 2, 4), (argv, err)
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    # argparse's own usage errors print the usage line and the error
    assert len(lines) <= 1 or lines[0].startswith("usage:"), (argv, err)
