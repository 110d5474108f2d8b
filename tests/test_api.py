"""The public API: every name resolves in a fresh interpreter, whatever was touched
before; ``from apo_kb import *`` works; the documented snippets run and print what
their comments say."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import apo_kb

REPO = Path(__file__).resolve().parents[1]
DOCUMENTED = ["README.md", "docs/recognition.md", "docs/world-model.md"]


def fresh(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)


@pytest.mark.parametrize("name", apo_kb.__all__)
def test_each_public_name_after_every_other(name):
    """Touch every other name first (importing every module), then this one:
    no submodule may shadow it."""
    others = [n for n in apo_kb.__all__ if n != name]
    out = fresh("import apo_kb, importlib\n"
                f"for n in {others!r}: getattr(apo_kb, n)\n"
                "import apo_kb.geometry, apo_kb.world, apo_kb.reasoning, apo_kb.robot, apo_kb.files, apo_kb.cli\n"
                f"v = getattr(apo_kb, {name!r})\n"
                "import types\n"
                "assert not isinstance(v, types.ModuleType), type(v)\n"
                f"src = apo_kb._EXPORTS.get({name!r})\n"
                "print('ok')")
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_star_import_and_help():
    out = fresh("from apo_kb import *\n"
                "import apo_kb\n"
                "assert recognize is apo_kb.recognize and callable(recognize)\n"
                "assert sorted(dir(apo_kb)) == sorted(apo_kb.__all__)\n"
                "import pydoc; text = pydoc.render_doc(apo_kb, renderer=pydoc.plaintext)\n"
                "assert 'recognize' in text and 'classify' in text\n"
                "print('ok')")
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_public_names_have_no_module_namesake():
    modules = {p.stem for p in (REPO / "apo_kb").rglob("*.py")} | {p.name for p in (REPO / "apo_kb").iterdir() if p.is_dir()}
    assert sorted(set(apo_kb.__all__) & modules) == []


def _checked_lines(block):
    """(statement, expected literal or None) for each top-level statement of a block."""
    lines = block.splitlines()
    tree = ast.parse(block)
    for node in tree.body:
        src = "\n".join(lines[node.lineno - 1:node.end_lineno])
        m = re.search(r"#\s*(.+)$", lines[node.end_lineno - 1])
        expected = None
        if m and isinstance(node, ast.Expr):
            text = m.group(1).strip()
            array = re.fullmatch(r"array\((.*)\)", text)   # numpy's repr: checked as its list
            try:
                expected = ast.literal_eval(array.group(1) if array else text)
            except (ValueError, SyntaxError):
                expected = None
        yield node, src, expected


def test_documented_snippets_run_in_one_interpreter_and_show_their_values(monkeypatch):
    monkeypatch.chdir(REPO)
    ns: dict = {}
    checked = 0
    for doc in DOCUMENTED:
        for block in re.findall(r"```python\n(.*?)```", (REPO / doc).read_text(), flags=re.S):
            for node, src, expected in _checked_lines(block):
                if isinstance(node, ast.Expr):
                    value = eval(compile(ast.Expression(node.value), doc, "eval"), ns)
                    if expected is not None:
                        if hasattr(value, "tolist"):
                            value = value.tolist()
                        assert value == expected, f"{doc}: {src}"
                        checked += 1
                else:
                    exec(compile(ast.Module([node], []), doc, "exec"), ns)
    assert checked >= 7


def test_reprs_are_short():
    from apo_kb.reasoning.engine import Verdict  # noqa: F401

    kb = apo_kb.load_kb()
    bar = REPO / "scenes/papers/000_bar"
    step = apo_kb.recognize(bar / "s0_parts_waiting.yaml", bar / "s1_bar_across_bodies.yaml", kb=kb)
    things = [kb, kb.model("s-to-d-curved"), step, step.after, step.after.objects["bar"], step.end,
              step.end.contacts[0], step.end.relation, step.after.objects["bar"].body,
              step.after.objects["bar"].body.surfaces[0], apo_kb.step_program(step, kb)[0], step.grasp]
    for t in things:
        assert len(repr(t)) < 200, repr(t)[:300]
