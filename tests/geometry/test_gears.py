"""A spur gear measured from its mesh: one pitch cylinder with its module and tooth count.

Beside the CAD development set's two gears (bd_warehouse's involutes), gears
are drawn here from the involute's own equations, of modules and tooth counts
the set does not have, with and without a bore.
"""

import math
from pathlib import Path

import manifold3d as mf
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from apo_kb.geometry.gears import measure_gear
from apo_kb.geometry.mesh_repair import repair_mesh
from apo_kb.geometry.mesh_surfaces import recover_surfaces

PARTS = Path(__file__).resolve().parents[2] / "scenes" / "cad" / "parts"
SEEDED = settings(max_examples=6, deadline=None, derandomize=True)


def involute_gear(module, teeth, width=10.0, bore=None, pressure_deg=20.0, steps=8):
    """A standard spur gear (addendum 1, dedendum 1.25 modules) as a closed
    trimesh, its axis z, its faces at z = 0 and ``width``."""
    rp = module * teeth / 2.0
    rb, ra, rf = rp * math.cos(math.radians(pressure_deg)), rp + module, rp - 1.25 * module

    def inv(a):
        return math.tan(a) - a

    half_at_pitch = math.pi / (2 * teeth) + inv(math.radians(pressure_deg))
    pts = []
    for k in range(teeth):
        c = 2 * math.pi * k / teeth
        flank = [max(rb, rf) + (ra - max(rb, rf)) * s / steps for s in range(steps + 1)]
        half = [half_at_pitch - inv(math.acos(min(1.0, rb / r))) for r in flank]
        gap = c - math.pi / teeth
        pts += [(rf * math.cos(gap + d), rf * math.sin(gap + d)) for d in np.linspace(0, 0.3 * math.pi / teeth, 3)]
        if rf < rb:
            pts.append((rf * math.cos(c - half[0]), rf * math.sin(c - half[0])))
        pts += [(r * math.cos(c - h), r * math.sin(c - h)) for r, h in zip(flank, half)]
        pts += [(r * math.cos(c + h), r * math.sin(c + h)) for r, h in zip(flank[::-1], half[::-1])]
        if rf < rb:
            pts.append((rf * math.cos(c + half[0]), rf * math.sin(c + half[0])))
        pts += [(rf * math.cos(c + math.pi / teeth - d), rf * math.sin(c + math.pi / teeth - d))
                for d in np.linspace(0.3 * math.pi / teeth, 0, 3)[:-1]]
    solid = mf.CrossSection([pts]).extrude(width)
    if bore is not None:
        solid = solid - mf.Manifold.cylinder(3 * width, bore, bore, 96, True)
    mesh = solid.to_mesh()
    return trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=True)


def gear_of(tm, name="part"):
    surfaces, tri = recover_surfaces(tm, name)
    found = [s for s in surfaces if "gear" in s.params]
    assert len(found) == 1, sorted({s.kind for s in surfaces})
    return found[0], tri, surfaces


@pytest.mark.parametrize("part,teeth", [("gear_m2z24", 24), ("gear_m2z16", 16)])
@pytest.mark.parametrize("tessellation", ["coarse", "fine"])
def test_a_cad_gear_is_one_pitch_cylinder_with_its_module_and_teeth(part, teeth, tessellation):
    tm = trimesh.load(PARTS / f"{part}_{tessellation}.stl", force="mesh")
    s, tri, surfaces = gear_of(tm)
    g = s.params["gear"]
    assert (g["teeth"], s.kind, s.convex, s.name) == (teeth, "cylinder", True, "part.gear")
    assert g["module"] == pytest.approx(2.0, rel=1e-3)
    assert s.params["radius"] == pytest.approx(teeth, rel=1e-3)      # m z / 2
    assert g["root_diameter"] == pytest.approx(2.0 * (teeth - 2.5), abs=0.05)
    assert g["width"] == pytest.approx(10.0, abs=1e-6)
    # the rim took the teeth: what is left is the bore, its chamfer and two faces
    assert len(surfaces) == 5, [x.kind for x in surfaces]


