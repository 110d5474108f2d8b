"""ROS 2 from the program contract: the arm's joint paths as
``trajectory_msgs/JointTrajectory`` messages (YAML), and the step sequence as
a BehaviorTree.CPP v4 tree (XML), the format ROS 2 task executives read.

Every motion of the program becomes one trajectory, named ``s<step>_c<command>``:
its waypoints' joint angles from the arm check (``joint_path_deg``, radians in
the message) timed at the cell's joint speed (``arm.joint_speed_deg_s``), the
largest joint's turn between two waypoints setting their interval. The tree
is one ``Sequence`` a step of action nodes, one a command, each declared with
its ports in ``TreeNodesModel``: ``FollowJointTrajectory`` for free motions,
``GuardedMove`` (the trajectory to the expected contact, stopped at
``stop_force_n``, failing after ``max_travel``), ``SearchInsert`` (the same,
searching across on a spiral where a rim stops it), ``Rotate`` and ``Screw`` (a
trajectory plus what a controller checks on the way), ``CloseGripper``,
``OpenGripper``, ``Hold``, and a primitive added in YAML as its CamelCase name
with its fields as ports. A command with a recovery (``on_failure``) is a
``RetryUntilSuccessful`` of a ``Fallback``: the command, else its recovery's
nodes under ``ForceFailure``, so that the command is tried again; a recovery's
motion has its own trajectory, ``s<step>_c<command>_r<k>``, timed from where
its command starts (a program made before the arm check planned recoveries:
``MoveTo`` its pose). The two files go together; the schemas they are
checked against are ``apo_kb/files/schemas/joint_trajectories.schema.json``
and ``behavior_tree.xsd``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import yaml

from ...errors import InputError
from .registry import exporter

__all__ = ["to_ros2", "TRAJECTORIES", "TREE"]

TRAJECTORIES, TREE = "trajectory.yaml", "behavior_tree.xml"
#: Fields of a command that are the contract's, not a node's ports.
_NOT_PORTS = {"command", "section", "tcp", "object", "carried", "joints_deg", "joint_path_deg", "on_failure"}
#: Nodes of the contract's own commands (others: CamelCase of the primitive).
_NODES = {"move": "FollowJointTrajectory", "approach": "FollowJointTrajectory", "depart": "FollowJointTrajectory",
          "move-to-contact": "GuardedMove", "rotate": "Rotate", "screw": "Screw", "grasp": "CloseGripper",
          "release": "OpenGripper", "hold": "Hold"}
#: Shortest interval between two points of a trajectory, seconds.
MIN_STEP_S = 0.01
#: When the program's first point is reached: the arm's state before it is unknown (s).
FIRST_POINT_S = 5.0
#: Commands that do not move the arm: no trajectory.
_STILL = {"grasp", "release", "hold"}


@exporter("ros2", "", "ROS 2: trajectory_msgs/JointTrajectory YAML and a BehaviorTree.CPP v4 tree "
                      "(needs the arm check's joints)", files=(TRAJECTORIES, TREE))
def to_ros2(program: dict) -> dict:
    """``{file name: text}`` of ``program`` (the contract's JSON data).

    Raises
    ------
    InputError
        For a program without the arm check's joints (``run --no-arm-check``).
    """
    arm = program.get("arm")
    if not arm:
        raise InputError("expected a program with the arm's joints for the ROS 2 export; found none "
                         "(it was made with --no-arm-check)")
    names, speed = list(arm["joints"]), math.radians(float(arm.get("joint_speed_deg_s", 40.0)))
    trajectories, models = [], {}
    root = ET.Element("root", BTCPP_format="4", main_tree_to_execute="apo_program")
    tree = ET.SubElement(root, "BehaviorTree", ID="apo_program")
    top = ET.SubElement(tree, "Sequence", name="assembly")
    start = None
    for step in program["steps"]:
        seq = ET.SubElement(top, "Sequence", name=f"{step['title']}: {step['manipulated']}")
        k = step["title"].split()[-1]
        for j, c in enumerate(step["commands"], 1):
            ports = {key: _port(v) for key, v in c.items() if key not in _NOT_PORTS}
            came_from = start   # where a recovery starts: where this command starts
            if "joint_path_deg" in c and c["command"] not in _STILL:
                name = f"s{k}_c{j}"
                trajectories.append(_trajectory(name, step, j, c, names, speed, start))
                ports["trajectory"] = name
                start = c["joints_deg"]
            node = _node(c)
            parent = seq
            if c.get("on_failure"):
                # tried; where it fails its recovery runs and fails, so it is tried again
                rec = c["on_failure"]
                retry = ET.SubElement(seq, "RetryUntilSuccessful", name=f"{c['command']} in {c['section']}, "
                                      f"with its recovery", num_attempts=str(int(rec["attempts"]) + 1))
                parent = ET.SubElement(retry, "Fallback", name=f"{c['command']} or its recovery")
            ET.SubElement(parent, node, name=f"{c['command']} in {c['section']}", **ports)
            models.setdefault(node, set()).update(ports)
            if c.get("on_failure"):
                back = ET.SubElement(ET.SubElement(parent, "ForceFailure", name="then again"), "Sequence",
                                     name=f"recovery of {c['command']} in {c['section']}")
                for i, r in enumerate(c["on_failure"]["commands"], 1):
                    node, rports = _recovery_node(r)
                    if "joint_path_deg" in r and r["command"] not in _STILL:
                        name = f"s{k}_c{j}_r{i}"
                        trajectories.append({**_trajectory(name, step, j, r, names, speed, came_from), "recovery": i})
                        rports["trajectory"] = name
                        came_from = r["joints_deg"]
                    ET.SubElement(back, node, name=f"{r['command']} in {r['section']}", **rports)
                    models.setdefault(node, set()).update(rports)
    model = ET.SubElement(root, "TreeNodesModel")
    for node in sorted(models):
        action = ET.SubElement(model, "Action", ID=node)
        for port in sorted(models[node]):
            ET.SubElement(action, "input_port", name=port)
    ET.indent(root)
    head = ("# apo-kb program as ROS 2 trajectory_msgs/JointTrajectory messages, one a motion, named as\n"
            "# behavior_tree.xml's nodes refer to them; positions in radians, the cell's joint speed.\n")
    doc = {"frame_id": "world", "joint_names": names, "trajectories": trajectories}
    return {TRAJECTORIES: head + yaml.dump(doc, Dumper=_Plain, sort_keys=False, default_flow_style=None, width=120),
            TREE: '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"}


class _Plain(yaml.SafeDumper):
    """Every message whole: no anchors and aliases for the repeated joint names."""

    def ignore_aliases(self, data):
        return True


def _trajectory(name, step, j, c, names, speed, start) -> dict:
    """One motion's message: its waypoints timed from where the last motion ended."""
    points, t = [], 0.0
    before = start
    for q in c["joint_path_deg"]:
        if before is not None:
            turn = max(abs(math.radians(a - b)) for a, b in zip(q, before))
            t += max(MIN_STEP_S, turn / speed)
        else:
            t += FIRST_POINT_S
        ns = int(round(t * 1e9))
        points.append({"positions": [round(math.radians(v), 7) for v in q],
                       "time_from_start": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}})
        before = q
    return {"name": name, "step": step["title"], "command": j, "op": c["command"],
            "trajectory": {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "world"},
                           "joint_names": names, "points": points}}


def _recovery_node(r) -> tuple:
    """The node and ports of recovery command ``r``: as a command's, where the
    arm check gave it joints; else its motion a ``MoveTo`` the pose."""
    rports = {key: _port(v) for key, v in r.items() if key not in _NOT_PORTS}
    if "joint_path_deg" in r or r["command"] in _STILL:
        return _node(r), rports
    rports["quaternion_wxyz"] = _port(r["tcp"]["quaternion_wxyz"])
    rports["tcp"] = _port(r["tcp"])
    return "MoveTo", rports


def _node(c) -> str:
    """The action node of command ``c``: the contract's own, or the CamelCase
    name of a primitive added in YAML."""
    return _NODES.get(c["command"]) or "".join(w.capitalize() for w in c["command"].split("-"))


def _port(value) -> str:
    """A port's value as BehaviorTree.CPP reads a vector: numbers joined by ';'."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ";".join(_port(v) for v in value)
    if isinstance(value, dict):   # a pose: its position (the quaternion is the trajectory's to hold)
        return _port(value.get("position", []))
    if isinstance(value, float):
        return f"{value:.9g}"
    return str(value)
