"""The whole arm checked while the program is made: the joints each motion
carries put the tool centre point where the motion says, within the joint
limits; a step the arm cannot reach, or whose swing brings a link onto an
object, is refused by name; grasp choice takes a grasp the arm can do."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import apo_kb
from apo_kb.cli.main import main
from apo_kb.geometry.poses import matrix_from_quaternion, transform_from_pose

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
KB = apo_kb.load_kb()
SCHEMA = json.loads((ROOT / "apo_kb/files/schemas/program.schema.json").read_text())


CELLS = {"panda": (ROOT / "cells/panda.yaml", [f"panda_joint{k}" for k in range(1, 8)]),
         "xarm6": (ROOT / "cells/xarm6.yaml", [f"joint{k}" for k in range(1, 7)])}


@pytest.fixture(scope="module", params=sorted(CELLS))
def castle_program(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("castle")
    path, _ = CELLS[request.param]
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--out", str(out),
                 "--cell", str(path)]) == 0
    return request.param, json.loads((out / "program.json").read_text())


def _tcp_of(joints_deg, cell):
    """The TCP pose (4, 4) in mm at ``joints_deg`` by pybullet's forward
    kinematics of the cell's own URDF, nothing of the arm check's."""
    import tempfile

    import pybullet as p
    import pybullet_data

    from apo_kb.simulation.hand_urdf import robot_urdf
    client = p.connect(p.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as work:
            base = cell.base2world()
            w, x, y, z = apo_kb.geometry.poses.quaternion_from_matrix(base[:3, :3])
            body = p.loadURDF(robot_urdf(cell, KB.gripper(), pybullet_data.getDataPath(), work),
                              base[:3, 3].tolist(), [x, y, z, w], useFixedBase=True, physicsClientId=client)
            info = [p.getJointInfo(body, j, physicsClientId=client) for j in range(p.getNumJoints(body, physicsClientId=client))]
            joints = {i[1].decode(): i[0] for i in info}
            arm = [joints.get(j, j) for j in cell.arm_joints]
            tcp_link = {i[12].decode(): i[0] for i in info}.get(cell.tcp_link, cell.tcp_link)
            out = []
            for q in joints_deg:
                for j, v in zip(arm, q):
                    p.resetJointState(body, j, math.radians(v), physicsClientId=client)
                s = p.getLinkState(body, tcp_link, computeForwardKinematics=True, physicsClientId=client)
                t = np.eye(4)
                t[:3, :3] = matrix_from_quaternion((s[5][3], *s[5][:3]))
                t[:3, 3] = np.asarray(s[4]) * 1000.0
                out.append(t @ cell.tcp_in_link(0.001))
            lower = [info[j][8] for j in arm]
            upper = [info[j][9] for j in arm]
            return out, np.degrees(lower), np.degrees(upper)
    finally:
        p.disconnect(physicsClientId=client)


def test_every_motion_carries_joints_that_put_the_tool_where_it_says(castle_program):
    name, program = castle_program
    jsonschema.validate(program, SCHEMA)
    path, joints = CELLS[name]
    cell = apo_kb.load_cell(path)
    assert program["arm"] == {"cell": name, "joints": joints, "joint_speed_deg_s": 40.0}
    # a recovery's motions (the grasp's back-off, the insertion's return to
    # its approach) are motions too
    motions = [x for s in program["steps"] for c in s["commands"]
               for x in [c, *c.get("on_failure", {}).get("commands", [])] if x["tcp"] is not None]
    recoveries = [r for s in program["steps"] for c in s["commands"] for r in c.get("on_failure", {}).get("commands", [])]
    assert {r["command"] for r in recoveries} >= {"move", "approach"}
    assert all(len(c["joints_deg"]) == len(joints) and c["joint_path_deg"][-1] == c["joints_deg"] for c in motions)
    poses, lower, upper = _tcp_of([c["joints_deg"] for c in motions], cell)
    for c, got in zip(motions, poses):
        want = transform_from_pose({"position": c["tcp"]["position"], "rpy": c["tcp"]["rpy_deg"]})
        np.testing.assert_allclose(got[:3, 3], want[:3, 3], atol=0.15)
        # the fingers are symmetric: the arm may hold the tool turned half a turn about its axis
        turn = want[:3, :3].T @ got[:3, :3]
        assert abs(turn[2, 2] - 1.0) < 1e-5 and abs(abs(turn[0, 0]) - 1.0) < 1e-5
        assert all(lo - 1e-6 <= v <= hi + 1e-6 for v, lo, hi in zip(c["joints_deg"], lower, upper))


def test_without_the_arm_check_the_program_carries_no_joints(tmp_path):
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--out", str(tmp_path),
                 "--no-arm-check"]) == 0
    doc = json.loads((tmp_path / "program.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    assert "arm" not in doc and not any("joints_deg" in c for s in doc["steps"] for c in s["commands"])


def test_a_cell_whose_arm_cannot_reach_the_parts_is_refused_by_the_command(tmp_path, capsys):
    # the Panda's base 1.5 m further from the table than the shipped cell's
    far = (ROOT / "cells/panda.yaml").read_text().replace("position: [200, 420, 0]", "position: [200, 1920, 0]")
    assert far != (ROOT / "cells/panda.yaml").read_text()
    (tmp_path / "far.yaml").write_text(far)
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--cell", str(tmp_path / "far.yaml"),
                 "--out", str(tmp_path / "out")]) == 4
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "step 1 (castle): the arm of cell 'panda' cannot do it: command 2 (move in grasp): no joint angles " \
           "within the limits put the tool centre point at (340.0, 40.0, 100.0): off by" in err
    assert not (tmp_path / "out").exists()


def test_the_facade_names_the_unreachable_step():
    states = apo_kb.load_demonstration(SCENES / "papers/001_castle/demonstration.yaml", kb=KB)
    shift = np.eye(4)
    shift[1, 3] = -1500.0       # every object 1.5 m further from the robot
    far = [w.with_poses({oid: shift @ o.object2world for oid, o in w.objects.items()}, manipulated=w.manipulated)
           for w in states]
    steps = apo_kb.recognize_sequence(far, kb=KB)
    with pytest.raises(apo_kb.PlanningError, match=r"^step 1 \(castle\): the arm of cell 'panda' cannot do it: "
                                                   r"command 2 \(move in grasp\): no joint angles within the limits"):
        apo_kb.check_arm(steps, [apo_kb.step_program(s, KB) for s in steps], kb=KB)


def test_the_lid_is_closed_with_the_grasp_the_arm_can_do():
    # held by its front edge, the hand horizontal, the Panda's wrist would pass
    # 0.1 to 6 mm over the table; the tilted grasp keeps it clear
    steps = apo_kb.recognize_sequence(SCENES / "revolute/lid.demonstration.yaml", kb=KB)
    assert steps[0].grasp.name == "front-end"
    (step,), (program,), arm = apo_kb.check_arm(steps, [apo_kb.step_program(s, KB) for s in steps], kb=KB)
    assert step.grasp.name == "front-tilted"
    first = step.grasp_report[0]
    assert first.name == "front-end"
    assert re.match(r"grasp front-end: the arm cannot do it: command 5 \(screw in turn-in-through-hole\): the "
                    r"arm's link panda_link[67] comes within \d+\.\d mm of table", first.reason())
    assert set(arm["steps"][0]) == {k for k, c in enumerate(program) if c.tcp is not None}
    assert all(arm["paths"][0][k][-1] == q for k, q in arm["steps"][0].items())


def test_a_link_in_an_object_is_found_and_one_clear_of_all_is_not(tmp_path):
    from apo_kb.simulation.arm_check import ArmCheck
    cell = apo_kb.load_cell()
    with ArmCheck(cell, KB.gripper(), "mm") as arm:
        q = arm.robot.rest
        arm._set(q)
        import pybullet as p
        link = next(k for k, name, _ in arm.links if name == "panda_link4")
        at = np.asarray(p.getLinkState(arm.robot.ghost, link, computeForwardKinematics=True,
                                       physicsClientId=arm.robot.kin)[4]) * 1000.0
        # a bar across the elbow: the first link it meets is one of the two the elbow joins
        for where, expected in ((at, {"panda_link3", "panda_link4"}), (at + [0, 0, 3000], None)):
            (tmp_path / "s.yaml").write_text(
                "kind: scene\nunits: {length: mm}\nobjects:\n"
                f"  - {{id: post, fixed: true, shape: {{box: {{size: [30, 30, 200]}}}}, "
                f"pose: {{position: [{where[0]:.3f}, {where[1]:.3f}, {where[2]:.3f}]}}}}\n")
            world = apo_kb.load_scene(tmp_path / "s.yaml", kb=KB)
            hit = arm._link_near(q, list(world.objects.values()))
            if expected is None:
                assert hit is None
            else:
                assert hit[0] in expected and hit[1:] == ("post", 0.0)


def test_the_hand_built_on_the_second_arm_holds_a_peg_still_on_its_way(tmp_path):
    # the built fingers' contacts are anchored, as the Panda's: without, the
    # peg wobbled 1.5 degrees in them on its way across and missed its hole
    import xml.etree.ElementTree as ET

    import pybullet_data

    from apo_kb.simulation.hand_urdf import robot_urdf
    cell = apo_kb.load_cell(CELLS["xarm6"][0])
    root = ET.parse(robot_urdf(cell, KB.gripper(), pybullet_data.getDataPath(), str(tmp_path))).getroot()
    for name in cell.hand_links[1:]:
        assert root.find(f"link[@name='{name}']/contact/friction_anchor") is not None
    (run,) = apo_kb.simulate(SCENES / "cad/peg_through_plate.demonstration.yaml", kb=KB, cell=CELLS["xarm6"][0])
    assert run.success, run.failures
    assert run.position_error_mm <= 0.5 and run.angle_error_deg <= 1.0


def test_the_second_cell_executes_the_castle():
    # a six-joint arm of another maker, its hand built on its flange from the gripper file
    runs = apo_kb.simulate(SCENES / "papers/001_castle/demonstration.yaml", kb=KB, cell=CELLS["xarm6"][0])
    assert [r.success for r in runs] == [True, True, True]
    assert max(r.position_error_mm for r in runs) < 1.0


@pytest.mark.parametrize("change, message", [
    ("hand: {mount: link6}", None),
    ("hand: {mount: link9}", r"expected robot.hand.mount to be a link of xarm/xarm6_robot.urdf; found 'link9', "
                             r"and its links are link1, link2"),
    ("tcp_link: apo_tcp", None),
    ("tcp_link: apo_tcpx", r"expected robot.tcp_link to name a link of xarm/xarm6_robot.urdf; found 'apo_tcpx' "
                           r"\(its links: link_base, link1, "),
])
def test_a_cell_names_its_links_and_joints_or_says_which_it_has(tmp_path, change, message):
    from apo_kb.simulation.arm_check import ArmCheck
    text = (ROOT / "cells/xarm6.yaml").read_text()
    key = change.split(":")[0]
    line = next(ln for ln in text.splitlines() if ln.strip().startswith(key + ":"))
    (tmp_path / "cell.yaml").write_text(text.replace(line, "  " + change))
    cell = apo_kb.load_cell(tmp_path / "cell.yaml")
    if message is None:
        with ArmCheck(cell, KB.gripper(), "mm") as arm:
            assert len(arm.names) == 6
    else:
        with pytest.raises(apo_kb.InputError, match=message):
            ArmCheck(cell, KB.gripper(), "mm")


def test_a_recovery_the_arm_cannot_reach_is_refused_by_its_command():
    # the stick's insertion backs off to its approach position where no hole
    # is found: that return, sent 1.5 m off, is what the arm cannot do
    from apo_kb.robot.renderers import commands_json
    from apo_kb.simulation.arm_check import ArmCheck
    steps = apo_kb.recognize_sequence(SCENES / "papers/001_castle/demonstration.yaml", kb=KB)
    commands = json.loads(json.dumps(commands_json(apo_kb.step_program(steps[2], KB))))
    k = next(k for k, c in enumerate(commands) if c["command"] == "search-insert")
    with ArmCheck(apo_kb.load_cell(), KB.gripper(), "mm") as arm:
        done = arm.check(steps[2], commands)
        (back,) = done.recovery_paths_deg[k]
        # the approach position, where the insertion started: where the arm was
        np.testing.assert_allclose(back[-1], done.joints_deg[k - 1], atol=0.01)
        commands[k]["on_failure"]["commands"][0]["tcp"]["position"][1] -= 1500.0
        with pytest.raises(apo_kb.PlanningError, match=rf"^command {k + 1} \(search-insert in s-to-e\), its "
                                                       r"recovery's command 1 \(move\): (no joint angles within "
                                                       r"the limits|the arm passes a singular pose)"):
            arm.check(steps[2], commands)
