"""World models and contacts: the example scenes, pose noise, malformed scenes."""

import json
import math
import zlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest


from apo_kb import InputError, KnowledgeError, RecognitionError, load_kb
from apo_kb import contacts  # noqa: E402
from apo_kb.geometry.poses import matrix_from_rpy_deg  # noqa: E402
from apo_kb import load_scene, manipulated_between  # noqa: E402
from apo_kb import build_shape  # noqa: E402
from normal_sets import random_rotation  # noqa: E402

SCENES = Path(__file__).resolve().parents[2] / "scenes"
RELATION_SCENES = sorted((SCENES / "relations").glob("*.yaml"))
CURVED = {
    "bar_across_cradles.yaml": ("3d-d", {"PC-NC"}, None),
    "ball_in_socket.yaml": ("3d-h", {"PE-NE"}, None),
    "round_peg_through_hole.yaml": ("3d-e", {"PC-NC"}, None),
    "bolt_in_threaded_hole.yaml": ("3d-h", {"PC-NC", "PL-PL"}, (True, None)),
    "bolt_in_unthreaded_hole.yaml": ("3d-h", {"PC-NC", "PL-PL"}, (False, "has no nut property")),
    "bolt_in_wrong_pitch_hole.yaml": ("3d-h", {"PC-NC", "PL-PL"}, (False, "pitch 1.25 vs 1")),
    "nut_on_stud.yaml": ("3d-h", {"NC-PC", "PL-PL"}, None),
}


def test_nut_mates_the_stud_the_other_way_round():
    """The manipulated surface is the nut (NC), the environment the stud (PC)."""
    report = contacts(load_scene(SCENES / "curved" / "nut_on_stud.yaml"))
    thread = next(c for c in report.contacts if c.kind == "curved")
    assert thread.classes == ("NC", "PC")
    assert [m.to_dict() for m in thread.mates] == [{"id": "bolt-nut", "ok": True}]


def summary(report):
    pairs = {f"{c.classes[0]}-{c.classes[1]}" for c in report.contacts}
    return report.relation.name, pairs


@pytest.mark.parametrize("path", RELATION_SCENES, ids=lambda p: p.stem)
def test_each_relation_from_real_geometry(path):
    want = path.stem.split("_")[0]
    assert contacts(load_scene(path)).relation.name == want


@pytest.mark.parametrize("name", sorted(CURVED))
def test_curved_scenes(name):
    relation, pairs, mate = CURVED[name]
    report = contacts(load_scene(SCENES / "curved" / name))
    assert summary(report) == (relation, pairs)
    curved = [c for c in report.contacts if c.kind == "curved"]
    assert curved and all(c.mating["contact"] == "curved" and c.mating["curvature_equal"] for c in curved)
    if mate is not None:
        ok, why = mate
        shank = next(c for c in curved if c.manipulated_surface.name == "shank")
        assert shank.properties["manipulated"]["bolt"]["pitch"] == 1.25
        assert [m.holds for m in shank.mates] == [ok]
        if why:
            assert why in shank.mates[0].why


def test_cradle_rim_normals_are_exact():
    """The half-round cradles give horizontal normals at the rim: a half circle, not a lune."""
    report = contacts(load_scene(SCENES / "curved" / "bar_across_cradles.yaml"))
    r = report.relation
    assert r.name == "3d-d"
    np.testing.assert_allclose(r.directions["centre"], [0, 0, 1], atol=1e-9)


def perturbed(world, object_id, rng, max_mm=0.5, max_deg=0.5):
    obj = world.objects[object_id]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = math.radians(rng.uniform(0, max_deg))
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k
    shift = rng.normal(size=3)
    shift *= rng.uniform(0, max_mm) / np.linalg.norm(shift)
    t = obj.object2world.copy()
    t[:3, :3] = rot @ t[:3, :3]
    t[:3, 3] = t[:3, 3] + shift
    obj.object2world = t
    return world


ALL_SCENES = RELATION_SCENES + sorted(p for p in (SCENES / "curved").glob("*.yaml")
                                      if not p.name.endswith(".demonstration.yaml"))


@pytest.mark.parametrize("path", ALL_SCENES, ids=lambda p: p.stem)
def test_pose_noise_of_the_manipulated_object(path):
    want = summary(contacts(load_scene(path)))
    rng = np.random.default_rng(zlib.crc32(path.stem.encode()))
    for _ in range(4):
        world = load_scene(path)
        mid = world.manipulated or next(o.id for o in world.objects.values() if not o.fixed)
        perturbed(world, mid, rng)
        assert summary(contacts(world)) == want


def test_pose_noise_of_the_environment():
    path = SCENES / "curved" / "bar_across_cradles.yaml"
    rng = np.random.default_rng(5)
    for _ in range(4):
        world = load_scene(path)
        perturbed(world, "body-1", rng)
        perturbed(world, "body-2", rng)
        assert summary(contacts(world)) == ("3d-d", {"PC-NC"})


def test_whole_scene_rotation_keeps_everything():
    """Rotating the whole world (a camera frame) changes no contact or relation."""
    rng = np.random.default_rng(11)
    for path in ALL_SCENES[::3]:
        want = summary(contacts(load_scene(path)))
        world = load_scene(path)
        t = np.eye(4)
        t[:3, :3] = random_rotation(rng)
        t[:3, 3] = rng.normal(size=3) * 100
        for o in world.objects.values():
            o.object2world = t @ o.object2world
        assert summary(contacts(world)) == want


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


