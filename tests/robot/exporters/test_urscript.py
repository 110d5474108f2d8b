"""URScript from the contract: every pose in metres and axis-angle, the gripper
as bound functions, guarded moves with their force and travel."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from lark import Lark
from lark.exceptions import LarkError

from apo_kb import UnknownNameError
from apo_kb.cli import main
from apo_kb.geometry.poses import matrix_from_rotvec, matrix_from_quaternion
from apo_kb.robot.exporters import EXPORTERS, export, export_files
from helpers import SCENES

#: the program's own moves, at the top level of apo_program (a recovery's are inside its loop)
POSE = re.compile(r"^  movel\(p\[([^\]]*)\]", re.M)


def program(tmp_path, demo="papers/001_castle/demonstration.yaml"):
    assert main(["run", str(SCENES / demo), "--out", str(tmp_path), "--export", "urscript"]) == 0
    return json.loads((tmp_path / "program.json").read_text()), (tmp_path / "program.urscript").read_text()


def test_poses_are_the_contracts_in_metres_and_axis_angle(tmp_path, capsys):
    doc, script = program(tmp_path)
    poses = [[float(x) for x in m.group(1).split(",")] for m in POSE.finditer(script)]
    assert poses and all(len(p) == 6 for p in poses)
    tcps = [c["tcp"] for s in doc["steps"] for c in s["commands"]
            if c["command"] in ("move", "approach", "depart") and c["tcp"]]
    for p, tcp in zip(poses[:5], tcps[:5]):
        np.testing.assert_allclose(p[:3], np.array(tcp["position"]) / 1000.0, atol=1e-6)
        np.testing.assert_allclose(matrix_from_rotvec(p[3:]), matrix_from_quaternion(tcp["quaternion_wxyz"]), atol=1e-6)
    for name in ("def apo_grasp(force):", "def apo_release(opening):", "def apo_guarded(direction, force, max_travel):"):
        assert name in script
    guarded = [c for s in doc["steps"] for c in s["commands"] if c["command"] == "move-to-contact"]
    # a slide that keeps the contacts made (the block along the table into the castle's side)
    assert script.count("apo_slide([") == sum("keep" in c for c in guarded) >= 1
    assert script.count("apo_guarded([") == sum("keep" not in c for c in guarded)
    assert script.rstrip().endswith("apo_program()")


def test_a_screw_becomes_a_helix_of_waypoints(tmp_path):
    doc, script = program(tmp_path, "papers/000_bar/demonstration.yaml")
    assert "# screw" in script and "pitch 1.25" in script


def test_printed_without_out_and_unknown_exporters(capsys):
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--export", "urscript"]) == 0
    assert capsys.readouterr().out.startswith("# apo-kb program, exported to URScript")
    assert "urscript" in EXPORTERS
    with pytest.raises(UnknownNameError, match="unknown exporter 'rapid'"):
        export("rapid", {})


def _one_call(tmp_path, demo, op, fn):
    """The program's one ``op`` command and the arguments of its one call of
    ``fn`` in the script, each a list of numbers (a pose's or a vector's) or a number."""
    doc, script = program(tmp_path, demo)
    (command,) = [c for s in doc["steps"] for c in s["commands"] if c["command"] == op]
    assert f"def {fn}(" in script
    (text,) = re.findall(rf"  {fn}\((.*)\)\n", script)
    args = [[float(x) for x in a.split(",")] if "," in a else float(a)
            for a in re.findall(r"p?\[([^\]]*)\]|([-\d.e]+)", text) for a in a if a]
    return command, args


def test_a_mesh_becomes_a_search_bound_to_the_tooth(tmp_path):
    """The gear's press into mesh: the TCP pose in metres, the press direction, a
    point of the axis, a sixteenth of a tooth a try and half a tooth each way."""
    mesh, (pose, direction, about, step, tries, force) = _one_call(tmp_path, "cad/gear_pair.demonstration.yaml",
                                                                   "mesh", "apo_mesh")
    np.testing.assert_allclose(pose[:3], np.array(mesh["tcp"]["position"]) / 1000.0, atol=1e-6)
    np.testing.assert_allclose(direction, mesh["direction"], atol=1e-6)
    np.testing.assert_allclose(about, np.array(mesh["about"]) / 1000.0, atol=1e-6)
    assert step * tries == pytest.approx(np.pi / 24, rel=1e-4)   # half a tooth of 24
    assert force == mesh["stop_force_n"]


def test_a_snap_becomes_a_press_with_its_limit_and_seat(tmp_path):
    snap, (pose, direction, limit, seat, travel) = _one_call(tmp_path, "snap/plug.demonstration.yaml",
                                                             "snap", "apo_snap")
    np.testing.assert_allclose(pose[:3], np.array(snap["tcp"]["position"]) / 1000.0, atol=1e-6)
    np.testing.assert_allclose(direction, snap["direction"], atol=1e-6)
    assert (limit, seat) == (snap["limit"], snap["stop_force_n"])
    assert travel == pytest.approx(snap["max_travel"] / 1000.0, abs=1e-6)


GRAMMAR = Lark((Path(__file__).parent / "urscript.lark").read_text(), parser="lalr")


@pytest.mark.parametrize("driver", ["log", "robotiq-2f", "digital-io"])
@pytest.mark.parametrize("demo", ["papers/001_castle/demonstration.yaml", "cad/gear_pair.demonstration.yaml",
                                  "snap/plug.demonstration.yaml", "revolute/knob.demonstration.yaml"])
def test_every_export_parses_as_urscript_with_its_gripper_driver(tmp_path, demo, driver):
    assert main(["run", str(SCENES / demo), "--out", str(tmp_path), "--export", "urscript",
                 "--gripper-driver", driver]) == 0
    doc = json.loads((tmp_path / "program.json").read_text())
    script = (tmp_path / "program.urscript").read_text()
    GRAMMAR.parse(script)
    calls = {"robotiq-2f": ("rq_close_and_wait()", "rq_move_and_wait_mm(opening * 1000)"),
             "digital-io": ("set_tool_digital_out(0, True)", "set_tool_digital_out(0, False)"),
             "log": ('textmsg("apo_grasp', 'textmsg("apo_release')}[driver]
    assert all(c in script for c in calls)
    openings = [c["opening"] / 1000.0 for s in doc["steps"] for c in s["commands"] if c["command"] == "release"]
    assert [float(x) for x in re.findall(r"^  apo_release\(([-\d.]+)\)\n", script, re.M)] == pytest.approx(openings, abs=1e-6)


@pytest.mark.parametrize("broken", ["def f():\n  x = 1\n", "movel(p[1, 2, 3], a=1)\n", "if x\n  y = 1\nend\n"])
def test_the_grammar_refuses_what_a_controller_would(broken):
    with pytest.raises(LarkError):
        GRAMMAR.parse(broken)


def test_a_gripper_driver_is_one_the_exporter_knows(capsys):
    with pytest.raises(UnknownNameError, match=r"unknown gripper driver 'schunk'; known: digital-io, log, robotiq-2f"):
        export("urscript", {"units": {"length": "mm"}, "steps": []}, gripper_driver="schunk")
    with pytest.raises(UnknownNameError, match=r"exporter 'ros2' takes no option 'gripper_driver'"):
        export_files("ros2", {}, gripper_driver="log")
    demo = str(SCENES / "papers/001_castle/demonstration.yaml")
    assert main(["run", demo, "--gripper-driver", "log"]) == 2
    assert "expected --gripper-driver with --export urscript; found no --export" in capsys.readouterr().err


def test_a_recovery_is_a_loop_that_runs_it_and_tries_again(tmp_path):
    """The castle's grasps and its stick's search-insert carry a recovery: each
    is tried in a loop whose body is the recovery's commands, at most its
    attempts times, then the program halts."""
    doc, script = program(tmp_path)
    GRAMMAR.parse(script)
    loops = re.findall(r"  tries = 0\n  while not (apo_\w+)\(.*\):\n    if tries >= (\d+):\n"
                       r"      popup\(.*\)\n      halt\n    end\n((?:    .*\n)+?)    tries = tries \+ 1\n  end\n", script)
    with_recovery = [c for s in doc["steps"] for c in s["commands"] if c.get("on_failure")]
    assert [f for f, _, _ in loops] == [{"grasp": "apo_grasp", "search-insert": "apo_search"}[c["command"]]
                                        for c in with_recovery]
    for (_, attempts, body), c in zip(loops, with_recovery):
        assert int(attempts) == c["on_failure"]["attempts"]
        assert len(re.findall(r"^    (?:movel|apo_release)\(", body, re.M)) == len(c["on_failure"]["commands"])


def test_a_slide_keeping_its_contacts_is_compliant_along_them_only(tmp_path):
    # the wedge set on one face of a V, then slid on it into the other: the
    # slide presses onto the first face, compliant along its normal alone
    from held_out import demonstration_of
    demo = demonstration_of(SCENES / "polyhedra/wedge_in_wide_v.yaml", tmp_path / "demo")
    assert main(["run", str(demo), "--out", str(tmp_path / "out"), "--export", "urscript"]) == 0
    doc = json.loads((tmp_path / "out/program.json").read_text())
    script = (tmp_path / "out/program.urscript").read_text()
    GRAMMAR.parse(script)
    (slide,) = [c for s in doc["steps"] for c in s["commands"] if c.get("keep")]
    (text,) = re.findall(r"  apo_slide\((.*)\)\n", script)
    args = [[float(x) for x in a.split(",")] if "," in a else float(a)
            for a in re.findall(r"p?\[([^\]]*)\]|([-\d.e]+)", text) for a in a if a]
    direction, force, travel, frame, keep_force = args
    np.testing.assert_allclose(direction, slide["direction"], atol=1e-6)
    assert (force, keep_force) == (slide["stop_force_n"], slide["keep_force_n"])
    assert travel == pytest.approx(slide["max_travel"] / 1000.0, abs=1e-6)
    np.testing.assert_allclose(matrix_from_rotvec(frame[3:])[:, 2], slide["keep"], atol=1e-6)
    assert "apo_guarded(" in script     # the first face's own guarded move is a plain one
