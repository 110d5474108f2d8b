"""Edge-face and vertex-face contacts of polyhedra: a tilted block against a
wall, a plate across a ridge, a cube on its corner, a wedge in a V-groove; the
face's normal, under rigid motions of the scene and pose noise."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import contacts, load_kb, load_scene
from apo_kb.geometry.poses import matrix_from_rpy_deg
from helpers import SCENES
from scene_variants import moved_and_disturbed, small_block_on_ridge

KB = load_kb()
CASES = {
    # scene: relation, [(environment, kind, normal)]
    "tilted_block_against_wall.yaml": ("3d-c", [("table", "line", [0, 0, 1]), ("wall", "line", [1, 0, 0])]),
    "block_across_ridge.yaml": ("3d-a", [("ridge", "line", [0, 0, 1])]),
    "cube_on_its_corner.yaml": ("3d-a", [("table", "point", [0, 0, 1])]),
    "crossed_ridges.yaml": ("3d-a", [("ridge", "point", [0, 0, 1])]),
    "wedge_in_groove.yaml": ("3d-c", [("groove", "line", [-0.707107, 0, 0.707107]),
                                      ("groove", "line", [0.707107, 0, 0.707107])]),
}


def _summary(report, rot=np.eye(3)):
    return sorted((c.environment, c.kind, tuple(np.round(rot.T @ c.mean_normal, 6) + 0.0)) for c in report.contacts)


@pytest.mark.parametrize("name", sorted(CASES))
def test_edges_and_corners_touch_faces_with_the_faces_normal(name):
    rel, want = CASES[name]
    report = contacts(load_scene(SCENES / "polyhedra" / name, KB), kb=KB)
    assert report.relation.name == rel
    assert _summary(report) == sorted((e, k, tuple(float(x) for x in n)) for e, k, n in want)
    assert all(c.pair == "PL-PL" and c.area == 0.0 for c in report.contacts)


@settings(max_examples=20, derandomize=True)
@given(name=st.sampled_from(sorted(CASES)), rpy=st.tuples(*[st.floats(-180, 180)] * 3),
       shift=st.tuples(*[st.floats(-500, 500)] * 3), seed=st.integers(0, 2**16))
def test_a_rigid_motion_and_pose_noise_keep_the_relation(name, rpy, shift, seed):
    """The whole scene moved, then the manipulated object's pose disturbed by up
    to 0.5 mm and 0.5 degrees (toward contact: noise that lifts an edge more than
    the distance tolerance would end it)."""
    world = load_scene(SCENES / "polyhedra" / name, KB)
    rng = np.random.default_rng(seed)
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(rpy), shift
    m = world.objects[world.manipulated]
    noise = np.eye(4)
    axis = rng.normal(size=3)
    noise[:3, :3] = _turn(axis, rng.uniform(0, 0.5))
    noise[:3, 3] = rng.uniform(-0.5, 0.5, 3) / np.sqrt(3)
    centre = m.object2world[:3, 3]
    about = np.eye(4)
    about[:3, 3] = centre
    m.object2world = about @ noise @ np.linalg.inv(about) @ m.object2world
    for o in world.objects.values():
        o.object2world = t @ o.object2world
    rel, want = CASES[name]
    report = contacts(world, kb=KB)
    assert report.relation.name == rel
    got = [(c.environment, c.kind) for c in report.contacts]
    assert sorted(got) == sorted((e, k) for e, k, _ in want)
    for c in report.contacts:  # each within the noise of a normal wanted for its kind (a wedge has two)
        near = max(float(c.mean_normal @ (t[:3, :3] @ np.array(n, float)))
                   for e, k, n in want if (e, k) == (c.environment, c.kind))
        assert near > np.cos(np.radians(0.5 + 1e-6))


def _turn(axis, deg):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.radians(deg)
    return np.eye(3) + np.sin(r) * k + (1 - np.cos(r)) * k @ k


@pytest.mark.parametrize("name, lift", [("cube_on_its_corner.yaml", 2.5), ("tilted_block_against_wall.yaml", 2.5),
                                        ("crossed_ridges.yaml", 2.5)])
def test_an_edge_or_corner_lifted_beyond_the_tolerance_touches_nothing(name, lift):
    world = load_scene(SCENES / "polyhedra" / name, KB)
    m = world.objects[world.manipulated]
    pose = m.object2world.copy()
    pose[:3, 3] += lift * np.array([1.0, 0, 1.0])  # off the table and off the wall
    m.object2world = pose
    assert contacts(world, kb=KB).relation.name == "3d-s"



@pytest.mark.parametrize("turn, crossing", [(30.0, True), (-60.0, True), (75.0, True), (89.0, False), (90.0, False)])
def test_ridges_crossing_at_an_angle_touch_at_a_point(turn, crossing):
    """The bar turned about the vertical: crossing creases touch at one point
    with the normal across both (up). Creases parallel within the tolerance
    are no crossing: the bar's faces lie in the ridge's (a V on a V), and of
    the two solids, both convex, one plane separates them: 3d-a, its normal
    between the ridge's two upper faces' (every plane through the shared edge
    there separates them)."""
    world = load_scene(SCENES / "polyhedra" / "crossed_ridges.yaml", KB)
    m = world.objects[world.manipulated]
    spin = np.eye(4)
    spin[:3, :3] = matrix_from_rpy_deg([0, 0, turn])
    m.object2world = spin @ m.object2world
    report = contacts(world, kb=KB)
    assert report.relation.name == "3d-a"
    if crossing:
        (c,) = report.contacts
        assert (c.environment, c.kind, c.pair) == ("ridge", "point", "PL-PL")
        np.testing.assert_allclose(c.mean_normal, [0, 0, 1], atol=1e-9)
    else:
        for c in report.contacts:
            n = c.mean_normal
            assert abs(n[0]) < 1e-6 and n[2] >= abs(n[1]) - 1e-6


@pytest.mark.parametrize("yaw", [17.0, 43.7, 45.0, 46.1, 48.4, 71.0])
@pytest.mark.parametrize("frame", [None, ([31.0, -47.0, 112.0], [40.0, -25.0, 90.0])])
def test_a_plate_turned_across_the_ridge_touches_its_crest_only(yaw, frame):
    """Turned about the vertical, the plate's bottom corners and edges cross the
    ridge's top edge, within the tolerance of its sloping faces there; the plate
    runs on behind those faces, so it touches the crest alone (one line, the
    plate's normal), not the slopes (which made it 3d-c)."""
    world = load_scene(SCENES / "polyhedra" / "block_across_ridge.yaml", KB)
    m = world.objects[world.manipulated]
    spin = np.eye(4)
    spin[:3, :3] = matrix_from_rpy_deg([0, 0, yaw])
    m.object2world = spin @ m.object2world
    rot = np.eye(3)
    if frame is not None:
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = matrix_from_rpy_deg(frame[0]), frame[1]
        rot = t[:3, :3]
        for o in world.objects.values():
            o.object2world = t @ o.object2world
    report = contacts(world, kb=KB)
    assert report.relation.name == "3d-a"
    assert _summary(report, rot) == [("ridge", "line", (0.0, 0.0, 1.0))]


@pytest.mark.parametrize("joined", [False, True])
def test_a_small_block_turned_at_random_on_a_ridge_touches_it_across_one_plane(tmp_path, joined):
    """A block of 5 to 20 lowered onto a ridge in 120 orientations (every other
    one moved rigidly and perturbed): its corners, edges and faces near the
    crest come within the tolerance of both slopes at once, yet it rests on one
    plane, 3d-a, whose normal lies between the slopes' (the crest's) or is one
    of them. Convex solids keep the separating plane's contacts; the ridge made
    one solid with a far block keeps only crossings whose normal the crest's
    faces span (before: 3d-c, 8 of the 120)."""
    bad = []
    for seed in range(120):
        rng = np.random.default_rng(seed)
        text, _ = small_block_on_ridge(rng, joined)
        (tmp_path / "block.yaml").write_text(text)
        world = load_scene(tmp_path / "block.yaml", KB)
        t = moved_and_disturbed(world, rng) if seed % 2 else np.eye(4)
        report = contacts(world, kb=KB)
        normals = [t[:3, :3].T @ c.mean_normal for c in report.contacts]
        in_fan = all(abs(n[1]) < 0.03 and n[2] >= abs(n[0]) - 0.03 for n in normals)  # noise turns a crossing more
        if report.relation.name != "3d-a" or not in_fan:
            bad.append((seed, report.relation.name, np.round(normals, 3).tolist()))
    assert not bad
