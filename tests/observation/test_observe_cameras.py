"""The observer under cameras its other tests do not use (issue 29, item 3):
one camera 20 degrees above the parts. Its view of the stick standing in the
castle fits as well 13 to 27 mm higher, where the stick's top would stand in
front of the empty space beyond the table; the camera's confirmation slides
it back to where it agrees."""

import json
import subprocess
import sys

import numpy as np
import pytest

from helpers import SCENES, observed_pose_errors

CASTLE = SCENES / "papers/001_castle/demonstration.yaml"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def low(tmp_path_factory):
    base = tmp_path_factory.mktemp("low")
    rec = base / "rec"
    out = cli("record", CASTLE, "--out", rec, "--cameras", "1", "--elevation", "20", "--noise", "1", "--seed", "2")
    assert out.returncode == 0, out.stderr
    truth = json.loads((rec / "truth" / "truth.json").read_text())
    obs = cli("observe", rec, "--out", base / "obs", "--json")
    assert obs.returncode == 0, obs.stdout + obs.stderr
    return rec, truth, base / "obs", json.loads(obs.stdout)


def test_one_low_camera_puts_every_part_where_it_is(low):
    _, truth, out_dir, report = low
    assert all(s["confirmation"]["confirmed"] and s["problem"] is None for s in report["steps"])
    for oid, mm, deg in observed_pose_errors(out_dir, report["steps"], truth, CASTLE):
        assert mm < 1.0 and deg < 1.0, (oid, mm, deg)
    stick = report["steps"][2]
    assert ", then the cameras (the fit was contradicted: camera cam0: " in stick["chosen_by"]


def test_one_low_camera_gives_the_true_program(low):
    rec, _, _, _ = low
    seen, true = cli("run", rec, "--json"), cli("run", CASTLE, "--json")
    assert seen.returncode == 0 and true.returncode == 0, seen.stderr
    for pa, pb in zip(json.loads(seen.stdout)["program"], json.loads(true.stdout)["program"], strict=True):
        assert [c["command"] for c in pa] == [c["command"] for c in pb]
        for ca, cb in zip(pa, pb):
            if ca["tcp"] is not None:
                assert np.linalg.norm(np.subtract(ca["tcp"]["position"], cb["tcp"]["position"])) < 1.0


def test_record_refuses_an_elevation_out_of_range(tmp_path):
    out = cli("record", CASTLE, "--out", tmp_path / "r", "--elevation", "95")
    assert out.returncode == 2 and out.stderr == "apo-kb: expected elevation from 5 to 90; found 95\n"
    assert not (tmp_path / "r").exists()
