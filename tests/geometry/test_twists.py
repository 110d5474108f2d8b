"""The cone of twists: what turns both ways, about which axis or point, and what
only one way; invariant to the frame, the order and repeats of the points."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.geometry.triangles import closest_on_triangles
from apo_kb.geometry.twists import twist_freedom
from normal_sets import random_rotation

Z = np.array([0.0, 0.0, 1.0])


def block_on_table():
    pts = np.array([[x, y, 0.0] for x in (-10, 10) for y in (-10, 10)])
    return pts, np.tile(Z, (4, 1))


def peg_in_bore(rings=(0.0, 10.0, 20.0), k=24, r=5.0):
    th = np.linspace(0, 2 * np.pi, k, endpoint=False)
    pts = np.vstack([np.c_[r * np.cos(th), r * np.sin(th), np.full(k, z)] for z in rings])
    return pts, -np.vstack([np.c_[np.cos(th), np.sin(th), np.zeros(k)]] * len(rings))


def ball_in_socket(centre=(1.0, 2.0, 3.0), beyond=0.3, seed=0):
    d = np.random.default_rng(seed).normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    d = d[d[:, 2] < beyond]
    return np.asarray(centre) + 12.0 * d, -d


def screw(lead=1.25 / (2 * np.pi), n=200, seed=1):
    """Points of a thread of ``lead`` per radian about z, with both flanks' normals."""
    rng = np.random.default_rng(seed)
    pts, nrm = [], []
    for _ in range(n):
        th, z = rng.uniform(0, 2 * np.pi), rng.uniform(0, 10)
        p = np.array([5 * np.cos(th), 5 * np.sin(th), z])
        u = lead * Z + np.cross(Z, p)
        for side in (1.0, -1.0):
            m = 0.5 * -np.array([np.cos(th), np.sin(th), 0]) + 0.866 * side * Z
            m -= (m @ u) / (u @ u) * u
            pts.append(p)
            nrm.append(m / np.linalg.norm(m))
    return np.array(pts), np.array(nrm)


CASES = {
    # name: (points and normals, rotations, translations, tips, cone dimension)
    "block on a table": (block_on_table, 1, 2, 2, 6),
    "peg through a bore": (peg_in_bore, 1, 1, 0, 2),
    "ball in a socket past its equator": (ball_in_socket, 3, 0, 0, 3),
    "nut on a thread": (screw, 1, 0, 0, 1),
}


@pytest.mark.parametrize("name", CASES)
def test_known_states(name):
    make, rotations, translations, tips, cone = CASES[name]
    f = twist_freedom(*make())
    assert (f.rotations, f.translations, f.tips, f.cone_dim) == (rotations, translations, tips, cone)


def test_axes_points_and_pitch():
    f = twist_freedom(*peg_in_bore(), reference=[3.0, 4.0, 7.0])
    np.testing.assert_allclose(f.axis, Z, atol=1e-9)
    np.testing.assert_allclose(f.point[:2], [0, 0], atol=1e-9)  # on the bore's axis, nearest the reference
    assert f.pitch == 0.0
    assert twist_freedom(*block_on_table()).point is None  # it spins about any vertical axis
    np.testing.assert_allclose(twist_freedom(*ball_in_socket()).centre, [1, 2, 3], atol=1e-6)
    s = twist_freedom(*screw())
    assert s.advance_per_turn == pytest.approx(1.25, abs=1e-6)
    assert twist_freedom(*screw(lead=-1.25 / (2 * np.pi))).advance_per_turn == pytest.approx(-1.25, abs=1e-6)


def test_a_seat_stops_the_screw_one_way():
    pts, nrm = screw()
    seat = np.array([[6 * np.cos(a), 6 * np.sin(a), 0.0] for a in np.linspace(0, 2 * np.pi, 12, endpoint=False)])
    f = twist_freedom(np.vstack([pts, seat]), np.vstack([nrm, np.tile(Z, (12, 1))]))
    assert (f.rotations, f.cone_dim, f.tips) == (0, 1, 1)  # tightened home: it only loosens


@settings(max_examples=40)
@given(name=st.sampled_from(sorted(CASES)), seed=st.integers(0, 2**16),
       shift=st.lists(st.floats(-100, 100), min_size=3, max_size=3))
