"""The robot's way through the cell: the move across to a step's first pose
passes above everything, and the shipped cell reaches every pose of the
built-in programs (their own file: together two and a half minutes, which the
other simulation tests' worker need not carry)."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import numpy as np
import pytest

import apo_kb

ROOT = Path(__file__).resolve().parents[2]


def test_the_way_to_a_steps_first_pose_passes_above_everything():
    # 000's nut-1 step ends with the hand above a stud of body-1; the next step
    # starts at the part table. A joint move across at the safe height swept the
    # hand down to 6 mm, through the bar and a head; the executor crosses as much
    # higher as keeps the hand above everything, and touches nothing on the way.
    import tempfile

    from apo_kb.simulation.bodies import add_world
    from apo_kb.simulation.bullet import pybullet_module, session
    from apo_kb.simulation.execute import Executor
    from apo_kb.simulation.hand_urdf import robot_urdf
    from apo_kb.simulation.robot import Robot
    demo = ROOT / "scenes/papers/000_assembly"
    kb, cell = apo_kb.load_kb(), apo_kb.load_cell()
    grip = kb.gripper()
    (step,) = apo_kb.recognize_sequence([demo / "s4_nut-1.yaml", demo / "s5_nut-2.yaml"], kb=kb)
    doc = json.loads(json.dumps(apo_kb.program_json([step], [apo_kb.step_program(step, kb)], grip, "mm")))
    prog = doc["steps"][0]
    assert [c["command"] for c in prog["commands"][:3]] == ["release", "move", "approach"]
    prog["commands"] = prog["commands"][:3]          # up, across, down to the nut, no more
    p, data = pybullet_module()
    with session(time_step=cell.time_step) as client, tempfile.TemporaryDirectory() as work:
        bodies = add_world(p, client, step.before, cell, work)
        for oid, body in bodies.ids.items():   # as in a simulated step, only its part moves
            if oid != step.manipulated:
                p.changeDynamics(body, -1, mass=0.0, physicsClientId=client)
        robot = Robot(p, client, cell, bodies.scale, robot_urdf(cell, grip, data.getDataPath(), work))
        try:
            # the joints where the executed nut-1 step left the arm (its screw
            # cycles turned it far from where inverse kinematics would start)
            q = np.array([0.8761, 1.3755, -1.4224, -2.3412, 1.5314, 1.8123, 2.3067])
            for j, v in zip(robot.arm, q):
                p.resetJointState(robot.id, j, v, physicsClientId=client)
            robot.q = q.copy()
            robot.drive(q)
            here = robot.tcp2world()[:3, 3]
            assert min(np.linalg.norm(here[:2] - (-60.0, y)) for y in (-18.0, 18.0)) < 1.0   # over a stud
            touched = set()

            def frame():
                names = {v: k for k, v in bodies.ids.items()}
                touched.update(names.get(x[2], x[2]) for x in p.getContactPoints(bodyA=robot.id, physicsClientId=client)
                               if x[2] != robot.id)
            ex = Executor(p, client, robot, bodies, cell, grip, on_frame=frame)
            ex.frame_every = 1                            # every physics step
            run = ex.run_step(prog)
            low = robot.tcp2world()[2, 3]
        finally:
            robot.close()
    assert run.failures == []
    assert touched == set(), touched
    assert low == pytest.approx(prog["commands"][2]["tcp"]["position"][2], abs=0.5)


def test_the_shipped_cell_reaches_every_pose_of_the_built_in_programs():
    # The default cell must reach every shipped scene: each step's poses follow
    # one another within the Panda's joint limits from one joint branch (the
    # executor's plan). The screws' cycles are left to the bolt's test: their
    # thousands of waypoints take minutes.
    import tempfile

    from apo_kb.cli.step_commands import DEMONSTRATIONS
    from apo_kb.files.scene_files import example_scenes_dir
    from apo_kb.simulation.bodies import add_world
    from apo_kb.simulation.bullet import pybullet_module, session
    from apo_kb.simulation.execute import Executor
    from apo_kb.simulation.hand_urdf import robot_urdf
    from apo_kb.simulation.robot import Robot
    kb, cell = apo_kb.load_kb(), apo_kb.load_cell()
    grip = kb.gripper()
    p, data = pybullet_module()
    planned = []
    for demo in DEMONSTRATIONS:
        steps = apo_kb.recognize_sequence(example_scenes_dir() / demo, kb=kb)
        doc = json.loads(json.dumps(apo_kb.program_json(steps, [apo_kb.step_program(s, kb) for s in steps],
                                                        grip, steps[0].after.unit)))
        with session(time_step=cell.time_step) as client, tempfile.TemporaryDirectory() as work:
            bodies = add_world(p, client, steps[0].before, cell, work)
            robot = Robot(p, client, cell, bodies.scale, robot_urdf(cell, grip, data.getDataPath(), work))
            try:
                ex = Executor(p, client, robot, bodies, cell, grip)
                for st in doc["steps"]:
                    if not any(c["command"] == "screw" for c in st["commands"]):
                        assert ex._plan(st), (demo, st["manipulated"])   # raises PlanningError if not
                        planned.append(st["manipulated"])
            finally:
                robot.close()
    assert len(planned) == 10          # 15 steps, 5 of them screws


@contextlib.contextmanager
def _hand_by_a_cube(offset_mm: float):
    """The shipped Panda, its open hand round a static 14 mm cube ``offset_mm``
    along the closing direction: (robot, the cube's body id)."""
    import tempfile

    from apo_kb.simulation.bullet import pybullet_module, session
    from apo_kb.simulation.hand_urdf import robot_urdf
    from apo_kb.simulation.robot import Robot
    kb, cell = apo_kb.load_kb(), apo_kb.load_cell()
    p, data = pybullet_module()
    with session(time_step=cell.time_step) as client, tempfile.TemporaryDirectory() as work:
        robot = Robot(p, client, cell, 0.001, robot_urdf(cell, kb.gripper(), data.getDataPath(), work))
        try:
            tcp = robot.tcp2world()
            at = tcp[:3, 3] / 1000.0 + tcp[:3, 0] * offset_mm / 1000.0
            box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.007, 0.007, 0.007], physicsClientId=client)
            yield robot, p.createMultiBody(
                0.0, box, basePosition=at.tolist(),
                baseOrientation=p.getLinkState(robot.id, cell.tcp_link, physicsClientId=client)[1],
                physicsClientId=client)
        finally:
            robot.close()


