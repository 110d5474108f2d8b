"""Cameras: projection and back-projection are inverse, BOP entries are checked."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.errors import InputError
from apo_kb.observation.cameras import cameras_around, check_camera, look_at


@settings(max_examples=40)
@given(seed=st.integers(0, 2**16), az=st.floats(-180, 180), el=st.floats(10, 85))
def test_back_projection_inverts_projection(seed, az, el):
    rng = np.random.default_rng(seed)
    target = rng.uniform(-200, 200, 3)
    eye = target + 600 * np.array([np.cos(np.radians(el)) * np.cos(np.radians(az)),
                                   np.cos(np.radians(el)) * np.sin(np.radians(az)), np.sin(np.radians(el))])
    cam = look_at("c", eye, target, size=(64, 48))
    uv, z = cam.pixels_from_points(target[None])
    np.testing.assert_allclose(uv[0], cam.K[:2, 2], atol=1e-6)   # it looks at its target
    # a depth image of random depths comes back to the points it was made of
    depth = rng.uniform(300, 900, (48, 64))
    pts = cam.points_from_depth(depth)
    uv, z = cam.pixels_from_points(pts)
    v, u = np.mgrid[0:48, 0:64]
    np.testing.assert_allclose(uv, np.stack([u.ravel(), v.ravel()], axis=1), atol=1e-6)
    np.testing.assert_allclose(z, depth.ravel(), rtol=1e-9)


def test_normals_of_a_plane_face_the_camera():
    cam = look_at("c", [0, -400, 400], [0, 0, 0], size=(80, 60))
    # depth of the plane z = 0 seen by the camera
    v, u = np.mgrid[0:60, 0:80]
    rays = np.stack([(u - cam.K[0, 2]) / cam.K[0, 0], (v - cam.K[1, 2]) / cam.K[1, 1], np.ones(u.shape)], axis=2)
    r, t = cam.camera2world[:3, :3], cam.camera2world[:3, 3]
    dirs = rays @ r.T
    depth = -t[2] / dirs[:, :, 2]
    n = cam.normals_from_depth(depth)
    inner = np.linalg.norm(n, axis=1) > 0
    assert inner.sum() > 0.8 * n.shape[0]
    np.testing.assert_allclose(n[inner], np.tile([0, 0, 1.0], (inner.sum(), 1)), atol=1e-6)


def test_bop_entries_round_trip_and_are_checked():
    cam = cameras_around([0, 0, 0], [100, 100, 50], 2)[1]
    again = check_camera("cam1", cam.to_bop(), cam.size, "scene_camera.json")
    np.testing.assert_allclose(again.world2camera, cam.world2camera, atol=1e-12)
    bad = dict(cam.to_bop(), cam_R_w2c=[1, 0, 0, 0, 1, 0, 0, 0, 2])
    with pytest.raises(InputError, match="scene_camera.json: expected cam_R_w2c to be a rotation matrix"):
        check_camera("c", bad, cam.size, "scene_camera.json")
    with pytest.raises(InputError, match="expected positive focal lengths"):
        check_camera("c", dict(cam.to_bop(), cam_K=[0, 0, 1, 0, 0, 1, 0, 0, 1]), cam.size, "x")
    with pytest.raises(InputError, match="expected cam_K .9 numbers."):
        check_camera("c", {"cam_K": [1, 2]}, cam.size, "x")
