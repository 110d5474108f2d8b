"""Meshes as CAD programs export them, closed: seams, T-junctions, copies, inner walls, sheets."""

import manifold3d as mf
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from apo_kb import InputError
from apo_kb.geometry.mesh_repair import check_closed, open_edges, repair_mesh
from apo_kb.geometry.winding import winding_numbers

SEEDED = settings(max_examples=25, deadline=None, derandomize=True)


def soup(tm):
    """Every triangle its own three vertices: seams split everywhere (STL, per-corner normals)."""
    v = tm.vertices[tm.faces].reshape(-1, 3)
    return v, np.arange(len(v)).reshape(-1, 3)


def volume(v, f):
    return mf.Manifold(mf.Mesh64(np.ascontiguousarray(v, dtype=np.float64),
                                 np.ascontiguousarray(f, dtype=np.uint64))).volume()


@SEEDED
@given(st.integers(0, 2**31 - 1), st.sampled_from(["box", "cylinder", "sphere"]))
def test_split_seams_copies_and_any_order_close_to_the_same_solid(seed, kind):
    rng = np.random.default_rng(seed)
    tm = {"box": lambda: trimesh.creation.box(extents=[30, 20, 10]),
          "cylinder": lambda: trimesh.creation.cylinder(radius=8, height=3, sections=48),
          "sphere": lambda: trimesh.creation.icosphere(subdivisions=2, radius=6)}[kind]()
    rot = Rotation.random(random_state=seed).as_matrix()
    v, f = soup(tm)
    v = v @ rot.T + rng.uniform(-50, 50, 3)
    f = np.vstack([f, f[rng.choice(len(f), 5)]])             # copies, as exporters leave them
    f = f[rng.permutation(len(f))]
    v2, f2, rep = repair_mesh(v, f)
    assert len(open_edges(f2)) == 0
    assert rep.duplicate == 5
    assert volume(v2, f2) == pytest.approx(tm.volume, rel=1e-9)


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_vertices_split_by_rounding_noise_are_welded(seed):
    rng = np.random.default_rng(seed)
    v, f = soup(trimesh.creation.box(extents=[40, 40, 40]))
    v = v + rng.normal(0, 1e-8, v.shape)                     # float rounding of a text export
    v2, f2, rep = repair_mesh(v, f)
    assert len(open_edges(f2)) == 0 and len(v2) == 8
    assert rep.welded > 0


def test_a_t_junction_is_split():
    box = trimesh.creation.box(extents=[20, 20, 20])
    v, f = box.vertices.copy(), box.faces.copy()
    # Split one triangle at the middle of an edge; the triangle across it keeps the long edge.
    a, b, c = f[0]
    v = np.vstack([v, (v[a] + v[b]) / 2])
    m = len(v) - 1
    f = np.vstack([f[1:], [[a, m, c], [m, b, c]]])
    assert len(open_edges(f)) > 0
    v2, f2, rep = repair_mesh(v, f)
    assert rep.t_junctions == 1 and len(open_edges(f2)) == 0
    assert volume(v2, f2) == pytest.approx(8000.0)


@SEEDED
@given(st.integers(0, 2**31 - 1), st.floats(0.4, 0.9))
def test_a_t_junction_rounded_off_its_edge_by_a_files_digits_still_closes(seed, off):
    # an OBJ in metres to six decimals puts a vertex meant to lie on an edge up to
    # half a micrometre off it: here 1.2e-5 to 2.6e-5 of this 35 mm box's diagonal,
    # in the face's plane, where the triangle across the edge keeps that edge whole
    box = trimesh.creation.box(extents=[20, 20, 20])
    v, f = box.vertices.copy(), box.faces.copy()
    a, b, c = f[0]
    while np.linalg.norm(v[b] - v[a]) < 25:        # the face's diagonal: the triangle across is coplanar
        a, b, c = b, c, a
    inward = (v[c] - v[a]) - ((v[c] - v[a]) @ (v[b] - v[a])) / np.sum((v[b] - v[a]) ** 2) * (v[b] - v[a])
    v = np.vstack([v, (v[a] + v[b]) / 2 + inward / np.linalg.norm(inward) * off * 1e-3])
    m = len(v) - 1
    f = np.vstack([f[1:], [[a, m, c], [m, b, c]]])
    rot = Rotation.random(random_state=seed).as_matrix()
    v2, f2, rep = repair_mesh(v @ rot.T, f)
    assert len(open_edges(f2)) == 0
    assert volume(v2, f2) == pytest.approx(8000.0, rel=1e-6)


