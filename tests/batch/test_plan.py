"""What a batch will run: the rows it keeps, the options it passes on."""

import json
import shutil

import pytest

from apo_kb.batch import plan_batch
from apo_kb.errors import InputError
from helpers import SCENES

CASTLE = SCENES / "papers" / "001_castle"


@pytest.fixture
def two(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("a", "b"):
        shutil.copytree(CASTLE, tmp_path / "data" / name)
    return tmp_path


def _rows(out, plan, status="ok"):
    out.mkdir(exist_ok=True)
    lines = [json.dumps({"item": it.name, "status": status, "digest": plan.digests[it.name]}) for it in plan.items]
    (out / "results.jsonl").write_text("\n".join(lines) + '\n{"item": "data/b", "sta')   # a row cut by a kill


def test_an_item_with_its_last_digest_is_kept(two):
    plan = plan_batch("run", ["data"], "out")
    assert [it.name for it in plan.todo] == ["data/a", "data/b"] and plan.kept == {}
    _rows(two / "out", plan)
    again = plan_batch("run", ["data"], "out")
    assert again.todo == [] and sorted(again.kept) == ["data/a", "data/b"]
    assert [it.name for it in plan_batch("run", ["data"], "out", options=["--keep-going"]).todo] == [
        "data/a", "data/b"]


def test_retry_failed_runs_the_items_that_did_not_end(two):
    _rows(two / "out", plan_batch("run", ["data"], "out"), status="timeout")
    assert plan_batch("run", ["data"], "out").todo == []
    assert len(plan_batch("run", ["data"], "out", retry_failed=True).todo) == 2


def test_a_cell_is_passed_on_absolute_and_its_contents_are_an_input(two):
    cell = two / "cell.yaml"
    cell.write_text("kind: cell\n")
    plan = plan_batch("simulate", ["data"], "out", options=["--cell", "cell.yaml"])
    assert plan.options == ["--cell", str(cell)]
    assert plan_batch("simulate", ["data"], "out", options=["--cell=cell.yaml"]).options == [f"--cell={cell}"]
    cell.write_text("kind: cell\nid: other\n")
    assert plan_batch("simulate", ["data"], "out", options=["--cell", "cell.yaml"]).digests != plan.digests


def test_the_outputs_may_not_be_inside_an_item(two):
    with pytest.raises(InputError, match=r"expected --out outside the batch's inputs; found .*data/a/out inside"):
        plan_batch("run", ["data"], "data/a/out")
