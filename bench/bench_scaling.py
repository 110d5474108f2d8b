"""Benchmark: how the cost of contacts and of demonstrations grows with their size.

Four tables, CPU time (medians of equal repeats) and peak memory, every case on
fresh objects (nothing computed before the clock starts but the shapes):

1. Contacts of a block on a table with clutter near it (four boxes 1 mm from its
   sides, in contact, and four 10 mm off) and far (a grid of boxes around it), 10
   to 10,000 objects, on worlds built before the clock starts but never asked
   for contacts (no broad-phase boxes, no world-frame vertices), against the brute force that tests every surface pair of
   the block against every object (to 1,000). The contacts must be the same.
2. A ball seated in a hemispherical socket of its radius, 1,000 to 100,000
   triangles a sphere: contacts (a curved face contact, 3d-h) and the load.
3. Demonstrations of 10 to 200 steps, loaded and recognised: ten parts moved in
   turn between a part table and a table (every state a scene file), and a set
   that grows by one part a step (every state a change of the one before).
4. The built-in demonstrations and example scenes: the slowest step to recognise,
   and the peak memory of ``apo-kb demo``.
5. Batches (bench/batch_throughput.py): 200 demonstrations recognised and six
   castles simulated by ``apo-kb batch`` on 1 worker, on ``--workers`` and on
   a Dask cluster (``--cluster``, else a local one), items a second against
   the same demonstrations recognised one after another in one process.

Peak memory: tracemalloc's peak (Python and numpy buffers) for the timed call,
and for the ball in a socket the process's peak resident size so far (an upper
bound: manifold3d and qhull allocate outside tracemalloc's view).

Run: .venv/bin/python bench/bench_scaling.py [--quick] [--only batches] [--workers N] [--cluster ADDRESS]
"""

from __future__ import annotations

import argparse
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import yaml

from apo_kb import Tolerances, build_shape, contacts, load_demonstration, load_kb, load_scene, recognize_sequence
from apo_kb.geometry.poses import transform_from_pose
from apo_kb.world.contact_report import _pair_contacts
from apo_kb.world.scene import SceneObject, World

sys.path.insert(0, str(Path(__file__).resolve().parent))   # the benches' own modules, imported as a test does
from batch_throughput import table_batches  # noqa: E402
from engine_options import add_engine_options  # noqa: E402

REPO = Path(__file__).resolve().parent.parent


