"""Assemblies from STEP: `apo-kb import` makes a scene of their parts at their
placements, a shape takes one `part` of a file, the file's face names name
surfaces, and a feature chooses its surface by geometry."""

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

from apo_kb import InputError, load_scene
from helpers import SCENES, write

ASSEMBLY = SCENES / "cad" / "parts" / "dowel_block_assembly.step"


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=600, stdin=subprocess.DEVNULL, cwd=cwd)


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "other").mkdir()
    (tmp_path / "parts" / ASSEMBLY.name).write_bytes(ASSEMBLY.read_bytes())
    return tmp_path


def test_import_makes_a_scene_of_the_parts_at_their_placements(folder):
    p = _cli("import", "parts/dowel_block_assembly.step", "--out", "assembled.yaml", "--json", cwd=folder)
    assert p.returncode == 0, p.stderr
    report = json.loads(p.stdout)
    assert [(q["id"], q["fixed"]) for q in report["parts"]] == [("block", True), ("dowel", False)]
    doc = yaml.safe_load((folder / "assembled.yaml").read_text())
    assert doc["objects"][1]["shape"]["step"] == {"file": "parts/dowel_block_assembly.step", "part": "dowel"}
    world = load_scene(folder / "assembled.yaml")
    assert world.objects["dowel"].object2world[:3, 3].tolist() == [0.0, 0.0, 10.0]
    assert world.objects["block"].fixed and not world.objects["dowel"].fixed
    # the file's face names are surface names; the part is in its own frame
    hole = world.objects["block"].body.surface("hole")
    assert hole.kind == "cylinder" and hole.params["radius"] == 5.0 and not hole.convex
    assert world.objects["dowel"].body.surface("pin").params["radius"] == pytest.approx(4.99, abs=1e-12)
    assert world.objects["dowel"].body.vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)


def test_the_imported_dowel_is_in_its_hole(folder):
    assert _cli("import", "parts/dowel_block_assembly.step", "--out", "a.yaml", cwd=folder).returncode == 0
    p = _cli("contacts", "a.yaml", "--manipulated", "dowel", "--json", cwd=folder)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["relation"] == "3d-h"
    pairs = {(c["manipulated_surface"]["name"], c["environment_surface"]["name"], c["kind"]) for c in out["contacts"]}
    assert ("pin", "hole", "curved") in pairs


def test_fixed_parts_are_chosen_by_name(folder):
    p = _cli("import", "parts/dowel_block_assembly.step", "--out", "a.yaml", "--fixed", "dowel", "--json", cwd=folder)
    assert [(q["id"], q["fixed"]) for q in json.loads(p.stdout)["parts"]] == [("block", False), ("dowel", True)]


@pytest.mark.parametrize("args, message", [
    (["--fixed", "housing"], r"--fixed: expected a part of dowel_block_assembly.step; found 'housing' "
                             r"\(its parts: block, dowel\)"),
    (["--out", "a.txt"], r"--out a.txt: expected a file name ending in .yaml or .yml; found '.txt'"),
])
def test_import_refuses_with_one_message_and_writes_nothing(folder, args, message):
    argv = ["import", "parts/dowel_block_assembly.step", *args]
    if "--out" not in args:
        argv += ["--out", "a.yaml"]
    p = _cli(*argv, cwd=folder)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1
    with pytest.raises(InputError, match=message):
        raise InputError(p.stderr.strip().removeprefix("apo-kb: "))
    assert sorted(p.name for p in folder.rglob("*") if p.is_file()) == [ASSEMBLY.name]


def test_a_step_file_outside_the_scenes_folder_is_copied_beside_it(folder):
    p = _cli("import", "parts/dowel_block_assembly.step", "--out", "other/a.yaml", cwd=folder)
    assert p.returncode == 0, p.stderr
    assert (folder / "other/parts/dowel_block_assembly.step").read_bytes() == ASSEMBLY.read_bytes()
    world = load_scene(folder / "other/a.yaml")
    assert world.objects["block"].body.surface("hole").params["radius"] == 5.0
    # another file where the copy would go is kept
    (folder / "elsewhere/parts").mkdir(parents=True)
    (folder / "elsewhere/parts/dowel_block_assembly.step").write_text("mine\n")
    p = _cli("import", "parts/dowel_block_assembly.step", "--out", "elsewhere/a.yaml", cwd=folder)
    assert p.returncode == 2 and "exists and is another file; add --force" in p.stderr
    assert (folder / "elsewhere/parts/dowel_block_assembly.step").read_text() == "mine\n"
    assert not (folder / "elsewhere/a.yaml").exists()


