"""apo-kb validate on broken copies of the shipped knowledge: one located message each."""

import re
import subprocess
import sys

import pytest

from apo_kb import validate

from helpers import edit

PLANAR = "task_models/planar.yaml"
MACROS = "task_models/macros.yaml"
MECH = "task_models/mechanical.yaml"
MATING = "surface_rules/mating_table.yaml"
PROPS = "surface_rules/mechanical_properties.yaml"
CURVED = "task_models/curved.yaml"


def run_validate(folder):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", "validate", "--no-builtin", str(folder)],
                          capture_output=True, text=True)


def test_shipped_knowledge_has_no_problems():
    assert validate() == []


def problems(folder):
    return [str(p) for p in validate([folder], builtin=False)]


BREAKAGES = [
    # (file, old, new, expected message regex, text on the line the message names)
    (PLANAR, "formula: NP + AD * AN", "formula: \"__import__('os').system('touch PWNED')\"",
     r"formula .*expected a call of a named function; found attribute access", "PWNED"),
    (PLANAR, "    macro: insert-between\n", "    macro: insert-between\n    macr0: x\n",
     r"unknown field 'macr0' in models\[1\]; expected one of: .*\(did you mean 'macro'\?\)", "macr0"),
    (PLANAR, "  - id: s-to-b\n", "  - id: s-to-b\n    from: [3d-s\n",
     r"expected valid YAML; found a syntax error", None),
    (PLANAR, "macro: insert-into", "macro: insert-onto",
     r"unknown macro 'insert-onto' in task model 's-to-e'; expected one of detach, grasp", "- id: s-to-e\n"),
    (MACROS, "- {command: hold, at: HP}", "- {command: hodl, at: HP}",
     r"unknown primitive command 'hodl' in macro 'screw-into'", "hodl"),
    (MACROS, "{command: move-to-contact, to: ST, along: -AN}", "{command: move-to-contact, to: ST, along: -AN, speed: 3}",
     r"unknown argument 'speed' for command 'move-to-contact'; expected to, along, keep", "speed"),
    # keep is optional (a guarded move that keeps no contact); along is not
    (MACROS, "{command: move-to-contact, to: ST, along: -AN}", "{command: move-to-contact, to: ST}",
     r"missing argument 'along' for command 'move-to-contact' in macro 'screw-into'", "{command: move-to-contact, to: ST}"),
    (MACROS, "keep: -KN}", "keep: 2}",
     r"argument 'keep' of 'move-to-contact' must be a vector; with the slots of task model 'a-to-c', '2' is a scalar",
     "keep: 2}"),
    (MACROS, "            - {command: move, to: AP}", "            - {command: mvoe, to: AP}",
     r"unknown primitive command 'mvoe' in macro 'insert-into' \(step 3's recovery step 1\)", "mvoe"),
    (MACROS, "            - {command: move, to: AP}", "            - {command: move, to: XP}",
     r"symbol 'XP' is not a parameter of the macro; declared: NP, NR, AN, AP", "XP"),
    (MACROS, "          attempts: 1\n", "          attempts: 0\n",
     r"expected macros\[\d+\]\.steps\[2\]\.on_failure\.attempts >= 1; found 0", "attempts: 0"),
    ("task_models/step_skeleton.yaml", "        - {command: move, to: GP + GD * GN}",
     "        - {command: move, to: GP + GD * GX}",
     r"symbol 'GX' is not a parameter of the macro; declared: GP, GN, GD", "GX"),
    ("task_models/step_skeleton.yaml", "        - {command: release}", "        - {command: relaese}",
     r"unknown primitive command 'relaese' in the recovery of skeleton section 'grasp'", "relaese"),
    (MECH, "formula: DE / PI", "formula: DE * AN",
     r"slot TN is a scalar but its formula 'DE \* AN' is a vector", "formula: DE * AN"),
    (MECH, "observe: thread-pitch", "observe: thread-pich",
     r"unknown observable 'thread-pich' in slot PI", "thread-pich"),
    (MECH, "mate: bolt-nut, contact: thread}", "mate: bolt-nutt, contact: thread}",
     r"unknown mate 'bolt-nutt' in task model 's-to-e-bolt-nut'", "- id: s-to-e-bolt-nut"),
    (PLANAR, "    from: 3d-s\n    to: 3d-a\n", "    from: 3d-s\n    to: 3d-z\n",
     r"expected models\[0\]\.to to be one of 3d-s, 3d-a", "to: 3d-z"),
    (MATING, "  - {manipulated: PL, environment: PC, contact: plain}\n", "",
     r"the mating table lacks the pair PL-PC", None),
    (PROPS, "between: [bolt, nut]", "between: [bolt, nutt]",
     r"unknown mechanical property 'nutt' in mate 'bolt-nut'", None),
    (PROPS, "distance: a_module * (a_teeth + b_teeth) / 2", "distance: a_module * (a_teeth + c_teeth) / 2",
     r"unknown symbol 'c_teeth'.*a_module", "c_teeth"),
    (PROPS, "distance: a_module * (a_teeth + b_teeth) / 2", "distance: \"__import__('os').system('touch PWNED')\"",
     r"expected a call of a named function; found attribute access", "PWNED"),
    (PLANAR, "    to: 3d-h\n", "    to: 3d-g\n",
     r"the planar procedure tree lacks the arc 3d-e -> 3d-h", None),
    (CURVED, "- {test: mating-pair, contact: pair}", "- {test: mating-pair, contact: piar}",
     r"contact variable 'piar' of task model 's-to-c-curved' is named by one condition only", "- id: s-to-c-curved"),
    (CURVED, "- {test: made-at-once}", "- {test: made-at-once, contact: pair}",
     r"condition 'made-at-once' of task model 's-to-c-at-once' speaks of the whole step; it takes no contact "
     r"variable, found contact: 'pair'", "- id: s-to-c-at-once"),
]


