"""The ten relations: exact canonical cases, invariances, noise, regions, errors."""

import math
import zlib

import numpy as np
import pytest

from apo_kb import classify, InputError, UnknownNameError
from apo_kb.geometry.relations import RELATIONS, RELATION_NAMES, check_relation_name, relation_from_dims
from apo_kb.geometry.classifier import check_normals
from apo_kb.geometry.grouping import group_directions
from normal_sets import GENERATORS, disguise, random_rotation, perturb

CANONICAL = {
    "3d-s": [],
    "3d-a": [[0, 0, 1]],
    "3d-b": [[0, 0, 1], [0, 0, -1]],
    "3d-c": [[0, 0, 1], [1, 0, 0]],
    "3d-d": [[1, 0, 0], [-1, 0, 0], [0, 0, 1]],
    "3d-e": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
    "3d-f": [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
    "3d-g": [[1, 0, 0], [-1, 0, 0], [0, 0, 1], [0, 1, 0]],
    "3d-h": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]],
    "3d-i": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
}


def admissible(normals, direction, slack_deg=0.0):
    n = np.asarray(normals, float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    return (n @ np.asarray(direction)).min() >= -math.sin(math.radians(slack_deg)) - 1e-9


@pytest.mark.parametrize("name", RELATION_NAMES)
def test_canonical_configuration(name):
    r = classify(CANONICAL[name])
    assert r.name == name
    assert (r.dim, r.lin) == (RELATIONS[name].dim, RELATIONS[name].lin)
    assert set(r.directions) == set(RELATIONS[name].directions)


def test_ten_relations_have_distinct_dims():
    assert len({(r.dim, r.lin) for r in RELATIONS.values()}) == 10
    for r in RELATIONS.values():
        assert relation_from_dims(r.dim, r.lin) == r.name


@pytest.mark.parametrize("name", RELATION_NAMES)
def test_disguised_sets_classify_right(name):
    """Rotated, scaled, duplicated, permuted, 0.5 degree noise: same answer."""
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    gen = GENERATORS[name]
    for _ in range(60):
        normals = disguise(rng, gen(rng))
        assert classify(normals).name == name, normals.tolist()


def test_invariance_of_one_set_under_rotation_permutation_duplication_scale():
    rng = np.random.default_rng(7)
    for name, gen in GENERATORS.items():
        base = gen(rng)
        want = classify(base).name
        for _ in range(10):
            rot = random_rotation(rng)
            v = base @ rot.T if len(base) else base
            v = np.repeat(v, rng.integers(1, 4, size=len(v)), axis=0)
            v = v[rng.permutation(len(v))] * rng.uniform(0.01, 100)
            assert classify(v).name == want == name


def test_region_directions_are_admissible():
    rng = np.random.default_rng(11)
    for name, gen in GENERATORS.items():
        for _ in range(20):
            normals = disguise(rng, gen(rng), noise_deg=0.0)
            r = classify(normals)
            for key in ("normal", "centre", "direction"):
                if key in r.directions:
                    assert admissible(normals, r.directions[key], 1e-6), (name, key)
            for key in ("corners", "ends"):
                for v in r.directions.get(key, []):
                    assert admissible(normals, v, 1e-6), (name, key)
            if name == "3d-e":
                ax = r.directions["axis"]
                assert admissible(normals, ax, 1e-6) and admissible(normals, -ax, 1e-6)


def test_mean_of_normals_is_not_the_centre():
    """0, 10, 170 degrees in a plane: the mean (19 deg) is not admissible, 85 deg is."""
    ang = np.radians([0.0, 10.0, 170.0])
    normals = np.stack([np.cos(ang), np.zeros(3), np.sin(ang)], axis=1)
    mean = normals.mean(axis=0)
    assert not admissible(normals, mean / np.linalg.norm(mean))
    r = classify(normals)
    assert r.name == "3d-c"
    c = r.directions["centre"]
    assert math.degrees(math.atan2(c[2], c[0])) == pytest.approx(85.0, abs=1e-6)
    assert r.margin_deg == pytest.approx(5.0, abs=1e-6)


def test_f_centre_has_largest_margin():
    normals = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], float)
    r = classify(normals)
    np.testing.assert_allclose(r.directions["centre"], np.ones(3) / math.sqrt(3))
    assert r.margin_deg == pytest.approx(math.degrees(math.asin(1 / math.sqrt(3))))
    corners = {tuple(np.round(c, 9)) for c in r.directions["corners"]}
    assert corners == {(1, 0, 0), (0, 1, 0), (0, 0, 1)}