def test_two_solids_fused_face_to_face_lose_their_inner_wall():
    """Two blocks that share a face, each face triangulated its own way: no
    triangle is a copy of another, the wall has solid on both sides."""
    lower = trimesh.creation.box(extents=[10, 10, 10])
    upper = trimesh.creation.box(extents=[10, 10, 10])
    upper.apply_translation([0, 0, 10])
    # The upper block's bottom split along the other diagonal from the lower's top.
    ub = np.flatnonzero(upper.face_normals[:, 2] < -0.5)
    corners = np.unique(upper.faces[ub])
    p = upper.vertices[corners]
    order = corners[np.lexsort((p[:, 1], p[:, 0]))]          # (-,-) (-,+) (+,-) (+,+)
    faces = upper.faces.copy()
    faces[ub] = [[order[0], order[1], order[2]], [order[2], order[1], order[3]]]
    both = trimesh.util.concatenate([lower, trimesh.Trimesh(upper.vertices, faces, process=False)])
    v, f = soup(both)
    assert len(open_edges(f)) > 0
    v2, f2, rep = repair_mesh(v, f)
    assert len(open_edges(f2)) == 0
    assert rep.duplicate == 4                                # both sides of the wall, no copies
    assert volume(v2, f2) == pytest.approx(2000.0)


def test_an_edge_of_four_triangles_is_separated_into_sheets():
    a = trimesh.creation.box(extents=[10, 10, 10])
    b = trimesh.creation.box(extents=[10, 10, 10])
    b.apply_translation([10, 10, 0])                         # touching along one edge
    v, f = soup(trimesh.util.concatenate([a, b]))
    v2, f2, rep = repair_mesh(v, f)
    assert rep.non_manifold == 1 and len(open_edges(f2)) == 0
    assert volume(v2, f2) == pytest.approx(2000.0)


def test_an_inside_out_mesh_is_turned():
    box = trimesh.creation.box(extents=[10, 20, 30])
    v2, f2, rep = repair_mesh(box.vertices, box.faces[:, ::-1])
    assert rep.flipped and volume(v2, f2) == pytest.approx(6000.0)
    assert "turned outside out" in rep.describe()


def test_a_mesh_that_stays_open_is_refused_with_where():
    ball = trimesh.creation.icosphere(subdivisions=3, radius=20)
    ball.update_faces(ball.triangles_center[:, 2] < 15)
    v, f, _ = repair_mesh(ball.vertices, ball.faces)
    with pytest.raises(InputError, match=r"ball.stl has \d+ open edges after repair, at \(-?\d"):
        check_closed(v, f, "shape of 'ball'", "ball.stl")


def test_a_clean_mesh_is_left_alone():
    box = trimesh.creation.box(extents=[10, 10, 10])
    v2, f2, rep = repair_mesh(box.vertices, box.faces)
    assert not rep.changed and rep.describe() == "nothing to repair"
    np.testing.assert_array_equal(f2, box.faces)


def test_winding_numbers_inside_and_outside():
    ball = trimesh.creation.icosphere(subdivisions=3, radius=10)
    w = winding_numbers(ball.triangles, np.array([[0, 0, 0], [3, 2, 1], [30, 0, 0], [0, 0, -12]]))
    np.testing.assert_allclose(w, [1, 1, 0, 0], atol=1e-6)
