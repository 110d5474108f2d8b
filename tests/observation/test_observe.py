"""End to end: a demonstration recorded, observed from its frames alone, and
its program compared with the one the true world models give."""

import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from apo_kb import load_demonstration, load_recording, observe, recognize_sequence
from helpers import SCENES, observed_pose_errors

CASTLE = SCENES / "papers/001_castle/demonstration.yaml"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """The castle recorded with 1 mm of depth noise; its truth moved out of the
    folder, so that the observer cannot read it."""
    base = tmp_path_factory.mktemp("rec")
    rec = base / "castle_rec"
    out = cli("record", CASTLE, "--out", rec, "--noise", "1", "--seed", "3", "--cameras", "3")
    assert out.returncode == 0, out.stderr
    assert "recorded 3 steps" in out.stdout and out.stderr == ""
    truth = json.loads((rec / "truth" / "truth.json").read_text())
    shutil.move(rec / "truth", base / "truth")
    return rec, truth


@pytest.fixture(scope="module")
def observed(recording, tmp_path_factory):
    rec, truth = recording
    out_dir = tmp_path_factory.mktemp("obs") / "castle_observed"
    out = cli("observe", rec, "--out", out_dir, "--json")
    assert out.returncode == 0, out.stderr
    return out_dir, json.loads(out.stdout), truth


def test_every_step_found_identified_and_located(observed):
    out_dir, report, truth = observed
    steps = report["steps"]
    assert [s["manipulated"] for s in steps] == [t["manipulated"] for t in truth["steps"]]
    for s, t in zip(steps, truth["steps"]):
        assert abs(s["first_frame"] - t["first_frame"]) <= 2 and abs(s["last_frame"] - t["last_frame"]) <= 2
        assert s["hand"] is not None and s["problem"] is None
    for oid, mm, deg in observed_pose_errors(out_dir, steps, truth, CASTLE):
        assert mm < 1.0 and deg < 1.0, (oid, mm, deg)
    worlds = load_demonstration(out_dir / "demonstration.yaml")
    # the demonstration gives each later state as a change; its folder of scenes, the same worlds
    import yaml

    states = yaml.safe_load((out_dir / "demonstration.yaml").read_text())["states"]
    assert "scene" in states[0] and all(list(st["change"]) == ["move", "hand"] for st in states[1:])
    for a, b in zip(worlds, load_demonstration(out_dir), strict=True):
        for oid, o in a.objects.items():
            np.testing.assert_allclose(b.objects[oid].object2world, o.object2world, atol=1e-9)


def test_the_observed_demonstration_gives_the_true_program(observed):
    out_dir, _, _ = observed
    seen = cli("run", out_dir / "demonstration.yaml", "--json")
    true = cli("run", CASTLE, "--json")
    assert seen.returncode == 0 and true.returncode == 0
    a, b = json.loads(seen.stdout), json.loads(true.stdout)
    for sa, sb in zip(a["steps"], b["steps"]):
        assert (sa["manipulated"], sa["relation_after"], sa["models"]) == (sb["manipulated"], sb["relation_after"],
                                                                          sb["models"])
    for pa, pb in zip(a["program"], b["program"]):
        assert [c["command"] for c in pa] == [c["command"] for c in pb]
        for ca, cb in zip(pa, pb):
            if ca["tcp"] is not None:
                assert np.linalg.norm(np.subtract(ca["tcp"]["position"], cb["tcp"]["position"])) < 1.0


def test_run_takes_the_recording_itself(recording):
    rec, _ = recording
    seen = cli("run", rec)
    true = cli("run", CASTLE)
    assert seen.returncode == 0, seen.stderr
    table = lambda text: [line.split()[:6] for line in text.splitlines()[:4]]   # noqa: E731
    assert table(seen.stdout) == table(true.stdout)


