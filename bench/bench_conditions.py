"""The observer under conditions its tests do not use (issue 29, item 7):
cameras, elevation, resolution, depth noise growing with distance squared,
whole-millimetre depth, flying pixels, holes and grey noise. Each row is one
demonstration recorded (pybullet's CPU renderer) under one condition, observed
from its frames alone and compared with the truth written beside them.

Per row: steps found, objects identified, the largest pose error after the
clean-up (modulo the part's symmetry), programs equal to the true ones, the
steps the observer reported (exit 4), the exit status, and **silent**: the
observation exits 0 and its world or program differs from the truth (a step
missed, a pose off by more than 1 mm or 1 degree, a program not equal). The
silent column must read 0.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_conditions.py [--only castle] [--conditions low,mm] \\
        [--seed 1] [--workers N]

The sensor conditions are made after recording, on a copy of the frames
(``degrade``); the camera conditions by ``apo-kb record``'s options.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from apo_kb import InputError, load_demonstration, load_kb, observe, record  # noqa: E402
from apo_kb.observation.evaluation import evaluate  # noqa: E402
from engine_options import add_engine_options, run_all  # noqa: E402

DEMOS = {"castle": "scenes/papers/001_castle/demonstration.yaml",
         "bar": "scenes/papers/000_bar/demonstration.yaml"}

#: name: (record options, sensor degradation or None, what it is)
CONDITIONS = {
    "reference": (dict(cameras=3, noise_mm=1.0), None, "3 cameras, 640x480, 1 mm noise"),
    "one camera": (dict(cameras=1, noise_mm=1.0), None, "1 camera over the parts"),
    "two cameras": (dict(cameras=2, noise_mm=1.0), None, "2 cameras"),
    "low": (dict(cameras=1, noise_mm=1.0, elevation_deg=20.0), None, "1 camera 20 degrees up"),
    "low pair": (dict(cameras=2, noise_mm=1.0, elevation_deg=30.0), None, "2 cameras 30 degrees up"),
    "320x240": (dict(cameras=2, noise_mm=1.0, size=(320, 240)), None, "2 cameras at 320x240"),
    "1280x960": (dict(cameras=2, noise_mm=1.0, size=(1280, 960)), None, "2 cameras at 1280x960"),
    "distance": (dict(cameras=3), "distance", "noise 1.5 mm x (z / 600 mm)^2"),
    "whole mm": (dict(cameras=3, noise_mm=1.0), "whole_mm", "depth in whole millimetres"),
    "flying": (dict(cameras=3, noise_mm=1.0), "flying", "flying pixels: half the edge pixels between"),
    "holes": (dict(cameras=3, noise_mm=1.0), "holes", "2% of pixels missing in blobs"),
    "grey 3": (dict(cameras=3, noise_mm=1.0), "grey3", "grey noise of 3 levels"),
    "grey 5": (dict(cameras=3, noise_mm=1.0), "grey5", "grey noise of 5 levels"),
}


def _flying(depth, rng):
    """Half the pixels at a depth edge (neighbours more than 10 mm apart) take a
    depth between its two sides (a time-of-flight sensor's mixed pixels)."""
    d = depth.astype(float)
    shifts = [(s, a) for a in (0, 1) for s in (-1, 1)]
    far = np.max([np.roll(np.where(d > 0, d, -np.inf), s, axis=a) for s, a in shifts], axis=0)
    near = np.min([np.roll(np.where(d > 0, d, np.inf), s, axis=a) for s, a in shifts], axis=0)
    edge = np.isfinite(far) & np.isfinite(near) & (d > 0) & (rng.random(d.shape) < 0.5)
    edge[edge] = far[edge] - near[edge] > 10.0
    t = rng.random(int(edge.sum()))
    d[edge] = near[edge] + t * (far[edge] - near[edge])
    return d


def _holes(depth, rng):
    """2% of the pixels missing, in discs of 2 to 4 pixels' radius."""
    h, w = depth.shape
    out = depth.copy()
    dv, du = np.mgrid[-4:5, -4:5]
    for _ in range(int(0.02 * h * w / 28)):
        cu, cv, r = int(rng.integers(0, w)), int(rng.integers(0, h)), int(rng.integers(2, 5))
        disc = du ** 2 + dv ** 2 <= r * r
        vv, uu = dv[disc] + cv, du[disc] + cu
        ok = (vv >= 0) & (vv < h) & (uu >= 0) & (uu < w)
        out[vv[ok], uu[ok]] = 0
    return out


def degrade(rec: Path, kind: str, seed: int) -> None:
    """Rewrite the recording's frames in place as a sensor of ``kind`` gives them."""
    import json

    from PIL import Image

    rng = np.random.default_rng(seed)
    meta = json.loads((rec / "recording.json").read_text())
    for cam in meta["cameras"]:
        scale = json.loads((rec / "cameras" / cam / "scene_camera.json").read_text())
        scale = float(next(iter(scale.values()))["depth_scale"])
        for f in meta["frames"]:
            name = f"{f['id']:06d}.png"
            if kind.startswith("grey"):
                path = rec / "cameras" / cam / "gray" / name
                g = np.asarray(Image.open(path), float) + rng.normal(0.0, float(kind[4:]), (meta["image_size"][1],
                                                                                             meta["image_size"][0]))
                Image.fromarray(np.clip(np.round(g), 0, 255).astype(np.uint8)).save(path)
                continue
            path = rec / "cameras" / cam / "depth" / name
            units = np.asarray(Image.open(path)).astype(float)
            mm = units * scale
            if kind == "distance":
                mm = np.where(mm > 0, mm + rng.normal(0.0, 1.0, mm.shape) * 1.5 * (mm / 600.0) ** 2, 0.0)
            elif kind == "whole_mm":
                mm = np.round(mm)
            elif kind == "flying":
                mm = _flying(mm, rng)
            elif kind == "holes":
                mm = _holes(mm, rng)
            Image.fromarray(np.clip(np.round(mm / scale), 0, 65535).astype(np.uint16)).save(path)


def measure(task) -> dict:
    """Record one demonstration under one condition, observe it and evaluate it (in a worker)."""
    name, condition, seed = task
    options, kind, _ = CONDITIONS[condition]
    path = ROOT / DEMOS[name]
    kb = load_kb()
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "rec"
        truth = record(path, rec, seed=seed, kb=kb, **options)
        if kind is not None:
            degrade(rec, kind, seed)
        shutil.move(rec / "truth", Path(tmp) / "truth")   # the observer must not read it
        c0 = time.process_time()
        try:
            worlds, observed = observe(rec, kb=kb)
        except InputError as exc:
            return {"demo": name, "condition": condition, "exit": 2, "why": str(exc), "ev": None,
                    "cpu_s": time.process_time() - c0}
        cpu = time.process_time() - c0
        ev = evaluate(truth, worlds, observed, load_demonstration(path, kb=kb), kb, kb.gripper())
    return {"demo": name, "condition": condition, "exit": 4 if ev.reported else 0, "ev": ev, "cpu_s": cpu,
            "why": "; ".join(f"step {s.index}: {s.problem}" for s in observed if s.problem)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", action="append", choices=sorted(DEMOS), help="only this demonstration (repeatable)")
    ap.add_argument("--conditions", default=",".join(CONDITIONS),
                    help="comma-separated conditions (default: all of " + ", ".join(CONDITIONS) + ")")
    ap.add_argument("--seed", type=int, default=1, help="seed of the noise (default 1)")
    add_engine_options(ap)
    args = ap.parse_args()
    chosen = [c.strip() for c in args.conditions.split(",")]
    unknown = [c for c in chosen if c not in CONDITIONS]
    if unknown:
        ap.error(f"unknown condition(s) {', '.join(unknown)}; expected some of {', '.join(CONDITIONS)}")
    tasks = [(name, c, args.seed) for c in chosen for name in DEMOS if not args.only or name in args.only]
    outcomes, line = run_all(measure, tasks, args)
    print("| demonstration | condition | steps found | identified | pose cleaned up | programs equal "
          "| steps reported | exit | silent | CPU s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    silent, notes = 0, []
    for o in outcomes:
        r = o["value"]
        e = r["ev"]
        if e is None:
            print(f"| {r['demo']} | {r['condition']} | - | - | - | - | - | 2 | no | {r['cpu_s']:.0f} |")
        else:
            silent += e.silent_failure
            print(f"| {r['demo']} | {r['condition']} | {e.found}/{e.steps} | {e.identified}/{e.steps} | "
                  f"{e.pose_mm:.2f} mm {e.pose_deg:.2f} deg | {e.program}/{e.steps} | {e.reported} | {r['exit']} | "
                  f"{'YES' if e.silent_failure else 'no'} | {r['cpu_s']:.0f} |")
        if r["why"]:
            notes.append(f"{r['demo']}, {r['condition']}: {r['why']}")
    print()
    print(f"{silent} silent failure(s) in {len(outcomes)} runs; {line}")
    for n in notes:
        print(f"* {n}")
    print()
    for c in chosen:
        print(f"* {c}: {CONDITIONS[c][2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
