"""Recognising steps and generating programs: the papers' demonstrations and the bolt cases."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest


from apo_kb import load_kb  # noqa: E402
from apo_kb import commands_json, render_text, step_program  # noqa: E402
from apo_kb import recognize  # noqa: E402
from apo_kb import load_demonstration  # noqa: E402

SCENES = Path(__file__).resolve().parents[2] / "scenes"


@pytest.fixture(scope="module")
def kb():
    return load_kb()


@pytest.mark.parametrize("demo, models", [
    ("001_castle", [["s-to-a"], ["s-to-a", "a-to-c"], ["s-to-e"]]),
    ("000_bar", [["s-to-d-curved"], ["s-to-h-bolt-nut"], ["s-to-d-curved"]]),
    ("000_assembly", [["s-to-d-curved"]] + [["s-to-e", "e-to-h"]] * 2 + [["s-to-h-nut-on-bolt"]] * 4),
])
def test_demonstration_steps(kb, demo, models):
    states = load_demonstration(SCENES / "papers" / demo / "demonstration.yaml", kb=kb)
    got = [[a.model.id for a in recognize(b, a, kb=kb).arcs] for b, a in zip(states, states[1:])]
    assert got == models


def steps_of(kb, demo):
    states = load_demonstration(SCENES / "papers" / demo / "demonstration.yaml", kb=kb)
    return [recognize(b, a, kb=kb) for b, a in zip(states, states[1:])]


@pytest.mark.parametrize("demo", ["001_castle", "000_bar"])
def test_slots_and_program_are_consistent(kb, demo):
    for step in steps_of(kb, demo):
        for arc in step.arcs:
            s = arc.slots
            if "AP" in s and "DE" not in s:  # the approach point lies on AN from the pose, at AD
                np.testing.assert_allclose(s["AP"], s["NP"] + s["AD"] * s["AN"], atol=1e-9)
                assert abs(np.linalg.norm(s["AN"]) - 1) < 1e-9 and s["AD"] > 0
        cmds = step_program(step, kb)
        sections = list(dict.fromkeys(c.section for c in cmds))
        assert sections == ["grasp", "a-to-s", "s-to-s"] + [a.model.id for a in step.arcs] + ["ungrasp"]
        # the object ends where it was observed (after the clean-up), released
        final = step.after.objects[step.manipulated].object2world
        np.testing.assert_allclose(cmds[-1].obj[:3, 3], step.arcs[-1].slots["NP"], atol=1e-6)
        np.testing.assert_allclose(cmds[-1].obj[:3, :3], final[:3, :3], atol=1e-6)
        assert not cmds[-1].carried
        # from the grasp to the first release, the TCP is the grasp on the object
        first = next(i for i, c in enumerate(cmds) if c.op == "grasp")
        held = [c for c in cmds[first:] if c.carried]
        held = held[:next((i for i, c in enumerate(cmds[first:]) if c.op == "release"), len(held))]
        rel = np.linalg.inv(held[0].obj) @ held[0].tcp
        for c in held:
            np.testing.assert_allclose(np.linalg.inv(c.obj) @ c.tcp, rel, atol=1e-6)
        # the transfer rises to the safe height and turns the part there
        transfer = [c for c in cmds if c.section == "s-to-s"]
        assert transfer[0].obj[2, 3] == pytest.approx(step.settings.safe_height)
        for c in transfer:
            if c.op == "rotate":
                assert c.obj[2, 3] == pytest.approx(step.settings.safe_height)
        # no command that changes nothing
        for a, b in zip(cmds, cmds[1:]):
            if b.op in ("move", "approach", "rotate") and a.tcp is not None:
                assert not np.allclose(a.tcp, b.tcp), b
        text = render_text(cmds, kb, fold=False)   # every command, the cycles written out
        regrasps = sum(1 for c in cmds if c.op == "grasp") - 1  # while screwing
        screws = sum(1 for c in cmds if c.op == "screw")
        assert regrasps in ((0,) if not screws else (screws - 1, screws))
        assert text.count("CLOSE (1)") == 1 + regrasps and "DEPARTS (1, (0.000, 0.000, 1.000), 30.000)" in text
        assert json.loads(json.dumps(commands_json(cmds)))


def test_bolt_nut_turns_start_where_the_threads_meet(kb):
    bolt = steps_of(kb, "000_bar")[1]
    s = bolt.arcs[0].slots
    assert s["TN"] == pytest.approx(s["DE"] / 1.25)
    np.testing.assert_allclose(s["ST"], s["NP"] + s["DE"] * s["AN"])
    cmds = step_program(bolt, kb)
    screws = [c for c in cmds if c.op == "screw"]
    assert sum(c.args["angle_deg"] for c in screws) == pytest.approx(s["TN"] * 360)
    assert all(c.args["angle_deg"] <= kb.gripper().wrist_turn_deg + 1e-9 for c in screws)
    assert all(c.args["pitch"] == 1.25 and c.args["handedness"] == "right" for c in screws)
    np.testing.assert_allclose(screws[0].args["axis"], -s["AN"])
    guarded = next(c for c in cmds if c.op == "move-to-contact")
    np.testing.assert_allclose(guarded.obj[:3, 3], s["ST"], atol=1e-9)
    assert guarded.args["stop_force_n"] == kb.gripper().contact_force


def test_a_nut_turns_in_from_first_engagement_to_its_observed_flats(kb):
    """The guarded move stops where the nut's thread meets the stud's, and the
    turns from there end at the observed orientation (the hex's flats)."""
    from apo_kb.geometry.poses import rotation_angle_deg

    nut = steps_of(kb, "000_assembly")[3]
    s = nut.arcs[0].slots
    assert s["DE"] > 6.5  # the threads overlap more than the nut is thick: the stud stands out
    cmds = step_program(nut, kb)
    screws = [c for c in cmds if c.op == "screw"]
    assert sum(c.args["angle_deg"] for c in screws) == pytest.approx(s["DE"] / s["PI"] * 360)
    final = nut.after.objects[nut.manipulated].object2world
    assert rotation_angle_deg(final[:3, :3].T @ cmds[-1].obj[:3, :3]) < 1e-4


@pytest.mark.parametrize("after, models, why", [
    ("bolt_in_threaded_hole.yaml", ["s-to-h-bolt-nut"], None),
    ("bolt_in_unthreaded_hole.yaml", ["s-to-e", "e-to-h"],
     "mechanical-mate: fails (the manipulated surface is a bolt but the environment surface has no nut property)"),
    ("bolt_in_wrong_pitch_hole.yaml", ["s-to-e", "e-to-h"], "mechanical-mate: fails (pitch 1.25 vs 1)"),
])
def test_bolt_cases_and_explanations(kb, after, models, why):
    step = recognize(SCENES / "curved" / "bolt_waiting.yaml", SCENES / "curved" / after, kb=kb)
    assert [a.model.id for a in step.arcs] == models
    text = "\n".join(step.explain())
    if why:
        assert why in text and "candidate s-to-h-bolt-nut: rejected" in text
    ops = {c.op for c in step_program(step, kb)}
    assert ("screw" in ops) == (why is None)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *args], capture_output=True, text=True)


