"""Property tests of the classifier: the relation of a set of contact normals does
not depend on the frame, the order, repeats, lengths, or noise within the tolerance,
and its region's directions move with the frame."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from apo_kb import classify
from apo_kb.geometry.relations import RELATION_NAMES
from normal_sets import GENERATORS, perturb

quaternions = arrays(np.float64, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1)


def rotation(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def case(name, seed):
    return GENERATORS[name](np.random.default_rng(seed))


@given(name=st.sampled_from(RELATION_NAMES), seed=st.integers(0, 2**16), q=quaternions)
def test_rotation_moves_the_region_with_the_frame(name, seed, q):
    base = case(name, seed)
    r = rotation(q)
    a, b = classify(base), classify(base @ r.T if len(base) else base)
    assert a.name == b.name == name
    if a.centre is not None and name != "3d-e":  # 3d-e's axis has two senses
        np.testing.assert_allclose(b.centre, r @ a.centre, atol=1e-6)


@given(name=st.sampled_from(RELATION_NAMES), seed=st.integers(0, 2**16), data=st.data())
def test_permutation_duplication_and_scale_change_nothing(name, seed, data):
    base = case(name, seed)
    if len(base) == 0:
        return
    n = len(base)
    order = data.draw(st.permutations(range(n)))
    repeats = data.draw(st.lists(st.integers(1, 4), min_size=n, max_size=n))
    scales = data.draw(st.lists(st.floats(1e-3, 1e3), min_size=n, max_size=n))
    v = base[list(order)] * np.array(scales)[:, None]
    v = np.repeat(v, repeats, axis=0)
    assert classify(v).name == classify(base).name == name


@given(name=st.sampled_from(RELATION_NAMES), seed=st.integers(0, 2**16), noise=st.floats(0, 0.5))
def test_noise_within_the_tolerance_changes_nothing(name, seed, noise):
    """Every normal tilted by up to 0.5 degrees (the default tolerance is 1.5)."""
    base = case(name, seed)
    noisy = perturb(np.random.default_rng(seed + 1), base, max_deg=noise) if len(base) else base
    assert classify(noisy).name == name