def test_import_keeps_an_existing_scene_without_force(folder):
    (folder / "a.yaml").write_text("mine\n")
    p = _cli("import", "parts/dowel_block_assembly.step", "--out", "a.yaml", cwd=folder)
    assert p.returncode == 2 and "--force" in p.stderr
    assert (folder / "a.yaml").read_text() == "mine\n"
    assert _cli("import", "parts/dowel_block_assembly.step", "--out", "a.yaml", "--force", cwd=folder).returncode == 0


def test_import_of_a_file_that_is_no_step(folder):
    (folder / "parts" / "x.step").write_text("solid nothing\nendsolid\n")
    p = _cli("import", "parts/x.step", "--out", "a.yaml", cwd=folder)
    assert p.returncode == 2 and "cannot read x.step as a STEP file" in p.stderr


def test_a_part_the_file_does_not_hold_is_named_with_those_it_does(folder):
    write(folder, "kind: scene\nobjects:\n  - {id: p, shape: {step: {file: parts/dowel_block_assembly.step, "
                  "part: gear}}}\n", "s.yaml")
    with pytest.raises(InputError, match=r"found no part named 'gear' \(its parts: 'block', 'dowel'\)"):
        load_scene(folder / "s.yaml")


def _block_scene(folder, select):
    props = "{nut: {pitch: 1.5, diameter: 10, depth: 10}}"
    return write(folder, "kind: scene\nobjects:\n"
                         "  - id: block\n    fixed: true\n"
                         "    shape: {step: {file: parts/dowel_block_assembly.step, part: block}, name: block}\n"
                         f"    features: [{{select: {select}, properties: {props}}}]\n", "s.yaml")


@pytest.mark.parametrize("select", [
    "{kind: cylinder, radius: [4.9, 5.1]}",
    "{radius: [4.9, 5.1], axis: [0, 0, -1]}",
    "{kind: cylinder, axis: [0, 0, 1], along: [9.9, 20.1]}",
])
def test_a_feature_chooses_its_surface_by_geometry(folder, select):
    world = load_scene(_block_scene(folder, select))
    hole = world.objects["block"].body.surface("hole")
    assert hole.properties["nut"]["pitch"] == 1.5


@pytest.mark.parametrize("select, message", [
    ("{kind: cylinder, radius: [7, 8]}", r"expected select to choose one surface; it chooses 0; the curved "
                                        r"surfaces are: block \(cone r 5/5.5\), hole \(cylinder r 5\)"),
    ("{axis: [0, 0, 1]}", r"it chooses \d+: "),
    ("{radius: [5.1, 4.9]}", r"expected select.radius as \[least, most\]"),
    ("{kind: cylinder, along: [0, 20]}", r"select.along needs select.axis"),
    ("{axis: [0, 0, 0]}", r"expected select.axis to be a direction"),
    ("{radius: [.nan, 6]}", r"expected a finite number at objects\[0\].features\[0\].select.radius\[0\]; found nan"),
])
def test_a_selection_that_does_not_choose_one_surface_says_what_it_chose(folder, select, message):
    with pytest.raises(InputError, match=message):
        load_scene(_block_scene(folder, select))


def test_a_feature_gives_surface_or_select_not_both(folder):
    path = write(folder, "kind: scene\nobjects:\n  - id: b\n    shape: {box: {size: [1, 1, 1]}, name: b}\n"
                         "    features: [{surface: b.top, select: {kind: plane}, properties: {}}]\n", "t.yaml")
    with pytest.raises(InputError, match=r"expected either surface \(a name\) or select \(by geometry\); found both"):
        load_scene(path)


def test_step_parts_lists_each_part_with_its_placement():
    from apo_kb.files.step_files import step_parts
    parts = step_parts(ASSEMBLY, "x")
    assert [p.name for p in parts] == ["block", "dowel"]
    assert np.allclose(parts[1].part2file[:3, :3], np.eye(3)) and parts[1].part2file[2, 3] == 10.0
