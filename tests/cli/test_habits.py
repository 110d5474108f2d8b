"""Command-line habits users bring from git, pip and ruff."""

import json

import pytest

from apo_kb import __version__
from apo_kb.cli import main
from helpers import SCENES


def test_version_short_and_long(capsys):
    for flag in ("-V", "--version"):
        assert main([flag]) == 0
        assert capsys.readouterr().out.strip() == f"apo-kb {__version__}"


@pytest.mark.parametrize("argv", [["-v", "transitions", "--from", "3d-s", "--to", "3d-e"],
                                  ["--json", "transitions", "--from", "3d-s", "--to", "3d-e"],
                                  ["--kb", "docs/tutorial/my_kb", "models", "s-to-e-keyed"],
                                  ["--no-builtin", "--kb", "docs/tutorial/my_kb", "validate"]])
def test_global_options_before_the_command(argv, capsys, monkeypatch):
    monkeypatch.chdir(SCENES.parent)
    before = main(argv)
    out1 = capsys.readouterr().out
    i = next(k for k, a in enumerate(argv) if a in ("transitions", "models", "validate"))
    after = main([argv[i]] + argv[:i] + argv[i + 1:])
    assert before == after and out1 == capsys.readouterr().out


@pytest.mark.parametrize("argv, hint", [(["trasitions"], "did you mean 'transitions'?"),
                                        (["models", "--jsn"], "did you mean '--json'?"),
                                        (["models", "s-to-q"], "did you mean 's-to-s'"),
                                        # an option of another command is named as such, never
                                        # suggested as a fix for itself
                                        (["contacts", "scenes/curved/cone_on_table.yaml", "--explain"],
                                         "--explain is an option of recognize, run, not of contacts")])
def test_did_you_mean(argv, hint, capsys):
    assert main(argv) == 2
    assert hint in capsys.readouterr().err


def test_errors_under_json_are_an_error_object(capsys):
    assert main(["models", "s-to-q", "--json"]) == 2
    captured = capsys.readouterr()
    err = json.loads(captured.out)["error"]
    assert err["kind"] == "UnknownNameError" and err["exit_status"] == 2 and "s-to-q" in err["message"]
    assert len(captured.err.strip().splitlines()) == 1


def test_from_alone_lists_what_is_reachable(capsys):
    assert main(["transitions", "--from", "3d-c"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("reachable from 3d-c (3 relation(s)):") and "3d-f  1 path(s)" in out
    assert main(["transitions", "--from", "3d-c", "--json"]) == 0
    assert [r["to"] for r in json.loads(capsys.readouterr().out)["reachable"]] == ["3d-e", "3d-f", "3d-h"]


def test_validate_takes_scenes_and_demonstrations(tmp_path, capsys):
    bar = SCENES / "papers" / "000_bar"
    assert main(["validate", str(bar / "s1_bar_across_bodies.yaml"), str(bar / "demonstration.yaml")]) == 0
    assert "ok: 2 scene or demonstration file(s)" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: scene\nobjects: []\n")
    assert main(["validate", str(bad)]) == 2
    assert f"{bad}:2:" in capsys.readouterr().out


def test_run_on_a_scene_says_to_use_recognize(capsys):
    assert main(["run", str(SCENES / "relations" / "3d-a_block_on_table.yaml")]) == 2
    assert "apo-kb recognize BEFORE AFTER" in capsys.readouterr().err


def test_init_json(tmp_path, capsys):
    assert main(["init", str(tmp_path / "k"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["folder"] == str(tmp_path / "k") and len(doc["copied"]) >= 10


def test_dash_reads_stdin_and_writes_stdout(capsys, monkeypatch):
    import io
    import sys as _sys

    scene = (SCENES / "relations" / "3d-a_block_on_table.yaml").read_bytes()
    monkeypatch.setattr(_sys, "stdin", io.TextIOWrapper(io.BytesIO(scene)))
    assert main(["contacts", "-"]) == 0
    assert "relation 3d-a" in capsys.readouterr().out
    bar = SCENES / "papers" / "000_bar"
    assert main(["recognize", str(bar / "s0_parts_waiting.yaml"), str(bar / "s1_bar_across_bodies.yaml"),
                 "--program", "-"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("-- bar: part-table (3d-a) -> body-1, body-2 (3d-d)\n-- grasp")


def test_completion_scripts(capsys):
    import subprocess

    assert main(["completion", "bash"]) == 0
    script = capsys.readouterr().out
    probe = ('COMP_WORDS=(apo-kb trans); COMP_CWORD=1; _apo_kb; echo "${COMPREPLY[@]}"; '
             'COMP_WORDS=(apo-kb models --js); COMP_CWORD=2; _apo_kb; echo "${COMPREPLY[@]}"; '
             'COMP_WORDS=(apo-kb models s-to-d); COMP_CWORD=2; _apo_kb; echo "${COMPREPLY[@]}"; '
             'COMP_WORDS=(apo-kb transitions --from 3d-); COMP_CWORD=3; _apo_kb; echo "${COMPREPLY[@]}"; '
             'COMP_WORDS=(apo-kb run d --export ""); COMP_CWORD=4; _apo_kb; echo "${COMPREPLY[@]}"')
    out = subprocess.run(["bash", "-c", script + "\n" + probe], capture_output=True, text=True).stdout.split("\n")
    assert out[0] == "transitions" and out[1] == "--json"
    assert out[2] == "s-to-d-at-once s-to-d-curved"            # the knowledge's model ids
    assert out[3].split() == [f"3d-{c}" for c in "abcdefghis"]  # relation names
    assert out[4] == "urscript ros2"                             # an option's choices
    assert main(["completion", "zsh"]) == 0
    assert capsys.readouterr().out.startswith("autoload -U +X bashcompinit")


def test_no_colour_off_a_terminal(capsys):
    assert main(["models", "s-to-q"]) == 2
    assert "\033[" not in capsys.readouterr().err
