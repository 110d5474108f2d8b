"""Benchmark: real part meshes at real sizes, from 1k to 100k triangles a part.

The ISO 4032 M12 nut screwed onto its ISO 4017 bolt (scenes/cad/nut_m12_on_bolt),
both with modelled threads, exported by build123d at chordal errors from 0.1 mm
to 0.0005 mm (1.4k to 42k triangles the nut, 3.2k to 107k the bolt). For each:

* load: both parts read, repaired and their surfaces recovered (CPU seconds),
  with the disk cache off; "cached": the same load from this run's own cache,
  primed once (apo_kb.files.mesh_cache);
* contacts: ``apo_kb.contacts`` on the nut on its bolt, surfaces compared only
  where their bounding boxes come within the distance tolerance, against the
  reference in the same run: every surface pair compared and each surface's
  triangles found by scanning the body's (as before), which must find the
  same contacts;
* run: ``apo-kb run`` of the two-state demonstration in a child process: its
  CPU time (user + system) and peak resident memory, with the cache off and
  then from the primed cache.

And scenes/cad/gear_on_shaft and gear_pair_meshed, each gear's involute teeth one
measured rim (docs/cad.md), the pair's two rims in mesh: contacts pruned against
every pair. Medians of ``--repeat`` runs
(load, contacts). Needs build123d and bd_warehouse
to export the parts: ``.venv/bin/pip install -e '.[cad]'``.

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_cad.py [--repeat 3] [--finest 0.0005]
"""

from __future__ import annotations

import argparse
import statistics
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
CAD = REPO / "scenes" / "cad"
#: (chordal error mm, angular tolerance rad) of each tessellation.
TESSELLATIONS = [(0.1, 1.0), (0.03, 0.5), (0.01, 0.3), (0.003, 0.1), (0.001, 0.05), (0.0005, 0.03)]


def export(folder: Path, finest: float) -> list[tuple[float, Path]]:
    try:
        from build123d import export_stl
    except ImportError:
        sys.exit("bench_cad.py needs build123d and bd_warehouse: .venv/bin/pip install -e '.[cad]'")
    sys.path.insert(0, str(CAD))
    from make_parts import parts

    solids = parts()
    out = []
    for tol, ang in TESSELLATIONS:
        if tol < finest:
            continue
        sub = folder / f"t{tol:g}"
        (sub / "parts").mkdir(parents=True)
        for name in ("bolt_m12", "nut_m12"):
            # OpenCASCADE keeps the finest triangulation made: each from a fresh solid.
            export_stl(solids[name], str(sub / "parts" / f"{name}_coarse.stl"), tolerance=tol,
                       angular_tolerance=ang)
        for scene in ("nut_m12_waiting.yaml", "nut_m12_on_bolt.yaml", "nut_m12_on_bolt.demonstration.yaml"):
            (sub / scene).write_text((CAD / scene).read_text())
        out.append((tol, sub))
        solids = parts()
    return out


def cpu(fn, repeat, setup=lambda: None):
    """(median CPU seconds of ``fn(setup())``, its last result); ``setup`` untimed."""
    times, result = [], None
    for _ in range(repeat):
        arg = setup()
        t = time.process_time()
        result = fn(arg)
        times.append(time.process_time() - t)
    return statistics.median(times), result


class Rescanning:
    """A body's triangles found by scanning all of them for each surface, as
    before the index (Body.triangles_by_surface): the reference's."""

    def __init__(self, body):
        self.body = body

    def __getattr__(self, name):
        return getattr(self.body, name)

    def surface_triangles(self, index):
        return self.body.triangles[self.body.tri_surface == index]


def every_pair(world):
    """The world as contacts were found before: every surface pair compared
    (each surface's box made infinite) and each surface's triangles found by
    scanning the body's (the reference)."""
    for o in world.objects.values():
        boxes = np.empty((len(o.body.surfaces), 2, 3))
        boxes[:, 0], boxes[:, 1] = -np.inf, np.inf
        o.__dict__["surface_boxes"] = boxes
        o.body = Rescanning(o.body)
    return world


#: Run in the child: the CLI, then its own CPU time and peak memory. VmHWM is
#: the child's own high-water mark (ru_maxrss would carry the forking parent's).
CHILD = """
import resource, sys
from apo_kb.cli import main
code = main(sys.argv[1:])
use = resource.getrusage(resource.RUSAGE_SELF)
hwm = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(f"BENCH {use.ru_utime + use.ru_stime} {hwm / 1024}", file=sys.stderr)
sys.exit(code)
"""


