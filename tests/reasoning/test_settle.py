"""Settling before the relation is classified (``cleanup.settle``): a part
observed a millimetre and a degree or two off, whose contacts then read as
edges, points and over-wrapped cradles, is recognised as what it is; a gap
wider than the distance tolerance stays a gap."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import seen_off, unit_vectors

from apo_kb import NoTaskModelError, load_demonstration, load_kb, load_scene, recognize
from apo_kb.geometry.poses import matrix_about_axis, rotation_angle_deg
from apo_kb.reasoning.cleanup import settle
from apo_kb.world.contact_report import find_contacts

SCENES = Path(__file__).resolve().parents[2] / "scenes"
KB = load_kb()

unit = unit_vectors()
#: 1 mm / 1 degree observations, out to about 2 sigma
turn = st.tuples(unit, st.floats(0.5, 2.0))
shift = st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3)


@pytest.fixture(scope="module")
def assembly():
    return load_demonstration(SCENES / "papers/000_assembly/demonstration.yaml", KB)


def _worst(world, oid):
    """The relation and contact kinds the observed pose alone gives."""
    rep = find_contacts(world, KB, oid)
    return rep.relation.name, sorted(c.kind for c in rep.contacts)


@settings(max_examples=10, deadline=None)
@given(turn=turn, shift=shift, world_turn=st.tuples(unit, st.floats(0, 180)))
def test_a_head_seen_tilted_on_its_studs_and_bar_is_settled_onto_them_in_any_frame(assembly, turn, shift,
                                                                                  world_turn):
    before, after = assembly[1], assembly[2]
    frame = np.eye(4)
    frame[:3, :3] = matrix_about_axis(*world_turn)
    b = before.with_poses({k: frame @ v.object2world for k, v in before.objects.items()})
    seen = seen_off(after, "head-1", turn, shift, frame)
    step = recognize(b, seen, kb=KB)
    assert (step.end.relation.name, step.models) == ("3d-h", ["s-to-e", "e-to-h"])
    # studs, face and cradle fix every twist: the settled pose is the true one
    truth = frame @ after.objects["head-1"].object2world
    cleaned = step.cleanup.cleaned_from_observed(seen.objects["head-1"].object2world)
    np.testing.assert_allclose(cleaned[:3, 3], truth[:3, 3], atol=1e-5)
    assert rotation_angle_deg(cleaned[:3, :3] @ truth[:3, :3].T) < 1e-5
    assert sorted(c.kind for c in step.end.contacts) == ["curved", "curved", "curved", "face"]
    # the items say what each settled contact asked of the observed pose, by its number there
    assert {i.contact for i in step.cleanup.items} <= set(range(len(step.end.contacts)))
    assert max(i.offset for i in step.cleanup.items) > 0.1


def test_a_head_seen_a_millimetre_low_reads_as_held_all_round_unless_settled(assembly):
    # what settling is for: sunk 1 mm, the cradle wraps more than half the bar and
    # its normals with the face's leave no direction free
    seen = seen_off(assembly[2], "head-1", (np.array([0.0, 0.0, 1.0]), 0.0), [0.0, 0.0, -1.0])
    assert _worst(seen, "head-1") == ("3d-i", ["curved", "curved", "curved", "face"])
    with pytest.raises(NoTaskModelError, match="head-1 from 3d-s to 3d-i: the procedure tree has no path"):
        recognize(assembly[1], seen, kb=KB, clean_up=False)
    step = recognize(assembly[1], seen, kb=KB)
    assert (step.end.relation.name, step.models) == ("3d-h", ["s-to-e", "e-to-h"])
    assert step.cleanup.translation == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)


@settings(max_examples=8, deadline=None)
@given(across=st.floats(-2.2, 2.2), lift=st.floats(-1.5, 1.5), spin=st.floats(-3, 3))
def test_a_nut_off_its_stud_axis_is_settled_onto_it(assembly, across, lift, spin):
    # a hole and a shaft of one radius cannot be off each other's axis: beyond the
    # distance tolerance (2 mm) but within twice it, the nut is put back on its stud
    before, after = assembly[3], assembly[4]
    seen = seen_off(after, "nut-1", (np.array([0.0, 0.0, 1.0]), spin), [across, 0.0, lift])
    step = recognize(before, seen, kb=KB)
    assert step.models == ["s-to-h-nut-on-bolt"]
    cleaned = step.cleanup.cleaned_from_observed(seen.objects["nut-1"].object2world)
    np.testing.assert_allclose(cleaned[:3, 3], after.objects["nut-1"].object2world[:3, 3], atol=1e-5)


def test_a_face_beyond_the_distance_tolerance_stays_a_gap_and_one_sunk_in_is_lifted_out():
    before = load_scene(SCENES / "relations/3d-a_block_on_table.yaml", kb=KB)
    oid = before.manipulated
    up = seen_off(before, oid, (np.array([1.0, 0.0, 0.0]), 0.0), [0.0, 0.0, 2.5])
    fix, rep = settle(find_contacts(up, KB, oid), lambda w: find_contacts(w, KB, oid))
    assert rep.relation.name == "3d-s" and fix.size == 0.0
    down = seen_off(before, oid, (np.array([1.0, 1.0, 0.0]), 1.5), [0.0, 0.0, -3.0])
    fix, rep = settle(find_contacts(down, KB, oid), lambda w: find_contacts(w, KB, oid))
    assert rep.relation.name == "3d-a"
    cleaned = fix.cleaned_from_observed(down.objects[oid].object2world)
    assert cleaned[2, 3] == pytest.approx(before.objects[oid].object2world[2, 3], abs=1e-6)
    assert rotation_angle_deg(cleaned[:3, :3] @ before.objects[oid].object2world[:3, :3].T) < 1e-6


@pytest.mark.parametrize("scene", ["papers/001_castle/s2_block_against_castle.yaml",
                                   "curved/bar_across_cradles.yaml", "cad/peg_through_plate.yaml"])
def test_an_exact_scene_is_not_settled(scene):
    world = load_scene(SCENES / scene, kb=KB)
    first = find_contacts(world, KB, world.manipulated)
    fix, rep = settle(first, lambda w: find_contacts(w, KB, world.manipulated))
    assert rep is first and fix.size == 0.0 and fix.angle_deg == 0.0
