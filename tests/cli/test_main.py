"""The apo-kb command line: outputs, JSON, exit codes, help, and what it imports."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from apo_kb.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *args], capture_output=True, text=True)


def test_transitions_json_paths(capsys):
    assert main(["transitions", "--from", "3d-s", "--to", "3d-e", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"from", "to", "paths"}
    direct = [p for p in out["paths"] if len(p) == 1 and p[0]["model"] == "s-to-e"]
    assert direct == [[{"from": "3d-s", "to": "3d-e", "model": "s-to-e", "macro": "insert-into",
                        "family": "planar"}]]
    for p in out["paths"]:
        assert p[0]["from"] == "3d-s" and p[-1]["to"] == "3d-e"
        assert all(set(step) >= {"from", "to", "model", "macro"} for step in p)


def test_transitions_tree_text_and_dot(capsys):
    assert main(["transitions"]) == 0
    text = capsys.readouterr().out
    assert "procedure tree" in text and "s-to-e-bolt-nut" in text
    assert main(["transitions", "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph")


def test_classify_text_and_json(capsys):
    assert main(["classify", "-1,0,0", "1,0,0", "0,1,0", "0,-1,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["relation"] == "3d-e" and out["dim"] == 1 and out["lin"] == 1
    assert main(["classify", "1,0,0", "-1,0,0", "0,0,1"]) == 0
    assert "relation 3d-d: half great circle" in capsys.readouterr().out
    assert main(["classify", "--no-contact"]) == 0
    assert "relation 3d-s" in capsys.readouterr().out
    assert main(["classify"]) == 2   # a forgotten argument gets no answer
    assert "expected contact normals X,Y,Z; found none" in capsys.readouterr().err


def test_models_list_and_one(capsys):
    assert main(["models"]) == 0
    assert "s-to-d-curved" in capsys.readouterr().out
    assert main(["models", "s-to-d-curved", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {s["symbol"]: s.get("formula") for s in out["slots"]}["AP"] == "NP + AD * AN"


@pytest.mark.parametrize("args, match", [
    (["classify", "0,0,nan"], "contact normal 0 is not finite"),
    (["classify", "1,2"], r"expected a normal as X,Y,Z; found '1,2'"),
    (["transitions", "--from", "3d-z", "--to", "3d-e"], "unknown relation '3d-z'"),
    (["transitions", "--to", "3d-s"], "--to needs --from"),
    (["models", "s-to-q"], "unknown task model 's-to-q'"),
    (["validate", "/no/such/dir"], "found no such path"),
    (["classify", "--tolerance", "90", "0,0,1"], r"tolerance_deg must be in \(0, 15"),
])
def test_bad_input_is_one_message_and_exit_2(args, match):
    import re

    out = run(*args)
    assert out.returncode == 2, out.stderr
    # validate lists problems as its output; every other command says it on stderr
    assert re.search(match, out.stdout if args[0] == "validate" else out.stderr), out.stderr
    assert "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_usage_error_exit_2():
    out = run("transitions", "--frm", "s")
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "transitions: unrecognized arguments: --frm s; did you mean '--from'? (see 'apo-kb transitions --help')" \
        in out.stderr


@pytest.mark.parametrize("cmd", ["transitions", "models", "classify", "validate", "demo"])
def test_help_has_examples_and_exit_codes(cmd):
    out = run(cmd, "--help")
    assert out.returncode == 0
    assert "examples:" in out.stdout and "exit status:" in out.stdout


def test_query_path_imports_no_heavy_module():
    code = ("import sys; from apo_kb.cli import main; "
            "main(['transitions', '--from', '3d-s', '--to', '3d-e', '--json']); "
            "print(sorted(m for m in ('pybullet', 'trimesh', 'sympy', 'numpy', 'jsonschema') "
            "if m in sys.modules), file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stderr.strip() == "[]"


def test_demo_runs(capsys, tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "task model(s): s-to-d-curved [move-to-contact]" in out
    assert "task model(s): s-to-h-bolt-nut [screw-into]" in out
    assert "not s-to-h-curved: mating-pair: fails (PC-NC forms 3d-c, 3d-d, 3d-e, not 3d-h)" in out
    assert "task model(s): s-to-a [move-to-contact] -> a-to-c [slide-to-contact]" in out
    assert "SCREWS (1, (" in out and "CLOSE (1)" in out and "GUARDS (1, (" in out
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["000_assembly_program.json", "000_assembly_program.txt", "000_assembly_steps.json",
                     "000_bar_program.json", "000_bar_program.txt", "000_bar_steps.json",
                     "001_castle_program.json", "001_castle_program.txt", "001_castle_steps.json",
                     "bolt_unthreaded_program.json", "bolt_unthreaded_program.txt", "bolt_unthreaded_steps.json",
                     "nut_wrong_pitch_program.json", "nut_wrong_pitch_program.txt", "nut_wrong_pitch_steps.json"]
    assert "not s-to-h-nut-on-bolt: mechanical-mate: fails (pitch 1 vs 1.25)" in out
    assert main(["demo", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [s["relation_after"] for s in d["demonstrations"][2]["steps"]] == ["3d-d", "3d-h", "3d-d"]
    assert len(d["demonstrations"][1]["steps"]) == 7  # the 000 assembly: bar, two heads, four nuts


def test_validate_names_every_unknown_property_of_a_scene_and_where_to_load_it(capsys):
    scene = Path(__file__).resolve().parents[2] / "docs" / "tutorial" / "keyed_shaft" / "shaft_in_hub.yaml"
    assert main(["validate", str(scene)]) == 2
    out = capsys.readouterr().out.splitlines()
    assert [ln.split(": ", 1)[1].split(";")[0] for ln in out] == ["unknown mechanical property 'keyway'",
                                                                   "unknown mechanical property 'key'"]
    assert all("load its file: --kb PATH" in ln for ln in out)
    assert main(["validate", str(scene), "--kb", str(scene.parents[1] / "my_kb")]) == 0


def test_float_noise_is_not_printed_as_a_number(capsys):
    """A CAD dowel's clean-up is 6e-09 mm of float noise: the text says 0."""
    cad = Path(__file__).resolve().parents[2] / "scenes" / "cad"
    assert main(["recognize", str(cad / "dowel_waiting.yaml"), str(cad / "dowel_in_blind_hole.yaml")]) == 0
    text = capsys.readouterr().out
    assert "then moved it by (0, 0, 0), 0 mm" in text and "e-0" not in text.split("-- ")[0]
    assert main(["run", str(cad / "dowel_in_blind_hole.demonstration.yaml")]) == 0
    assert "   0.000 mm  " in capsys.readouterr().out


