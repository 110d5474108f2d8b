"""Every pose confirmed by every camera (issue 29, item 3): a posed part that
would hide what a camera saw behind it, stand where it saw nothing, or leave
arrived points unexplained is contradicted; one that agrees is confirmed."""

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.geometry.poses import matrix_about_axis
from apo_kb.geometry.twists import twist_freedom
from apo_kb.observation.cameras import look_at
from apo_kb.observation.confirmation import (ConfirmLimits, FreeSpace, confirm, doubt_of_freedom, free_uncertainty,
                                             hide_margin_mm, unexplained_share)
from apo_kb.observation.registration import fit_covariance, surface_model

#: A camera 500 mm over the origin, looking down; the table at z = 0 fills the
#: left of its image, the right is empty space (no return).
CAM = look_at("top", eye=(0.0, 0.0, 500.0), target=(0.0, 0.0, 0.0), size=(160, 120), fov_y_deg=40.0)


def _table_depth(noise=0.0, seed=0):
    """What CAM sees: the table at 500 mm where x < 40 in the world, nothing beyond."""
    w, h = CAM.size
    v, u = np.mgrid[0:h, 0:w]
    ray = np.linalg.inv(CAM.K) @ np.stack([u.ravel(), v.ravel(), np.ones(u.size)])
    world = CAM.camera2world[:3, :3] @ (ray * 500.0)
    depth = np.where(world[0] + CAM.eye[0] < 40.0, 500.0, 0.0).reshape(h, w)
    return depth + np.random.default_rng(seed).normal(0.0, noise, depth.shape) * (depth > 0)


TILE = surface_model(*(lambda m: (m.vertices, m.faces))(trimesh.creation.box((40.0, 40.0, 2.0))), spacing=1.0)


def _tile_at(x, y, z=-1.0, yaw=0.0):
    """The tile's pose lying on the table (its top at z + 1)."""
    t = np.eye(4)
    t[:3, :3] = matrix_about_axis([0, 0, 1], yaw)
    t[:3, 3] = (x, y, z)
    return t


def test_a_tile_on_the_table_is_confirmed_and_one_above_it_hides_the_table():
    space = FreeSpace(TILE, [CAM], [_table_depth()], [hide_margin_mm(0.0)])
    on, lifted = space.checks(_tile_at(-60.0, 0.0))[0], space.checks(_tile_at(-60.0, 0.0, 30.0))[0]
    assert on.hidden == 0.0 and on.void == 0.0 and on.left_out is None and on.facing > 500
    assert lifted.hidden > 0.95


def test_a_tile_over_the_empty_space_stands_where_the_camera_saw_nothing():
    space = FreeSpace(TILE, [CAM], [_table_depth()], [hide_margin_mm(0.0)])
    c = space.checks(_tile_at(90.0, 0.0))[0]
    assert c.void > 0.95 and c.hidden == 0.0
    verdict = confirm(space, TILE, _tile_at(90.0, 0.0), np.zeros((0, 3)), None, 3.0)
    assert not verdict.confirmed
    assert verdict.contradictions[0].startswith("camera top: 100% of the part's surface facing it stands where it "
                                                "saw nothing (at most 5%)")


def test_missing_pixels_at_random_are_not_empty_space():
    """A sensor's holes, one pixel here and there, do not contradict a pose."""
    depth = _table_depth()
    rng = np.random.default_rng(3)
    depth[rng.random(depth.shape) < 0.05] = 0.0
    c = FreeSpace(TILE, [CAM], [depth], [hide_margin_mm(0.0)]).checks(_tile_at(-60.0, 0.0))[0]
    assert c.void == 0.0


def test_a_camera_that_does_not_see_the_part_is_left_out_with_its_reason():
    space = FreeSpace(TILE, [CAM], [_table_depth()], [hide_margin_mm(0.0)])
    c = space.checks(_tile_at(-2000.0, 0.0))[0]
    assert c.left_out == "sees 0 of the part's samples (fewer than 30)" and c.facing == 0
    verdict = confirm(space, TILE, _tile_at(-2000.0, 0.0), np.zeros((0, 3)), None, 3.0)
    assert verdict.contradictions == ["no camera sees enough of the part: top sees 0 of the part's samples "
                                      "(fewer than 30)"]


def test_points_no_object_explains_contradict_the_pose():
    space = FreeSpace(TILE, [CAM], [_table_depth()], [hide_margin_mm(0.0)])
    pose = _tile_at(-60.0, 0.0)
    on_tile = np.column_stack([np.linspace(-75, -45, 50), np.zeros(50), np.zeros(50)])
    stray = on_tile + (0.0, 0.0, 25.0)
    assert confirm(space, TILE, pose, on_tile, None, 3.0).confirmed
    verdict = confirm(space, TILE, pose, np.vstack([on_tile, stray]), None, 3.0)
    assert verdict.unexplained == pytest.approx(0.5)
    assert verdict.contradictions == ["50% of the points that arrived are explained by no object (at most 10%)"]


@settings(max_examples=10)
@given(yaw=st.floats(-180.0, 180.0), x=st.floats(-110.0, -20.0), y=st.floats(-40.0, 40.0),
       noise=st.floats(0.0, 2.0), seed=st.integers(0, 100))
