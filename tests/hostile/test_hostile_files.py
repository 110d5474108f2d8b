"""Hostile and careless files: each case in its own process with a memory limit and
a timeout ends in exit 0, 2 or 4 with one clean message, and reads nothing outside
the given paths."""

import os
import shutil
from pathlib import Path

import pytest

from harness import run_cli

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "scenes"
BLOCK = SCENES / "relations" / "3d-a_block_on_table.yaml"
MY_KB = REPO / "docs" / "tutorial" / "my_kb"
TABLE = "  - {id: table, fixed: true, shape: {box: {size: [200, 200, 20]}}, pose: {position: [0, 0, -10]}}\n"


def scene(body, head="kind: scene\nmanipulated: block\n"):
    return head + "objects:\n" + TABLE + body


def laughs(levels=9, width=9):
    lines = ["a0: &a0 [" + ", ".join(["x"] * width) + "]"]
    for k in range(1, levels):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


# name -> (text of FILE, argv with FILE for the written file, expected exit, part of the message)
FILE_CASES = {
    "billion laughs in a knowledge file": ("kind: task_models\n" + laughs(), ["validate", "FILE"], 2,
                                           "values once YAML aliases are expanded"),
    "billion laughs in a scene": ("kind: scene\n" + laughs(), ["scene", "FILE"], 2, "aliases are expanded"),
    "an alias inside itself": ("kind: task_models\nmodels: &m [*m]\n", ["validate", "FILE"], 2, "inside itself"),
    "nesting 100000 deep": ("kind: scene\nx: " + "[" * 100000 + "]" * 100000 + "\n", ["scene", "FILE"], 2,
                            "nest"),
    "a python tag": ("kind: task_models\nmodels: !!python/object/apply:os.system [true]\n",
                     ["validate", "FILE"], 2, "found the tag !!python/object/apply:os.system"),
    "a 5000-digit integer": ("kind: scene\nunits: {length: mm}\nobjects: " + "9" * 5000 + "\n", ["scene", "FILE"],
                             2, "at most 4300 digits"),
    "a 3x3 matrix with a short row": (scene("  - {id: block, shape: {box: {size: [4, 4, 4]}}, pose: "
                                            "{matrix: [[1, 0, 0], [0, 1], [0, 0, 1]]}}\n"), ["scene", "FILE"], 2,
                                      "rows of equal length"),
    "six spheres of 1024 segments": (scene("  - id: block\n    shape:\n      union:\n" + "".join(
        f"        - {{sphere: {{radius: 10, segments: 1024}}, pose: {{position: [{k}, 0, 0]}}}}\n" for k in range(6))
        + "    pose: {position: [0, 0, 30]}\n"), ["scene", "FILE"], 2, "geometry budget"),
    "a box of 1e300": (scene("  - {id: block, shape: {box: {size: [1.0e+300, 4, 4]}}}\n"), ["scene", "FILE"], 2,
                       "at most 1e+09"),
    "a position of 1e300": (scene("  - {id: block, shape: {box: {size: [4, 4, 4]}}, pose: {position: [1.0e+300, 0, 0]}}\n"),
                            ["scene", "FILE"], 2, "magnitude at most"),
    "a grasp at NaN": (scene("  - {id: block, shape: {box: {size: [4, 4, 4]}}, pose: {position: [0, 0, 2]}, "
                             "grasps: [{position: [.nan, 0, 0], approach: [0, 0, 1]}]}\n"), ["scene", "FILE"], 2,
                       "expected a finite number at objects[1].grasps[0].position[0]"),
    "an opening of NaN": (scene("  - {id: block, shape: {box: {size: [4, 4, 4]}}, pose: {position: [0, 0, 2]}, "
                                "grasps: [{position: [0, 0, 0], approach: [0, 0, 1], opening: .nan}]}\n"),
                          ["scene", "FILE"], 2, "expected a finite number at objects[1].grasps[0].opening"),
    "a tolerance of NaN": (scene("  - {id: block, shape: {box: {size: [4, 4, 4]}}, pose: {position: [0, 0, 2]}}\n",
                                 head="kind: scene\ntolerances: {distance: .nan}\n"), ["contacts", "FILE"], 2,
                           "expected a finite number at tolerances.distance"),
    "a mesh scale of NaN": (scene("  - {id: block, shape: {mesh: {file: m.stl, scale: .nan}}}\n"),
                            ["scene", "FILE"], 2, "mesh"),
    "a mesh file by absolute path": (scene("  - {id: block, shape: {mesh: {file: /etc/passwd}}}\n"), ["scene", "FILE"],
                                     2, "outside it"),
    "a mesh file above the folder": (scene("  - {id: block, shape: {mesh: {file: ../../../../etc/passwd}}}\n"),
                                     ["scene", "FILE"], 2, "outside it"),
    "a missing mesh file": (scene("  - {id: block, shape: {mesh: {file: nothing-here.stl}}}\n"), ["scene", "FILE"],
                            2, "found none that can be used"),
    "not UTF-8": (b"kind: scene\n\xff\xfe\n", ["scene", "FILE"], 2, "expected UTF-8"),
    "a control character": ("kind: scene\nx: \x00\n", ["scene", "FILE"], 2, "expected valid YAML"),
    "an empty file": ("", ["validate", "FILE"], 2, "found an empty file"),
    "overlapping objects": (scene("  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 5]}}\n"),
                            ["contacts", "FILE"], 4, "interpenetrate"),
}