def test_a_real_sensor_layout_loads_the_same(recording, tmp_path):
    """Colour images instead of grey ones and depth in whole millimetres (BOP's
    depth_scale 1.0), as a real RGB-D camera writes them."""
    from PIL import Image
    rec, _ = recording
    real = tmp_path / "real"
    shutil.copytree(rec, real)
    cam_dir = real / "cameras" / "cam0"
    (cam_dir / "rgb").mkdir()
    for f in sorted((cam_dir / "gray").glob("*.png"))[:3]:
        g = np.asarray(Image.open(f))
        Image.fromarray(np.stack([g] * 3, axis=2)).save(cam_dir / "rgb" / f.name)
        f.unlink()
    entries = json.loads((cam_dir / "scene_camera.json").read_text())
    for f in sorted((cam_dir / "depth").glob("*.png"))[:3]:
        d = np.asarray(Image.open(f)).astype(float) * entries["0"]["depth_scale"]
        Image.fromarray(np.round(d).astype(np.uint16)).save(f)
    for e in entries.values():
        e["depth_scale"] = 1.0
    (cam_dir / "scene_camera.json").write_text(json.dumps(entries))
    a, b = load_recording(rec), load_recording(real)
    for k in range(3):
        np.testing.assert_array_equal(a.grey(a.cameras[0], k), b.grey(b.cameras[0], k))
        assert np.abs(a.depth_mm(a.cameras[0], k) - b.depth_mm(b.cameras[0], k)).max() <= 0.5


def test_the_api_observes_and_writes(recording, tmp_path):
    rec, truth = recording
    worlds, steps = observe(rec, out=tmp_path / "obs")
    assert [s.manipulated for s in steps] == ["castle", "block", "stick"]
    assert [s.grasp for s in steps] == [getattr(s.grasp, "name", None) for s in recognize_sequence(CASTLE)]
    assert (tmp_path / "obs" / "observation.json").is_file()


