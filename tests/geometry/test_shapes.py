"""Shapes: CSG with face provenance, primitives, surfaces recovered from meshes."""

import json
import math
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from apo_kb import (InputError, KnowledgeError, RecognitionError, build_shape, contacts, load_kb, load_scene,
                    manipulated_between)
from apo_kb.geometry.poses import matrix_from_rpy_deg
from helpers import SCENES


def summary(report):
    return report.relation.name, {f"{c.classes[0]}-{c.classes[1]}" for c in report.contacts}


def test_csg_keeps_face_provenance():
    body = build_shape({"difference": [
        {"box": {"size": [60, 40, 40]}},
        {"cylinder": {"radius": 10, "height": 80}, "name": "cradle",
         "pose": {"position": [0, 0, 20], "rpy": [90, 0, 0]}}]})
    cradle = body.surface("cradle")
    assert (cradle.kind, cradle.curvature_class, cradle.radius()) == ("cylinder", "NC", 10)
    np.testing.assert_allclose(np.abs(cradle.params["axis"]), [0, 1, 0], atol=1e-12)
    assert set(np.unique(body.tri_surface)) == set(range(len(body.surfaces)))
    bar = build_shape({"union": [{"cylinder": {"radius": 5, "height": 30}, "name": "bar"},
                                 {"box": {"size": [20, 20, 4]}, "name": "flange"}]})
    assert bar.surface("bar").curvature_class == "PC"
    cut = build_shape({"intersection": [{"sphere": {"radius": 10}, "name": "ball"},
                                        {"box": {"size": [30, 30, 10]}}]})
    assert cut.surface("ball").curvature_class == "PE"


def test_mesh_files_recover_cylinders_and_spheres(tmp_path):
    """An STL peg through an STL hole: recovered as PC and NC, a curved 3d-e."""
    import trimesh
    from apo_kb.geometry.mesh_surfaces import recover_surfaces

    s, _ = recover_surfaces(trimesh.creation.icosphere(subdivisions=3, radius=7))
    rules = load_kb().curvature
    assert [(x.kind, x.classified(rules).curvature_class) for x in s] == [("sphere", "PE")]
    assert s[0].radius() == pytest.approx(7.0, rel=1e-6)
    plate = build_shape({"difference": [{"box": {"size": [100, 100, 20]}},
                                        {"cylinder": {"radius": 10, "height": 40}}]})
    peg = build_shape({"cylinder": {"radius": 10, "height": 60}})
    for body, name in ((plate, "plate.stl"), (peg, "peg.stl")):
        trimesh.Trimesh(body.vertices, body.triangles).export(tmp_path / name)
    (tmp_path / "s.yaml").write_text(
        "kind: scene\nmanipulated: peg\nobjects:\n"
        "  - {id: plate, fixed: true, shape: {mesh: {file: plate.stl}}, pose: {position: [0, 0, 60]}}\n"
        "  - {id: peg, shape: {mesh: {file: peg.stl}, name: peg}, pose: {position: [0, 0, 70]}}\n")
    world = load_scene(tmp_path / "s.yaml")
    wall = [x for x in world.objects["plate"].body.surfaces if x.kind == "cylinder"]
    assert [(x.curvature_class, round(x.radius(), 6)) for x in wall] == [("NC", 10.0)]
    assert world.objects["peg"].body.surface("peg").curvature_class == "PC"
    report = contacts(world)
    assert summary(report) == ("3d-e", {"PC-NC"})


def test_torus_sides_and_a_pulley_groove():
    ring = build_shape({"torus": {"major": 30, "minor": 5}, "name": "ring"})
    assert [(s.name, s.curvature_class) for s in ring.surfaces] == [("ring", "PE"), ("ring.inner", "HY")]
    pulley = build_shape({"difference": [{"cylinder": {"radius": 40, "height": 10}},
                                         {"torus": {"major": 40, "minor": 4}, "name": "groove"}]})
    assert pulley.surface("groove.inner").curvature_class == "HY"
    with pytest.raises(InputError, match="expected major > minor"):
        build_shape({"torus": {"major": 3, "minor": 5}})


@pytest.mark.parametrize("spec, convex", [
    ({"box": {"size": [10, 20, 30]}}, True),
    ({"cylinder": {"radius": 5, "height": 40}}, True),
    ({"sphere": {"radius": 7}}, True),
    ({"cone": {"radius_bottom": 8, "height": 12}}, True),
    ({"cone": {"radius_bottom": 8, "radius_top": 3, "height": 12}}, True),
    ({"intersection": [{"box": {"size": [200, 60, 10]}, "pose": {"rpy": [0, 20, 0]}},
                       {"box": {"size": [200, 60, 10]}, "pose": {"rpy": [0, -20, 0]}}]}, True),
    ({"torus": {"major": 20, "minor": 4}}, False),
    ({"difference": [{"box": {"size": [60, 40, 40]}},
                     {"cylinder": {"radius": 10, "height": 80}, "pose": {"position": [0, 0, 20], "rpy": [90, 0, 0]}}]},
     False),
    ({"union": [{"box": {"size": [10, 10, 10]}}, {"box": {"size": [10, 10, 10]}, "pose": {"position": [50, 0, 0]}}]},
     False),  # two convex pieces apart: not one convex solid
])
def test_a_body_knows_whether_it_is_convex(spec, convex):
    body = build_shape(spec)
    assert body.is_convex is convex
    turned = build_shape({**spec, "pose": {"position": [3, -4, 5], "rpy": [31, 17, -64]}})
    assert turned.is_convex is convex


def test_a_body_knows_which_flat_faces_border_a_round_surface():
    """A cylinder's caps meet its side; a box's faces meet only flat ones; a
    box with a bore has the faces the bore opens in, not the others."""
    flat = ("plane", "facet")
    cyl = build_shape({"cylinder": {"radius": 5, "height": 20}})
    assert [s.kind for s, b in zip(cyl.surfaces, cyl.bordering(flat)) if b] == ["plane", "plane"]
    box = build_shape({"box": {"size": [10, 20, 30]}})
    assert not box.bordering(flat).any()
    bored = build_shape({"difference": [{"box": {"size": [40, 40, 10]}},
                                        {"cylinder": {"radius": 5, "height": 20}, "name": "bore"}]})
    touching = sorted(np.round(s.params["normal"], 6).tolist() for s, b in zip(bored.surfaces, bored.bordering(flat)) if b)
    assert touching == [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]
