"""Benchmark: `apo-kb simulate` of every kind of shipped step, the screws most.

Each demonstration runs in a child process (`apo-kb simulate DEMO --json`):
its own CPU time (every thread) and peak resident memory (VmHWM), the steps
that succeed, the simulated seconds and the CPU of its longest step. The
reference, in the same run and on the same inputs, is the shipped cell with
its physics at the base time step throughout (`thread_time_step_s` removed:
240 Hz in the thread too); it differs only where a part is screwed, so only
those demonstrations are run twice. The kinds: carried (the castle), turned
(the knob), swung on a hinge (the lid), snapped (the plug), a bayonet, a gear
pressed into mesh, CAD pegs and gears, nuts with modelled threads from STL,
STEP and published-style meshes, a bolt of 89 regrasp cycles (000_bar) and
the 7-step 000 assembly (issue 30: at most 5 minutes of CPU; issue 28: at
most 60 s a nut step).

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_simulation.py [--only NAME ...]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))   # the benches' own modules
from bench_cad import CHILD  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: (demonstration under scenes/, screwed: run against the reference too)
DEMOS = (("papers/001_castle/demonstration.yaml", False), ("revolute/knob.demonstration.yaml", False),
         ("revolute/lid.demonstration.yaml", False), ("snap/plug.demonstration.yaml", False),
         ("bayonet/cap.demonstration.yaml", False), ("cad/gear_pair.demonstration.yaml", False),
         ("cad/peg_through_plate.demonstration.yaml", False), ("cad/gear_train.demonstration.yaml", False),
         ("cad/nut_m12_on_bolt.demonstration.yaml", True), ("cad/nut_m12_on_bolt_step.demonstration.yaml", True),
         ("cad/nut_m8_on_bolt.demonstration.yaml", True), ("cad/nut_m8_on_bolt_step.demonstration.yaml", True),
         ("cad/nut_m8_on_bolt_published.demonstration.yaml", True), ("papers/000_bar/demonstration.yaml", True),
         ("papers/000_assembly/demonstration.yaml", True))


def simulate(demo: Path, cell: Path) -> tuple[float, float, dict]:
    """(CPU seconds, peak MB, the JSON report) of `apo-kb simulate` in a child."""
    done = subprocess.run([sys.executable, "-c", CHILD, "simulate", str(demo), "--cell", str(cell), "--json"],
                          capture_output=True, text=True)
    if done.returncode not in (0, 4):
        sys.exit(f"apo-kb simulate {demo} failed: {done.stderr.strip().splitlines()[-1]}")
    _, cpu_s, mb = next(line for line in done.stderr.splitlines() if line.startswith("BENCH ")).split()
    return float(cpu_s), float(mb), json.loads(done.stdout)


def reference_cell(folder: Path) -> Path:
    """The shipped Panda's cell with its thread stepped as finely as the rest."""
    doc = yaml.safe_load((ROOT / "cells" / "panda.yaml").read_text())
    doc["physics"].pop("thread_time_step_s", None)
    out = folder / "panda_240hz.yaml"
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="demonstrations whose path contains one of these")
    args = ap.parse_args()
    shipped = ROOT / "cells" / "panda.yaml"
    print("| demonstration | steps | succeed | simulated s | CPU s | longest step CPU s | "
          "reference CPU s (240 Hz) | ratio | peak MB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory() as tmp:
        reference = reference_cell(Path(tmp))
        for demo, screwed in DEMOS:
            if args.only and not any(k in demo for k in args.only):
                continue
            path = ROOT / "scenes" / demo
            cpu_s, mb, doc = simulate(path, shipped)
            steps = doc["steps"]
            ok = sum(s["success"] for s in steps)
            longest = max(s["cpu_time_s"] for s in steps)
            ref_s = simulate(path, reference)[0] if screwed else None
            ref, ratio = ("-", "-") if ref_s is None else (f"{ref_s:.1f}", f"{ref_s / cpu_s:.2f}")
            print(f"| {demo} | {len(steps)} | {ok} | {sum(s['sim_time_s'] for s in steps):.0f} | {cpu_s:.1f} | "
                  f"{longest:.1f} | {ref} | {ratio} | {mb:.0f} |", flush=True)


if __name__ == "__main__":
    main()
