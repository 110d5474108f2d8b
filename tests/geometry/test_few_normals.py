"""The few-normals path (plain floats) decides as the general path (numpy) does."""

import zlib

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from apo_kb import classify
from apo_kb.geometry import classifier
from apo_kb.geometry.classifier import check_normals, unit_rows_plain
from apo_kb.geometry.few_normals import classify_few
from apo_kb.geometry.relations import RELATION_NAMES
from apo_kb.geometry.vectors import PLAIN_LIMIT
from normal_sets import GENERATORS, disguise, perturb


def general(normals, tol):
    return classifier._classify_general(check_normals(normals), tol)


def assert_same(normals, tol=1.5):
    few = classify_few(unit_rows_plain(normals), tol)
    grouping, name, directions, margin, _ = general(normals, tol)
    if few is None:  # the general path decides: classify must give its answer
        assert classify(normals, tol).name == name
        return None
    g, n, d, m, rows = few
    np.testing.assert_array_equal(np.array(rows), g.directions)
    assert n == name, (n, name, np.asarray(normals).tolist())
    assert set(d) == set(directions)
    for key, v in directions.items():
        np.testing.assert_allclose(d[key], v, atol=1e-9, err_msg=key)
    assert (m is None) == (margin is None)
    if m is not None:
        assert m == pytest.approx(margin, abs=1e-9)
    np.testing.assert_array_equal(g.labels, grouping.labels)
    np.testing.assert_array_equal(g.counts, grouping.counts)
    np.testing.assert_allclose(g.directions, grouping.directions, atol=1e-12)
    return name


@pytest.mark.parametrize("name", RELATION_NAMES[1:])
@pytest.mark.parametrize("noise", [0.0, 0.5])
def test_every_relation_the_same_on_both_paths(name, noise):
    rng = np.random.default_rng(zlib.crc32(f"{name} {noise}".encode()))
    decided = 0
    for _ in range(80):
        v = disguise(rng, GENERATORS[name](rng), noise_deg=noise)
        if len(v) <= PLAIN_LIMIT:
            decided += assert_same(v) == name
    assert decided >= 40  # the few path decides the sets a step hands it


@pytest.mark.parametrize("tol", [0.001, 0.5, 3.0])
def test_exact_tolerances_the_same(tol):
    rng = np.random.default_rng([7, int(tol * 1000)])
    for name in RELATION_NAMES[1:]:
        for _ in range(10):
            v = disguise(rng, GENERATORS[name](rng), noise_deg=0.0)
            if len(v) <= PLAIN_LIMIT:
                assert_same(v, tol)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.integers(1, PLAIN_LIMIT), st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.3, 2.0]))
def test_random_sets_the_same(n, seed, spread):
    """Random directions, and clusters of close ones (the links and the split)."""
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(max(1, n // 3), 3))
    v = base[rng.integers(0, len(base), size=n)]
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    if spread:
        v = perturb(rng, v, spread)
    assert_same(v)


def test_a_wide_cluster_goes_to_the_general_path():
    """A chain of normals 1 degree apart spans 6 degrees: the general path splits it."""
    a = np.radians(np.arange(7.0))
    v = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    assert classify_few(unit_rows_plain(v), 1.5) is None
    r = classify(v)
    assert r.name == "3d-c" and len(r.groups) > 1  # an arc of 6 degrees


@pytest.mark.parametrize("normals", [
    [[0, 0, 3], [1, 1, 0], [-2, 0.5, 0.25]], [0, 0, 7.0], [[1e-120, 0, 1e-120]] * 3, [[1e140, 2e140, 0]] * 32])
def test_the_plain_unit_rows_are_check_normals_own(normals):
    np.testing.assert_allclose(unit_rows_plain(normals), check_normals(normals), rtol=0, atol=1e-15)


@pytest.mark.parametrize("normals", [
    [], [[0, 0, 1]] * 33, [[0, 0, 1], [0, 0, float("nan")]], [[0, 0, 1], [0, 0, 0]], [[1e-200, 0, 0], [1, 0, 0]],
    [[1e200, 0, 0]], [[0, 1]], [["a", "b", "c"]], [[[0, 0, 1]]]])
def test_what_the_plain_rows_cannot_take_is_left_to_check_normals(normals):
    assert unit_rows_plain(normals) is None


@pytest.mark.parametrize("n", [12, 16, 24, 32])
def test_many_corners_of_few_normals_are_checked_against_every_normal(n):
    """A countersink sampled at few normals: a 3d-f region with a corner a
    normal; the check of the corners against the normals took the few
    path's tuples for an array once there were more than 256 products."""
    e = np.radians(20.0)
    phi = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    ring = np.stack([np.cos(e) * np.cos(phi), np.cos(e) * np.sin(phi), np.full(n, np.sin(e))], axis=1)
    result = classify(ring)
    assert result.name == "3d-f" and len(result.directions["corners"]) == n
    assert (result.directions["corners"] @ ring.T).min() > -1e-9
