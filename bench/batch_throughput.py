"""Table 5 of bench_scaling.py: batches, items a second against workers.

A dataset of demonstrations (bench/make_demonstrations.py: the five built-in
ones in turn, each world turned and moved) is recognised by ``apo-kb batch
run`` on 1 worker, on ``--workers`` and on a Dask cluster (``--cluster``, else
a local cluster of ``--workers`` started here), against the reference: the
same demonstrations recognised one after another in one process through the
library. A smaller set of castles is simulated (``apo-kb batch simulate``)
the same way. Every run of a kind must give the same results table. The CPU
seconds of the items grow with the workers where the cores share the host's
caches and memory: the speed-up's bound is workers x CPU(1) / CPU(N). The
first rows measure the machine's own ceiling: tasks of pure arithmetic on 1
and on ``--workers`` workers.
"""

from __future__ import annotations

import contextlib
import statistics
import tempfile
import time
from pathlib import Path

from make_demonstrations import make

from apo_kb import load_demonstration, load_kb, recognize_sequence, step_program
from apo_kb.batch import default_workers, map_values, run_batch
from apo_kb.batch.table import TIMING


def _has_dask() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


@contextlib.contextmanager
def _cluster(address, workers):
    """The cluster to measure: the one given, else a local one of ``workers``."""
    if address:
        yield address, f"cluster at {address}"
        return
    from distributed import LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as c:
        yield c.scheduler_address, f"local Dask cluster of {workers}"


def _serial(data: Path) -> float:
    """Wall seconds of the reference: every demonstration recognised and
    programmed in this process, one after another (the knowledge loaded once)."""
    t0 = time.perf_counter()
    kb = load_kb()
    for f in sorted(data.glob("*/demonstration.yaml")):
        for step in recognize_sequence(load_demonstration(f, kb), kb):
            step_program(step, kb)
    return time.perf_counter() - t0


def spin(n: int) -> int:
    """A task of pure Python arithmetic: what the machine's cores give, and nothing else."""
    x = 0
    for i in range(n):
        x += i
    return x


def _ceiling(workers: int) -> None:
    """The machine's own ceiling: the speed-up of CPU-bound tasks with no
    input, output or memory traffic (two vCPUs of one host may give less than 2)."""
    walls = []
    for w in sorted({1, workers}):
        t0 = time.perf_counter()
        map_values(spin, [20_000_000] * 4 * workers, workers=w, cluster="")
        walls.append(time.perf_counter() - t0)
    n = 4 * workers
    for w, wall in zip(sorted({1, workers}), walls):
        print(f"| machine ceiling: pure arithmetic | {w} worker(s) | {n} | {n} | {wall:.1f} | | {n / wall:.2f} | "
              f"{walls[0] / wall:.2f} | |", flush=True)


def _same(rows) -> list:
    return [{k: v for k, v in r.items() if k not in TIMING and k != "outputs"} for r in rows]


def _measure(kind, command, data, out, runs, reference, workers_n, cluster):
    """Print one row a run; returns the runs' (label, wall seconds, rows). The
    cluster (``None`` for a local one) is started for its own run only, so
    that its idle processes take nothing from the others."""
    done = []
    for label, workers, on_cluster in runs:
        with contextlib.ExitStack() as stack:
            address = None
            if on_cluster:
                address, label = stack.enter_context(_cluster(cluster, workers_n))
            t0 = time.perf_counter()
            summary = run_batch(command, [data], out / f"{command}-{len(done)}", workers=workers,
                                cluster=address or "")
            wall = time.perf_counter() - t0
        done.append((label, wall, summary.rows))
        reference = reference or wall   # no reference of its own: the first run
        n = len(summary.rows)
        peak = max(r["peak_memory_mb"] or 0 for r in summary.rows)
        ok = sum(r["status"] == "ok" for r in summary.rows)
        cpu = sum(r["cpu_seconds"] or 0 for r in summary.rows)
        print(f"| {kind} | {label} | {n} | {ok} | {wall:.1f} | {cpu:.0f} | {n / wall:.2f} | {reference / wall:.2f} | "
              f"{peak:.0f} |", flush=True)
    same = all(_same(rows) == _same(done[0][2]) for _, _, rows in done)
    print(f"| {kind} | the same results table on every run | | | | | | {'yes' if same else 'NO'} | |")
    return done, same


def table_batches(workers=None, cluster=None, items=200, sim_items=6) -> bool:
    """Table 5; returns whether every run of a kind gave the same table."""
    workers = workers or default_workers()
    print(f"\n5. Batches: {items} demonstrations recognised, {sim_items} castles simulated (wall seconds; "
          "speed-up over the first row of its kind)")
    print("| batch | engine | items | ok | wall s | CPU s of the items | items/s | speed-up | peak MB an item |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as d:
        data, castles, out = Path(d) / "data", Path(d) / "castles", Path(d) / "out"
        make(data, items, seed=0)
        make(castles, sim_items, seed=0, yaw_deg=3, shift_mm=5, sources=("castle",))
        serial = _serial(data)
        print(f"| recognition | serial, in one process (reference) | {items} | | {serial:.1f} | | "
              f"{items / serial:.2f} | 1.00 | |")
        runs = [("1 worker", 1, None)] + ([(f"{workers} workers", workers, None)] if workers > 1 else [])
        runs += [("cluster", None, True)] if cluster or _has_dask() else []
        _ceiling(workers)
        recognised, same_r = _measure("recognition", "run", data, out, runs, serial, workers, cluster)
        simulated, same_s = _measure("simulation", "simulate", castles, out, runs, None, workers, cluster)
    _estimate(recognised, workers)
    return same_r and same_s


def _estimate(recognised, workers) -> None:
    """A 4,000-demonstration dataset on 64 cores, from the measured item cost and overhead."""
    label, wall, rows = recognised[-1]
    item = statistics.mean(r["seconds"] for r in rows)
    overhead = max(0.0, wall * workers / len(rows) - item)
    start = recognised[0][1] - sum(r["seconds"] for r in recognised[0][2])   # one worker's start-up and hand-offs
    estimate = 4000 * (item + overhead) / 64 + max(0.0, start)
    print(f"estimate, 4,000 such demonstrations on a 64-core cluster: {estimate / 60:.1f} min "
          f"(an item {item:.2f} s, the engine's overhead an item {overhead:.3f} s on {label}, "
          f"start-up {max(0.0, start):.1f} s)")
