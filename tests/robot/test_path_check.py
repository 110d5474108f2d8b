"""Every motion of a program is checked before the program is emitted: the
built-in programs move free of collisions (contact only where the step makes
it), and a motion that cuts into something is a planning error naming the
command, the body and the obstacle."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, seed, settings, strategies as st

from apo_kb import load_kb, recognize_sequence, step_program
from apo_kb.cli.step_commands import DEMONSTRATIONS
from apo_kb.errors import PlanningError
from apo_kb.files.scene_files import example_scenes_dir
from apo_kb.robot.path_check import PATH_CONTACT_MM, path_collisions

KB = load_kb()
_STEPS = {}


def steps(demo):
    if demo not in _STEPS:
        _STEPS[demo] = recognize_sequence(example_scenes_dir() / demo, kb=KB)
    return _STEPS[demo]


def with_safe_height(step, height):
    return dataclasses.replace(step, settings=dataclasses.replace(step.settings, safe_height=height))


@pytest.mark.parametrize("demo", DEMONSTRATIONS)
def test_every_built_in_program_moves_free_of_collisions(demo):
    for s in steps(demo):
        assert path_collisions(step_program(s, KB), s, KB.gripper()) == [], s.manipulated


def test_a_transfer_too_low_for_the_studs_names_the_move_and_the_body():
    bar = steps("papers/000_assembly/demonstration.yaml")[0]
    with pytest.raises(PlanningError, match=r"no collision-free program for bar: command 8 \(move in s-to-s\): "
                                            r"the gripper cuts \d+\.\d\d mm into body-2 with the tool centre point at"):
        step_program(with_safe_height(bar, 60.0), KB)


def test_a_turn_too_low_names_the_carried_object_and_what_it_meets():
    bar = steps("papers/000_assembly/demonstration.yaml")[0]
    with pytest.raises(PlanningError, match=r"command 7 \(rotate in s-to-s\): the bar cuts \d+\.\d\d mm into head-2"):
        step_program(with_safe_height(bar, 20.0), KB)


def test_a_carried_part_dragged_over_where_it_waited_is_a_collision():
    """Contact with the part table is allowed while the castle is lifted off it,
    not on the way across."""
    castle = steps("papers/001_castle/demonstration.yaml")[0]
    found = path_collisions(step_program(castle, KB), with_safe_height(castle, 5.0), KB.gripper())
    assert found == []  # the check reads the program, not the settings
    with pytest.raises(PlanningError, match=r"the castle cuts \d+\.\d\d mm into part-table"):
        step_program(with_safe_height(castle, 5.0), KB)


def _depart_down(castle, by):
    """The castle step's program with its last depart sent ``by`` mm down
    instead of up."""
    cmds = step_program(castle, KB)
    tcp = cmds[-1].tcp.copy()
    tcp[2, 3] = cmds[-3].tcp[2, 3] - by
    return cmds[:-1] + [dataclasses.replace(cmds[-1], tcp=tcp)]


def _moved(step, commands, motion):
    """The step and its program, the whole scene moved by ``motion`` (4, 4)."""
    worlds = [w.with_poses({k: motion @ o.object2world for k, o in w.objects.items()}, step.manipulated)
              for w in (step.before, step.after)]
    moved = [dataclasses.replace(c, tcp=None if c.tcp is None else motion @ c.tcp, obj=motion @ c.obj)
             for c in commands]
    return dataclasses.replace(step, before=worlds[0], after=worlds[1]), moved


def test_a_depart_into_the_table_reports_each_pose_past_contact():
    castle = steps("papers/001_castle/demonstration.yaml")[0]
    found = path_collisions(_depart_down(castle, 20.0), castle, KB.gripper())
    # the fingertips end at the tool centre point, 15 mm above the table: 5 mm in
    assert [f.obstacle for f in found] == ["table"] * 5
    assert {(f.command, f.op, f.body) for f in found} == {(10, "depart", "gripper")}
    assert [round(f.depth, 4) for f in found] == [1.0, 2.0, 3.0, 4.0, 5.0]


@seed(8)
@settings(max_examples=10, deadline=None)
@given(rotvec=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
       shift=st.lists(st.floats(-500.0, 500.0), min_size=3, max_size=3),
       by=st.floats(15.0 + 2 * PATH_CONTACT_MM, 15.0 + 7.5))  # a finger is 8 mm thick
def test_a_rigid_motion_of_the_whole_scene_finds_the_same_collisions(rotvec, shift, by):
    from scipy.spatial.transform import Rotation
    castle = steps("papers/001_castle/demonstration.yaml")[0]
    motion = np.eye(4)
    motion[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    motion[:3, 3] = shift
    step, cmds = _moved(castle, _depart_down(castle, by), motion)
    found = path_collisions(cmds, step, KB.gripper())
    assert {(f.command, f.body, f.obstacle) for f in found} == {(10, "gripper", "table")}
    assert max(f.depth for f in found) == pytest.approx(by - 15.0, abs=1e-4)  # manifold3d keeps float32 vertices


def test_fingers_that_stop_above_the_table_touch_nothing():
    castle = steps("papers/001_castle/demonstration.yaml")[0]
    assert path_collisions(_depart_down(castle, 15.0 + PATH_CONTACT_MM / 2), castle, KB.gripper()) == []


@seed(9)
@settings(max_examples=25, deadline=None)
@given(radius=st.floats(0.0, 400.0), angle=st.floats(-179.0, 179.0), travel=st.floats(0.0, 300.0))
def test_samples_are_never_farther_apart_than_the_stated_resolution(radius, angle, travel):
    from apo_kb.robot.path_check import PATH_STEP_DEG, poses_along
    from apo_kb.geometry.poses import matrix_about_axis
    t0 = np.eye(4)
    t0[:3, 3] = [radius, 0.0, 50.0]
    t1 = t0.copy()
    t1[:3, :3] = matrix_about_axis(np.array([0.0, 0.0, 1.0]), angle)
    t1[:3, 3] = t1[:3, :3] @ t0[:3, 3]
    turned = poses_along(t0, t1, 1.0, centre=np.zeros(3))          # a turn about the origin
    t2 = t0.copy()
    t2[:3, 3] += [0.0, travel, 0.0]
    moved = poses_along(t0, t2, 1.0)                                 # a straight line
    for poses in (turned, moved):
        path = np.vstack([t0[None], poses])
        steps = np.linalg.norm(np.diff(path[:, :3, 3], axis=0), axis=1)
        assert steps.max() <= 1.0 + 1e-9
        cos = [(np.trace(a[:3, :3].T @ b[:3, :3]) - 1) / 2 for a, b in zip(path, path[1:])]
        assert math.degrees(math.acos(min(1.0, min(cos)))) <= PATH_STEP_DEG + 1e-6
    np.testing.assert_allclose(turned[-1], t1, atol=1e-9)
    np.testing.assert_allclose(moved[-1], t2, atol=1e-9)
