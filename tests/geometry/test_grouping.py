"""Directional groups: the KD-tree path links exactly what the all-pairs matrix does."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb import classify
from apo_kb.geometry import grouping
from apo_kb.geometry.grouping import Grouping, grouping_of
from apo_kb.geometry.direction_links import linked_components
from normal_sets import GENERATORS, dense_set, disguise, random_rotation


@settings(max_examples=60, derandomize=True)
@given(seed=st.integers(0, 2**20), n=st.integers(2, 1500),
       kind=st.sampled_from(["sphere", "clusters", "cap", "dense cap"]), tol=st.sampled_from([0.5, 1.5, 4.0]))
def test_kd_tree_components_equal_the_dense_ones(seed, n, kind, tol):
    """Both large-set paths (a KD-tree's pairs for sparse sets, linked cells for
    dense ones) give the all-pairs matrix's components."""
    rng = np.random.default_rng(seed)
    if kind == "sphere":
        v = rng.normal(size=(n, 3))
    elif kind == "clusters":
        v = np.repeat(rng.normal(size=(n // 10 + 1, 3)), 10, axis=0)[:n] + rng.normal(scale=0.004, size=(n, 3))
    else:
        th = np.radians(rng.uniform(0, 20 if kind == "cap" else 3 * tol, n))
        ph = rng.uniform(0, 2 * np.pi, n)
        v = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], 1)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    np.testing.assert_array_equal(linked_components(v, tol), grouping._dense_components(v, tol))


def test_many_repeats_of_one_normal_are_one_group():
    """20,000 copies of one normal (what curved contacts hand over) make one group,
    without an all-pairs matrix (3 GB)."""
    r = classify(np.tile([[0, 0, 1.0]], (20000, 1)))
    assert r.name == "3d-a" and len(r.groups) == 1 and r.groups[0].count == 20000


@pytest.mark.parametrize("name", [k for k in GENERATORS if k != "3d-s"])
@settings(max_examples=8, derandomize=True, deadline=None)
@given(seed=st.integers(0, 2**20), n=st.sampled_from([100, 300, 1500, 6000, 16384, 30000]))
def test_large_sets_classify_right_and_groups_stay_narrow(name, seed, n):
    """Hundreds to thousands of normals as curved contacts give them (arcs,
    rings, caps, spheres): the right relation under rotation, permutation,
    duplication and 0.5 degree noise, groups that partition the input, and every
    member within the tolerance of its group's direction. (Sets like these found a noisy half
    circle read as 3d-c from its groups' wider gap, and hemispheres read as 3d-i
    from axes fitted to two close antipodal pairs.)"""
    rng = np.random.default_rng(seed)
    v = disguise(rng, dense_set(rng, name, n), duplicate=False)
    v = np.vstack([v, v[: n // 10]])  # duplicates, as shared mesh vertices give
    r = classify(v)
    assert r.name == name
    unit = v / np.linalg.norm(v, axis=1, keepdims=True)
    members = np.concatenate([np.array(g.members) for g in r.groups])
    assert np.array_equal(np.sort(members), np.arange(len(v)))
    g = r.grouping
    assert (np.einsum("ij,ij->i", unit, g.directions[g.labels]) >= np.cos(np.radians(1.5)) - 1e-12).all()
    rot = random_rotation(rng)
    assert classify((v @ rot.T)[rng.permutation(len(v))]).name == name


def test_a_grouping_reads_as_arrays_and_is_immutable():
    from apo_kb import classify

    g = classify([[0, 0, 1], [0, 0, 2], [1, 0, 0]]).grouping  # built from lists by the few-normals path
    assert g.labels.dtype == np.intp and g.labels.tolist() == [0, 0, 1]
    assert g.directions.shape == (2, 3) and g.counts.tolist() == [2, 1]
    assert g.labels is g.labels  # made an array once
    with pytest.raises(AttributeError, match="Grouping is immutable: cannot set 'labels'"):
        g.labels = np.zeros(3)


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_dense_sets_at_three_tolerances_classify_right(seed):
    """At a tolerance as small as the noise (0.5 degrees) hundreds of groups
    fall in the band between a plane and space, where the plane is searched:
    every pair of groups cost O(g^3) time and memory (seconds and gigabytes at
    3,000 normals); a sample's pairs read 3d-d as 3d-g and 3d-e as 3d-h."""
    rng = np.random.default_rng(seed)
    for name in list(GENERATORS)[1:]:
        for n in (40, 100, 300, 700, 1500, 3000, 8000):
            for tol in (0.5, 1.5, 3.0):
                v = disguise(rng, dense_set(rng, name, n), duplicate=bool(rng.integers(2)))
                r = classify(v, tol)
                assert r.name == name, (name, n, tol)
                unit = v / np.linalg.norm(v, axis=1, keepdims=True)
                g = r.grouping
                assert (np.einsum("ij,ij->i", unit, g.directions[g.labels]) >= np.cos(np.radians(tol)) - 1e-12).all()


def test_a_deferred_grouping_is_made_once_when_first_read():
    made = []

    def make():
        made.append(1)
        return grouping_of(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]))

    g = Grouping.deferred(make)
    assert not made
    assert g.counts.tolist() == [2, 1] and g.labels.tolist() == [0, 1, 0]
    assert repr(g) == "Grouping(2 groups of 3 directions)" and len(g.groups) == 2 and made == [1]
    with pytest.raises(AttributeError, match="Grouping is immutable"):
        g.counts = None
