"""The corners of a full-dimensional region (3d-f) are its cone's extreme rays."""

import math
import warnings

import numpy as np
from hypothesis import given, settings, strategies as st

from apo_kb import classify
from apo_kb.geometry.corners import polygon_corners
from normal_sets import GENERATORS, disguise, random_rotation


def extreme_rays(d, slack=1e-9):
    """Every ray d_i x d_j (either sense) that satisfies every constraint: the
    definition, in O(g^3)."""
    i, j = np.triu_indices(len(d), 1)
    c = np.cross(d[i], d[j])
    length = np.linalg.norm(c, axis=1)
    c = c[length > 1e-12] / length[length > 1e-12, None]
    c = np.vstack([c, -c])
    keep = np.concatenate([(part @ d.T).min(axis=1) >= -slack for part in np.array_split(c, 1 + len(c) // 4096)])
    return c[keep]


def assert_same_rays(found, expected, tol_deg):
    """Each ray of either set within the tolerance of one of the other."""
    cos = math.cos(math.radians(tol_deg) * 1.01)
    assert len(found) and len(expected)
    assert ((found @ expected.T).max(axis=1) >= cos).all()
    assert ((expected @ found.T).max(axis=1) >= cos).all()


def corners_of(normals, tol):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a division by zero would be a lost corner
        r = classify(normals, tol)
    assert r.name == "3d-f"
    return r, r.directions["corners"]


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_few_corners_are_the_extreme_rays(seed):
    rng = np.random.default_rng(seed)
    r, corners = corners_of(disguise(rng, GENERATORS["3d-f"](rng), noise_deg=0.0), 0.001)
    assert_same_rays(corners, extreme_rays(r.grouping.directions), 0.001)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_many_corners_are_the_extreme_rays(seed):
    """A cap of 80 to 300 scattered directions: over 64 groups, qhull's hull."""
    rng = np.random.default_rng(seed)
    c = random_rotation(rng)[:, 2]
    pts = c + rng.normal(scale=rng.uniform(0.05, 0.4), size=(int(rng.integers(80, 300)), 3))
    pts = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    r, corners = corners_of(pts[pts @ c > 0.2], 0.05)
    assert len(r.grouping.counts) > 64
    assert_same_rays(corners, extreme_rays(r.grouping.directions), 0.05)


def region_with_a_corner_at_ninety_degrees(rng, n_spread):
    """Two normals x and y whose mid-direction is the centre, and others
    farther along it: z is a corner 90 degrees from the centre."""
    c = np.array([0.6, 0.6, 0.5]) / np.linalg.norm([0.6, 0.6, 0.5])
    pts = c + rng.normal(scale=0.08, size=(n_spread, 3))
    pts = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    return np.vstack([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], pts[pts[:, 2] > 0.05]])


def test_a_corner_ninety_degrees_from_the_centre_is_found():
    """Once a ZeroDivisionWarning and a corner lost above 64 groups."""
    rng = np.random.default_rng(3)
    for n_spread, tol in ((150, 0.5), (6, 0.5), (150, 0.001)):
        rot = random_rotation(rng)
        normals = region_with_a_corner_at_ninety_degrees(rng, n_spread) @ rot.T
        r, corners = corners_of(normals, tol)
        np.testing.assert_allclose(r.directions["centre"], rot @ [math.sqrt(0.5), math.sqrt(0.5), 0], atol=1e-9)
        assert (corners @ (rot @ [0, 0, 1.0])).max() > 1 - 1e-12
        assert_same_rays(corners, extreme_rays(r.grouping.directions), tol)


def test_corners_go_round_the_region_and_rotate_with_it():
    """Consecutive corners are the ends of one edge: the polygon of a square
    pyramid's four faces, listed in order (either way round)."""
    h = math.radians(20.0)
    square = np.array([[math.cos(h) * math.cos(a), math.cos(h) * math.sin(a), math.sin(h)]
                       for a in np.radians([0.0, 90.0, 180.0, 270.0])])
    rng = np.random.default_rng(8)
    for _ in range(5):
        rot = random_rotation(rng)
        d = square[rng.permutation(4)] @ rot.T
        corners = polygon_corners(d, rot @ [0, 0, 1.0], 0.001)
        assert len(corners) == 4
        for a, b in zip(corners, np.roll(corners, -1, axis=0)):  # one face holds both ends of an edge
            assert (np.abs(d @ a) < 1e-12).sum() == 2 and (np.abs(d @ b) < 1e-12).sum() == 2
            assert ((np.abs(d @ a) < 1e-12) & (np.abs(d @ b) < 1e-12)).sum() == 1
