"""Creases on round surfaces: a ball on a hole's rim, a bar on a groove's rims,
a ball against a step's edge, a block's edge along a bar; inside concave ones,
a square key's edges in a bore, a cube's corners in a cup, a plug's rim in a
countersink."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from apo_kb import contacts, load_kb, load_scene
from apo_kb.geometry.poses import matrix_about_axis, matrix_from_rpy_deg
from helpers import SCENES

KB = load_kb()
CURVED = SCENES / "curved"


def moved(path, rpy=(0, 0, 0), shift=(0, 0, 0), lift=None):
    """The scene moved rigidly as a whole; ``lift`` raises the manipulated object first."""
    world = load_scene(path, KB)
    if lift is not None:
        o = world.object(world.manipulated)
        t = o.object2world.copy()
        t[2, 3] += lift
        o.object2world = t
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(rpy), shift
    for o in world.objects.values():
        o.object2world = t @ o.object2world
    return world, t[:3, :3]


frames = st.tuples(st.tuples(*[st.floats(-180, 180)] * 3), st.tuples(*[st.floats(-300, 300)] * 3))


@settings(max_examples=10, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_ball_on_a_holes_rim_touches_it_all_round(frame):
    """Radius 15 on a rim of radius 10: every normal 41.8 degrees from the
    hole's axis, a whole circle of them, so the ball can lift within 48.2."""
    world, rot = moved(CURVED / "ball_on_hole_rim.yaml", *frame)
    report = contacts(world, kb=KB)
    (c,) = report.contacts
    assert (c.environment, c.kind, c.pair) == ("plate", "line", "PE-PL")
    up = rot @ [0, 0, 1.0]
    np.testing.assert_allclose(c.normals @ up, math.sqrt(15**2 - 10**2) / 15, atol=1e-3)
    around = np.degrees(np.arctan2(c.normals @ (rot @ [0, 1.0, 0]), c.normals @ (rot @ [1.0, 0, 0])))
    assert len(c.normals) >= 300 and np.ptp(around) > 355
    assert report.relation.name == "3d-f"
    np.testing.assert_allclose(report.relation.centre, up, atol=1e-3)
    assert report.relation.margin_deg == pytest.approx(90 - math.degrees(math.acos(11.1803 / 15)), abs=0.1)


def test_a_ball_lifted_off_the_rim_touches_nothing_and_one_off_centre_touches_one_side():
    world, _ = moved(CURVED / "ball_on_hole_rim.yaml", lift=3.0)
    assert contacts(world, kb=KB).contacts == ()
    world = load_scene(CURVED / "ball_on_hole_rim.yaml", KB)
    ball = world.object("ball")
    t = ball.object2world.copy()
    t[:3, 3] += [4.0, 0.0, 3.0]  # against the rim on +x only: the rim's nearest point
    ball.object2world = t
    (c,) = contacts(world, kb=KB).contacts
    assert c.kind == "point" and len(c.normals) == 1
    toward = t[:3, 3] - [10.0, 0.0, 70.0]  # from the rim's nearest point, at +x, to the ball's centre
    np.testing.assert_allclose(c.normals[0], toward / np.linalg.norm(toward), atol=0.02)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_bar_thicker_than_a_groove_rests_on_its_two_rims(frame):
    """Radius 8 on rims 12 apart: two points, normals 48.6 degrees either side
    of up across the groove; the disc's outer edges, 1.6 mm off, are not
    contacts (the face between them and the bar comes nearer)."""
    world, rot = moved(CURVED / "thick_bar_on_groove_rims.yaml", *frame)
    report = contacts(world, kb=KB)
    assert sorted((c.environment, c.kind, c.pair) for c in report.contacts) == [("pulley", "point", "PC-HY")] * 2
    got = sorted((rot.T @ c.normals[0]).round(4).tolist() for c in report.contacts)
    np.testing.assert_allclose(got, [[0, -0.75, 0.6614], [0, 0.75, 0.6614]], atol=2e-3)
    assert report.relation.name == "3d-c"
    np.testing.assert_allclose(np.abs(report.relation.directions["edge_axis"]), np.abs(rot @ [1.0, 0, 0]), atol=1e-6)


