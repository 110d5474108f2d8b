"""The ROS 2 export: trajectory.yaml holds a trajectory_msgs/JointTrajectory
message a motion, behavior_tree.xml a BehaviorTree.CPP v4 tree that runs them
in order; each is valid against its schema and says what program.json says."""

import json
import math
from pathlib import Path

import jsonschema
import pytest
import yaml
from lxml import etree

from apo_kb.cli import main
from apo_kb.cli.parser import COMMANDS
from apo_kb.robot.exporters import EXPORTERS
from helpers import SCENES

SCHEMAS = Path(__file__).resolve().parents[3] / "apo_kb/files/schemas"
TREE_SCHEMA = etree.XMLSchema(etree.parse(str(SCHEMAS / "behavior_tree.xsd")))
TRAJECTORY_SCHEMA = json.loads((SCHEMAS / "joint_trajectories.schema.json").read_text())


@pytest.fixture(scope="module", params=["papers/001_castle/demonstration.yaml", "revolute/knob.demonstration.yaml",
                                        "cad/gear_pair.demonstration.yaml"])
def exported(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("ros2")
    assert main(["run", str(SCENES / request.param), "--out", str(out), "--export", "ros2"]) == 0
    return (json.loads((out / "program.json").read_text()), yaml.safe_load((out / "trajectory.yaml").read_text()),
            etree.parse(str(out / "behavior_tree.xml")))


def test_both_files_are_valid_against_their_schemas(exported):
    _, trajectories, tree = exported
    jsonschema.validate(trajectories, TRAJECTORY_SCHEMA)
    assert TREE_SCHEMA.validate(tree), TREE_SCHEMA.error_log


def test_each_motion_is_one_trajectory_ending_at_its_joints_within_the_joint_speed(exported):
    program, doc, _ = exported
    by_name = {t["name"]: t for t in doc["trajectories"]}
    speed = math.radians(program["arm"]["joint_speed_deg_s"])
    motions = [(k, j, c) for k, s in enumerate(program["steps"], 1) for j, c in enumerate(s["commands"], 1)
               if "joints_deg" in c and c["command"] not in ("grasp", "release", "hold")]
    # a recovery's motions, each its own trajectory, timed from where its command starts
    recoveries = [(f"s{k}_c{j}_r{i}", r) for k, s in enumerate(program["steps"], 1)
                  for j, c in enumerate(s["commands"], 1)
                  for i, r in enumerate(c.get("on_failure", {}).get("commands", []), 1)
                  if r["command"] not in ("grasp", "release", "hold")]
    assert sorted(by_name) == sorted([f"s{k}_c{j}" for k, j, _ in motions] + [n for n, _ in recoveries])
    for name, r in recoveries:
        t = by_name[name]
        assert (t["recovery"], t["op"]) == (int(name.split("_r")[1]), r["command"])
        assert t["trajectory"]["points"][-1]["positions"] == pytest.approx(
            [math.radians(v) for v in r["joints_deg"]], abs=1e-6)
    previous = None
    for k, j, c in motions:
        t = by_name[f"s{k}_c{j}"]["trajectory"]
        assert t["joint_names"] == program["arm"]["joints"] == doc["joint_names"]
        assert t["points"][-1]["positions"] == pytest.approx([math.radians(v) for v in c["joints_deg"]], abs=1e-6)
        times = [p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 for p in t["points"]]
        assert all(b > a for a, b in zip(times, times[1:]))
        points = ([previous] if previous is not None else []) + [p["positions"] for p in t["points"]]
        starts = ([0.0] if previous is not None else []) + times
        for (q0, t0), (q1, t1) in zip(zip(points, starts), zip(points[1:], starts[1:])):
            assert max(abs(a - b) for a, b in zip(q0, q1)) <= speed * (t1 - t0) * (1 + 1e-6) + 1e-6
        previous = t["points"][-1]["positions"]


def test_the_tree_runs_the_commands_in_order_with_declared_ports(exported):
    program, doc, tree = exported
    root = tree.getroot()
    assert root.get("BTCPP_format") == "4" and root.find("BehaviorTree").get("ID") == root.get("main_tree_to_execute")
    steps = root.find("BehaviorTree/Sequence").findall("Sequence")
    assert [len(s) for s in steps] == [len(s["commands"]) for s in program["steps"]]
    ports = {a.get("ID"): {p.get("name") for p in a} for a in root.find("TreeNodesModel")}
    names = {t["name"] for t in doc["trajectories"]}
    for seq, step in zip(steps, program["steps"]):
        for node, c in zip(seq, step["commands"]):
            if c.get("on_failure"):
                # tried, else its recovery and again: RetryUntilSuccessful > Fallback > (it, ForceFailure > ...)
                assert node.tag == "RetryUntilSuccessful"
                assert int(node.get("num_attempts")) == c["on_failure"]["attempts"] + 1
                node, back = node.find("Fallback")
                (recovery,) = back
                assert [r.get("name") for r in recovery] == [f"{r['command']} in {r['section']}"
                                                             for r in c["on_failure"]["commands"]]
                assert all(set(r.attrib) - {"name"} <= ports[r.tag] for r in recovery)
                # with the arm check's joints, a recovery's motion follows its own trajectory
                assert all(r.get("trajectory") in names for r in recovery
                           if r.tag not in ("CloseGripper", "OpenGripper", "Hold"))
            assert node.get("name") == f"{c['command']} in {c['section']}"
            assert set(node.attrib) - {"name"} <= ports[node.tag]
            assert node.get("trajectory") is None or node.get("trajectory") in names
            if c["command"] == "move-to-contact":
                assert node.tag == "GuardedMove" and float(node.get("stop_force_n")) == c["stop_force_n"]


def test_the_cli_says_what_the_ros2_export_needs(tmp_path, capsys):
    demo = str(SCENES / "papers/001_castle/demonstration.yaml")
    assert main(["run", demo, "--export", "ros2"]) == 2
    assert "expected --out DIR with --export ros2: it writes trajectory.yaml, behavior_tree.xml" in \
        capsys.readouterr().err
    assert main(["run", demo, "--export", "ros2", "--out", str(tmp_path / "o"), "--no-arm-check"]) == 2
    assert "expected the arm check for --export ros2" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_the_cli_offers_every_registered_exporter():
    run = COMMANDS["run"][3]
    choices = next(opts["choices"] for flags, opts in run if flags == ("--export",))
    assert sorted(choices) == sorted(EXPORTERS)


def test_a_keep_going_run_exports_every_motion_it_programs(tmp_path):
    # --keep-going checks the arm step by step; its program carries the same joint paths
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--out", str(tmp_path),
                 "--export", "ros2", "--keep-going"]) == 0
    program = json.loads((tmp_path / "program.json").read_text())
    doc = yaml.safe_load((tmp_path / "trajectory.yaml").read_text())
    motions = [x for s in program["steps"] for c in s["commands"]
               for x in [c, *c.get("on_failure", {}).get("commands", [])]
               if "joints_deg" in x and x["command"] not in ("grasp", "release", "hold")]
    assert motions and len(doc["trajectories"]) == len(motions)
    assert all("joint_path_deg" in c for c in motions)
