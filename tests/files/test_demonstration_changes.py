"""Demonstrations written as changes of state: the same worlds and programs as
scene files give, unchanged objects shared, every mistake located."""

import numpy as np
import pytest

from apo_kb import InputError, load_demonstration, load_kb, recognize_sequence, render_text, step_program
from helpers import SCENES, as_changes


def _programs(states, kb):
    return [render_text(step_program(s, kb), kb) for s in recognize_sequence(states, kb)]


@pytest.mark.parametrize("demo", ["papers/000_assembly/demonstration.yaml", "papers/001_castle/demonstration.yaml",
                                  "curved/nut_wrong_pitch.demonstration.yaml"])
def test_changes_give_the_scene_files_worlds_and_programs(tmp_path, demo):
    kb = load_kb()
    scenes = load_demonstration(SCENES / demo, kb)
    changes = load_demonstration(as_changes(SCENES / demo, tmp_path), kb)
    assert len(changes) == len(scenes)
    for a, b in zip(scenes, changes):
        assert list(a.objects) == list(b.objects) and a.manipulated == b.manipulated
        for k, o in a.objects.items():
            np.testing.assert_allclose(b.objects[k].object2world, o.object2world, atol=1e-12)
            assert repr(b.objects[k].grasps) == repr(o.grasps) and b.objects[k].fixed == o.fixed
    assert _programs(changes, kb) == _programs(scenes, kb)


def test_unchanged_objects_share_their_body_and_world_data(tmp_path):
    kb = load_kb()
    states = load_demonstration(as_changes(SCENES / "papers/000_assembly/demonstration.yaml", tmp_path), kb)
    first, second = states[0], states[1]
    verts = first.objects["head-1"].world_vertices  # computed once, in the first state
    assert second.objects["head-1"] is not first.objects["head-1"]  # each state's own objects
    assert second.objects["head-1"].world_vertices is verts
    solid = states[3].objects["nut-1"].solid  # computed in a later state: shared backwards too
    assert states[1].objects["nut-1"].solid is solid
    states[1].objects["nut-1"].object2world = np.eye(4)  # moving one copy ends the sharing
    assert states[1].objects["nut-1"].solid is not solid and states[2].objects["nut-1"].solid is solid
    assert second.objects["bar"].body is first.objects["bar"].body
    assert not np.allclose(second.objects["bar"].object2world, first.objects["bar"].object2world)


def test_objects_added_and_removed(tmp_path):
    (tmp_path / "first.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    (tmp_path / "d.yaml").write_text(
        "kind: demonstration\nstates:\n- {scene: first.yaml}\n"
        "- change: {move: [{id: bolt, pose: {position: [0, 0, 40]}}]}\n"
        "- change:\n    add: [{id: cap, shape: {box: {size: [20, 20, 5]}}, pose: {position: [300, 0, 2.5]}}]\n"
        "    remove: [bolt]\n")
    states = load_demonstration(tmp_path / "d.yaml")
    assert states[1].manipulated == "bolt"
    assert "bolt" not in states[2].objects and "cap" in states[2].objects
    assert states[2].manipulated is None