def cpu(fn, repeat: int) -> tuple[float, object]:
    """Median CPU seconds of ``repeat`` calls of ``fn()`` (a fresh input each time), and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        times.append(time.process_time() - t0)
    return statistics.median(times), out


def traced_peak_mb(fn) -> float:
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _at(p, yaw=0.0):
    return transform_from_pose({"position": list(p), "rpy": [0.0, 0.0, float(yaw)]})


class Clutter:
    """Fresh worlds of a block among clutter; the shapes are built once."""

    def __init__(self, kb):
        self.table = build_shape({"box": {"size": [20000, 20000, 20]}}, kb=kb)
        self.block = build_shape({"box": {"size": [40, 40, 40]}}, kb=kb)
        self.box = build_shape({"box": {"size": [30, 30, 30]}}, kb=kb)

    def world(self, n: int, rng) -> World:
        objects = {"table": SceneObject("table", True, self.table, _at([0, 0, -10])),
                   "block": SceneObject("block", False, self.block, _at([0, 0, 20]))}
        near = [([36, 0, 15], 0), ([-36, 0, 15], 0), ([0, 36, 15], 0), ([0, -36, 15], 0),  # 1 mm off its sides
                ([45, 45, 15], 0), ([-45, 45, 15], 0), ([45, -45, 15], 0), ([-45, -45, 15], 0)]  # 10 mm off
        for k, (p, yaw) in enumerate(near[:min(8, n)]):
            objects[f"near-{k}"] = SceneObject(f"near-{k}", True, self.box, _at(p, yaw))
        side = int(np.ceil(np.sqrt(max(0, n - 8) + 25)))
        spots = [(i, j) for i in range(-side // 2 - 1, side // 2 + 2) for j in range(-side // 2 - 1, side // 2 + 2)
                 if max(abs(i), abs(j)) >= 3]
        spots.sort(key=lambda s: (max(abs(s[0]), abs(s[1])), s))
        for k, (i, j) in enumerate(spots[:max(0, n - 8)]):
            objects[f"far-{k}"] = SceneObject(f"far-{k}", True, self.box, _at([60 * i, 60 * j, 15],
                                                                                rng.uniform(0, 90)))
        return World(objects=objects, tolerances=Tolerances(2.0, 1.5, 4.0, "mm"), manipulated="block",
                     path=f"<{n} clutter>")


def brute_force(world, kb):
    m = world.objects["block"]
    return [c for env in world.objects.values() if env.id != "block" for c in _pair_contacts(world, m, env, kb, {})]


def table_clutter(kb, sizes, repeat):
    c = Clutter(kb)
    rng = np.random.default_rng(1)
    contacts(c.world(10, rng), kb=kb)  # imports
    print("\n1. Contacts of a block among clutter (fresh worlds; CPU-time medians)")
    print("| objects | examined | contacts ms | peak MB | brute force ms | brute / contacts | t(N) / t(10) | same |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    t10 = None
    bad = 0
    for n in sizes:
        fresh = iter([c.world(n, rng) for _ in range(2 * repeat + 1)])  # built before the clock starts
        t, rep = cpu(lambda: contacts(next(fresh), kb=kb), repeat)
        t10 = t10 or t
        peak = traced_peak_mb(lambda: contacts(next(fresh), kb=kb))
        found = sorted((x.environment, x.kind) for x in rep.contacts)
        if n <= 1000:
            tb, brute = cpu(lambda: brute_force(next(fresh), kb), repeat)
            same = found == sorted((x.environment, x.kind) for x in brute)
            bad += not same
            ref = f"{tb * 1e3:.1f} | {tb / t:.0f}x"
        else:
            same, ref = "", "| "
        print(f"| {n + 2} | {len(rep.examined)} | "
              f"{t * 1e3:.2f} | {peak:.1f} | {ref} | {t / t10:.2f} | {same} |", flush=True)
    return bad


def _socket_scene(tmp: Path, faces: int) -> Path:
    seg = int(round(np.sqrt(2 * faces)))
    doc = {"kind": "scene", "units": {"length": "mm"}, "manipulated": "ball", "objects": [
        {"id": "table", "fixed": True, "role": "table", "shape": {"box": {"size": [400, 400, 20]}},
         "pose": {"position": [0, 0, -10]}},
        {"id": "socket", "fixed": True, "shape": {"difference": [
            {"box": {"size": [60, 60, 30]}},
            {"sphere": {"radius": 12, "segments": seg}, "name": "socket", "pose": {"position": [0, 0, 15]}}]},
         "pose": {"position": [0, 0, 15]}},
        {"id": "ball", "shape": {"sphere": {"radius": 12, "segments": seg}, "name": "ball"},
         "pose": {"position": [0, 0, 30]}}]}
    path = tmp / f"socket_{faces}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def table_socket(kb, sizes, repeat):
    print("\n2. A ball in a hemispherical socket (fresh worlds; CPU-time medians)")
    print("| ball triangles | load s | contacts ms | t / t(first) | size / first | traced peak MB "
          "| process peak so far MB | relation |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    bad, first = 0, None
    with tempfile.TemporaryDirectory() as d:
        for faces in sizes:
            path = _socket_scene(Path(d), faces)
            t_load, world = cpu(lambda: load_scene(path, kb), 1)
            tri = len(world.objects["ball"].body.triangles)
            t, rep = cpu(lambda: contacts(load_scene(path, kb), kb=kb), repeat) if repeat > 1 else \
                cpu(lambda: contacts(world, kb=kb), 1)
            fresh = load_scene(path, kb)
            peak = traced_peak_mb(lambda: contacts(fresh, kb=kb))
            growth = rss_mb()
            first = first or (t, tri)
            bad += rep.relation.name != "3d-h"
            print(f"| {tri} | {t_load:.2f} | {t * 1e3:.1f} | {t / first[0]:.1f} | {tri / first[1]:.1f} | "
                  f"{peak:.1f} | {growth:.0f} | {rep.relation.name} |", flush=True)
    return bad


def _fixed_set_demo(tmp: Path, steps: int) -> Path:
    """Ten parts moved in turn: part k to the table and back, every state a scene file."""
    at_table = {}
    states = []

    def scene(i):
        objs = [{"id": "table", "fixed": True, "role": "table", "shape": {"box": {"size": [2000, 2000, 20]}},
                 "pose": {"position": [0, 0, -10]}},
                {"id": "part-table", "fixed": True, "role": "part-table", "shape": {"box": {"size": [400, 400, 20]}},
                 "pose": {"position": [1500, 0, -10]}}]
        for k in range(10):
            p = [100 * k - 450, 0, 15] if at_table.get(k) else [1500 + 60 * (k % 5) - 120, 60 * (k // 5) - 30, 15]
            # grasped 10 mm below the top: the fingers close on its sides (at the top face they close on nothing)
            objs.append({"id": f"part-{k}", "shape": {"box": {"size": [30, 30, 30]}}, "pose": {"position": p},
                         "grasps": [{"name": "top", "position": [0, 0, 5], "approach": [0, 0, 1], "closing": [1, 0, 0]}]})
        f = tmp / f"s{i:03d}.yaml"
        f.write_text(yaml.safe_dump({"kind": "scene", "units": {"length": "mm"}, "objects": objs}, sort_keys=False))
        return f.name

    states.append({"scene": scene(0)})
    for i in range(1, steps + 1):
        k = (i - 1) % 10
        at_table[k] = not at_table.get(k)
        states.append({"scene": scene(i), "manipulated": f"part-{k}"})
    path = tmp / "fixed.demonstration.yaml"
    path.write_text(yaml.safe_dump({"kind": "demonstration", "states": states}, sort_keys=False))
    return path


def _growing_demo(tmp: Path, steps: int) -> Path:
    """A part appears on the part table each step, and the one before goes to the table."""
    part = lambda k: {"id": f"part-{k}", "shape": {"box": {"size": [30, 30, 30]}},  # noqa: E731
                      "pose": {"position": [1500, 0, 15]},
                      "grasps": [{"name": "top", "position": [0, 0, 5], "approach": [0, 0, 1], "closing": [1, 0, 0]}]}
    first = {"kind": "scene", "units": {"length": "mm"}, "objects": [
        {"id": "table", "fixed": True, "role": "table", "shape": {"box": {"size": [4000, 4000, 20]}},
         "pose": {"position": [0, 0, -10]}},
        {"id": "part-table", "fixed": True, "role": "part-table", "shape": {"box": {"size": [400, 400, 20]}},
         "pose": {"position": [1500, 0, -10]}}, part(0)]}
    (tmp / "first.yaml").write_text(yaml.safe_dump(first, sort_keys=False))
    states = [{"scene": "first.yaml"}]
    for i in range(1, steps + 1):
        x, y = 60 * ((i - 1) % 15) - 420, 60 * ((i - 1) // 15) - 420
        states.append({"change": {"move": [{"id": f"part-{i - 1}", "pose": {"position": [x, y, 15]}}],
                                  "add": [part(i)]}})
    path = tmp / "growing.demonstration.yaml"
    path.write_text(yaml.safe_dump({"kind": "demonstration", "states": states}, sort_keys=False))
    return path


def table_demonstrations(kb, sizes, repeat):
    print("\n3. Demonstrations: load and recognise every step (CPU-time medians)")
    print("| form | steps | load s | recognise s | total s | total / total(20) | ms a step | traced peak MB |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    ratios = {}
    recognize_sequence(load_demonstration(REPO / "scenes/papers/001_castle/demonstration.yaml", kb), kb)  # imports
    with tempfile.TemporaryDirectory() as d:
        for form, make in (("fixed set, scene files", _fixed_set_demo), ("growing set, changes", _growing_demo)):
            base = None
            for steps in sizes:
                folder = Path(d) / f"{form[:5]}{steps}"
                folder.mkdir()
                path = make(folder, steps)
                loads, recs = [], []
                for _ in range(repeat):  # each run on freshly loaded states
                    t_l, states = cpu(lambda: load_demonstration(path, kb), 1)
                    t_r, rec = cpu(lambda: recognize_sequence(states, kb), 1)
                    loads.append(t_l)
                    recs.append(t_r)
                t_load, t_rec = statistics.median(loads), statistics.median(recs)
                total = t_load + t_rec
                assert len(rec) == steps
                if steps == 20:
                    base = total
                peak = traced_peak_mb(lambda: recognize_sequence(load_demonstration(path, kb), kb))
                rel = f"{total / base:.1f}" if base else ""
                ratios[form] = total / base if base else None
                print(f"| {form} | {steps} | {t_load:.2f} | {t_rec:.2f} | {total:.2f} | {rel} | "
                      f"{total / steps * 1e3:.0f} | {peak:.0f} |", flush=True)
    return ratios


def table_shipped(kb):
    from apo_kb import recognize
    from apo_kb.files.scene_files import example_scenes_dir

    print("\n4. Shipped demonstrations and example scenes: the slowest step to recognise (CPU time)")
    root = example_scenes_dir()
    worst = []
    tutorial = load_kb([REPO / "docs" / "tutorial" / "my_kb"])  # the tutorial's own knowledge
    demos = [(d, kb) for d in sorted(root.rglob("*demonstration.yaml"))] + \
        [(d, tutorial) for d in sorted((REPO / "docs").rglob("*demonstration.yaml"))]
    for demo, kb in demos:
        states = load_demonstration(demo, kb)
        for k, (a, b) in enumerate(zip(states, states[1:]), 1):
            t, _ = cpu(lambda: recognize(a, b, kb=kb), 3)
            worst.append((t, f"{demo.relative_to(REPO)} step {k}"))
    worst.sort(reverse=True)
    print("| step | recognise ms |")
    print("| --- | --- |")
    for t, what in worst[:5]:
        print(f"| {what} | {t * 1e3:.0f} |")
    # A fresh process whose one child is the demo: this process's children's
    # peak would be the largest of every child so far (the sockets' runs).
    probe = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
             "subprocess.run(sys.argv[1:], check=True, capture_output=True); "
             "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", probe, str(Path(sys.executable).parent / "apo-kb"), "demo"],
                         check=True, capture_output=True, text=True).stdout.split()
    print(f"`apo-kb demo`: {float(out[0]):.1f} s wall, peak resident {int(out[1]) / 1024:.0f} MB")
    return worst[0][0]


TABLES = ("clutter", "socket", "demonstrations", "shipped", "batches")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats (a few minutes)")
    ap.add_argument("--only", action="append", choices=TABLES, help="only this table (repeatable)")
    ap.add_argument("--batch-items", type=int, default=None, metavar="N",
                    help="demonstrations of the batch table (default 200; 40 with --quick)")
    add_engine_options(ap)
    args = ap.parse_args(argv)
    only = set(args.only or TABLES)
    kb = load_kb()
    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    quick = args.quick
    bad, ratios, slowest = 0, {}, None
    if "clutter" in only:
        bad += table_clutter(kb, [10, 100, 1000] if quick else [10, 100, 1000, 10000], 3 if quick else 5)
    if "socket" in only:
        bad += table_socket(kb, [1000, 4000] if quick else [1000, 4000, 25000, 100000], 1 if quick else 3)
    if "demonstrations" in only:
        ratios = table_demonstrations(kb, [10, 20, 50] if quick else [10, 20, 50, 100, 200], 1 if quick else 3)
    if "shipped" in only:
        slowest = table_shipped(kb)
    if "batches" in only:
        bad += not table_batches(args.workers, args.cluster, args.batch_items or (40 if quick else 200),
                                 2 if quick else 6)
    if ratios or slowest:
        print(f"\nratios over 20 steps: {', '.join(f'{k}: {v:.1f}x' for k, v in ratios.items() if v)}"
              + (f"; slowest shipped step {slowest * 1e3:.0f} ms" if slowest else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