def write(tmp_path, text, name="bad.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


HEAD = "kind: scene\nmanipulated: block\nobjects:\n" \
       "  - {id: table, fixed: true, shape: {box: {size: [200, 200, 20]}}, pose: {position: [0, 0, -10]}}\n"


@pytest.mark.parametrize("block, match", [
    ("  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 20], rpy: [.nan, 0, 0]}}\n",
     r"bad.yaml:5:\d+: pose of 'block': expected finite numbers for rpy"),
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
     r"unknown mechanical property 'rivet'; expected one of bolt"),
    ("  - id: block\n    shape: {cylinder: {radius: 4, height: 20}, name: s}\n    pose: {position: [0, 0, 10]}\n"
     "    features: [{surface: q, properties: {bolt: {pitch: 1, diameter: 8, depth: 5}}}]\n",
     r"no surface named 'q'; named surfaces: s, s.bottom, s.top"),
])
def test_malformed_scenes_give_one_located_error(tmp_path, block, match):
    path = write(tmp_path, HEAD + block)
    with pytest.raises((InputError, KnowledgeError), match=match):
        contacts(load_scene(path))
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "contacts", str(path)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_interpenetration_is_a_recognition_error(tmp_path):
    from apo_kb import InterpenetrationError

    path = write(tmp_path, HEAD + "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 10]}}\n")
    with pytest.raises(InterpenetrationError, match=r"block and table interpenetrate by 10 mm .* usually an observation error"):
        contacts(load_scene(path))
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "contacts", str(path)], capture_output=True, text=True)
    assert out.returncode == 4 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


def test_open_mesh_is_refused(tmp_path):
    import trimesh
    m = trimesh.creation.box(extents=[40, 40, 40])
    m.update_faces(np.arange(len(m.faces)) != 0)
    m.export(tmp_path / "open.stl")
    path = write(tmp_path, HEAD + "  - {id: block, shape: {mesh: {file: open.stl}}, pose: {position: [0, 0, 20]}}\n")
    with pytest.raises(InputError, match=r"expected a watertight \(closed\) mesh; open.stl"):
        load_scene(path)


def test_manipulated_must_be_named_when_ambiguous(tmp_path):
    path = write(tmp_path, "kind: scene\nobjects:\n"
                 "  - {id: a, shape: {box: {size: [10, 10, 10]}}}\n"
                 "  - {id: b, shape: {box: {size: [10, 10, 10]}}, pose: {position: [50, 0, 0]}}\n")
    with pytest.raises(InputError, match="expected the manipulated object to be named .* candidates: a, b"):
        contacts(load_scene(path))


def test_manipulated_between_two_states(tmp_path):
    before = load_scene(SCENES / "relations" / "3d-s_free.yaml")
    after = load_scene(SCENES / "relations" / "3d-a_block_on_table.yaml")
    assert manipulated_between(before, after) == "block"
    with pytest.raises(RecognitionError, match="no movable object moved"):
        manipulated_between(after, load_scene(SCENES / "relations" / "3d-a_block_on_table.yaml"))
    two = write(tmp_path, "kind: scene\nobjects:\n"
                "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 20]}}\n"
                "  - {id: other, shape: {box: {size: [10, 10, 10]}}, pose: {position: [90, 0, 5]}}\n"
                "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n")
    two_before = write(tmp_path, "kind: scene\nobjects:\n"
                       "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 100]}}\n"
                       "  - {id: other, shape: {box: {size: [10, 10, 10]}}, pose: {position: [-90, 0, 5]}}\n"
                       "  - {id: table, fixed: true, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n",
                       name="before.yaml")
    with pytest.raises(RecognitionError, match=r"found several that moved: block \(moved 80 mm.*; other \(moved 180 mm"):
        manipulated_between(load_scene(two_before), load_scene(two))


def test_poses_round_trip():
    rng = np.random.default_rng(3)
    from apo_kb.geometry.poses import matrix_from_quaternion, transform_from_pose

    for _ in range(50):
        rpy = rng.uniform(-180, 180, size=3) * [1, 0.49, 1]
        r = matrix_from_rpy_deg(rpy)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        w = math.sqrt(max(0.0, 1 + np.trace(r))) / 2
        q = [w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)]
        if w > 0.1:
            np.testing.assert_allclose(matrix_from_quaternion(q), r, atol=1e-9)
        t = transform_from_pose({"position": [1, 2, 3], "matrix": r.tolist()})
        np.testing.assert_allclose(t[:3, :3], r)


def test_cli_contacts_json_and_scene():
    path = SCENES / "curved" / "bolt_in_threaded_hole.yaml"
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "contacts", str(path), "--json"],
                         capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    assert d["relation"] == "3d-h" and d["manipulated"] == "bolt"
    shank = next(c for c in d["contacts"] if c["manipulated_surface"]["name"] == "shank")
    assert shank["mating_pair"] == "PC-NC" and shank["mates"] == [{"id": "bolt-nut", "ok": True}]
    assert shank["properties"]["environment"]["nut"]["pitch"] == 1.25
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "scene", str(path)],
                         capture_output=True, text=True, check=True)
    assert "hole: cylinder NC r=4  nut(pitch=1.25" in out.stdout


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
    with pytest.raises(KnowledgeError, match=r"expected states to have at least 2 item"):
        load_demonstration(tmp_path / "e.yaml")


def test_torus_sides_and_a_pulley_groove():
    ring = build_shape({"torus": {"major": 30, "minor": 5}, "name": "ring"})
    assert [(s.name, s.curvature_class) for s in ring.surfaces] == [("ring", "PE"), ("ring.inner", "HY")]
    pulley = build_shape({"difference": [{"cylinder": {"radius": 40, "height": 10}},
                                         {"torus": {"major": 40, "minor": 4}, "name": "groove"}]})
    assert pulley.surface("groove.inner").curvature_class == "HY"
    with pytest.raises(InputError, match="expected major > minor"):
        build_shape({"torus": {"major": 3, "minor": 5}})