def test_cli_recognize_explain_and_json():
    out = cli("recognize", str(SCENES / "curved" / "bolt_waiting.yaml"),
              str(SCENES / "curved" / "bolt_in_unthreaded_hole.yaml"), "--explain")
    assert out.returncode == 0
    assert "mechanical-mate: fails (the manipulated surface is a bolt but the environment surface has no nut property)" in out.stdout
    out = cli("recognize", str(SCENES / "papers/000_bar/s0_parts_waiting.yaml"),
              str(SCENES / "papers/000_bar/s1_bar_across_bodies.yaml"), "--json")
    d = json.loads(out.stdout)
    assert d["models"] == ["s-to-d-curved"] and d["relation_after"] == "3d-d"
    assert [c["command"] for c in d["program"]][-2:] == ["release", "depart"]


def test_cli_run_writes_whole_files_or_none(tmp_path):
    out = cli("run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--out", str(tmp_path / "o"))
    assert out.returncode == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["program.json", "program.txt", "steps.json"]
    steps = json.loads((tmp_path / "o" / "steps.json").read_text())["steps"]
    assert [s["models"] for s in steps] == [["s-to-a"], ["s-to-a", "a-to-c"], ["s-to-e"]]
    # a demonstration whose second step moves nothing: refused, nothing written
    import shutil

    for name in ("s0_parts_waiting.yaml", "s1_castle_on_table.yaml"):
        shutil.copy(SCENES / "papers/001_castle" / name, tmp_path / name)
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: demonstration\nstates:\n  - {scene: s0_parts_waiting.yaml}\n"
                   "  - {scene: s1_castle_on_table.yaml}\n  - {scene: s1_castle_on_table.yaml}\n")
    out = cli("run", str(bad), "--out", str(tmp_path / "none"))
    assert out.returncode == 4 and "step 2" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "none").exists() or not any((tmp_path / "none").iterdir())