def test_run_keep_going_programs_every_step_it_can_and_names_the_others(tmp_path, capsys):
    """Step 2 names the wrong object: without --keep-going the run stops there
    (exit 4, nothing written); with it, steps 1 and 3 get their programs and
    step 2 is reported, in the table, the program text, steps.json and stderr."""
    import shutil

    demo = tmp_path / "castle"
    shutil.copytree(Path(__file__).resolve().parents[2] / "scenes" / "papers" / "001_castle", demo)
    f = demo / "demonstration.yaml"
    f.write_text(f.read_text().replace("manipulated: block", "manipulated: castle"))
    assert main(["run", str(f), "--out", str(tmp_path / "stop")]) == 4
    assert not (tmp_path / "stop").exists()
    capsys.readouterr()
    assert main(["run", str(f), "--keep-going", "--out", str(tmp_path / "out")]) == 4
    out, err = capsys.readouterr()
    assert "   2  castle   not recognised: " in out and "   3  stick    3d-a -> 3d-e" in out
    assert err.count("\n") == 1 and "1 step(s) not recognised: step 2 (castle)" in err
    program = json.loads((tmp_path / "out" / "program.json").read_text())
    assert [s["title"] for s in program["steps"]] == ["step 1", "step 3"]
    assert [s["manipulated"] for s in program["steps"]] == ["castle", "stick"]
    record = json.loads((tmp_path / "out" / "steps.json").read_text())
    assert [x["step"] for x in record["not_recognised"]] == [2]
    text = (tmp_path / "out" / "program.txt").read_text()
    assert "-- step 2: castle not recognised, no program: " in text and "-- step 3: stick" in text