@pytest.mark.parametrize("offset_mm, holding", [(0.0, 2), (12.0, 1), (70.0, 0)])
def test_a_finger_holds_a_part_when_it_ends_against_it(offset_mm, holding):
    # the grasp check reads distances: a finger pressing on a part had no
    # contact point in pybullet's manifold now and then (0.16 mm from a bolt's
    # head), and the step failed as 'the fingers close on 1 of 2 sides'
    from apo_kb.simulation.execute import FINGER_TOUCH_MM

    # at 12 mm the cube is wholly on the +x side, at 70 beyond the open fingers
    with _hand_by_a_cube(offset_mm) as (robot, part):
        robot.set_fingers(None, 35.0)
        assert len(robot.fingers_at(part, FINGER_TOUCH_MM / 1000.0)) == holding


def test_the_fingers_are_waited_for_until_they_stop_opening():
    """Opening ends once no finger moves, well before the longest wait
    (GRIP_S), with the fingers at their opening; closing gets its whole time
    (the part settles between the fingers after both touch)."""
    from apo_kb.simulation.execute import FINGER_TOUCH_MM
    from apo_kb.simulation.robot import GRIP_S

    with _hand_by_a_cube(0.0) as (robot, part):
        t0 = robot.sim_time
        robot.set_fingers(None, 35.0)
        closing = robot.sim_time - t0
        assert len(robot.fingers_at(part, FINGER_TOUCH_MM / 1000.0)) == 2
        t0 = robot.sim_time
        robot.set_fingers(30.0, 20.0)
        opening = robot.sim_time - t0
        assert robot.finger_opening() == pytest.approx(30.0, abs=0.1)
        t0 = robot.sim_time
        robot.set_fingers(30.0, 20.0)          # open already: nothing to wait for
        again = robot.sim_time - t0
    assert closing == pytest.approx(GRIP_S) and 0 < again < opening < GRIP_S