@pytest.mark.parametrize("damage, message", [
    ("no recording.json", "expected a recording folder"),
    ("frames out of order", "expected frames in increasing time"),
    ("moving camera", "expected a fixed camera"),
    ("broken image", "expected a PNG image"),
    ("small image", "expected an image of 640x480 pixels"),
])
def test_a_damaged_recording_is_one_line_and_exit_2(recording, tmp_path, damage, message):
    from PIL import Image
    rec, _ = recording
    bad = tmp_path / "bad"
    shutil.copytree(rec, bad)
    meta = json.loads((bad / "recording.json").read_text())
    cams = bad / "cameras" / "cam0"
    if damage == "no recording.json":
        (bad / "recording.json").unlink()
    elif damage == "frames out of order":
        meta["frames"][5]["time_s"] = 0.0
        (bad / "recording.json").write_text(json.dumps(meta))
    elif damage == "moving camera":
        entries = json.loads((cams / "scene_camera.json").read_text())
        entries["7"]["cam_t_w2c"][0] += 5.0
        (cams / "scene_camera.json").write_text(json.dumps(entries))
    elif damage == "broken image":
        (cams / "gray" / "000004.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    else:
        Image.new("L", (64, 48)).save(cams / "gray" / "000004.png")
    out = cli("observe", bad, "--out", tmp_path / "obs")
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in out.stderr
    assert not (tmp_path / "obs").exists()   # nothing half-written


def test_record_refuses_bad_options(tmp_path):
    for args, message in ((("--size", "12x12"), "expected --size as WIDTHxHEIGHT"),
                          (("--fps", "0"), "expected fps from 1 to 120"),
                          (("--noise", "-1"), "expected noise from 0 to 20"),
                          (("--cameras", "0"), "expected cameras from 1 to 16; found 0")):
        out = cli("record", CASTLE, "--out", tmp_path / "r", *args)
        assert out.returncode == 2 and message in out.stderr, (args, out.stderr)
        assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("sigma", [3.0, 5.0])
def test_a_cheap_cameras_grey_noise_finds_the_same_steps(recording, observed, tmp_path, sigma):
    """Grey noise of 3 and 5 levels (a cheap camera): every frame changed in
    hundreds of pixels past a fixed threshold and no step was found; each
    camera's threshold now comes from its own noise."""
    from PIL import Image

    rec, _ = recording
    noisy = tmp_path / "noisy"
    shutil.copytree(rec, noisy)
    rng = np.random.default_rng(int(sigma))
    for f in sorted(noisy.glob("cameras/*/gray/*.png")):
        a = np.asarray(Image.open(f), float)
        Image.fromarray(np.clip(np.rint(a + rng.normal(0, sigma, a.shape)), 0, 255).astype(np.uint8)).save(f)
    out = cli("observe", noisy, "--out", tmp_path / "obs", "--json")
    assert out.returncode == 0, out.stderr
    clean = observed[1]["steps"]
    got = json.loads(out.stdout)["steps"]
    assert [s["manipulated"] for s in got] == [s["manipulated"] for s in clean]
    assert all(abs(g["first_frame"] - c["first_frame"]) <= 1 and abs(g["last_frame"] - c["last_frame"]) <= 1
               for g, c in zip(got, clean))


def _turned_fit(deg):
    from types import SimpleNamespace

    from apo_kb.geometry.poses import matrix_from_rpy_deg

    t = np.eye(4)
    t[:3, :3] = matrix_from_rpy_deg([0.0, 0.0, deg])
    return SimpleNamespace(object2world=t)


@pytest.mark.parametrize("hand, chosen, by", [
    (None, 0.0, "least turn (no frames to follow)"),    # no hand seen, no frames
    ([0.0, 300.0, 250.0], 0.0, "least turn (no frames to follow)"),   # a hand fitted to the forearm too
    ([-30.0, 0.0, 60.0], 90.0, "hand"),                 # the hand right over the turned pose's side grasp
    ([0.0, 30.0, 60.0], 0.0, "least turn (no frames to follow)"),     # over the unturned pose's grasp
])
def test_without_frames_a_near_hand_chooses_else_the_least_turn(hand, chosen, by):
    """A castle-like part that looks the same turned 90 degrees about z, and no
    frames to follow it through: the observed hand decides only where it is near
    a grasp; otherwise the pose the person turned least, and the step says which."""
    from apo_kb.observation.pose_choice import decide_pose as _decide
    from apo_kb.world.scene import Grasp

    side = Grasp(position=np.array([0.0, 30.0, 0.0]), approach=np.array([0.0, 0.0, 1.0]), name="side")
    tied = [_turned_fit(90.0), _turned_fit(0.0), _turned_fit(180.0)]
    fit, why = _decide(tied, np.eye(3), [side], None if hand is None else np.array(hand))
    turn = np.degrees(np.arctan2(fit.object2world[1, 0], fit.object2world[0, 0]))
    assert turn == pytest.approx(chosen, abs=1e-6) and why == by
    assert _decide(tied[:1], np.eye(3), [side], None)[1] == "only fit"


def test_the_observation_says_what_chose_each_pose(observed):
    _, report, _ = observed
    assert all(s["chosen_by"] == "motion" for s in report["steps"]), [s["chosen_by"] for s in report["steps"]]


def _blinded(rec, truth, tmp_path, cameras=(1,), step=3):
    """The recording with the ``cameras``' depth gone over where step
    ``step``'s part ends up, from the frame it is let go: cameras that see
    nothing where the others see the part (by default cam1 over the stick)."""
    from PIL import Image

    bad = tmp_path / "blinded"
    shutil.copytree(rec, bad)
    moved = truth["steps"][step - 1]["manipulated"]
    pose = np.array(truth["states"][step][moved])
    body = load_demonstration(CASTLE)[0].objects[moved].body
    for cam in (load_recording(bad).cameras[c] for c in cameras):
        uv, _ = cam.pixels_from_points(body.vertices @ pose[:3, :3].T + pose[:3, 3])
        (u0, v0), (u1, v1) = np.floor(uv.min(axis=0)).astype(int) - 6, np.ceil(uv.max(axis=0)).astype(int) + 6
        for f in range(truth["steps"][step - 1]["last_frame"], truth["frames"]):
            path = bad / "cameras" / cam.id / "depth" / f"{f:06d}.png"
            depth = np.array(Image.open(path))
            depth[max(v0, 0):v1 + 1, max(u0, 0):u1 + 1] = 0
            Image.fromarray(depth).save(path)
    return bad


def test_a_pose_a_camera_contradicts_is_reported_and_its_step_not_programmed(recording, tmp_path):
    """No silent failure: the stick's pose, fitted from the cameras that see it,
    stands where cam1 saw nothing; observe and run say so and exit 4, and
    run --keep-going writes the other steps' programs."""
    rec, truth = recording
    bad = _blinded(rec, truth, tmp_path)
    out = cli("observe", bad, "--out", tmp_path / "obs")
    assert out.returncode == 4, out.stderr
    assert re.search(r"step 3: not confirmed by the cameras: camera cam1: \d+% of the part's surface facing it "
                     r"stands where it saw nothing \(at most 5%\)", out.stdout), out.stdout
    doc = json.loads((tmp_path / "obs" / "observation.json").read_text())
    verdicts = [s["confirmation"]["confirmed"] for s in doc["steps"]]
    assert verdicts == [True, True, False]
    run = cli("run", bad)
    assert run.returncode == 4 and run.stdout == ""
    assert run.stderr.startswith("apo-kb: step 3 (stick): not confirmed by the cameras: camera cam1:"), run.stderr
    assert run.stderr.rstrip().endswith("(--keep-going writes the other steps' programs)")
    kept = cli("run", bad, "--keep-going", "--out", tmp_path / "prog")
    assert kept.returncode == 4
    program = json.loads((tmp_path / "prog" / "program.json").read_text())
    assert [s["manipulated"] for s in program["steps"]] == ["castle", "block"]
    assert "step 3 (stick): not confirmed by the cameras" in kept.stderr


def test_a_part_no_camera_sees_arrive_is_reported_and_the_rest_programmed(recording, tmp_path):
    """Degrade, don't drop: the stick, hidden from every camera where it lands,
    has no pose; its step says so, keeps it where it was, exits 4, and run
    --keep-going writes the other steps' programs."""
    rec, truth = recording
    bad = _blinded(rec, truth, tmp_path, cameras=(0, 1, 2))
    out = cli("observe", bad, "--out", tmp_path / "obs")
    assert out.returncode == 4, out.stderr
    assert re.search(r"step 3: stick was not seen where it arrived: \d+ of its points in the cameras, 30 needed; "
                     r"its pose after the step is unknown \(kept where it was before\)", out.stdout), out.stdout
    doc = json.loads((tmp_path / "obs" / "observation.json").read_text())
    assert [s["chosen_by"] for s in doc["steps"]][2] == "not seen"
    assert [s["problem"] is None for s in doc["steps"]] == [True, True, False]
    kept = cli("run", bad, "--keep-going", "--out", tmp_path / "prog")
    assert kept.returncode == 4 and "step 3 (stick): stick was not seen where it arrived" in kept.stderr
    program = json.loads((tmp_path / "prog" / "program.json").read_text())
    assert [s["manipulated"] for s in program["steps"]] == ["castle", "block"]


def test_a_later_part_put_where_an_unseen_one_went_is_reported(recording, tmp_path):
    """The block hidden from every camera where it lands: the stick, put onto
    it, may touch it, and says so (its contacts are unknown)."""
    rec, truth = recording
    worlds, steps = observe(_blinded(rec, truth, tmp_path, cameras=(0, 1, 2), step=2))
    assert steps[1].chosen_by == "not seen" and steps[1].problem.startswith("block was not seen where it arrived")
    assert np.array_equal(worlds[2].objects["block"].object2world, worlds[1].objects["block"].object2world)
    assert "stick may touch block, which was not seen where it arrived in step 2" in steps[2].problem