@pytest.mark.parametrize("module,teeth", [(0.5, 12), (1.0, 40), (1.25, 9), (2.5, 31), (4.0, 97)])
@pytest.mark.parametrize("bore", [True, False])
def test_involute_gears_of_other_sizes_are_measured(module, teeth, bore):
    tm = involute_gear(module, teeth, width=2 * module + 3, bore=module * teeth / 6.0 if bore else None)
    g = measure_gear(tm, [([0, 0, 0], [0, 0, 1])] if bore else [])
    assert g is not None and g["teeth"] == teeth
    assert g["module"] == pytest.approx(module, rel=2e-3)
    assert abs(float(g["axis"][2])) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("part", ["bolt_m12", "bolt_m8", "nut_m12", "nut_m8", "peg_16", "shaft_12",
                                  "plate_bore", "block_blind_hole", "dowel_10", "gear_plate"])
def test_parts_that_are_no_gears_are_not_measured_as_gears(part):
    """A hex head's six corners space evenly about its axis, but a tooth is two
    modules deep and a hex's flat lies less than a seventh of its corner in."""
    tm = trimesh.load(PARTS / f"{part}_coarse.stl", force="mesh")
    assert measure_gear(tm, []) is None


def test_a_square_and_a_star_are_not_gears():
    square = trimesh.creation.box([20, 20, 5])
    assert measure_gear(square, []) is None
    star = [(10 * math.cos(a) * (1 if k % 2 else 0.4), 10 * math.sin(a) * (1 if k % 2 else 0.4))
            for k, a in enumerate(np.linspace(0, 2 * math.pi, 17)[:-1])]
    mesh = mf.CrossSection([star]).extrude(5).to_mesh()
    tm = trimesh.Trimesh(np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts))
    assert measure_gear(tm, []) is None     # 8 points, but 6 deep on a tip of 10: no tooth of a module


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_the_measure_follows_the_gear_turned_and_moved(seed):
    rng = np.random.default_rng(seed)
    t = np.eye(4)
    t[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    t[:3, 3] = rng.uniform(-200, 200, 3)
    tm = involute_gear(1.5, 29, bore=6.0)
    moved = tm.copy()
    moved.apply_transform(t)
    s, _, _ = gear_of(moved)
    assert (s.params["gear"]["teeth"], round(s.params["gear"]["module"], 3)) == (29, 1.5)
    assert abs(float(s.params["axis"] @ t[:3, 2])) == pytest.approx(1.0, abs=1e-6)
    centre = t[:3, :3] @ [0, 0, 5.0] + t[:3, 3]          # the rim's middle on its axis (width 10)
    assert np.linalg.norm(s.params["point"] - centre) == pytest.approx(0.0, abs=1e-3)


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_the_measure_does_not_depend_on_face_order_or_split_seams(seed):
    """Faces shuffled, each triangle given its own three vertices (an exporter's
    split seams) and merged again by the repair: the same gear."""
    rng = np.random.default_rng(seed)
    tm = involute_gear(2.0, 18, bore=5.0)
    faces = tm.faces[rng.permutation(len(tm.faces))]
    split = tm.vertices[faces].reshape(-1, 3)
    v, f, _ = repair_mesh(split, np.arange(len(split)).reshape(-1, 3))
    s, _, _ = gear_of(trimesh.Trimesh(v, f, process=False))
    assert (s.params["gear"]["teeth"], round(s.params["gear"]["module"], 4)) == (18, 2.0)


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_the_measure_survives_vertex_noise_of_a_hundredth_of_a_module(seed):
    rng = np.random.default_rng(seed)
    tm = involute_gear(3.0, 22, bore=8.0)
    noisy = trimesh.Trimesh(tm.vertices + rng.normal(0, 0.01, tm.vertices.shape), tm.faces, process=False)
    g = measure_gear(noisy, [([0, 0, 0], [0, 0, 1])])
    assert g is not None and g["teeth"] == 22
    assert g["module"] == pytest.approx(3.0, rel=0.01)
