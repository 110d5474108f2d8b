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
from helpers import HEAD, write
from normal_sets import random_rotation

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












def test_interpenetration_is_a_recognition_error(tmp_path):
    from apo_kb import InterpenetrationError

    path = write(tmp_path, HEAD + "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 10]}}\n")
    with pytest.raises(InterpenetrationError, match=r"block and table interpenetrate by 10 mm .* usually an observation error"):
        contacts(load_scene(path))
    out = subprocess.run([sys.executable, "-m", "apo_kb.cli", "contacts", str(path)], capture_output=True, text=True)
    assert out.returncode == 4 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr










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
    assert "hole: cylinder NC r=4 mm  nut(pitch=1.25" in out.stdout










def _socket(tmp_path, sink: float, segments: int = 224):
    """A ball seated in a hemispherical socket of its radius, about 25,000
    triangles in the ball, sunk by ``sink`` mm."""
    path = tmp_path / "socket.yaml"
    path.write_text(f"""kind: scene
units: {{length: mm}}
manipulated: ball
objects:
  - {{id: table, fixed: true, role: table, shape: {{box: {{size: [400, 400, 20]}}}}, pose: {{position: [0, 0, -10]}}}}
  - id: socket
    fixed: true
    shape:
      difference:
        - {{box: {{size: [60, 60, 30]}}}}
        - {{sphere: {{radius: 12, segments: {segments}}}, name: socket, pose: {{position: [0, 0, 15]}}}}
    pose: {{position: [0, 0, 15]}}
  - {{id: ball, shape: {{sphere: {{radius: 12, segments: {segments}}}, name: ball}}, pose: {{position: [0, 0, {30 - sink}]}}}}
""")
    return load_scene(path)


@pytest.mark.parametrize("sink", [0.0, 1.0])
def test_a_finely_tessellated_ball_seated_or_a_little_sunk_in_its_socket_passes(sink, tmp_path):
    world = _socket(tmp_path, sink)
    assert len(world.objects["ball"].body.triangles) > 20000
    assert contacts(world).relation.name == "3d-h"


def test_a_finely_tessellated_ball_sunk_deep_into_its_socket_is_refused_with_the_exact_depth(tmp_path):
    from apo_kb import InterpenetrationError
    from apo_kb.world.contact_report import _depth

    world = _socket(tmp_path, 9.0)
    ball, socket = world.objects["ball"], world.objects["socket"]
    exact, _ = _depth(ball.solid ^ socket.solid)  # the solids themselves, not simplified copies
    assert exact > world.tolerances.penetration
    with pytest.raises(InterpenetrationError, match=rf"ball and socket interpenetrate by {exact:.3g} mm"):
        contacts(world)