def test_the_result_turns_with_the_frame(name, seed, shift):
    pts, nrm = CASES[name][0]()
    r = random_rotation(np.random.default_rng(seed))
    a, b = twist_freedom(pts, nrm), twist_freedom(pts @ r.T + shift, nrm @ r.T)
    assert (a.rotations, a.translations, a.tips, a.cone_dim) == (b.rotations, b.translations, b.tips, b.cone_dim)
    if a.axis is not None:
        assert abs(float((r @ a.axis) @ b.axis)) == pytest.approx(1.0, abs=1e-6)
        assert a.advance_per_turn == pytest.approx(b.advance_per_turn, abs=1e-6)  # a right hand stays right
    if a.centre is not None:
        np.testing.assert_allclose(b.centre, r @ a.centre + shift, atol=1e-6)


@settings(max_examples=30)
@given(name=st.sampled_from(sorted(CASES)), seed=st.integers(0, 2**16))
def test_order_and_repeats_change_nothing(name, seed):
    pts, nrm = CASES[name][0]()
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(pts))
    twice = np.concatenate([order, order[: len(order) // 2]])
    a, b = twist_freedom(pts, nrm), twist_freedom(pts[twice], nrm[twice])
    assert (a.rotations, a.translations, a.tips, a.cone_dim) == (b.rotations, b.translations, b.tips, b.cone_dim)


@settings(max_examples=30)
@given(seed=st.integers(0, 2**16))
def test_points_off_the_surface_keep_the_turn(seed):
    # an observed part sits up to a tolerance off its bore; the bore's radial
    # normals at its points still pass through the axis, so the shaft still turns
    pts, _ = peg_in_bore()
    pts = pts + np.random.default_rng(seed).uniform(-0.05, 0.05, size=pts.shape)
    radial = pts * [1, 1, 0]
    f = twist_freedom(pts, -radial / np.linalg.norm(radial, axis=1)[:, None])
    assert (f.rotations, f.translations) == (1, 1)


def test_closest_points_on_triangles_are_no_farther_than_any_sample():
    rng = np.random.default_rng(3)
    tri, p = rng.normal(size=(100, 3, 3)), rng.normal(size=(100, 3)) * 2
    got = np.linalg.norm(closest_on_triangles(p, tri) - p, axis=1)
    u = np.linspace(0, 1, 60)
    uu, vv = np.meshgrid(u, u)
    keep = (uu + vv) <= 1
    for i in range(100):
        a, b, c = tri[i]
        samples = a + np.outer(uu[keep], b - a) + np.outer(vv[keep], c - a)
        assert got[i] <= np.linalg.norm(samples - p[i], axis=1).min() + 1e-12


PEER = json.loads((Path(__file__).resolve().parents[1] / "data" / "peer_cones.json").read_text())


def _rank(m, tol=1e-6):
    m = np.asarray(m, float)
    return int(np.linalg.matrix_rank(m, tol=tol)) if m.size else 0


def _projector(basis):
    basis = np.asarray(basis, float).reshape(-1, 6)
    if not len(basis):
        return np.zeros((6, 6))
    u, s, _ = np.linalg.svd(basis.T, full_matrices=False)
    u = u[:, s > 1e-9]
    return u @ u.T


@pytest.mark.parametrize("case", PEER["cases"], ids=[c["case"] for c in PEER["cases"]])
def test_the_cone_agrees_with_the_peers_on_its_contact_sets(case):
    """Shipped scenes' contact points, thinned to 24 (bench/peer_cones/compare.py),
    given to the peer (j-taka/PolyhedralConvexCones, Hirukawa's dual) and to
    twist_freedom: the same twists free both ways, as many of them rotations, a
    cone of the same dimension. The peer's answers are recorded; the wedge in its
    groove is where a single LP read the cone one dimension short."""
    f = twist_freedom(np.array(case["points"]), np.array(case["normals"]), reference=np.array(case["origin"]))
    maintaining = np.asarray(case["peer_maintaining"], float).reshape(-1, 6)
    detaching = np.asarray(case["peer_detaching"], float).reshape(-1, 6)
    assert len(f.free) == _rank(maintaining)
    assert np.abs(_projector(f.free) - _projector(maintaining)).max() < 1e-6
    assert f.rotations == _rank(maintaining[:, 3:])
    assert f.cone_dim == _rank(np.vstack([maintaining, detaching]))