def child_run(demo: Path, out: Path, cached: bool) -> tuple[float, float]:
    """(CPU seconds, peak MB) of ``apo-kb run`` in a child process, with the
    mesh cache (primed) or without it."""
    env = dict(os.environ, APO_KB_NO_CACHE="0" if cached else "1")
    done = subprocess.run([sys.executable, "-c", CHILD, "run", str(demo), "--out", str(out)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    if done.returncode != 0:
        sys.exit(f"apo-kb run {demo} failed: {done.stderr.strip().splitlines()[-1]}")
    _, cpu_s, mb = next(line for line in done.stderr.splitlines() if line.startswith("BENCH ")).split()
    return float(cpu_s), float(mb)


def gears(kb, repeat):
    """scenes/cad/gear_on_shaft and gear_pair_meshed at both shipped
    tessellations: each gear's teeth one measured rim (its pitch cylinder),
    the pair's two rims in mesh; pruned contacts against every pair."""
    from apo_kb import contacts, load_scene

    out = []
    for name in ("gear_on_shaft", "gear_pair_meshed"):
        for tag in ("coarse", "fine"):
            text = (CAD / f"{name}.yaml").read_text()
            for part in ("gear_m2z24", "gear_m2z16"):
                text = text.replace(f"{part}_coarse", f"{part}_{tag}")
            scene = CAD / f".bench_{name}_{tag}.yaml"
            scene.write_text(text)
            try:
                world = load_scene(scene, kb)
                p, report = cpu(contacts, repeat, lambda: load_scene(scene, kb))
                r, ref = cpu(contacts, repeat, lambda: every_pair(load_scene(scene, kb)))
            finally:
                scene.unlink()
            gear = world.objects["gear"].body
            out.append((name, tag, len(gear.triangles), len(gear.surfaces), p, r,
                        [c.pair for c in report.contacts] == [c.pair for c in ref.contacts], report.relation.name))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--finest", type=float, default=0.0005, help="finest chordal error, mm")
    args = ap.parse_args()
    import logging

    from apo_kb import contacts, load_kb, load_scene

    logging.getLogger("apo_kb").setLevel(logging.ERROR)  # the repair's line for each of the many loads

    kb = load_kb()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["APO_KB_CACHE_DIR"] = str(Path(tmp) / "cache")    # this run's own cache, empty
        for tol, sub in export(Path(tmp), args.finest):
            scene = sub / "nut_m12_on_bolt.yaml"
            os.environ["APO_KB_NO_CACHE"] = "1"
            load_s, world = cpu(lambda _: load_scene(scene, kb), args.repeat)
            os.environ["APO_KB_NO_CACHE"] = "0"
            load_scene(scene, kb)                                         # primes the cache
            cached_s, _ = cpu(lambda _: load_scene(scene, kb), args.repeat)
            nut, bolt = world.objects["nut"].body, world.objects["bolt"].body
            pruned_s, report = cpu(contacts, args.repeat, lambda: load_scene(scene, kb))
            ref_s, ref = cpu(contacts, args.repeat, lambda: every_pair(load_scene(scene, kb)))
            same = [c.pair for c in report.contacts] == [c.pair for c in ref.contacts]
            run_s, peak = child_run(sub / "nut_m12_on_bolt.demonstration.yaml", sub / "out", cached=False)
            warm_s, _ = child_run(sub / "nut_m12_on_bolt.demonstration.yaml", sub / "out", cached=True)
            rows.append((tol, len(nut.triangles), len(bolt.triangles), len(nut.surfaces), len(bolt.surfaces),
                         load_s, pruned_s, ref_s, same, report.relation.name, run_s, peak, cached_s, warm_s))
            print(f"  {tol:g} mm: {rows[-1][1]} + {rows[-1][2]} triangles done", file=sys.stderr)
    print("| chordal mm | nut tris | bolt tris | surfaces | load s | cached s | contacts s | all pairs s | "
          "same | relation | run s | cached run s | run MB |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: |")
    for tol, nt, bt, ns, bs, load_s, p, r, same, rel, run_s, peak, cached_s, warm_s in rows:
        print(f"| {tol:g} | {nt:,} | {bt:,} | {ns} + {bs} | {load_s:.2f} | {cached_s:.2f} | {p:.3f} | "
              f"{r:.3f} | {'yes' if same else 'NO'} | {rel} | {run_s:.2f} | {warm_s:.2f} | {peak:.0f} |")
    gear_rows = gears(kb, args.repeat)
    print("\n| scene | tessellation | gear tris | gear surfaces | relation | contacts s | all pairs s | ratio | same |")
    print("| --- | --- | ---: | ---: | --- | ---: | ---: | ---: | --- |")
    for name, tag, tris, surfaces, p, r, same, rel in gear_rows:
        print(f"| {name} | {tag} | {tris:,} | {surfaces} | {rel} | {p:.3f} | {r:.3f} | {r / p:.1f} | "
              f"{'yes' if same else 'NO'} |")
    first, last = rows[0], rows[-1]
    grow = (last[1] + last[2]) / (first[1] + first[2])
    print(f"\ntriangles x{grow:.1f} from the coarsest to the finest: load x{last[5] / first[5]:.1f}, "
          f"contacts x{last[6] / first[6]:.1f}, run x{last[10] / first[10]:.1f}")
    return 0 if all(r[8] for r in rows) and all(g[6] for g in gear_rows) else 1


if __name__ == "__main__":
    sys.exit(main())
