"""Scene files: loading, located errors, mesh files, demonstrations."""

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
from helpers import HEAD, SCENES, write


def test_mesh_file_scene(tmp_path):
    import trimesh
    trimesh.creation.box(extents=[40, 40, 40]).export(tmp_path / "cube.stl")
    (tmp_path / "s.yaml").write_text(
        "kind: scene\nmanipulated: cube\nobjects:\n"
        "  - {id: table, fixed: true, shape: {box: {size: [200, 200, 20]}}, pose: {position: [0, 0, -10]}}\n"
        "  - {id: cube, shape: {mesh: {file: cube.stl}}, pose: {position: [0, 0, 20]}}\n")
    world = load_scene(tmp_path / "s.yaml")
    assert sum(s.kind == "plane" for s in world.objects["cube"].body.surfaces) == 6
    assert contacts(world).relation.name == "3d-a"






@pytest.mark.parametrize("block, match", [
    ("  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 20], rpy: [.nan, 0, 0]}}\n",
     r"bad.yaml:5:\d+: expected a finite number at objects\[1\].pose.rpy\[0\]; found nan"),
    ("  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {matrix: [[1, 0, 0], [0, 1, 0.1], [0, 0, 1]]}}\n",
     r"bad.yaml:5:\d+: pose of 'block': expected an orthonormal rotation matrix"),
    ("  - {id: block, shape: {cuboid: {size: [40, 40, 40]}}}\n",
     r"bad.yaml:5:\d+: unknown field 'cuboid' in objects\[1\]\.shape"),
    ("  - {id: block, shape: {mesh: {file: nowhere.stl}}}\n",
     r"bad.yaml:5:\d+: shape of 'block'.mesh.file: expected a readable mesh file; found none that can be used"),
    ("  - id: block\n    shape: {box: {size: [40, 40, 40], name: b}}\n",
     r"unknown field 'name' in objects\[1\]\.shape\.box"),
    ("  - id: block\n    shape: {box: {size: [40, 40, 40]}, name: b}\n    pose: {position: [0, 0, 20]}\n"
     "    features: [{surface: b.+z, properties: {bolt: {pitch: 1, diameter: 8, depth: 5}}}]\n",
     r"bad.yaml:8:\d+: surface 'b.\+z' of 'block' is PL; a bolt property needs one of PC"),
    ("  - id: block\n    shape: {cylinder: {radius: 4, height: 20}, name: s}\n    pose: {position: [0, 0, 10]}\n"
     "    features: [{surface: s, properties: {bolt: {pitch: 1, depth: 5}}}]\n",
     r"bolt property of 'block' needs 'diameter'"),
    ("  - id: block\n    shape: {cylinder: {radius: 4, height: 20}, name: s}\n    pose: {position: [0, 0, 10]}\n"
     "    features: [{surface: s, properties: {rivet: {}}}]\n",
     r"unknown mechanical property 'rivet'; expected one of bayonet-pin, bayonet-slot, bolt, gear"),
    ("  - id: block\n    shape: {cylinder: {radius: 4, height: 20}, name: s}\n    pose: {position: [0, 0, 10]}\n"
     "    features: [{surface: q, properties: {bolt: {pitch: 1, diameter: 8, depth: 5}}}]\n",
     r"no surface named 'q'; named surfaces: s, s.bottom, s.top"),
    ("  - id: block\n    shape: {cylinder: {radius: 24, height: 10}, name: s}\n    pose: {position: [0, 0, 5]}\n"
     "    features: [{surface: s, properties: {gear: {module: 2, teeth: 24.5}}}]\n",
     r"bad.yaml:8:\d+: gear.teeth must be a whole number; found 24.5"),
])
def test_malformed_scenes_give_one_located_error(tmp_path, block, match):
    path = write(tmp_path, HEAD + block)
    with pytest.raises(InputError, match=match):
        contacts(load_scene(path))
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "contacts", str(path)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_mesh_missing_a_triangle_is_closed(tmp_path, caplog):
    import trimesh
    m = trimesh.creation.box(extents=[40, 40, 40])
    m.update_faces(np.arange(len(m.faces)) != 0)
    m.export(tmp_path / "open.stl")
    path = write(tmp_path, HEAD + "  - {id: block, shape: {mesh: {file: open.stl}}, pose: {position: [0, 0, 20]}}\n")
    world = load_scene(path)
    assert "open.stl repaired: 1 small holes closed" in caplog.text
    assert world.object("block").body.is_convex