@pytest.mark.parametrize("name", sorted(FILE_CASES))
def test_a_hostile_file(name, tmp_path):
    text, argv, code, part = FILE_CASES[name]
    f = tmp_path / "case.yaml"
    (f.write_bytes if isinstance(text, bytes) else f.write_text)(text)
    out = run_cli(*[str(f) if a == "FILE" else a for a in argv], cwd=tmp_path)
    assert out.clean, (out.returncode, out.stderr[-2000:])
    assert out.returncode == code and part in (out.stderr + out.stdout), out.stderr


def test_unreadable_kinds_of_path_get_one_message(tmp_path):
    os.mkfifo(tmp_path / "fifo.yaml")
    (tmp_path / "zero.yaml").symlink_to("/dev/zero")
    demo = tmp_path / "demo"
    demo.mkdir()
    shutil.copy(BLOCK, demo / "a.yaml")
    (demo / "c.yaml").symlink_to("/dev/zero")
    messages = set()
    for argv in (["scene", "/dev/zero"], ["scene", tmp_path / "zero.yaml"], ["scene", tmp_path / "fifo.yaml"],
                 ["run", demo], ["scene", tmp_path / "missing.yaml"], ["scene", tmp_path],
                 ["validate", tmp_path / "fifo.yaml"]):
        out = run_cli(*argv)
        assert out.clean and out.returncode == 2, (argv, out.stderr)
        messages.add((out.stderr + out.stdout).split(": ", 2)[-1].strip().splitlines()[0])
    # one message whatever the reason, so errors tell nothing about other paths
    assert {m for m in messages if "can be used" in m} == {"expected a readable YAML file; found none that can be used"}


@pytest.mark.parametrize("formula, where", [
    ("NP + AN * ((((((((((9**10)**10)**10)**10)**10)**10)**10)**10)**10)**10)", "validate"),
    ("NP + AN * (0 ** -1)", "validate"),
    ("NP + AN * acos(2)", "validate"),
    ("NP + AN * sqrt(0 - 1)", "validate"),
    ("NP + AN * " + "1 + " * 30000 + "1", "validate"),
    ("NP + AN * sqrt(AD - 1000000)", "run"),
    ("NP + normalize(AN - AN)", "run"),
])
def test_hostile_formulas(formula, where, tmp_path):
    kb = tmp_path / "kb"
    shutil.copytree(MY_KB, kb)
    f = kb / "task_models" / "pressed.yaml"
    f.write_text(f.read_text().replace("formula: NP + AD * AN", f'formula: "{formula}"'))
    if where == "validate":
        out = run_cli("validate", kb)
    else:
        out = run_cli("run", REPO / "docs" / "tutorial" / "keyed_shaft" / "demonstration.yaml", "--kb", kb)
    assert out.clean and out.returncode == 2, out.stderr
    text = out.stdout + out.stderr
    assert f"{f}:" in text and "formula" in text


def test_a_macro_argument_of_100k_characters(tmp_path):
    kb = tmp_path / "kb"
    shutil.copytree(MY_KB, kb)
    f = kb / "task_models" / "press.yaml"
    f.write_text(f.read_text().replace("force: PF}", "force: " + "PF + " * 20000 + "PF}"))
    out = run_cli("validate", kb)
    assert out.clean and out.returncode == 2 and "at most 500 characters" in out.stdout


@pytest.mark.parametrize("argv", [
    ["run", SCENES / "papers" / "000_bar", "--out", "FILE"],
    ["run", SCENES / "papers" / "000_bar", "--out", "/proc/x"],
    ["run", SCENES / "papers" / "000_bar", "--out", "/dev/null/x"],
    ["demo", "--out", "FILE"],
    ["init", "FILE"],
    ["init", "/proc/x"],
    ["recognize", SCENES / "papers/000_bar/s0_parts_waiting.yaml", SCENES / "papers/000_bar/s1_bar_across_bodies.yaml",
     "--program", "/proc/x"],
    ["run", SCENES / "relations" / "3d-a_block_on_table.yaml"],
    ["classify", "1e400,0,0"],
    ["classify", "nan,0,0"],
    ["transitions", "--from", "3d-s", "--to", "3d-" + "x" * 100000],
])
def test_careless_arguments(argv, tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    out = run_cli(*[f if a == "FILE" else a for a in argv])
    assert out.clean and out.returncode == 2, (argv, out.stderr)
    assert f.read_text() == "x"


def test_an_interrupted_run_leaves_the_previous_outputs(tmp_path):
    out = tmp_path / "out"
    first = run_cli("run", SCENES / "papers" / "000_bar", "--out", out)
    assert first.returncode == 0
    before = {p.name: p.read_text() for p in out.iterdir()}
    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copy(SCENES / "papers/000_bar/s0_parts_waiting.yaml", bad / "a.yaml")
    shutil.copy(SCENES / "papers/000_bar/s0_parts_waiting.yaml", bad / "b.yaml")
    again = run_cli("run", bad, "--out", out)
    assert again.returncode == 4
    assert {p.name: p.read_text() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad", "out"]


def test_links_and_paths_out_of_a_folder_are_not_followed(tmp_path):
    outside = tmp_path / "secret.yaml"
    outside.write_text("kind: task_models\nmodels: [SECRET-CONTENT]\n")
    kb = tmp_path / "kb"
    shutil.copytree(MY_KB, kb)
    (kb / "task_models" / "leak.yaml").symlink_to(outside)
    out = run_cli("validate", kb)
    assert out.clean and out.returncode == 0 and "SECRET" not in out.stdout + out.stderr
    demo = tmp_path / "demo" / "d.yaml"
    demo.parent.mkdir()
    demo.write_text("kind: demonstration\nstates:\n  - {scene: ../secret.yaml}\n  - {scene: ../secret.yaml}\n")
    out = run_cli("run", demo)
    assert out.clean and out.returncode == 2 and "outside it" in out.stderr and "SECRET" not in out.stderr
