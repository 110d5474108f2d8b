"""The parameter clean-up (000 section 4.6): a part observed a fraction of a
millimetre and of a degree off is turned until its contacts' faces and axes
are parallel, then moved onto them; what no contact fixes stays as observed."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import seen_off, unit_vectors

from apo_kb import load_kb, load_scene, recognize
from apo_kb.geometry.poses import matrix_about_axis, rotation_angle_deg, rotation_onto
from apo_kb.geometry.vectors import plane_basis_from_normal
from apo_kb.reasoning.cleanup import cleanup
from apo_kb.world.contact_report import find_contacts

SCENES = Path(__file__).resolve().parents[2] / "scenes"
KB = load_kb()

unit = unit_vectors()
small_turn = st.tuples(unit, st.floats(0.05, 0.7))
small_shift = st.lists(st.floats(-0.4, 0.4), min_size=3, max_size=3)
_observed = seen_off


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


# --- the twist theory: the clean-up corrects the constrained twists and no other

def _contacts(world):
    return find_contacts(world, KB, world.manipulated)


def _spin_about(rot, axis):
    """The angle (degrees) of ``rot``, which must keep ``axis``, about it."""
    np.testing.assert_allclose(rot @ axis, axis, atol=1e-9)
    a, b = plane_basis_from_normal(axis)
    return np.degrees(np.arctan2(float((rot @ a) @ b), float((rot @ a) @ a)))


@pytest.fixture(scope="module")
def peg_on_table():
    # a CAD peg through a clearance bore onto the table: the face and the bore
    # leave one twist free, the spin about the bore's axis
    return load_scene(SCENES / "cad/peg_through_plate.yaml", kb=KB)


@settings(max_examples=10, deadline=None)
@given(tilt=st.tuples(st.floats(0, 360), st.floats(0.05, 0.7)), spin=st.floats(-40, 40), shift=small_shift)
def test_a_peg_keeps_the_spin_it_was_observed_with_and_nothing_else(peg_on_table, tilt, spin, shift):
    after = peg_on_table
    peg = after.objects["peg"]
    axis = next(s for s in after.objects["plate"].world_surfaces if s.kind == "cylinder").params["axis"]
    # a tilt about a direction across the axis, after the spin about it: the observed turn
    a, b = plane_basis_from_normal(axis)
    across = a * np.cos(np.radians(tilt[0])) + b * np.sin(np.radians(tilt[0]))
    turn = matrix_about_axis(across, tilt[1]) @ matrix_about_axis(axis, spin)
    c = peg.world_vertices.mean(axis=0)
    observed = peg.object2world.copy()
    observed[:3, :3] = turn @ observed[:3, :3]
    observed[:3, 3] = turn @ (observed[:3, 3] - c) + c + np.asarray(shift)
    fix = cleanup(_contacts(after.with_poses({"peg": observed}, manipulated="peg")))
    cleaned = fix.cleaned_from_observed(observed)
    left = cleaned[:3, :3] @ peg.object2world[:3, :3].T
    assert _spin_about(left, axis) == pytest.approx(spin, abs=0.02)
    # on the table, on the bore's axis: the constrained directions as in the scene
    np.testing.assert_allclose(cleaned[:3, 3], peg.object2world[:3, 3], atol=1e-6)
    assert (fix.freedom.rotations, fix.freedom.translations) == (1, 0)


@pytest.mark.parametrize("scene, free", [
    ("curved/round_peg_through_hole.yaml", (1, 1)),     # slide along and spin about the hole
    ("cad/peg_through_plate.yaml", (1, 0)),             # the table stops the slide
    ("curved/bar_across_cradles.yaml", (1, 1)),
    ("relations/3d-a_block_on_table.yaml", (1, 2)),     # slide and spin on the table
    ("papers/001_castle/s2_block_against_castle.yaml", (0, 1)),
])
def test_what_the_clean_up_leaves_free_is_the_contacts_lineality(scene, free):
    fix = cleanup(_contacts(load_scene(SCENES / scene, kb=KB)))
    assert (fix.freedom.rotations, fix.freedom.translations) == free
    assert fix.to_dict()["left_free"] == {"rotations": free[0], "translations": free[1]}
    assert fix.size < 1e-6 and fix.angle_deg == 0.0      # an exact scene is left as it is


@settings(max_examples=8, deadline=None)
@given(world_turn=st.tuples(unit, st.floats(0, 180)), turn=small_turn, shift=small_shift, data=st.data())
def test_the_clean_up_does_not_depend_on_the_frame_or_the_order_or_copies_of_contacts(
        peg_on_table, world_turn, turn, shift, data):
    # the same observation seen in a turned world is cleaned up to the turned result;
    # the contacts listed in another order, or twice, change nothing
    after = _observed(peg_on_table, "peg", turn, shift)
    g = np.eye(4)
    g[:3, :3] = matrix_about_axis(*world_turn)
    turned = after.with_poses({oid: g @ o.object2world for oid, o in after.objects.items()},
                              manipulated="peg")
    here, there = _contacts(after), _contacts(turned)
    a = cleanup(here).cleaned_from_observed(after.objects["peg"].object2world)
    b = cleanup(there).cleaned_from_observed(turned.objects["peg"].object2world)
    np.testing.assert_allclose(b, g @ a, atol=1e-6)
    order = data.draw(st.permutations(range(len(here.contacts))))
    shuffled = replace(here, contacts=tuple(here.contacts[k] for k in order) + tuple(here.contacts))
    np.testing.assert_allclose(cleanup(shuffled).cleaned_from_observed(after.objects["peg"].object2world), a,
                               atol=1e-6)
