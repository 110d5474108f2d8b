"""Accuracy of the observer (issue 11): every built-in demonstration recorded
(pybullet's CPU renderer, 3 cameras, 640x480, 10 fps) at several depth noises,
observed from its frames alone, and compared with the truth written beside the
frames and with the program the true world models give.

Per demonstration and noise:

* frames: the largest error of a step's first or last frame;
* identified: steps whose moved object was found;
* pose: the largest error of the moved object's pose as registered (fit) and
  after the clean-up (mm, degrees; modulo the part's symmetry);
* same models: steps whose relation, task models and grasp equal the truth's;
* program: steps whose program equals the truth's (same commands, every
  tool-centre-point and object position within 1 mm, every orientation within
  1 degree) and steps whose program is equal up to the part's symmetry (same
  commands and positions);
* CPU: observation time a frame and a step, and the recording time.

    .venv/bin/python bench/bench_observation.py [--noise 0,1,2] [--only castle]
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from apo_kb import load_demonstration, load_kb, observe, record  # noqa: E402
from apo_kb.observation.evaluation import evaluate  # noqa: E402

DEMOS = {"castle": "scenes/papers/001_castle/demonstration.yaml",
         "bar": "scenes/papers/000_bar/demonstration.yaml",
         "assembly": "scenes/papers/000_assembly/demonstration.yaml",
         "bolt_unthreaded": "scenes/curved/bolt_unthreaded.demonstration.yaml",
         "nut_wrong_pitch": "scenes/curved/nut_wrong_pitch.demonstration.yaml"}


def measure(name, path, noise, kb, tmp) -> dict:
    rec = Path(tmp) / f"{name}_{noise:g}"
    t0 = time.perf_counter()
    truth = record(path, rec, cameras=3, noise_mm=noise, seed=1, kb=kb)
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
    args = ap.parse_args()
    kb = load_kb()
    rows = []
    print("| demonstration | noise mm | steps found | frame error | identified | pose as fitted | pose cleaned up "
          "| same models | program equal (positions) | CPU a frame | CPU a step | recording |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for noise in [float(x) for x in args.noise.split(",")]:
            for name, path in DEMOS.items():
                if args.only and name not in args.only:
                    continue
                rows.append(measure(name, path, noise, kb, tmp))
                r, e = rows[-1], rows[-1]["ev"]
                print(f"| {r['demo']} | {r['noise']:g} | {e.found}/{e.steps} | {e.frame_error} | "
                      f"{e.identified}/{e.steps} | {e.fit_mm:.2f} mm {e.fit_deg:.2f} deg | "
                      f"{e.pose_mm:.2f} mm {e.pose_deg:.2f} deg | {e.same_models}/{e.steps} | "
                      f"{e.program}/{e.steps} ({e.program_positions}) | {r['cpu_frame_ms']:.0f} ms | "
                      f"{r['cpu_step_s']:.2f} s | {r['record_s']:.0f} s |", flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak memory {peak:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
