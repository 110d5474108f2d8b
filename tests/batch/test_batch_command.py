"""``apo-kb batch``: a folder of demonstrations run with one command, into one
table that is the same on one worker, on every core and on a local cluster,
and that a killed batch resumes without repeating what finished."""

import csv
import importlib.util
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from apo_kb.batch.table import COLUMNS, TIMING
from apo_kb.cli import main
from helpers import SCENES

BENCH = Path(__file__).resolve().parents[2] / "bench"
CASTLE = (["3d-a", "3d-c", "3d-e"], [["s-to-a"], ["s-to-a", "a-to-c"], ["s-to-e"]])


def _make():
    spec = importlib.util.spec_from_file_location("make_demonstrations", BENCH / "make_demonstrations.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """Six castles turned and moved, and one demonstration whose scene is missing."""
    d = tmp_path_factory.mktemp("batch") / "data"
    _make()(d, 6, seed=1, sources=("castle",))
    shutil.copytree(d / "demo_000", d / "broken")
    (d / "broken" / "s2_block_against_castle.yaml").unlink()
    return d


def batch(*argv, capsys=None):
    status = main(["batch", *map(str, argv)])
    captured = capsys.readouterr() if capsys else None
    batch.err = captured.err if captured else ""
    return status, (json.loads(captured.out) if "--json" in argv else None)


def rows(out):
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


def test_a_batch_has_one_row_an_item_and_each_items_outputs(data, tmp_path, capsys):
    out = tmp_path / "out"
    status, summary = batch("run", data, "--out", out, "--workers", 2, "--json", capsys=capsys)
    assert status == 4 and summary["items"] == 7 and summary["counts"] == {"ok": 6, "bad_input": 1}
    table = {r["item"]: r for r in rows(out)}
    assert list(table) == ["data/broken"] + [f"data/demo_{k:03d}" for k in range(6)]
    broken = table.pop("data/broken")
    assert broken["exit_status"] == 2
    assert broken["error"].endswith("broken/demonstration.yaml:10:10: expected a scene file; found none that can be "
                                    "used")
    assert "\n" not in broken["error"]
    for name, r in table.items():
        assert (r["status"], r["exit_status"], r["steps"]) == ("ok", 0, 3)
        assert (r["relations"], r["models"]) == CASTLE
        assert r["seconds"] > 0 and r["peak_memory_mb"] > 50 and r["error"] is None
    with open(out / "results.csv", newline="") as fh:
        table_csv = list(csv.DictReader(fh))
    assert tuple(table_csv[0]) == COLUMNS
    assert table_csv[1]["relations"] == "3d-a 3d-c 3d-e"
    assert table_csv[1]["models"] == "s-to-a; s-to-a -> a-to-c; s-to-e"
    # an item's outputs are what the command itself writes
    assert main(["run", str(data / "demo_003"), "--out", str(tmp_path / "alone")]) == 0
    item = out / "items" / "data" / "demo_003"
    assert (item / "program.txt").read_text() == (tmp_path / "alone" / "program.txt").read_text()
    assert json.loads((item / "result.json").read_text())["steps"][2]["relation_after"] == "3d-e"
    assert "error" in json.loads((out / "items" / "data" / "broken" / "result.json").read_text())


def test_a_second_run_keeps_the_unchanged_items_and_runs_a_changed_one(data, tmp_path, capsys):
    work = tmp_path / "data"
    shutil.copytree(data, work)
    out = tmp_path / "out"
    batch("run", work, "--out", out, "--json", capsys=capsys)
    first = rows(out)
    _, again = batch("run", work, "--out", out, "--json", capsys=capsys)
    assert (again["ran"], again["skipped"]) == (0, 7)
    assert rows(out) == first
    scene = work / "demo_004" / "s3_stick_in_block.yaml"
    scene.write_text(scene.read_text() + "\n# touched\n")
    _, changed = batch("run", work, "--out", out, "--json", capsys=capsys)
    assert (changed["ran"], changed["skipped"]) == (1, 6)
    _, other = batch("run", work, "--out", out, "--json", "--", "--keep-going", capsys=capsys)
    assert other["ran"] == 7   # other options: other results


def test_a_killed_batch_resumes_without_repeating_finished_items(data, tmp_path):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "apo_kb.cli", "batch", "run", str(data), "--out", str(out), "--workers", "1", "--json"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "results.jsonl").is_file() and len(rows(out)) >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)   # the batch and its workers, at once
    proc.wait()
    finished = {r["item"] for r in rows(out)}
    assert 2 <= len(finished) < 7
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 4, done.stderr
    summary = json.loads(done.stdout)
    assert (summary["ran"], summary["skipped"]) == (7 - len(finished), len(finished))
    final = rows(out)
    assert len(final) == len({r["item"] for r in final}) == 7


def _as_started(sig, blocked: bool) -> None:
    """The batch as a terminal's foreground job gets it: the signal's default
    action, whatever the test runner inherited (a shell's background job runs
    with SIGINT ignored, which Python and the batch rightly keep), and then
    blocked if ``blocked``."""
    signal.signal(sig, signal.SIG_DFL)
    if blocked:
        signal.pthread_sigmask(signal.SIG_BLOCK, {sig})


@pytest.mark.parametrize("sig, blocked", [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGTERM, True)])
def test_a_stopped_batch_says_how_to_go_on_and_leaves_no_worker(tmp_path, sig, blocked):
    """Stopped by Ctrl-C or a job scheduler's SIGTERM, also when it was started
    with the signal blocked (as from a test runner's thread, where it waited
    unseen until the batch ended, exit 0)."""
    # 40 castles, so that the batch cannot end before the signal comes, also on
    # a loaded machine where rows arrive in bursts (with the 7 of `data` it did)
    data = tmp_path / "many"
    _make()(data, 40, seed=2, sources=("castle",))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "apo_kb.cli", "batch", "run", str(data), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: _as_started(sig, blocked))
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and not ((out / "results.jsonl").is_file() and rows(out)):
        time.sleep(0.05)
    workers = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert workers
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 130 and stdout == ""
    assert re.fullmatch(r"apo-kb: batch: stopped after \d item\(s\) of this run; they are kept in .*results\.jsonl: "
                        r"the same command goes on with the others\n", stderr), stderr
    assert 1 <= len(rows(out)) < 40 and (out / "results.csv").is_file()
    time.sleep(1.0)
    assert not [w for w in workers if Path(f"/proc/{w}").exists()]


def _same(out):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows(out)]


def test_the_table_is_the_same_on_one_worker_every_core_and_a_local_cluster(data, tmp_path, capsys):
    from distributed import LocalCluster

    batch("run", data, "--out", tmp_path / "one", "--workers", 1, capsys=capsys)
    batch("run", data, "--out", tmp_path / "all", capsys=capsys)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        status, summary = batch("run", data, "--out", tmp_path / "cluster", "--cluster", cluster.scheduler_address,
                                "--json", capsys=capsys)
    assert status == 4 and summary["ran"] == 7
    assert _same(tmp_path / "one") == _same(tmp_path / "all") == _same(tmp_path / "cluster")
    workers = {r["worker"] for r in rows(tmp_path / "cluster")}
    assert len(workers) == 2


def test_the_cluster_can_come_from_the_environment(data, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("APO_KB_CLUSTER", "tcp://127.0.0.1:9")
    status, _ = batch("run", data / "demo_000", "--out", tmp_path / "o", capsys=capsys)
    assert status == 2
    assert batch.err.startswith("apo-kb: expected a Dask scheduler at 'tcp://127.0.0.1:9' (--cluster or "
                                "APO_KB_CLUSTER); found none answering")
    assert len(batch.err.splitlines()) == 1


@pytest.mark.parametrize("argv, message", [
    (["--", "--bogus"], "unrecognized arguments: --bogus"),
    (["--", "--out", "x"], r"expected options of 'apo-kb run' after --; found --out \(the batch gives each item"),
    (["--", "--kb", "k"], r"found --kb \(give it before --, for the batch\)"),
    (["--workers", "0"], "expected --workers from 1 to 1024; found 0"),
    (["--time-limit", "-1"], "expected --time-limit of 0 .no limit. or more; found -1"),
])
def test_bad_batch_arguments_are_refused_before_any_item_runs(data, tmp_path, capsys, argv, message):
    out = tmp_path / "o"
    argv = [a.replace("x", str(tmp_path / "x")) if a == "x" else a for a in argv]
    status = main(["batch", "run", str(data), "--out", str(out), *argv])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert re.search(message, err), err
    assert not (out / "results.jsonl").exists()


def test_list_shows_the_items_and_runs_none(data, tmp_path, capsys):
    assert main(["batch", "run", str(data), "--out", str(tmp_path / "o"), "--list"]) == 0
    text = capsys.readouterr().out
    assert "data/demo_005  demonstration" in text and text.strip().endswith("7 item(s): 7 to run, 0 kept")
    assert not (tmp_path / "o" / "results.jsonl").exists()


@pytest.mark.slow
@pytest.mark.pybullet
def test_record_observe_and_simulate_batches(tmp_path, capsys):
    data = tmp_path / "data"
    _make()(data, 2, seed=3, yaw_deg=3, shift_mm=5, sources=("castle",))
    recs = tmp_path / "recs"
    # 320x240: at 160x120 the stick is found in 2 of its 13 frames, its quarter turn a guess (exit 4)
    status, summary = batch("record", data, "--out", recs, "--json", "--", "--size", "320x240", "--cameras", "2",
                            capsys=capsys)
    assert status == 0 and summary["counts"] == {"ok": 2}
    status, summary = batch("observe", recs / "items", "--out", tmp_path / "obs", "--json", capsys=capsys)
    assert summary["counts"] == {"ok": 2}
    assert (tmp_path / "obs" / "items" / "items" / "data" / "demo_001" / "demonstration.yaml").is_file()
    status, summary = batch("simulate", data, "--out", tmp_path / "sim", "--json", capsys=capsys)
    assert status == 0 and summary["counts"] == {"ok": 2}
    assert all((r["relations"], r["models"]) == CASTLE for r in rows(tmp_path / "sim"))
