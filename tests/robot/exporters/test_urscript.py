"""URScript from the contract: every pose in metres and axis-angle, the gripper
as bound functions, guarded moves with their force and travel."""

import json
import re

import numpy as np
import pytest

from apo_kb import UnknownNameError
from apo_kb.cli import main
from apo_kb.geometry.poses import matrix_from_rotvec, matrix_from_quaternion
from apo_kb.robot.exporters import EXPORTERS, export
from helpers import SCENES

POSE = re.compile(r"movel\(p\[([^\]]*)\]")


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
    for name in ("def apo_grasp(force):", "def apo_release():", "def apo_guarded(direction, force, max_travel):"):
        assert name in script
    assert script.count("apo_guarded([") == sum(c["command"] == "move-to-contact" for s in doc["steps"]
                                                for c in s["commands"])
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


def test_a_mesh_becomes_a_search_bound_to_the_tooth(tmp_path):
    """The gear's press into mesh: the TCP pose in metres, the press direction, a
    point of the axis, a sixteenth of a tooth a try and half a tooth each way."""
    doc, script = program(tmp_path, "cad/gear_pair.demonstration.yaml")
    (mesh,) = [c for s in doc["steps"] for c in s["commands"] if c["command"] == "mesh"]
    assert "def apo_mesh(target, direction, about, step, tries, force):" in script
    (call,) = re.findall(r"  apo_mesh\(p\[([^\]]*)\], \[([^\]]*)\], \[([^\]]*)\], ([^,]*), (\d+), ([^)]*)\)", script)
    np.testing.assert_allclose([float(x) for x in call[0].split(",")][:3], np.array(mesh["tcp"]["position"]) / 1000.0,
                               atol=1e-6)
    np.testing.assert_allclose([float(x) for x in call[1].split(",")], mesh["direction"], atol=1e-6)
    np.testing.assert_allclose([float(x) for x in call[2].split(",")], np.array(mesh["about"]) / 1000.0, atol=1e-6)
    assert float(call[3]) * int(call[4]) == pytest.approx(np.pi / 24, rel=1e-4)   # half a tooth of 24
    assert float(call[5]) == mesh["stop_force_n"]
