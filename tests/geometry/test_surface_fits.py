"""Surfaces recovered from tessellated parts: short bores, cones, fillets, threads, at their CAD sizes."""

from pathlib import Path

import manifold3d as mf
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from apo_kb.geometry.mesh_repair import repair_mesh
from apo_kb.geometry.mesh_surfaces import recover_surfaces

PARTS = Path(__file__).resolve().parents[2] / "scenes" / "cad" / "parts"
SEEDED = settings(max_examples=12, deadline=None, derandomize=True)


def load(name):
    tm = trimesh.load(PARTS / name, force="mesh")
    v, f, _ = repair_mesh(tm.vertices, tm.faces)
    return trimesh.Trimesh(v, f, process=False)


def moved(tm, seed):
    """The mesh turned and shifted at random, its triangles and corners shuffled."""
    rng = np.random.default_rng(seed)
    t = np.eye(4)
    t[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    t[:3, 3] = rng.uniform(-100, 100, 3)
    faces = tm.faces[rng.permutation(len(tm.faces))]
    faces = np.roll(faces, rng.integers(3), axis=1)         # same winding, another first corner
    return trimesh.Trimesh(tm.vertices @ t[:3, :3].T + t[:3, 3], faces, process=False), t


def kinds(surfaces, kind):
    return [s for s in surfaces if s.kind == kind]


def solid(m):
    mesh = m.to_mesh64()
    return trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=False)


@SEEDED
@given(st.integers(0, 2**31 - 1), st.sampled_from([0.2, 0.5, 1.0, 1.5]))
def test_a_bore_through_a_thin_plate_is_a_cylinder_not_a_sphere(seed, thickness_per_radius):
    r = 8.25
    h = thickness_per_radius * r
    plate = mf.Manifold.cube([60, 60, h], True) - mf.Manifold.cylinder(3 * h, r, r, 96, True)
    tm, t = moved(solid(plate), seed)
    surfaces, _ = recover_surfaces(tm)
    bores = kinds(surfaces, "cylinder")
    assert not kinds(surfaces, "sphere")
    assert len(bores) == 1 and not bores[0].convex
    assert bores[0].params["radius"] == pytest.approx(r, abs=0.05)
    assert abs(float(bores[0].params["axis"] @ t[:3, 2])) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("tessellation", ["coarse", "fine", "published"])
def test_a_peg_as_cad_exports_it_gives_its_cad_surfaces(tessellation):
    """scenes/cad/make_parts.py: a 16 mm peg 30 long, a 1 mm fillet on its top
    and a 0.8 mm chamfer at its tip; 0.1 and 0.01 mm chordal error, and the
    published OBJ with split seams and T-junctions."""
    name = f"peg_16_{tessellation}.stl" if tessellation != "published" else "peg_16_published.obj"
    surfaces, _ = recover_surfaces(load(name))
    (shaft,), (fillet,), (chamfer,) = (kinds(surfaces, k) for k in ("cylinder", "torus", "cone"))
    assert shaft.convex and shaft.params["radius"] == pytest.approx(8.0, abs=0.05)
    assert shaft.params["height"] == pytest.approx(28.2, abs=0.1)
    assert (fillet.params["major"], fillet.params["minor"]) == (pytest.approx(7.0, abs=0.05),
                                                               pytest.approx(1.0, abs=0.05))
    assert fillet.params["side"] == "outer" and fillet.convex
    radii = sorted([chamfer.params["radius_bottom"], chamfer.params["radius_top"]])
    assert radii == [pytest.approx(7.2, abs=0.05), pytest.approx(8.0, abs=0.05)]
    assert chamfer.params["height"] == pytest.approx(0.8, abs=0.05)


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_the_peg_turned_anywhere_gives_the_same_surfaces(seed):
    tm, t = moved(load("peg_16_fine.stl"), seed)
    surfaces, _ = recover_surfaces(tm)
    (shaft,), (fillet,) = kinds(surfaces, "cylinder"), kinds(surfaces, "torus")
    assert shaft.params["radius"] == pytest.approx(8.0, abs=0.05)
    assert abs(float(shaft.params["axis"] @ t[:3, 2])) == pytest.approx(1.0, abs=1e-5)
    top = t[:3, :3] @ [0, 0, 29.0] + t[:3, 3]
    np.testing.assert_allclose(fillet.params["centre"], top, atol=0.05)


@SEEDED
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 2e-4))
def test_vertex_noise_below_the_tolerance_keeps_the_bore_and_its_chamfer(seed, sigma):
    tm = load("plate_bore_fine.stl")
    rng = np.random.default_rng(seed)
    tm = trimesh.Trimesh(tm.vertices + rng.normal(0, sigma, tm.vertices.shape), tm.faces, process=False)
    surfaces, _ = recover_surfaces(tm)
    (bore,), (chamfer,) = kinds(surfaces, "cylinder"), kinds(surfaces, "cone")
    assert bore.params["radius"] == pytest.approx(8.26, abs=0.05) and not bore.convex
    assert sorted([chamfer.params["radius_bottom"], chamfer.params["radius_top"]]) == \
        [pytest.approx(8.26, abs=0.05), pytest.approx(9.26, abs=0.05)]


def test_a_cone_from_csg_is_recovered_as_a_cone():
    frustum = solid(mf.Manifold.cylinder(20, 10, 4, 64, True))
    surfaces, _ = recover_surfaces(frustum)
    (cone,) = kinds(surfaces, "cone")
    assert sorted([cone.params["radius_bottom"], cone.params["radius_top"]]) == \
        [pytest.approx(4, rel=1e-3), pytest.approx(10, rel=1e-3)]
    assert cone.convex and len(kinds(surfaces, "plane")) == 2


def test_a_box_stays_six_planes():
    surfaces, _ = recover_surfaces(trimesh.creation.box(extents=[10, 20, 30]))
    assert sorted(s.kind for s in surfaces) == ["plane"] * 6
