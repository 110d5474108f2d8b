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

Every shipped demonstration, in the cell ``--cell`` names (default the Panda;
``--cell xarm6`` the other shipped arm).

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_simulation.py [--cell panda|xarm6|FILE]
[--only NAME ...] [--no-reference]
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
#: Every shipped demonstration, under scenes/.
DEMOS = tuple(sorted(str(p.relative_to(ROOT / "scenes"))
                     for p in [*(ROOT / "scenes").glob("*/*.demonstration.yaml"),
                               *(ROOT / "scenes").glob("*/*/demonstration.yaml")]))
#: Those whose part is screwed: run against the reference too.
SCREWED = {"cad/nut_m12_on_bolt.demonstration.yaml", "cad/nut_m12_on_bolt_step.demonstration.yaml",
           "cad/nut_m8_on_bolt.demonstration.yaml", "cad/nut_m8_on_bolt_step.demonstration.yaml",
           "cad/nut_m8_on_bolt_published.demonstration.yaml", "papers/000_bar/demonstration.yaml",
           "papers/000_assembly/demonstration.yaml"}


def simulate(demo: Path, cell: Path) -> tuple[float, float, dict]:
    """(CPU seconds, peak MB, the JSON report) of `apo-kb simulate` in a child."""
    done = subprocess.run([sys.executable, "-c", CHILD, "simulate", str(demo), "--cell", str(cell), "--json"],
                          capture_output=True, text=True)
    if done.returncode not in (0, 4):
        sys.exit(f"apo-kb simulate {demo} failed: {done.stderr.strip().splitlines()[-1]}")
    _, cpu_s, mb = next(line for line in done.stderr.splitlines() if line.startswith("BENCH ")).split()
    return float(cpu_s), float(mb), json.loads(done.stdout)


def reference_cell(cell: Path, folder: Path) -> Path:
    """``cell`` with its thread stepped as finely as the rest (240 Hz); its
    paths made absolute, as the copy is elsewhere."""
    doc = yaml.safe_load(cell.read_text())
    doc["physics"].pop("thread_time_step_s", None)
    for key in ("urdf", "gripper"):
        value = doc.get("robot", {}).get(key)
        if isinstance(value, str) and not Path(value).is_absolute() and (cell.parent / value).exists():
            doc["robot"][key] = str((cell.parent / value).resolve())
    out = folder / f"{cell.stem}_240hz.yaml"
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="demonstrations whose path contains one of these")
    ap.add_argument("--cell", default="panda", help="a shipped cell's name (panda, xarm6) or a cell file")
    ap.add_argument("--no-reference", action="store_true", help="do not run the 240 Hz reference")
    args = ap.parse_args()
    cell = Path(args.cell) if args.cell.endswith((".yaml", ".yml")) else ROOT / "cells" / f"{args.cell}.yaml"
    print(f"cell {cell.stem}")
    print("| demonstration | steps | succeed | simulated s | CPU s | longest step CPU s | "
          "reference CPU s (240 Hz) | ratio | peak MB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory() as tmp:
        reference = reference_cell(cell, Path(tmp))
        for demo in DEMOS:
            if args.only and not any(k in demo for k in args.only):
                continue
            path = ROOT / "scenes" / demo
            cpu_s, mb, doc = simulate(path, cell)
            steps = doc["steps"]
            ok = sum(s["success"] for s in steps)
            longest = max(s["cpu_time_s"] for s in steps)
            ref_s = simulate(path, reference)[0] if demo in SCREWED and not args.no_reference else None
            ref, ratio = ("-", "-") if ref_s is None else (f"{ref_s:.1f}", f"{ref_s / cpu_s:.2f}")
            print(f"| {demo} | {len(steps)} | {ok} | {sum(s['sim_time_s'] for s in steps):.0f} | {cpu_s:.1f} | "
                  f"{longest:.1f} | {ref} | {ratio} | {mb:.0f} |", flush=True)


if __name__ == "__main__":
    main()