@pytest.mark.parametrize("file, old, new, match, at", BREAKAGES,
                         ids=[b[3][:40] for b in BREAKAGES])
def test_each_breakage_gives_one_located_message(kb_copy, file, old, new, match, at):
    import re

    edit(kb_copy / file, old, new)
    found = problems(kb_copy)
    hits = [p for p in found if re.search(match, p)]
    assert len(hits) == 1, found
    if at is not None:
        text = (kb_copy / file).read_text()
        line = text[:text.index(at)].count("\n") + 1
        assert hits[0].startswith(f"{kb_copy / file}:{line}:"), hits[0]
    else:
        assert re.match(rf"{re.escape(str(kb_copy / file))}:\d+:\d+: ", hits[0]), hits[0]


def test_cli_validate_exit_status_and_no_traceback(kb_copy):
    edit(kb_copy / PLANAR, "formula: NP + AD * AN", "formula: \"__import__('os').system('touch PWNED')\"")
    out = run_validate(kb_copy)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr + out.stdout
    text = (kb_copy / PLANAR).read_text()
    line = text[:text.index("PWNED")].count("\n") + 1
    assert f"{kb_copy / PLANAR}:{line}:" in out.stdout
    assert out.stderr.strip() == "1 problem(s)"  # the problems are the output, the count the verdict
    assert not (kb_copy / "PWNED").exists()


def test_all_problems_in_one_run(kb_copy):
    edit(kb_copy / PLANAR, "macro: insert-into", "macro: insert-onto")
    edit(kb_copy / MECH, "observe: thread-pitch", "observe: thread-pich")
    edit(kb_copy / MACROS, "- {command: hold, at: HP}", "- {command: hodl, at: HP}")
    found = problems(kb_copy)
    assert any("insert-onto" in p for p in found)
    assert any("thread-pich" in p for p in found)
    assert any("hodl" in p for p in found)


def test_same_conditions_need_different_priorities(kb_copy):
    edit(kb_copy / MECH, "    priority: 20\n    description: screw a bolt into a threaded hole",
         "    priority: 10\n    description: screw a bolt into a threaded hole")
    # give s-to-h-curved the bolt-nut conditions: same transition, conditions, priority
    text = (kb_copy / "task_models/curved.yaml").read_text()
    text = text.replace("    description: seat a ball in a socket of its radius\n    conditions: *curved_conditions",
                        "    description: seat a ball in a socket of its radius\n    conditions:\n"
                        "      - {test: surface-pair, manipulated: [PC], environment: [NC], contact: thread}\n"
                        "      - {test: equal-curvature, contact: thread}\n"
                        "      - {test: mechanical-mate, mate: bolt-nut, contact: thread}")
    (kb_copy / "task_models/curved.yaml").write_text(text)
    found = problems(kb_copy)
    assert any("both go from 3d-s to 3d-h with the same conditions and priority 10" in p for p in found), found


def test_formula_cycle_is_found(kb_copy):
    edit(kb_copy / MECH, "formula: NP + DE * AN", "formula: NP + TN * AN")
    edit(kb_copy / MECH, "formula: DE / PI", "formula: norm(ST) / PI")
    found = problems(kb_copy)
    assert any("depend on each other in a cycle" in p for p in found), found


def test_list_checks_documents_every_check():
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "validate", "--list-checks"],
                         capture_output=True, text=True, check=True)
    from apo_kb.knowledge.checks import CHECKS

    for cid in CHECKS:
        assert cid in out.stdout


def test_broken_copy_of_one_file_on_top_of_the_shipped_knowledge(tmp_path):
    """The copy's models replace the shipped ones, so only the real problem shows."""
    from apo_kb.files.knowledge_files import builtin_dirs

    src = builtin_dirs()[0] / "planar.yaml"
    copy = tmp_path / "planar.yaml"
    copy.write_text(src.read_text().replace("macro: insert-into", "macro: insert-onto"))
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "validate", str(copy)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 1 and out.stderr.strip() == "1 problem(s)"
    assert lines[0].startswith(f"{copy}:") and "unknown macro 'insert-onto'" in lines[0]


def test_user_definitions_replace_shipped_ones(tmp_path):
    from apo_kb import load_kb
    from apo_kb.files.knowledge_files import builtin_dirs

    mine = tmp_path / "mine"
    mine.mkdir()
    text = (builtin_dirs()[0] / "planar.yaml").read_text()
    (mine / "planar.yaml").write_text(text.replace("description: translate toward the contact face",
                                                   "description: my own s-to-a"))
    table = (builtin_dirs()[1] / "mating_table.yaml").read_text()
    (mine / "mating.yaml").write_text(table.replace("note: a ball in a half pipe of its radius",
                                                    "note: mine"))
    kb = load_kb([mine], use_cache=False)
    assert kb.model("s-to-a").description.startswith("my own s-to-a")
    assert kb.model("s-to-a").where.file == str(mine / "planar.yaml")
    assert kb.mating.entry("PE", "NC").note == "mine"


def test_two_user_files_with_one_id_clash(tmp_path):
    from apo_kb.files.knowledge_files import builtin_dirs

    mine = tmp_path / "mine"
    mine.mkdir()
    text = (builtin_dirs()[0] / "global.yaml").read_text()
    (mine / "a.yaml").write_text(text)
    (mine / "b.yaml").write_text(text)
    found = problems(mine)
    assert any(re.search(r"b.yaml:\d+:\d+: expected each task model id once; found 'a-to-s' again "
                         r"\(first at .*a.yaml:\d+:\d+\)", p) for p in found), found