def test_grasp_sweep_skips_blocked_grasps(tmp_path, kb):
    from apo_kb import NoFreeGraspError
    from apo_kb.robot.grasp import choose_grasp
    from apo_kb import load_scene

    def scene(grasps, hand=None):
        text = ("kind: scene\nmanipulated: block\n" + (f"hand: {{position: {hand}}}\n" if hand else "") +
                "objects:\n"
                "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n"
                "  - {id: wall, fixed: true, shape: {box: {size: [20, 400, 100]}}, pose: {position: [-30, 0, 50]}}\n"
                "  - id: block\n    shape: {box: {size: [40, 40, 40]}}\n    pose: {position: [0, 0, 20]}\n"
                f"    grasps: {grasps}\n")
        (tmp_path / "s.yaml").write_text(text)
        return load_scene(tmp_path / "s.yaml", kb=kb)

    x = "{name: side-x, position: [0, 0, 0], approach: [0, 0, 1], closing: [1, 0, 0], opening: 50}"
    y = "{name: top-y, position: [0, 0, 10], approach: [0, 0, 1], closing: [0, 1, 0], opening: 50}"
    final, ap = [0, 0, 20], [0, 0, 60]
    w = scene(f"[{x}, {y}]", hand=[0, 0, 20])  # the hand is nearest side-x
    g, report = choose_grasp(w, "block", final, ap, hand=w.hand)
    assert g.name == "top-y" and report == [("side-x", ["wall"], [], (), False, ""), ("top-y", [], [], (), False, "")]
    with pytest.raises(NoFreeGraspError, match=r"no free grasp for block: grasp side-x is blocked by wall"):
        choose_grasp(scene(f"[{x}]"), "block", final, ap)
    with pytest.raises(NoFreeGraspError, match="block has no grasp points"):
        choose_grasp(scene("[]"), "block", final, ap)


def _turned_block(tmp_path, kb, grasps):
    """A 40 mm block on the table, turned 30 degrees about z, with ``grasps``
    (YAML flow text), nothing else near."""
    from apo_kb import load_scene

    (tmp_path / "s.yaml").write_text(
        "kind: scene\nmanipulated: block\nobjects:\n"
        "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n"
        "  - id: block\n    shape: {box: {size: [40, 40, 40]}}\n    pose: {position: [0, 0, 20], rpy: [0, 0, 30]}\n"
        f"    grasps: {grasps}\n")
    return load_scene(tmp_path / "s.yaml", kb=kb)


@pytest.mark.parametrize("grasp, missed", [
    # the grasp point 5 mm beside the block's +x face: the +x finger closes on air
    ("{name: beside, position: [25, 0, 10], approach: [0, 0, 1], closing: [1, 0, 0], opening: 30}", r"\+x finger misses"),
    # 30 mm above a block 40 high lying low: both fingers close over it
    ("{name: above, position: [0, 0, 50], approach: [0, 0, 1], closing: [0, 1, 0], opening: 60}",
     r"\+x and -x fingers miss"),
])
def test_a_grasp_whose_fingers_close_on_nothing_is_not_taken(tmp_path, kb, grasp, missed):
    # the sweep is free (nothing near), so only the fingers' strokes tell it
    from apo_kb import NoFreeGraspError
    from apo_kb.robot.grasp import choose_grasp

    good = "{name: top-y, position: [0, 0, 10], approach: [0, 0, 1], closing: [0, 1, 0], opening: 50}"

    def scene(grasps):
        return _turned_block(tmp_path, kb, grasps)

    with pytest.raises(NoFreeGraspError, match=rf"no free grasp for block: grasp \w+ closes on nothing: its {missed} the part"):
        choose_grasp(scene(f"[{grasp}]"), "block", [0, 0, 20], [0, 0, 60])
    g, report = choose_grasp(scene(f"[{grasp}, {good}]"), "block", [0, 0, 20], [0, 0, 60])
    assert g.name == "top-y" and report[0].missed and not report[1].missed


