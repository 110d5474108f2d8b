"""The batch engine's local pool: every task gets an outcome, whatever the
others do; the limits end the item, never the batch."""

import os

import pytest

from apo_kb.batch import Limits, map_tasks
from apo_kb.batch.child import reference_of
from apo_kb.batch.pool import call_in_worker

TASK = "batch_tasks:task"


def outcomes(tasks, **kw):
    got = dict(map_tasks(TASK, tasks, **kw))
    assert sorted(got) == list(range(len(tasks)))
    return [got[k] for k in range(len(tasks))]


def test_every_task_has_its_value_and_measures():
    out = outcomes([("double", k) for k in range(7)], workers=2)
    assert [o["value"] for o in out] == [2 * k for k in range(7)]
    assert all(o["status"] == "done" and o["error"] is None for o in out)
    assert all(o["seconds"] >= 0 and o["cpu_seconds"] >= 0 and o["peak_memory_mb"] > 5 for o in out)


def test_a_failing_hanging_or_crashing_item_never_stops_the_others():
    tasks = [("double", 1), ("sleep", 600), ("kill", 0), ("raise", "thing"), ("allocate", 2000), ("double", 3)]
    out = outcomes(tasks, workers=2, limits=Limits(seconds=3, memory_mb=500))
    assert [o["status"] for o in out] == ["done", "timeout", "crashed", "error", "memory_limit", "done"]
    assert out[1]["error"] == "took more than 3 s; its worker was stopped"
    assert out[2]["error"] == "its worker was killed by SIGKILL (perhaps out of memory)"
    assert out[3]["error"] == "ValueError: no thing here"   # one line
    assert out[4]["error"] == "went past the memory limit of 500 MB"
    assert out[5]["value"] == 6


def test_memory_under_the_limit_is_allowed_and_measured():
    (o,) = outcomes([("allocate", 200)], workers=1, limits=Limits(memory_mb=500))
    assert o["status"] == "done" and o["value"] == 200 * 2**20
    assert 200 <= o["peak_memory_mb"] < 400


def test_the_initializer_runs_once_per_worker():
    out = outcomes([("pid", 0)] * 8, workers=2, initializer="batch_tasks:remember", initargs=("kb",))
    pids = {o["value"][0] for o in out}
    assert 1 <= len(pids) <= 2 and os.getpid() not in pids
    assert {o["value"][1] for o in out} == {1}


def test_a_worker_killed_for_its_time_is_replaced():
    out = outcomes([("sleep", 600), ("pid", 0), ("pid", 0)], workers=1, limits=Limits(seconds=2))
    assert out[0]["status"] == "timeout"
    assert out[1]["status"] == out[2]["status"] == "done"


def test_a_worker_that_cannot_start_reports_it_on_every_task():
    out = outcomes([("double", 1), ("double", 2)], workers=1, initializer="batch_tasks:missing")
    assert [o["status"] for o in out] == ["error", "error"]
    assert out[0]["error"].startswith("the worker could not start: AttributeError")


def test_one_call_in_a_kept_worker():
    first = call_in_worker(TASK, ("pid", 0), initializer="batch_tasks:remember", initargs=("x",))
    again = call_in_worker(TASK, ("pid", 0), initializer="batch_tasks:remember", initargs=("x",))
    assert first["value"] == again["value"]   # the same process, initialised once
    assert call_in_worker(TASK, ("sleep", 600), Limits(seconds=1))["status"] == "timeout"


def test_only_module_level_functions_go_to_a_worker():
    assert reference_of(os.getcwd) == "posix:getcwd"
    with pytest.raises(TypeError, match="expected a module-level function"):
        reference_of(lambda t: t)