def test_the_true_pose_is_confirmed_at_any_yaw_place_and_noise(yaw, x, y, noise, seed):
    """Rotation and noise: the tile on the table, turned and placed anywhere on
    it, seen at up to 2 mm of depth noise, is confirmed; lifted by the margin
    and 5 mm more it is not."""
    space = FreeSpace(TILE, [CAM], [_table_depth(noise, seed)], [hide_margin_mm(noise)])
    assert confirm(space, TILE, _tile_at(x, y, yaw=yaw), np.zeros((0, 3)), None, 3.0).confirmed
    lift = hide_margin_mm(noise) + 5.0
    assert not confirm(space, TILE, _tile_at(x, y, lift, yaw), np.zeros((0, 3)), None, 3.0).confirmed


@settings(max_examples=20)
@given(seed=st.integers(0, 1000), copies=st.integers(1, 3))
def test_the_unexplained_share_ignores_order_and_duplication(seed, copies):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-30.0, 30.0, (80, 3)) + (-60.0, 0.0, 0.0)
    pose = _tile_at(-60.0, 0.0)
    share = unexplained_share(pts, TILE, pose, None, 3.0)
    assert unexplained_share(rng.permutation(pts), TILE, pose, None, 3.0) == pytest.approx(share)
    assert unexplained_share(np.tile(pts, (copies, 1)), TILE, pose, None, 3.0) == pytest.approx(share)


def test_the_limits_decide():
    space = FreeSpace(TILE, [CAM], [_table_depth()], [hide_margin_mm(0.0)], ConfirmLimits(void=1.0))
    assert confirm(space, TILE, _tile_at(90.0, 0.0), np.zeros((0, 3)), None, 3.0).confirmed


def _tile_points(pose, sides: bool, noise: float, seed: int):
    """Points (n, 3), normals and eyes of the posed tile's top (and, with
    ``sides``, its four sides), with ``noise`` along each normal."""
    rng = np.random.default_rng(seed)
    m = TILE
    keep = (m.normals[:, 2] > 0.9) | (sides & (np.abs(m.normals[:, 2]) < 0.1))
    p = m.points[keep] @ pose[:3, :3].T + pose[:3, 3]
    n = m.normals[keep] @ pose[:3, :3].T
    p = p + n * rng.normal(0.0, noise, (len(p), 1))
    return p, n, p + 300.0 * n


def _on_table(pose):
    """The twists a tile lying on the table keeps: two shifts and its turn."""
    corners = (np.array([[-20, -20, -1], [20, -20, -1], [20, 20, -1], [-20, 20, -1]]) @ pose[:3, :3].T
               + pose[:3, 3])
    return twist_freedom(corners, np.tile([0.0, 0.0, 1.0], (4, 1)))


@settings(max_examples=10)
@given(yaw=st.floats(-180.0, 180.0), noise=st.floats(0.2, 1.0), seed=st.integers(0, 100))
def test_the_free_turn_of_a_tile_seen_only_from_above_is_unknown(yaw, noise, seed):
    """Rotation and noise: its top fixes what the table fixes anyway; the turn
    and the shifts the table leaves free only its sides can show (2 mm tall:
    at 1.5 mm of noise they leave the turn 1.3 degrees open)."""
    pose = _tile_at(-60.0, 0.0, yaw=yaw)
    top = _tile_points(pose, False, noise, seed)
    turn, shift = free_uncertainty(fit_covariance(TILE, pose, *top, 3.0 + 2 * noise), _on_table(pose))
    assert turn > 10.0 and shift > 10.0
    assert doubt_of_freedom(turn, shift, ConfirmLimits()).startswith(
        "the cameras leave what the contacts leave free uncertain (three standard deviations of the fit): its free "
        "turn by")
    whole = _tile_points(pose, True, noise, seed)
    turn, shift = free_uncertainty(fit_covariance(TILE, pose, *whole, 3.0 + 2 * noise), _on_table(pose))
    assert turn < 1.0 and shift < 0.5
    assert doubt_of_freedom(turn, shift, ConfirmLimits()) is None


@settings(max_examples=10)
@given(seed=st.integers(0, 1000))
def test_the_uncertainty_ignores_the_order_and_duplication_of_the_points(seed):
    pose = _tile_at(-60.0, 0.0, yaw=17.0)
    p, n, e = _tile_points(pose, True, 0.8, seed)
    k = np.random.default_rng(seed).permutation(len(p))
    a = free_uncertainty(fit_covariance(TILE, pose, p, n, e, 4.6), _on_table(pose))
    b = free_uncertainty(fit_covariance(TILE, pose, p[k], n[k], e[k], 4.6), _on_table(pose))
    c = free_uncertainty(fit_covariance(TILE, pose, np.vstack([p, p]), np.vstack([n, n]), np.vstack([e, e]), 4.6),
                         _on_table(pose))
    assert a == pytest.approx(b)
    # twice the same points: the same residuals, twice the information
    assert np.multiply(c, np.sqrt(2.0)) == pytest.approx(a)


def test_a_turn_about_an_axis_of_symmetry_does_not_count():
    pose = _tile_at(-60.0, 0.0)
    top = _tile_points(pose, False, 0.5, 1)
    cov = fit_covariance(TILE, pose, *top, 4.0)
    assert free_uncertainty(cov, _on_table(pose), axes=[(0.0, 0.0, 1.0)])[0] == 0.0
    assert free_uncertainty(cov, None) == (0.0, 0.0)