@pytest.mark.parametrize("opening, refused", [(30, True), (39.5, True), (40.5, False), (60, False)])
def test_a_grasp_opening_narrower_than_the_part_is_not_taken(tmp_path, kb, opening, refused):
    # fingers along the block's x, which is 40 mm across: opened to less, they
    # come down into the block itself (nothing else is near to block them)
    from apo_kb import NoFreeGraspError
    from apo_kb.robot.grasp import choose_grasp

    narrow = f"{{name: narrow, position: [0, 0, 10], approach: [0, 0, 1], closing: [1, 0, 0], opening: {opening}}}"
    good = "{name: top-y, position: [0, 0, 10], approach: [0, 0, 1], closing: [0, 1, 0], opening: 50}"

    def scene(grasps):
        return _turned_block(tmp_path, kb, grasps)

    g, report = choose_grasp(scene(f"[{narrow}, {good}]"), "block", [0, 0, 20], [0, 0, 60])
    assert g.name == ("top-y" if refused else "narrow") and report[0].cuts_part is refused
    if refused:
        with pytest.raises(NoFreeGraspError, match=r"no free grasp for block: grasp narrow cuts into the part: "
                                                    r"the open gripper comes down through it"):
            choose_grasp(scene(f"[{narrow}]"), "block", [0, 0, 20], [0, 0, 60])


def test_grasp_choice_prefers_a_grasp_with_room(tmp_path, kb):
    # side-x's outer finger face is at x = -33 (opening 50, fingers 8 thick); a wall
    # below the palm with its face at -33.5 leaves it 0.5 mm: side-x is free but
    # tight, so top-y is taken although the hand is nearer side-x; alone, side-x is.
    from apo_kb import load_scene
    from apo_kb.robot.grasp import choose_grasp

    def scene(grasps):
        (tmp_path / "s.yaml").write_text(
            "kind: scene\nmanipulated: block\nhand: {position: [0, 0, 20]}\nobjects:\n"
            "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n"
            "  - {id: wall, fixed: true, shape: {box: {size: [20, 400, 60]}}, pose: {position: [-43.5, 0, 30]}}\n"
            "  - id: block\n    shape: {box: {size: [40, 40, 40]}}\n    pose: {position: [0, 0, 20]}\n"
            f"    grasps: {grasps}\n")
        return load_scene(tmp_path / "s.yaml", kb=kb)

    x = "{name: side-x, position: [0, 0, 0], approach: [0, 0, 1], closing: [1, 0, 0], opening: 50}"
    y = "{name: top-y, position: [0, 0, 10], approach: [0, 0, 1], closing: [0, 1, 0], opening: 50}"
    w = scene(f"[{x}, {y}]")
    g, report = choose_grasp(w, "block", [0, 0, 20], [0, 0, 60], hand=w.hand)
    assert g.name == "top-y"
    assert report == [("side-x", [], ["wall"], (), False, ""), ("top-y", [], [], (), False, "")]
    w = scene(f"[{x}]")
    assert choose_grasp(w, "block", [0, 0, 20], [0, 0, 60], hand=w.hand)[0].name == "side-x"


