"""Registration of a model to depth points, symmetry, and the orientation clean-up."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import build_shape, load_scene
from apo_kb.geometry.poses import matrix_about_axis, matrix_from_rotvec, rotation_angle_deg
from apo_kb.observation.alignment import align_orientation
from apo_kb.observation.hand import fit_superquadric
from apo_kb.observation.registration import least_turn, register, starts_about, surface_model, symmetry_axes
from helpers import SCENES

L_SHAPE = {"union": [{"box": {"size": [60, 20, 20]}},
                     {"box": {"size": [20, 40, 20]}, "pose": {"position": [20, 20, 0]}},
                     {"box": {"size": [20, 20, 30]}, "pose": {"position": [-20, 0, 15]}}]}


@pytest.fixture(scope="module")
def l_model():
    b = build_shape(L_SHAPE)
    return surface_model(b.vertices, b.triangles)


def _seen(model, pose, eye, rng, noise, n=1500):
    """Points of the posed model that face ``eye``, with their normals, noisy."""
    p = model.points @ pose[:3, :3].T + pose[:3, 3]
    nrm = model.normals @ pose[:3, :3].T
    facing = np.einsum("ij,ij->i", nrm, eye - p) > 0.2 * np.linalg.norm(eye - p, axis=1)
    idx = rng.choice(np.flatnonzero(facing), n, replace=False)
    return p[idx] + rng.normal(0, noise, (n, 3)), nrm[idx]


@settings(max_examples=5)
@given(seed=st.integers(0, 2**16), noise=st.sampled_from([0.0, 0.3]), turn=st.sampled_from([0, 90, 180]))
def test_register_recovers_the_pose_of_an_asymmetric_part(l_model, seed, noise, turn):
    """A part seen from one side, turned by a multiple of 90 degrees and a few
    degrees more and moved: the fit is within 0.3 mm and 0.5 degrees."""
    rng = np.random.default_rng(seed)
    pose = np.eye(4)
    pose[:3, :3] = matrix_about_axis((0, 0, 1), turn) @ matrix_from_rotvec(rng.normal(0, 0.08, 3))
    pose[:3, 3] = rng.uniform(-100, 100, 3)
    eye = pose[:3, 3] + np.array([300.0, -300.0, 400.0])   # three sides in view: nothing slides
    pts, nrm = _seen(l_model, pose, eye, rng, noise)
    eyes = np.broadcast_to(eye, pts.shape)
    fits = register(l_model, pts, nrm, eyes, starts_about(np.eye(3)))
    best = fits[0].object2world
    assert np.linalg.norm(best[:3, 3] - pose[:3, 3]) < 0.3
    assert rotation_angle_deg(best[:3, :3].T @ pose[:3, :3]) < 0.5
    # the order and duplication of the points change nothing that matters
    perm = rng.permutation(len(pts))
    again = register(l_model, np.vstack([pts[perm], pts[:200]]), np.vstack([nrm[perm], nrm[:200]]),
                     np.broadcast_to(eye, (len(pts) + 200, 3)), starts_about(np.eye(3)))[0].object2world
    assert np.linalg.norm(again[:3, 3] - best[:3, 3]) < 0.3
    assert rotation_angle_deg(again[:3, :3].T @ best[:3, :3]) < 0.5


def test_symmetry_axes_of_a_bolt_a_box_and_a_ball():
    def axes(spec):
        b = build_shape(spec)
        return symmetry_axes(surface_model(b.vertices, b.triangles))

    bolt = {"union": [{"cylinder": {"radius": 4, "height": 16}, "pose": {"position": [0, 0, -8]}},
                      {"cylinder": {"radius": 7, "height": 5}, "pose": {"position": [0, 0, 2.5]}}]}
    found = axes(bolt)
    assert len(found) == 1 and abs(abs(found[0][2]) - 1) < 1e-9
    assert axes({"box": {"size": [40, 30, 20]}}) == []
    assert axes(L_SHAPE) == []
    assert len(axes({"sphere": {"radius": 10}})) == 3


def test_least_turn_undoes_an_unobservable_spin_about_the_axis():
    b = build_shape({"cylinder": {"radius": 8, "height": 180}, "pose": {"rpy": [0, 90, 0]}})
    m = surface_model(b.vertices, b.triangles)
    prev = matrix_about_axis((0, 0, 1), 30)
    spun = np.eye(4)
    spun[:3, :3] = prev @ matrix_about_axis((1, 0, 0), 41.0)   # about the bar's own axis (x)
    spun[:3, 3] = [5, 6, 7]
    out = least_turn(m, spun, prev, symmetry_axes(m))
    assert rotation_angle_deg(out[:3, :3].T @ prev) < 1e-4
    centre = lambda t: t[:3, :3] @ m.centre + t[:3, 3]   # noqa: E731
    np.testing.assert_allclose(centre(out), centre(spun), atol=1e-9)


@pytest.mark.parametrize("tilt, turned", [(0.0, 0.0), (2.0, 2.0), (3.5, 3.5), (6.0, 0.0)])
def test_align_orientation_turns_a_tilted_block_flat_on_the_table(tilt, turned):
    w = load_scene(SCENES / "relations/3d-a_block_on_table.yaml")
    m = w.manipulated or "block"
    t = w.objects[m].object2world.copy()
    t[:3, :3] = matrix_about_axis((1, 1, 0), tilt) @ t[:3, :3]
    w.objects[m].object2world = t
    a = align_orientation(w, m)
    assert a.angle_deg == pytest.approx(turned, abs=1e-6)
    if turned:
        assert rotation_angle_deg(a.object2world[:3, :3]) < 1e-4
        assert a.pairs == ("plane on table",)


def test_superquadric_fit_finds_a_hand_from_its_visible_half():
    rng = np.random.default_rng(5)
    d = rng.normal(size=(4000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    pts = d * [22.0, 40.0, 45.0] + [10.0, -20.0, 90.0]
    seen = pts[d[:, 0] + d[:, 2] > 0]   # the half facing a camera
    sq = fit_superquadric(seen + rng.normal(0, 0.5, seen.shape))
    assert np.linalg.norm(sq.centre - [10.0, -20.0, 90.0]) < 8.0
    assert fit_superquadric(seen[:10]) is None


def test_align_orientation_uses_a_face_and_a_shaft_on_one_line():
    """A nut on a stud, tilted: its face points down and its bore up, one line."""
    w = load_scene(SCENES / "papers/000_assembly/s5_nut-2.yaml")
    t = w.objects["nut-2"].object2world.copy()
    t[:3, :3] = matrix_about_axis((0, 1, 0), -1.9) @ t[:3, :3]
    w.objects["nut-2"].object2world = t
    a = align_orientation(w, "nut-2")
    assert a.angle_deg == pytest.approx(1.9, abs=1e-6)
    assert rotation_angle_deg(a.object2world[:3, :3]) < 1e-4
