"""The benches' --workers and --cluster: their runs go through apo_kb's batch
engine (apo_kb.batch.map_values), on every core by default or on a Dask cluster."""

from __future__ import annotations

import time

from apo_kb.batch import cluster_address, default_workers, map_values


def add_engine_options(ap) -> None:
    ap.add_argument("--workers", type=int, default=None, metavar="N",
                    help="worker processes (default: one a core)")
    ap.add_argument("--cluster", metavar="ADDRESS", default=None,
                    help="a Dask scheduler (tcp://host:8786; default APO_KB_CLUSTER; none: this machine)")


def run_all(function, tasks, args, initializer=None, initargs=()):
    """The outcomes of ``function`` on every task, in order, and a line that
    says where they ran and what they took."""
    started = time.perf_counter()
    outcomes = map_values(function, tasks, args.workers, args.cluster, initializer=initializer, initargs=initargs)
    where = (f"cluster {cluster_address(args.cluster)}" if cluster_address(args.cluster)
             else f"{args.workers or default_workers()} local worker(s)")
    cpu = sum(o["cpu_seconds"] for o in outcomes)
    return outcomes, (f"{len(tasks)} tasks on {where}: {time.perf_counter() - started:.0f} s wall, "
                      f"{cpu:.0f} s CPU in the workers")


def noise_tasks(sigmas_text: str, seeds: int, tolerances: str = "scene", first_seed: int = 0):
    """The robustness benches' groups ``(sigma, clean-up)`` and their tasks
    ``(sigma, clean-up, seed, tolerances)``: without noise the clean-up has
    nothing to do, and one seed is every seed. Seeds ``first_seed`` on: two
    runs of 10 from 0 and from 10 are one of 20."""
    sigmas = [float(s) for s in sigmas_text.split(",")]
    groups = [(sigma, clean) for sigma in sigmas for clean in ((True,) if sigma == 0 else (True, False))]
    tasks = [(sigma, clean, seed, tolerances) for sigma, clean in groups
             for seed in range(first_seed, first_seed + (seeds if sigma > 0 else 1))]
    return groups, tasks


def add_noise_options(ap, seeds: int) -> None:
    ap.add_argument("--seeds", type=int, default=seeds)
    ap.add_argument("--first-seed", type=int, default=0, help="the first seed (default 0)")
    ap.add_argument("--sigmas", default="0,0.5,1,2")
    ap.add_argument("--tolerances", choices=("scene", "noise"), default="scene",
                    help="recognise with the scenes' tolerances (default), or with them widened for the "
                         "noise (Tolerances.for_noise: distance 2 sigma, angle 1.5 sigma)")


def in_group(group, tasks, outcomes) -> list:
    """The outcomes of the tasks of ``group`` (sigma, clean-up)."""
    return [o for t, o in zip(tasks, outcomes) if t[:2] == group]