def test_a_ball_against_a_step_touches_its_edge():
    report = contacts(load_scene(CURVED / "ball_against_step.yaml", KB), kb=KB)
    by = {c.environment: c for c in report.contacts}
    assert sorted(by) == ["step", "table"]
    assert (by["step"].kind, by["step"].pair) == ("point", "PE-PL")
    np.testing.assert_allclose(by["step"].normals[0], [-0.8, 0.0, 0.6], atol=1e-6)
    assert report.relation.name == "3d-c"


def test_a_block_balanced_on_a_bar_touches_it_along_its_edge():
    report = contacts(load_scene(CURVED / "block_edge_on_bar.yaml", KB), kb=KB)
    (c,) = report.contacts
    assert (c.kind, c.pair) == ("line", "PL-PC")
    np.testing.assert_allclose(c.normals[0], [0, 0, 1.0], atol=1e-6)  # out of the bar, into the block
    assert report.relation.name == "3d-a"


@pytest.mark.parametrize("name", ["bar_across_cradles.yaml", "bar_in_pulley_groove.yaml", "round_peg_through_hole.yaml",
                                  "ball_in_socket.yaml"])
def test_a_rim_of_a_surface_in_contact_adds_nothing(name):
    """A bar in its cradle, a peg in its hole: the rims of the surfaces they
    touch, and the corners where those rims end, are covered by those contacts."""
    report = contacts(load_scene(CURVED / name, KB), kb=KB)
    assert all(c.kind in ("curved", "face") for c in report.contacts), [(c.kind, c.pair) for c in report.contacts]