def test_cleanup_corrects_noisy_poses(kb):
    """A bar observed 0.6 mm off its cradles' axis and a block 0.7 mm above the table
    are put back, and each correction is reported."""
    from apo_kb import load_scene

    before = load_scene(SCENES / "papers/000_bar/s0_parts_waiting.yaml", kb=kb)
    after = load_scene(SCENES / "papers/000_bar/s1_bar_across_bodies.yaml", kb=kb)
    t = after.objects["bar"].object2world.copy()
    t[:3, 3] += [0.0, 0.4, 0.45]
    after.objects["bar"].object2world = t
    step = recognize(before, after, kb=kb)
    c = step.cleanup
    assert [i.kind for i in c.items] == ["PC-NC coaxial", "PC-NC coaxial"]
    np.testing.assert_allclose(c.translation, [0.0, -0.4, -0.45], atol=1e-6)
    np.testing.assert_allclose(step.arcs[0].slots["NP"], [0, 0, 40], atol=1e-6)


def test_recognize_sequence_library_call(kb):
    from apo_kb import recognize_sequence

    steps = recognize_sequence(SCENES / "papers/001_castle/demonstration.yaml", kb=kb)
    assert [s.manipulated for s in steps] == ["castle", "block", "stick"]
    with pytest.raises(Exception, match="step 1 .* is not recognised: no movable object moved"):
        recognize_sequence([SCENES / "papers/001_castle/s1_castle_on_table.yaml"] * 2, kb=kb)


def test_program_json_matches_its_schema(tmp_path):
    import jsonschema

    from apo_kb.files.schema import load_schema

    out = cli("run", str(SCENES / "papers/000_bar/demonstration.yaml"), "--out", str(tmp_path))
    assert out.returncode == 0
    doc = json.loads((tmp_path / "program.json").read_text())
    jsonschema.Draft202012Validator(load_schema("program")).validate(doc)
    ops = [c["command"] for s in doc["steps"] for c in s["commands"]]
    assert {"move", "approach", "move-to-contact", "grasp", "release", "depart", "hold", "screw"} <= set(ops)


def test_a_transition_no_model_covers(kb):
    """A block ending enclosed (3d-i): the tree has no path there; one clear error."""
    from apo_kb import NoFreeGraspError, NoTaskModelError, RecognitionError
    from apo_kb import load_scene

    after = load_scene(SCENES / "relations" / "3d-i_enclosed.yaml", kb=kb)
    before = load_scene(SCENES / "relations" / "3d-i_enclosed.yaml", kb=kb)
    t = before.objects["block"].object2world.copy()
    t[:3, 3] = [150, 0, 20]
    before.objects["block"].object2world = t
    with pytest.raises(NoTaskModelError, match="no task model covers the step of block from 3d-s to 3d-i"):
        recognize(before, after, kb=kb)


def test_named_object_that_did_not_move(kb):
    from apo_kb import NoFreeGraspError, NoTaskModelError, RecognitionError
    from apo_kb import load_scene

    before = load_scene(SCENES / "papers/001_castle/s1_castle_on_table.yaml", kb=kb)
    after = load_scene(SCENES / "papers/001_castle/s2_block_against_castle.yaml", kb=kb)
    with pytest.raises(RecognitionError, match="names castle as the manipulated object, but block is the object that moved"):
        recognize(before, after, kb=kb, manipulated="castle")


@pytest.mark.parametrize("turn_deg", [0.03, 0.08, 0.3])
def test_cleanup_leaves_the_free_direction_alone(kb, turn_deg):
    """The head on the bar, observed a fraction of a degree turned: its face
    and its cradle agree to 0.02 mm, and nothing pins it along the bar, so the
    clean-up must not slide it along the bar (it slid 60 mm once)."""
    from apo_kb import load_scene
    from apo_kb.geometry.poses import matrix_about_axis

    before = load_scene(SCENES / "papers/000_bar/s2_bolt_into_body.yaml", kb=kb)
    after = load_scene(SCENES / "papers/000_bar/s3_head_onto_body.yaml", kb=kb)
    for name in ("bar", "head"):   # the bar's axis observed off too
        t = after.objects[name].object2world.copy()
        t[:3, :3] = matrix_about_axis((0, 1, 1), turn_deg) @ t[:3, :3]
        t[:3, 3] += [0.0, 0.0, 0.02 if name == "head" else 0.0]
        after.objects[name].object2world = t
    step = recognize(before, after, kb=kb, manipulated="head")
    assert abs(step.cleanup.translation[0]) < 0.05
    assert -0.2 < step.cleanup.translation[2] < 0.0   # down onto the body, by a fraction of a mm
