"""The docs work as written: the knowledge-base tutorial, and every command whose
output a page shows prints that output."""

import json
import re
import shutil
from pathlib import Path

import pytest

from apo_kb import load_kb, validate
from apo_kb.cli import main
from documented_commands import chain_of, documented_commands, run_documented

DOCS = Path(__file__).resolve().parents[1] / "docs"
MY_KB = DOCS / "tutorial" / "my_kb"


def test_tutorial_files_match_the_page():
    page = (DOCS / "knowledge-base.md").read_text()
    blocks = re.findall(r"```yaml\n(.*?)```", page, flags=re.S)
    for rel in ("surface_rules/keys.yaml", "task_models/keyed.yaml", "task_models/press.yaml",
                "task_models/pressed.yaml"):
        body = "\n".join(ln for ln in (MY_KB / rel).read_text().splitlines()
                         if not ln.startswith("#")).strip()
        assert any(b.strip() == body for b in blocks), f"{rel} differs from the tutorial"


def test_steps_1_to_3(capsys):
    assert validate([MY_KB]) == []
    kb = load_kb([MY_KB], use_cache=False)
    assert kb.mates["key-keyway"].between == ("key", "keyway")
    assert main(["transitions", "--kb", str(MY_KB), "--from", "3d-s", "--to", "3d-e"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("14 path(s) from 3d-s to 3d-e:")
    assert "4. s-to-e-keyed [insert-into]" in out


def test_the_deliberate_mistake(tmp_path):
    kb = tmp_path / "my_kb"
    shutil.copytree(MY_KB, kb)
    for later in ("press.yaml", "pressed.yaml"):  # step 5 comes after the mistake
        (kb / "task_models" / later).unlink()
    f = kb / "task_models" / "keyed.yaml"
    f.write_text(f.read_text().replace("macro: insert-into", "macro: insert-ito"))
    problems = [str(p) for p in validate([kb])]
    assert len(problems) == 1
    assert re.fullmatch(rf"{re.escape(str(f))}:\d+:5: unknown macro 'insert-ito' in task model "
                        r"'s-to-e-keyed'; expected one of detach, grasp, insert-between, insert-into, .*",
                        problems[0])


def test_step_4_mating_pair(tmp_path, capsys):
    full = tmp_path / "full_kb"
    assert main(["init", str(full)]) == 0
    table = full / "surface_rules" / "mating_table.yaml"
    text = table.read_text()
    old = ("  - manipulated: PE\n    environment: NC\n    contact: curved\n    relations: [3d-d]\n"
           "    equal_curvature: true\n    otherwise: plain\n    note: a ball in a half pipe of its radius\n")
    assert old in text
    table.write_text(text.replace(old, (
        "  - manipulated: PE\n    environment: NC\n    contact: curved\n    relations: [3d-d, 3d-e]\n"
        "    equal_curvature: true\n    otherwise: plain\n"
        "    note: a ball in a half pipe (3d-d) or pushed through a tube (3d-e) of its radius\n")))
    assert validate([full], builtin=False) == []
    kb = load_kb([full], builtin=False, use_cache=False)
    assert kb.mating.entry("PE", "NC").relations == ("3d-d", "3d-e")


def test_step_5_a_new_primitive_and_its_text_form(tmp_path, capsys):
    """A primitive, its text form, a macro and a model added by YAML alone end up
    in the program, as the page shows."""
    page = (DOCS / "knowledge-base.md").read_text()
    shown = re.search(r"The step's model is `s-to-h-keyed`, and its program ends in the new command:\n\n```\n(.*?)```",
                      page, flags=re.S).group(1)
    demo = DOCS / "tutorial" / "keyed_shaft" / "demonstration.yaml"
    assert main(["run", str(demo), "--kb", str(MY_KB), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert shown in out
    program = json.loads((tmp_path / "program.json").read_text())
    press = [c for c in program["steps"][0]["commands"] if c["command"] == "press"]
    assert len(press) == 1 and press[0]["along"] == [0.0, 0.0, -1.0] and press[0]["force"] == 40.0
    assert press[0]["carried"] and press[0]["tcp"]["position"] == [0.0, 0.0, 43.0]


def _shown_outputs():
    """(page, command, shown lines) of every ``$ command`` block of the docs; a
    block ending in ``...`` shows the first lines only."""
    for page in sorted(DOCS.glob("*.md")):
        for body in re.findall(r"```\n(\$ [^\n]*\n.*?)\n```", page.read_text(), flags=re.S):
            lines = body.split("\n")
            shown = lines[1:]
            cut = [i for i, ln in enumerate(shown) if ln.strip() == "..."]
            if cut:
                shown = shown[:cut[0]]
            yield page.name, lines[0][2:], shown


@pytest.mark.parametrize("page, command, shown", list(_shown_outputs()), ids=lambda x: str(x)[:40])
def test_documented_output_is_what_the_command_prints(page, command, shown, capsys, monkeypatch):
    import shlex

    monkeypatch.chdir(DOCS.parent)
    argv = shlex.split(command)
    assert argv[0] == "apo-kb"
    assert main(argv[1:]) == 0
    out = capsys.readouterr().out.rstrip("\n").split("\n")
    assert out[:len(shown)] == shown


def test_every_documented_command_runs_as_written(tmp_path, monkeypatch, capsys):
    # The recordings' and the simulations' commands run in their own files
    # (tests/test_docs_observation.py, tests/test_docs_simulation.py), so that
    # two workers share the pages' five minutes.
    assert run_documented("other", tmp_path, monkeypatch, capsys) >= 30


def test_every_documented_command_is_run_by_one_of_the_docs_tests():
    chains = {}
    for page, command, _ in documented_commands():
        chains.setdefault(chain_of(command), []).append(command)
    assert set(chains) == {"other", "observation", "simulation"}
    assert sum(len(set(c)) for c in chains.values()) >= 35