@pytest.mark.parametrize("states, match", [
    ("- change: {move: [{id: bolt, pose: {position: [0, 0, 40]}}]}\n- {scene: first.yaml}\n",
     r"d.yaml:3:\d+: expected the first state to be a scene file .*; found a change"),
    ("- {scene: first.yaml}\n- change: {move: [{id: blot, pose: {position: [0, 0, 40]}}]}\n",
     r"d.yaml:4:\d+: expected an object of the state before to move \(one of table, part-table, body, bolt\); "
     r"found 'blot'"),
    ("- {scene: first.yaml}\n- change: {remove: [nut]}\n",
     r"d.yaml:4:\d+: expected an object of the state before to remove .*; found 'nut'"),
    ("- {scene: first.yaml}\n- change: {add: [{id: body, shape: {box: {size: [1, 1, 1]}}}]}\n",
     r"d.yaml:4:\d+: expected a new object id to add; found 'body', which the state before has"),
    ("- {scene: first.yaml}\n- {scene: first.yaml, change: {remove: [bolt]}}\n",
     r"d.yaml:4:\d+: expected states\[1\] to have exactly one of 'scene' or 'change'; found both"),
    ("- {scene: first.yaml}\n- change: {}\n",
     r"d.yaml:4:\d+: expected states\[1\].change to have at least 1 field"),
    ("- {scene: first.yaml}\n- change: {move: [{id: bolt, pose: {position: [0, 0]}}]}\n",
     r"d.yaml:4:\d+: expected states\[1\].change.move\[0\].pose.position to have at least 3 item"),
    ("- {scene: first.yaml}\n- change: {move: [{id: bolt, pose: {position: [0, 0, 1], rpy_deg: [.nan, 0, 0]}}]}\n",
     r"d.yaml:4:\d+: "),
    ("- {scene: first.yaml}\n- change: {add: [{id: cap, shape: {box: {size: [0, 1, 1]}}}]}\n",
     r"d.yaml:4:\d+: .*size"),
])
def test_bad_changes_are_located(tmp_path, states, match):
    (tmp_path / "first.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    (tmp_path / "d.yaml").write_text("kind: demonstration\nstates:\n" + states)
    with pytest.raises(InputError, match=match):
        load_demonstration(tmp_path / "d.yaml")


def test_the_documented_example_loads(tmp_path):
    import re

    page = (SCENES.parent / "docs" / "world-model.md").read_text()
    section = page[page.index("## Demonstrations"):page.index("## Example scenes")]
    (block,) = re.findall(r"```yaml\n(.*?)```", section, flags=re.S)
    (tmp_path / "bolt_waiting.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    (tmp_path / "d.yaml").write_text(block)
    states = load_demonstration(tmp_path / "d.yaml")
    assert [s.manipulated for s in states[1:]] == ["bolt", None] and "cap" in states[2].objects


def test_parts_brought_in_are_not_the_steps_object(tmp_path):
    """A part that appears (brought in) while the named object moves is not
    moved by the step; unnamed, the step is ambiguous and says so."""
    (tmp_path / "first.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    cap = "{id: cap, shape: {box: {size: [20, 20, 5]}}, pose: {position: [330, 40, 2.5]}}"
    (tmp_path / "d.yaml").write_text(
        "kind: demonstration\nstates:\n- {scene: first.yaml}\n"
        f"- change: {{move: [{{id: bolt, pose: {{position: [0, 0, 40]}}}}], add: [{cap}]}}\n")
    (step,) = recognize_sequence(tmp_path / "d.yaml")
    assert step.manipulated == "bolt" and step.end.relation.name == "3d-h"
    from apo_kb import RecognitionError, recognize

    states = load_demonstration(tmp_path / "d.yaml")
    states[1].manipulated = None
    with pytest.raises(RecognitionError, match=r"found several that moved: bolt \(moved .*\); cap \(appears\)"):
        recognize(states[0], states[1])


def test_an_added_shape_over_the_geometry_budget_is_refused_before_it_is_built(tmp_path):
    (tmp_path / "first.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    (tmp_path / "d.yaml").write_text(
        "kind: demonstration\nstates:\n- {scene: first.yaml}\n"
        "- change: {add: [" + ", ".join(f"{{id: ball-{k}, shape: {{sphere: {{radius: 5, segments: 1024}}}}}}"
                                        for k in range(4)) + "]}\n")
    with pytest.raises(InputError, match=r"d.yaml:4:\d+: expected at most \d+ triangles in a state \(the geometry "
                                         r"budget\); with 'ball-3' this one would have about \d+"):
        load_demonstration(tmp_path / "d.yaml")


def test_a_demonstration_that_grows_as_the_square_is_refused(tmp_path, monkeypatch):
    """States that each add an object hold the square of their number over
    the whole demonstration: past the limit, one located error."""
    from apo_kb.files import scene_files

    monkeypatch.setattr(scene_files, "MAX_OBJECT_STATES", 60)
    (tmp_path / "first.yaml").write_text((SCENES / "curved/bolt_waiting.yaml").read_text())
    states = "".join(f"- change: {{add: [{{id: p{k}, shape: {{box: {{size: [1, 1, 1]}}}}, "
                     f"pose: {{position: [{2 * k}, 150, 0.5]}}}}]}}\n" for k in range(20))
    (tmp_path / "d.yaml").write_text("kind: demonstration\nstates:\n- {scene: first.yaml}\n" + states)
    with pytest.raises(InputError, match=r"d.yaml:\d+:\d+: expected at most 60 objects over all states of a "
                                         r"demonstration; the states before this one hold \d+"):
        load_demonstration(tmp_path / "d.yaml")
