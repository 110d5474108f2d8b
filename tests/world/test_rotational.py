"""Rotational relations of shipped and changed scenes: named from the YAML,
measured from the global surfaces, shown by apo-kb contacts."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from apo_kb import contacts, load_kb, load_scene, validate
from apo_kb.world.contact_points import rotational_freedom
from normal_sets import random_rotation

from helpers import edit

ROOT = Path(__file__).resolve().parents[2]
KB = load_kb()


def rotational(path_or_world):
    return rotational_freedom(contacts(path_or_world, kb=KB), KB)


@pytest.mark.parametrize("scene, name", [
    ("relations/3d-a_block_on_table.yaml", "free-about-axis"),
    ("relations/3d-c_against_wall.yaml", "fixed"),
    ("relations/3d-h_peg_in_blind_hole.yaml", "fixed"),
    ("relations/3d-s_free.yaml", "free-about-every-axis"),
    ("curved/round_peg_through_hole.yaml", "free-about-axis"),
    ("curved/bar_across_cradles.yaml", "free-about-axis"),
    ("curved/ball_in_socket.yaml", "free-about-point"),
    ("curved/ball_stud_snapped.yaml", "free-about-point"),
    ("curved/nut_on_stud.yaml", "fixed"),
    ("cad/gear_on_shaft.yaml", "free-about-axis"),
])
def test_shipped_scenes(scene, name):
    _, rel = rotational(ROOT / "scenes" / scene)
    assert rel.id == name


def test_where_they_turn():
    f, _ = rotational(ROOT / "scenes/curved/ball_in_socket.yaml")
    np.testing.assert_allclose(f.centre, [0, 0, 30], atol=1e-6)
    f, _ = rotational(ROOT / "scenes/curved/bar_across_cradles.yaml")
    np.testing.assert_allclose(f.axis, [1, 0, 0], atol=1e-9)
    f, _ = rotational(ROOT / "scenes/curved/nut_on_stud.yaml")
    assert (f.cone_dim, f.tips) == (1, 1)  # seated: it only loosens, on its thread


@pytest.mark.parametrize("hand, advance", [("right", 1.25), ("left", -1.25)])
def test_a_nut_on_its_thread_before_it_seats_is_a_screw(tmp_path, hand, advance):
    scene = tmp_path / "nut_up.yaml"
    scene.write_text((ROOT / "scenes/curved/nut_on_stud.yaml").read_text())
    edit(scene, "    position: [0, 0, 23.25]", "    position: [0, 0, 27.25]")
    edit(scene, "bolt: {pitch: 1.25, diameter: 8, depth: 30}", f"bolt: {{pitch: 1.25, diameter: 8, depth: 30, hand: {hand}}}")
    edit(scene, "nut: {pitch: 1.25, diameter: 8, depth: 6.5}", f"nut: {{pitch: 1.25, diameter: 8, depth: 6.5, hand: {hand}}}")
    f, rel = rotational(scene)
    assert rel.id == "screw-about-axis"
    assert f.advance_per_turn == pytest.approx(advance, abs=1e-6)
    np.testing.assert_allclose(f.point[:2], [0, 0], atol=1e-6)


@pytest.mark.parametrize("scene", ["curved/round_peg_through_hole.yaml", "curved/ball_in_socket.yaml",
                                   "relations/3d-a_block_on_table.yaml"])
@pytest.mark.parametrize("seed", [1, 2])
def test_a_turned_world_turns_its_axes(scene, seed):
    world = load_scene(ROOT / "scenes" / scene, kb=KB)
    t = np.eye(4)
    t[:3, :3] = random_rotation(np.random.default_rng(seed))
    t[:3, 3] = [17.0, -40.0, 5.0]
    turned = world.with_poses({k: t @ o.object2world for k, o in world.objects.items()},
                              manipulated=world.manipulated)
    (a, ra), (b, rb) = rotational(world), rotational(turned)
    assert ra.id == rb.id and (a.rotations, a.translations, a.tips) == (b.rotations, b.translations, b.tips)
    if a.axis is not None:
        assert abs(float((t[:3, :3] @ a.axis) @ b.axis)) == pytest.approx(1.0, abs=1e-6)
    if a.centre is not None:
        np.testing.assert_allclose(b.centre, t[:3, :3] @ a.centre + t[:3, 3], atol=1e-5)


def test_contacts_shows_it():
    run = [sys.executable, "-m", "apo_kb.cli", "contacts", str(ROOT / "scenes/curved/ball_in_socket.yaml")]
    text = subprocess.run(run, capture_output=True, text=True, check=True).stdout.splitlines()
    assert text[-2] == "rotational: free-about-point: turns freely about one point, in every direction"
    assert text[-1].startswith("  3 rotation(s) and 0 translation(s) free both ways; about (0, 0, 30)")
    d = json.loads(subprocess.run(run + ["--json"], capture_output=True, text=True, check=True).stdout)
    assert d["rotational"]["relation"] == "free-about-point" and d["rotational"]["centre"] == [0.0, 0.0, 30.0]


def test_a_taxonomy_that_leaves_a_state_unnamed_is_refused(kb_copy):
    f = kb_copy / "surface_rules/rotational_relations.yaml"
    edit(f, "    when: {rotations: 0}\n", "    when: {rotations: 0, translations: [1, 2, 3]}\n")
    problems = [str(p) for p in validate([kb_copy], builtin=False)]
    assert problems == [f"{f}:8:1: no rotational relation names a state with 0 free rotation(s) and 0 free "
                        "translation(s); expected one whose conditions hold (a last one without conditions "
                        "names the rest)"]
