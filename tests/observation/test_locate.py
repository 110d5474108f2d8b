"""``apo-kb locate`` and ``apo_kb.locate``: a known part located in one depth
image laid out as BOP lays out a real sensor's, its errors, and ADD/ADD-S."""

import importlib.util
import json
import re
import shutil

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from PIL import Image

import apo_kb
from apo_kb import InputError
from apo_kb.cli.main import main
from apo_kb.geometry.poses import matrix_about_axis, rotation_angle_deg
from apo_kb.observation.registration import add_mm, adds_mm, pose_error, surface_model, symmetry_axes
from helpers import SCENES

EXAMPLE = SCENES / "depth" / "castle"


def _maker():
    spec = importlib.util.spec_from_file_location("make_frame", SCENES / "depth" / "make_frame.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _truth(folder, k, image="0"):
    g = json.loads((folder / "scene_gt.json").read_text())[image][k - 1]
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = np.reshape(g["cam_R_m2c"], (3, 3)), g["cam_t_m2c"]
    return t


def _box(folder, k, image="0"):
    return json.loads((folder / "scene_gt_info.json").read_text())[image][k - 1]["bbox_visib"]


def _model(folder, k):
    import trimesh
    m = trimesh.load(folder / "models" / f"obj_{k:06d}.ply", process=False)
    return surface_model(m.vertices, m.faces)


def _error(folder, k, loc):
    m = _model(folder, k)
    return pose_error(m, loc.model2camera, _truth(folder, k), [loc.model2camera, *loc.symmetric], symmetry_axes(m))


@pytest.mark.parametrize("k", [1, 2, 3])
def test_each_part_of_the_example_frame_is_located(k):
    """The castle, block and stick in whole-millimetre depth with 1 mm noise and
    missing pixels: each within 0.5 mm and 1 degree, modulo its symmetry."""
    loc = apo_kb.locate(EXAMPLE / "depth" / "000000.png", EXAMPLE / "scene_camera.json",
                        EXAMPLE / "models" / f"obj_{k:06d}.ply", box=_box(EXAMPLE, k))
    mm, deg = _error(EXAMPLE, k, loc)
    assert loc.found and mm < 0.5 and deg < 1.0
    # the camera file gives the camera's pose: the world pose is the scene's
    world = apo_kb.load_scene(SCENES / "papers/001_castle/s1_castle_on_table.yaml")
    oid = ("castle", "block", "stick")[k - 1]
    assert np.linalg.norm(loc.model2world[:3, 3] - world.objects[oid].object2world[:3, 3]) < 0.5 + mm


def test_a_symmetric_part_reports_its_equal_poses():
    """The square stick: its symmetry's other poses put the same shape in the same place."""
    loc = apo_kb.locate(EXAMPLE / "depth" / "000000.png", EXAMPLE / "scene_camera.json",
                        EXAMPLE / "models" / "obj_000003.ply", box=_box(EXAMPLE, 3))
    assert len(loc.symmetric) == 7
    m = _model(EXAMPLE, 3)
    for s in loc.symmetric:
        assert adds_mm(m.points, s, loc.model2camera) < 1.0 < add_mm(m.points, s, loc.model2camera)


def _farthest_mm(folder, k, loc):
    """How far the located model's farthest vertex is from where it truly is,
    modulo the part's symmetry (the least over its equal poses)."""
    import trimesh
    v = trimesh.load(folder / "models" / f"obj_{k:06d}.ply", process=False).vertices
    truth = v @ _truth(folder, k)[:3, :3].T + _truth(folder, k)[:3, 3]
    return min(float(np.linalg.norm(v @ p[:3, :3].T + p[:3, 3] - truth, axis=1).max())
               for p in [loc.model2camera, *loc.symmetric])


# a failing example costs ten seconds a try: no shrinking (it once took five minutes)
@settings(max_examples=4, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(yaw=st.floats(-180.0, 180.0), dx=st.floats(-40.0, 40.0), dy=st.floats(-40.0, 40.0),
       seed=st.integers(0, 1000))
def test_the_block_is_located_at_any_yaw_and_place_in_a_noisy_frame(tmp_path_factory, yaw, dx, dy, seed):
    """The 40 mm block at 1.5 mm of depth noise: its centre within the noise's
    standard deviation, no corner farther from the truth than 2 mm. The worst
    measured: at 149 degrees of yaw the centre 1.18 mm off, a corner 1.62 mm
    (at 146, a 1.8-degree tilt put a corner 1.1 mm off)."""
    maker = _maker()
    world = apo_kb.load_scene(maker.SCENE)
    pose = world.objects["block"].object2world.copy()
    pose[:3, :3] = matrix_about_axis([0, 0, 1], yaw) @ pose[:3, :3]
    pose[:2, 3] += (dx, dy)
    world = world.with_poses({"block": pose})
    from apo_kb.observation.cameras import look_at
    cam = look_at("k", eye=(150.0, -520.0, 520.0), target=(200.0, 0.0, 10.0), depth_scale=1.0)
    depth, ids = maker.frame(world, cam, noise_mm=1.5, seed=seed)
    out = tmp_path_factory.mktemp("frame")
    maker.write(out, world, cam, depth, ids)
    loc = apo_kb.locate(out / "depth" / "000000.png", out / "scene_camera.json", out / "models" / "obj_000002.ply",
                        box=_box(out, 2))
    mm, _ = _error(out, 2, loc)
    assert loc.found and mm < 1.5 and _farthest_mm(out, 2, loc) < 2.0


def test_the_command_prints_the_pose_and_its_json(capsys):
    box = ",".join(str(v) for v in _box(EXAMPLE, 2))
    args = ["locate", str(EXAMPLE / "depth" / "000000.png"), "--camera", str(EXAMPLE / "scene_camera.json"),
            "--model", str(EXAMPLE / "models" / "obj_000002.ply"), "--box", box]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert out.startswith("located obj_000002.ply in 000000.png (")
    assert "pose, model to camera (BOP cam_R_m2c, cam_t_m2c):" in out and "pose, model to world:" in out
    assert main(args + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    truth = _truth(EXAMPLE, 2)
    assert doc["found"] is True and np.allclose(doc["cam_t_m2c"], truth[:3, 3], atol=1.0)
    assert len(doc["cam_R_m2c"]) == 9 and {"inliers", "rms_mm", "free_space_conflicts"} <= set(doc["fit"])


def test_a_box_with_only_the_table_finds_nothing_and_exits_4(capsys):
    """A box over the bare table: no pose of the block explains a fifth of the points."""
    args = ["locate", str(EXAMPLE / "depth" / "000000.png"), "--camera", str(EXAMPLE / "scene_camera.json"),
            "--model", str(EXAMPLE / "models" / "obj_000002.ply"), "--box", "20,330,260,80"]
    assert main(args) == 4
    assert capsys.readouterr().out.startswith("not located obj_000002.ply in 000000.png: the best pose explains only")


def _scene(tmp_path, **change):
    """A copy of the example whose camera file has ``change`` applied to image 0."""
    out = tmp_path / "scene"
    shutil.copytree(EXAMPLE, out)
    cams = json.loads((out / "scene_camera.json").read_text())
    cams["0"].update(change)
    (out / "scene_camera.json").write_text(json.dumps(cams))
    return out


def test_every_form_of_camera_file_gives_the_same_camera(tmp_path):
    from apo_kb.files.depth_files import read_camera_file
    full = json.loads((EXAMPLE / "scene_camera.json").read_text())["0"]
    k = np.reshape(full["cam_K"], (3, 3))
    forms = {"scene_camera.json": {"0": full, "7": full}, "one.json": {"cam_K": full["cam_K"], "depth_scale": 1.0},
             "camera.json": {"fx": k[0, 0], "fy": k[1, 1], "cx": k[0, 2], "cy": k[1, 2], "width": 640,
                             "height": 480, "depth_scale": 1.0}}
    for name, data in forms.items():
        (tmp_path / name).write_text(json.dumps(data))
        cam = read_camera_file(tmp_path / name, "000000")
        assert np.allclose(cam.K, k) and cam.depth_scale == 1.0
    assert read_camera_file(tmp_path / "camera.json").size == (640, 480)
    assert read_camera_file(tmp_path / "scene_camera.json", "0").camera2world is not None


@pytest.mark.parametrize("change, message", [
    ({"cam_K": [500, 0, 320, 0, 500]}, r"scene_camera.json:\d+:\d+: expected cam_K as 9 finite numbers"),
    ({"cam_K": [-500, 0, 320, 0, 500, 240, 0, 0, 1]}, r"expected intrinsics with positive focal lengths"),
    ({"depth_scale": 0}, r"expected a positive depth_scale"),
    ({"cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 2]}, r"expected cam_R_w2c to be a rotation matrix"),
    ({"width": 320}, r"expected a depth image of the camera's 320x480 pixels; found 640x480"),
])
def test_a_bad_camera_file_is_one_located_message(tmp_path, change, message):
    out = _scene(tmp_path, **change)
    with pytest.raises(InputError, match=message):
        apo_kb.locate(out / "depth" / "000000.png", out / "scene_camera.json", out / "models" / "obj_000002.ply")


def test_bad_files_and_boxes_exit_2_with_one_line(tmp_path, capsys):
    depth, cams, model = EXAMPLE / "depth" / "000000.png", EXAMPLE / "scene_camera.json", EXAMPLE / "models/obj_000002.ply"
    rgb = tmp_path / "rgb.png"
    Image.new("RGB", (640, 480)).save(rgb)
    small = tmp_path / "mask.png"
    Image.new("L", (32, 24), 255).save(small)
    junk = tmp_path / "model.ply"
    junk.write_bytes(b"ply\nformat nonsense\n")
    two = tmp_path / "two.json"
    two.write_text(json.dumps({"3": {"cam_K": [1, 0, 0, 0, 1, 0, 0, 0, 1]}, "4": {"cam_K": [1, 0, 0, 0, 1, 0, 0, 0, 1]}}))
    cases = [
        ([str(rgb), "--camera", str(cams), "--model", str(model)], r"expected a one-channel 16-bit depth PNG; found Pillow mode RGB"),
        ([str(depth), "--camera", str(cams), "--model", str(model), "--box", "600,400,100,100"],
         r"expected a box inside the 640x480 image"),
        ([str(depth), "--camera", str(cams), "--model", str(model), "--box", "1,2,3"], r"expected --box as X,Y,W,H"),
        ([str(depth), "--camera", str(cams), "--model", str(model), "--mask", str(small)],
         r"expected a mask of 640x480 pixels \(the depth image's\); found 32x24"),
        ([str(depth), "--camera", str(cams), "--model", str(junk)], r"expected a mesh file trimesh reads"),
        ([str(depth), "--camera", str(two), "--model", str(model), "--image", "9"], r"expected image 9 among the entries"),
        ([str(depth), "--camera", str(cams), "--model", str(model), "--box", "0,0,4,4"],
         r"expected at least 50 pixels with depth to fit the model to; found \d+ in the box"),
        ([str(depth), "--camera", str(cams), "--model", str(model), "--inlier", "-1"], r"expected inlier_mm as a number"),
    ]
    for args, message in cases:
        assert main(["locate", *args]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and len(captured.err.strip().splitlines()) == 1
        assert re.search(message, captured.err), captured.err


@settings(max_examples=30)
@given(rotvec=st.tuples(*[st.floats(-3.0, 3.0)] * 3), shift=st.tuples(*[st.floats(-50.0, 50.0)] * 3),
       seed=st.integers(0, 2 ** 16))
def test_add_and_add_s(rotvec, shift, seed):
    """ADD is the mean displacement; ADD-S never exceeds it, and a turn that maps
    a body onto itself costs ADD-S nothing; the order of the points does not matter."""
    from apo_kb.geometry.poses import matrix_from_rotvec
    rng = np.random.default_rng(seed)
    pts = rng.normal(0.0, 30.0, (400, 3))
    a, b = np.eye(4), np.eye(4)
    a[:3, :3], a[:3, 3] = matrix_from_rotvec(np.array(rotvec)), shift
    assert add_mm(pts, b, b) == 0.0
    assert add_mm(pts, a, b) == pytest.approx(add_mm(pts[rng.permutation(400)], a, b))
    assert adds_mm(pts, a, b) <= add_mm(pts, a, b) + 1e-9
    moved = np.eye(4)
    moved[:3, 3] = shift
    assert add_mm(pts, moved, b) == pytest.approx(np.linalg.norm(shift))
    # a ring of points turned about its axis by one spacing is the same ring
    ring = np.array([[np.cos(t), np.sin(t), 0.0] for t in np.linspace(0, 2 * np.pi, 72, endpoint=False)]) * 40.0
    turn = np.eye(4)
    turn[:3, :3] = matrix_about_axis([0, 0, 1], 5.0 * (1 + seed % 7))
    assert adds_mm(ring, turn, b) < 1e-6 < add_mm(ring, turn, b)
    assert rotation_angle_deg(turn[:3, :3]) > 4.9
