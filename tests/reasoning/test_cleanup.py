"""The parameter clean-up (000 section 4.6): a part observed a fraction of a
millimetre and of a degree off is turned until its contacts' faces and axes
are parallel, then moved onto them; what no contact fixes stays as observed."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import load_kb, load_scene, recognize
from apo_kb.geometry.poses import matrix_about_axis, rotation_angle_deg, rotation_onto

SCENES = Path(__file__).resolve().parents[2] / "scenes"
KB = load_kb()

unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.2).map(
    lambda v: np.asarray(v) / np.linalg.norm(v))
small_turn = st.tuples(unit, st.floats(0.05, 0.7))
small_shift = st.lists(st.floats(-0.4, 0.4), min_size=3, max_size=3)


def _observed(after, oid, turn, shift):
    """``after`` with ``oid`` turned about its centre and shifted."""
    o = after.objects[oid]
    c = o.world_vertices.mean(axis=0)
    r = matrix_about_axis(*turn)
    t = o.object2world.copy()
    t[:3, :3] = r @ t[:3, :3]
    t[:3, 3] = r @ (t[:3, 3] - c) + c + np.asarray(shift)
    return after.with_poses({oid: t}, manipulated=after.manipulated, path=after.path)


@pytest.fixture(scope="module")
def castle():
    return (load_scene(SCENES / "papers/001_castle/s1_castle_on_table.yaml", kb=KB),
            load_scene(SCENES / "papers/001_castle/s2_block_against_castle.yaml", kb=KB))


@settings(max_examples=12)
@given(turn=small_turn, shift=small_shift)
def test_a_block_against_a_wall_is_turned_square_and_put_onto_both_faces(castle, turn, shift):
    # table and castle face fix all three angles and x, z; y (along the castle's face) stays
    before, after = castle
    truth = after.objects["block"].object2world
    step = recognize(before, _observed(after, "block", turn, shift), kb=KB)
    assert step.models == ["s-to-a", "a-to-c"]
    cleaned = step.after.objects["block"].object2world
    np.testing.assert_allclose(cleaned[:3, :3], truth[:3, :3], atol=1e-9)
    assert step.cleanup.angle_deg == pytest.approx(turn[1], abs=1e-6)
    final = step.arcs[-1].position
    np.testing.assert_allclose(final[[0, 2]], truth[[0, 2], 3], atol=1e-6)
    assert abs(final[1] - truth[1, 3]) < 0.4 + 20 * np.radians(0.7)


@settings(max_examples=12)
@given(turn=small_turn, shift=small_shift)
def test_a_bar_across_cradles_is_turned_parallel_to_them_and_about_nothing_else(turn, shift):
    # NC-PC: the axis is made parallel and coaxial; the turn about the axis is not
    # fixed by the cradles, so that part of the observed turn stays
    before = load_scene(SCENES / "papers/000_bar/s0_parts_waiting.yaml", kb=KB)
    after = load_scene(SCENES / "papers/000_bar/s1_bar_across_bodies.yaml", kb=KB)
    step = recognize(before, _observed(after, "bar", turn, shift), kb=KB)
    assert step.models == ["s-to-d-curved"]
    truth, cleaned = after.objects["bar"].object2world, step.after.objects["bar"].object2world
    axis = next(s for s in after.objects["bar"].world_surfaces if s.kind == "cylinder").params["axis"]
    np.testing.assert_allclose(abs(float((cleaned[:3, :3] @ truth[:3, :3].T @ axis) @ axis)), 1.0, atol=1e-12)
    np.testing.assert_allclose(step.arcs[-1].slots["NP"], truth[:3, 3] + (step.arcs[-1].slots["NP"] - truth[:3, 3])
                               @ axis * axis, atol=1e-6)   # on the cradles' axis, anywhere along it


def test_without_the_clean_up_the_observed_turn_is_kept(castle):
    before, after = castle
    step = recognize(before, _observed(after, "block", (np.array([1.0, 0, 0]), 0.5), [0, 0, 0]), kb=KB, clean_up=False)
    assert step.cleanup.angle_deg == 0.0
    assert rotation_angle_deg(step.after.objects["block"].object2world[:3, :3]) == pytest.approx(0.5, abs=1e-9)


@settings(max_examples=30)
@given(turn=small_turn.map(lambda t: (t[0], t[1] * 20)), n=st.integers(2, 6), data=st.data())
def test_rotation_onto_recovers_a_turn_whatever_the_order_or_copies(turn, n, data):
    r = matrix_about_axis(*turn)
    src = np.array([data.draw(unit) for _ in range(n)])
    if np.linalg.matrix_rank(src, tol=0.1) < 2:
        src[1] = np.cross(src[0], [0.3, 0.5, 0.8])
        src[1] /= np.linalg.norm(src[1])
    dst = src @ r.T
    np.testing.assert_allclose(rotation_onto(src, dst), r, atol=1e-9)
    order = data.draw(st.permutations(range(n)))
    np.testing.assert_allclose(rotation_onto(src[order], dst[order]), r, atol=1e-9)
    np.testing.assert_allclose(rotation_onto(np.vstack([src, src]), np.vstack([dst, dst])), r, atol=1e-9)


@settings(max_examples=30)
@given(line=unit, turn=small_turn)
def test_rotation_onto_one_line_turns_no_more_than_it_must(line, turn):
    # a face down and a shaft up name one line: the least turn, about an axis across it
    r = matrix_about_axis(*turn)
    src = np.array([r.T @ line, -(r.T @ line)])
    got = rotation_onto(src, [line, -line])
    np.testing.assert_allclose(got @ src[0], line, atol=1e-9)
    expected = np.degrees(np.arctan2(np.linalg.norm(np.cross(src[0], line)), float(src[0] @ line)))
    assert rotation_angle_deg(got) == pytest.approx(expected, abs=1e-6)
    assert rotation_angle_deg(got) <= turn[1] + 1e-9