def test_mesh_with_a_large_hole_is_refused_with_where(tmp_path):
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=3, radius=20)
    m.update_faces(m.triangles_center[:, 2] < 15)   # the cap above z = 15 cut away
    m.export(tmp_path / "open.stl")
    path = write(tmp_path, HEAD + "  - {id: ball, shape: {mesh: {file: open.stl}}, pose: {position: [0, 0, 20]}}\n")
    with pytest.raises(InputError, match=r"expected a closed mesh \(every edge shared by two triangles\); "
                                         r"open.stl has \d+ open edges after repair, at \("):
        load_scene(path)


@pytest.mark.parametrize("demo, steps", [
    ("001_castle", [("castle", "3d-a"), ("block", "3d-c"), ("stick", "3d-e")]),
    ("000_assembly", [("bar", "3d-d"), ("head-1", "3d-h"), ("head-2", "3d-h"), ("nut-1", "3d-h"),
                      ("nut-2", "3d-h"), ("nut-3", "3d-h"), ("nut-4", "3d-h")]),
    ("000_bar", [("bar", "3d-d"), ("bolt", "3d-h"), ("head", "3d-d")]),
])
def test_paper_demonstrations(demo, steps):
    from apo_kb import load_demonstration

    states = load_demonstration(SCENES / "papers" / demo / "demonstration.yaml")
    assert len(states) == len(steps) + 1
    for (before, after), (moved, rel) in zip(zip(states, states[1:]), steps):
        assert manipulated_between(before, after) == after.manipulated == moved
        assert contacts(after).relation.name == rel
        # where the part waited: on the part table, a plain 3d-a
        start = contacts(before, moved)
        assert start.relation.name == "3d-a"
        assert {c.environment for c in start.contacts} == {"part-table"}


def test_demonstration_folder_and_errors(tmp_path):
    from apo_kb import load_demonstration

    states = load_demonstration(SCENES / "papers" / "001_castle")
    assert len(states) == 4
    (tmp_path / "d.yaml").write_text("kind: demonstration\nstates:\n  - {scene: a.yaml}\n  - {scene: b.yaml}\n")
    with pytest.raises(InputError, match=r"d.yaml:3:\d+: expected a scene file; found none that can be used"):
        load_demonstration(tmp_path / "d.yaml")
    (tmp_path / "e.yaml").write_text("kind: demonstration\nstates:\n  - {scene: a.yaml}\n")
    with pytest.raises(InputError, match=r"expected states to have at least 2 item"):
        load_demonstration(tmp_path / "e.yaml")


@pytest.mark.parametrize("demo", ["papers/001_castle/demonstration.yaml", "papers/000_assembly/demonstration.yaml",
                                  "papers/000_bar/demonstration.yaml", "curved/bolt_unthreaded.demonstration.yaml",
                                  "curved/nut_wrong_pitch.demonstration.yaml"])
def test_a_demonstrations_objects_keep_their_shapes_and_features(demo):
    """A part does not change its shape, thread or grasps by being moved; an
    observer knows only the first state's (a nut's pitch once changed between
    the states of a demonstration)."""
    from apo_kb.files.reading import read_document
    from apo_kb.files.scene_files import scene_documents

    docs = [read_document(p).data for p, _, _ in scene_documents(SCENES / demo)]
    first = {o["id"]: {k: v for k, v in o.items() if k != "pose"} for o in docs[0]["objects"]}
    for d in docs[1:]:
        assert {o["id"]: {k: v for k, v in o.items() if k != "pose"} for o in d["objects"]} == first
