"""The benchmarks' own references still run against the library they measure
(a changed private signature once broke both scripts' brute force unnoticed)."""

import importlib.util
from pathlib import Path

import numpy as np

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