def test_d_centre_and_plane():
    r = classify([[1, 0, 0], [-1, 0, 0], [0, 0, 1]])
    np.testing.assert_allclose(r.directions["centre"], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(np.abs(r.directions["plane_normal"]), [1, 0, 0], atol=1e-12)


def test_g_ends_and_middle():
    r = classify(CANONICAL["3d-g"])
    ends = {tuple(np.round(e, 9)) for e in r.directions["ends"]}
    assert ends == {(0, 1, 0), (0, 0, 1)}
    np.testing.assert_allclose(r.directions["centre"], [0, 1 / math.sqrt(2), 1 / math.sqrt(2)])


def test_e_axis_and_h_point():
    r = classify([[1, 0, 0], [-0.5, math.sqrt(3) / 2, 0], [-0.5, -math.sqrt(3) / 2, 0]])
    assert r.name == "3d-e"
    np.testing.assert_allclose(np.abs(r.directions["axis"]), [0, 0, 1], atol=1e-12)
    r = classify([[1, 0, 0], [-0.5, math.sqrt(3) / 2, 0], [-0.5, -math.sqrt(3) / 2, 0], [0, 0, 1]])
    assert r.name == "3d-h"
    np.testing.assert_allclose(r.directions["direction"], [0, 0, 1], atol=1e-9)


def test_directional_groups_merge_duplicates_and_noise():
    rng = np.random.default_rng(3)
    base = np.array([[0, 0, 1.0], [1.0, 0, 0]])
    normals = perturb(rng, np.repeat(base, [4, 3], axis=0), 0.5)
    r = classify(normals)
    assert sorted(g.count for g in r.groups) == [3, 4]
    members = sorted(i for g in r.groups for i in g.members)
    assert members == list(range(7))


def test_tessellated_arc_is_not_chained_into_one_group():
    """Facets 1.5 degrees apart chain under single linkage; groups stay narrow."""
    ang = np.radians(np.arange(0, 91, 1.5))
    normals = np.stack([np.cos(ang), np.zeros_like(ang), np.sin(ang)], axis=1)
    groups = group_directions(normals, 2.0)
    assert len(groups) > 10
    for g in groups:
        assert (normals[list(g.members)] @ g.direction).min() >= math.cos(math.radians(2.0)) - 1e-12
    assert classify(normals, tolerance_deg=2.0).name == "3d-c"
    assert classify(normals).name == "3d-c"


def test_tolerance_band_of_a_half_plane():
    """A 180 degree gap perturbed by less than the tolerance stays 3d-d."""
    for gap, want in [(179.0, "3d-d"), (181.0, "3d-d"), (177.0, "3d-e"), (183.0, "3d-c")]:
        a = math.radians(gap)
        normals = [[1, 0, 0], [math.cos(a), math.sin(a), 0], [0, -1, 0]]
        # the third normal sits inside the arc opposite the gap
        normals[2] = [math.cos(a / 2 + math.pi), math.sin(a / 2 + math.pi), 0]
        assert classify(normals).name == want, gap


def test_default_tolerance():
    from apo_kb import DEFAULT_ANGLE_DEG as DEFAULT_TOLERANCE_DEG

    assert DEFAULT_TOLERANCE_DEG == 1.5
    assert classify([[0, 0, 1]]).tolerance_deg == 1.5


def test_worst_case_noise_with_features_of_four_degrees():
    """Every normal tilted by exactly 0.5 degrees, decisive features 4 degrees clear."""
    import normal_sets as ns

    rng = np.random.default_rng(2026)
    saved = ns.FEATURE_DEG
    ns.FEATURE_DEG = 4.0
    try:
        for name, gen in ns.GENERATORS.items():
            for _ in range(40):
                v = ns.disguise(rng, gen(rng), noise_deg=0.0)
                v = ns.perturb(rng, v / np.linalg.norm(v, axis=1, keepdims=True), 0.5, exact=True) if len(v) else v
                assert classify(v).name == name, (name, v.tolist())
    finally:
        ns.FEATURE_DEG = saved


def test_wider_tolerance_merges_more():
    """Two normals 5 degrees apart are one direction only if 2.5 degrees is tolerated."""
    normals = [[1, 0, 0], [math.cos(math.radians(5)), math.sin(math.radians(5)), 0]]
    r = classify(normals)
    assert r.name == "3d-c" and len(r.groups) == 2
    r = classify(normals, tolerance_deg=2.6)
    assert r.name == "3d-a" and len(r.groups) == 1


def test_groups_agree_with_rank():
    """Normals 3 degrees apart lie within 2 degrees of their bisector: one group, 3d-a."""
    normals = [[1, 0, 0], [math.cos(math.radians(3)), math.sin(math.radians(3)), 0]]
    r = classify(normals, tolerance_deg=2.0)
    assert r.name == "3d-a" and len(r.groups) == 1


def test_single_vector_and_lists_are_accepted():
    assert classify([0, 0, 5]).name == "3d-a"
    assert classify(np.zeros((0, 3))).name == "3d-s"


@pytest.mark.parametrize("bad, match", [
    ([[0, 0, float("nan")]], r"contact normal 0 is not finite"),
    ([[0, 0, 1], [0, float("inf"), 0]], r"contact normal 1 is not finite"),
    ([[0, 0, 1], [0, 0, 0]], r"contact normal 1 has zero length"),
    ([[0, 1]], r"shape \(n, 3\); found shape \(1, 2\)"),
    ([["a", "b", "c"]], r"contact normals must be numbers"),
    # relative to the longest, as for any size; the squares under- and overflow
    ([[1e-200, 0, 0], [1e200, 0, 0]], r"contact normal 0 has zero length: \[1e-200, 0.0, 0.0\]"),
    ([[0, 0, 1]] * 40 + [[float("nan"), 0, 0]], r"contact normal 40 is not finite"),
    ([[0, 0, 1]] * 3 + [[0, float("-inf"), 1]], r"contact normal 3 is not finite"),
    # a NaN between finite lengths: Python's min and max of few step over it
    ([[0, 0, 2], [float("nan"), 0, 0], [0, 1, 0]], r"contact normal 1 is not finite"),
    ([[0, 0, 1], [0, 0, 3], [0, float("nan"), 1], [1, 0, 0]], r"contact normal 2 is not finite"),
])
def test_bad_normals_are_named(bad, match):
    with pytest.raises(InputError, match=match):
        classify(bad)


@pytest.mark.parametrize("tol", [0, -1, 40, "x"])
def test_bad_tolerance(tol):
    with pytest.raises(InputError, match="tolerance_deg"):
        classify([[0, 0, 1]], tolerance_deg=tol)


def test_relation_names():
    assert check_relation_name("3D-E") == "3d-e"
    assert check_relation_name("h") == "3d-h"
    with pytest.raises(UnknownNameError, match=r"unknown relation '3d-z'; expected one of 3d-s"):
        check_relation_name("3d-z")


def test_to_dict_is_json_ready():
    import json
    d = classify(CANONICAL["3d-f"]).to_dict()
    assert json.loads(json.dumps(d))["relation"] == "3d-f"
    assert d["dim"] == 3 and d["lin"] == 0


@pytest.mark.parametrize("scale", [1e-200, 1e-150, 1e150, 1e300])
def test_extreme_lengths_classify(scale):
    """Normals whose squares would under- or overflow are scaled first."""
    for name in ("3d-c", "3d-f", "3d-i"):
        assert classify(np.asarray(CANONICAL[name], float) * scale).name == name
    assert classify(np.full((40, 3), scale)).name == "3d-a"


def test_check_normals_normalises():
    u = check_normals([[0, 0, 3], [4, 0, 0]])
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0)


def test_a_classification_is_a_whole_frozen_dataclass():
    """classify sets the fields directly (quicker than __init__): every field,
    and nothing else, and the result stays immutable."""
    import dataclasses

    for normals in ([], [[0, 0, 1]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]):
        r = classify(normals)
        assert set(vars(r)) == {f.name for f in dataclasses.fields(r)}
        assert r == dataclasses.replace(r)
        with pytest.raises(dataclasses.FrozenInstanceError):
            r.name = "3d-s"
