"""Hostile and careless input to the surfaces added after the first round:
recordings, cells, robots, reports, output targets and the terminal. Each case
runs in its own process with a memory limit, ends in exit 2 with one line, and
reads nothing outside the paths it was given."""

import json
import os
import shutil
from pathlib import Path

import pytest

from harness import run_cli

REPO = Path(__file__).resolve().parents[2]
BAR = REPO / "scenes" / "papers" / "000_bar"
CASTLE = REPO / "scenes" / "papers" / "001_castle" / "demonstration.yaml"
CELL = (REPO / "cells" / "panda.yaml").read_text()


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A small recording of the castle: two cameras, 320x240, five frames a second."""
    rec = tmp_path_factory.mktemp("rec") / "castle"
    out = run_cli("record", CASTLE, "--out", rec, "--cameras", "2", "--size", "320x240", "--fps", "5")
    assert out.returncode == 0, out.stderr
    return rec


def damaged(recording, tmp_path, change):
    """A copy of the recording with ``change(folder, metadata)`` applied."""
    rec = tmp_path / "rec"
    shutil.copytree(recording, rec, symlinks=True)
    meta = json.loads((rec / "recording.json").read_text())
    change(rec, meta)
    (rec / "recording.json").write_text(json.dumps(meta))
    return rec


def one_line_exit_2(out, part):
    assert out.clean and out.returncode == 2, (out.returncode, out.stderr[-2000:])
    assert part in out.stderr, out.stderr


def _link_out(target):
    def change(rec, meta):
        f = rec / "cameras" / "cam0" / "gray" / "000003.png"
        f.unlink()
        f.symlink_to(target)
    return change


def test_a_frame_linked_out_of_the_recording_is_not_read(recording, tmp_path):
    outside = tmp_path / "outside.png"
    shutil.copy(recording / "cameras" / "cam0" / "gray" / "000003.png", outside)
    messages = set()
    for name, target in (("copy", outside), ("passwd", Path("/etc/passwd")), ("none", tmp_path / "missing.png")):
        sub = tmp_path / name
        sub.mkdir()
        out = run_cli("observe", damaged(recording, sub, _link_out(target)), "--out", sub / "obs")
        one_line_exit_2(out, "expected a readable PNG image; found none that can be used")
        messages.add(out.stderr.split(": ", 2)[-1])
        assert not (sub / "obs").exists()
    # the same words whether the file outside exists, is an image or is not one
    assert len(messages) == 1, messages


def test_a_camera_folder_linked_out_of_the_recording_is_not_read(recording, tmp_path):
    def change(rec, meta):
        grey = rec / "cameras" / "cam1" / "gray"
        shutil.move(grey, tmp_path / "elsewhere")
        grey.symlink_to(tmp_path / "elsewhere")
    out = run_cli("observe", damaged(recording, tmp_path, change), "--out", tmp_path / "obs")
    one_line_exit_2(out, "found none that can be used")


@pytest.mark.parametrize("name, change, part", [
    ("duplicate frame ids", lambda rec, m: m["frames"][3].update(id=m["frames"][2]["id"]),
     "expected a frame id once; found id 2 again"),
    ("an image size the images are not", lambda rec, m: m.update(image_size=[640, 480]),
     "expected image_size to be the cameras' width_height [320, 240]; found [640, 480]"),
    ("a million frames", lambda rec, m: m.update(frames=[{"id": k, "time_s": k / 10} for k in range(10 ** 6)]),
     "expected a recording file of at most 16777216 bytes"),
    ("more frames than the schema's most", lambda rec, m: m.update(frames=[{"id": k, "time_s": k / 10}
                                                                           for k in range(200_000)]),
     "expected at most 100000 frames; found 200000"),
    ("width_height of text", lambda rec, m: _camera(rec, width_height=["a", "b"]),
     "expected width_height as two whole numbers of pixels from 8 to 4096; found ['a', 'b']"),
    ("width_height of one number", lambda rec, m: _camera(rec, width_height=[320]),
     "expected width_height as two whole numbers of pixels from 8 to 4096; found [320]"),
    ("a camera file nested deep", lambda rec, m: (rec / "cameras/cam0/scene_camera.json").write_text(
        "[" * 100000 + "]" * 100000), "nested at most 64 deep"),
    ("a NaN in a camera file", lambda rec, m: (rec / "cameras/cam0/scene_camera.json").write_text(
        '{"0": {"cam_K": [NaN, 0, 0, 0, 1, 0, 0, 0, 1]}}'), "expected camera file (scene_camera.json) in standard JSON"),
])
def test_a_careless_recording(recording, tmp_path, name, change, part):
    out = run_cli("observe", damaged(recording, tmp_path, change), "--out", tmp_path / "obs")
    one_line_exit_2(out, part)
    assert not (tmp_path / "obs").exists()


def _camera(rec, **fields):
    f = rec / "cameras" / "cam0" / "scene_camera.json"
    entries = json.loads(f.read_text())
    for e in entries.values():
        e.update(fields)
    f.write_text(json.dumps(entries))


def _steps(tmp_path, demonstration):
    run = run_cli("run", BAR, "--out", tmp_path / "out", cwd=REPO)
    assert run.returncode == 0, run.stderr
    record = json.loads((tmp_path / "out" / "steps.json").read_text())
    record["demonstration"] = demonstration
    (tmp_path / "out" / "steps.json").write_text(json.dumps(record))
    return tmp_path / "out" / "steps.json"


@pytest.mark.parametrize("demonstration, part", [
    ("/etc/passwd", "expected the demonstration it names inside the current folder; found /etc/passwd"),
    ("../../..", "expected the demonstration it names inside the current folder; found ../../.."),
    (12, "(a 'demonstration' path); found int"),
])
def test_a_report_reads_no_demonstration_outside_the_current_folder(tmp_path, demonstration, part):
    steps = _steps(tmp_path, demonstration)
    out = run_cli("report", steps, "--out", tmp_path / "report", cwd=REPO)
    one_line_exit_2(out, part)
    assert not (tmp_path / "report").exists()


def test_a_report_of_another_demonstration_is_refused(tmp_path):
    steps = _steps(tmp_path, "scenes/papers/001_castle/demonstration.yaml")
    out = run_cli("report", steps, "--out", tmp_path / "report", cwd=REPO)
    one_line_exit_2(out, "expected the demonstration of the run, whose steps moved bar, bolt, head")
    out = run_cli("report", steps, "--out", tmp_path / "report", "--demonstration", BAR, cwd=tmp_path)
    assert out.returncode == 0 and (tmp_path / "report" / "report.html").is_file(), out.stderr


def test_a_steps_file_nested_100000_deep(tmp_path):
    (tmp_path / "steps.json").write_text("[" * 100000 + "]" * 100000)
    one_line_exit_2(run_cli("report", tmp_path / "steps.json", "--out", tmp_path / "r"), "nested at most 64 deep")


def _laughs():
    entities = "".join(f'<!ENTITY a{k} "{("&a%d;" % (k - 1)) * 10 if k else "lol"}">' for k in range(10))
    return f'<?xml version="1.0"?>\n<!DOCTYPE robot [{entities}]>\n<robot name="&a9;"/>\n'


@pytest.mark.parametrize("old, new, extra, part", [
    ("tcp_link: 11", "tcp_link: 999", None, "expected robot.tcp_link to be a link of franka_panda/panda.urdf "
                                           "(0 to 11); found 999"),
    ("arm_joints: [0, 1, 2, 3, 4, 5, 6]", "arm_joints: [0, 1, 2, 3, 4, 5, 7]", None,
     "expected robot.arm_joints to be moving joints of franka_panda/panda.urdf"),
    ("time_step_s: 0.004166666666666667", "time_step_s: 1.0e-12", None, "expected physics.time_step_s >= 0.0001"),
    ("joint_speed_deg_s: 40", "joint_speed_deg_s: 1.0e-12", None, "expected robot.joint_speed_deg_s >= 1"),
    ("franka_panda/panda.urdf", "robot.urdf", "this is not XML {", "to be XML; found syntax error"),
    ("franka_panda/panda.urdf", "robot.urdf", _laughs(), "expected a URDF without a DOCTYPE or entities"),
])
def test_a_careless_cell(tmp_path, old, new, extra, part):
    assert old in CELL
    (tmp_path / "cell.yaml").write_text(CELL.replace(old, new))
    if extra is not None:
        (tmp_path / "robot.urdf").write_text(extra)
    one_line_exit_2(run_cli("simulate", BAR, "--cell", tmp_path / "cell.yaml"), part)


@pytest.mark.parametrize("argv, part", [
    (["simulate", BAR, "--gif", "a.txt"], "--gif a.txt: expected a file name ending in .gif; found '.txt'"),
    (["simulate", BAR, "--gif", "/proc/x.gif"], "--gif /proc/x.gif: cannot write there"),
    (["simulate", BAR, "--gif", "."], "expected a file name ending in .gif"),
    (["simulate", BAR, "--frames", "FILE"], "expected a folder for the outputs; found a file"),
    (["demo", "--out", "FILE"], "expected a folder for the outputs; found a file"),
    (["record", CASTLE, "--out", "FILE"], "expected a folder for the outputs; found a file"),
    (["run", BAR, "--out", "/tmp/" + "x" * 5000], "expected a path of at most 4096 characters"),
    (["run", BAR, "--report", "/dev/null/x"], "expected a folder above it"),
])
def test_an_output_that_cannot_be_written_is_refused_before_any_work(tmp_path, argv, part):
    f = tmp_path / "a-file"
    f.write_text("x")
    out = run_cli(*[f if a == "FILE" else a for a in argv], cwd=tmp_path, env=dict(os.environ, APO_KB_NO_CACHE="1"))
    one_line_exit_2(out, part)
    # before any work: no knowledge was even read (that would need its cache or a parse)
    assert f.read_text() == "x" and sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_outputs_keep_their_folder_mode_and_links(tmp_path):
    private = tmp_path / "private"
    private.mkdir()
    private.chmod(0o700)
    target = tmp_path / "target"
    target.mkdir()
    (tmp_path / "link").symlink_to(target)
    (tmp_path / "program-target.txt").write_text("old")
    (tmp_path / "program.txt").symlink_to(tmp_path / "program-target.txt")
    for argv in (["run", BAR, "--out", private], ["run", BAR, "--out", tmp_path / "link"],
                 ["recognize", BAR / "s0_parts_waiting.yaml", BAR / "s1_bar_across_bodies.yaml",
                  "--program", tmp_path / "program.txt"]):
        out = run_cli(*argv)
        assert out.returncode == 0, out.stderr
    assert private.stat().st_mode & 0o777 == 0o700 and (private / "program.json").is_file()
    assert (tmp_path / "link").is_symlink() and (target / "program.json").is_file()
    assert (tmp_path / "program.txt").is_symlink() and "bar" in (tmp_path / "program-target.txt").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "private", "program-target.txt", "program.txt",
                                                         "target"]


def test_a_killed_writers_partial_folder_is_removed_by_the_next(tmp_path):
    dead = 2 ** 22 + 12345      # above Linux's default pid_max: no process has it
    (tmp_path / f".out.partial-{dead}").mkdir()
    (tmp_path / f".out.partial-{dead}" / "program.txt").write_text("half")
    assert run_cli("run", BAR, "--out", tmp_path / "out").returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize("name", ['"mid\\e]52;c;SGVsbG8=\\adle"', '"middle\\nbar  3d-a -> forged"'])
def test_a_name_with_control_characters_is_refused_and_shown_escaped(tmp_path, name):
    demo = tmp_path / "demo"
    shutil.copytree(BAR, demo)
    for f in demo.glob("s*.yaml"):
        f.write_text(f.read_text().replace("  - name: middle", f"  - name: {name}"))
    out = run_cli("run", demo)
    one_line_exit_2(out, "expected a name or value on one line without control characters at "
                         "objects[4].grasps[0].name")
    assert "\x1b" not in out.stderr and "\\x1b" in out.stderr or "\\n" in out.stderr


def test_a_path_with_an_escape_sequence_reaches_the_terminal_escaped(tmp_path):
    out = run_cli("scene", tmp_path / "\x1b]52;c;SGVsbG8=\x07.yaml")
    one_line_exit_2(out, "\\x1b]52;c;SGVsbG8=\\x07.yaml: expected a readable YAML file")
    assert "\x1b" not in out.stderr and "\x07" not in out.stderr


@pytest.mark.parametrize("env, part", [
    ({"APO_KB_PATH": "/"}, "expected a knowledge folder of at most 10000 files and folders"),
    ({"APO_KB_PATH": "x" * 5000}, "expected a knowledge file or folder; found no such path"),
])
def test_a_careless_knowledge_path(env, part):
    out = run_cli("transitions", env=dict(os.environ, APO_KB_NO_CACHE="1", **env))
    one_line_exit_2(out, part)


def test_a_loop_of_links_in_the_roots(tmp_path):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    out = run_cli("scene", REPO / "scenes" / "cad" / "peg_through_plate.yaml",
                  env=dict(os.environ, APO_KB_ROOTS=str(tmp_path / "loop")))
    one_line_exit_2(out, "APO_KB_ROOTS: expected folders")


@pytest.mark.parametrize("argv", [["completion", "fish"], ["run"], ["classify", "--tolerance", "abc", "0,0,1"],
                                  ["nosuchcommand"], [], ["transitions", "--form", "3d-s"], ["classify"]])
def test_a_usage_error_is_one_line_and_a_json_error_object(argv):
    out = run_cli(*argv)
    one_line_exit_2(out, "")
    assert "usage:" not in out.stderr
    out = run_cli(*argv, "--json")
    assert out.returncode == 2 and out.clean
    error = json.loads(out.stdout)["error"]
    assert error["exit_status"] == 2 and error["message"] in out.stderr


@pytest.mark.parametrize("urdf", ["/etc/passwd", "../outside.urdf", "/nonexistent/robot.urdf"])
def test_a_cell_reads_no_urdf_outside_its_places(tmp_path, urdf):
    (tmp_path / "outside.urdf").write_text('<robot name="r"/>')
    cells = tmp_path / "cells"
    cells.mkdir()
    (cells / "cell.yaml").write_text(CELL.replace("franka_panda/panda.urdf", urdf))
    out = run_cli("simulate", BAR, "--cell", cells / "cell.yaml")
    one_line_exit_2(out, "below the cell file's folder, in pybullet_data or in a folder of APO_KB_ROOTS; "
                         "found none that can be used")


def test_a_recording_does_not_replace_a_folder_of_other_files(tmp_path):
    mine = tmp_path / "mine"
    shutil.copytree(BAR, mine)
    before = sorted(p.name for p in mine.iterdir())
    out = run_cli("record", CASTLE, "--out", mine, "--cameras", "1", "--size", "64x48")
    one_line_exit_2(out, "expected a new folder or an earlier recording to replace; found a folder holding other files")
    assert sorted(p.name for p in mine.iterdir()) == before


@pytest.mark.parametrize("old, new, part", [
    ("rest_joints_deg: [0, -30, 0, -140, 0, 110, 45]", "rest_joints_deg: [0, -30, 0, -140, 0, 110]",
     "expected robot.rest_joints_deg to have one angle for each of the 7 arm joints; found 6"),
    ("finger_joints: [9, 10]", "finger_joints: [9]", "expected robot.finger_joints to have at least 2 item(s)"),
    ("arm_joints: [0, 1, 2, 3, 4, 5, 6]", "arm_joints: [0, 0, 1, 2, 3, 4, 5]",
     "expected each item of robot.arm_joints once; found 0 again"),
    ("arm_joints: [0, 1, 2, 3, 4, 5, 6]", "arm_joints: [0, 1, 2, 3, 4, 5, 9]",
     "expected robot.arm_joints and robot.finger_joints to be different joints; found 9 in both"),
])
def test_a_cells_joints_are_checked_before_any_work(tmp_path, old, new, part):
    assert old in CELL
    (tmp_path / "cell.yaml").write_text(CELL.replace(old, new))
    out = run_cli("simulate", BAR, "--cell", tmp_path / "cell.yaml", env=dict(os.environ, APO_KB_NO_CACHE="1"))
    one_line_exit_2(out, part)


@pytest.mark.parametrize("argv, part", [
    (["recognize", BAR / "s0_parts_waiting.yaml", BAR / "s1_bar_across_bodies.yaml", "--manipulated", "nosuch"],
     "expected the manipulated object to be one of table, part-table, body-1, body-2, bar, bolt, head; "
     "found 'nosuch'"),
    (["plot", "sphere", "--out", "s.svg"], "plot sphere: expected contact normals X,Y,Z; found none"),
    (["record", CASTLE, "--out", "r", "--seed", "-1"], "expected seed from 0 to 4294967295; found -1"),
    (["record", CASTLE, "--out", "r", "--fps", "inf"], "expected fps from 1 to 120; found inf"),
    (["report", "/etc/hostname", "--out", "rep"], "expected steps.json file in standard JSON"),
])
def test_a_careless_argument_is_exit_2_and_writes_nothing(tmp_path, argv, part):
    one_line_exit_2(run_cli(*argv, cwd=tmp_path), part)
    assert list(tmp_path.iterdir()) == []