@settings(max_examples=8, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_square_key_in_a_round_bore_touches_it_along_its_four_edges(frame):
    """The key's diagonal is the bore's diameter: four lines, the wall's
    normals toward the axis from the four edges, so it can only slide along
    the bore (3d-e); its end edges, chords of the bore, touch only at their
    corners, which the lines hold."""
    world, rot = moved(CURVED / "square_key_in_bore.yaml", *frame)
    report = contacts(world, kb=KB)
    assert report.relation.name == "3d-e"
    assert sorted((c.kind, c.pair) for c in report.contacts) == [("line", "PL-NC")] * 4
    got = np.array(sorted(np.round((rot.T @ c.normals[0])[:2], 6).tolist() for c in report.contacts))
    s = math.sqrt(0.5)
    np.testing.assert_allclose(got, [[-s, -s], [-s, s], [s, -s], [s, s]], atol=1e-6)
    assert all(c.mating["crease"] and c.mating["contact"] == "impossible" for c in report.contacts)


@settings(max_examples=8, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_cube_in_a_spherical_cup_rests_on_its_four_lower_corners(frame):
    """Four points, the cup's normals toward its centre from each corner, 45
    degrees up: the cube can lift within 45 degrees of straight up (3d-f); its
    lower edges, chords of the sphere 2.7 mm inside it, touch nowhere else."""
    world, rot = moved(CURVED / "cube_in_spherical_cup.yaml", *frame)
    report = contacts(world, kb=KB)
    assert sorted((c.kind, c.pair) for c in report.contacts) == [("point", "PL-NE")] * 4
    for c in report.contacts:
        n = rot.T @ c.normals[0]
        np.testing.assert_allclose([abs(n[0]), abs(n[1]), n[2]], [0.5, 0.5, math.sqrt(0.5)], atol=1e-6)
    assert report.relation.name == "3d-f" and abs(report.relation.margin_deg - 45.0) < 1e-6
    np.testing.assert_allclose(report.relation.centre, rot @ [0, 0, 1.0], atol=1e-6)


@settings(max_examples=8, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_steeper_plug_rests_on_its_narrow_rim_in_a_countersink(frame):
    """Its rim, a circle of radius 5 at the countersink's bottom: a line of
    the seat's normals, one a degree all round, 26.3 degrees up (3d-f)."""
    world, rot = moved(CURVED / "steep_plug_on_countersink_rim.yaml", *frame)
    report = contacts(world, kb=KB)
    (c,) = report.contacts
    assert (c.kind, c.pair, len(c.normals)) == ("line", "PL-NC", 360)
    np.testing.assert_allclose((c.normals @ rot)[:, 2], math.sin(math.atan2(10, 20.2)), atol=1e-6)
    assert report.relation.name == "3d-f"
    assert abs(report.relation.margin_deg - math.degrees(math.atan2(10, 20.2))) < 0.01


@pytest.mark.parametrize("name, lift", [("square_key_in_bore.yaml", None), ("cube_in_spherical_cup.yaml", 5.0),
                                        ("steep_plug_on_countersink_rim.yaml", 5.0)])
def test_a_key_thinner_than_its_bore_or_a_lifted_cube_or_plug_touches_nothing(tmp_path, name, lift):
    """Clear of the wall by more than the 2 mm tolerance: a key of 10 mm a
    side in the bore of radius 10 (2.9 mm clear at its edges); the cube
    lifted 5 mm (3.2 mm clear at its corners), the plug 5 mm (2.2 mm)."""
    path = CURVED / name
    if lift is None:
        text = path.read_text().replace("size: [14.1421356, 14.1421356, 20]", "size: [10, 10, 20]")
        path = tmp_path / name
        path.write_text(text)
    world, _ = moved(path, lift=lift)
    assert contacts(world, kb=KB).contacts == ()


def test_a_corner_whose_edge_runs_on_past_a_cradles_edge_is_no_contact():
    """A head on body-2, its cradle's rim on body-2's cradle's rim: the head's
    corner there lies on body-2's cradle, but the head's bottom edge runs on,
    across the cradle's edge, over body-2's top: not the head's nearest point
    to the cradle, which the face contact of the two tops already holds."""
    report = contacts(load_scene(SCENES / "papers" / "000_bar" / "s3_head_onto_body.yaml", KB), kb=KB)
    assert sorted((c.environment, c.kind, c.pair) for c in report.contacts) == [
        ("bar", "curved", "NC-PC"), ("body-2", "face", "PL-PL")]


@settings(max_examples=8, deadline=None, derandomize=True)
@given(frame=frames)
def test_a_ball_on_a_square_hole_touches_each_edge_at_its_middle(frame):
    """Four points, not a circle: each edge touches inside it, not at the
    corners it shares with the next, so the four touches are four runs; the
    ball can lift within a pyramid of directions, 48.2 degrees across."""
    world, rot = moved(CURVED / "ball_on_square_hole.yaml", *frame)
    report = contacts(world, kb=KB)
    assert sorted((c.kind, c.pair) for c in report.contacts) == [("point", "PE-PL")] * 4
    got = sorted(np.round(rot.T @ c.normals[0], 4).tolist() for c in report.contacts)
    s, z = 10 / 15, math.sqrt(15 ** 2 - 10 ** 2) / 15
    assert np.allclose(got, sorted([[-s, 0, z], [0, -s, z], [0, s, z], [s, 0, z]]), atol=1e-4)
    assert report.relation.name == "3d-f" and len(report.relation.directions["corners"]) == 4


@settings(max_examples=8, deadline=None, derandomize=True)
@given(frame=frames, seed=st.integers(0, 2**16))
def test_a_bar_along_a_narrower_cradle_rests_on_its_two_rims_under_pose_noise(frame, seed):
    """Two lines along the rims, which run on past the bar's ends: their
    points nearest the bar's axis are taken on the bar (a rim tilted 0.5
    degrees by noise is nearest it past the bar's end), and the bar's own end
    rims, passing the cradle's rims, add nothing once the rims touch the bar."""
    world, rot = moved(CURVED / "bar_on_cradle_rims.yaml", *frame)
    rng = np.random.default_rng(seed)
    bar = world.object("bar")
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    t = bar.object2world.copy()
    t[:3, :3] = matrix_about_axis(axis, 0.5) @ t[:3, :3]
    shift = rng.normal(size=3)
    t[:3, 3] += shift / np.linalg.norm(shift) * rng.uniform(0.0, 0.5)  # up to 0.5 mm
    bar.object2world = t
    report = contacts(world, kb=KB)
    assert report.relation.name == "3d-c"
    assert sorted(c.kind for c in report.contacts) == ["line", "line"]
    up = sorted(np.round((rot.T @ c.normals[0])[[0, 2]], 2).tolist() for c in report.contacts)
    # 0.5 mm across a bar of radius 16 turns a rim's normal by up to 0.03
    assert np.allclose(up, [[-0.5, math.sqrt(0.75)], [0.5, math.sqrt(0.75)]], atol=0.05)
    assert {c.pair for c in report.contacts} == {"PC-PL"}  # the cradle's top, turned more toward the bar
