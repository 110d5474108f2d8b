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

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from apo_kb import load_demonstration, load_kb, observe, record, recognize_sequence, step_program  # noqa: E402
from apo_kb.geometry.poses import rotation_angle_deg  # noqa: E402
from apo_kb.observation.registration import pose_error, surface_model, symmetry_axes  # noqa: E402
from apo_kb.robot.renderers import commands_json  # noqa: E402
from apo_kb.robot.waypoints import pose_from_json  # noqa: E402

DEMOS = {"castle": "scenes/papers/001_castle/demonstration.yaml",
         "bar": "scenes/papers/000_bar/demonstration.yaml",
         "assembly": "scenes/papers/000_assembly/demonstration.yaml",
         "bolt_unthreaded": "scenes/curved/bolt_unthreaded.demonstration.yaml",
         "nut_wrong_pitch": "scenes/curved/nut_wrong_pitch.demonstration.yaml"}


def _same_program(a, b) -> tuple[bool, bool]:
    """(equal, equal up to orientation) of two steps' command lists (contract JSON)."""
    if [c["command"] for c in a] != [c["command"] for c in b]:
        return False, False
    exact = positions = True
    for x, y in zip(a, b):
        for key in ("tcp", "object"):
            if (x.get(key) is None) != (y.get(key) is None):
                return False, False
            if x.get(key) is None:
                continue
            px, py = pose_from_json(x[key]), pose_from_json(y[key])
            if np.linalg.norm(px[:3, 3] - py[:3, 3]) > 1.0:
                positions = exact = False
            if rotation_angle_deg(px[:3, :3].T @ py[:3, :3]) > 1.0:
                exact = False
    return exact, positions


def _programs(worlds, kb):
    steps = recognize_sequence(worlds, kb=kb)
    return steps, [commands_json(step_program(s, kb)) for s in steps]


def measure(name, path, noise, kb, tmp) -> dict:
    rec = Path(tmp) / f"{name}_{noise:g}"
    t0 = time.perf_counter()
    truth = record(path, rec, cameras=3, noise_mm=noise, seed=1, kb=kb)
    t_rec = time.perf_counter() - t0
    c0 = time.process_time()
    worlds, observed = observe(rec, kb=kb)
    cpu = time.process_time() - c0
    true_worlds = load_demonstration(ROOT / path, kb=kb)
    t_steps, t_prog = _programs(true_worlds, kb)
    row = {"demo": name, "noise": noise, "steps": len(truth["steps"]), "found": len(observed),
           "frame_err": 0, "identified": 0, "fit_mm": 0.0, "fit_deg": 0.0, "pose_mm": 0.0, "pose_deg": 0.0,
           "same_models": 0, "program": 0, "program_sym": 0, "cpu_frame_ms": 1000 * cpu / truth["frames"],
           "cpu_step_s": cpu / max(1, len(observed)), "record_s": t_rec}
    models = {}
    for s, ts in zip(observed, truth["steps"]):
        row["frame_err"] = max(row["frame_err"], abs(s.segment.first - ts["first_frame"]),
                               abs(s.segment.last - ts["last_frame"]))
        if s.manipulated != ts["manipulated"]:
            continue
        row["identified"] += 1
        if s.manipulated not in models:
            b = true_worlds[0].objects[s.manipulated].body
            m = surface_model(b.vertices, b.triangles)
            models[s.manipulated] = (m, symmetry_axes(m))
        m, axes = models[s.manipulated]
        t = np.array(truth["states"][s.index][s.manipulated])
        for key, pose in (("fit", s.fitted2world), ("pose", s.cleaned2world)):
            mm, deg = pose_error(m, pose, t, s.equal_fits if key == "fit" else
                                 [s.cleaned2world @ np.linalg.inv(s.fitted2world) @ f for f in s.equal_fits], axes)
            row[f"{key}_mm"] = max(row[f"{key}_mm"], mm)
            row[f"{key}_deg"] = max(row[f"{key}_deg"], deg)
    if len(observed) == len(t_steps) and not any(s.problem for s in observed):
        o_steps, o_prog = _programs(worlds, kb)
        for a, b, pa, pb in zip(o_steps, t_steps, o_prog, t_prog):
            same = (a.end.relation.name == b.end.relation.name and a.models == b.models
                    and getattr(a.grasp, "name", None) == getattr(b.grasp, "name", None))
            row["same_models"] += same
            exact, pos = _same_program(pa, pb)
            row["program"] += exact
            row["program_sym"] += pos
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--noise", default="0,1,2", help="depth noises in mm (default 0,1,2)")
    ap.add_argument("--only", action="append", choices=sorted(DEMOS), help="only this demonstration (repeatable)")
    args = ap.parse_args()
    kb = load_kb()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for noise in [float(x) for x in args.noise.split(",")]:
            for name, path in DEMOS.items():
                if args.only and name not in args.only:
                    continue
                rows.append(measure(name, path, noise, kb, tmp))
                r = rows[-1]
                print(f"| {r['demo']} | {r['noise']:g} | {r['found']}/{r['steps']} | {r['frame_err']} | "
                      f"{r['identified']}/{r['steps']} | {r['fit_mm']:.2f} mm {r['fit_deg']:.2f} deg | "
                      f"{r['pose_mm']:.2f} mm {r['pose_deg']:.2f} deg | {r['same_models']}/{r['steps']} | "
                      f"{r['program']}/{r['steps']} ({r['program_sym']}) | {r['cpu_frame_ms']:.0f} ms | "
                      f"{r['cpu_step_s']:.2f} s | {r['record_s']:.0f} s |", flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak memory {peak:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
