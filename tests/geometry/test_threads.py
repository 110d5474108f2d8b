"""A modelled thread measured from its mesh: one surface, its pitch, diameter and hand."""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from apo_kb import load_kb
from apo_kb.geometry.mesh_repair import repair_mesh
from apo_kb.geometry.mesh_surfaces import recover_surfaces

PARTS = Path(__file__).resolve().parents[2] / "scenes" / "cad" / "parts"
SEEDED = settings(max_examples=6, deadline=None, derandomize=True)

#: ISO 4017 bolts and ISO 4032 nuts of scenes/cad/make_parts.py: (pitch, nominal diameter, external).
THREADS = {"bolt_m12": (1.75, 12.0, True), "nut_m12": (1.75, 12.0, False),
           "bolt_m8": (1.25, 8.0, True), "nut_m8": (1.25, 8.0, False)}


def load(name):
    tm = trimesh.load(PARTS / name, force="mesh")
    v, f, _ = repair_mesh(tm.vertices, tm.faces)
    return trimesh.Trimesh(v, f, process=False)


def thread_of(tm, name="part"):
    surfaces, tri = recover_surfaces(tm, name)
    found = [s for s in surfaces if "thread" in s.params]
    assert len(found) == 1, [s.kind for s in surfaces]
    return found[0], tri, surfaces


@pytest.mark.parametrize("part", sorted(THREADS))
@pytest.mark.parametrize("tessellation", ["coarse", "fine"])
def test_a_modelled_thread_is_one_surface_with_its_pitch_and_diameter(part, tessellation):
    pitch, diameter, external = THREADS[part]
    s, _, _ = thread_of(load(f"{part}_{tessellation}.stl"))
    t = s.params["thread"]
    assert t["pitch"] == pytest.approx(pitch, abs=1e-3)
    assert t["diameter"] == pytest.approx(diameter, abs=0.05)
    assert (t["hand"], t["external"], s.convex) == ("right", external, external)
    assert s.name == "part.thread" and s.kind == "cylinder"
    assert abs(float(s.params["axis"][2])) == pytest.approx(1.0, abs=1e-4)


@SEEDED
@given(st.integers(0, 2**31 - 1))
def test_the_thread_turned_anywhere_measures_the_same(seed):
    tm = load("nut_m8_coarse.stl")
    rot = Rotation.random(random_state=seed).as_matrix()
    shift = np.random.default_rng(seed).uniform(-200, 200, 3)
    s, _, _ = thread_of(trimesh.Trimesh(tm.vertices @ rot.T + shift, tm.faces, process=False))
    t = s.params["thread"]
    assert t["pitch"] == pytest.approx(1.25, abs=1e-3) and t["diameter"] == pytest.approx(8.0, abs=0.05)
    assert t["hand"] == "right"
    assert abs(float(s.params["axis"] @ (rot @ [0, 0, 1]))) == pytest.approx(1.0, abs=1e-4)
    d = s.params["point"] - shift
    assert np.linalg.norm(d - (d @ (rot @ [0, 0, 1])) * (rot @ [0, 0, 1])) < 0.02


def test_a_mirrored_bolt_is_left_handed():
    tm = load("bolt_m8_coarse.stl")
    mirrored = trimesh.Trimesh(tm.vertices * [-1, 1, 1], tm.faces[:, ::-1], process=False)
    s, _, _ = thread_of(mirrored)
    assert s.params["thread"]["hand"] == "left"
    assert s.params["thread"]["pitch"] == pytest.approx(1.25, abs=1e-3)


def test_a_plain_shaft_has_no_thread():
    surfaces, _ = recover_surfaces(load("dowel_10_fine.stl"))
    assert not any("thread" in s.params for s in surfaces)


def test_a_measured_thread_is_a_bolt_or_a_nut_by_the_knowledge():
    kb = load_kb()
    bolt, nut = kb.properties["bolt"], kb.properties["nut"]
    values = {"pitch": 1.75, "diameter": 12.0, "length": 20.0, "hand": "right", "external": True}
    assert bolt.from_measurement("thread", values) == {"pitch": 1.75, "diameter": 12.0, "depth": 20.0,
                                                       "hand": "right"}
    assert nut.from_measurement("thread", values) is None
    assert nut.from_measurement("thread", {**values, "external": False})["pitch"] == 1.75
