"""Programs of steps the built-in demonstrations do not have: a part taken from
the table into each example scene of rims, edges, round surfaces and sloping
faces, executed by the contract executor (tests/contract_executor.py), which
knows only the contract's documented meaning. Every guarded move has to end in
contact, the part where it was observed, nothing cut into."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import load_demonstration, load_kb, load_scene, recognize_sequence, step_program
from apo_kb.errors import NoFreeGraspError
from apo_kb.facade import _recognise_executed
from apo_kb.files.scene_files import example_scenes_dir
from apo_kb.robot.collisions import gripper_parts
from apo_kb.robot.renderers import program_json
from contract_executor import ContractExecutor
from held_out import demonstration_of

KB = load_kb()
SCENES = example_scenes_dir()


def executed(demo):
    steps = recognize_sequence(demo, kb=KB)
    doc = json.loads(json.dumps(program_json(steps, [step_program(s, KB) for s in steps], KB.gripper(),
                                             steps[0].after.unit)))
    (s, st), = zip(steps, doc["steps"])
    env = [(o.id, o.world_vertices, o.body.triangles) for o in s.after.objects.values() if o.id != s.manipulated]
    opening = next(c["opening"] for c in st["commands"] if c["command"] == "release")
    parts = [c * np.array([1.0, -1.0, -1.0]) for c in gripper_parts(KB.gripper(), opening)]
    m = s.after.objects[s.manipulated]
    return s, ContractExecutor((m.body.vertices, m.body.triangles), env, parts).run(st)


# (scene, the models recognised): rims, edges and round surfaces touching at
# once go in one move; faces, and a contact that comes after the others, by
# the planar route, each later move sliding on what the earlier ones made.
CASES = [
    ("curved/ball_in_ring.yaml", ["s-to-f-at-once"]),
    ("curved/ball_on_hole_rim.yaml", ["s-to-f-at-once"]),
    ("curved/ball_on_square_hole.yaml", ["s-to-f-at-once"]),
    ("curved/bar_on_cradle_rims.yaml", ["s-to-c-at-once"]),
    # the bar is 120 mm long: the grasp closing along it opens only 80, so the one across it is taken
    ("curved/bar_in_pulley_groove.yaml", ["s-to-d-curved"]),
    ("curved/ball_against_step.yaml", ["s-to-c-at-once"]),
    ("polyhedra/tilted_block_against_wall.yaml", ["s-to-c-at-once"]),
    ("polyhedra/wedge_in_wide_v.yaml", ["s-to-a", "a-to-c"]),
    ("polyhedra/cube_on_its_corner.yaml", ["s-to-a"]),
    ("relations/3d-d_u_channel.yaml", ["s-to-b", "b-to-d"]),
    ("relations/3d-g_u_channel_end_stop.yaml", ["s-to-b", "b-to-d", "d-to-g"]),
    ("relations/3d-h_peg_in_blind_hole.yaml", ["s-to-e", "e-to-h"]),
]


@pytest.mark.parametrize("scene, models", CASES, ids=[c[0] for c in CASES])
def test_a_part_taken_into_the_scene_executes_as_observed(scene, models, tmp_path):
    step, r = executed(demonstration_of(SCENES / scene, tmp_path / "demo"))
    assert step.models == models
    assert r.guarded_without_contact == [], r.guarded_without_contact
    assert r.kept_not_felt == [], r.kept_not_felt
    assert r.inconsistent == []
    assert r.position_error <= 1.0 and r.angle_error_deg <= 1.0, r
    assert r.worst_penetration <= 0.5, (r.worst_penetration, r.worst_at)


def test_a_later_move_slides_on_the_faces_the_earlier_one_made(tmp_path):
    # The V's faces slope 30 degrees: along the second face's normal the part
    # would leave the first; the planar model slides on it instead.
    step = recognize_sequence(demonstration_of(SCENES / "polyhedra/wedge_in_wide_v.yaml", tmp_path / "d"),
                              kb=KB)[0]
    first, second = step.arcs
    kept = np.vstack([c.normals for c in first.new_contacts])
    an = np.asarray(second.slots["AN"], float)
    assert np.abs(kept @ an).max() < 1e-9
    assert float(np.vstack([c.normals for c in second.new_contacts]) @ an @ np.ones(1)) > 0.5


@pytest.mark.parametrize("scene, pressed", [("polyhedra/wedge_in_wide_v.yaml", {"a-to-c": (0, 0)}),
                                            ("relations/3d-g_u_channel_end_stop.yaml", {"b-to-d": None,
                                                                                         "d-to-g": (1, 0)})])
def test_a_slide_keeps_the_contacts_it_slides_on_where_one_press_keeps_them(scene, pressed, tmp_path):
    # pressed onto the first face of the V, or onto the channel's floor (the
    # kept contact: its arc, its number there); between two opposite walls no
    # one press keeps both, and the slide goes without
    from apo_kb.robot.program import KEEP_FORCE_SHARE
    step = recognize_sequence(demonstration_of(SCENES / scene, tmp_path / "d"), kb=KB)[0]
    program = step_program(step, KB)
    for section, kept in pressed.items():
        (c,) = [c for c in program if c.section == section and c.op == "move-to-contact"]
        if kept is None:
            assert "keep" not in c.args
            continue
        normals = step.arcs[kept[0]].new_contacts[kept[1]].normals
        assert np.allclose(normals @ c.args["keep"], -1.0, atol=1e-9)
        assert abs(float(c.args["keep"] @ c.args["direction"])) < 1e-9
        assert c.args["keep_force_n"] == pytest.approx(KEEP_FORCE_SHARE * KB.gripper().contact_force)


def test_a_plate_between_two_walls_is_drawn_out_upward(tmp_path):
    # 3d-b has no centre: the disassembly test draws the plate out along the
    # walls' plane, upward, and the step is the direct insert between them.
    text = (SCENES / "relations/3d-b_plate_in_slot.yaml").read_text().replace("position: [0, 0, 60]",
                                                                               "position: [0, 0, 80]")
    (tmp_path / "plate_in_slot.yaml").write_text(text)
    step = recognize_sequence(demonstration_of(tmp_path / "plate_in_slot.yaml", tmp_path / "d"), kb=KB)[0]
    assert step.models == ["s-to-b"]
    assert np.allclose(step.decision.withdrawal, [0, 0, 1])


def test_an_executed_step_is_recognised_with_the_grasp_it_was_executed_with(tmp_path):
    demo = demonstration_of(SCENES / "curved/ball_on_bar.yaml", tmp_path / "d")
    step = recognize_sequence(demo, kb=KB)[0]
    # The ball pressed 0.1 mm lower into the table than observed: its grasp
    # would be blocked there, which says nothing of what the step did.
    text = (tmp_path / "d" / "s1.yaml").read_text()
    data = yaml.safe_load(text)
    # (at the ball's centre, from below: the palm comes up through the bar)
    blocked = {"name": "blocked", "position": [0, 0, 0.0], "approach": [0, 0, -1.0], "closing": [1.0, 0, 0],
               "opening": 30.0}
    for o in data["objects"]:
        if o["id"] == step.manipulated:
            o["grasps"] = [blocked]
    (tmp_path / "d" / "s1.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    after = load_scene(tmp_path / "d" / "s1.yaml", KB)
    with pytest.raises(NoFreeGraspError, match="grasp blocked is blocked by"):
        recognize_sequence([step.before, after], kb=KB)
    again = _recognise_executed(KB)(step.before, after, step.manipulated, step.grasp)
    assert again.grasp is step.grasp
    assert again.models == step.models and again.end.relation.name == step.end.relation.name


@pytest.fixture(scope="module")
def wedge(tmp_path_factory):
    return demonstration_of(SCENES / "polyhedra/wedge_in_wide_v.yaml", tmp_path_factory.mktemp("wedge") / "d")


@settings(max_examples=6)
@given(turn=st.floats(-180.0, 180.0), shift=st.tuples(st.floats(-30.0, 30.0), st.floats(-30.0, 30.0)))
def test_the_slide_s_press_turns_with_the_world(wedge, turn, shift):
    # the wedge's cell turned about the vertical and moved on the table: the
    # slide and its press are the same, in the turned frame
    from apo_kb.geometry.poses import matrix_from_rpy_deg
    states = load_demonstration(wedge, kb=KB)
    move = np.eye(4)
    move[:3, :3] = matrix_from_rpy_deg([0.0, 0.0, turn])
    move[:2, 3] = shift
    moved = [w.with_poses({oid: move @ o.object2world for oid, o in w.objects.items()}, manipulated=w.manipulated)
             for w in states]
    (base,), (turned,) = (recognize_sequence(s, kb=KB) for s in (states, moved))
    assert turned.models == base.models == ["s-to-a", "a-to-c"]
    (a,), (b,) = ([c for c in step_program(s, KB) if "keep" in c.args] for s in (base, turned))
    np.testing.assert_allclose(b.args["keep"], move[:3, :3] @ a.args["keep"], atol=1e-6)
    np.testing.assert_allclose(b.args["direction"], move[:3, :3] @ a.args["direction"], atol=1e-6)
