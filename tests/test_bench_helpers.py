"""The benchmarks' own references still run against the library they measure
(a changed private signature once broke both scripts' brute force unnoticed)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from apo_kb import contacts, load_kb

BENCH = Path(__file__).resolve().parent.parent / "bench"
KB = load_kb()


def _script(name):
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _pairs(found):
    return sorted((c.environment, c.kind, c.pair) for c in found)


def test_bench_contacts_brute_force_finds_what_contacts_finds():
    bench = _script("bench_contacts")
    world = bench.make_world(12, np.random.default_rng(0))
    assert _pairs(bench.brute_force(world, KB)) == _pairs(contacts(world, kb=KB).contacts)


def test_bench_scaling_brute_force_finds_what_contacts_finds():
    bench = _script("bench_scaling")
    world = bench.Clutter(KB).world(12, np.random.default_rng(0))
    found = bench.brute_force(world, KB)
    assert found and _pairs(found) == _pairs(contacts(world, kb=KB).contacts)


@pytest.mark.parametrize("name", ["panda", "xarm6"])
def test_bench_simulation_reference_is_the_shipped_cell_with_the_thread_at_the_base_step(tmp_path, name):
    from dataclasses import fields

    from apo_kb import load_cell

    bench = _script("bench_simulation")
    path = Path(__file__).resolve().parents[1] / "cells" / f"{name}.yaml"
    shipped, reference = load_cell(path), load_cell(bench.reference_cell(path, tmp_path))
    assert shipped.thread_time_step is not None and reference.thread_time_step is None
    differ = [f.name for f in fields(shipped)
              if not np.array_equal(np.asarray(getattr(shipped, f.name), dtype=object),
                                    np.asarray(getattr(reference, f.name), dtype=object))]
    assert differ == ["thread_time_step", "where"]
    # every shipped demonstration is run, the screwed ones against the reference
    assert len(bench.DEMOS) == len(list((path.parents[1] / "scenes").rglob("*demonstration.yaml")))
    assert bench.SCREWED <= set(bench.DEMOS)
