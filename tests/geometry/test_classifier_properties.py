"""Property tests of the classifier: the relation of a set of contact normals does
not depend on the frame, the order, repeats, lengths, or noise within the tolerance,
and its region's directions move with the frame."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from apo_kb import classify
from apo_kb.geometry.axes import antipodal_axes
from apo_kb.geometry.cones import deepest_facet_direction, surrounds_origin
from apo_kb.geometry.relations import RELATION_NAMES
from normal_sets import GENERATORS, perturb, random_rotation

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


def fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = k * np.pi * (3 - np.sqrt(5))
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


@given(seed=st.integers(0, 2**16), n=st.integers(4, 400), spread=st.floats(0.05, 3.0), lift=st.floats(-1.0, 1.0))
def test_the_tetrahedron_certificate_never_claims_a_region_empty_that_is_not(seed, n, spread, lift):
    # Clustered, lifted and sparse sets: when four directions are said to hold
    # the origin deeper than a depth, no direction clears every one by less.
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3)) * [spread, spread, 1.0] + [0.0, 0.0, lift]
    d /= np.linalg.norm(d, axis=1)[:, None]
    for depth in (0.0, 0.05, 0.3):
        if surrounds_origin(d, depth):
            best, value = deepest_facet_direction(d)
            assert value < -depth


@given(q=quaternions, n=st.integers(100, 5000))
def test_a_ball_of_directions_in_any_frame_is_proved_empty(q, n):
    ball = fibonacci_sphere(n) @ rotation(q).T
    assert surrounds_origin(ball, np.sin(np.radians(2.0)))
    assert classify(ball).name == "3d-i"
    half = ball[ball @ rotation(q)[:, 2] >= 0]  # a closed hemisphere's region is its pole: not empty
    assert not surrounds_origin(half, 0.0)


@given(seed=st.integers(0, 2**16), half=st.floats(45.0, 95.0), tol=st.floats(0.01, 5.0), n=st.integers(20, 600),
       rim=st.booleans())
def test_antipodal_axes_are_found_exactly_when_some_pair_is_within_the_tolerance_of_opposite(seed, half, tol, n, rim):
    # Caps up to and beyond a hemisphere, with and without a crowded rim: the
    # search only along the band where pairs can lie must not drop one.
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    d = rng.normal(size=(n, 3))
    if rim:
        d -= 0.98 * np.outer(d @ axis, axis)
    d /= np.linalg.norm(d, axis=1)[:, None]
    d = d[d @ axis >= np.cos(np.radians(half))]
    if len(d) < 2:
        return
    cos_tol = np.cos(np.radians(tol))
    i, j = np.nonzero(np.triu(d @ d.T <= -cos_tol, 1))
    found = np.array(antipodal_axes(d, tol)).reshape(-1, 3)
    assert bool(len(found)) == bool(len(i))
    if len(i):  # every pair's axis within the tolerance of an axis found, and each found one a pair's
        brute = d[i] - d[j]
        brute /= np.linalg.norm(brute, axis=1)[:, None]
        assert (np.abs(brute @ found.T).max(axis=1) >= cos_tol - 1e-12).all()
        assert (np.abs(found @ brute.T).max(axis=1) >= 1 - 1e-12).all()


@pytest.mark.parametrize("rim_count", [10, 400])
def test_a_pair_tilted_towards_the_mean_by_half_the_tolerance_is_antipodal(rim_count):
    """Two normals 0.99 tol/2 above a cap's rim, on opposite sides, are within
    tol of opposite; the cap's lowest normal is 0.5 degrees up: the band that
    holds every pair reaches from there to r - 0.5 degrees, not half as far."""
    rng = np.random.default_rng(rim_count)
    tol = 2.0

    def at(elevation_deg, azimuth_deg):
        e, a = np.radians(elevation_deg), np.radians(azimuth_deg)
        return np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e) * np.ones_like(a)], axis=-1)

    others = at(rng.uniform(0.5, 80.0, rim_count), rng.uniform(30.0, 150.0, rim_count))
    others[0] = at(0.5, 90.0)
    pair = at(np.array([0.99 * tol / 2] * 2), np.array([0.0, 180.0]))
    for q in [np.eye(3), rotation(rng.normal(size=4))]:
        d = np.vstack([others, pair]) @ q.T
        axes = antipodal_axes(d, tol)
        assert len(axes) == 1 and abs(float(axes[0] @ q[:, 0])) > np.cos(np.radians(tol))


@settings(max_examples=60, derandomize=True, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(65, 3000), beyond=st.floats(-3.0, 12.0),
       tol=st.floats(0.05, 5.0), repeat=st.integers(1, 3))
def test_a_ball_of_normals_classified_without_its_groups_is_what_the_groups_say(seed, n, beyond, tol, repeat):
    """Caps reaching from a hemisphere to a little beyond it (the origin just
    inside their hull, near the depth that skips the groups), with repeats:
    where the classifier answers 3d-i without grouping, the groups' own path
    says 3d-i too, and the grouping read afterwards is the one it would build."""
    from apo_kb.geometry.classifier import _classify_directions, check_normals
    from apo_kb.geometry.grouping import grouping_of

    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    d = np.repeat(d[d[:, 2] >= -np.sin(np.radians(beyond))], repeat, axis=0)
    if len(d) <= 64:
        return
    result = classify(d, tolerance_deg=tol)
    groups = grouping_of(check_normals(d), tol)
    if result.name == "3d-i":
        assert _classify_directions(groups.directions, tol)[0] == "3d-i"
    assert np.array_equal(result.grouping.labels, groups.labels)
    np.testing.assert_array_equal(result.grouping.directions, groups.directions)
    assert result.grouping.counts.tolist() == groups.counts.tolist()


@settings(max_examples=200, derandomize=True)
@given(seed=st.integers(0, 2**16), elevation=st.floats(2.0, 80.0), n=st.integers(4, 720))
def test_normals_on_one_circle_never_surround_the_origin(seed, elevation, n):
    """A plug in a countersink: every normal on one circle, elevation above
    its plane. Four of them span a flat tetrahedron, whose sides are rounding
    noise; the certificate must not read them as a ball round the origin."""
    e = np.radians(elevation)
    phi = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    ring = np.stack([np.cos(e) * np.cos(phi), np.cos(e) * np.sin(phi), np.full(n, np.sin(e))], axis=1)
    ring = ring @ random_rotation(np.random.default_rng(seed)).T
    assert not surrounds_origin(ring, 0.0)
    result = classify(ring)
    assert result.name == "3d-f" and abs(result.margin_deg - elevation) < 0.05


@settings(max_examples=80, derandomize=True, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(65, 3000), radius=st.floats(0.5, 85.0),
       tol=st.floats(0.05, 5.0), repeat=st.integers(1, 3), noise=st.floats(0.0, 1.0))
def test_a_cone_of_normals_classified_without_its_groups_is_what_the_groups_say(seed, n, radius, tol, repeat,
                                                                                 noise):
    """Caps of normals (a ball in a conical seat), from a fraction of the
    tolerance across to nearly a hemisphere, noisy and repeated: where the
    proof of a pointed cone of normals holds, the groups' own path says 3d-f
    too; the centre clears every normal by the margin, the corners lie in the
    region, and the grouping read afterwards is the one it would build."""
    from apo_kb.geometry.classifier import _classify_directions, check_normals
    from apo_kb.geometry.ungrouped import _pointed_cone
    from apo_kb.geometry.grouping import grouping_of

    rng = np.random.default_rng(seed)
    c = rng.uniform(np.cos(np.radians(radius)), 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    cap = np.stack([np.sqrt(1 - c * c) * np.cos(phi), np.sqrt(1 - c * c) * np.sin(phi), c], axis=1)
    cap = perturb(rng, cap, noise) @ random_rotation(rng).T
    raw = np.repeat(cap, repeat, axis=0)
    unit = check_normals(raw)
    groups = grouping_of(unit, tol)
    result = classify(raw, tolerance_deg=tol)
    if _pointed_cone(unit, tol) is not None:
        assert result.name == _classify_directions(groups.directions, tol)[0] == "3d-f"
        assert float((unit @ result.directions["centre"]).min()) >= np.sin(np.radians(result.margin_deg)) - 1e-9
        assert float((unit @ result.directions["corners"].T).min()) >= -1e-9
    assert np.array_equal(result.grouping.labels, groups.labels)
    np.testing.assert_array_equal(result.grouping.directions, groups.directions)
