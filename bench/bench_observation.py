"""Accuracy of the observer (issue 11): every built-in demonstration recorded
(pybullet's CPU renderer, 3 cameras, 640x480, 10 fps) at several depth noises,
observed from its frames alone, and compared with the truth written beside the
frames and with the program the true world models give.

Per demonstration and noise:

* frames: the largest error of a step's first or last frame;
* identified: steps whose moved object was found;
* pose: the largest error of the moved object's pose as registered (fit) and
  after the clean-up (mm, degrees; modulo the part's symmetry);
* same models: steps whose relation, task models and grasp equal the truth's
  (compared only where no step is reported);
* program: steps whose program equals the truth's (same commands, every
  tool-centre-point and object position within 1 mm, every orientation within
  1 degree) and steps whose program is equal up to the part's symmetry (same
  commands and positions);
* reported: steps the observer marked with a problem (exit 4); silent: the
  observation exits 0 and its world or program is not the truth's;
* CPU: observation time a frame and a step, and the recording time.

    .venv/bin/python bench/bench_observation.py [--noise 0,1,2] [--only castle] [--workers N] [--cluster ADDRESS]

One task a demonstration and noise, through apo_kb's batch engine: on every
core, or --workers N, or a Dask cluster.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from apo_kb import load_demonstration, load_kb, observe, record  # noqa: E402
from apo_kb.observation.evaluation import evaluate  # noqa: E402
from engine_options import add_engine_options, run_all  # noqa: E402

DEMOS = {"castle": "scenes/papers/001_castle/demonstration.yaml",
         "bar": "scenes/papers/000_bar/demonstration.yaml",
         "assembly": "scenes/papers/000_assembly/demonstration.yaml",
         "bolt_unthreaded": "scenes/curved/bolt_unthreaded.demonstration.yaml",
         "nut_wrong_pitch": "scenes/curved/nut_wrong_pitch.demonstration.yaml"}


def measure(task) -> dict:
    """Record one demonstration at one noise, observe it and evaluate it (in a worker)."""
    name, noise = task
    path = DEMOS[name]
    kb = load_kb()
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / f"{name}_{noise:g}"
        t0 = time.perf_counter()
        truth = record(ROOT / path, rec, cameras=3, noise_mm=noise, seed=1, kb=kb)
        t_rec = time.perf_counter() - t0
        c0 = time.process_time()
        worlds, observed = observe(rec, kb=kb)
        cpu = time.process_time() - c0
        ev = evaluate(truth, worlds, observed, load_demonstration(ROOT / path, kb=kb), kb, kb.gripper())
    return {"demo": name, "noise": noise, "ev": ev, "cpu_frame_ms": 1000 * cpu / truth["frames"],
            "cpu_step_s": cpu / max(1, len(observed)), "record_s": t_rec}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--noise", default="0,1,2", help="depth noises in mm (default 0,1,2)")
    ap.add_argument("--only", action="append", choices=sorted(DEMOS), help="only this demonstration (repeatable)")
    add_engine_options(ap)
    args = ap.parse_args()
    tasks = [(name, float(noise)) for noise in args.noise.split(",") for name in DEMOS
             if not args.only or name in args.only]
    outcomes, line = run_all(measure, tasks, args)
    print("| demonstration | noise mm | steps found | frame error | identified | pose as fitted | pose cleaned up "
          "| same models | program equal (positions) | reported | silent | CPU a frame | CPU a step | recording |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for o in outcomes:
        r, e = o["value"], o["value"]["ev"]
        print(f"| {r['demo']} | {r['noise']:g} | {e.found}/{e.steps} | {e.frame_error} | "
              f"{e.identified}/{e.steps} | {e.fit_mm:.2f} mm {e.fit_deg:.2f} deg | "
              f"{e.pose_mm:.2f} mm {e.pose_deg:.2f} deg | {e.same_models}/{e.steps} | "
              f"{e.program}/{e.steps} ({e.program_positions}) | {e.reported} | "
              f"{'YES' if e.silent_failure else 'no'} | {r['cpu_frame_ms']:.0f} ms | "
              f"{r['cpu_step_s']:.2f} s | {r['record_s']:.0f} s |")
    print(f"\npeak memory {max(o['peak_memory_mb'] for o in outcomes):.0f} MB (the largest of one task)")
    print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
