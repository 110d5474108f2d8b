"""Programs follow the step skeleton of the knowledge; text forms come from the primitives."""

import json

import pytest

from apo_kb import load_kb, recognize, commands_json, render_text, step_program
from apo_kb.cli import main
from helpers import SCENES, edit

BAR = SCENES / "papers" / "000_bar"


@pytest.fixture(scope="module")
def bar_step():
    kb = load_kb()
    return kb, recognize(BAR / "s0_parts_waiting.yaml", BAR / "s1_bar_across_bodies.yaml", kb=kb)


def test_sections_follow_the_skeleton(bar_step):
    kb, step = bar_step
    sections = list(dict.fromkeys(c.section for c in step_program(step, kb)))
    want = [s.id if not s.is_arcs else None for s in kb.skeleton.sections]
    assert sections == [x if x is not None else "s-to-d-curved" for x in want]


def test_text_forms_come_from_the_primitives(bar_step, kb_copy):
    kb, step = bar_step
    text = render_text(step_program(step, kb), kb)
    assert "MOVES (1, (" in text and "CLOSE (1)" in text and "-0.000" not in text
    edit(kb_copy / "task_models" / "macros.yaml", 'text: "CLOSE (1)"', 'text: "GRIP ({tcp}), {force_n}"')
    mine = load_kb([kb_copy], builtin=False, use_cache=False)
    step2 = recognize(BAR / "s0_parts_waiting.yaml", BAR / "s1_bar_across_bodies.yaml", kb=mine)
    text2 = render_text(step_program(step2, mine), mine)
    assert "GRIP (400.000, 0.000, 8.000), 70.000" in text2 and "CLOSE (1)" not in text2


def test_a_skeleton_without_the_detach_is_a_yaml_edit(kb_copy):
    edit(kb_copy / "task_models" / "step_skeleton.yaml", "  - id: a-to-s\n    model: a-to-s\n", "")
    mine = load_kb([kb_copy], builtin=False, use_cache=False)
    step = recognize(BAR / "s0_parts_waiting.yaml", BAR / "s1_bar_across_bodies.yaml", kb=mine)
    assert "a-to-s" not in {c.section for c in step_program(step, mine)}


def test_an_unknown_text_field_is_a_located_validation_error(kb_copy, capsys):
    macros = kb_copy / "task_models" / "macros.yaml"
    edit(macros, 'text: "CLOSE (1)"', 'text: "CLOSE ({force})"')
    assert main(["validate", "--no-builtin", str(kb_copy)]) == 2
    out = capsys.readouterr().out
    assert f"{macros}:" in out and "text form of primitive 'grasp': unknown field {force}" in out


def test_json_program_carries_every_argument(bar_step):
    kb, step = bar_step
    cmds = commands_json(step_program(step, kb))
    depart = next(c for c in cmds if c["command"] == "depart")
    assert depart["distance"] == 30.0 and depart["direction"] == [0.0, 0.0, 1.0] and depart["carried"]
    guard = next(c for c in cmds if c["command"] == "move-to-contact")
    assert guard["stop_force_n"] == 10.0 and guard["max_travel"] == pytest.approx(28.0 + 5.0)
    assert set(guard["tcp"]) == {"position", "quaternion_wxyz", "rpy_deg"}
    json.dumps(cmds)


@pytest.mark.parametrize("demo, opening", [("000_bar", {"bar": 30.0, "bolt": 20.0}),
                                           ("001_castle", {"castle": 80.0, "block": 60.0, "stick": 30.0})])
def test_every_release_opens_the_fingers_to_the_grasps_width(demo, opening):
    # the width the path checks assumed: a hand that opens wider than its grasp
    # can land a finger on a neighbour (the bar beside 000's bolt head)
    from apo_kb import recognize_sequence
    kb = load_kb()
    for step in recognize_sequence(SCENES / "papers" / demo / "demonstration.yaml", kb=kb):
        if step.manipulated not in opening:
            continue
        program = step_program(step, kb)
        releases = [c for c in commands_json(program) if c["command"] == "release"]
        assert releases and {c["opening"] for c in releases} == {opening[step.manipulated]}
        assert f"OPEN (1, {opening[step.manipulated]:.3f})" in render_text(program, kb)


TUTORIAL = SCENES.parent / "docs" / "tutorial"


def _press_kb(tmp_path, text, step):
    kb = tmp_path / "kb"
    import shutil
    shutil.copytree(TUTORIAL / "my_kb", kb)
    press = kb / "task_models" / "press.yaml"
    edit(press, 'text: "PRESSES (1, ({along}), {force})"', f'text: "{text}"')
    edit(press, "      - {name: along, type: vector, description: direction of the push}",
         "      - {name: to, type: vector, description: where the push ends}\n"
         "      - {name: along, type: vector, description: direction of the push}")
    edit(press, "- {command: press, along: -AN, force: PF}", step)
    return kb


def test_a_primitive_with_a_target_keeps_its_other_arguments(tmp_path):
    """A press that ends where the approach ended, with a force limit: the
    command stays, and its force and direction are written."""
    kb = load_kb([_press_kb(tmp_path, "PRESSES (1, ({tcp}), ({along}), {force})",
                            "- {command: press, to: NP, along: -AN, force: PF}")])
    from apo_kb import recognize_sequence
    steps = recognize_sequence(TUTORIAL / "keyed_shaft" / "demonstration.yaml", kb=kb)
    cmds = step_program(steps[0], kb)
    press = [c for c in cmds if c.op == "press"]
    assert len(press) == 1 and press[0].args["force"] == 40.0
    assert "PRESSES (1, (0.000, 0.000, 43.000), (0.000, 0.000, -1.000), 40.000)" in render_text(cmds, kb)


def test_a_field_a_command_lacks_is_an_error_not_an_empty_place(tmp_path):
    kb = load_kb([_press_kb(tmp_path, "PRESSES (1, ({tcp}), {distance})",
                            "- {command: press, to: NP, along: -AN, force: PF}")])
    from apo_kb import KnowledgeError, recognize_sequence
    steps = recognize_sequence(TUTORIAL / "keyed_shaft" / "demonstration.yaml", kb=kb)
    with pytest.raises(KnowledgeError, match=r"press.yaml:\d+:\d+: text form of primitive 'press': its command has "
                                             r"no field \{distance\} here; it has .*\{force\}"):
        render_text(step_program(steps[0], kb), kb)


@pytest.mark.parametrize("text", ["-- forged section", "", "moves (1)"])
def test_a_text_form_is_a_command_line(kb_copy, capsys, text):
    edit(kb_copy / "task_models" / "macros.yaml", 'text: "CLOSE (1)"', f'text: "{text}"')
    assert main(["validate", "--no-builtin", str(kb_copy)]) == 2
    assert "text form of primitive 'grasp': expected a command word in capitals first" in capsys.readouterr().out


def test_the_documented_text_fields_are_the_fields():
    from apo_kb.knowledge.model import TEXT_FIELDS
    page = (SCENES.parent / "docs" / "knowledge-base.md").read_text()
    assert all(f"`{{{f}}}`" in page for f in TEXT_FIELDS)
    kb = load_kb()
    assert all(f"`{p.text}`" in page for p in kb.primitives.values() if p.text)
