"""Directional groups: the KD-tree path links exactly what the all-pairs matrix does."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import classify
from apo_kb.geometry import grouping


@settings(max_examples=60)
@given(seed=st.integers(0, 2**20), n=st.integers(2, 400), kind=st.sampled_from(["sphere", "clusters", "cap"]),
       tol=st.sampled_from([0.5, 1.5, 4.0]))
def test_kd_tree_components_equal_the_dense_ones(seed, n, kind, tol):
    rng = np.random.default_rng(seed)
    if kind == "sphere":
        v = rng.normal(size=(n, 3))
    elif kind == "clusters":
        v = np.repeat(rng.normal(size=(n // 10 + 1, 3)), 10, axis=0)[:n] + rng.normal(scale=0.004, size=(n, 3))
    else:
        th, ph = np.radians(rng.uniform(0, 20, n)), rng.uniform(0, 2 * np.pi, n)
        v = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], 1)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    np.testing.assert_array_equal(grouping._components(v, tol), grouping._dense_components(v, tol))


def test_many_repeats_of_one_normal_are_one_group():
    """20,000 copies of one normal (what curved contacts hand over) make one group,
    without an all-pairs matrix (3 GB)."""
    r = classify(np.tile([[0, 0, 1.0]], (20000, 1)))
    assert r.name == "3d-a" and len(r.groups) == 1 and r.groups[0].count == 20000
